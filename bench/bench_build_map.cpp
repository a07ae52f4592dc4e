// build-map on template chair pairs (floor mode, fold-free stage included) at three sizes.
// The paper (Kim et al. 2016, one core of a 3.4 GHz i7): 3.6 s for 10.4K tets, 14.2 s for
// 24.0K tets. Run: build/release/bench/bench_build_map --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "core/assets/chair_template.h"
#include "preprocess/build_map.h"

namespace {

struct Size {
  int resolution;
  double max_tet_volume_m3;
};
// Chosen so the maps have about 10K, 24K and 100K tets.
constexpr Size kSizes[] = {{1, 0.0008}, {2, 0.0007}, {4, 0.00018}};

void BM_BuildMapChairPair(benchmark::State& state) {
  const Size size = kSizes[state.range(0)];
  const hoi::assets::ChairTemplate tmpl{.armrests = false, .resolution = size.resolution};
  const auto source = hoi::assets::make_chair({}, tmpl).value();
  const auto target = hoi::assets::make_chair({.seat_height_m = 0.30,
                                               .seat_width_m = 0.70,
                                               .back_height_m = 0.6,
                                               .back_angle_rad = 0.5},
                                              tmpl)
                          .value();
  hoi::pre::BuildMapOptions opt;
  opt.space.floor_mode = true;
  opt.space.max_tet_volume_m3 = size.max_tet_volume_m3;
  hoi::map::MapStats stats;
  for (auto _ : state) {
    auto data = hoi::pre::build_map(source, target, opt);
    if (!data.ok()) {
      state.SkipWithError(data.status().to_string().c_str());
      return;
    }
    stats = data->stats;
    benchmark::DoNotOptimize(data->target_positions.data());
  }
  state.counters["tets"] = stats.tets;
  state.counters["inner_vertices"] = stats.inner_vertices;
  state.counters["inverted_before"] = stats.inverted_tets_before;
  state.counters["inverted_after"] = stats.inverted_tets_after;
  state.counters["tetgen_s"] = stats.timings.tetgen_s;
  state.counters["solve_s"] = stats.timings.solve_s;
  state.counters["untangle_s"] = stats.timings.untangle_s;
}
BENCHMARK(BM_BuildMapChairPair)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
