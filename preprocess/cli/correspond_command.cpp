// `hoi-preprocess correspond`: O1' onto O2' (correspond.h) -> O1'' with O1's connectivity.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "preprocess/cli/command.h"
#include "preprocess/correspond.h"
#include "preprocess/mesh_io.h"
#include "preprocess/pair_spec.h"
#include "preprocess/report.h"

namespace hoi::pre::cli {
namespace {

struct CorrespondArgs {
  std::string source, target, out, out_source, landmarks, report, alignment = "bbox";
  bool no_nonrigid = false;
  bool floor = false;
  bool no_rigid = false;
};

/// The landmark file: YAML (.yaml/.yml in any case; the pair spec's list) or CSV lines
/// name,sx,sy,sz,tx,ty,tz. No file, no landmarks.
Result<std::vector<Landmark>> read_landmarks(const std::string& path) {
  std::vector<Landmark> marks;
  if (path.empty()) return marks;
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower.ends_with(".yaml") || lower.ends_with(".yml")) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return not_found("cannot open " + path);
    std::ostringstream text;
    text << in.rdbuf();
    return parse_landmarks(text.str(), path);
  }
  std::ifstream in(path);
  if (!in) return not_found("cannot open " + path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    char name[128] = {0};
    Landmark l;
    if (std::sscanf(line.c_str(), "%127[^,],%lf,%lf,%lf,%lf,%lf,%lf", name, &l.source.x(),
                    &l.source.y(), &l.source.z(), &l.target.x(), &l.target.y(),
                    &l.target.z()) != 7 ||
        !l.source.allFinite() || !l.target.allFinite()) {
      return invalid_argument(path + ":" + std::to_string(n) + ": expected name,sx,sy,sz,tx,ty,tz");
    }
    l.name = name;
    marks.push_back(l);
  }
  return marks;
}

int run_correspond(const CorrespondArgs& a) {
  auto src = read_tri_mesh(a.source);
  if (!src.ok()) return fail(src.status());
  auto dst = read_tri_mesh(a.target);
  if (!dst.ok()) return fail(dst.status());
  auto read = read_landmarks(a.landmarks);
  if (!read.ok()) return fail(read.status());
  const std::vector<Landmark> marks = std::move(read).value();
  CorrespondSummary ns;
  CorrespondOptions nicp;
  nicp.floor = a.floor;
  nicp.rigid_icp = !a.no_rigid;
  nicp.nonrigid = !a.no_nonrigid;
  if (a.alignment == "revolution") {
    nicp.alignment = CorrespondOptions::Alignment::kRevolution;
  } else if (a.alignment != "bbox") {
    return fail(
        invalid_argument("--alignment must be bbox or revolution, got '" + a.alignment + "'"));
  }
  auto out = correspond(*src, *dst, marks, nicp, &ns);
  if (!out.ok()) return fail(out.status());
  if (Status st = write_tri_mesh(a.out, *out); !st.ok()) return fail(st);
  if (!a.out_source.empty()) {
    if (Status st = write_tri_mesh(a.out_source, *src); !st.ok()) return fail(st);
  }
  if (!a.report.empty()) {
    if (Status st = write_text(a.report, correspond_report_json(ns, marks.size())); !st.ok())
      return fail(st);
  }
  std::printf(
      "%s: O1'' residual to O2' mean %.4f m (max %.4f), back %.4f m (max %.4f), %d flipped "
      "triangles, %.2f s\n",
      a.out.c_str(), ns.mean_residual_m, ns.max_residual_m, ns.mean_back_residual_m,
      ns.max_back_residual_m, ns.flipped_triangles, ns.seconds);
  return 0;
}

}  // namespace

Command add_correspond_command(CLI::App& app) {
  auto a = std::make_shared<CorrespondArgs>();
  auto* co = app.add_subcommand(
      "correspond", "Deform O1' onto O2' (non-rigid ICP): writes O1'' with O1's connectivity");
  co->add_option("--source", a->source, "O1': the cleaned source surface")->required();
  co->add_option("--target", a->target, "O2': the cleaned target surface")->required();
  co->add_option("--out,--out-target", a->out,
                 "I2 = O1'' (use as build-map's --target, with O1' as --source)")
      ->required();
  co->add_option("--out-source", a->out_source, "Also write I1 (= O1', the source as read) here");
  co->add_option("--landmarks", a->landmarks,
                 "Landmarks: YAML (the pair spec's list of {name, source, target}) or CSV lines "
                 "name,sx,sy,sz,tx,ty,tz "
                 "(metres, object frames)");
  co->add_option("--alignment", a->alignment,
                 "bbox|revolution (see the pair spec's correspond.alignment)");
  co->add_flag("--no-nonrigid", a->no_nonrigid,
               "Keep the aligned source (correspond.nonrigid: false)");
  co->add_option("--report", a->report, "Write a JSON report");
  co->add_flag("--floor", a->floor,
               "Keep the floor: O1'' stays on and above y = 0 (floor-mode pairs)");
  co->add_flag("--no-rigid-icp", a->no_rigid,
               "Skip the rigid ICP after the bounding-box alignment (for comparison)");
  return {co, [a] { return run_correspond(*a); }};
}

}  // namespace hoi::pre::cli
