#include "preprocess/revolution_warp.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace hoi::pre {
namespace {

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Where the mesh meets the plane at height y: the crossing points of its edges (x, z), and
// the midpoints of the section's segments (so that a coarse stem still fills some sectors).
void section_points(const geo::TriMesh& mesh, double y, std::vector<Eigen::Vector2d>* out) {
  out->clear();
  for (const auto& t : mesh.triangles) {
    Eigen::Vector2d pts[3];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec3& a = mesh.positions[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
      const Vec3& b =
          mesh.positions[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])];
      if ((a.y() < y) == (b.y() < y)) continue;
      const double s = (y - a.y()) / (b.y() - a.y());
      const Vec3 p = a + s * (b - a);
      if (n < 3) pts[n++] = Eigen::Vector2d(p.x(), p.z());
    }
    if (n == 2) {
      out->push_back(pts[0]);
      out->push_back(0.5 * (pts[0] + pts[1]));
    }
  }
}

// Kasa's algebraic circle fit, x² + z² + D x + E z + F = 0, with two rounds of trimming
// points far from the fitted circle (a mug's handle). Concentric walls (a cup's inner and
// outer side) share the centre, so they do not disturb it. Returns false if degenerate.
bool fit_circle_center(const std::vector<Eigen::Vector2d>& pts, Eigen::Vector2d* center) {
  std::vector<char> keep(pts.size(), 1);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (int round = 0; round < 3; ++round) {
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    int used = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!keep[i]) continue;
      const Eigen::Vector3d row(pts[i].x(), pts[i].y(), 1.0);
      ata += row * row.transpose();
      atb -= row * pts[i].squaredNorm();
      ++used;
    }
    if (used < 6) return false;
    const Eigen::Vector3d sol = ata.ldlt().solve(atb);
    if (!sol.allFinite()) return false;
    c = Eigen::Vector2d(-sol.x() / 2, -sol.y() / 2);
    const double r2 = c.squaredNorm() - sol.z();
    if (!(r2 > 0)) return false;
    const double r = std::sqrt(r2);
    std::vector<double> residual;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (keep[i]) residual.push_back(std::abs((pts[i] - c).norm() - r));
    }
    const double cut = 2.5 * median(residual) + 1e-6 * r;
    for (std::size_t i = 0; i < pts.size(); ++i)
      keep[i] = keep[i] && std::abs((pts[i] - c).norm() - r) <= cut;
  }
  *center = c;
  return true;
}

}  // namespace

double RevolutionProfile::at(double t) const {
  const auto n = static_cast<double>(radius.size());
  const double u = std::clamp(t * n - 0.5, 0.0, n - 1.0);
  const auto i = static_cast<std::size_t>(std::floor(u));
  if (i + 1 >= radius.size()) return radius.back();
  const double f = u - static_cast<double>(i);
  return (1.0 - f) * radius[i] + f * radius[i + 1];
}

Status RevolutionWarpOptions::validate() const {
  if (height_bins < 8 || height_bins > 4096 || sectors < 4 || sectors > 360 ||
      smoothing_passes < 0 || smoothing_passes > 10000 ||
      !(support_factor >= 1.1 && support_factor <= 10.0) ||
      !(wall_band >= 0.0 && wall_band < 1.0)) {
    return invalid_argument(
        "revolution warp: height_bins 8..4096, sectors 4..360, smoothing_passes 0..10000, "
        "support_factor 1.1..10, wall_band [0, 1)");
  }
  return {};
}

Result<RevolutionProfile> fit_revolution_profile(const geo::TriMesh& mesh,
                                                 const RevolutionWarpOptions& options) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (mesh.triangles.empty())
    return invalid_argument("revolution profile: the mesh has no triangles");
  for (const Vec3& v : mesh.positions) {
    if (!v.allFinite()) return invalid_argument("revolution profile: non-finite vertex");
  }
  const Eigen::AlignedBox3d box = geo::bounding_box(mesh);
  RevolutionProfile p;
  p.y_min = box.min().y();
  p.y_max = box.max().y();
  const double h = p.y_max - p.y_min;
  if (!(h > 1e-3)) return invalid_argument("revolution profile: the object is less than 1 mm tall");
  const int n = options.height_bins;
  std::vector<std::vector<Eigen::Vector2d>> sections(static_cast<std::size_t>(n));
  std::vector<double> cx, cz;
  for (int i = 0; i < n; ++i) {
    section_points(mesh, p.y_min + (i + 0.5) / n * h, &sections[static_cast<std::size_t>(i)]);
    Eigen::Vector2d c;
    if (fit_circle_center(sections[static_cast<std::size_t>(i)], &c)) {
      cx.push_back(c.x());
      cz.push_back(c.y());
    }
  }
  if (cx.size() < static_cast<std::size_t>(n / 4)) {
    return invalid_argument("revolution profile: no round horizontal sections on " +
                            std::to_string(n - cx.size()) + " of " + std::to_string(n) +
                            " heights; is the object a solid of revolution about +Y?");
  }
  p.axis_x = median(cx);
  p.axis_z = median(cz);
  const Eigen::Vector2d axis(p.axis_x, p.axis_z);
  // Outer radius per height: the largest section radius per angular sector, median over the
  // sectors that have any (a handle fills a few sectors and does not move the median).
  std::vector<double> radius(static_cast<std::size_t>(n), -1.0);
  std::vector<double> sector_max(static_cast<std::size_t>(options.sectors));
  int valid = 0;
  for (int i = 0; i < n; ++i) {
    std::fill(sector_max.begin(), sector_max.end(), -1.0);
    for (const Eigen::Vector2d& q : sections[static_cast<std::size_t>(i)]) {
      const Eigen::Vector2d d = q - axis;
      const double a = std::atan2(d.y(), d.x()) + std::numbers::pi;
      const auto s =
          std::min(static_cast<std::size_t>(a / (2 * std::numbers::pi) * options.sectors),
                   sector_max.size() - 1);
      sector_max[s] = std::max(sector_max[s], d.norm());
    }
    std::vector<double> filled;
    for (double m : sector_max) {
      if (m > 0) filled.push_back(m);
    }
    if (filled.size() * 4 >= sector_max.size()) {
      radius[static_cast<std::size_t>(i)] = median(filled);
      ++valid;
    }
  }
  if (valid * 4 < n) {
    return invalid_argument("revolution profile: sections surround the axis on only " +
                            std::to_string(valid) + " of " + std::to_string(n) +
                            " heights; is the object a solid of revolution about +Y?");
  }
  // Heights without a usable section take the linear interpolation of their neighbours.
  for (int i = 0; i < n; ++i) {
    if (radius[static_cast<std::size_t>(i)] > 0) continue;
    int lo = i - 1, hi = i + 1;
    while (lo >= 0 && radius[static_cast<std::size_t>(lo)] <= 0) --lo;
    while (hi < n && radius[static_cast<std::size_t>(hi)] <= 0) ++hi;
    if (lo < 0) {
      radius[static_cast<std::size_t>(i)] = radius[static_cast<std::size_t>(hi)];
    } else if (hi >= n) {
      radius[static_cast<std::size_t>(i)] = radius[static_cast<std::size_t>(lo)];
    } else {
      const double f = static_cast<double>(i - lo) / (hi - lo);
      radius[static_cast<std::size_t>(i)] =
          (1 - f) * radius[static_cast<std::size_t>(lo)] + f * radius[static_cast<std::size_t>(hi)];
    }
  }
  // Smoothing (RevolutionWarpOptions::smoothing_passes); it also evens out a coarse mesh's
  // section, a polygon whose vertices fall unevenly into sectors.
  for (int pass = 0; pass < options.smoothing_passes; ++pass) {
    std::vector<double> s = radius;
    for (int i = 0; i < n; ++i) {
      const double a = radius[static_cast<std::size_t>(std::max(i - 1, 0))];
      const double b = radius[static_cast<std::size_t>(std::min(i + 1, n - 1))];
      s[static_cast<std::size_t>(i)] =
          0.25 * a + 0.5 * radius[static_cast<std::size_t>(i)] + 0.25 * b;
    }
    radius = std::move(s);
  }
  const double floor_radius = 1e-3 * std::max(h, box.sizes().maxCoeff());
  for (double& r : radius) r = std::max(r, floor_radius);
  p.radius = std::move(radius);
  for (const Vec3& v : mesh.positions)
    p.max_radius = std::max(p.max_radius, (Eigen::Vector2d(v.x(), v.z()) - axis).norm());
  p.max_radius = std::max(p.max_radius, *std::max_element(p.radius.begin(), p.radius.end()));
  return p;
}

Result<RevolutionWarp> RevolutionWarp::fit(const geo::TriMesh& source, const geo::TriMesh& target,
                                           const RevolutionWarpOptions& options) {
  Result<RevolutionProfile> s = fit_revolution_profile(source, options);
  if (!s.ok()) return s.status().with_context("source");
  Result<RevolutionProfile> t = fit_revolution_profile(target, options);
  if (!t.ok()) return t.status().with_context("target");
  return RevolutionWarp(std::move(s).value(), std::move(t).value(), options);
}

RevolutionWarp::RevolutionWarp(RevolutionProfile source, RevolutionProfile target,
                               const RevolutionWarpOptions& options)
    : source_(std::move(source)), target_(std::move(target)), options_(options) {
  const double axis_shift =
      std::hypot(target_.axis_x - source_.axis_x, target_.axis_z - source_.axis_z);
  rf_ = std::max(
      options.support_factor * std::max(source_.max_radius, target_.max_radius + axis_shift),
      3.5 * axis_shift);
  rh_ = 2.0 * rf_;
  // g must increase on the margins too: below, from (y1min - m) to (y1min -> y2min), it does
  // when m > y1min - y2min; above when m > y2max - y1max. 1.5 times the mismatch plus a
  // quarter of the height keeps both slopes at 1/3 or more.
  const double h = std::max(source_.y_max - source_.y_min, target_.y_max - target_.y_min);
  margin_below_ = 1.5 * std::max(0.0, source_.y_min - target_.y_min) + 0.25 * h;
  margin_above_ = 1.5 * std::max(0.0, target_.y_max - source_.y_max) + 0.25 * h;
}

double RevolutionWarp::height_map(double y, double* weight) const {
  const double y1 = source_.y_min, y2 = source_.y_max;
  if (y <= y1 - margin_below_ || y >= y2 + margin_above_) {
    *weight = 0.0;
    return y;
  }
  if (y < y1) {
    const double a = (y - (y1 - margin_below_)) / margin_below_;
    *weight = a;
    return (y1 - margin_below_) + a * (target_.y_min - (y1 - margin_below_));
  }
  if (y > y2) {
    const double b = (y - y2) / margin_above_;
    *weight = 1.0 - b;
    return target_.y_max + b * (y2 + margin_above_ - target_.y_max);
  }
  *weight = 1.0;
  const double t = (y - y1) / (y2 - y1);
  return target_.y_min + t * (target_.y_max - target_.y_min);
}

Vec3 RevolutionWarp::operator()(const Vec3& p) const {
  double w = 0.0;
  const double g = height_map(p.y(), &w);
  if (w <= 0.0) return p;
  const double dx = p.x() - source_.axis_x, dz = p.z() - source_.axis_z;
  const double r = std::hypot(dx, dz);
  if (r >= rh_) return p;
  const double shift_x = w * (target_.axis_x - source_.axis_x),
               shift_z = w * (target_.axis_z - source_.axis_z);
  if (r >= rf_) {
    // Region B: radially the identity; the height map and the axis shift fade out.
    const double rho = (rh_ - r) / (rh_ - rf_);
    return Vec3(p.x() + rho * shift_x, p.y() + rho * (g - p.y()), p.z() + rho * shift_z);
  }
  // Region A: the profile's radial map at the full height map.
  const double t = std::clamp((p.y() - source_.y_min) / (source_.y_max - source_.y_min), 0.0, 1.0);
  const double rs = source_.at(t);
  const double rt = rs + w * (target_.at(t) - rs);
  // The radial map: the core [0, rs - b] scaled onto [0, rt - b], a band of width b under
  // the surface shifted (a thin wall in it keeps its thickness; b = 0 by default), the
  // outside [rs, Rf] onto [rt, Rf].
  const double band = options_.wall_band * std::min(rs, rt);
  double rr;
  if (r >= rs) {
    rr = rt + (r - rs) * (rf_ - rt) / (rf_ - rs);
  } else if (r >= rs - band) {
    rr = r + (rt - rs);
  } else {
    rr = r * (rt - band) / (rs - band);
  }
  const double scale = r > 0 ? rr / r : (rt - band) / (rs - band);
  return Vec3(source_.axis_x + scale * dx + shift_x, g, source_.axis_z + scale * dz + shift_z);
}

std::function<Vec3(const Vec3&)> RevolutionWarp::function() const {
  return [warp = *this](const Vec3& p) { return warp(p); };
}

}  // namespace hoi::pre
