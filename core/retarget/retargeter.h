#pragma once
/// \file
/// The online stage of Kim et al. 2016 (Sec. 3.2): each frame, map the person's joints
/// through f_M and solve for the avatar pose minimizing
///     λp·Ep + λd·Ed + λθ·Eθ + λb·Eb   (Eq. 3)
/// with Levenberg–Marquardt, then follow the solved pose smoothly (Eq. 2).
///
/// - Ep (Eq. 4): weighted squared distance of avatar joints to the mapped joints; weight α =
///   10 for end effectors and joints in contact, 0.8 otherwise.
/// - Ed (Eq. 5): each body part's direction (parent role joint → role joint) follows the
///   person's.
/// - Eθ (Eq. 6): smoothness. The paper pulls the avatar towards its previous pose, which
///   lags behind the person and breaks "identity in, identity out". The default form instead
///   asks the avatar's change of joint rotations since the last frame to equal the person's
///   (SmoothnessForm::kFollowPerson): where the map is the identity the person's own pose is
///   then the exact minimizer (zero residual in every term). kPaper keeps the paper's form.
/// - Eb (Eq. 7): when the person is statically balanced (ground projection of the CoM inside
///   the convex hull of the ground projections of contacts with floor and object), the squared
///   positive signed distance of the avatar's CoM projection to its support polygon (built
///   from the mapped contact joints); else zero.
/// - Contacts keep their distance (new relative to the paper): a joint in contact with the
///   object gets as its Ep target the point at the same offset from the corresponding surface
///   point of I2 (same triangle, same barycentrics, the offset turned with the triangle's
///   normal) instead of its f_M image, and a joint in contact with the floor keeps its height
///   above it. The harmonic map only approximately preserves distances near the surface (it
///   compresses the space under a lowered seat), which left a seated avatar ~1.5 cm off.
/// - Joint limits: a soft barrier on each joint's rotation angle beyond max(limit, the
///   person's own angle), so a limit never pulls a pose the person actually made.
///
/// The residuals are written once in energies.h (FrameEnergy: the frame's constants, set by
/// step()); evaluate() sums them and assembles each one's closed-form Jacobian from its
/// descriptor (add_jacobian). Balance's support polygons are in balance.h.
///
/// Parameterization: 69 DoF for SMPL-22 (root translation + rotation, 3 per other role
/// joint). The solver re-linearizes at its current pose each iteration and updates rotations
/// multiplicatively, q ← exp(δ)·q, so it is free of gimbal lock and the Jacobians are
/// closed-form (-[p_k - p_j]× R_parent(j) for a joint position).
///
/// Why not ceres::TinySolver: its Update() forms JᵀJ with an aliasing product, which
/// allocates a temporary per iteration for dynamic sizes, and fixed sizes of ~200×69 exceed
/// Eigen's stack limit. LmSolver (lm_solver.h) follows TinySolver's algorithm (Jacobi scaling,
/// Nielsen's damping update) on the JᵀJ this class assembles block-sparsely from per-joint
/// blocks, preallocated.
///
/// Thread safety: one Retargeter per performer; not to be shared across threads.

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>
#include <utility>
#include <vector>

#include "core/body/joint_map.h"
#include "core/body/mass_model.h"
#include "core/body/skeleton.h"
#include "core/geometry/closest_point.h"
#include "core/map/spatial_map.h"
#include "core/retarget/balance.h"
#include "core/retarget/contacts.h"
#include "core/retarget/energies.h"
#include "core/retarget/lm_solver.h"
#include "core/retarget/options.h"
#include "core/retarget/pair_model.h"
#include "core/retarget/posture.h"
#include "core/retarget/roles.h"

namespace hoi::retarget {

/// What one frame did; plain values, filled without allocation.
struct FrameStats {
  bool solved = false;
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  bool person_balanced = false;
  bool avatar_balanced = false;
  std::uint32_t contacts = 0;  ///< bit r: role r in contact (person, source side)
  double solve_us = 0.0;
};

class Retargeter {
 public:
  /// `skeleton` is the person's and the avatar's (the avatar has the person's size).
  /// `map` may be null: the identity map (I1 unknown: only floor contacts).
  static Result<std::unique_ptr<Retargeter>> create(body::Skeleton skeleton, RoleSet roles,
                                                    std::shared_ptr<const map::SpatialMap> map,
                                                    RetargetOptions options);
  /// The same on a pair's shared model (PairModel::create; one per loaded pair).
  static Result<std::unique_ptr<Retargeter>> create(body::Skeleton skeleton, RoleSet roles,
                                                    std::shared_ptr<const PairModel> model,
                                                    RetargetOptions options);

  /// One frame: the person's pose in the source object's frame → the avatar's pose in the
  /// target object's frame. Allocates nothing. Bad input (wrong joint count, non-finite or
  /// absurd values) returns invalid_argument and leaves the state untouched; a failed solve
  /// keeps the last good pose, counts it, and returns OK with stats.solved = false.
  Status step(const body::Pose& person, body::Pose* avatar, FrameStats* stats = nullptr);

  /// Forget the history (the next frame starts afresh).
  void reset();

  struct Counters {
    std::uint64_t frames = 0;
    std::uint64_t rejected_inputs = 0;
    std::uint64_t failed_solves = 0;
  };
  const Counters& counters() const { return counters_; }

  const body::Skeleton& skeleton() const { return skeleton_; }
  const RoleSet& roles() const { return roles_; }
  /// Last frame's person joint positions (source frame), mapped targets and the avatar's
  /// solved (pre-follower) joint positions (target frame), per skeleton joint / per role.
  const std::vector<Vec3>& person_positions() const { return person_fk_.positions; }
  const std::vector<Vec3>& targets() const { return energy_.targets; }
  const std::vector<Vec3>& avatar_positions() const { return fk_.positions; }
  /// Last frame's energy (energies.h): its constants per role (Ep weight α, Ed's target
  /// directions and weights, contact strengths), the person's clearances at the joints and at
  /// the two samples on each role bone (the penetration margins' source), the raw target's field
  /// (null: none), and the residuals, for diagnostics and the autodiff test.
  const FrameEnergy& energy() const { return energy_; }
  const std::vector<double>& position_weights() const { return energy_.alpha; }
  const std::vector<Vec3>& direction_targets() const { return energy_.directions; }
  const std::vector<double>& direction_weights() const { return energy_.dir_weight; }
  const std::vector<double>& contact_strengths() const { return energy_.strength; }
  const std::vector<double>& joint_clearances() const { return energy_.joint_clearance; }
  const std::vector<std::array<double, 2>>& bone_clearances() const {
    return energy_.bone_clearance;
  }
  const geo::DistanceGrid* target_field() const { return target_field_; }
  const body::MassModel& mass_model() const { return mass_; }

  /// Diagnostics and tests: for the frame of the last step(), the cost ½Σr² at `pose` and
  /// its gradient Jᵀr with respect to the solver's DoF (see num_dof()).
  double cost_and_gradient(const body::Pose& pose, Eigen::VectorXd* gradient);
  /// The manifold update the solver uses: root += δ[0..2], q_j ← exp(δ_j) q_j.
  void perturb(const Eigen::VectorXd& delta, const body::Pose& from, body::Pose* to) const {
    apply_step(delta, from, to);
  }
  int num_dof() const { return num_dof_; }

 private:
  Retargeter() = default;

  struct Block {  // one 3×3 (or 1×3 in row 0) Jacobian block at a DoF column offset
    int col;
    Eigen::Matrix3d j;
  };
  double evaluate(const body::Pose& pose, body::FkState* fk, bool with_jacobian);
  void add_jacobian(const body::FkState& fk, const Residual& d, const Vec3& res);
  void accumulate(const Eigen::Vector3d& r, int rows, int nblocks);
  void position_blocks(const body::FkState& fk, int joint, double scale, int* nblocks);
  void apply_step(const Eigen::VectorXd& delta, const body::Pose& from, body::Pose* to) const;
  bool validate_input(const body::Pose& person) const;

  // The LM solver's problem (lm_solver.h): the current point is pose_, the candidate
  // candidate_.
  friend class LmSolver;
  double linearize() { return evaluate(pose_, &fk_, true); }
  const Eigen::MatrixXd& hessian() const { return h_; }
  const Eigen::VectorXd& gradient() const { return g_; }
  double try_step(const Eigen::VectorXd& delta) {
    apply_step(delta, pose_, &candidate_);
    return evaluate(candidate_, &candidate_fk_, false);
  }
  void accept() { std::swap(pose_, candidate_); }

  body::Skeleton skeleton_;
  RoleSet roles_;
  std::shared_ptr<const PairModel> model_;
  const map::SpatialMap* map_ = nullptr;               // model_'s, or null
  const geo::TriangleTree* source_surface_ = nullptr;  // I1 (model_'s)
  const geo::TriMesh* target_surface_ = nullptr;       // I2, same triangles as I1
  RetargetOptions options_;
  body::MassModel mass_;

  int num_dof_ = 0;
  std::vector<std::vector<int>> dof_ancestors_;  // per joint: DoF joints that move it
  std::vector<double> joint_capsule_;            // per joint: capsule radius (m)
  std::vector<double> bone_capsule_;             // per role: its bone's capsule radius (m)

  // Per-frame state, sized at creation (stored here so step() never allocates).
  body::FkState person_fk_, fk_, candidate_fk_;
  body::Pose pose_, candidate_, reference_;
  body::Pose person_prev_, solved_prev_, output_prev_;
  bool has_history_ = false;
  std::vector<geo::ClosestPoint> surface_hits_;  // per role: closest point on I1 this frame
  std::vector<std::uint8_t> contact_kind_;       // per role: 0 none, 1 object, 2 floor
  std::vector<map::Region> regions_;
  std::vector<std::int32_t> hints_;
  PostureModel posture_;
  std::vector<double> anchor_;     // per role: strength left after bridges
  std::vector<Vec3> role_person_;  // per role: the person's joint
  std::vector<Vec3> near_;         // per role: f_M / contact target before the posture
  const geo::DistanceGrid* source_field_ = nullptr;  // raw source / target (from the map), or null
  const geo::DistanceGrid* target_field_ = nullptr;
  ContactSurfaces contact_surfaces_;                // I1, I2 and the fields, for contacts.h
  FrameEnergy energy_;                              // Eq. 3: its constants and residuals
  SupportPolygon person_support_, avatar_support_;  // balance.h
  Eigen::MatrixXd h_;
  Eigen::VectorXd g_, scaling_, com_row_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> jcom_;
  LmSolver lm_solver_{0};
  std::array<Block, 40> blocks_{};
  Counters counters_;
};

}  // namespace hoi::retarget
