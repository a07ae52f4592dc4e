#include "core/retarget/retargeter.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <random>

#include "core/body/asf_amc.h"
#include "core/body/bvh.h"
#include "core/body/so3.h"
#include "core/geometry/closest_point.h"
#include "core/geometry/winding_number.h"
#include "tests/core/retarget/retarget_fixtures.h"

namespace hoi::retarget {

// The energy's value part over ceres::Jet (energies.h).
template <int N>
struct ValuePart<ceres::Jet<double, N>> {
  static double of(const ceres::Jet<double, N>& x) { return x.a; }
};

namespace {

using body::Pose;
using body::Smpl;

double max_joint_error(const body::Skeleton& s, const Pose& a, const Pose& b) {
  body::FkState fa, fb;
  fa.resize(s.num_joints());
  fb.resize(s.num_joints());
  body::forward_kinematics(s, a, &fa);
  body::forward_kinematics(s, b, &fb);
  double worst = 0;
  for (std::size_t j = 0; j < fa.positions.size(); ++j)
    worst = std::max(worst, (fa.positions[j] - fb.positions[j]).norm());
  return worst;
}

// ---- Jacobians ------------------------------------------------------------------------

// The frame's energy (core/retarget/energies.h, the solver's own code) over ceres::Jet at the
// solver's DoF around `at`: root translation, then the rotation vector δ of each DoF joint
// (columns from the energy's layout), q ← exp(δ)·q with exp to first order at δ = 0 (exact
// derivative there), and forward kinematics written out here, independent of the solver's
// closed-form Jacobians. `terms` counts the residuals of each term.
template <typename T>
T energy_over(const Retargeter& rt, const Pose& at, const T* d, std::array<int, 7>* terms) {
  using V3 = Vec3T<T>;
  using Q = QuatT<T>;
  const body::Skeleton& s = rt.skeleton();
  const FrameEnergy& energy = rt.energy();
  const int n = s.num_joints();
  std::vector<Q> local(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const int c = energy.dof_of_joint[static_cast<std::size_t>(j)];
    Q e = Q::Identity();
    if (c >= 0) {
      e = Q(T(1.0), d[c] / T(2.0), d[c + 1] / T(2.0), d[c + 2] / T(2.0));
      e.normalize();
    }
    local[static_cast<std::size_t>(j)] =
        e * at.local_rotations[static_cast<std::size_t>(j)].cast<T>();
  }
  std::vector<Eigen::Matrix<T, 3, 3>> rot(static_cast<std::size_t>(n));
  std::vector<V3> pos(static_cast<std::size_t>(n));
  rot[0] = local[0].toRotationMatrix();
  pos[0] = at.root_position.cast<T>() + V3(d[0], d[1], d[2]);
  for (int j = 1; j < n; ++j) {
    const auto p = static_cast<std::size_t>(s.parent(j));
    pos[static_cast<std::size_t>(j)] = pos[p] + rot[p] * s.offset(j).cast<T>();
    rot[static_cast<std::size_t>(j)] =
        rot[p] * local[static_cast<std::size_t>(j)].toRotationMatrix();
  }
  T cost(0.0);
  energy.residuals<T>(pos.data(), local.data(), pos[0], [&](const Residual& r, const V3& res) {
    cost += T(0.5) * res.squaredNorm();
    ++(*terms)[static_cast<std::size_t>(r.term)];
  });
  return cost;
}

TEST(RetargeterJacobian, GradientMatchesAutodiffOfTheEnergy) {
  // Every term on: Ep, Ed, Eθ, limits, penetration, Eb.
  RetargetOptions opt;
  opt.max_iterations = 2;  // leave the solve unconverged so gradients are not ~0
  auto rt = test::smpl_retargeter(test::chair_map(0.45, 0.38), opt);
  ASSERT_NE(rt->target_field(), nullptr);
  ASSERT_EQ(rt->num_dof(), 69);
  const body::Motion motion = assets::make_sit_down_motion();
  Pose out;
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.3);
  std::array<int, 7> terms{};
  for (std::size_t f = 0; f < motion.frames.size(); f += 7) {
    ASSERT_TRUE(rt->step(motion.frames[f], &out).ok());
    // Evaluate at a perturbed pose, away from the optimum; every other frame bent far (past
    // the joint limits) with the CoM pushed off the support polygon (Eb) and the pelvis into
    // the seat (penetration).
    const bool far = (f / 7) % 2 == 0;
    Pose at = out;
    for (auto& q : at.local_rotations) {
      const double bend = far ? 3.0 : 1.0;
      q = (body::so3_exp(bend * Vec3(n(rng), n(rng), n(rng))) * q).normalized();
    }
    at.root_position += far ? Vec3(0.3, -0.05, -0.2) : Vec3(0.05, -0.03, 0.02);
    Eigen::VectorXd g;
    const double cost = rt->cost_and_gradient(at, &g);
    using Jet = ceres::Jet<double, 69>;
    std::array<Jet, 69> d;
    for (int k = 0; k < 69; ++k) d[static_cast<std::size_t>(k)] = Jet(0.0, k);
    const Jet e = energy_over(*rt, at, d.data(), &terms);
    EXPECT_NEAR(cost, e.a, 1e-12 * (1 + e.a)) << "frame " << f;
    ASSERT_EQ(g.size(), 69);
    for (int k = 0; k < 69; ++k) {
      EXPECT_NEAR(g[k], e.v[k], 1e-7 * (1 + std::abs(e.v[k]))) << "frame " << f << " dof " << k;
    }
  }
  // Every term took part somewhere.
  for (std::size_t t = 0; t < terms.size(); ++t) EXPECT_GT(terms[t], 0) << "term " << t;
}

TEST(RetargeterJacobian, FullGradientMatchesFiniteDifferences) {
  // Every term on, balance and limits included, against central differences on the manifold.
  RetargetOptions opt;
  opt.max_iterations = 1;
  auto rt = test::smpl_retargeter(test::chair_map(0.45, 0.38), opt);
  const body::Motion motion = assets::make_sit_down_motion();
  Pose out;
  std::mt19937 rng(6);
  std::normal_distribution<double> n(0.0, 0.4);
  int checked = 0;
  for (std::size_t f = 0; f < motion.frames.size(); f += 9) {
    FrameStats stats;
    ASSERT_TRUE(rt->step(motion.frames[f], &out, &stats).ok());
    Pose at = out;
    for (auto& q : at.local_rotations)
      q = (body::so3_exp(Vec3(n(rng), n(rng), n(rng))) * q).normalized();
    at.root_position += Vec3(0.3, 0.0, -0.2);  // push the CoM off the support polygon
    Eigen::VectorXd g;
    rt->cost_and_gradient(at, &g);
    Eigen::VectorXd gd;
    Pose plus, minus;
    plus = at;
    minus = at;
    for (int k = 0; k < rt->num_dof(); ++k) {
      Eigen::VectorXd dk = Eigen::VectorXd::Zero(rt->num_dof());
      const double h = 1e-6;
      dk[k] = h;
      rt->perturb(dk, at, &plus);
      rt->perturb(-dk, at, &minus);
      const double fd =
          (rt->cost_and_gradient(plus, &gd) - rt->cost_and_gradient(minus, &gd)) / (2 * h);
      EXPECT_NEAR(g[k], fd, 2e-5 * (1 + std::abs(fd))) << "frame " << f << " dof " << k;
    }
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

// ---- Identity in, identity out --------------------------------------------------------

TEST(Retargeter, IdentityMapPassesTheSitDownMotionThroughUnchanged) {
  auto rt = test::smpl_retargeter(nullptr);
  const body::Motion motion = assets::make_sit_down_motion();
  Pose out;
  for (const Pose& p : motion.frames) {
    FrameStats stats;
    ASSERT_TRUE(rt->step(p, &out, &stats).ok());
    EXPECT_TRUE(stats.solved);
    EXPECT_LT(max_joint_error(rt->skeleton(), p, out), 1e-6);
  }
}

TEST(Retargeter, PaperSmoothnessLagsBehindThePerson) {
  // The reason for the identity-preserving Eθ: the paper's form pulls to the previous pose.
  RetargetOptions opt;
  opt.smoothness = SmoothnessForm::kPaper;
  auto rt = test::smpl_retargeter(nullptr, opt);
  const body::Motion motion = assets::make_sit_down_motion();
  Pose out;
  double worst = 0;
  for (const Pose& p : motion.frames) {
    ASSERT_TRUE(rt->step(p, &out).ok());
    worst = std::max(worst, max_joint_error(rt->skeleton(), p, out));
  }
  EXPECT_GT(worst, 0.002);
}

void expect_identity_on_real_clip(const std::string& rel, double scale, std::size_t max_frames) {
  const std::string path = std::string(HOI_SHARED_DATA_DIR) + "/" + rel;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data";
  auto motion = body::read_bvh(path, scale);
  ASSERT_TRUE(motion.ok());
  auto map = body::make_smpl_joint_map(motion->skeleton, "auto");
  ASSERT_TRUE(map.ok()) << map.status().to_string();
  auto rt = Retargeter::create(motion->skeleton, smpl_roles(*map),
                               std::shared_ptr<const map::SpatialMap>{}, {});
  ASSERT_TRUE(rt.ok()) << rt.status().to_string();
  Pose out;
  double worst = 0;
  for (std::size_t f = 0; f < std::min(max_frames, motion->frames.size()); ++f) {
    ASSERT_TRUE((*rt)->step(motion->frames[f], &out).ok());
    worst = std::max(worst, max_joint_error(motion->skeleton, motion->frames[f], out));
  }
  EXPECT_LT(worst, 1e-3) << rel;
}

TEST(Retargeter, IdentityOnRealCmuSitClip) {
  expect_identity_on_real_clip("motions/cmu_sit/143_18_30fps.bvh", 0.056444, 600);
}
TEST(Retargeter, IdentityOnRealCmuPlaygroundClip) {
  expect_identity_on_real_clip("motions/cmu_mb/01_03.bvh", 0.056444, 400);
}
TEST(Retargeter, IdentityOnRealHdm05AsfAmcClip) {
  const std::string dir = std::string(HOI_SHARED_DATA_DIR) + "/motions/hdm05/";
  if (!std::filesystem::exists(dir + "HDM_tr.asf")) GTEST_SKIP() << "no shared data";
  auto motion =
      body::read_asf_amc(dir + "HDM_tr.asf", dir + "HDM_tr_depositFloorR_027_120.amc", 0.056444);
  ASSERT_TRUE(motion.ok()) << motion.status().to_string();
  auto map = body::make_smpl_joint_map(motion->skeleton, "auto");
  ASSERT_TRUE(map.ok()) << map.status().to_string();
  auto rt = Retargeter::create(motion->skeleton, smpl_roles(*map),
                               std::shared_ptr<const map::SpatialMap>{}, {});
  ASSERT_TRUE(rt.ok()) << rt.status().to_string();
  Pose out;
  double worst = 0;
  for (const Pose& p : motion->frames) {
    ASSERT_TRUE((*rt)->step(p, &out).ok());
    worst = std::max(worst, max_joint_error(motion->skeleton, p, out));
  }
  EXPECT_LT(worst, 1e-3);
}
TEST(Retargeter, IdentityOnRealCcRigClip) {
  expect_identity_on_real_clip("motions/cmu_iclone_cc/001_08.bvh", 0.01, 300);
}

// ---- Retargeting onto a different chair ----------------------------------------------

TEST(Retargeter, SitDownOnALowerChair) {
  const double source_seat = 0.48, target_seat = 0.40;
  auto map = test::chair_map(source_seat, target_seat);
  auto rt = test::smpl_retargeter(map);
  assets::SitDownParams sp;
  sp.seat_height_m = source_seat;
  const body::Motion motion = assets::make_sit_down_motion(sp);
  const geo::TriMesh i2 = map->data().inner_target();
  const geo::TriangleTree target_surface{i2};
  Pose out;
  body::FkState fa, fp;
  fa.resize(22);
  fp.resize(22);
  const int seated_from = sp.stand_frames + sp.descend_frames;
  std::array<Vec3, 2> ankle_start{};
  double max_slide = 0, max_pen = 0, worst_pelvis = 0;
  for (int f = 0; f < static_cast<int>(motion.frames.size()); ++f) {
    FrameStats stats;
    ASSERT_TRUE(rt->step(motion.frames[static_cast<std::size_t>(f)], &out, &stats).ok());
    ASSERT_TRUE(stats.solved);
    body::forward_kinematics(rt->skeleton(), out, &fa);
    body::forward_kinematics(rt->skeleton(), motion.frames[static_cast<std::size_t>(f)], &fp);
    // No avatar joint inside the target chair by more than 1 cm.
    for (const Vec3& p : fa.positions) {
      if (geo::winding_number(i2, p) > 0.5)
        max_pen = std::max(max_pen, target_surface.closest(p).distance);
    }
    if (f >= seated_from + 10) {
      // Seated: the pelvis sits as high above the target seat as the person's above theirs.
      const double av = fa.positions[static_cast<std::size_t>(Smpl::kPelvis)].y() - target_seat;
      const double pe = fp.positions[static_cast<std::size_t>(Smpl::kPelvis)].y() - source_seat;
      worst_pelvis = std::max(worst_pelvis, std::abs(av - pe));
      for (int side = 0; side < 2; ++side) {
        const Vec3 a = fa.positions[static_cast<std::size_t>(side == 0 ? Smpl::kLeftAnkle
                                                                       : Smpl::kRightAnkle)];
        if (f == seated_from + 10) ankle_start[static_cast<std::size_t>(side)] = a;
        max_slide = std::max(max_slide, (a - ankle_start[static_cast<std::size_t>(side)]).norm());
      }
    }
  }
  std::printf("lower chair: pelvis error %.4f m, ankle slide %.4f m, penetration %.4f m\n",
              worst_pelvis, max_slide, max_pen);
  EXPECT_LT(worst_pelvis, 0.02);
  EXPECT_LT(max_slide, 0.01);
  EXPECT_LT(max_pen, 0.01);
  // The feet stay on the floor: ankle height as the person's.
  for (int side = 0; side < 2; ++side) {
    EXPECT_NEAR(
        fa.positions[static_cast<std::size_t>(side == 0 ? Smpl::kLeftAnkle : Smpl::kRightAnkle)]
            .y(),
        fp.positions[static_cast<std::size_t>(side == 0 ? Smpl::kLeftAnkle : Smpl::kRightAnkle)]
            .y(),
        0.01);
  }
}

// The posture (core/retarget/posture.h): on a seat 12 cm higher, the person's torso and head
// rise with the hips and stay as upright as they were; the feet stay on the floor. Through f_M
// alone the head stays behind (the harmonic map fades with distance from the chair).
struct SeatedPosture {
  double hips_error = 0, head_above_hips_error = 0, pitch_error_deg = 0, ankle_error = 0;
};
SeatedPosture seated_posture(double source_seat, double target_seat, bool posture) {
  RetargetOptions opt;
  opt.posture.enabled = posture;
  auto rt = test::smpl_retargeter(test::chair_map(source_seat, target_seat), opt);
  assets::SitDownParams sp;
  sp.seat_height_m = source_seat;
  const body::Motion motion = assets::make_sit_down_motion(sp);
  body::FkState fa, fp;
  fa.resize(22);
  fp.resize(22);
  SeatedPosture worst;
  Pose out;
  auto at = [](const body::FkState& f, Smpl r) { return f.positions[static_cast<std::size_t>(r)]; };
  auto pitch = [&](const body::FkState& f) {
    const Vec3 v = at(f, Smpl::kNeck) - at(f, Smpl::kPelvis);
    return std::atan2(v.z(), v.y()) * 180.0 / std::numbers::pi;
  };
  for (int f = 0; f < static_cast<int>(motion.frames.size()); ++f) {
    EXPECT_TRUE(rt->step(motion.frames[static_cast<std::size_t>(f)], &out).ok());
    if (f < sp.stand_frames + sp.descend_frames + 10) continue;
    body::forward_kinematics(rt->skeleton(), out, &fa);
    body::forward_kinematics(rt->skeleton(), motion.frames[static_cast<std::size_t>(f)], &fp);
    const double ha = 0.5 * (at(fa, Smpl::kLeftHip).y() + at(fa, Smpl::kRightHip).y());
    const double hp = 0.5 * (at(fp, Smpl::kLeftHip).y() + at(fp, Smpl::kRightHip).y());
    worst.hips_error =
        std::max(worst.hips_error, std::abs((ha - target_seat) - (hp - source_seat)));
    worst.head_above_hips_error =
        std::max(worst.head_above_hips_error,
                 std::abs((at(fa, Smpl::kHead).y() - ha) - (at(fp, Smpl::kHead).y() - hp)));
    worst.pitch_error_deg = std::max(worst.pitch_error_deg, std::abs(pitch(fa) - pitch(fp)));
    for (Smpl a : {Smpl::kLeftAnkle, Smpl::kRightAnkle}) {
      worst.ankle_error = std::max(worst.ankle_error, std::abs(at(fa, a).y() - at(fp, a).y()));
    }
  }
  return worst;
}

TEST(Retargeter, ASeatedPersonStaysUprightOnAHigherChair) {
  const SeatedPosture on = seated_posture(0.40, 0.52, true);
  const SeatedPosture off = seated_posture(0.40, 0.52, false);
  std::printf(
      "higher chair, posture on / off: hips %.4f / %.4f m, head above hips %.4f / %.4f m, torso "
      "pitch %.2f / %.2f deg, "
      "ankles %.4f / %.4f m\n",
      on.hips_error, off.hips_error, on.head_above_hips_error, off.head_above_hips_error,
      on.pitch_error_deg, off.pitch_error_deg, on.ankle_error, off.ankle_error);
  EXPECT_LT(on.hips_error, 0.02);
  EXPECT_LT(on.head_above_hips_error, 0.02);
  EXPECT_LT(on.pitch_error_deg, 5.0);
  EXPECT_LT(on.ankle_error, 0.01);
  // The posture is what makes the difference: without it the head is left behind.
  EXPECT_GT(off.head_above_hips_error, 2 * on.head_above_hips_error);
}

TEST(Retargeter, ASeatedPersonStaysUprightOnALowerChair) {
  const SeatedPosture on = seated_posture(0.52, 0.40, true);
  std::printf(
      "lower chair: hips %.4f m, head above hips %.4f m, torso pitch %.2f deg, ankles %.4f m\n",
      on.hips_error, on.head_above_hips_error, on.pitch_error_deg, on.ankle_error);
  EXPECT_LT(on.hips_error, 0.02);
  EXPECT_LT(on.head_above_hips_error, 0.02);
  EXPECT_LT(on.pitch_error_deg, 5.0);
  EXPECT_LT(on.ankle_error, 0.01);
}

TEST(Retargeter, PerformersOfAPairShareItsModel) {
  const auto model = PairModel::create(test::chair_map(0.45, 0.40));
  ASSERT_FALSE(model->source_surface.empty());
  ASSERT_NE(model->target_field, nullptr);
  const body::Skeleton s = body::smpl_skeleton();
  const RoleSet roles = smpl_roles(body::make_smpl_joint_map(s, "smpl").value());
  auto a = Retargeter::create(s, roles, model, {}).value();
  auto b = Retargeter::create(s, roles, model, {}).value();
  auto own = test::smpl_retargeter(model->map);  // builds its own model from the same map
  EXPECT_EQ(model.use_count(), 3);               // the two performers and this test; nothing copied
  const body::Motion motion = assets::make_sit_down_motion();
  Pose oa, ob, oc;
  for (std::size_t f = 0; f < motion.frames.size(); f += 5) {
    ASSERT_TRUE(a->step(motion.frames[f], &oa).ok());
    ASSERT_TRUE(b->step(motion.frames[f], &ob).ok());
    ASSERT_TRUE(own->step(motion.frames[f], &oc).ok());
    EXPECT_LT(max_joint_error(s, oa, ob), 1e-12);
    EXPECT_LT(max_joint_error(s, oa, oc), 1e-12);
  }
  EXPECT_FALSE(Retargeter::create(s, roles, std::shared_ptr<const PairModel>{}, {}).ok());
}

// ---- Bad input ------------------------------------------------------------------------

TEST(Retargeter, BadFramesAreRejectedAndDoNotPoisonTheState) {
  auto a = test::smpl_retargeter(nullptr);
  auto b = test::smpl_retargeter(nullptr);
  const body::Motion motion = assets::make_sit_down_motion();
  Pose out_a, out_b;
  Pose bad = motion.frames[3];
  bad.local_rotations[5].x() = std::nan("");
  Pose far = motion.frames[3];
  far.root_position.x() = 5e3;
  Pose short_pose = motion.frames[3];
  short_pose.local_rotations.pop_back();
  for (std::size_t f = 0; f < 40; ++f) {
    if (f == 10) {
      EXPECT_FALSE(a->step(bad, &out_a).ok());
      EXPECT_FALSE(a->step(far, &out_a).ok());
      EXPECT_FALSE(a->step(short_pose, &out_a).ok());
    }
    ASSERT_TRUE(a->step(motion.frames[f], &out_a).ok());
    ASSERT_TRUE(b->step(motion.frames[f], &out_b).ok());
    EXPECT_LT(max_joint_error(a->skeleton(), out_a, out_b), 1e-12);
  }
  EXPECT_EQ(a->counters().rejected_inputs, 3u);
}

TEST(Retargeter, FollowerLagsByDesign) {
  RetargetOptions opt;
  opt.follow = 0.5;
  auto rt = test::smpl_retargeter(nullptr, opt);
  const body::Motion motion = assets::make_sit_down_motion();
  Pose out;
  double worst = 0;
  for (const Pose& p : motion.frames) {
    ASSERT_TRUE(rt->step(p, &out).ok());
    worst = std::max(worst, max_joint_error(rt->skeleton(), p, out));
  }
  EXPECT_GT(worst, 0.005);
  EXPECT_LT(max_joint_error(rt->skeleton(), motion.frames.back(), out),
            1e-3);  // caught up once still
}

}  // namespace
}  // namespace hoi::retarget
