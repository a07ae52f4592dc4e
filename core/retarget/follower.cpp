#include "core/retarget/follower.h"

namespace hoi::retarget {

void follow(const body::Pose& previous, const body::Pose& solved, double w, body::Pose* out) {
  out->root_position = previous.root_position + w * (solved.root_position - previous.root_position);
  out->local_rotations.resize(solved.local_rotations.size());
  for (std::size_t i = 0; i < solved.local_rotations.size(); ++i) {
    out->local_rotations[i] = previous.local_rotations[i].slerp(w, solved.local_rotations[i]);
  }
}

}  // namespace hoi::retarget
