#include "preprocess/kuhn_topology.h"

#include <algorithm>
#include <vector>

#include "core/common/check.h"

namespace hoi::pre::kuhn {
namespace {

// The six tets of a cube (corner bits: x = 1, y = 2, z = 4), all around the diagonal 0–7;
// marching_tets.cpp splits cubes the same way.
constexpr int kCubeTets[6][4] = {{0, 1, 3, 7}, {0, 3, 2, 7}, {0, 2, 6, 7},
                                 {0, 6, 4, 7}, {0, 4, 5, 7}, {0, 5, 1, 7}};

Eigen::Vector3i corner_offset(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

struct Link {
  std::array<Eigen::Vector3i, kNeighbours> offsets;
  std::array<std::array<int, 3>, 24> triangles;
  std::array<std::uint16_t, kNeighbours> adjacent{};  // bit mask of link-edge neighbours
};

Link build_link() {
  Link link;
  const Eigen::Vector3i base[7] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0},
                                   {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  for (int m = 0; m < 7; ++m) {
    link.offsets[static_cast<std::size_t>(2 * m)] = base[m];
    link.offsets[static_cast<std::size_t>(2 * m + 1)] = -base[m];
  }
  auto index_of = [&](const Eigen::Vector3i& d) {
    for (int k = 0; k < kNeighbours; ++k) {
      if (link.offsets[static_cast<std::size_t>(k)] == d) return k;
    }
    HOI_CHECK_MSG(false, "offset is not a Kuhn neighbour");
    return -1;
  };
  std::vector<std::array<int, 3>> tris;
  // The eight cubes that have the point as a corner: the cube's origin is v - corner.
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3i v_in_cube = corner_offset(corner);
    for (const auto& tet : kCubeTets) {
      if (std::find(std::begin(tet), std::end(tet), corner) == std::end(tet)) continue;
      std::array<int, 3> t{};
      int n = 0;
      for (int c : tet) {
        if (c != corner) t[static_cast<std::size_t>(n++)] = index_of(corner_offset(c) - v_in_cube);
      }
      std::sort(t.begin(), t.end());
      tris.push_back(t);
    }
  }
  std::sort(tris.begin(), tris.end());
  tris.erase(std::unique(tris.begin(), tris.end()), tris.end());
  HOI_CHECK_MSG(tris.size() == 24, "the Kuhn link must have 24 triangles");
  int edges = 0;
  for (std::size_t f = 0; f < 24; ++f) {
    link.triangles[f] = tris[f];
    for (int e = 0; e < 3; ++e) {
      const int a = tris[f][static_cast<std::size_t>(e)],
                b = tris[f][static_cast<std::size_t>((e + 1) % 3)];
      auto& adj = link.adjacent[static_cast<std::size_t>(a)];
      if (!(adj & (1u << b))) ++edges;
      adj = static_cast<std::uint16_t>(adj | (1u << b));
      link.adjacent[static_cast<std::size_t>(b)] =
          static_cast<std::uint16_t>(link.adjacent[static_cast<std::size_t>(b)] | (1u << a));
    }
  }
  HOI_CHECK_MSG(edges == 36, "the Kuhn link must have 36 edges");  // V - E + F = 14 - 36 + 24 = 2
  return link;
}

const Link& link() {
  static const Link l = build_link();
  return l;
}

// Connected within `set` through link edges (set non-empty).
bool connected(std::uint16_t set, const Link& l) {
  const int first = __builtin_ctz(set);
  std::uint16_t seen = static_cast<std::uint16_t>(1u << first), frontier = seen;
  while (frontier != 0) {
    std::uint16_t next = 0;
    for (std::uint16_t f = frontier; f != 0; f = static_cast<std::uint16_t>(f & (f - 1))) {
      next = static_cast<std::uint16_t>(
          next | (l.adjacent[static_cast<std::size_t>(__builtin_ctz(f))] & set));
    }
    frontier = static_cast<std::uint16_t>(next & ~seen);
    seen = static_cast<std::uint16_t>(seen | next);
  }
  return seen == set;
}

std::vector<bool> build_table() {
  const Link& l = link();
  std::vector<bool> table(1u << kNeighbours);
  constexpr std::uint16_t kAll = (1u << kNeighbours) - 1;
  for (std::uint32_t m = 0; m <= kAll; ++m) {
    const auto a = static_cast<std::uint16_t>(m), b = static_cast<std::uint16_t>(kAll & ~m);
    table[m] = a != 0 && b != 0 && connected(a, l) && connected(b, l);
  }
  return table;
}

}  // namespace

const std::array<Eigen::Vector3i, kNeighbours>& neighbour_offsets() { return link().offsets; }

const std::array<std::array<int, 3>, 24>& link_triangles() { return link().triangles; }

bool is_simple(std::uint16_t mask) {
  static const std::vector<bool> table = build_table();
  return table[mask & ((1u << kNeighbours) - 1)];
}

}  // namespace hoi::pre::kuhn
