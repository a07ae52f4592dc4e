#pragma once
/// \file
/// The follower of Kim et al. 2016 (Eq. 2): each frame the avatar moves the fraction w of the
/// way from its last output q̃ to the solved pose q*, q = q̃ + w (q* − q̃) — linearly on the
/// root position, by slerp on every joint rotation — so a solve that jumps (a contact switching
/// on) is followed smoothly. w = 1 outputs the solved pose.
///
/// Thread safety: a pure function; allocates only when `out` has fewer rotations than `solved`.

#include "core/body/skeleton.h"

namespace hoi::retarget {

/// `previous` and `solved` have the same number of rotations; w in (0, 1].
void follow(const body::Pose& previous, const body::Pose& solved, double w, body::Pose* out);

}  // namespace hoi::retarget
