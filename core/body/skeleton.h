#pragma once
/// \file
/// Skeleton: the immutable model of a body (joint names, parents in topological order, rest
/// offsets), separate from per-frame data (Pose) and per-solve workspaces, as in Pinocchio.
/// A joint's position is where it sits; its rotation turns its children. End sites (BVH)
/// are joints without channels.
///
/// Thread safety: immutable; share freely.

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/conventions.h"
#include "core/common/status.h"

namespace hoi::body {

class Skeleton {
 public:
  Skeleton() = default;

  /// `parents[i] < i` for every joint but joint 0, the root (parent -1). `offsets[i]`: the
  /// joint's position in its parent's frame at rest, metres. Names must be unique and
  /// non-empty. Fails with invalid_argument otherwise.
  static Result<Skeleton> create(std::vector<std::string> names, std::vector<int> parents,
                                 std::vector<Vec3> offsets, std::vector<bool> end_sites = {});

  int num_joints() const { return static_cast<int>(names_.size()); }
  const std::string& name(int j) const { return names_[static_cast<std::size_t>(j)]; }
  int parent(int j) const { return parents_[static_cast<std::size_t>(j)]; }
  const Vec3& offset(int j) const { return offsets_[static_cast<std::size_t>(j)]; }
  bool is_end_site(int j) const { return end_sites_[static_cast<std::size_t>(j)]; }
  const std::vector<int>& children(int j) const { return children_[static_cast<std::size_t>(j)]; }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<int>& parents() const { return parents_; }
  const std::vector<Vec3>& offsets() const { return offsets_; }

  /// Index of the joint called `name`, or -1.
  int find(std::string_view name) const;

  /// True when `ancestor` is `j` or lies on the path from `j` to the root.
  bool is_ancestor_or_self(int ancestor, int j) const;

  /// The same skeleton with every offset multiplied by `s`.
  Skeleton scaled(double s) const;

 private:
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<Vec3> offsets_;
  std::vector<bool> end_sites_;
  std::vector<std::vector<int>> children_;
};

/// One frame of a body: the root's position (metres, in the motion's or object's frame) and
/// every joint's rotation relative to its parent (the root's relative to that frame).
struct Pose {
  Vec3 root_position = Vec3::Zero();
  std::vector<Eigen::Quaterniond> local_rotations;

  /// A rest pose (identity rotations) for `skeleton`, root at its rest offset.
  static Pose rest(const Skeleton& skeleton);
};

/// World (frame) rotations and positions of every joint: the output of forward kinematics.
/// Sized once for a skeleton and reused, so FK allocates nothing.
struct FkState {
  std::vector<Mat3> rotations;
  std::vector<Vec3> positions;

  void resize(int num_joints) {
    rotations.resize(static_cast<std::size_t>(num_joints));
    positions.resize(static_cast<std::size_t>(num_joints));
  }
};

/// Forward kinematics: R_j = R_parent(j) · r_j, p_j = p_parent(j) + R_parent(j) · offset_j,
/// and p_root = pose.root_position. `state` must be sized for the skeleton.
void forward_kinematics(const Skeleton& skeleton, const Pose& pose, FkState* state);

}  // namespace hoi::body
