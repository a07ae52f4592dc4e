// Hand on a glass -> a taller, thinner glass (MANO-16, full-ball map, the paper's hand-glass
// weights): the fingertips that touch the source glass stay on the target glass.
#include <gtest/gtest.h>

#include "core/assets/glass_template.h"
#include "core/assets/grasp_motion.h"
#include "core/geometry/closest_point.h"
#include "core/geometry/winding_number.h"
#include "core/retarget/retargeter.h"
#include "preprocess/build_map.h"

namespace hoi::retarget {
namespace {

TEST(HandOnGlass, FingertipsStayOnTheTallerThinnerGlass) {
  const geo::TriMesh g1 = assets::make_glass({}).value();
  const geo::TriMesh g2 =
      assets::make_glass({.height_m = 0.18, .bottom_radius_m = 0.026, .top_radius_m = 0.033})
          .value();
  auto map = map::SpatialMap::create(pre::build_map(g1, g2, {}).value()).value();
  const assets::GraspMotion grasp = assets::make_grasp_motion(g1);
  RetargetOptions opt;
  opt.weights = kHandGlassWeights;
  opt.floor_contacts = false;
  opt.contact_distance_m = 0.01;
  auto rt = Retargeter::create(grasp.motion.skeleton, mano_roles(), map, opt).value();
  const geo::TriangleTree t1(g1), t2(g2);
  body::FkState fp, fa;
  fp.resize(16);
  fa.resize(16);
  body::Pose out;
  double worst = 0;
  double worst_penetration = 0;
  double unretargeted = 0;  // how far the person's own fingertips are from the target glass
  int checked = 0;
  for (std::size_t f = 0; f < grasp.motion.frames.size(); ++f) {
    FrameStats stats;
    ASSERT_TRUE(rt->step(grasp.motion.frames[f], &out, &stats).ok());
    ASSERT_TRUE(stats.solved);
    body::forward_kinematics(rt->skeleton(), grasp.motion.frames[f], &fp);
    body::forward_kinematics(rt->skeleton(), out, &fa);
    for (int finger = 0; finger < 5; ++finger) {
      if (!((grasp.touching[f] >> finger) & 1u)) continue;
      const auto tip = static_cast<std::size_t>(3 + 3 * finger);
      const double d1 = t1.closest(fp.positions[tip]).distance;
      const double d2 = t2.closest(fa.positions[tip]).distance;
      worst = std::max(worst, std::abs(d2 - d1));
      unretargeted = std::max(unretargeted, std::abs(t2.closest(fp.positions[tip]).distance - d1));
      ++checked;
    }
    for (const Vec3& p : fa.positions) {
      if (geo::winding_number(g2, p) > 0.5)
        worst_penetration = std::max(worst_penetration, t2.closest(p).distance);
    }
  }
  std::printf(
      "hand on glass: %d fingertip contacts, worst distance change %.4f m (unretargeted %.4f m), "
      "penetration %.4f m\n",
      checked, worst, unretargeted, worst_penetration);
  EXPECT_GT(checked, 200);
  EXPECT_GT(unretargeted, 0.006);  // the glasses differ enough for the test to mean something
  EXPECT_LT(worst, 0.003);
  EXPECT_LT(worst_penetration, 0.005);
}

}  // namespace
}  // namespace hoi::retarget
