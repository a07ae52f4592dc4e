#include "core/assets/glass_template.h"

#include <cmath>
#include <numbers>
#include <vector>

#include "core/geometry/self_intersection.h"

namespace hoi::assets {

Status GlassParams::validate() const {
  for (double v : {height_m, bottom_radius_m, top_radius_m, wall_thickness_m, base_thickness_m}) {
    if (!std::isfinite(v) || v <= 0) return invalid_argument("glass lengths must be positive");
  }
  if (wall_thickness_m * 2 >= std::min(bottom_radius_m, top_radius_m)) {
    return invalid_argument("wall_thickness_m must be under half the smaller radius");
  }
  if (base_thickness_m * 2 >= height_m) {
    return invalid_argument("base_thickness_m must be under half the height");
  }
  // The inner wall must stay inside the outer one at the cavity's floor (both are straight
  // lines, and at the rim they are wall_thickness_m apart).
  if ((bottom_radius_m - top_radius_m) * base_thickness_m / height_m >= 0.5 * wall_thickness_m) {
    return invalid_argument(
        "the glass tapers too fast for its wall: the inner wall would cross "
        "the outer one (reduce the taper or the base, or thicken the wall)");
  }
  return {};
}

Result<geo::TriMesh> make_glass(const GlassParams& p, const GlassTemplate& tmpl) {
  HOI_RETURN_IF_ERROR(p.validate());
  if (tmpl.segments < 6 || tmpl.wall_divisions < 1 || tmpl.base_divisions < 1) {
    return invalid_argument("glass template needs >= 6 segments and >= 1 division per part");
  }
  // Profile in the (r, y) half-plane, without the two poles at r = 0: outer bottom going
  // outwards, outer wall up, across the rim, inner wall down, inner bottom inwards.
  std::vector<std::pair<double, double>> profile;
  const int nb = tmpl.base_divisions;
  const int nw = tmpl.wall_divisions;
  const double rb = p.bottom_radius_m, rt = p.top_radius_m, wt = p.wall_thickness_m;
  for (int i = 1; i <= nb; ++i) profile.emplace_back(rb * i / nb, 0.0);
  for (int i = 1; i <= nw; ++i) {
    const double s = static_cast<double>(i) / nw;
    profile.emplace_back(rb + (rt - rb) * s, p.height_m * s);
  }
  const double rbi = rb - wt;  // inner radius at the cavity bottom
  const double rti = rt - wt;
  for (int i = 0; i <= nw; ++i) {
    const double s = static_cast<double>(i) / nw;
    profile.emplace_back(rti + (rbi - rti) * s, p.height_m + (p.base_thickness_m - p.height_m) * s);
  }
  for (int i = nb - 1; i >= 1; --i) profile.emplace_back(rbi * i / nb, p.base_thickness_m);

  geo::TriMesh mesh;
  const int ns = tmpl.segments;
  const auto ring_count = static_cast<std::int32_t>(profile.size());
  mesh.positions.emplace_back(0.0, 0.0, 0.0);  // outer pole
  for (const auto& [radius, y] : profile) {
    for (int s = 0; s < ns; ++s) {
      const double phi = 2.0 * std::numbers::pi * s / ns;
      mesh.positions.emplace_back(radius * std::cos(phi), y, radius * std::sin(phi));
    }
  }
  const auto inner_pole = static_cast<std::int32_t>(mesh.positions.size());
  mesh.positions.emplace_back(0.0, p.base_thickness_m, 0.0);
  auto ring_vertex = [&](std::int32_t ring, int s) {
    return 1 + ring * ns + static_cast<std::int32_t>((s % ns + ns) % ns);
  };
  // Orientation: with phi increasing from +x towards +z, a profile step outward along the
  // bottom and the ring step span a normal pointing to -y when ordered (pole, s+1, s).
  for (int s = 0; s < ns; ++s)
    mesh.triangles.push_back({0, ring_vertex(0, s + 1), ring_vertex(0, s)});
  for (std::int32_t k = 0; k + 1 < ring_count; ++k) {
    for (int s = 0; s < ns; ++s) {
      const std::int32_t a = ring_vertex(k, s), b = ring_vertex(k, s + 1);
      const std::int32_t c = ring_vertex(k + 1, s + 1), d = ring_vertex(k + 1, s);
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  }
  for (int s = 0; s < ns; ++s) {
    mesh.triangles.push_back(
        {inner_pole, ring_vertex(ring_count - 1, s), ring_vertex(ring_count - 1, s + 1)});
  }
  if (geo::signed_volume(mesh) < 0) {
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  }
  if (!geo::find_self_intersections(mesh, {.max_reported = 1}).empty()) {
    return invalid_argument("these glass parameters make a self-intersecting surface");
  }
  return mesh;
}

}  // namespace hoi::assets
