#include "core/retarget/options.h"

#include <cmath>

namespace hoi::retarget {

Status RetargetOptions::validate() const {
  for (double w : {weights.position, weights.direction, weights.smoothness, weights.balance,
                   end_effector_weight, other_weight, limit_weight, root_translation_smoothness,
                   balance_stiffness, penetration_weight}) {
    if (!std::isfinite(w) || w < 0)
      return invalid_argument("energy weights must be finite and >= 0");
  }
  if (!(weights.position > 0)) return invalid_argument("the position weight must be positive");
  if (!std::isfinite(contact_distance_m) || contact_distance_m < 0) {
    return invalid_argument("contact_distance_m must be >= 0");
  }
  if (!(follow > 0 && follow <= 1))
    return invalid_argument("follow (w of Eq. 2) must lie in (0, 1]");
  if (max_iterations < 1 || max_iterations > 1000)
    return invalid_argument("max_iterations must be 1..1000");
  if (!(max_distance_m > 0)) return invalid_argument("max_distance_m must be positive");
  if (!(length_unit_m > 0) || !std::isfinite(length_unit_m))
    return invalid_argument("length_unit_m must be positive");
  if (!std::isfinite(penetration_radius_m) || penetration_radius_m < 0 ||
      penetration_radius_m > 0.2) {
    return invalid_argument("penetration_radius_m must lie in [0, 0.2]");
  }
  if (!(capsule_radius_fraction >= 0 && capsule_radius_fraction <= 1)) {
    return invalid_argument("capsule_radius_fraction must lie in [0, 1]");
  }
  if (!(capsule_radius_max_m >= 0 && capsule_radius_max_m <= 0.3)) {
    return invalid_argument("capsule_radius_max_m must lie in [0, 0.3]");
  }
  HOI_RETURN_IF_ERROR(lm.validate());
  return posture.validate();
}

Status LmOptions::validate() const {
  for (double v : {initial_damping, gradient_tolerance, cost_tolerance, relative_decrease_tolerance,
                   step_tolerance}) {
    if (!std::isfinite(v) || v < 0)
      return invalid_argument("LM tolerances and damping must be finite and >= 0");
  }
  if (!(initial_damping > 0)) return invalid_argument("LM initial_damping must be positive");
  if (max_attempts < 1 || max_attempts > 100)
    return invalid_argument("LM max_attempts must be 1..100");
  if (!(min_diagonal > 0 && max_diagonal >= min_diagonal && std::isfinite(max_diagonal))) {
    return invalid_argument("LM diagonal bounds must satisfy 0 < min_diagonal <= max_diagonal");
  }
  return {};
}

}  // namespace hoi::retarget
