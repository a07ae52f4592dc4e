#pragma once
/// \file
/// Quality metrics of a retargeted motion (the metrics.json and frames.csv of hoi-retarget).
///
/// Every metric is computed from joint *positions* — the person's in the source object's
/// frame and the avatar's in the target object's frame — so the same code measures our
/// retargeting and the evaluation's baselines alike: the unretargeted motion ("copy": the
/// person's joints as they are, next to the target object) and the mapped joints without IK
/// ("no-ik": every joint sent through f_M, bone lengths not kept). Contacts and balance are
/// judged geometrically on each side (I1 and the floor for the person, I2 and the floor for
/// the avatar), not taken from the solver, so all methods are measured by one rule.
///
/// Not thread-safe; one per run.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/body/mass_model.h"
#include "core/body/skeleton.h"
#include "core/geometry/closest_point.h"
#include "core/retarget/retargeter.h"

namespace hoi::quality {

/// One frame's measurements (a row of frames.csv). Lengths in the unit named by the member.
struct FrameRecord {
  bool solved = true;
  double solve_ms = 0.0;  ///< time of the method for this frame (solver, map queries, or 0)
  int iterations = 0;
  /// Mean over the joints within the contact distance of I1 of |d(avatar, I2) − d(person, I1)|;
  /// NaN when no joint is in contact.
  double contact_error_cm = std::numeric_limits<double>::quiet_NaN();
  int contact_joints = 0;
  double pelvis_y_person_m = 0.0;  ///< height above the floor of the pelvis role joint
  double pelvis_y_avatar_m = 0.0;
  double bone_error_m = 0.0;    ///< max over bones of |length − rest length| this frame
  double penetration_cm = 0.0;  ///< deepest avatar role joint inside I2 (0: none)
  double raw_penetration_cm =
      0.0;                       ///< deepest avatar joint (any) inside the raw target (map's field)
  bool person_balanced = false;  ///< CoM projection inside the person's support polygon
  bool avatar_balanced = false;  ///< the same for the avatar (I2 and floor contacts)
};

class MotionQuality {
 public:
  /// `skeleton`, `roles` and `mass` (may be null: no balance) must outlive this object.
  /// `source_surface` is I1 and `target_surface` I2 (both null without a map: floor only).
  /// `floor_contacts`: whether y = 0 counts as a support and contact surface.
  MotionQuality(const body::Skeleton& skeleton, const retarget::RoleSet& roles,
                const body::MassModel* mass, const geo::TriMesh* source_surface,
                const geo::TriMesh* target_surface, double contact_distance_m, double frame_time_s,
                bool floor_contacts = true);

  /// One frame from joint positions (one per skeleton joint, metres). `targets` (may be null)
  /// are the solver's Ep targets per role, for the Ep residual. `stats` gives the solve's
  /// success and iterations; `method_ms` the time the method took for the frame.
  void add_frame(const std::vector<Vec3>& person, const std::vector<Vec3>& avatar,
                 const std::vector<Vec3>* targets, const retarget::FrameStats& stats,
                 double method_ms);
  /// The same from poses (forward kinematics first); method_ms = stats.solve_us / 1000.
  /// The raw target's distance field (the map's; null: not measured). Must outlive this object.
  void set_raw_target(const geo::DistanceGrid* field) { raw_target_ = field; }
  void add_frame(const body::Pose& person, const body::Pose& avatar,
                 const std::vector<Vec3>& targets, const retarget::FrameStats& stats);

  /// `method` is written as the "method" field ("ours", "copy", "no-ik").
  std::string json(const std::string& method = "ours") const;
  /// Header plus one row per frame: frame, solved, solve_ms, iterations, contact_error_cm,
  /// contact_joints, pelvis_y_person_m, pelvis_y_avatar_m, bone_error_m, penetration_cm,
  /// person_balanced, avatar_balanced ("nan" for a missing contact error).
  std::string frames_csv() const;
  const std::vector<FrameRecord>& records() const { return records_; }

  /// Whether the CoM of `positions` projects (x, z) inside the convex hull of the role joints
  /// within `contact_distance_m` of `surface` (may be null) or, with `floor`, of y = 0.
  /// Tolerance 1 mm. False when nothing is in contact or there is no mass model.
  static bool statically_balanced(const body::MassModel& mass, const retarget::RoleSet& roles,
                                  const std::vector<Vec3>& positions,
                                  const geo::TriangleTree* surface, bool floor,
                                  double contact_distance_m);

 private:
  const body::Skeleton& skeleton_;
  const retarget::RoleSet& roles_;
  const body::MassModel* mass_;
  geo::TriangleTree source_tree_, target_tree_;
  geo::TriMesh target_mesh_;
  double contact_distance_m_;
  double dt_;
  bool floor_contacts_;
  body::FkState fp_, fa_;
  std::vector<std::vector<Vec3>> avatar_history_, person_history_;  // last 3 frames
  std::vector<double> solve_ms_, contact_err_cm_, dir_err_deg_, penetration_cm_,
      raw_penetration_cm_;
  const geo::DistanceGrid* raw_target_ = nullptr;
  std::vector<double> ep_end_cm_, ep_contact_cm_, ep_other_cm_, slide_cm_, bone_err_frame_m_;
  std::vector<double> accel_avatar_, accel_person_;
  std::vector<Vec3> last_foot_;
  std::vector<bool> last_foot_contact_;
  std::vector<FrameRecord> records_;
  double iterations_ = 0, bone_error_m_ = 0;
  long frames_ = 0, balanced_source_ = 0, balanced_both_ = 0, failed_ = 0;
  long solver_balanced_source_ = 0, solver_balanced_both_ = 0;
};

}  // namespace hoi::quality
