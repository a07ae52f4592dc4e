#pragma once
// Fuzz targets define LLVMFuzzerTestOneInput (libFuzzer's entry point) and hoi_fuzz_seeds().
// Built with clang and -DHOI_FUZZ=ON they are libFuzzer binaries; otherwise fuzz_driver.cpp
// turns each into a bounded, seeded mutation run that ctest executes on every build.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

/// Valid inputs to start mutating from.
std::vector<std::string> hoi_fuzz_seeds();
