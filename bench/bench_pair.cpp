// Per-stage timings of the whole offline stage (`hoi-preprocess pair`): import, clean x2,
// correspond, build-map. One pair takes seconds to a minute, so this is a plain timed run that
// prints every repetition and the per-stage medians rather than a Google Benchmark loop.
//
//   bench_pair [--repeats N] [--data DIR]
//
// Pairs: two template chairs (seat 0.45 -> 0.42 m, the example spec's settings) and, when DIR
// (default ../shared/data next to the source tree) holds the objects, AWS ChairA -> ChairD at
// default settings (turned to face +Z), and the YCB mug -> rpt wine glass with the revolution
// alignment. The goal is a whole pair in <= 30 s on the 2-core machine (measured medians:
// docs/preprocess.md and the CHANGELOG).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/assets/chair_template.h"
#include "preprocess/mesh_io.h"
#include "preprocess/pair_pipeline.h"
#include "preprocess/pair_spec.h"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty()      ? 0.0
         : v.size() % 2 ? v[v.size() / 2]
                        : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void run(const std::string& name, const std::string& yaml, const std::filesystem::path& base,
         int repeats) {
  auto spec = hoi::pre::parse_pair_spec(yaml, name, base);
  if (!spec.ok()) {
    std::printf("%s: %s\n", name.c_str(), spec.status().to_string().c_str());
    return;
  }
  std::vector<double> import_s, clean_s, clean_t, correspond, build, total;
  for (int r = 0; r < repeats; ++r) {
    hoi::pre::PairSummary s;
    auto built = hoi::pre::run_pair(*spec, {}, &s);
    const hoi::pre::PairTimings& t = s.timings;
    std::printf(
        "%s #%d: import %.2f s, clean source %.2f s, clean target %.2f s, correspond %.2f s, "
        "build-map %.2f s "
        "(tetgen %.2f, untangle %.2f), total %.2f s; %u tets, inverted %u -> %u%s\n",
        name.c_str(), r + 1, t.import_s, t.clean_source_s, t.clean_target_s, t.correspond_s,
        t.build_map_s, s.map_stats.timings.tetgen_s, s.map_stats.timings.untangle_s, t.total_s,
        s.map_stats.tets, s.map_stats.inverted_tets_before, s.map_stats.inverted_tets_after,
        built.ok() ? "" : (" — " + built.status().to_string()).c_str());
    std::fflush(stdout);
    import_s.push_back(t.import_s);
    clean_s.push_back(t.clean_source_s);
    clean_t.push_back(t.clean_target_s);
    correspond.push_back(t.correspond_s);
    build.push_back(t.build_map_s);
    total.push_back(t.total_s);
  }
  std::printf(
      "%s median of %d: import %.2f s, clean source %.2f s, clean target %.2f s, correspond %.2f "
      "s, "
      "build-map %.2f s, total %.2f s\n",
      name.c_str(), repeats, median(import_s), median(clean_s), median(clean_t), median(correspond),
      median(build), median(total));
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 3;
  std::filesystem::path data = std::filesystem::path(HOI_SOURCE_DIR) / ".." / "shared" / "data";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--repeats") {
      repeats = std::max(1, std::atoi(argv[i + 1]));
    } else if (a == "--data") {
      data = argv[i + 1];
    } else {
      std::fprintf(stderr, "usage: bench_pair [--repeats N] [--data DIR]\n");
      return 2;
    }
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "hoi_bench_pair";
  std::filesystem::create_directories(dir);
  auto write_chair = [&](const char* file, const hoi::assets::ChairParams& p) {
    auto chair = hoi::assets::make_chair(p, {.armrests = false, .resolution = 1});
    return chair.ok() && hoi::pre::write_tri_mesh((dir / file).string(), *chair).ok();
  };
  if (!write_chair("source.obj", {}) || !write_chair("target.obj", {.seat_height_m = 0.42})) {
    std::fprintf(stderr, "bench_pair: cannot write the template chairs into %s\n", dir.c_str());
    return 1;
  }
  run("template chairs",
      "source: {mesh: source.obj}\ntarget: {mesh: target.obj}\nclean: {resolution: 48, "
      "target_vertices: 1500}\n",
      dir, repeats);
  const std::filesystem::path chairs = data / "objects" / "chairs";
  if (std::filesystem::exists(chairs / "aws_ChairA_01" / "aws_ChairA_01_visual.dae")) {
    // The AWS models face along X, ChairA opposite to ChairD: both are turned to face +Z.
    run("AWS ChairA -> ChairD",
        "source: {mesh: aws_ChairA_01/aws_ChairA_01_visual.dae, placement: {center: true, yaw_deg: "
        "90}}\n"
        "target: {mesh: aws_ChairD_01/aws_ChairD_01_visual.dae, placement: {center: true, yaw_deg: "
        "-90}}\n",
        chairs, repeats);
  } else {
    std::printf("no real chairs under %s: skipped\n", chairs.c_str());
  }
  const std::filesystem::path glasses = data / "objects" / "glasses";
  if (std::filesystem::exists(glasses / "ycb_025_mug" / "textured.obj") &&
      std::filesystem::exists(glasses / "rpt_wine_glass" / "wine_glass.obj")) {
    // Units and up axes as tests/preprocess/pair_real_test.sh; the revolution alignment.
    run("YCB mug -> rpt wine glass",
        "source: {mesh: ycb_025_mug/textured.obj, units: 0.01, up: z, placement: {center: true}}\n"
        "target: {mesh: rpt_wine_glass/wine_glass.obj, units: 0.1, up: y, placement: {center: "
        "true}}\n"
        "floor: false\ncorrespond: {alignment: revolution, nonrigid: false}\n",
        glasses, repeats);
  } else {
    std::printf("no real glasses under %s: skipped\n", glasses.c_str());
  }
  return 0;
}
