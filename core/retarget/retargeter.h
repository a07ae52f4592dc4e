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
/// Parameterization: 69 DoF for SMPL-22 (root translation + rotation, 3 per other role
/// joint). The solver re-linearizes at its current pose each iteration and updates rotations
/// multiplicatively, q ← exp(δ)·q, so it is free of gimbal lock and the Jacobians are
/// closed-form (-[p_k - p_j]× R_parent(j) for a joint position).
///
/// Why not ceres::TinySolver: its Update() forms JᵀJ with an aliasing product, which
/// allocates a temporary per iteration for dynamic sizes, and fixed sizes of ~200×69 exceed
/// Eigen's stack limit. This LM follows TinySolver's algorithm (Jacobi scaling, Nielsen's
/// damping update) but assembles JᵀJ block-sparsely from per-joint blocks, preallocated.
///
/// Thread safety: one Retargeter per performer; not to be shared across threads.

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "core/body/joint_map.h"
#include "core/body/mass_model.h"
#include "core/body/skeleton.h"
#include "core/geometry/closest_point.h"
#include "core/map/spatial_map.h"
#include "core/retarget/pair_model.h"
#include "core/retarget/posture.h"

namespace hoi::retarget {

/// λp, λd, λθ, λb of Eq. 3.
struct EnergyWeights {
  double position = 1.3;
  double direction = 1.0;
  double smoothness = 0.9;
  double balance = 1.5;
};
/// The paper's values.
inline constexpr EnergyWeights kChairWeights{1.3, 1.0, 0.9, 1.5};
inline constexpr EnergyWeights kBikeWeights{1.5, 0.9, 0.8, 0.8};
inline constexpr EnergyWeights kHandGlassWeights{2.5, 1.2, 1.0, 0.0};
/// The named presets (object kinds) are in core/retarget/preset.h.

enum class SmoothnessForm : std::uint8_t { kFollowPerson, kPaper };

/// Levenberg–Marquardt (TinySolver's algorithm: Marquardt's diagonal scaling, Nielsen's
/// damping update). The iteration count is RetargetOptions::max_iterations.
struct LmOptions {
  double initial_damping = 1e-4;  ///< μ at each frame's start (warm starts are near the optimum)
  int max_attempts = 12;          ///< damping increases per iteration before giving up
  double gradient_tolerance = 1e-10;  ///< stop at |Jᵀr|∞ below this
  double cost_tolerance = 1e-16;      ///< stop at ½Σr² below this
  double relative_decrease_tolerance =
      1e-9;                      ///< stop when a step lowers the cost by less (relative)
  double step_tolerance = 1e-9;  ///< stop when |δ| is below this
  double min_diagonal = 1e-6;    ///< JᵀJ's diagonal clamped into [min, max] for the scaling
  double max_diagonal = 1e32;

  Status validate() const;
};

struct RetargetOptions {
  EnergyWeights weights = kChairWeights;
  double end_effector_weight = 10.0;  ///< α for end effectors and contact joints (Eq. 4)
  double other_weight = 0.8;          ///< α otherwise
  /// A joint closer than this to the object surface I1 (or the floor) is in contact, metres.
  /// 0.12 m catches a seated pelvis (the hip joints sit ~9 cm above the seat) and ankles on
  /// the floor.
  double contact_distance_m = 0.12;
  bool floor_contacts = true;  ///< the floor y = 0 counts as a contact surface
  double follow = 1.0;         ///< w of Eq. 2; 1 turns the follower off
  SmoothnessForm smoothness = SmoothnessForm::kFollowPerson;
  double limit_weight = 10.0;
  double root_translation_smoothness = 1.0;  ///< Eθ weight of the root's translation per metre
  /// Eb is one term against one Ep term per joint; taken at face value, λb = 1.5 cannot hold
  /// the CoM over the support (in our leaning-pillar test it stayed 12 cm outside). Eb is
  /// therefore scaled by the frame's summed Ep weight Σ λp·α times this stiffness, which
  /// makes it the near-constraint the paper describes ("keep the avatar's CoM inside its
  /// support polygon"); λb keeps its role as the relative weight between presets.
  double balance_stiffness = 50.0;
  /// Unit of length inside Ep and Eb: residuals are (metres / length_unit_m), so at the
  /// default a 1 cm position error weighs like a 0.1 rad direction error. The paper does not
  /// state its units; in metres Ed (unit vectors) outweighs Ep and a seated avatar stops
  /// centimetres above a lower seat.
  double length_unit_m = 0.1;
  int max_iterations = 12;
  LmOptions lm;
  /// Input whose root lies farther than this from the object's origin is rejected, metres.
  double max_distance_m = 100.0;
  /// Where joints that touch nothing go (core/retarget/posture.h): they ride with the nearest
  /// contact-driven joints instead of following f_M, which fades with distance from the object.
  PostureOptions posture;
  /// Contacts on the raw surfaces (maps with distance fields, map.proto DistanceGrid): a joint
  /// in contact with the object keeps the person's distance to the raw source as its distance
  /// to the raw target, instead of its distance to the map's surface I2 — measured at the
  /// corresponding surface points (the I1 contact point and its I2 image), not to the nearest
  /// raw surface.
  bool raw_contacts = true;
  /// No penetration: every joint and points along each role bone (at 1/3 and 2/3) are held at least
  /// penetration_radius_m outside the raw target (a joint in contact, and its bone, only
  /// outside: its distance is the contact rule's) by a one-sided penalty of this weight (per
  /// sample, in Ep's units: 100 against a contact joint's λp·α = 13). 0 turns it off.
  double penetration_weight = 100.0;
  double penetration_radius_m = 0.005;

  Status validate() const;
};

/// Which skeleton joint plays each role, the roles' own hierarchy and end effectors.
struct RoleSet {
  std::vector<int> joint;        ///< per role: skeleton joint or -1
  std::vector<int> parent_role;  ///< per role: parent role or -1
  std::vector<bool> end_effector;
  std::vector<double> limit_rad;  ///< per role: rotation-angle limit (π = none)
  bool smpl = false;              ///< SMPL-22: enables the mass model (balance)
};
RoleSet smpl_roles(const body::JointMap& map);
/// MANO-16 roles for a skeleton whose joint i is role i (body::mano_skeleton()).
RoleSet mano_roles();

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
  const std::vector<Vec3>& targets() const { return targets_; }
  const std::vector<Vec3>& avatar_positions() const { return fk_.positions; }
  /// Last frame's constants of the energy, per role: Ep weight α and Ed's target direction.
  const std::vector<double>& position_weights() const { return alpha_; }
  const std::vector<Vec3>& direction_targets() const { return person_dirs_; }
  const std::vector<double>& direction_weights() const { return dir_weight_; }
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
  void accumulate(const Eigen::Vector3d& r, int rows, int nblocks);
  void position_blocks(const body::FkState& fk, int joint, double scale, int* nblocks);
  void apply_step(const Eigen::VectorXd& delta, const body::Pose& from, body::Pose* to) const;
  bool validate_input(const body::Pose& person) const;

  body::Skeleton skeleton_;
  RoleSet roles_;
  std::shared_ptr<const PairModel> model_;
  const map::SpatialMap* map_ = nullptr;               // model_'s, or null
  const geo::TriangleTree* source_surface_ = nullptr;  // I1 (model_'s)
  const geo::TriMesh* target_surface_ = nullptr;       // I2, same triangles as I1
  RetargetOptions options_;
  body::MassModel mass_;

  int num_dof_ = 0;
  std::vector<int> dof_of_joint_;                // column offset of a joint's rotation, or -1
  std::vector<std::vector<int>> dof_ancestors_;  // per joint: DoF joints that move it
  std::vector<double> bone_length_;              // per role: |p_r - p_parent_role| at rest
  std::vector<int> role_of_joint_;               // per joint: its role, or -1

  // Per-frame state, sized at creation (stored here so step() never allocates).
  body::FkState person_fk_, fk_, candidate_fk_;
  body::Pose pose_, candidate_, reference_;
  body::Pose person_prev_, solved_prev_, output_prev_;
  bool has_history_ = false;
  std::vector<Vec3> targets_;
  std::vector<geo::ClosestPoint> surface_hits_;  // per role: closest point on I1 this frame
  std::vector<std::uint8_t> contact_kind_;       // per role: 0 none, 1 object, 2 floor
  std::vector<map::Region> regions_;
  std::vector<std::int32_t> hints_;
  std::vector<double> alpha_;
  std::vector<Vec3> person_dirs_;
  PostureModel posture_;
  std::vector<double> strength_;    // per role: contact strength this frame (posture.h)
  std::vector<double> anchor_;      // per role: strength left after bridges
  std::vector<double> dir_weight_;  // per role: Ed weight factor of its bone
  std::vector<Vec3> role_person_;   // per role: the person's joint
  std::vector<Vec3> near_;          // per role: f_M / contact target before the posture
  std::vector<Eigen::Quaterniond> expected_;
  Vec3 expected_root_ = Vec3::Zero();
  std::vector<double> person_angle_;
  std::vector<Eigen::Vector2d> hull_points_, hull_;
  const geo::DistanceGrid* source_field_ = nullptr;  // raw source / target (from the map), or null
  const geo::DistanceGrid* target_field_ = nullptr;
  bool balance_active_ = false;
  double balance_scale_ = 0.0;  // Σ λp·α of this frame (see balance_stiffness)
  Eigen::MatrixXd h_, h_reg_;
  Eigen::VectorXd g_, delta_, scaling_, com_row_;
  Eigen::Matrix<double, 3, Eigen::Dynamic> jcom_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
  std::array<Block, 40> blocks_{};
  Counters counters_;
};

}  // namespace hoi::retarget
