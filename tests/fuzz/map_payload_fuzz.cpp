// Fuzz target: the .hoimap payload parser and validator behind a valid header and checksum,
// which the raw-bytes target almost never gets past.
#include <google/protobuf/stubs/logging.h>

#include <string_view>

#include "core/map/map_file.h"
#include "core/map/spatial_map.h"
#include "tests/fuzz/fuzz_driver.h"

std::vector<std::string> map_seed_files();  // map_decoder_fuzz.cpp

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Behind a valid checksum only a deliberately bad writer yields invalid UTF-8 in string
  // fields; protobuf logs each such parse, which would drown the fuzz output.
  static const bool quiet = [] {
    google::protobuf::SetLogHandler(nullptr);
    return true;
  }();
  (void)quiet;
  const std::string framed =
      hoi::map::frame_map_payload(std::string_view(reinterpret_cast<const char*>(data), size));
  auto decoded = hoi::map::decode_map(framed);
  if (!decoded.ok()) return 0;
  auto sm = hoi::map::SpatialMap::create(std::move(decoded).value());
  if (sm.ok()) {
    std::int32_t hint = 0;
    (void)(*sm)->map_point(hoi::Vec3(0.25, 0.25, 0.25), &hint);
    (void)(*sm)->map_point(hoi::Vec3(0.9, 0.1, 0.5), &hint);
  }
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  std::vector<std::string> payloads;
  for (const std::string& file : map_seed_files()) {
    payloads.push_back(file.substr(hoi::map::kMapHeaderBytes));
  }
  return payloads;
}
