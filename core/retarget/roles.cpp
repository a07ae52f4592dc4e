#include "core/retarget/roles.h"

#include <numbers>

namespace hoi::retarget {

RoleSet smpl_roles(const body::JointMap& map) {
  RoleSet r;
  r.smpl = true;
  r.joint = map.role_to_joint;
  r.joint.resize(body::kSmplJoints, -1);
  for (int i = 0; i < body::kSmplJoints; ++i) {
    const auto role = static_cast<body::Smpl>(i);
    r.parent_role.push_back(body::smpl_parent(role));
    r.end_effector.push_back(body::smpl_is_end_effector(role));
    double limit = std::numbers::pi;
    switch (role) {
      case body::Smpl::kLeftKnee:
      case body::Smpl::kRightKnee:
      case body::Smpl::kLeftElbow:
      case body::Smpl::kRightElbow:
        limit = 160.0 * std::numbers::pi / 180.0;
        break;
      case body::Smpl::kSpine1:
      case body::Smpl::kSpine2:
      case body::Smpl::kSpine3:
        limit = 60.0 * std::numbers::pi / 180.0;
        break;
      case body::Smpl::kNeck:
      case body::Smpl::kHead:
        limit = 80.0 * std::numbers::pi / 180.0;
        break;
      default:
        break;
    }
    r.limit_rad.push_back(limit);
  }
  return r;
}

RoleSet mano_roles() {
  RoleSet r;
  for (int i = 0; i < body::kManoJoints; ++i) {
    r.joint.push_back(i);
    r.parent_role.push_back(body::mano_parent(i));
    r.end_effector.push_back(body::mano_is_end_effector(i));
    r.limit_rad.push_back(i == 0 ? std::numbers::pi : 110.0 * std::numbers::pi / 180.0);
  }
  return r;
}

}  // namespace hoi::retarget
