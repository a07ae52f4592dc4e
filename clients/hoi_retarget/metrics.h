#pragma once
// Quality metrics of a retargeted motion (the metrics.json of hoi-retarget).

#include <string>
#include <vector>

#include "core/body/skeleton.h"
#include "core/geometry/closest_point.h"
#include "core/retarget/retargeter.h"

namespace hoi::cli {

/// Accumulates per-frame measurements; person poses in the source object's frame, avatar
/// poses in the target object's frame.
class Metrics {
 public:
  Metrics(const body::Skeleton& skeleton, const retarget::RoleSet& roles,
          const geo::TriMesh* source_surface, const geo::TriMesh* target_surface,
          double contact_distance_m, double frame_time_s);

  void add_frame(const body::Pose& person, const body::Pose& avatar, const std::vector<Vec3>& targets,
                 const retarget::FrameStats& stats);
  std::string json() const;

 private:
  const body::Skeleton& skeleton_;
  const retarget::RoleSet& roles_;
  geo::TriangleTree source_tree_, target_tree_;
  geo::TriMesh target_mesh_;
  double contact_distance_m_;
  double dt_;
  body::FkState fp_, fa_;
  std::vector<std::vector<Vec3>> avatar_history_, person_history_;  // last 3 frames
  std::vector<double> solve_ms_, contact_err_cm_, dir_err_deg_, penetration_cm_;
  std::vector<double> ep_end_cm_, ep_contact_cm_, ep_other_cm_, slide_cm_;
  std::vector<double> accel_avatar_, accel_person_;
  std::vector<Vec3> last_foot_;
  std::vector<bool> last_foot_contact_;
  double iterations_ = 0, bone_error_m_ = 0;
  long frames_ = 0, balanced_source_ = 0, balanced_both_ = 0, failed_ = 0;
};

}  // namespace hoi::cli
