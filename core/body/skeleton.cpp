#include "core/body/skeleton.h"

#include <unordered_set>

namespace hoi::body {

Result<Skeleton> Skeleton::create(std::vector<std::string> names, std::vector<int> parents,
                                  std::vector<Vec3> offsets, std::vector<bool> end_sites) {
  const std::size_t n = names.size();
  if (n == 0) return invalid_argument("a skeleton needs at least one joint");
  if (parents.size() != n || offsets.size() != n) {
    return invalid_argument("names, parents and offsets must have one entry per joint");
  }
  if (end_sites.empty()) end_sites.assign(n, false);
  if (end_sites.size() != n) return invalid_argument("end_sites must have one entry per joint");
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < n; ++i) {
    if (names[i].empty()) return invalid_argument("joint " + std::to_string(i) + " has no name");
    if (!seen.insert(names[i]).second)
      return invalid_argument("joint name '" + names[i] + "' is used twice");
    const int p = parents[i];
    if (i == 0 ? p != -1 : (p < 0 || p >= static_cast<int>(i))) {
      return invalid_argument("joint '" + names[i] + "' has parent " + std::to_string(p) +
                              "; parents must precede children and only joint 0 is the root");
    }
    if (!offsets[i].allFinite())
      return invalid_argument("joint '" + names[i] + "' has a non-finite offset");
  }
  Skeleton s;
  s.names_ = std::move(names);
  s.parents_ = std::move(parents);
  s.offsets_ = std::move(offsets);
  s.end_sites_ = std::move(end_sites);
  s.children_.resize(n);
  for (std::size_t i = 1; i < n; ++i)
    s.children_[static_cast<std::size_t>(s.parents_[i])].push_back(static_cast<int>(i));
  return s;
}

int Skeleton::find(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool Skeleton::is_ancestor_or_self(int ancestor, int j) const {
  while (j >= 0) {
    if (j == ancestor) return true;
    j = parents_[static_cast<std::size_t>(j)];
  }
  return false;
}

Skeleton Skeleton::scaled(double s) const {
  Skeleton out = *this;
  for (Vec3& o : out.offsets_) o *= s;
  return out;
}

Pose Pose::rest(const Skeleton& skeleton) {
  Pose p;
  p.root_position = skeleton.offset(0);
  p.local_rotations.assign(static_cast<std::size_t>(skeleton.num_joints()),
                           Eigen::Quaterniond::Identity());
  return p;
}

void forward_kinematics(const Skeleton& skeleton, const Pose& pose, FkState* state) {
  const int n = skeleton.num_joints();
  HOI_CHECK(static_cast<int>(state->positions.size()) == n &&
            static_cast<int>(pose.local_rotations.size()) == n);
  state->rotations[0] = pose.local_rotations[0].toRotationMatrix();
  state->positions[0] = pose.root_position;
  for (int j = 1; j < n; ++j) {
    const auto p = static_cast<std::size_t>(skeleton.parent(j));
    const auto i = static_cast<std::size_t>(j);
    state->positions[i] = state->positions[p] + state->rotations[p] * skeleton.offset(j);
    state->rotations[i] = state->rotations[p] * pose.local_rotations[i].toRotationMatrix();
  }
}

}  // namespace hoi::body
