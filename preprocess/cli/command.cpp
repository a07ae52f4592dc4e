#include "preprocess/cli/command.h"

#include <cstdio>
#include <fstream>

namespace hoi::pre::cli {

int exit_code_of(const Status& status) {
  return status.code() == StatusCode::kInvalidArgument || status.code() == StatusCode::kNotFound
             ? 2
             : 1;
}

int fail(const Status& status) {
  std::fprintf(stderr, "hoi-preprocess: %s\n", status.to_string().c_str());
  return exit_code_of(status);
}

Status write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) return {StatusCode::kUnavailable, "cannot write " + path};
  out << text;
  if (!out) return {StatusCode::kUnavailable, "cannot write " + path};
  return {};
}

}  // namespace hoi::pre::cli
