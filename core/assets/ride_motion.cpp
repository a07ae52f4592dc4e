#include "core/assets/ride_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/assets/sit_motion.h"
#include "core/body/joint_map.h"

namespace hoi::assets {
namespace {

using body::Smpl;

constexpr auto idx(Smpl j) { return static_cast<std::size_t>(j); }
constexpr int jnt(Smpl j) { return static_cast<int>(j); }

Eigen::Quaterniond rot_x(double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitX()));
}
Eigen::Quaterniond rot_z(double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, Vec3::UnitZ()));
}

// The middle joint of a two-bone chain from `root` towards `target` (lengths l1, l2), bent
// towards `pole`; the target is clamped to 0.9999 of the reach.
Vec3 two_bone_middle(const Vec3& root, const Vec3& target, double l1, double l2, const Vec3& pole) {
  Vec3 d = target - root;
  const double dist = std::clamp(d.norm(), 1e-6, 0.9999 * (l1 + l2));
  d.normalize();
  const double along = (l1 * l1 - l2 * l2 + dist * dist) / (2.0 * dist);
  const double up = std::sqrt(std::max(0.0, l1 * l1 - along * along));
  Vec3 side = pole - pole.dot(d) * d;
  if (side.norm() < 1e-9) side = d.unitOrthogonal();
  return root + along * d + up * side.normalized();
}

// The local rotation of joint j that turns its child's rest offset `offset` (in j's frame)
// to the world direction `dir`, j's parent having the world rotation `parent`.
Eigen::Quaterniond aim(const Mat3& parent, const Vec3& offset, const Vec3& dir) {
  return Eigen::Quaterniond::FromTwoVectors(offset, parent.transpose() * dir);
}

}  // namespace

RideMotion make_ride_motion(const BikeLandmarks& bike, const RideParams& p) {
  RideMotion out;
  out.motion = empty_smpl_motion(p.body_height_m, p.fps);
  body::Motion& m = out.motion;
  const body::Skeleton& s = m.skeleton;
  const double thigh = s.offset(jnt(Smpl::kLeftKnee)).norm();
  const double shank = s.offset(jnt(Smpl::kLeftAnkle)).norm();
  const double upper_arm = s.offset(jnt(Smpl::kLeftElbow)).norm();
  const double forearm = s.offset(jnt(Smpl::kLeftWrist)).norm();
  const Vec3 hip_offset = s.offset(jnt(Smpl::kLeftHip));  // pelvis → left hip
  // The wrist rests behind and above the grip's centre, the palm around the grip.
  const Vec3 wrist_offset(0.0, 0.6 * bike.grip_radius_m + 0.015, -(bike.grip_radius_m + 0.025));
  out.wrist_to_grip_m = wrist_offset.norm();
  const int frames = std::max(2, static_cast<int>(std::lround(p.seconds * p.fps)));
  const double omega = 2.0 * std::numbers::pi * p.cadence_rpm / 60.0;  // rad/s
  body::FkState fk;
  fk.resize(s.num_joints());

  for (int f = 0; f < frames; ++f) {
    const double time = f / p.fps;
    // The right pedal's angle in the y-z plane (0 = +Z, π/2 = up): down as built, then forwards.
    const double crank = bike.right_crank_angle_rad - omega * time;
    body::Pose pose = body::Pose::rest(s);
    // Pelvis: hips over the saddle, swaying with the crank (towards the pedal going down).
    const double sway = p.sway_m * std::sin(crank);
    const Vec3 hips_mid =
        bike.saddle_top + Vec3(sway, p.hip_above_saddle_m, p.hip_ahead_of_saddle_m);
    pose.root_position = hips_mid - Vec3(0.0, hip_offset.y(), hip_offset.z());
    pose.local_rotations[idx(Smpl::kPelvis)] = rot_z(-0.5 * sway / 0.1);
    // Trunk lean: as far forward as the arms need to reach the grips (shoulders at 0.93 of
    // the arm's reach from the wrists' targets), found by bisection.
    auto set_lean = [&](double lean) {
      pose.local_rotations[idx(Smpl::kSpine1)] = rot_x(0.45 * lean);
      pose.local_rotations[idx(Smpl::kSpine2)] = rot_x(0.35 * lean);
      pose.local_rotations[idx(Smpl::kSpine3)] = rot_x(0.2 * lean);
      pose.local_rotations[idx(Smpl::kNeck)] = rot_x(-0.45 * lean);
      pose.local_rotations[idx(Smpl::kHead)] = rot_x(-0.35 * lean);
    };
    auto reach_gap = [&](double lean) {
      set_lean(lean);
      body::forward_kinematics(s, pose, &fk);
      const Vec3 w = bike.left_grip + wrist_offset;
      return (w - fk.positions[idx(Smpl::kLeftShoulder)]).norm() - 0.93 * (upper_arm + forearm);
    };
    double lo = 0.0, hi = 1.4;
    if (reach_gap(lo) <= 0) {
      hi = lo;
    } else {
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        (reach_gap(mid) > 0 ? lo : hi) = mid;
      }
    }
    set_lean(hi);
    body::forward_kinematics(s, pose, &fk);
    // Arms: shoulder → elbow → wrist at the grips, elbows out and down.
    for (int side = 0; side < 2; ++side) {
      const Smpl collar = side == 0 ? Smpl::kLeftCollar : Smpl::kRightCollar;
      const Smpl shoulder = side == 0 ? Smpl::kLeftShoulder : Smpl::kRightShoulder;
      const Smpl elbow = side == 0 ? Smpl::kLeftElbow : Smpl::kRightElbow;
      const Smpl wrist = side == 0 ? Smpl::kLeftWrist : Smpl::kRightWrist;
      const double sx = side == 0 ? 1.0 : -1.0;
      const Vec3 target = (side == 0 ? bike.left_grip : bike.right_grip) + wrist_offset;
      const Vec3 sh = fk.positions[idx(shoulder)];
      const Vec3 el = two_bone_middle(sh, target, upper_arm, forearm, Vec3(sx * 0.6, -1.0, -0.3));
      const Mat3& rc = fk.rotations[idx(collar)];
      pose.local_rotations[idx(shoulder)] = aim(rc, s.offset(jnt(elbow)), (el - sh).normalized());
      const Mat3 rs = rc * pose.local_rotations[idx(shoulder)].toRotationMatrix();
      pose.local_rotations[idx(elbow)] = aim(rs, s.offset(jnt(wrist)), (target - el).normalized());
    }
    // Legs: hip → knee → ankle, the ball of the foot on the pedal, knees forward.
    double foot_error = 0.0;
    const Mat3& rp = fk.rotations[idx(Smpl::kPelvis)];
    for (int side = 0; side < 2; ++side) {
      const Smpl hip = side == 0 ? Smpl::kLeftHip : Smpl::kRightHip;
      const Smpl knee = side == 0 ? Smpl::kLeftKnee : Smpl::kRightKnee;
      const Smpl ankle = side == 0 ? Smpl::kLeftAnkle : Smpl::kRightAnkle;
      const Smpl foot = side == 0 ? Smpl::kLeftFoot : Smpl::kRightFoot;
      const double sx = side == 0 ? 1.0 : -1.0;
      // The left crank half a turn from the right.
      const double a = crank + (side == 0 ? std::numbers::pi : 0.0);
      const Vec3 pedal = bike.crank_centre + Vec3(sx * bike.pedal_x_m, 0.0, 0.0) +
                         bike.crank_length_m * Vec3(0.0, std::sin(a), std::cos(a)) +
                         Vec3(0.0, bike.pedal_top_m, 0.0);
      (side == 0 ? out.left_pedal : out.right_pedal).push_back(pedal);
      // Ankling: the heel drops a little on the downstroke, rises on the upstroke.
      const double pitch = 0.15 * std::cos(a);
      const Vec3 ball = pedal + Vec3(0.0, p.sole_m, 0.0);
      const Vec3 foot_vec =
          Eigen::AngleAxisd(pitch, Vec3::UnitX()) * s.offset(jnt(foot));  // ankle → ball
      const Vec3 ankle_target = ball - foot_vec;
      const Vec3 h = fk.positions[idx(hip)];
      const Vec3 k = two_bone_middle(h, ankle_target, thigh, shank, Vec3(sx * 0.1, 0.2, 1.0));
      pose.local_rotations[idx(hip)] = aim(rp, s.offset(jnt(knee)), (k - h).normalized());
      const Mat3 rh = rp * pose.local_rotations[idx(hip)].toRotationMatrix();
      pose.local_rotations[idx(knee)] =
          aim(rh, s.offset(jnt(ankle)), (ankle_target - k).normalized());
      const Mat3 rk = rh * pose.local_rotations[idx(knee)].toRotationMatrix();
      pose.local_rotations[idx(ankle)] = aim(rk, s.offset(jnt(foot)), foot_vec.normalized());
    }
    body::forward_kinematics(s, pose, &fk);
    for (int side = 0; side < 2; ++side) {
      const Smpl foot = side == 0 ? Smpl::kLeftFoot : Smpl::kRightFoot;
      const Vec3 want =
          (side == 0 ? out.left_pedal : out.right_pedal).back() + Vec3(0, p.sole_m, 0);
      foot_error = std::max(foot_error, (fk.positions[idx(foot)] - want).norm());
    }
    out.foot_error_m.push_back(foot_error);
    m.frames.push_back(std::move(pose));
  }
  return out;
}

}  // namespace hoi::assets
