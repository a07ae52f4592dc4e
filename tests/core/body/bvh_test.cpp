#include "core/body/bvh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "core/assets/sit_motion.h"

namespace hoi::body {
namespace {

std::string shared(const std::string& rel) { return std::string(HOI_SHARED_DATA_DIR) + "/" + rel; }

// Joints are matched by name: a written file is depth-first, whatever order `a` had.
double max_position_difference(const Motion& a, const Motion& b) {
  FkState fa, fb;
  fa.resize(a.skeleton.num_joints());
  fb.resize(b.skeleton.num_joints());
  double worst = 0.0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    forward_kinematics(a.skeleton, a.frames[f], &fa);
    forward_kinematics(b.skeleton, b.frames[f], &fb);
    for (int j = 0; j < a.skeleton.num_joints(); ++j) {
      const int k = b.skeleton.find(a.skeleton.name(j));
      if (k < 0) return 1e300;
      worst = std::max(worst, (fa.positions[static_cast<std::size_t>(j)] -
                               fb.positions[static_cast<std::size_t>(k)])
                                  .norm());
    }
  }
  return worst;
}

void expect_round_trip(const Motion& m, double scale) {
  const std::string text = format_bvh(m, scale);
  auto back = parse_bvh(text, scale);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  ASSERT_EQ(back->frames.size(), m.frames.size());
  ASSERT_EQ(back->skeleton.num_joints(), m.skeleton.num_joints());
  for (int j = 1; j < m.skeleton.num_joints(); ++j) {
    const int k = back->skeleton.find(m.skeleton.name(j));
    ASSERT_GE(k, 0) << m.skeleton.name(j);
    EXPECT_EQ(back->skeleton.name(back->skeleton.parent(k)), m.skeleton.name(m.skeleton.parent(j)));
  }
  EXPECT_LT(max_position_difference(m, *back), 1e-6);
  EXPECT_NEAR(back->frame_time_s, m.frame_time_s, 1e-9);
}

TEST(Bvh, ProceduralMotionRoundTrip) {
  const Motion m = assets::make_sit_down_motion();
  expect_round_trip(m, 0.01);
  expect_round_trip(m, 1.0);
}

TEST(Bvh, ChannelOrderComposesLeftToRight) {
  const char* text =
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation Yrotation\n"
      " JOINT b\n {\n  OFFSET 0 1 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n  End Site\n  {\n "
      "  OFFSET 0 1 0\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.1\n1 2 3 90 0 0 0 0 90\n";
  auto m = parse_bvh(text, 1.0);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->skeleton.num_joints(), 3);
  EXPECT_TRUE(m->skeleton.is_end_site(2));
  FkState fk;
  fk.resize(3);
  forward_kinematics(m->skeleton, m->frames[0], &fk);
  // Root at (1,2,3) turned 90° about z: b's offset +y becomes -x.
  EXPECT_LT((fk.positions[1] - Vec3(0, 2, 3)).norm(), 1e-9);
  // b turns 90° about its z, then the root's: end offset +y -> -x (b) -> -y (root).
  EXPECT_LT((fk.positions[2] - Vec3(0, 1, 3)).norm(), 1e-9);
}

TEST(Bvh, MalformedFilesAreRefusedWithTheLine) {
  const std::vector<std::string> bad = {
      "",
      "HIERARCHY\n",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}\n",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 7 Xposition\n}\n",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Wrotation\n}\n",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame "
      "Time: 0.1\n1\n",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame "
      "Time: 0.1\nnan\n",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n\nMOTION\nFrames: 1\nFrame "
      "Time: 0.1\n1\n",
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame "
      "Time: -1\n1\n",
      // A repeated channel (four rotations): found by fuzz_bvh, format_bvh overran its Euler
      // angles on it.
      "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 4 Yrotation Zrotation Xrotation "
      "Yrotation\n}\nMOTION\n"
      "Frames: 1\nFrame Time: 0.1\n1 2 3 4\n",
  };
  for (const std::string& t : bad) {
    auto m = parse_bvh(t, 1.0);
    EXPECT_FALSE(m.ok()) << t;
    if (!m.ok()) {
      EXPECT_NE(m.status().message().find("BVH line"), std::string::npos) << m.status().message();
    }
  }
}

TEST(Bvh, FuzzedTextNeverCrashes) {
  const std::string seed = format_bvh(
      assets::make_sit_down_motion({.stand_frames = 2, .descend_frames = 2, .seated_frames = 2}),
      0.01);
  std::mt19937 rng(7);
  for (int i = 0; i < 3000; ++i) {
    std::string s = seed;
    for (int k = 0; k < 3; ++k) {
      const std::size_t pos = rng() % s.size();
      switch (rng() % 3) {
        case 0:
          s[pos] = static_cast<char>(rng());
          break;
        case 1:
          s.erase(pos, rng() % 20);
          break;
        default:
          s.insert(pos, std::string(1 + rng() % 5, "{} 0.9-eE\n"[rng() % 10]));
      }
      if (s.empty()) s = "x";
    }
    (void)parse_bvh(s, 0.01);
  }
}

TEST(Bvh, RealCmuFileRoundTrip) {
  const std::string path = shared("motions/cmu_mb/01_03.bvh");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data";
  auto m = read_bvh(path, 0.056444);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->frames.size(), 4511u);
  EXPECT_EQ(m->skeleton.num_joints(), 31 + 7);  // SOURCES.md: 31 joints, 7 End Sites
  m->frames.resize(300);
  expect_round_trip(*m, 0.056444);
}

TEST(Bvh, RealCcRigRoundTrip) {
  const std::string path = shared("motions/cmu_iclone_cc/001_08.bvh");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shared data";
  auto m = read_bvh(path, 0.01);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->frames.size(), 1305u);
  EXPECT_EQ(m->skeleton.num_joints(), 100 + 41);
  m->frames.resize(100);
  expect_round_trip(*m, 0.01);
}

TEST(Bvh, UnitGuess) {
  const Motion m = assets::make_sit_down_motion();
  EXPECT_EQ(guess_metres_per_unit(m.skeleton), 1.0);
  EXPECT_EQ(guess_metres_per_unit(m.skeleton.scaled(100.0)), 0.01);
  EXPECT_EQ(guess_metres_per_unit(m.skeleton.scaled(1.0 / 0.056444)), 0.056444);
}

}  // namespace
}  // namespace hoi::body
