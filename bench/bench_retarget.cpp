// Per-frame retargeting (map + solve + follower), one thread: SMPL-22 with the scripted
// sit-down motion on a chair pair (seat 0.48 m -> 0.40 m, floor mode), 3000 frames. The paper
// reports 20-72 ms per frame. Every frame is timed on its own; p50 and p99 are counters.
// Run: build/release/bench/bench_retarget
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "core/assets/chair_template.h"
#include "core/assets/glass_template.h"
#include "core/assets/grasp_motion.h"
#include "core/assets/sit_motion.h"
#include "core/retarget/retargeter.h"
#include "preprocess/build_map.h"

namespace {

constexpr int kFrames = 3000;

// Runs kFrames frames through a fresh retargeter, timing each, and reports p50/p99/max.
void time_frames(benchmark::State& state, const hoi::body::Skeleton& skeleton,
                 const hoi::retarget::RoleSet& roles,
                 const std::shared_ptr<const hoi::map::SpatialMap>& map,
                 const hoi::retarget::RetargetOptions& opt,
                 const std::vector<hoi::body::Pose>& frames) {
  std::vector<double> ms;
  ms.reserve(kFrames);
  double iterations = 0;
  for (auto _ : state) {
    auto rt = hoi::retarget::Retargeter::create(skeleton, roles, map, opt).value();
    hoi::body::Pose out = frames[0];
    ms.clear();
    iterations = 0;
    for (int f = 0; f < kFrames; ++f) {
      hoi::retarget::FrameStats stats;
      const auto t0 = std::chrono::steady_clock::now();
      (void)rt->step(frames[static_cast<std::size_t>(f) % frames.size()], &out, &stats);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      iterations += stats.iterations;
    }
  }
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[ms.size() * 99 / 100];
  state.counters["max_ms"] = ms.back();
  state.counters["iterations"] = iterations / kFrames;
}

void BM_RetargetSmplChair(benchmark::State& state) {
  const hoi::assets::ChairTemplate tmpl{.armrests = false, .resolution = 2};
  const auto a = hoi::assets::make_chair({.seat_height_m = 0.48}, tmpl).value();
  const auto b = hoi::assets::make_chair({.seat_height_m = 0.40}, tmpl).value();
  hoi::pre::BuildMapOptions opt;
  opt.space.floor_mode = true;
  auto map = hoi::map::SpatialMap::create(hoi::pre::build_map(a, b, opt).value()).value();
  const hoi::body::Skeleton s = hoi::body::smpl_skeleton();
  const auto roles = hoi::body::make_smpl_joint_map(s, "smpl").value();
  // There and back again: sit down, then the same frames reversed (stand up), repeated.
  auto motion = hoi::assets::make_sit_down_motion({.seat_height_m = 0.48});
  std::vector<hoi::body::Pose> frames = motion.frames;
  frames.insert(frames.end(), motion.frames.rbegin(), motion.frames.rend());
  time_frames(state, s, hoi::retarget::smpl_roles(roles), map, {}, frames);
}
BENCHMARK(BM_RetargetSmplChair)->Unit(benchmark::kMillisecond)->Iterations(1);

// MANO-16 holding a glass that becomes taller and thinner (full-ball map, hand-glass
// weights), the scripted grasp sliding along it, 3000 frames.
void BM_RetargetManoGlass(benchmark::State& state) {
  const auto g1 = hoi::assets::make_glass({}).value();
  const auto g2 =
      hoi::assets::make_glass({.height_m = 0.18, .bottom_radius_m = 0.026, .top_radius_m = 0.033})
          .value();
  auto map = hoi::map::SpatialMap::create(hoi::pre::build_map(g1, g2, {}).value()).value();
  const auto grasp = hoi::assets::make_grasp_motion(g1);
  hoi::retarget::RetargetOptions opt;
  opt.weights = hoi::retarget::kHandGlassWeights;
  opt.floor_contacts = false;
  opt.contact_distance_m = 0.01;
  time_frames(state, grasp.motion.skeleton, hoi::retarget::mano_roles(), map, opt,
              grasp.motion.frames);
}
BENCHMARK(BM_RetargetManoGlass)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
