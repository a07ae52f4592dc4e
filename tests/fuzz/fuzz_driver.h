#pragma once
// Fuzz targets define LLVMFuzzerTestOneInput (libFuzzer's entry point) and hoi_fuzz_seeds().
// Built with clang and -DHOI_FUZZ=ON they are libFuzzer binaries; otherwise fuzz_driver.cpp
// turns each into a bounded, seeded mutation run that ctest executes on every build.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

// NOLINTNEXTLINE(readability-identifier-naming): the name libFuzzer calls
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

/// Valid inputs to start mutating from.
std::vector<std::string> hoi_fuzz_seeds();

/// The directories hoi_fuzz_temp_dir made; removed at exit.
inline std::vector<std::string>& hoi_fuzz_temp_dirs() {
  static auto* dirs = [] {
    auto* v = new std::vector<std::string>();
    std::atexit([] {
      std::error_code ec;
      for (const auto& d : hoi_fuzz_temp_dirs()) std::filesystem::remove_all(d, ec);
    });
    return v;
  }();
  return *dirs;
}

/// A fresh directory /tmp/hoi-fuzz-NAME-XXXXXX for a target's files, removed at exit (targets
/// keep their state in a never-destroyed world, so no destructor would). Aborts if it cannot
/// be made.
inline std::string hoi_fuzz_temp_dir(const std::string& name) {
  std::string tmpl = "/tmp/hoi-fuzz-" + name + "-XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
  hoi_fuzz_temp_dirs().push_back(tmpl);
  return tmpl;
}
