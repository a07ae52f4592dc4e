// Fuzz target: OBJ text (raw object meshes users bring, read by hoi-preprocess) never crashes
// the parser; what it accepts has every index in range, finite positions, and parses the same
// when written back.
#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

#include "core/geometry/obj_text.h"
#include "tests/fuzz/fuzz_driver.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto m =
      hoi::geo::parse_obj(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.obj");
  if (!m.ok()) {
    if (m.status().message().find("fuzz.obj:") != 0) __builtin_trap();  // errors name the line
    return 0;
  }
  for (const auto& p : m->positions) {
    if (!p.allFinite()) __builtin_trap();
  }
  for (const auto& t : m->triangles) {
    for (auto v : t) {
      if (v < 0 || static_cast<std::size_t>(v) >= m->positions.size()) __builtin_trap();
    }
  }
  std::string text;
  char buf[96];
  for (const auto& p : m->positions) {
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    text += buf;
  }
  for (const auto& t : m->triangles) {
    std::snprintf(buf, sizeof buf, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    text += buf;
  }
  auto again = hoi::geo::parse_obj(text, "again.obj");
  if (!again.ok() || again->positions != m->positions || again->triangles != m->triangles)
    __builtin_trap();
  return 0;
}

std::vector<std::string> hoi_fuzz_seeds() {
  return {
      "# a tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
      "o soup\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 "
      "3/1/1\nf 2//1 1//1 4//1\n"
      "f -5 -4 -1\nf 1 2 3 5\n",
  };
}
