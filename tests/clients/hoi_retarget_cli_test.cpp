// hoi-retarget end to end: the real binaries, real files, bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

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
    // NOLINTNEXTLINE(concurrency-mt-unsafe): the test runs one thread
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
    for (std::size_t j = 0; j < fa.positions.size(); ++j)
      worst = std::max(worst, (fa.positions[j] - fb.positions[j]).norm());
  }
  return worst;
}

TEST_F(RetargetCli, IdentityMapKeepsTheMotionAndTheFile) {
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")),
            0);
  std::string out;
  ASSERT_EQ(run(std::string(HOI_RETARGET_BIN) + " --motion " + path("sit.bvh") + " --out " +
                    path("id.bvh") + " --metrics " + path("m.json"),
                &out),
            0)
      << out;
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
  for (const char* key :
       {"median_ms", "p99_ms", "contact_distance_error_cm", "ep_residual_cm", "direction_error_deg",
        "penetration_cm", "raw_penetration_cm", "balance_agreement", "jitter_m_per_s2",
        "bone_length_error_m", "foot_sliding_cm_per_contact_frame"}) {
    EXPECT_NE(ss.str().find(key), std::string::npos) << key;
  }
}

TEST_F(RetargetCli, ObjectPosesMoveTheOutput) {
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")),
            0);
  // The object stands 1 m along +x in the input and 2 m along -z, turned 90°, in the output.
  ASSERT_EQ(run(std::string(HOI_RETARGET_BIN) + " --motion " + path("sit.bvh") + " --out " +
                path("moved.bvh") + " --source-pose 1,0,0,0 --target-pose 0,0,-2,90"),
            0);
  auto a = hoi::body::read_bvh(path("sit.bvh"), 0.01);
  auto b = hoi::body::read_bvh(path("moved.bvh"), 0.01);
  ASSERT_TRUE(a.ok() && b.ok());
  const hoi::Vec3 p = a->frames[0].root_position - hoi::Vec3(1, 0, 0);
  const hoi::Vec3 expected =
      Eigen::AngleAxisd(M_PI / 2, hoi::Vec3::UnitY()) * p + hoi::Vec3(0, 0, -2);
  EXPECT_LT((b->frames[0].root_position - expected).norm(), 1e-6);
}

// --source-poses: the object moves per frame (a glass lifted and tilted) and the person with
// it. Known answer with the identity map: in the object's frame the person is the unmoved
// motion; the output is the unmoved motion moved by --target-pose · M(f), and --target-poses
// writes that pose per frame.
TEST_F(RetargetCli, PerFrameSourcePosesMoveTheTargetWithTheObject) {
  const std::string bin = HOI_RETARGET_BIN;
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")),
            0);
  auto sit = hoi::body::read_bvh(path("sit.bvh"), 0.01);
  ASSERT_TRUE(sit.ok());
  const std::size_t n = sit->frames.size();
  auto motion_of = [](std::size_t f) {
    const double s = static_cast<double>(f) / 150.0;
    return std::pair<Eigen::Quaterniond, hoi::Vec3>(
        Eigen::AngleAxisd(0.8 * s, hoi::Vec3(1, 0.3, 0.2).normalized()),
        hoi::Vec3(0.2 * s, 0.5 * s, -0.1 * s));
  };
  hoi::body::Motion moved = *sit;
  std::ofstream csv(path("poses.csv"));
  csv << "frame,x,y,z,qx,qy,qz,qw\n";
  for (std::size_t f = 0; f < n; ++f) {
    const auto [r, t] = motion_of(f);
    moved.frames[f].root_position = r * sit->frames[f].root_position + t;
    moved.frames[f].local_rotations[0] = r * sit->frames[f].local_rotations[0];
    char row[256];
    std::snprintf(row, sizeof row, "%zu,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.12f\n", f, t.x(), t.y(),
                  t.z(), r.x(), r.y(), r.z(), r.w());
    csv << row;
  }
  csv.close();
  ASSERT_TRUE(hoi::body::write_bvh(path("moved.bvh"), moved, 0.01).ok());
  std::string out;
  ASSERT_EQ(run(bin + " --motion " + path("moved.bvh") + " --scale 0.01 --source-poses " +
                    path("poses.csv") + " --target-pose 1,0,-2,90 --out " + path("out.bvh") +
                    " --target-poses " + path("target.csv") + " --out-units 0.01 --positions " +
                    path("moved_pos.csv"),
                &out),
            0)
      << out;
  // In the object's frame the person is the unmoved motion: the same joint positions.
  ASSERT_EQ(run(bin + " --motion " + path("sit.bvh") +
                    " --scale 0.01 --baseline copy --positions " + path("still_pos.csv"),
                &out),
            0)
      << out;
  auto person_columns = [&](const std::string& file) {
    std::ifstream in(path(file));
    std::vector<hoi::Vec3> v;
    std::string l;
    std::getline(in, l);
    while (std::getline(in, l)) {
      std::size_t c = 0;
      for (int k = 0; k < 5; ++k) c = l.find(',', c) + 1;
      hoi::Vec3 p;
      EXPECT_EQ(std::sscanf(l.c_str() + c, "%lf,%lf,%lf", &p.x(), &p.y(), &p.z()), 3) << l;
      v.push_back(p);
    }
    return v;
  };
  const auto moved_person = person_columns("moved_pos.csv");
  const auto still_person = person_columns("still_pos.csv");
  ASSERT_EQ(moved_person.size(), still_person.size());
  ASSERT_EQ(moved_person.size(), n * 22u);
  double in_object = 0;
  for (std::size_t i = 0; i < moved_person.size(); ++i)
    in_object = std::max(in_object, (moved_person[i] - still_person[i]).norm());
  EXPECT_LT(in_object, 1e-4) << "the person is not read in the posed object's frame";
  auto got = hoi::body::read_bvh(path("out.bvh"), 0.01);
  ASSERT_TRUE(got.ok());
  ASSERT_EQ(got->frames.size(), n);
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(M_PI / 2, hoi::Vec3::UnitY()));
  const hoi::Vec3 shift(1, 0, -2);
  hoi::body::Motion expected = *sit;
  for (std::size_t f = 0; f < n; ++f) {
    const auto [r, t] = motion_of(f);
    expected.frames[f].root_position = yaw * (r * sit->frames[f].root_position + t) + shift;
    expected.frames[f].local_rotations[0] = yaw * r * sit->frames[f].local_rotations[0];
  }
  EXPECT_LT(max_difference(expected, *got), 2e-3);
  std::ifstream tp(path("target.csv"));
  std::string line;
  std::getline(tp, line);
  EXPECT_EQ(line, "frame,x,y,z,qx,qy,qz,qw");
  std::size_t rows = 0;
  double worst = 0;
  while (std::getline(tp, line)) {
    double v[7];
    std::size_t f = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%zu,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &f, &v[0], &v[1], &v[2],
                          &v[3], &v[4], &v[5], &v[6]),
              8);
    ASSERT_EQ(f, rows++);
    const auto [r, t] = motion_of(f);
    worst = std::max(worst, (hoi::Vec3(v[0], v[1], v[2]) - (yaw * t + shift)).norm());
    worst = std::max(worst, Eigen::Quaterniond(v[6], v[3], v[4], v[5]).angularDistance(yaw * r));
  }
  EXPECT_EQ(rows, n);
  EXPECT_LT(worst, 1e-5);
  // A pose file that does not fit the motion is refused with what is wrong.
  std::ofstream(path("short.csv")) << "frame,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n";
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --source-poses " + path("short.csv") +
                    " --out " + path("x.bvh"),
                &out),
            2);
  EXPECT_NE(out.find("has 1 frames; the motion has"), std::string::npos) << out;
  std::ofstream(path("bad.csv")) << "frame,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,0\n";
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --source-poses " + path("bad.csv") +
                    " --out " + path("x.bvh"),
                &out),
            2);
  EXPECT_NE(out.find("bad.csv:2: not a pose"), std::string::npos) << out;
  std::ofstream(path("skip.csv")) << "frame,x,y,z,qx,qy,qz,qw\n1,0,0,0,0,0,0,1\n";
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --source-poses " + path("skip.csv") +
                    " --out " + path("x.bvh"),
                &out),
            2);
  EXPECT_NE(out.find("frame 1 where frame 0 comes next"), std::string::npos) << out;
}

TEST_F(RetargetCli, TemplateBikeAndRideThroughTheTools) {
  const std::string pre = HOI_PREPROCESS_BIN;
  std::string out;
  ASSERT_EQ(run(pre + " template bike --out " + path("bike.obj") + " --landmarks " +
                    path("bike.json") + " --saddle-height 0.88",
                &out),
            0)
      << out;
  std::ifstream lm(path("bike.json"));
  std::stringstream text;
  text << lm.rdbuf();
  for (const char* key : {"\"saddle_top\"", "\"left_grip\"", "\"crank_centre\"",
                          "\"crank_length_m\": 0.17", "\"right_crank_angle_rad\""}) {
    EXPECT_NE(text.str().find(key), std::string::npos) << key << " in " << text.str();
  }
  ASSERT_EQ(run(pre + " template ride-motion --out " + path("ride.bvh") + " --feet " +
                    path("feet.csv") + " --saddle-height 0.88 --seconds 1",
                &out),
            0)
      << out;
  auto ride = hoi::body::read_bvh(path("ride.bvh"), 0.01);
  ASSERT_TRUE(ride.ok()) << ride.status().to_string();
  EXPECT_EQ(ride->frames.size(), 30u);
  std::ifstream feet(path("feet.csv"));
  int lines = 0;
  for (std::string line; std::getline(feet, line);) ++lines;
  EXPECT_EQ(lines, 31);  // header + one per frame
  // A saddle the rider cannot pedal from is refused with the reason, nothing written.
  EXPECT_EQ(
      run(pre + " template ride-motion --out " + path("high.bvh") + " --saddle-height 1.1", &out),
      2);
  EXPECT_NE(out.find("out of the rider's reach"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(path("high.bvh")));
  EXPECT_EQ(run(pre + " template bike --out " + path("b.obj") + " --crank-length 0.3", &out), 2);
  EXPECT_NE(out.find("clear the floor"), std::string::npos) << out;
}

TEST_F(RetargetCli, BadInputGivesClearErrors) {
  const std::string bin = HOI_RETARGET_BIN;
  std::string out;
  EXPECT_EQ(run(bin + " --motion " + path("missing.bvh") + " --out " + path("x.bvh"), &out), 2);
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
  std::ofstream(path("bad.bvh")) << "HIERARCHY\nROOT a\n{\n OFFSET 0 0\n}\n";
  EXPECT_EQ(run(bin + " --motion " + path("bad.bvh") + " --scale 1 --out " + path("x.bvh"), &out),
            2);
  EXPECT_NE(out.find("BVH line"), std::string::npos) << out;
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")),
            0);
  EXPECT_EQ(
      run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --source-pose 1,2",
          &out),
      2);
  EXPECT_NE(out.find("X,Y,Z,YAW"), std::string::npos) << out;
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --preset sofa",
                &out),
            2);
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --map " +
                    path("no.hoimap"),
                &out),
            2);
  EXPECT_EQ(
      run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --follow 0", &out),
      2);
  EXPECT_EQ(run(bin + " --motion x.amc --out " + path("x.bvh"), &out), 2);
  EXPECT_NE(out.find("--skeleton"), std::string::npos) << out;
  EXPECT_EQ(run(bin + " --motion x.amc --skeleton x.asf --out " + path("x.bvh"), &out), 2);
  EXPECT_NE(out.find("cannot open"), std::string::npos) << out;
  EXPECT_EQ(
      run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --baseline none",
          &out),
      2);
  EXPECT_NE(out.find("--baseline"), std::string::npos) << out;
  EXPECT_EQ(
      run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --baseline no-ik",
          &out),
      2);
  EXPECT_NE(out.find("no joint rotations"), std::string::npos) << out;
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh"), &out), 2);
  EXPECT_NE(out.find("nothing to write"), std::string::npos) << out;
  EXPECT_EQ(
      run(bin + " --motion " + path("sit.bvh") + " --joint-map mano --metrics " + path("m.json"),
          &out),
      2);
  EXPECT_NE(out.find("16-joint MANO hand"), std::string::npos) << out;
  EXPECT_EQ(
      run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --weights 1,2,3",
          &out),
      2);
  EXPECT_NE(out.find("LP,LD,LT,LB"), std::string::npos) << out;
  EXPECT_EQ(
      run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") + " --weights 1,1,1,-1",
          &out),
      2);
  EXPECT_EQ(run(bin + " --motion " + path("sit.bvh") + " --out " + path("x.bvh") +
                    " --weights 1.3,1,0.9,0",
                &out),
            0)
      << out;
}

// The evaluation's outputs: per-frame CSV and joint positions, and the baselines. With the
// identity map, copy and ours agree; the grasp motion runs through --joint-map mano.
TEST_F(RetargetCli, FramesPositionsAndBaselines) {
  const std::string bin = HOI_RETARGET_BIN;
  ASSERT_EQ(run(std::string(HOI_PREPROCESS_BIN) + " template sit-motion --out " + path("sit.bvh")),
            0);
  std::string out;
  for (const char* b : {"ours", "copy", "no-ik"}) {
    ASSERT_EQ(
        run(bin + " --motion " + path("sit.bvh") + " --baseline " + b + " --frames " +
                path(std::string(b) + ".csv") + " --positions " + path(std::string(b) + "_pos.csv"),
            &out),
        0)
        << out;
  }
  auto lines = [&](const std::string& f) {
    std::ifstream in(path(f));
    std::vector<std::string> v;
    for (std::string l; std::getline(in, l);) v.push_back(l);
    return v;
  };
  const auto frames = lines("ours.csv");
  ASSERT_EQ(frames.size(), 151u);  // header + 150 frames
  EXPECT_EQ(frames[0].rfind("frame,solved,solve_ms", 0), 0u);
  const auto pos = lines("ours_pos.csv");
  ASSERT_EQ(pos.size(), 1u + 150u * 22u);
  EXPECT_EQ(pos[1].rfind("0,0,pelvis,-1,pelvis,", 0), 0u) << pos[1];
  // Identity map: every method puts the avatar where the person is (ours to solver precision).
  for (const char* b : {"ours", "copy", "no-ik"}) {
    const auto p = lines(std::string(b) + "_pos.csv");
    ASSERT_EQ(p.size(), pos.size());
    double worst = 0;
    for (std::size_t i = 1; i < p.size(); ++i) {
      double v[6];
      const std::size_t c = p[i].find(
          ',', p[i].find(',', p[i].find(',', p[i].find(',', p[i].find(',') + 1) + 1) + 1) + 1);
      ASSERT_EQ(std::sscanf(p[i].c_str() + c + 1, "%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2],
                            &v[3], &v[4], &v[5]),
                6);
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(v[k] - v[k + 3]));
    }
    EXPECT_LT(worst, 1e-3) << b;
  }
  ASSERT_EQ(
      run(std::string(HOI_PREPROCESS_BIN) + " template grasp-motion --out " + path("grasp.bvh"),
          &out),
      0)
      << out;
  ASSERT_EQ(run(bin + " --motion " + path("grasp.bvh") +
                    " --scale 0.01 --joint-map mano --preset hand-glass --out " + path("g.bvh") +
                    " --metrics " + path("g.json"),
                &out),
            0)
      << out;
}

}  // namespace
