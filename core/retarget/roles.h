#pragma once
/// \file
/// Roles: which skeleton joint plays each part of the body the energies name (SMPL-22's 22
/// joints, MANO-16's 16), the roles' own hierarchy (a bone is parent role → role), end
/// effectors (α = 10 in Ep) and per-role rotation limits.

#include <vector>

#include "core/body/joint_map.h"

namespace hoi::retarget {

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

}  // namespace hoi::retarget
