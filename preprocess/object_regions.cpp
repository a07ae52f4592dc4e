#include "preprocess/object_regions.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <string_view>
#include <unordered_set>

#include "core/geometry/closest_point.h"
#include "core/geometry/fast_winding_number.h"

namespace hoi::pre {
namespace {

struct Tri {
  std::int32_t index;
  Vec3 centroid;
  Vec3 normal;  // unit
  double area;
};

std::vector<Tri> triangles_of(const geo::TriMesh& m) {
  std::vector<Tri> out;
  out.reserve(m.triangles.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const Vec3& a = m.positions[static_cast<std::size_t>(t[0])];
    const Vec3& b = m.positions[static_cast<std::size_t>(t[1])];
    const Vec3& c = m.positions[static_cast<std::size_t>(t[2])];
    const Vec3 n = (b - a).cross(c - a);
    const double area = 0.5 * n.norm();
    if (!(area > 0)) continue;
    out.push_back({static_cast<std::int32_t>(f), (a + b + c) / 3.0, n / (2 * area), area});
  }
  return out;
}

// Area-weighted quantile of `values` (pairs of value, weight).
double weighted_quantile(std::vector<std::pair<double, double>> v, double q) {
  std::sort(v.begin(), v.end());
  double total = 0;
  for (const auto& [x, w] : v) total += w;
  double acc = 0;
  for (const auto& [x, w] : v) {
    acc += w;
    if (acc >= q * total) return x;
  }
  return v.empty() ? 0.0 : v.back().first;
}

Vec3 named_point(const ObjectRegion& region, std::string_view name) {
  for (const auto& [n, p] : region.points) {
    if (n == name) return p;
  }
  return Vec3::Zero();
}

// The candidates within `band` of their area-weighted median of `key` (a part's one face, not
// what else faces the same way nearby), with their area and area centroid.
struct Band {
  std::vector<Tri> tris;
  double area = 0.0;
  Vec3 centroid = Vec3::Zero();
};
template <typename Key>
Band median_band(const std::vector<Tri>& candidates, Key key, double band) {
  std::vector<std::pair<double, double>> values;
  for (const Tri& t : candidates) values.emplace_back(key(t), t.area);
  const double median = weighted_quantile(values, 0.5);
  Band out;
  for (const Tri& t : candidates) {
    if (std::abs(key(t) - median) > band) continue;
    out.tris.push_back(t);
    out.area += t.area;
    out.centroid += t.area * t.centroid;
  }
  if (out.area > 0) out.centroid /= out.area;
  return out;
}

// The raw surface as the part finders read it: its triangles, one winding number, the offset
// at which a face's two sides are probed.
struct Surface {
  explicit Surface(const geo::TriMesh& m)
      : raw(m),
        tris(triangles_of(m)),
        winding(m),
        eps(1e-3 * geo::bounding_box(m).diagonal().norm()) {}
  const geo::TriMesh& raw;
  std::vector<Tri> tris;
  geo::FastWindingNumber winding;
  double eps;
  /// Inside the object on both sides: a face of a soup's part buried in another.
  bool buried(const Tri& t) const {
    return winding(t.centroid + eps * t.normal) > 0.4 && winding(t.centroid - eps * t.normal) > 0.4;
  }
  /// The point `up` metres above the face is inside the object: something rests on it.
  bool covered(const Tri& t, double up) const { return winding(t.centroid + Vec3(0, up, 0)) > 0.4; }
};

Result<ObjectRegion> seat_top(const Surface& surface) {
  constexpr double kMinY = 0.2, kMaxY = 1.0, kBin = 0.02, kBand = 0.03, kCovered = 0.03;
  const double min_cos = std::cos(30.0 * std::numbers::pi / 180.0);
  const geo::TriMesh& raw = surface.raw;
  // Faces buried inside the object (a cushion's base under it) or covered (a back cushion
  // resting on the seat base hides the strip under it, AWS SofaB; a sofa's deck under its
  // seat cushions, Poly Haven sofa 03, is the largest upward area of all) are not the seat
  // anyone sits on: they are left out before the peak is looked for.
  std::vector<Tri> up;
  for (const Tri& t : surface.tris) {
    if (t.normal.y() < min_cos || t.centroid.y() < kMinY - kBand || t.centroid.y() > kMaxY + kBand)
      continue;
    if (surface.buried(t) || surface.covered(t, kCovered)) continue;
    up.push_back(t);
  }
  std::map<int, double> hist;
  for (const Tri& t : up) {
    if (t.centroid.y() >= kMinY && t.centroid.y() <= kMaxY)
      hist[static_cast<int>(std::floor(t.centroid.y() / kBin))] += t.area;
  }
  if (hist.empty()) {
    return invalid_argument(
        "kind: seat, but nothing on the object faces up between 0.2 and 1.0 m above the floor "
        "(is it placed on the floor, +Y up, in metres?)");
  }
  // The peak with its neighbours: a seat top spans a few centimetres of height (a dished seat).
  int best = hist.begin()->first;
  double best_area = -1;
  for (const auto& [bin, area] : hist) {
    const double around = area + (hist.count(bin - 1) ? hist[bin - 1] : 0.0) +
                          (hist.count(bin + 1) ? hist[bin + 1] : 0.0);
    if (around > best_area) {
      best_area = around;
      best = bin;
    }
  }
  const double peak_y = (best + 0.5) * kBin;
  ObjectRegion r;
  r.name = "seat";
  geo::TriMesh part;
  part.positions = raw.positions;
  for (const Tri& t : up) {
    if (std::abs(t.centroid.y() - peak_y) > kBand) continue;
    r.triangles.push_back(t.index);
    r.area_m2 += t.area;
    part.triangles.push_back(raw.triangles[static_cast<std::size_t>(t.index)]);
  }
  if (r.area_m2 < 0.01) {
    return invalid_argument(
        "kind: seat, but the largest upward-facing area at sitting height is only " +
        std::to_string(r.area_m2 * 1e4) + " cm² (at " + std::to_string(peak_y) +
        " m): no seat to sit on");
  }
  // Percentiles over points spread on the seat by area, not over triangle centroids (a seat
  // top of two triangles has its centroids a third of the way in).
  std::vector<std::pair<double, double>> xs, ys, zs;
  Vec3 centre = Vec3::Zero();
  const std::vector<Vec3> samples = sample_surface(part, 4000, 5);
  for (const Vec3& p : samples) {
    xs.emplace_back(p.x(), 1.0);
    ys.emplace_back(p.y(), 1.0);
    zs.emplace_back(p.z(), 1.0);
    centre += p;
  }
  centre /= static_cast<double>(samples.size());
  const double y = weighted_quantile(ys, 0.95);  // the top of the seat, not its mean
  const double front = weighted_quantile(zs, 0.95), back = weighted_quantile(zs, 0.05);
  const double left = weighted_quantile(xs, 0.95), right = weighted_quantile(xs, 0.05);
  r.points = {{"seat_center", Vec3(centre.x(), y, centre.z())},
              {"seat_front", Vec3(centre.x(), y, front)},
              {"seat_back", Vec3(centre.x(), y, back)},
              {"seat_left", Vec3(left, y, centre.z())},
              {"seat_right", Vec3(right, y, centre.z())}};
  return r;
}

std::optional<ObjectRegion> backrest(const Surface& surface, const ObjectRegion& seat) {
  constexpr double kAbove = 0.08, kTop = 0.8, kSide = 0.05, kDepthBand = 0.12, kMinArea = 0.01;
  const Vec3 centre = named_point(seat, "seat_center"), left = named_point(seat, "seat_left"),
             right = named_point(seat, "seat_right");
  const double cos_forward = std::cos(50.0 * std::numbers::pi / 180.0);
  const double max_up = std::sin(60.0 * std::numbers::pi / 180.0);
  std::vector<Tri> candidates;
  for (const Tri& t : surface.tris) {
    if (t.normal.z() < cos_forward || t.normal.y() > max_up) continue;
    if (t.centroid.y() < centre.y() + kAbove || t.centroid.y() > centre.y() + kTop) continue;
    if (t.centroid.z() >= centre.z() || t.centroid.x() > left.x() + kSide ||
        t.centroid.x() < right.x() - kSide)
      continue;
    if (!surface.buried(t)) candidates.push_back(t);
  }
  if (candidates.empty()) return std::nullopt;
  const Band band = median_band(
      candidates, [](const Tri& t) { return t.centroid.z(); }, kDepthBand);
  if (band.area < kMinArea) return std::nullopt;
  ObjectRegion r;
  r.name = "back";
  r.gated = false;
  for (const Tri& t : band.tris) r.triangles.push_back(t.index);
  r.area_m2 = band.area;
  r.points = {{"back_center", band.centroid}};
  return r;
}

// Armrest tops: upward faces 10-40 cm above the seat top, at or beyond the seat's sides, over
// its depth (10 cm either way), not buried or covered; the ±3 cm band around their
// area-weighted median height, with arm_left / arm_right (the area centroids of each side).
std::optional<ObjectRegion> armrests(const Surface& surface, const ObjectRegion& seat) {
  constexpr double kLow = 0.10, kHigh = 0.40, kInside = 0.03, kAlong = 0.10, kBand = 0.03,
                   kMinArea = 0.004;
  const Vec3 centre = named_point(seat, "seat_center"), left = named_point(seat, "seat_left"),
             right = named_point(seat, "seat_right"), front = named_point(seat, "seat_front"),
             back = named_point(seat, "seat_back");
  const double min_cos = std::cos(30.0 * std::numbers::pi / 180.0);
  std::vector<Tri> candidates;
  for (const Tri& t : surface.tris) {
    if (t.normal.y() < min_cos || t.centroid.y() < centre.y() + kLow ||
        t.centroid.y() > centre.y() + kHigh)
      continue;
    if (t.centroid.x() < left.x() - kInside && t.centroid.x() > right.x() + kInside)
      continue;  // over the seat
    if (t.centroid.z() > front.z() + kAlong || t.centroid.z() < back.z() - kAlong) continue;
    if (!surface.buried(t) && !surface.covered(t, 0.03)) candidates.push_back(t);
  }
  if (candidates.empty()) return std::nullopt;
  const Band band = median_band(
      candidates, [](const Tri& t) { return t.centroid.y(); }, kBand);
  ObjectRegion r;
  r.name = "arms";
  r.gated = false;
  r.area_m2 = band.area;
  double area[2] = {0, 0};
  Vec3 sum[2] = {Vec3::Zero(), Vec3::Zero()};
  for (const Tri& t : band.tris) {
    const int side = t.centroid.x() > centre.x() ? 0 : 1;
    r.triangles.push_back(t.index);
    area[side] += t.area;
    sum[side] += t.area * t.centroid;
  }
  if (area[0] >= kMinArea) r.points.emplace_back("arm_left", sum[0] / area[0]);
  if (area[1] >= kMinArea) r.points.emplace_back("arm_right", sum[1] / area[1]);
  if (r.points.empty()) return std::nullopt;
  return r;
}

// The top (rim) or the bottom (base) tenth of the height.
ObjectRegion end_band(const geo::TriMesh& raw, bool top_end) {
  const Eigen::AlignedBox3d box = geo::bounding_box(raw);
  const double top = box.max().y(), cut = top - 0.1 * box.sizes().y();
  const double bottom = box.min().y(), base_cut = bottom + 0.1 * box.sizes().y();
  ObjectRegion r;
  r.name = top_end ? "rim" : "base";
  r.gated = top_end;
  Vec3 centre = Vec3::Zero();
  for (const Tri& t : triangles_of(raw)) {
    if (top_end ? t.centroid.y() < cut : t.centroid.y() > base_cut) continue;
    r.triangles.push_back(t.index);
    r.area_m2 += t.area;
    centre += t.area * t.centroid;
  }
  if (r.area_m2 > 0) centre /= r.area_m2;
  if (top_end) {
    r.points = {{"rim_center", Vec3(centre.x(), top, centre.z())}};
  } else {
    r.points = {{"base_center", Vec3(centre.x(), bottom, centre.z())}};
  }
  return r;
}

}  // namespace

const char* to_string(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kSeat:
      return "seat";
    case ObjectKind::kBike:
      return "bike";
    case ObjectKind::kHandheld:
      return "handheld";
  }
  return "?";
}

geo::TriMesh refined_for_regions(const geo::TriMesh& raw, double max_edge_m) {
  geo::TriMesh out;
  out.positions = raw.positions;
  for (const auto& t : raw.triangles) {
    const Vec3 a = raw.positions[static_cast<std::size_t>(t[0])],
               b = raw.positions[static_cast<std::size_t>(t[1])],
               c = raw.positions[static_cast<std::size_t>(t[2])];
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int k = std::clamp(static_cast<int>(std::ceil(longest / max_edge_m)), 1, 64);
    if (k == 1) {
      out.triangles.push_back(t);
      continue;
    }
    // Grid points p(i, j) = a + (i (b - a) + j (c - a)) / k, i + j <= k.
    const auto first = static_cast<std::int32_t>(out.positions.size());
    auto index = [&](int i, int j) { return first + j * (k + 1) - j * (j - 1) / 2 + i; };
    for (int j = 0; j <= k; ++j) {
      for (int i = 0; i + j <= k; ++i) out.positions.push_back(a + (i * (b - a) + j * (c - a)) / k);
    }
    for (int j = 0; j < k; ++j) {
      for (int i = 0; i + j < k; ++i) {
        out.triangles.push_back({index(i, j), index(i + 1, j), index(i, j + 1)});
        if (i + j + 1 < k)
          out.triangles.push_back({index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)});
      }
    }
  }
  return out;
}

Result<std::vector<ObjectRegion>> find_regions(const geo::TriMesh& raw, ObjectKind kind) {
  std::vector<ObjectRegion> out;
  switch (kind) {
    case ObjectKind::kSeat: {
      const Surface surface(raw);
      HOI_ASSIGN_OR_RETURN(ObjectRegion seat, seat_top(surface));
      std::optional<ObjectRegion> back = backrest(surface, seat);
      std::optional<ObjectRegion> arms = armrests(surface, seat);
      out.push_back(std::move(seat));
      if (back) out.push_back(std::move(*back));
      if (arms) out.push_back(std::move(*arms));
      break;
    }
    case ObjectKind::kHandheld:
      out.push_back(end_band(raw, true));
      out.push_back(end_band(raw, false));
      break;
    case ObjectKind::kBike:
      break;
  }
  return out;
}

std::vector<std::int32_t> region_on_surface(const geo::TriMesh& raw, const ObjectRegion& region,
                                            const geo::TriMesh& surface, double max_distance_m) {
  std::vector<std::int32_t> out;
  if (region.triangles.empty()) return out;
  const std::unordered_set<std::int32_t> in_region(region.triangles.begin(),
                                                   region.triangles.end());
  const geo::TriangleTree raw_tree(raw);
  const double min_cos = std::cos(60.0 * std::numbers::pi / 180.0);
  const std::vector<Tri> raw_tris = triangles_of(raw);
  std::vector<Vec3> raw_normals(raw.triangles.size(), Vec3::Zero());
  for (const Tri& t : raw_tris) raw_normals[static_cast<std::size_t>(t.index)] = t.normal;
  for (const Tri& t : triangles_of(surface)) {
    const geo::ClosestPoint c = raw_tree.closest(t.centroid);
    if (c.triangle < 0 || c.distance > max_distance_m || in_region.count(c.triangle) == 0) continue;
    if (raw_normals[static_cast<std::size_t>(c.triangle)].dot(t.normal) < min_cos) continue;
    out.push_back(t.index);
  }
  return out;
}

RegionFidelity region_fidelity(const geo::TriMesh& raw, const ObjectRegion& region,
                               const geo::TriMesh& inner,
                               const std::vector<std::int32_t>* inner_part, int samples) {
  constexpr double kNearPart = 0.1;
  RegionFidelity f;
  f.region = region.name;
  geo::TriMesh part;
  if (region.triangles.empty()) {
    part = raw;
  } else {
    part.positions = raw.positions;
    for (std::int32_t t : region.triangles)
      part.triangles.push_back(raw.triangles[static_cast<std::size_t>(t)]);
  }
  std::vector<double> d;
  if (inner_part != nullptr && !inner_part->empty() && !region.triangles.empty()) {
    geo::TriMesh image;
    image.positions = inner.positions;
    for (std::int32_t t : *inner_part)
      image.triangles.push_back(inner.triangles[static_cast<std::size_t>(t)]);
    const geo::TriangleTree image_tree(image), part_tree(part);
    for (const Vec3& p : sample_surface(part, samples, 3))
      d.push_back(image_tree.closest(p).distance);
    f.raw_to_inner = summarize_distances(std::move(d));
    d.clear();
    for (const Vec3& p : sample_surface(image, samples, 4))
      d.push_back(part_tree.closest(p).distance);
    f.inner_to_raw = summarize_distances(std::move(d));
    return f;
  }
  const geo::TriangleTree inner_tree(inner), raw_tree(raw);
  for (const Vec3& p : sample_surface(part, samples, 3))
    d.push_back(inner_tree.closest(p).distance);
  f.raw_to_inner = summarize_distances(std::move(d));
  d.clear();
  std::unordered_set<std::int32_t> in_region(region.triangles.begin(), region.triangles.end());
  for (const Vec3& p : sample_surface(inner, 4 * samples, 4)) {
    const geo::ClosestPoint c = raw_tree.closest(p);
    // A part of I with no counterpart on this object (a chair's back over a backless
    // stool's seat) is not the part's fidelity; raw → inner catches an I that misses it.
    if (region.triangles.empty() || (in_region.count(c.triangle) && c.distance <= kNearPart))
      d.push_back(c.distance);
  }
  f.inner_to_raw = summarize_distances(std::move(d));
  return f;
}

}  // namespace hoi::pre
