#include "core/geometry/distance_grid.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hoi::geo {

double DistanceGrid::value(const Vec3& p, Vec3* gradient) const {
  if (values.empty()) {
    if (gradient != nullptr) gradient->setZero();
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::AlignedBox3d b = box();
  const Vec3 q = p.cwiseMax(b.min()).cwiseMin(b.max());
  const Vec3 u = (q - origin) / cell_m;
  int idx[3];
  double f[3];
  for (int a = 0; a < 3; ++a) {
    idx[a] = std::clamp(static_cast<int>(std::floor(u[a])), 0, points[a] - 2);
    f[a] = std::clamp(u[a] - idx[a], 0.0, 1.0);
  }
  const std::size_t sx = 1, sy = static_cast<std::size_t>(points.x()),
                    sz =
                        static_cast<std::size_t>(points.x()) * static_cast<std::size_t>(points.y());
  const std::size_t base = static_cast<std::size_t>(idx[0]) * sx +
                           static_cast<std::size_t>(idx[1]) * sy +
                           static_cast<std::size_t>(idx[2]) * sz;
  double c[2][2][2];
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 2; ++i)
        c[i][j][k] = values[base + static_cast<std::size_t>(i) * sx +
                            static_cast<std::size_t>(j) * sy + static_cast<std::size_t>(k) * sz];
    }
  }
  const double x = f[0], y = f[1], z = f[2];
  // Along x, then y, then z.
  double cx[2][2];
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) cx[j][k] = c[0][j][k] + x * (c[1][j][k] - c[0][j][k]);
  }
  double cxy[2];
  for (int k = 0; k < 2; ++k) cxy[k] = cx[0][k] + y * (cx[1][k] - cx[0][k]);
  double v = cxy[0] + z * (cxy[1] - cxy[0]);
  if (gradient != nullptr) {
    double gx = 0, gy = 0, gz = 0;
    for (int k = 0; k < 2; ++k) {
      const double wz = k ? z : 1 - z;
      for (int j = 0; j < 2; ++j) {
        const double wy = j ? y : 1 - y;
        gx += wy * wz * (c[1][j][k] - c[0][j][k]);
      }
      for (int i = 0; i < 2; ++i) {
        const double wx = i ? x : 1 - x;
        gy += wx * wz * (c[i][1][k] - c[i][0][k]);
      }
    }
    for (int j = 0; j < 2; ++j) {
      const double wy = j ? y : 1 - y;
      for (int i = 0; i < 2; ++i) {
        const double wx = i ? x : 1 - x;
        gz += wx * wy * (c[i][j][1] - c[i][j][0]);
      }
    }
    *gradient = Vec3(gx, gy, gz) / cell_m;
  }
  const Vec3 out = p - q;
  const double beyond = out.norm();
  if (beyond > 0) {
    v += beyond;
    if (gradient != nullptr) *gradient = out / beyond;  // away from the grid
  }
  return v;
}

Status validate_distance_grid(const DistanceGrid& g, const char* what) {
  if (g.values.empty()) return {};
  const std::string w(what);
  if (!(g.cell_m > 0) || !std::isfinite(g.cell_m))
    return invalid_argument(w + ": cell size must be positive");
  if (!g.origin.allFinite()) return invalid_argument(w + ": origin is not finite");
  if ((g.points.array() < 2).any() || (g.points.array() > 4096).any()) {
    return invalid_argument(w + ": 2..4096 points per axis");
  }
  const std::size_t n = static_cast<std::size_t>(g.points.x()) *
                        static_cast<std::size_t>(g.points.y()) *
                        static_cast<std::size_t>(g.points.z());
  if (n != g.values.size()) {
    return invalid_argument(w + ": " + std::to_string(g.values.size()) + " values for " +
                            std::to_string(n) + " points");
  }
  for (float v : g.values) {
    if (!std::isfinite(v)) return invalid_argument(w + ": a value is not finite");
  }
  return {};
}

}  // namespace hoi::geo
