// `hoi-preprocess query`: map CSV points through a .hoimap.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "core/map/map_file.h"
#include "core/map/spatial_map.h"
#include "preprocess/cli/command.h"

namespace hoi::pre::cli {
namespace {

// The region column of the CSV output: "exterior" (the interaction space, between the object
// and E), "interior" (inside the object), "outside" (beyond E: the identity).
const char* region_name(map::Region r) {
  switch (r) {
    case map::Region::kInteractionSpace:
      return "exterior";
    case map::Region::kInterior:
      return "interior";
    case map::Region::kOutside:
      return "outside";
  }
  return "outside";
}

struct QueryArgs {
  std::string map, points, out;
};

int run_query(const QueryArgs& a) {
  auto data = map::read_map_file(a.map);
  if (!data.ok()) return fail(data.status());
  auto sm = map::SpatialMap::create(std::move(data).value());
  if (!sm.ok()) return fail(sm.status());
  std::ifstream in(a.points);
  if (!in) return fail(not_found("cannot open " + a.points));
  std::ostringstream out;
  std::string line;
  int line_no = 0;
  std::int32_t hint = -1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    double x = 0, y = 0, z = 0;
    char tail = 0;
    if (std::sscanf(line.c_str(), "%lf , %lf , %lf %c", &x, &y, &z, &tail) != 3 ||
        !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      return fail(invalid_argument(a.points + ":" + std::to_string(line_no) +
                                   ": expected three finite numbers 'x,y,z', got '" + line + "'"));
    }
    const auto m = (*sm)->map_point(Vec3(x, y, z), &hint);
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.10g,%.10g,%.10g,%s\n", m.p_in_target.x(), m.p_in_target.y(),
                  m.p_in_target.z(), region_name(m.region));
    out << buf;
  }
  if (a.out.empty()) {
    std::cout << out.str();
  } else if (Status w = write_text(a.out, out.str()); !w.ok()) {
    return fail(w);
  }
  return 0;
}

}  // namespace

Command add_query_command(CLI::App& app) {
  auto a = std::make_shared<QueryArgs>();
  auto* q = app.add_subcommand("query", "Map points (CSV x,y,z per line) through a map");
  q->add_option("--map", a->map, ".hoimap file")->required();
  q->add_option("--points", a->points, "CSV input, one x,y,z per line (# comments allowed)")
      ->required();
  q->add_option("--out", a->out, "CSV output x,y,z,region (default: stdout)");
  return {q, [a] { return run_query(*a); }};
}

}  // namespace hoi::pre::cli
