#include "preprocess/correspond.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <set>

#include "core/geometry/closest_point.h"
#include "core/geometry/self_intersection.h"
#include "preprocess/fidelity.h"

namespace hoi::pre {
namespace {

std::vector<Vec3> vertex_normals(const geo::TriMesh& m) {
  std::vector<Vec3> n(m.positions.size(), Vec3::Zero());
  for (const auto& t : m.triangles) {
    const Vec3& a = m.positions[static_cast<std::size_t>(t[0])];
    const Vec3 fn = (m.positions[static_cast<std::size_t>(t[1])] - a)
                        .cross(m.positions[static_cast<std::size_t>(t[2])] - a);
    for (std::int32_t v : t) n[static_cast<std::size_t>(v)] += fn;
  }
  for (Vec3& v : n) {
    const double l = v.norm();
    if (l > 0) v /= l;
  }
  return n;
}

int flipped(const geo::TriMesh& a, const geo::TriMesh& b) {
  return geo::count_flipped(a.positions, b.positions, a.triangles, /*count_degenerate=*/true);
}

/// Floor mode: source vertices on the floor stay on it, and those above it do not go below it
/// (projected onto y = 0). Vertices below the floor in the source are cut away by build-map, so
/// they stay free: projecting them too flattened a cleaned surface's underside into
/// overlapping triangles.
/// "On the floor" within build-map's snap (InteractionSpaceOptions::floor_snap_m, 1 µm): a
/// vertex the cut will call a floor vertex must be one here (ChairD -> stool lifted one 1 µm
/// above the floor by 29 cm, and build-map refused the pair).
void keep_floor(const geo::TriMesh& source, std::size_t i, Vec3* q) {
  constexpr double kOnFloor = 1e-6;
  const double y_source = source.positions[i].y();
  if (std::abs(y_source) <= kOnFloor || (y_source > 0.0 && q->y() < 0.0)) q->y() = 0.0;
}

/// Optimal-step NICP (Amberg, Romdhani and Vetter 2007; correspond.h) of `start` onto
/// `target`: one affine transform per vertex of `aligned` (the aligned O1', `source`'s
/// connectivity), solved for a decreasing stiffness. A step that would flip a triangle against
/// `aligned` or make the surface cross itself (pairs in `crossing_at_start` excepted) freezes
/// the vertices involved and is solved again, else shortened; a step that cannot be made valid
/// ends the iteration (summary->stopped_by_flip). Returns the last valid deformation and adds
/// to `summary`'s solves, frozen_vertices and shortened_steps.
Result<geo::TriMesh> optimal_step_nicp(
    const geo::TriMesh& source, const geo::TriMesh& aligned, geo::TriMesh start,
    const geo::TriMesh& target, const geo::TriangleTree& target_tree,
    const std::vector<Landmark>& landmarks,
    const std::set<std::pair<std::int32_t, std::int32_t>>& crossing_at_start,
    const CorrespondOptions& options, CorrespondSummary* local) {
  const std::vector<Vec3> target_face_normals = [&] {
    std::vector<Vec3> n;
    for (const auto& t : target.triangles) {
      const Vec3& a = target.positions[static_cast<std::size_t>(t[0])];
      n.push_back((target.positions[static_cast<std::size_t>(t[1])] - a)
                      .cross(target.positions[static_cast<std::size_t>(t[2])] - a)
                      .normalized());
    }
    return n;
  }();
  const double max_distance =
      options.max_match_distance * geo::bounding_box(target).diagonal().norm();
  const double min_cos = std::cos(options.max_normal_angle_deg * std::numbers::pi / 180.0);
  geo::TriMesh current = std::move(start);
  const int planned_iterations =
      static_cast<int>(options.stiffness.size()) * options.iterations_per_stiffness;
  int done_iterations = 0;
  const auto n = static_cast<Eigen::Index>(source.positions.size());
  std::set<std::pair<int, int>> edge_set;
  for (const auto& t : source.triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
      edge_set.insert({std::min(a, b), std::max(a, b)});
    }
  }
  // Landmarks attach to their nearest vertex of the aligned source.
  std::vector<std::pair<Eigen::Index, Vec3>> marks;
  for (const Landmark& l : landmarks) {
    const Vec3& p = l.source;
    Eigen::Index best = 0;
    double bd = 1e300;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = (source.positions[static_cast<std::size_t>(i)] - p).squaredNorm();
      if (d < bd) {
        bd = d;
        best = i;
      }
    }
    marks.emplace_back(best, l.target);
  }
  // Parts matched by function (CorrespondPart): which part each source vertex belongs to,
  // the target's part triangles (matched by nothing else) and trees over them, and points
  // spread over each target part with their normals (the backward matches).
  struct PartState {
    const CorrespondPart* part = nullptr;
    geo::TriangleTree target_tree;
    std::vector<std::int32_t> target_triangle;  // tree triangle -> target triangle
    std::vector<Vec3> samples, sample_normals;
    int source_vertices = 0;
  };
  std::vector<PartState> parts(options.parts.size());
  std::vector<int> part_of_vertex(source.positions.size(), -1);
  std::vector<char> target_in_part(target.triangles.size(), 0);
  for (std::size_t k = 0; k < options.parts.size(); ++k) {
    const CorrespondPart& part = options.parts[k];
    PartState& state = parts[k];
    state.part = &part;
    for (std::int32_t f : part.source_triangles) {
      for (std::int32_t v : source.triangles[static_cast<std::size_t>(f)]) {
        if (part_of_vertex[static_cast<std::size_t>(v)] < 0) {
          part_of_vertex[static_cast<std::size_t>(v)] = static_cast<int>(k);
          ++state.source_vertices;
        }
      }
    }
    if (part.target_triangles.empty()) continue;
    geo::TriMesh sub;
    sub.positions = target.positions;
    for (std::int32_t f : part.target_triangles) {
      sub.triangles.push_back(target.triangles[static_cast<std::size_t>(f)]);
      state.target_triangle.push_back(f);
      target_in_part[static_cast<std::size_t>(f)] = 1;
    }
    const int count = std::clamp(2 * state.source_vertices, 200, 4000);
    const geo::TriangleTree sub_tree(sub);
    state.samples = sample_surface(sub, count, 11 + static_cast<std::uint32_t>(k));
    for (const Vec3& q : state.samples) {
      const geo::ClosestPoint c = sub_tree.closest(q);
      state.sample_normals.push_back(target_face_normals[static_cast<std::size_t>(
          state.target_triangle[static_cast<std::size_t>(c.triangle)])]);
    }
    state.target_tree = geo::TriangleTree(std::move(sub));
  }
  // Each solve yields X (4n × 3, one transposed affine transform per vertex) from scratch,
  // acting on the aligned source; only the deformed positions carry over between solves.
  // The floor is kept after each step too (keep_floor); a projection that flips or intersects
  // freezes vertices like any other step.
  // Triangles a step would flip or make intersect: their vertices are frozen (pinned to where
  // they are) and the step is solved again, as the shrink does (shrink_wrap.h) — cleaned
  // surfaces have thin triangles and parts a few millimetres apart, where a global step
  // otherwise fails as a whole and ends the iteration at the start.
  auto bad_triangles = [&](const geo::TriMesh& m) {
    std::vector<std::size_t> bad;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      const auto& t = m.triangles[f];
      auto normal = [&](const geo::TriMesh& mm) {
        const Vec3& p = mm.positions[static_cast<std::size_t>(t[0])];
        return Vec3((mm.positions[static_cast<std::size_t>(t[1])] - p)
                        .cross(mm.positions[static_cast<std::size_t>(t[2])] - p));
      };
      if (normal(aligned).dot(normal(m)) <= 0.0) bad.push_back(f);
    }
    if (bad.empty()) {
      const int limit = 256 + static_cast<int>(crossing_at_start.size());
      for (const auto& [fa, fb] : geo::find_self_intersections(m, {.max_reported = limit})) {
        if (crossing_at_start.count(std::minmax(fa, fb)) != 0) continue;  // crossed from the start
        bad.push_back(static_cast<std::size_t>(fa));
        bad.push_back(static_cast<std::size_t>(fb));
      }
    }
    return bad;
  };
  std::vector<char> frozen(source.positions.size(), 0);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  for (double alpha : options.stiffness) {
    for (int it = 0; it < options.iterations_per_stiffness; ++it) {
      const std::vector<Vec3> normals = vertex_normals(current);
      // Matches of this iteration: closest points on O2', rejected when too far or when the
      // normals disagree.
      std::vector<std::pair<Eigen::Index, Vec3>> matches;
      std::vector<double> match_weights;
      for (Eigen::Index i = 0; i < n; ++i) {
        const Vec3& p = current.positions[static_cast<std::size_t>(i)];
        const Vec3& normal = normals[static_cast<std::size_t>(i)];
        const int k = part_of_vertex[static_cast<std::size_t>(i)];
        const geo::TriangleTree& tree =
            k >= 0 ? parts[static_cast<std::size_t>(k)].target_tree : target_tree;
        if (k >= 0 && tree.empty()) continue;  // a part with no counterpart: no match
        geo::ClosestPoint c;
        std::int32_t face = -1;
        if (options.match_facing) {
          c = tree.closest_facing(p, normal, min_cos);
          if (c.triangle < 0 || c.distance > max_distance) continue;
        } else {
          c = tree.closest(p);
          if (c.triangle < 0 || c.distance > max_distance) continue;
        }
        face = k >= 0 ? parts[static_cast<std::size_t>(k)]
                            .target_triangle[static_cast<std::size_t>(c.triangle)]
                      : c.triangle;
        if (!options.match_facing &&
            normal.dot(target_face_normals[static_cast<std::size_t>(face)]) < min_cos)
          continue;
        if (k < 0 && target_in_part[static_cast<std::size_t>(face)])
          continue;  // a part matches only its own
        matches.emplace_back(i, c.point);
        match_weights.push_back(k >= 0 ? parts[static_cast<std::size_t>(k)].part->weight : 1.0);
      }
      // Backward matches: each target part's points pull the closest point of the source
      // part (barycentric), so the part covers its counterpart.
      struct BackMatch {
        std::array<std::int32_t, 3> vertices;
        Vec3 weights;  // barycentric
        Vec3 target;
        double weight;
      };
      std::vector<BackMatch> back_matches;
      for (const PartState& state : parts) {
        if (state.samples.empty() || state.part->source_triangles.empty()) continue;
        geo::TriMesh sub;
        sub.positions = current.positions;
        for (std::int32_t f : state.part->source_triangles)
          sub.triangles.push_back(source.triangles[static_cast<std::size_t>(f)]);
        const geo::TriangleTree sub_tree(std::move(sub));
        const double w =
            state.part->weight * std::sqrt(static_cast<double>(std::max(state.source_vertices, 1)) /
                                           static_cast<double>(state.samples.size()));
        for (std::size_t j = 0; j < state.samples.size(); ++j) {
          const geo::ClosestPoint c = sub_tree.closest(state.samples[j]);
          if (c.triangle < 0 || c.distance > max_distance) continue;
          const auto& t = sub_tree.mesh().triangles[static_cast<std::size_t>(c.triangle)];
          const Vec3& a = current.positions[static_cast<std::size_t>(t[0])];
          const Vec3& b = current.positions[static_cast<std::size_t>(t[1])];
          const Vec3& d = current.positions[static_cast<std::size_t>(t[2])];
          const Vec3 fn = (b - a).cross(d - a);
          const double area2 = fn.squaredNorm();
          if (!(area2 > 0) || fn.normalized().dot(state.sample_normals[j]) < min_cos) continue;
          if (frozen[static_cast<std::size_t>(t[0])] || frozen[static_cast<std::size_t>(t[1])] ||
              frozen[static_cast<std::size_t>(t[2])])
            continue;
          const Vec3 wb((b - c.point).cross(d - c.point).dot(fn) / area2,
                        (d - c.point).cross(a - c.point).dot(fn) / area2, 0.0);
          back_matches.push_back(
              {t, Vec3(wb.x(), wb.y(), 1.0 - wb.x() - wb.y()), state.samples[j], w});
        }
      }
      bool accepted = false;
      geo::TriMesh next;
      for (int round = 0; round < 30 && !accepted; ++round) {
        std::vector<Eigen::Triplet<double>> trip;
        std::vector<Eigen::RowVector3d> rhs_rows;
        int row = 0;
        // Stiffness rows: α (X_i − X_j) G, four rows per edge.
        for (const auto& [a, b] : edge_set) {
          for (int k = 0; k < 4; ++k) {
            const double g = k == 3 ? options.gamma : 1.0;
            trip.emplace_back(row, 4 * a + k, alpha * g);
            trip.emplace_back(row, 4 * b + k, -alpha * g);
            rhs_rows.emplace_back(Eigen::RowVector3d::Zero());
            ++row;
          }
        }
        // Data rows: w_i (v_iᵀ X_i − u_i); a frozen vertex's u_i is where it is now, with the
        // landmark weight.
        auto data_row = [&](Eigen::Index i, const Vec3& u, double w) {
          const Vec3& v = aligned.positions[static_cast<std::size_t>(i)];
          for (int k = 0; k < 4; ++k) trip.emplace_back(row, 4 * i + k, w * (k < 3 ? v[k] : 1.0));
          rhs_rows.emplace_back(w * u.transpose());
          ++row;
        };
        for (std::size_t m = 0; m < matches.size(); ++m) {
          const auto& [i, u] = matches[m];
          if (!frozen[static_cast<std::size_t>(i)]) data_row(i, u, match_weights[m]);
        }
        for (const BackMatch& bm : back_matches) {
          if (frozen[static_cast<std::size_t>(bm.vertices[0])] ||
              frozen[static_cast<std::size_t>(bm.vertices[1])] ||
              frozen[static_cast<std::size_t>(bm.vertices[2])]) {
            continue;
          }
          for (int j = 0; j < 3; ++j) {
            const Eigen::Index i = bm.vertices[static_cast<std::size_t>(j)];
            const Vec3& v = aligned.positions[static_cast<std::size_t>(i)];
            for (int k = 0; k < 4; ++k)
              trip.emplace_back(row, 4 * i + k, bm.weight * bm.weights[j] * (k < 3 ? v[k] : 1.0));
          }
          rhs_rows.emplace_back(bm.weight * bm.target.transpose());
          ++row;
        }
        const double pin = std::max(options.landmark_weight, 10.0);
        for (Eigen::Index i = 0; i < n; ++i) {
          if (frozen[static_cast<std::size_t>(i)])
            data_row(i, current.positions[static_cast<std::size_t>(i)], pin);
        }
        for (const auto& [i, u] : marks) data_row(i, u, options.landmark_weight);
        Eigen::SparseMatrix<double> a(row, 4 * n);
        a.setFromTriplets(trip.begin(), trip.end());
        Eigen::MatrixXd b(row, 3);
        for (int r = 0; r < row; ++r) b.row(r) = rhs_rows[static_cast<std::size_t>(r)];
        const Eigen::SparseMatrix<double> ata = a.transpose() * a;
        solver.compute(ata);
        if (solver.info() != Eigen::Success)
          return internal_error("NICP: the normal equations could not be factored");
        const Eigen::MatrixXd x_new = solver.solve(a.transpose() * b);
        ++local->solves;
        if (!x_new.allFinite()) break;
        next = current;
        for (Eigen::Index i = 0; i < n; ++i) {
          const Vec3& v = aligned.positions[static_cast<std::size_t>(i)];
          Vec3& q = next.positions[static_cast<std::size_t>(i)];
          q = (v.homogeneous().transpose() * x_new.block<4, 3>(4 * i, 0)).transpose();
          if (options.floor) keep_floor(source, static_cast<std::size_t>(i), &q);
          // Frozen means frozen: the pin above keeps the neighbours consistent, this keeps a
          // thin triangle whose vertices all froze from flipping by the pin's slack. Since the
          // current surface is valid, every round either freezes a new vertex or succeeds.
          if (frozen[static_cast<std::size_t>(i)])
            q = current.positions[static_cast<std::size_t>(i)];
        }
        // The deformation must stay flip-free and free of self-intersections (O1'' is I2,
        // which TetGen meshes).
        const std::vector<std::size_t> bad = bad_triangles(next);
        if (bad.empty()) {
          accepted = true;
          break;
        }
        for (std::size_t f : bad) {
          for (std::int32_t v : source.triangles[f]) {
            local->frozen_vertices += frozen[static_cast<std::size_t>(v)] ? 0 : 1;
            frozen[static_cast<std::size_t>(v)] = 1;
          }
        }
      }
      // Last resort: a shorter step towards the last solution.
      for (double t = 0.5; !accepted && !next.positions.empty() && t >= 0.125; t *= 0.5) {
        geo::TriMesh shorter = current;
        for (std::size_t i = 0; i < shorter.positions.size(); ++i) {
          shorter.positions[i] += t * (next.positions[i] - current.positions[i]);
        }
        if (bad_triangles(shorter).empty()) {
          next = std::move(shorter);
          accepted = true;
          ++local->shortened_steps;
        }
      }
      if (options.progress) {
        char msg[96];
        std::snprintf(msg, sizeof msg, "NICP iteration %d/%d, stiffness %g", ++done_iterations,
                      planned_iterations, alpha);
        options.progress(0.1 + 0.9 * done_iterations / planned_iterations, msg);
      }
      if (!accepted) {
        local->stopped_by_flip = true;
        break;
      }
      current = std::move(next);
    }
    if (local->stopped_by_flip) break;
  }
  return current;
}

}  // namespace

Status CorrespondOptions::validate() const {
  if (stiffness.empty()) return invalid_argument("NICP needs at least one stiffness");
  for (double s : stiffness) {
    if (!(s > 0)) return invalid_argument("NICP stiffnesses must be positive");
  }
  if (iterations_per_stiffness < 1 || !(landmark_weight >= 0) || !(gamma > 0) ||
      !(max_match_distance > 0) || !(max_normal_angle_deg > 0 && max_normal_angle_deg <= 180)) {
    return invalid_argument("NICP options out of range");
  }
  if (alignment == Alignment::kRevolution && floor) {
    return invalid_argument(
        "NICP: the revolution alignment is for objects without a floor (floor mode off)");
  }
  HOI_RETURN_IF_ERROR(revolution.validate());
  return rigid.validate();
}

bool aligns_by_landmarks(std::size_t landmarks, bool floor) {
  return landmarks >= 3 || (floor && landmarks >= 2);
}

namespace {

// Floor mode with landmarks: x' = s_x x + t_x, z' = s_z z + t_z (least squares), and in y the
// scale s_y about the floor (least squares) up to the landmarks' mean height h, a shift above
// it: y' = s_y y below h, y - h + s_y h above (continuous and increasing, so no triangle
// flips). The legs stretch, what is above the seat moves up with it: a ChairA (seat 0.39 m)
// onto a stool (0.58 m) scaled the space above the seat by 1.5 otherwise, and the avatar's
// hips came out 4 cm higher above the stool than the person's above the chair.
geo::TriMesh floor_axis_fit(const geo::TriMesh& source, const std::vector<Landmark>& landmarks) {
  const double n = static_cast<double>(landmarks.size());
  Vec3 scale = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  Vec3 shift = Vec3::Zero();
  double yy = 0, yt = 0;
  for (const Landmark& l : landmarks) {
    yy += l.source.y() * l.source.y();
    yt += l.source.y() * l.target.y();
  }
  if (yy > 1e-8) scale.y() = yt / yy;
  for (int axis : {0, 2}) {
    double ms = 0, mt = 0;
    for (const Landmark& l : landmarks) {
      ms += l.source[axis] / n;
      mt += l.target[axis] / n;
    }
    double ss = 0, st = 0;
    for (const Landmark& l : landmarks) {
      ss += (l.source[axis] - ms) * (l.source[axis] - ms);
      st += (l.source[axis] - ms) * (l.target[axis] - mt);
    }
    // The landmarks must span the axis by a centimetre or more to fix its scale.
    if (ss > n * 1e-4 / 4 && st > 0) scale[axis] = st / ss;
    shift[axis] = mt;  // the scale is applied about the source mean below
  }
  double known = 0, count = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::isfinite(scale[axis])) {
      known += scale[axis];
      ++count;
    }
  }
  const double fallback = count > 0 ? known / count : 1.0;
  for (int axis = 0; axis < 3; ++axis) {
    if (!std::isfinite(scale[axis])) scale[axis] = fallback;
  }
  Vec3 mean_source = Vec3::Zero();
  for (const Landmark& l : landmarks) mean_source += l.source / n;
  const double knee = std::max(mean_source.y(), 0.0);
  geo::TriMesh out = source;
  for (Vec3& p : out.positions) {
    const double y = p.y() <= knee ? scale.y() * p.y() : p.y() - knee + scale.y() * knee;
    p = Vec3(shift.x() + scale.x() * (p.x() - mean_source.x()), y,
             shift.z() + scale.z() * (p.z() - mean_source.z()));
  }
  return out;
}

}  // namespace

geo::TriMesh initial_alignment(const geo::TriMesh& source, const geo::TriMesh& target,
                               const std::vector<Landmark>& landmarks, bool floor) {
  if (floor && landmarks.size() >= 2) return floor_axis_fit(source, landmarks);
  geo::TriMesh out = source;
  if (landmarks.size() >= 3) {
    Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(landmarks.size())),
        b(3, static_cast<Eigen::Index>(landmarks.size()));
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
      a.col(static_cast<Eigen::Index>(i)) = landmarks[i].source;
      b.col(static_cast<Eigen::Index>(i)) = landmarks[i].target;
    }
    const Eigen::Matrix4d t = Eigen::umeyama(a, b, true);
    for (Vec3& p : out.positions) p = (t * p.homogeneous()).head<3>();
    return out;
  }
  const Eigen::AlignedBox3d sb = geo::bounding_box(source), tb = geo::bounding_box(target);
  const Vec3 scale = tb.sizes().cwiseQuotient(sb.sizes().cwiseMax(1e-12));
  for (Vec3& p : out.positions) p = tb.min() + (p - sb.min()).cwiseProduct(scale);
  if (floor && sb.max().y() > 0.0 && tb.max().y() > 0.0) {
    const double sy = tb.max().y() / sb.max().y();
    for (std::size_t i = 0; i < out.positions.size(); ++i)
      out.positions[i].y() = sy * source.positions[i].y();
  }
  return out;
}

Result<geo::TriMesh> correspond(const geo::TriMesh& source, const geo::TriMesh& target,
                                const std::vector<Landmark>& landmarks,
                                const CorrespondOptions& options, CorrespondSummary* summary) {
  const auto t0 = std::chrono::steady_clock::now();
  HOI_RETURN_IF_ERROR(options.validate());
  HOI_RETURN_IF_ERROR(geo::check_closed_oriented_manifold(source).with_context("NICP source"));
  if (target.triangles.empty()) return invalid_argument("NICP target has no triangles");
  for (const CorrespondPart& part : options.parts) {
    if (!(part.weight > 0))
      return invalid_argument("NICP part " + part.name + ": weight must be positive");
    for (std::int32_t f : part.source_triangles) {
      if (f < 0 || static_cast<std::size_t>(f) >= source.triangles.size())
        return invalid_argument("NICP part " + part.name + ": source triangle out of range");
    }
    for (std::int32_t f : part.target_triangles) {
      if (f < 0 || static_cast<std::size_t>(f) >= target.triangles.size())
        return invalid_argument("NICP part " + part.name + ": target triangle out of range");
    }
  }
  CorrespondSummary local;
  const geo::TriangleTree target_tree(target);
  geo::TriMesh aligned;
  std::set<std::pair<std::int32_t, std::int32_t>> crossing_at_start;  // revolution alignment only
  if (options.alignment == CorrespondOptions::Alignment::kRevolution) {
    if (!landmarks.empty() && !options.nonrigid) {
      return invalid_argument(
          "NICP: landmarks need the non-rigid stage with the revolution alignment (they do not "
          "steer the warp); drop them or set correspond.nonrigid: true");
    }
    Result<RevolutionWarp> warp = RevolutionWarp::fit(source, target, options.revolution);
    if (!warp.ok()) return warp.status().with_context("NICP alignment");
    // The warp is one-to-one, but its chords are not: where it squeezes a thin wall or two
    // sheets of O1' nearly touch (the cleaned YCB mug's cavity wall meets a scanned pocket in
    // a crease), a coarse triangle may cut through its neighbour. Those pairs are kept, and
    // counted: the non-rigid stage only refuses new crossings, and build-map lets I's
    // vertices give way (surface slack), which a fold-free map must do to untangle them — a
    // fold-free map takes I1 to an embedded surface. Repairing them here was measured worse
    // on the mug -> wine glass: smoothing the warp's displacement around them (1400 vertices)
    // or taking a fraction of the warp per vertex both shear the mug's thin walls, and the
    // harmonic map then had 2800-8800 inverted tets instead of 330.
    aligned = source;
    for (Vec3& p : aligned.positions) p = (*warp)(p);
    for (const auto& [fa, fb] : geo::find_self_intersections(aligned, {.max_reported = 1 << 20})) {
      crossing_at_start.insert(std::minmax(fa, fb));
    }
    local.revolution_crossing_pairs = static_cast<int>(crossing_at_start.size());
    local.revolution = std::move(warp).value();
  } else {
    aligned = initial_alignment(source, target, landmarks, options.floor);
  }
  report_progress(options.progress, 0.0, "initial alignment");
  if (options.alignment == CorrespondOptions::Alignment::kBoundingBox &&
      !aligns_by_landmarks(landmarks.size(), options.floor) && options.rigid_icp) {
    RigidIcpOptions rigid = options.rigid;
    rigid.yaw_only = rigid.yaw_only || options.floor;
    HOI_ASSIGN_OR_RETURN(const Eigen::Isometry3d motion,
                         rigid_icp(aligned, target, rigid, &local.rigid));
    for (Vec3& p : aligned.positions) p = motion * p;
    local.rigid_ran = true;
    char msg[96];
    std::snprintf(msg, sizeof msg, "rigid ICP: turned %.2f deg, moved %.4f m",
                  local.rigid.angle_deg, local.rigid.translation_m);
    report_progress(options.progress, 0.1, msg);
  }
  // Floor mode: build-map cuts I1 at y = 0 and needs every kept vertex (source y >= 0) to stay
  // on or above the floor in I2, and source vertices on the floor to stay on it.
  geo::TriMesh current = aligned;
  if (options.floor) {
    for (std::size_t i = 0; i < current.positions.size(); ++i)
      keep_floor(source, i, &current.positions[i]);
  }
  if (options.nonrigid) {
    HOI_ASSIGN_OR_RETURN(current,
                         optimal_step_nicp(source, aligned, std::move(current), target, target_tree,
                                           landmarks, crossing_at_start, options, &local));
  }
  local.flipped_triangles = flipped(aligned, current);
  // The warp's own flips count too (a rigid or similarity alignment has none).
  if (local.revolution) local.flipped_triangles += flipped(source, aligned);
  geo::vertex_distance_stats(current, target_tree, &local.mean_residual_m, &local.max_residual_m);
  geo::vertex_distance_stats(target, geo::TriangleTree(current), &local.mean_back_residual_m,
                             &local.max_back_residual_m);
  for (const CorrespondPart& part : options.parts) {
    double mean = 0.0;
    if (!part.target_triangles.empty() && !part.source_triangles.empty()) {
      geo::TriMesh from, to;
      from.positions = target.positions;
      for (std::int32_t f : part.target_triangles)
        from.triangles.push_back(target.triangles[static_cast<std::size_t>(f)]);
      to.positions = current.positions;
      for (std::int32_t f : part.source_triangles)
        to.triangles.push_back(source.triangles[static_cast<std::size_t>(f)]);
      const geo::TriangleTree to_tree(std::move(to));
      const std::vector<Vec3> samples = sample_surface(from, 1000, 5);
      for (const Vec3& q : samples)
        mean += to_tree.closest(q).distance / static_cast<double>(samples.size());
    }
    local.parts.push_back({part.name, static_cast<int>(part.source_triangles.size()),
                           static_cast<int>(part.target_triangles.size()), mean});
  }
  local.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  report_progress(options.progress, 1.0,
                  local.stopped_by_flip ? "NICP stopped before a flip" : "NICP done");
  if (summary != nullptr) *summary = local;
  return current;
}

}  // namespace hoi::pre
