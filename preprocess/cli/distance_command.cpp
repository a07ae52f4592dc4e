// `hoi-preprocess distance`: signed distances from points to a mesh (negative inside), for the
// evaluation's penetration figures and for anyone checking where an avatar's joints are.
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "core/geometry/closest_point.h"
#include "core/geometry/fast_winding_number.h"
#include "preprocess/cli/command.h"
#include "preprocess/mesh_io.h"

namespace hoi::pre::cli {
namespace {

struct DistanceArgs {
  std::string mesh, points, out;
};

int run_distance(const DistanceArgs& a) {
  auto mesh = read_tri_mesh(a.mesh);
  if (!mesh.ok()) return fail(mesh.status());
  if (mesh->triangles.empty()) return fail(invalid_argument(a.mesh + ": no triangles"));
  std::ifstream in(a.points);
  if (!in) return fail(not_found("cannot read " + a.points));
  const geo::TriangleTree tree(*mesh);
  const geo::FastWindingNumber winding(*mesh);
  std::ostringstream out;
  out << "distance_m\n";
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    Vec3 p;
    char c1 = 0, c2 = 0;
    std::istringstream fields(line);
    if (!(fields >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' ||
        !p.allFinite()) {
      return fail(
          invalid_argument(a.points + ":" + std::to_string(number) + ": expected x,y,z (metres)"));
    }
    const double d = tree.closest(p).distance;
    char buf[40];
    // Inside where the generalized winding number is above one half (a soup's overlapping
    // parts read more than 1 and are inside too).
    std::snprintf(buf, sizeof buf, "%.6f\n", winding(p) > 0.5 ? -d : d);
    out << buf;
  }
  if (Status st = write_text(a.out, out.str()); !st.ok()) return fail(st);
  return 0;
}

}  // namespace

Command add_distance_command(CLI::App& app) {
  auto a = std::make_shared<DistanceArgs>();
  auto* cmd = app.add_subcommand(
      "distance", "Signed distance (negative inside) from points (CSV x,y,z per line) to a mesh");
  cmd->add_option("--mesh", a->mesh, "The mesh (OBJ, PLY, OFF, STL), metres")->required();
  cmd->add_option("--points", a->points, "CSV, one x,y,z per line")->required();
  cmd->add_option("--out", a->out, "CSV: a header, then one distance per point, metres")
      ->required();
  return {cmd, [a] { return run_distance(*a); }};
}

}  // namespace hoi::pre::cli
