// hoi-retarget end to end: the real binaries, real files, bad input.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/body/bvh.h"

namespace {

namespace fs = std::filesystem;

class RetargetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("hoi_retarget_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  int run(const std::string& args, std::string* output = nullptr) const {
    const std::string log = path("out.log");
    const int rc = std::system((args + " > " + log + " 2>&1").c_str());
    if (output != nullptr) {
      std::ifstream in(log);
      std::stringstream ss;
      ss << in.rdbuf();
      *output = ss.str();
    }
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }
  fs::path dir_;
};

double max_difference(const hoi::body::Motion& a, const hoi::body::Motion& b) {
  hoi::body::FkState fa, fb;
  fa.resize(a.skeleton.num_joints());
  fb.resize(b.skeleton.num_joints());
  double worst = 0;
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    hoi::body::forward_kinematics(a.skeleton, a.frames[f], &fa);
    hoi::body::forward_kinematics(b.skeleton, b.frames[f], &fb);
    for (std::size_t j = 0; j < fa.positions.size(); ++j) worst = std::max(worst, (fa.positions[j] - fb.positions[j]).norm());
  }
  return worst;
}

TEST_F(RetargetCli, IdentityMapKeepsTheMotionAndTheFile) {
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")), 0);
  std::string out;
  ASSERT_EQ(run(std::string(HOI_RETARGET_BIN) + " --motion " + path("sit.bvh") + " --out " + path("id.bvh") +
                    " --metrics " + path("m.json"), &out), 0) << out;
  auto a = hoi::body::read_bvh(path("sit.bvh"), 0.01);
  auto b = hoi::body::read_bvh(path("id.bvh"), 0.01);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->frames.size(), b->frames.size());
  EXPECT_EQ(a->skeleton.names(), b->skeleton.names());
  EXPECT_DOUBLE_EQ(a->frame_time_s, b->frame_time_s);
  EXPECT_LT(max_difference(*a, *b), 1e-3);
  std::ifstream m(path("m.json"));
  std::stringstream ss;
  ss << m.rdbuf();
  for (const char* key : {"median_ms", "p99_ms", "contact_distance_error_cm", "ep_residual_cm", "direction_error_deg",
                          "penetration_cm", "balance_agreement", "jitter_m_per_s2", "bone_length_error_m",
                          "foot_sliding_cm_per_contact_frame"}) {
    EXPECT_NE(ss.str().find(key), std::string::npos) << key;
  }
}

TEST_F(RetargetCli, ObjectPosesMoveTheOutput) {
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")), 0);
  // The object stands 1 m along +x in the input and 2 m along -z, turned 90°, in the output.
  ASSERT_EQ(run(std::string(HOI_RETARGET_BIN) + " --motion " + path("sit.bvh") + " --out " + path("moved.bvh") +
                " --source-pose 1,0,0,0 --target-pose 0,0,-2,90"), 0);
  auto a = hoi::body::read_bvh(path("sit.bvh"), 0.01);
  auto b = hoi::body::read_bvh(path("moved.bvh"), 0.01);
  ASSERT_TRUE(a.ok() && b.ok());
  const hoi::Vec3 p = a->frames[0].root_position - hoi::Vec3(1, 0, 0);
  const hoi::Vec3 expected = Eigen::AngleAxisd(M_PI / 2, hoi::Vec3::UnitY()) * p + hoi::Vec3(0, 0, -2);
  EXPECT_LT((b->frames[0].root_position - expected).norm(), 1e-6);
}

TEST_F(RetargetCli, BadInputGivesClearErrors) {
  const std::string bin = HOI_RETARGET_BIN;
  std::string out;
  EXPECT_EQ(run(bin + " --motion " + path("missing.bvh") + " --out " + path("x.bvh"), &out), 2);
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
  std::ofstream(path("bad.bvh")) << "HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}\n";
  EXPECT_EQ(run(bin + " --motion " + path("bad.bvh") + " --scale 1 --out " + path("x.bvh"), &out), 2);
  EXPECT_NE(out.find("BVH line"), std::string::npos) << out;
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")), 0);
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --source-pose 1,2", &out), 2);
  EXPECT_NE(out.find("X,Y,Z,YAW"), std::string::npos) << out;
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --preset sofa", &out), 2);
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --map " + path("no.hoimap"), &out), 2);
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --follow 0", &out), 2);
  EXPECT_EQ(run(bin + " --motion x.amc --out " + path("x.bvh"), &out), 2);
  EXPECT_NE(out.find("--skeleton"), std::string::npos) << out;
  EXPECT_EQ(run(bin + " --motion x.amc --skeleton x.asf --out " + path("x.bvh"), &out), 2);
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
}

}  // namespace
