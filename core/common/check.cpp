#include "core/common/check.h"

#include <cstdio>
#include <cstdlib>

namespace hoi::detail {

void check_failed(const char* file, int line, const char* condition, const char* message) {
  std::fprintf(stderr, "HOI_CHECK failed at %s:%d: %s %s\n", file, line, condition, message);
  std::fflush(stderr);
  std::abort();
}

}  // namespace hoi::detail
