// The one file that includes tetgen.h (AGPL-3.0). Keep it that way: hoi-serverd must never
// link this translation unit (enforced by cmake/LicenceFence.cmake).
#define TETLIBRARY
#include "preprocess/tetgen_mesher.h"

#include <tetgen.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace hoi::pre {
namespace {

std::string tetgen_error_text(int code) {
  switch (code) {
    case 1:
      return "out of memory";
    case 2:
      return "internal error (please report)";
    case 3:
      return "a self-intersection was detected in the input facets";
    case 4:
      return "a very small input feature size was detected (input too fine or nearly "
             "degenerate)";
    case 5:
      return "two very close input facets were detected";
    case 10:
      return "an input error was detected";
    default:
      return "error code " + std::to_string(code);
  }
}

}  // namespace

Status TetgenOptions::validate() const {
  if (!std::isfinite(radius_edge_ratio) || radius_edge_ratio < 0 ||
      (radius_edge_ratio > 0 && radius_edge_ratio < 1.1)) {
    return invalid_argument("radius_edge_ratio must be 0 (off) or >= 1.1");
  }
  if (!std::isfinite(min_dihedral_deg) || min_dihedral_deg < 0 || min_dihedral_deg > 30) {
    return invalid_argument("min_dihedral_deg must lie in [0, 30]");
  }
  if (!std::isfinite(max_volume_m3) || max_volume_m3 < 0) {
    return invalid_argument("max_volume_m3 must be >= 0");
  }
  return {};
}

std::string TetgenOptions::switches() const {
  // p: PLC input; z: zero-based indices; Q: quiet; Y: keep boundary facets as given.
  std::ostringstream s;
  s << "pzQ";
  if (preserve_boundary) s << "Y";
  if (radius_edge_ratio > 0) {
    s << "q" << radius_edge_ratio;
    if (min_dihedral_deg > 0) s << "/" << min_dihedral_deg;
  }
  if (max_volume_m3 > 0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "a%.9g", max_volume_m3);
    s << buf;
  }
  return s.str();
}

Result<TetgenResult> tetrahedralize(const Plc& plc, const TetgenOptions& options) {
  HOI_RETURN_IF_ERROR(options.validate());
  if (plc.points.size() < 4 || plc.facets.empty()) {
    return invalid_argument("the PLC needs at least 4 points and one facet");
  }
  // Validate everything before touching tetgenio: its destructor frees every facet, so a
  // half-filled facet list must never exist.
  for (std::size_t f = 0; f < plc.facets.size(); ++f) {
    if (plc.facets[f].empty())
      return invalid_argument("PLC facet " + std::to_string(f) + " is empty");
    for (const auto& poly : plc.facets[f]) {
      if (poly.empty())
        return invalid_argument("PLC facet " + std::to_string(f) + " has an empty polygon");
      for (std::int32_t idx : poly) {
        if (idx < 0 || static_cast<std::size_t>(idx) >= plc.points.size()) {
          return invalid_argument("PLC facet " + std::to_string(f) + " references point " +
                                  std::to_string(idx));
        }
      }
    }
  }
  for (const Vec3& p : plc.points) {
    if (!p.allFinite()) return invalid_argument("PLC has a non-finite point");
  }
  tetgenio in;
  tetgenio out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(plc.points.size());
  in.pointlist = new REAL[3 * plc.points.size()];
  for (std::size_t i = 0; i < plc.points.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      in.pointlist[3 * i + static_cast<std::size_t>(k)] = plc.points[i][k];
  }
  in.numberoffacets = static_cast<int>(plc.facets.size());
  in.facetlist = new tetgenio::facet[plc.facets.size()];
  for (std::size_t f = 0; f < plc.facets.size(); ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    tetgenio::init(&facet);
    const auto& polys = plc.facets[f];
    facet.numberofpolygons = static_cast<int>(polys.size());
    facet.polygonlist = new tetgenio::polygon[polys.size()];
    for (std::size_t p = 0; p < polys.size(); ++p) {
      tetgenio::polygon& poly = facet.polygonlist[p];
      tetgenio::init(&poly);
      poly.numberofvertices = static_cast<int>(polys[p].size());
      poly.vertexlist = new int[polys[p].size()];
      for (std::size_t v = 0; v < polys[p].size(); ++v) poly.vertexlist[v] = polys[p][v];
    }
  }
  TetgenResult result;
  result.switches = options.switches();
  std::string switches = result.switches;
  try {
    ::tetrahedralize(switches.data(), &in, &out);
  } catch (int code) {
    return failed_precondition("TetGen failed: " + tetgen_error_text(code));
  }
  if (out.numberoftetrahedra <= 0 || out.numberofcorners != 4) {
    return internal_error("TetGen produced no linear tetrahedra");
  }
  if (out.numberofpoints < in.numberofpoints) {
    return internal_error("TetGen dropped input points (duplicate input points?)");
  }
  result.mesh.positions.resize(static_cast<std::size_t>(out.numberofpoints));
  for (int i = 0; i < out.numberofpoints; ++i) {
    result.mesh.positions[static_cast<std::size_t>(i)] =
        Vec3(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
  }
  for (std::size_t i = 0; i < plc.points.size(); ++i) {
    if (result.mesh.positions[i] != plc.points[i]) {
      return internal_error("TetGen moved or reordered input point " + std::to_string(i));
    }
  }
  result.mesh.tets.resize(static_cast<std::size_t>(out.numberoftetrahedra));
  for (int t = 0; t < out.numberoftetrahedra; ++t) {
    auto& tet = result.mesh.tets[static_cast<std::size_t>(t)];
    for (int k = 0; k < 4; ++k) tet[static_cast<std::size_t>(k)] = out.tetrahedronlist[4 * t + k];
    // TetGen orients tets negatively by our (b-a)·((c-a)×(d-a)) convention; normalise.
    if (geo::signed_tet_volume(result.mesh, static_cast<std::size_t>(t)) < 0) {
      std::swap(tet[2], tet[3]);
    }
  }
  return result;
}

}  // namespace hoi::pre
