#include "core/assets/sit_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/body/joint_map.h"

namespace hoi::assets {
namespace {

using body::Smpl;

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

Eigen::Quaterniond rot_x(double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitX()));
}
Eigen::Quaterniond rot_z(double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitZ()));
}

// Angle about +x that turns direction -Y towards (dy, dz) in the y-z plane.
double sagittal_angle(double dy, double dz) { return std::atan2(-dz, -dy); }

}  // namespace

body::Motion empty_smpl_motion(double body_height_m, double fps) {
  body::Motion m;
  m.skeleton = body::smpl_skeleton(body_height_m);
  m.frame_time_s = 1.0 / fps;
  m.channels.assign(static_cast<std::size_t>(m.skeleton.num_joints()),
                    {body::Channel::kZrot, body::Channel::kXrot, body::Channel::kYrot});
  m.channels[0] = {body::Channel::kXpos, body::Channel::kYpos, body::Channel::kZpos,
                   body::Channel::kZrot, body::Channel::kXrot, body::Channel::kYrot};
  return m;
}

body::Motion make_sit_down_motion(const SitDownParams& p) {
  body::Motion m = empty_smpl_motion(p.body_height_m, p.fps);
  const body::Skeleton& s = m.skeleton;
  auto idx = [](Smpl j) { return static_cast<std::size_t>(j); };
  const Vec3 hip_l = s.offset(static_cast<int>(Smpl::kLeftHip));
  const Vec3 knee_off = s.offset(static_cast<int>(Smpl::kLeftKnee));
  const Vec3 ankle_off = s.offset(static_cast<int>(Smpl::kLeftAnkle));
  const double l1 = knee_off.norm();
  const double l2 = ankle_off.norm();
  const double a_thigh0 = sagittal_angle(knee_off.y(), knee_off.z());
  const double a_shank0 = sagittal_angle(ankle_off.y(), ankle_off.z());
  // Standing: ankles under the hips, legs nearly straight; seated: hips on the seat.
  const double ankle_y = 0.08 * p.body_height_m / 1.75;
  const double stand_hip_y = ankle_y + 0.985 * (l1 + l2);
  // Standing, the hips sit a little in front of the ankles, so the centre of mass falls
  // between ankles and toes (inside the support polygon of those joints).
  const Vec3 stand_pelvis(0.0, stand_hip_y - hip_l.y(), p.feet_z_m + 0.05);
  const Vec3 seated_pelvis(0.0, p.seat_height_m + p.hip_above_seat_m - hip_l.y(), p.seat_z_m);
  const int total = p.stand_frames + p.descend_frames + p.seated_frames;
  for (int f = 0; f < total; ++f) {
    const double t = (f - p.stand_frames) / static_cast<double>(std::max(1, p.descend_frames));
    const double sdown = smoothstep(t);
    body::Pose pose = body::Pose::rest(s);
    // The pelvis travels back first, then down (a person lowers once over the seat).
    const double back = smoothstep(t * 1.4);
    pose.root_position =
        Vec3(0.0, stand_pelvis.y() + sdown * (seated_pelvis.y() - stand_pelvis.y()),
             stand_pelvis.z() + back * (seated_pelvis.z() - stand_pelvis.z()));
    // Torso leans forward mid-descent (up to 30°), upright when seated.
    const double lean = 0.52 * std::sin(std::numbers::pi * std::clamp(t, 0.0, 1.0));
    pose.local_rotations[idx(Smpl::kSpine1)] = rot_x(0.5 * lean);
    pose.local_rotations[idx(Smpl::kSpine2)] = rot_x(0.3 * lean);
    pose.local_rotations[idx(Smpl::kSpine3)] = rot_x(0.2 * lean);
    pose.local_rotations[idx(Smpl::kNeck)] = rot_x(-0.3 * lean);
    // Arms down at the sides, elbows slightly bent, forward while leaning.
    pose.local_rotations[idx(Smpl::kLeftShoulder)] = rot_x(-0.6 * lean) * rot_z(-1.35);
    pose.local_rotations[idx(Smpl::kRightShoulder)] = rot_x(-0.6 * lean) * rot_z(1.35);
    pose.local_rotations[idx(Smpl::kLeftElbow)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + 0.6 * sdown, Vec3::UnitY()));
    pose.local_rotations[idx(Smpl::kRightElbow)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(-0.3 - 0.6 * sdown, Vec3::UnitY()));
    // Legs: planar two-bone IK from the hip joint to the planted ankle, feet flat.
    for (int side = 0; side < 2; ++side) {
      const Smpl hip = side == 0 ? Smpl::kLeftHip : Smpl::kRightHip;
      const Smpl knee = side == 0 ? Smpl::kLeftKnee : Smpl::kRightKnee;
      const Smpl ankle = side == 0 ? Smpl::kLeftAnkle : Smpl::kRightAnkle;
      const Vec3 h = pose.root_position + s.offset(static_cast<int>(hip));
      const Vec3 a(h.x(), ankle_y, p.feet_z_m);
      const double dy = a.y() - h.y();
      const double dz = a.z() - h.z();
      const double d = std::min(std::hypot(dy, dz), 0.9999 * (l1 + l2));
      // Knee bends forward: the thigh turns from the hip-ankle line by the law of cosines.
      const double to_ankle = sagittal_angle(dy, dz);
      const double inner =
          std::acos(std::clamp((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d), -1.0, 1.0));
      const double a_thigh = to_ankle - inner;  // knee in front (more negative: forward)
      const Vec3 k(h.x(), h.y() - l1 * std::cos(a_thigh), h.z() - l1 * std::sin(a_thigh));
      const double a_shank = sagittal_angle(a.y() - k.y(), a.z() - k.z());
      const double hip_angle = a_thigh - a_thigh0;
      const double knee_angle = (a_shank - a_shank0) - hip_angle;
      pose.local_rotations[idx(hip)] = rot_x(hip_angle);
      pose.local_rotations[idx(knee)] = rot_x(knee_angle);
      pose.local_rotations[idx(ankle)] = rot_x(-(hip_angle + knee_angle));
    }
    m.frames.push_back(std::move(pose));
  }
  return m;
}

}  // namespace hoi::assets
