// Fuzz target: the .hoimap decoder must refuse or accept any byte string without crashing,
// and whatever it accepts must be a valid map that SpatialMap can query.
#include <string_view>

#include "core/map/map_file.h"
#include "core/map/spatial_map.h"
#include "tests/fuzz/fuzz_driver.h"

std::vector<std::string> map_seed_files();

#ifndef HOI_MAP_PAYLOAD_FUZZ
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto decoded = hoi::map::decode_map(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!decoded.ok()) return 0;
  auto sm = hoi::map::SpatialMap::create(std::move(decoded).value());
  if (sm.ok()) {
    std::int32_t hint = -1;
    (void)(*sm)->map_point(hoi::Vec3(0.25, 0.25, 0.25), &hint);
  }
  return 0;
}
#endif

std::vector<std::string> map_seed_files() {
  // A unit cube of 5 tets, M2 = M1 stretched.
  hoi::map::MapData d;
  d.source_positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                        {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  for (const auto& p : d.source_positions)
    d.target_positions.push_back(hoi::Vec3(1.5 * p.x(), p.y(), p.z()));
  d.tets = {{0, 1, 2, 4}, {1, 3, 2, 7}, {1, 4, 5, 7}, {2, 7, 6, 4}, {1, 2, 4, 7}};
  for (auto& t : d.tets) {
    if (hoi::geo::signed_tet_volume(d.source_positions[static_cast<std::size_t>(t[0])],
                                    d.source_positions[static_cast<std::size_t>(t[1])],
                                    d.source_positions[static_cast<std::size_t>(t[2])],
                                    d.source_positions[static_cast<std::size_t>(t[3])]) < 0) {
      std::swap(t[2], t[3]);
    }
  }
  d.inner_source_positions = {d.source_positions[0]};
  d.inner_target_positions = {d.target_positions[0]};
  d.tet_regions.assign(d.tets.size(), hoi::map::Region::kInteractionSpace);
  d.vertex_flags.assign(d.source_positions.size(), hoi::map::kVertexOuter);
  d.build.outer_radius_m = 2.0;
  d.build.center = hoi::Vec3(0.5, 0.5, 0.5);
  d.generator = "fuzz seed";
  return {hoi::map::encode_map(d)};
}

#ifndef HOI_MAP_PAYLOAD_FUZZ
std::vector<std::string> hoi_fuzz_seeds() { return map_seed_files(); }
#endif
