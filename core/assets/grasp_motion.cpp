#include "core/assets/grasp_motion.h"

#include <cmath>
#include <numbers>

#include "core/body/joint_map.h"
#include "core/geometry/closest_point.h"
#include "core/geometry/winding_number.h"

namespace hoi::assets {

GraspMotion make_grasp_motion(const geo::TriMesh& glass, const GraspParams& p) {
  GraspMotion out;
  body::Motion& m = out.motion;
  m.skeleton = body::mano_skeleton();
  m.frame_time_s = 1.0 / p.fps;
  const int nj = m.skeleton.num_joints();
  m.channels.assign(static_cast<std::size_t>(nj),
                    {body::Channel::kZrot, body::Channel::kXrot, body::Channel::kYrot});
  m.channels[0] = {body::Channel::kXpos, body::Channel::kYpos, body::Channel::kZpos,
                   body::Channel::kZrot, body::Channel::kXrot, body::Channel::kYrot};
  const geo::TriangleTree tree(glass);
  const Eigen::AlignedBox3d box = geo::bounding_box(glass);
  // The hand: fingers along +X, palm turned from -Y to -Z (a quarter turn about +X), so the
  // glass stands in front of the palm; fingers curl about the hand's local -Z.
  const Eigen::Quaterniond root_rotation(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitX()));
  body::FkState fk;
  fk.resize(nj);
  for (int f = 0; f < p.frames; ++f) {
    body::Pose pose = body::Pose::rest(m.skeleton);
    const double y = p.grasp_height_m + p.slide_m * std::sin(2 * std::numbers::pi * f / p.frames);
    // Radius of the glass at this height, from its surface.
    const geo::ClosestPoint side = tree.closest(Vec3(box.max().x() + 1.0, y, 0.0));
    const double radius = std::abs(side.point.x());
    pose.root_position = Vec3(-0.10, y, radius + p.palm_gap_m);
    pose.local_rotations[0] = root_rotation;
    std::uint8_t touching = 0;
    for (int finger = 0; finger < 5; ++finger) {
      const int base = 1 + 3 * finger;
      auto tip_distance = [&](double curl) {
        for (int k = 0; k < 3; ++k) {
          pose.local_rotations[static_cast<std::size_t>(base + k)] =
              Eigen::Quaterniond(Eigen::AngleAxisd(curl, -Vec3::UnitZ()));
        }
        body::forward_kinematics(m.skeleton, pose, &fk);
        // The tip is the last joint of the finger; signed: negative inside the glass.
        const Vec3& tip = fk.positions[static_cast<std::size_t>(base + 2)];
        const double d = tree.closest(tip).distance;
        return geo::winding_number(glass, tip) > 0.5 ? -d : d;
      };
      // First curl at which the tip reaches the surface: scan, then bisect.
      double lo = 0.0, hi = -1.0;
      for (double c = 0.0; c <= 1.4; c += 0.02) {
        if (tip_distance(c) <= 0.0) {
          hi = c;
          break;
        }
        lo = c;
      }
      if (hi < 0) {
        tip_distance(0.3);  // out of reach: a relaxed curl
        continue;
      }
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (tip_distance(mid) > 0.0 ? lo : hi) = mid;
      }
      tip_distance(hi);
      touching |= static_cast<std::uint8_t>(1u << finger);
    }
    m.frames.push_back(pose);
    out.touching.push_back(touching);
  }
  return out;
}

}  // namespace hoi::assets
