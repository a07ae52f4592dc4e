#include "core/assets/chair_template.h"

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "core/geometry/self_intersection.h"

namespace hoi::assets {
namespace {

// Lattice along one axis: node coordinates and the subdivision count of each interval.
struct Axis {
  std::vector<double> nodes;
  std::vector<int> subdivisions;

  int fine_count() const {
    int n = 0;
    for (int s : subdivisions) n += s;
    return n + 1;
  }
  // Coordinate of fine node i.
  double fine_coordinate(int i) const {
    for (std::size_t k = 0; k < subdivisions.size(); ++k) {
      if (i <= subdivisions[k]) {
        return nodes[k] + (nodes[k + 1] - nodes[k]) * i / subdivisions[k];
      }
      i -= subdivisions[k];
    }
    return nodes.back();
  }
  // First fine node of coarse interval k.
  int fine_start(int k) const {
    int n = 0;
    for (int j = 0; j < k; ++j) n += subdivisions[static_cast<std::size_t>(j)];
    return n;
  }
};

}  // namespace

Status ChairParams::validate(bool armrests) const {
  const std::array<double, 8> lengths = {seat_height_m,    seat_width_m,       seat_depth_m,
                                         seat_thickness_m, back_height_m,      leg_thickness_m,
                                         armrest_height_m, armrest_thickness_m};
  for (double v : lengths) {
    if (!std::isfinite(v) || v <= 0) return invalid_argument("chair lengths must be positive");
  }
  if (!std::isfinite(back_angle_rad)) return invalid_argument("back_angle_rad must be finite");
  if (seat_thickness_m >= seat_height_m) {
    return invalid_argument("seat_thickness_m must be less than seat_height_m");
  }
  if (2.5 * leg_thickness_m >= seat_width_m || 2.5 * leg_thickness_m >= seat_depth_m) {
    return invalid_argument("leg_thickness_m must be well under half the seat width and depth");
  }
  if (back_angle_rad < -0.2 || back_angle_rad > 0.7) {
    return invalid_argument("back_angle_rad must lie within [-0.2, 0.7] rad");
  }
  if (armrests && armrest_height_m + armrest_thickness_m >= back_height_m) {
    return invalid_argument("armrests must end below the top of the back");
  }
  return {};
}

Result<geo::TriMesh> make_chair(const ChairParams& p, const ChairTemplate& tmpl) {
  HOI_RETURN_IF_ERROR(p.validate(tmpl.armrests));
  if (tmpl.resolution < 1 || tmpl.resolution > 8) {
    return invalid_argument("chair template resolution must be in 1..8");
  }
  const int r = tmpl.resolution;
  const double w = p.seat_width_m / 2;
  const double d = p.seat_depth_m / 2;
  const double t = p.leg_thickness_m;
  const double h = p.seat_height_m;

  Axis ax{{-w, -w + t, w - t, w}, {r, 4 * r, r}};
  Axis az{{-d, -d + t, d - t, d}, {r, 4 * r, r}};
  Axis ay;
  if (tmpl.armrests) {
    const double a0 = h + p.armrest_height_m;
    const double a1 = a0 + p.armrest_thickness_m;
    ay = {{0.0, h - p.seat_thickness_m, h, a0, a1, h + p.back_height_m},
          {4 * r, r, 2 * r, r, 2 * r}};
  } else {
    ay = {{0.0, h - p.seat_thickness_m, h, h + p.back_height_m}, {4 * r, r, 4 * r}};
  }
  const int nx = static_cast<int>(ax.subdivisions.size());
  const int ny = static_cast<int>(ay.subdivisions.size());
  const int nz = static_cast<int>(az.subdivisions.size());
  const int arm_layer = 3;

  auto occupied = [&](int ix, int iy, int iz) {
    if (ix < 0 || iy < 0 || iz < 0 || ix >= nx || iy >= ny || iz >= nz) return false;
    if (iy == 0) return (ix == 0 || ix == 2) && (iz == 0 || iz == 2);  // legs
    if (iy == 1) return true;                                          // seat
    if (iz == 0) return true;                                          // back row
    return tmpl.armrests && iy == arm_layer && (ix == 0 || ix == 2);   // armrests
  };

  // Fine node -> position, including the back tilt: nodes of the back row above the seat
  // rotate about the seat's rear top edge; armrest nodes move with their attachment point.
  const double z_rear = az.nodes[0];
  const double z_back_front = az.nodes[1];
  const double ca = std::cos(p.back_angle_rad);
  const double sa = std::sin(p.back_angle_rad);
  auto tilt = [&](double y, double z) {
    const double dy = y - h;
    const double dz = z - z_rear;
    return std::pair<double, double>{h + dz * sa + dy * ca, z_rear + dz * ca - dy * sa};
  };
  auto position = [&](int i, int j, int k) {
    const double x = ax.fine_coordinate(i);
    double y = ay.fine_coordinate(j);
    double z = az.fine_coordinate(k);
    if (y > h + 1e-12) {
      if (z <= z_back_front + 1e-12) {
        std::tie(y, z) = tilt(y, z);
      } else {
        const auto [ya, za] = tilt(y, z_back_front);
        y = ya;
        z += za - z_back_front;
      }
    }
    return Vec3(x, y, z);
  };

  geo::TriMesh mesh;
  std::map<std::array<int, 3>, std::int32_t> index;
  auto vertex = [&](int i, int j, int k) {
    auto [it, inserted] = index.try_emplace(std::array<int, 3>{i, j, k},
                                            static_cast<std::int32_t>(mesh.positions.size()));
    if (inserted) mesh.positions.push_back(position(i, j, k));
    return it->second;
  };
  auto quad = [&](std::array<int, 3> a, std::array<int, 3> b, std::array<int, 3> c,
                  std::array<int, 3> e) {
    const std::int32_t va = vertex(a[0], a[1], a[2]);
    const std::int32_t vb = vertex(b[0], b[1], b[2]);
    const std::int32_t vc = vertex(c[0], c[1], c[2]);
    const std::int32_t ve = vertex(e[0], e[1], e[2]);
    mesh.triangles.push_back({va, vb, vc});
    mesh.triangles.push_back({va, vc, ve});
  };

  // Walk cells in a fixed order; emit each boundary face subdivided into fine quads with the
  // outward normal by the right-hand rule.
  for (int iy = 0; iy < ny; ++iy) {
    for (int iz = 0; iz < nz; ++iz) {
      for (int ix = 0; ix < nx; ++ix) {
        if (!occupied(ix, iy, iz)) continue;
        const int i0 = ax.fine_start(ix), i1 = ax.fine_start(ix + 1);
        const int j0 = ay.fine_start(iy), j1 = ay.fine_start(iy + 1);
        const int k0 = az.fine_start(iz), k1 = az.fine_start(iz + 1);
        for (int dir = 0; dir < 6; ++dir) {
          const int axis = dir / 2;
          const bool positive = (dir % 2) == 1;
          const int s = positive ? 1 : -1;
          if (occupied(ix + (axis == 0 ? s : 0), iy + (axis == 1 ? s : 0),
                       iz + (axis == 2 ? s : 0))) {
            continue;
          }
          if (axis == 0) {
            const int i = positive ? i1 : i0;
            for (int j = j0; j < j1; ++j) {
              for (int k = k0; k < k1; ++k) {
                if (positive) {
                  quad({i, j, k}, {i, j + 1, k}, {i, j + 1, k + 1}, {i, j, k + 1});
                } else {
                  quad({i, j, k}, {i, j, k + 1}, {i, j + 1, k + 1}, {i, j + 1, k});
                }
              }
            }
          } else if (axis == 1) {
            const int j = positive ? j1 : j0;
            for (int i = i0; i < i1; ++i) {
              for (int k = k0; k < k1; ++k) {
                if (positive) {
                  quad({i, j, k}, {i, j, k + 1}, {i + 1, j, k + 1}, {i + 1, j, k});
                } else {
                  quad({i, j, k}, {i + 1, j, k}, {i + 1, j, k + 1}, {i, j, k + 1});
                }
              }
            }
          } else {
            const int k = positive ? k1 : k0;
            for (int i = i0; i < i1; ++i) {
              for (int j = j0; j < j1; ++j) {
                if (positive) {
                  quad({i, j, k}, {i + 1, j, k}, {i + 1, j + 1, k}, {i, j + 1, k});
                } else {
                  quad({i, j, k}, {i, j + 1, k}, {i + 1, j + 1, k}, {i + 1, j, k});
                }
              }
            }
          }
        }
      }
    }
  }
  // A strong forward tilt with thick legs can fold the back's first row into the seat; the
  // parameter checks cannot see that, the surface can.
  if (!geo::find_self_intersections(mesh, {.max_reported = 1}).empty()) {
    return invalid_argument(
        "these chair parameters make a self-intersecting surface (back "
        "tilted forward too far for its thickness?)");
  }
  return mesh;
}

}  // namespace hoi::assets
