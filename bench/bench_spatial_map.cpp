// SpatialMap queries: one 22-joint skeleton frame per iteration, as the daemon does per frame.
// "warm" carries each joint's hint from the previous frame (joints move ~1 cm per frame);
// "cold" starts every query from the tree. Run: build/release/bench/bench_spatial_map
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>

#include "core/assets/chair_template.h"
#include "core/map/spatial_map.h"
#include "preprocess/build_map.h"

namespace {

constexpr int kJoints = 22;

std::shared_ptr<const hoi::map::SpatialMap> chair_map() {
  static const std::shared_ptr<const hoi::map::SpatialMap> map = [] {
    const hoi::assets::ChairTemplate tmpl{.armrests = false, .resolution = 2};
    const auto source = hoi::assets::make_chair({}, tmpl).value();
    const auto target = hoi::assets::make_chair({.seat_height_m = 0.38}, tmpl).value();
    hoi::pre::BuildMapOptions opt;
    opt.space.floor_mode = true;
    opt.space.max_tet_volume_m3 = 0.0007;
    return hoi::map::SpatialMap::create(hoi::pre::build_map(source, target, opt).value()).value();
  }();
  return map;
}

// A seated-person-sized cloud of joints around the chair, jittered per frame.
struct Frames {
  std::vector<std::array<hoi::Vec3, kJoints>> frames;
  explicit Frames(int n) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-0.4, 0.4);
    std::normal_distribution<double> step(0.0, 0.01);
    std::array<hoi::Vec3, kJoints> pose;
    for (auto& p : pose) p = hoi::Vec3(u(rng), 0.5 + 1.2 * u(rng), u(rng) + 0.2);
    for (int f = 0; f < n; ++f) {
      for (auto& p : pose) p += hoi::Vec3(step(rng), step(rng), step(rng));
      frames.push_back(pose);
    }
  }
};

void BM_MapFrame(benchmark::State& state) {
  const bool warm = state.range(0) == 1;
  const auto map = chair_map();
  const Frames frames(1024);
  std::array<hoi::Vec3, kJoints> out;
  std::array<hoi::map::Region, kJoints> regions;
  std::array<std::int32_t, kJoints> hints;
  hints.fill(-1);
  std::size_t f = 0;
  for (auto _ : state) {
    if (!warm) hints.fill(-1);
    map->map_points(frames.frames[f], out, regions, hints);
    benchmark::DoNotOptimize(out.data());
    f = (f + 1) % frames.frames.size();
  }
  state.counters["tets"] = static_cast<double>(map->data().tets.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kJoints);
}
BENCHMARK(BM_MapFrame)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

// Per-frame latency distribution (warm hints): every frame timed on its own, p50 and p99
// reported as counters in microseconds.
void BM_MapFrameLatency(benchmark::State& state) {
  const auto map = chair_map();
  const Frames frames(1024);
  std::array<hoi::Vec3, kJoints> out;
  std::array<hoi::map::Region, kJoints> regions;
  std::array<std::int32_t, kJoints> hints;
  hints.fill(-1);
  std::vector<double> samples;
  samples.reserve(1 << 20);
  std::size_t f = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    map->map_points(frames.frames[f], out, regions, hints);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.data());
    if (samples.size() < samples.capacity())
      samples.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    f = (f + 1) % frames.frames.size();
  }
  std::sort(samples.begin(), samples.end());
  if (!samples.empty()) {
    state.counters["p50_us"] = samples[samples.size() / 2];
    state.counters["p99_us"] = samples[samples.size() * 99 / 100];
  }
}
BENCHMARK(BM_MapFrameLatency)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
