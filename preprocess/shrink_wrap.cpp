#include "preprocess/shrink_wrap.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "core/geometry/closest_point.h"
#include "core/geometry/self_intersection.h"

namespace hoi::pre {
namespace {

std::vector<Vec3> face_normals(const geo::TriMesh& m) {
  std::vector<Vec3> n(m.triangles.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const Vec3& a = m.positions[static_cast<std::size_t>(t[0])];
    n[f] = (m.positions[static_cast<std::size_t>(t[1])] - a)
               .cross(m.positions[static_cast<std::size_t>(t[2])] - a);
  }
  return n;
}

}  // namespace

Status ShrinkOptions::validate() const {
  if (max_steps < 1 || !(stiffness_start > 0) || !(stiffness_end > 0) || !(converged_m >= 0) ||
      !(min_offset_m >= 0)) {
    return invalid_argument(
        "shrink: steps >= 1, positive stiffnesses, converged_m >= 0, min_offset_m >= 0");
  }
  return {};
}

Result<geo::TriMesh> shrink_wrap(const geo::TriMesh& surface, const geo::TriMesh& raw,
                                 const ShrinkOptions& options, ShrinkSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  HOI_RETURN_IF_ERROR(options.validate());
  HOI_RETURN_IF_ERROR(geo::check_closed_oriented_manifold(surface).with_context("shrink"));
  if (raw.triangles.empty()) return invalid_argument("shrink: the raw mesh has no triangles");
  const geo::TriangleTree tree(raw);
  const std::vector<Vec3> raw_normals = face_normals(raw);
  geo::TriMesh cur = surface;
  const auto nv = static_cast<Eigen::Index>(cur.positions.size());
  // Uniform graph Laplacian (edges of O').
  std::set<std::pair<int, int>> edges;
  for (const auto& t : cur.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  // Pairs of triangles sharing an edge, for the fold guard.
  std::vector<std::pair<std::size_t, std::size_t>> neighbours;
  {
    std::map<std::pair<int, int>, std::size_t> first;
    for (std::size_t f = 0; f < cur.triangles.size(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const int a = cur.triangles[f][static_cast<std::size_t>(k)],
                  b = cur.triangles[f][static_cast<std::size_t>((k + 1) % 3)];
        const auto [it, inserted] =
            first.emplace(std::make_pair(std::min(a, b), std::max(a, b)), f);
        if (!inserted) neighbours.emplace_back(it->second, f);
      }
    }
  }
  ShrinkSummary local;
  geo::vertex_distance_stats(cur, tree, &local.initial_mean_offset_m, &local.initial_max_offset_m);
  std::vector<Eigen::Triplet<double>> lap;
  lap.reserve(edges.size() * 4);
  for (const auto& [a, b] : edges) {
    lap.emplace_back(a, a, 1.0);
    lap.emplace_back(b, b, 1.0);
    lap.emplace_back(a, b, -1.0);
    lap.emplace_back(b, a, -1.0);
  }
  std::vector<double> shortest_edge(cur.positions.size(), std::numeric_limits<double>::infinity());
  for (const auto& [a, b] : edges) {
    const double l =
        (cur.positions[static_cast<std::size_t>(a)] - cur.positions[static_cast<std::size_t>(b)])
            .norm();
    shortest_edge[static_cast<std::size_t>(a)] =
        std::min(shortest_edge[static_cast<std::size_t>(a)], l);
    shortest_edge[static_cast<std::size_t>(b)] =
        std::min(shortest_edge[static_cast<std::size_t>(b)], l);
  }
  Eigen::SparseMatrix<double> laplacian(nv, nv);
  laplacian.setFromTriplets(lap.begin(), lap.end());
  Eigen::MatrixXd rhs(nv, 3);
  Eigen::VectorXd weight(nv);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  std::vector<char> frozen(cur.positions.size(), 0);
  std::vector<double> distance_now(cur.positions.size(), 0.0);
  for (int step = 0; step < options.max_steps; ++step) {
    const double s =
        options.max_steps > 1 ? static_cast<double>(step) / (options.max_steps - 1) : 1.0;
    const double alpha =
        options.stiffness_start * std::pow(options.stiffness_end / options.stiffness_start, s);
    // Vertex normals (area-weighted) for rejecting matches that pull a vertex outwards.
    std::vector<Vec3> vn(cur.positions.size(), Vec3::Zero());
    const std::vector<Vec3> fn = face_normals(cur);
    for (std::size_t f = 0; f < cur.triangles.size(); ++f) {
      for (std::int32_t v : cur.triangles[f]) vn[static_cast<std::size_t>(v)] += fn[f];
    }
    for (Eigen::Index i = 0; i < nv; ++i) {
      const Vec3& p = cur.positions[static_cast<std::size_t>(i)];
      const geo::ClosestPoint c = tree.closest(p);
      distance_now[static_cast<std::size_t>(i)] = c.distance;
      const Vec3 d = c.point - p;
      // A match counts when it lies inwards (against the outward normal) and the raw
      // triangle does not face the other way (incompatible normals: the far side of a thin
      // part).
      const bool inward = d.dot(vn[static_cast<std::size_t>(i)]) <= 0.0;
      const bool compatible = raw_normals[static_cast<std::size_t>(c.triangle)].dot(
                                  vn[static_cast<std::size_t>(i)]) >= 0.0;
      // Unmatched vertices are held in place weakly, so matched neighbours cannot drag them
      // far across a gap the offset had bridged.
      // Too far: over a hole of the raw mesh, where following the match would pull the
      // surface into the object.
      const bool near = c.distance <= 2.0 * local.initial_mean_offset_m;
      const bool matched = inward && compatible && near;
      weight[i] = matched ? 1.0 : 0.1;
      // Aim min_offset_m short of the closest point (held where it is already that close).
      const double reach = matched && c.distance > 0.0
                               ? std::max(0.0, 1.0 - options.min_offset_m / c.distance)
                               : 0.0;
      rhs.row(i) = matched ? Eigen::RowVector3d(reach * d.transpose()) : Eigen::RowVector3d::Zero();
    }
    Eigen::SparseMatrix<double> a = alpha * laplacian;
    for (Eigen::Index i = 0; i < nv; ++i) a.coeffRef(i, i) += weight[i] + 1e-9;
    solver.compute(a);
    if (solver.info() != Eigen::Success)
      return internal_error("shrink: the displacement system failed");
    Eigen::MatrixXd disp = solver.solve(rhs);
    // Small steps: no vertex moves more than a third of its shortest edge per step.
    for (Eigen::Index i = 0; i < nv; ++i) {
      const double len = disp.row(i).norm();
      const double limit = shortest_edge[static_cast<std::size_t>(i)] / 3.0;
      if (len > limit) disp.row(i) *= limit / len;
    }
    // Accept the step; vertices of triangles it would flip or make intersect are frozen
    // (they stay where the shrink had to stop) and the rest of the step is tried again.
    for (Eigen::Index i = 0; i < nv; ++i) {
      if (frozen[static_cast<std::size_t>(i)]) disp.row(i).setZero();
    }
    bool accepted = false;
    geo::TriMesh next = cur;
    for (int round = 0; round < 12 && !accepted; ++round) {
      for (Eigen::Index i = 0; i < nv; ++i) {
        next.positions[static_cast<std::size_t>(i)] =
            cur.positions[static_cast<std::size_t>(i)] + disp.row(i).transpose();
        // A shrink never takes a vertex farther from the raw surface (no drift over gaps).
        if (round == 0 && disp.row(i).squaredNorm() > 0 &&
            tree.closest(next.positions[static_cast<std::size_t>(i)]).distance >
                distance_now[static_cast<std::size_t>(i)] + 1e-12) {
          disp.row(i).setZero();
          next.positions[static_cast<std::size_t>(i)] = cur.positions[static_cast<std::size_t>(i)];
        }
      }
      const std::vector<Vec3> nn = face_normals(next);
      std::vector<std::size_t> bad;
      for (std::size_t f = 0; f < nn.size(); ++f) {
        if (nn[f].dot(fn[f]) <= 0.0) bad.push_back(f);
      }
      // A new fold: two neighbours turned more than 120 degrees against each other, a crease
      // the offset surface did not have. TetGen could not keep such a surface (a cleaned mug).
      constexpr double kFoldCos = -0.5;
      auto cosine = [](const Vec3& u, const Vec3& w) {
        return u.dot(w) / std::max(u.norm() * w.norm(), 1e-300);
      };
      for (const auto& [f, g] : neighbours) {
        if (cosine(nn[f], nn[g]) < kFoldCos && cosine(fn[f], fn[g]) >= kFoldCos) {
          bad.push_back(f);
          bad.push_back(g);
        }
      }
      if (bad.empty()) {
        for (const auto& [fa, fb] : geo::find_self_intersections(next, {.max_reported = 256})) {
          bad.push_back(static_cast<std::size_t>(fa));
          bad.push_back(static_cast<std::size_t>(fb));
        }
      }
      if (bad.empty()) {
        accepted = true;
        break;
      }
      local.stopped_by_guard = true;
      for (std::size_t f : bad) {
        for (std::int32_t v : cur.triangles[f]) {
          frozen[static_cast<std::size_t>(v)] = 1;
          disp.row(v).setZero();
        }
      }
    }
    ++local.steps;
    report_progress(
        options.progress, static_cast<double>(local.steps) / options.max_steps,
        "shrink step " + std::to_string(local.steps) + "/" + std::to_string(options.max_steps));
    if (!accepted) break;
    const double moved = disp.rowwise().norm().maxCoeff();
    cur = std::move(next);
    if (moved < options.converged_m) break;
  }
  geo::vertex_distance_stats(cur, tree, &local.mean_offset_m, &local.max_offset_m);
  report_progress(options.progress, 1.0, "shrink done");
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (summary != nullptr) *summary = local;
  return cur;
}

}  // namespace hoi::pre
