#include "core/body/mass_model.h"

namespace hoi::body {

MassModel smpl_mass_model(const Skeleton& /*skeleton*/, const JointMap& roles) {
  struct Entry {
    Smpl from;
    Smpl to;
    double mass;  // percent of body mass
    double com;   // fraction from `from` to `to`
  };
  // de Leva 1996, male: lower/middle/upper trunk 11.17/16.33/15.96 (middle split over two
  // spine segments), head+neck 6.94, upper arm 2.71 (COM 57.72% from the shoulder),
  // forearm 1.62 (45.74%), hand 0.61, thigh 14.16 (40.95% from the hip), shank 4.33
  // (44.59% from the knee), foot 1.37.
  static constexpr Entry kTable[] = {
      {Smpl::kPelvis, Smpl::kSpine1, 11.17, 0.5},
      {Smpl::kSpine1, Smpl::kSpine2, 8.165, 0.5},
      {Smpl::kSpine2, Smpl::kSpine3, 8.165, 0.5},
      {Smpl::kSpine3, Smpl::kNeck, 15.96, 0.5},
      {Smpl::kNeck, Smpl::kHead, 6.94, 1.0},
      {Smpl::kLeftShoulder, Smpl::kLeftElbow, 2.71, 0.5772},
      {Smpl::kRightShoulder, Smpl::kRightElbow, 2.71, 0.5772},
      {Smpl::kLeftElbow, Smpl::kLeftWrist, 1.62, 0.4574},
      {Smpl::kRightElbow, Smpl::kRightWrist, 1.62, 0.4574},
      {Smpl::kLeftWrist, Smpl::kLeftWrist, 0.61, 0.0},
      {Smpl::kRightWrist, Smpl::kRightWrist, 0.61, 0.0},
      {Smpl::kLeftHip, Smpl::kLeftKnee, 14.16, 0.4095},
      {Smpl::kRightHip, Smpl::kRightKnee, 14.16, 0.4095},
      {Smpl::kLeftKnee, Smpl::kLeftAnkle, 4.33, 0.4459},
      {Smpl::kRightKnee, Smpl::kRightAnkle, 4.33, 0.4459},
      {Smpl::kLeftAnkle, Smpl::kLeftFoot, 1.37, 0.5},
      {Smpl::kRightAnkle, Smpl::kRightFoot, 1.37, 0.5},
  };
  MassModel m;
  for (const Entry& e : kTable) {
    const int a = roles.role_to_joint[static_cast<std::size_t>(e.from)];
    int b = roles.role_to_joint[static_cast<std::size_t>(e.to)];
    if (a < 0) continue;
    if (b < 0) b = a;
    m.segments.push_back({a, b, e.mass / 100.0, e.com});
    m.total_fraction += e.mass / 100.0;
  }
  return m;
}

Vec3 center_of_mass(const MassModel& model, const std::vector<Vec3>& p) {
  Vec3 c = Vec3::Zero();
  for (const Segment& s : model.segments) {
    c += s.mass_fraction * ((1.0 - s.com_fraction) * p[static_cast<std::size_t>(s.joint)] +
                            s.com_fraction * p[static_cast<std::size_t>(s.end_joint)]);
  }
  return model.total_fraction > 0 ? Vec3(c / model.total_fraction) : c;
}

}  // namespace hoi::body
