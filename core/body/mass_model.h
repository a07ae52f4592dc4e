#pragma once
/// \file
/// Segment masses and centres of mass for the balance term, from de Leva (1996), "Adjustments
/// to Zatsiorsky-Seluyanov's segment inertia parameters", J. Biomech. 29(9) (male values),
/// attached to SMPL-22 roles. Each segment runs from a role joint towards an end joint; its
/// centre of mass lies at a fraction of that bone.

#include <vector>

#include "core/body/joint_map.h"
#include "core/body/skeleton.h"

namespace hoi::body {

struct Segment {
  int joint = -1;              ///< skeleton joint where the segment starts
  int end_joint = -1;          ///< skeleton joint towards which it runs (== joint: a point mass)
  double mass_fraction = 0.0;  ///< of the whole body
  double com_fraction = 0.0;   ///< 0 at `joint`, 1 at `end_joint`
};

struct MassModel {
  std::vector<Segment> segments;
  double total_fraction = 0.0;  ///< sum of the segments present (1 when every role is mapped)
};

/// The de Leva segments whose roles the joint map provides.
MassModel smpl_mass_model(const Skeleton& skeleton, const JointMap& roles);

/// Centre of mass from joint positions (metres), normalised over the present segments.
Vec3 center_of_mass(const MassModel& model, const std::vector<Vec3>& joint_positions);

}  // namespace hoi::body
