#include "preprocess/decimate.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModAspectRatioT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_map>

#include "core/geometry/self_intersection.h"

namespace hoi::pre {
namespace {
struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

// OpenMesh's quadric module that also refuses a collapse whose new triangles would cross a
// triangle of the surface that is not their neighbour (the test runs only for collapses the
// other modules and the quadric error bound allow: a third of the cost of a separate binary
// module, measured on sofa 03). The faces are kept in a uniform grid of cells (a
// face in every cell its bounding box touches; after a collapse the faces around the kept
// vertex are entered again for their new boxes, and a stale entry is filtered by the box
// test). OpenMesh computes a vertex's priority when its neighbourhood changes, not when the
// collapse happens, so a collapse may still meet a sheet that moved closer in between; the
// caller checks the result (decimate()).
template <class MeshT>
class ModQuadricNoCrossingT : public OpenMesh::Decimater::ModQuadricT<MeshT> {
 public:
  using Quadric = OpenMesh::Decimater::ModQuadricT<MeshT>;
  using Self = ModQuadricNoCrossingT<MeshT>;
  using Handle = OpenMesh::Decimater::ModHandleT<Self>;
  using CollapseInfo = typename Quadric::CollapseInfo;
  DECIMATER_MODNAME(QuadricNoCrossing)

  explicit ModQuadricNoCrossingT(MeshT& mesh) : Quadric(mesh), m_(mesh) {}

  void initialize() override {
    Quadric::initialize();
    MeshT& m = m_;
    Eigen::AlignedBox3d box;
    double edge_sum = 0.0;
    for (const auto& v : m.vertices()) box.extend(point(v));
    for (const auto& e : m.edges()) edge_sum += m.calc_edge_length(e);
    const double mean_edge = m.n_edges() > 0 ? edge_sum / static_cast<double>(m.n_edges()) : 1.0;
    tolerance_ = 1e-9 * box.diagonal().norm();
    cell_ = std::max(4.0 * mean_edge, box.diagonal().norm() / 256.0);
    origin_ = box.min();
    cells_.clear();
    stamp_.assign(m.n_faces(), 0);
    for (const auto& f : m.faces()) insert(f);
  }

  float collapse_priority(const CollapseInfo& ci) override {
    const float priority = Quadric::collapse_priority(ci);
    if (priority < 0.0F) return priority;
    return crosses(ci) ? static_cast<float>(Quadric::ILLEGAL_COLLAPSE) : priority;
  }

  void postprocess_collapse(const CollapseInfo& ci) override {
    Quadric::postprocess_collapse(ci);
    for (const auto& f : m_.vf_range(ci.v1)) insert(f);
  }

 private:
  // Whether the collapse's new triangles cross a triangle that is not one of them.
  bool crosses(const CollapseInfo& ci) {
    MeshT& m = m_;
    // The triangles around v0 after the collapse (v0 at p1), but fl and fr, which vanish.
    std::array<std::array<std::int32_t, 3>, 32> ids{};
    std::array<std::array<Vec3, 3>, 32> tris{};
    std::array<int, 32> faces{};
    std::size_t n = 0;
    for (const auto& f : m.vf_range(ci.v0)) {
      if (f == ci.fl || f == ci.fr) continue;
      if (n == ids.size()) return true;  // a vertex of valence > 32: refused
      std::size_t k = 0;
      for (const auto& v : m.fv_range(f)) {
        const auto w = v == ci.v0 ? ci.v1 : v;
        ids[n][k] = w.idx();
        tris[n][k] = v == ci.v0 ? to_vec(ci.p1) : point(w);
        ++k;
      }
      faces[n] = f.idx();
      ++n;
    }
    // One lookup for the whole fan; each face found is tested against the new triangles
    // whose boxes it touches.
    std::array<Eigen::AlignedBox3d, 32> boxes;
    Eigen::AlignedBox3d fan;
    for (std::size_t i = 0; i < n; ++i) {
      boxes[i].setEmpty();
      for (const Vec3& p : tris[i]) boxes[i].extend(p);
      boxes[i].min().array() -= tolerance_;
      boxes[i].max().array() += tolerance_;
      fan.extend(boxes[i]);
    }
    ++current_;
    bool crossed = false;
    visit(fan, [&](int g) {
      if (stamp_[static_cast<std::size_t>(g)] == current_) return false;
      stamp_[static_cast<std::size_t>(g)] = current_;
      const typename MeshT::FaceHandle fh(g);
      if (m.status(fh).deleted() || g == ci.fl.idx() || g == ci.fr.idx()) return false;
      for (std::size_t j = 0; j < n; ++j) {
        if (faces[j] == g) return false;  // one of the triangles that change
      }
      std::array<std::int32_t, 3> gid{};
      std::array<Vec3, 3> gp{};
      std::size_t k = 0;
      Eigen::AlignedBox3d gb;
      for (const auto& v : m.fv_range(fh)) {
        gid[k] = v.idx();
        gp[k] = point(v);
        gb.extend(gp[k]);
        ++k;
      }
      if (!gb.intersects(fan)) return false;
      for (std::size_t i = 0; i < n && !crossed; ++i) {
        crossed =
            gb.intersects(boxes[i]) && geo::triangles_cross(ids[i], tris[i], gid, gp, tolerance_);
      }
      return crossed;
    });
    return crossed;
  }

  struct Cell {
    std::vector<int> faces;
    std::size_t purge_at = 16;
  };

  static Vec3 to_vec(const typename MeshT::Point& p) { return {p[0], p[1], p[2]}; }
  Vec3 point(typename MeshT::VertexHandle v) const { return to_vec(m_.point(v)); }

  std::int64_t key(int x, int y, int z) const {
    return (static_cast<std::int64_t>(x) * 1048576 + y) * 1048576 + z;
  }

  std::array<int, 3> cell_of(const Vec3& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_.x()) / cell_)),
            static_cast<int>(std::floor((p.y() - origin_.y()) / cell_)),
            static_cast<int>(std::floor((p.z() - origin_.z()) / cell_))};
  }

  // Calls fn(face) for the faces entered in the cells `b` touches, until it returns true.
  template <typename Fn>
  void visit(const Eigen::AlignedBox3d& b, Fn&& fn) const {
    const auto lo = cell_of(b.min()), hi = cell_of(b.max());
    for (int x = lo[0]; x <= hi[0]; ++x) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        for (int z = lo[2]; z <= hi[2]; ++z) {
          const auto it = cells_.find(key(x, y, z));
          if (it == cells_.end()) continue;
          for (int f : it->second.faces) {
            if (fn(f)) return;
          }
        }
      }
    }
  }

  void insert(typename MeshT::FaceHandle f) {
    Eigen::AlignedBox3d b;
    for (const auto& v : m_.fv_range(f)) b.extend(point(v));
    const auto lo = cell_of(b.min()), hi = cell_of(b.max());
    for (int x = lo[0]; x <= hi[0]; ++x) {
      for (int y = lo[1]; y <= hi[1]; ++y) {
        for (int z = lo[2]; z <= hi[2]; ++z) {
          Cell& c = cells_[key(x, y, z)];
          c.faces.push_back(f.idx());
          if (c.faces.size() >= c.purge_at) purge(&c, {x, y, z});
        }
      }
    }
  }

  // Drops a cell's entries for deleted faces, faces that no longer touch it and repeats (every
  // collapse enters the faces around the kept vertex again), so that lookups stay short.
  void purge(Cell* c, const std::array<int, 3>& at) {
    Eigen::AlignedBox3d cell_box;
    cell_box.min() = origin_ + cell_ * Vec3(at[0], at[1], at[2]);
    cell_box.max() = cell_box.min() + Vec3::Constant(cell_);
    ++current_;
    std::size_t kept = 0;
    for (int g : c->faces) {
      if (stamp_[static_cast<std::size_t>(g)] == current_) continue;
      stamp_[static_cast<std::size_t>(g)] = current_;
      const typename MeshT::FaceHandle fh(g);
      if (m_.status(fh).deleted()) continue;
      Eigen::AlignedBox3d b;
      for (const auto& v : m_.fv_range(fh)) b.extend(point(v));
      if (!b.intersects(cell_box)) continue;
      c->faces[kept++] = g;
    }
    c->faces.resize(kept);
    c->purge_at = std::max<std::size_t>(16, 2 * kept);
  }

  MeshT& m_;
  double tolerance_ = 0.0;
  double cell_ = 1.0;
  Vec3 origin_ = Vec3::Zero();
  std::unordered_map<std::int64_t, Cell> cells_;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t current_ = 0;
};

// One OpenMesh decimation of `mesh` in which no vertex with locked[v] set is removed.
Result<geo::TriMesh> decimate_once(const geo::TriMesh& mesh, int target_vertices,
                                   double max_error_m, const std::vector<char>& locked,
                                   bool no_crossing) {
  OmMesh om;
  std::vector<OmMesh::VertexHandle> vh;
  vh.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions)
    vh.push_back(om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z())));
  for (const auto& t : mesh.triangles) {
    if (!om.add_face(vh[static_cast<std::size_t>(t[0])], vh[static_cast<std::size_t>(t[1])],
                     vh[static_cast<std::size_t>(t[2])])
             .is_valid()) {
      return invalid_argument("decimate: the surface is not manifold");
    }
  }
  om.request_vertex_status();
  for (std::size_t v = 0; v < locked.size(); ++v) {
    if (locked[v]) om.status(vh[v]).set_locked(true);
  }
  om.request_face_normals();
  om.update_face_normals();
  OpenMesh::Decimater::DecimaterT<OmMesh> decimater(om);
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  ModQuadricNoCrossingT<OmMesh>::Handle quadric_no_crossing;
  OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;
  OpenMesh::Decimater::ModAspectRatioT<OmMesh>::Handle aspect;
  if (no_crossing) {
    decimater.add(quadric_no_crossing);
  } else {
    decimater.add(quadric);
  }
  decimater.add(flipping);
  decimater.add(aspect);
  OpenMesh::Decimater::ModQuadricT<OmMesh>& q =
      no_crossing ? decimater.module(quadric_no_crossing) : decimater.module(quadric);
  if (max_error_m > 0) {
    // Binary for OpenMesh's own quadric (the decimater then finds it as the priority module
    // by its name, "Quadric"); ours stays the one non-binary module, which refuses the same.
    q.set_max_err(max_error_m * max_error_m, !no_crossing);
  } else {
    q.unset_max_err();
  }
  decimater.module(flipping).set_max_normal_deviation(45.0);
  decimater.module(aspect).set_aspect_ratio(12.0);
  decimater.module(aspect).set_binary(true);
  if (!decimater.initialize())
    return internal_error("decimate: OpenMesh decimater did not initialise");
  decimater.decimate_to(static_cast<std::size_t>(target_vertices));
  om.garbage_collection();
  geo::TriMesh out;
  out.positions.reserve(om.n_vertices());
  for (const auto& v : om.vertices()) {
    const auto& p = om.point(v);
    out.positions.emplace_back(p[0], p[1], p[2]);
  }
  for (const auto& f : om.faces()) {
    std::array<std::int32_t, 3> t{};
    int k = 0;
    for (const auto& v : om.fv_range(f)) t[static_cast<std::size_t>(k++)] = v.idx();
    out.triangles.push_back(t);
  }
  return out;
}

// Locks every vertex of `mesh` within `scale` times the bounding sphere of each of the
// result's triangles in `crossing` (centred on its centroid): the collapses that made those
// coarse triangles cannot happen again. Returns how many vertices were newly locked.
int lock_around(const geo::TriMesh& mesh, const geo::TriMesh& result,
                const std::vector<std::int32_t>& crossing, double scale,
                std::vector<char>* locked) {
  int added = 0;
  for (std::int32_t f : crossing) {
    const auto& t = result.triangles[static_cast<std::size_t>(f)];
    const Vec3 c = (result.positions[static_cast<std::size_t>(t[0])] +
                    result.positions[static_cast<std::size_t>(t[1])] +
                    result.positions[static_cast<std::size_t>(t[2])]) /
                   3.0;
    double r = 0.0;
    for (std::int32_t v : t)
      r = std::max(r, (result.positions[static_cast<std::size_t>(v)] - c).norm());
    const double r2 = scale * scale * r * r;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
      if (!(*locked)[v] && (mesh.positions[v] - c).squaredNorm() <= r2) {
        (*locked)[v] = 1;
        ++added;
      }
    }
  }
  return added;
}

}  // namespace

Result<geo::TriMesh> decimate(const geo::TriMesh& mesh, int target_vertices,
                              DecimateSummary* summary, double max_error_m) {
  const auto t0 = std::chrono::steady_clock::now();
  if (target_vertices < 8) return invalid_argument("target_vertices must be at least 8");
  HOI_RETURN_IF_ERROR(geo::check_closed_oriented_manifold(mesh).with_context("decimate"));
  DecimateSummary local;
  local.vertices_before = static_cast<int>(mesh.num_vertices());
  if (static_cast<int>(mesh.num_vertices()) <= target_vertices) {
    local.vertices_after = local.vertices_before;
    if (summary != nullptr) *summary = local;
    return mesh;
  }
  const int euler = geo::euler_characteristic(mesh);
  // Decimates `base` with the lock rounds; out, rounds, locked count in the summary.
  geo::TriMesh out;
  auto run = [&](const geo::TriMesh& base, int max_rounds, bool no_crossing) -> Status {
    std::vector<char> locked(base.positions.size(), 0);
    for (int round = 1;; ++round) {
      HOI_ASSIGN_OR_RETURN(out,
                           decimate_once(base, target_vertices, max_error_m, locked, no_crossing));
      ++local.rounds;
      HOI_RETURN_IF_ERROR(
          geo::check_closed_oriented_manifold(out).with_context("decimated surface"));
      if (geo::euler_characteristic(out) != euler)
        return internal_error("decimation changed the surface's topology");
      const auto hits = geo::find_self_intersections(out, {.max_reported = 100000});
      local.crossing_pairs = static_cast<int>(hits.size());
      local.locked_vertices = static_cast<int>(std::count(locked.begin(), locked.end(), 1));
      if (hits.empty()) return {};
      std::vector<std::int32_t> crossing;
      crossing.reserve(2 * hits.size());
      for (const auto& [a, b] : hits) {
        crossing.push_back(a);
        crossing.push_back(b);
      }
      std::sort(crossing.begin(), crossing.end());
      crossing.erase(std::unique(crossing.begin(), crossing.end()), crossing.end());
      if (round == max_rounds) return {};
      // Where everything around the crossings is locked already, the triangles that still
      // cross grew from their unlocked neighbours: lock farther out.
      int added = 0;
      for (double scale = 1.0; added == 0 && scale <= 16.0; scale *= 2.0)
        added = lock_around(base, out, crossing, scale, &locked);
      if (added == 0) return {};
    }
  };
  // The plain decimation first: most surfaces come out free of crossings, and then the result
  // is exactly OpenMesh's. Otherwise again with the quadric module that refuses crossing
  // collapses (and lock rounds for what its stale priorities let through), from the coarsest
  // plain intermediate decimation to a multiple of the target that is free of crossings (the
  // module's test is most of the cost: measured on Poly Haven sofa 03, 274K vertices, 10 s
  // plain, 50 s with the test from the input), else from the input. Each pass's quadrics
  // restart, so the error bound holds per pass (the shrink that follows pulls the surface back
  // onto the raw mesh).
  HOI_RETURN_IF_ERROR(run(mesh, 1, false));
  if (local.crossing_pairs > 0) {
    const int first_crossings = local.crossing_pairs;
    bool done = false;
    // The intermediates, finest first, each a plain decimation of the one before (fewer
    // vertices continue much the same collapse order, so this costs about one pass over the
    // input, not one per factor), as long as they stay free of crossings.
    std::vector<geo::TriMesh> clean_intermediates;
    clean_intermediates.reserve(kIntermediateFactors.size());
    for (auto it = kIntermediateFactors.rbegin(); it != kIntermediateFactors.rend(); ++it) {
      const int intermediate_target = *it * target_vertices;
      const geo::TriMesh& from = clean_intermediates.empty() ? mesh : clean_intermediates.back();
      if (static_cast<int>(from.num_vertices()) <= 2 * intermediate_target) continue;
      HOI_ASSIGN_OR_RETURN(geo::TriMesh intermediate,
                           decimate_once(from, intermediate_target, max_error_m, {}, false));
      ++local.rounds;
      if (!geo::find_self_intersections(intermediate, {.max_reported = 1}).empty()) break;
      clean_intermediates.push_back(std::move(intermediate));
    }
    // From the coarsest; where crossings remain, from the next finer one.
    for (auto it = clean_intermediates.rbegin(); it != clean_intermediates.rend() && !done; ++it) {
      HOI_RETURN_IF_ERROR(run(*it, kMaxDecimateRounds, true));
      done = local.crossing_pairs == 0;
    }
    if (!done) HOI_RETURN_IF_ERROR(run(mesh, kMaxDecimateRounds, true));
    if (local.crossing_pairs > 0) {
      return internal_error("decimate: the decimated surface intersects itself (" +
                            std::to_string(local.crossing_pairs) + " triangle pairs; " +
                            std::to_string(first_crossings) + " before " +
                            std::to_string(local.rounds) + " rounds of locking around them)");
    }
  }
  local.vertices_after = static_cast<int>(out.num_vertices());
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary != nullptr) *summary = local;
  return out;
}

}  // namespace hoi::pre
