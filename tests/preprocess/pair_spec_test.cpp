#include "preprocess/pair_spec.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "preprocess/mesh_io.h"
#include "tests/preprocess/test_meshes.h"

namespace hoi::pre {
namespace {

using ::testing::HasSubstr;

// A directory with two small meshes the specs below name.
class PairSpecTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) / "pair_spec_test";
    std::filesystem::create_directories(dir_);
    ASSERT_TRUE(
        write_tri_mesh((dir_ / "a.obj").string(), test::box_mesh(Vec3(0, 0, 0), Vec3(1, 1, 1)))
            .ok());
    ASSERT_TRUE(
        write_tri_mesh((dir_ / "b.obj").string(), test::box_mesh(Vec3(0, 0, 0), Vec3(1, 2, 1)))
            .ok());
  }
  Result<PairSpec> parse(const std::string& text) {
    return parse_pair_spec(text, "pair.yaml", dir_);
  }

  std::filesystem::path dir_;
};

TEST_F(PairSpecTest, MinimalSpecTakesTheDefaults) {
  auto spec = parse("source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\n");
  ASSERT_TRUE(spec.ok()) << spec.status().to_string();
  EXPECT_EQ(spec->source.mesh, (dir_ / "a.obj").lexically_normal().string());
  EXPECT_TRUE(spec->floor);
  EXPECT_TRUE(spec->map.space.floor_mode);
  EXPECT_TRUE(spec->correspond.floor);
  EXPECT_EQ(spec->source.import.metres_per_unit, 0.0);
  EXPECT_EQ(spec->source.import.up, UpAxis::kFromFile);
  EXPECT_EQ(spec->source.placement.mode, Placement::Mode::kAuto);
  EXPECT_EQ(spec->source.clean.surface.cells, Genus0Options{}.cells);
  EXPECT_EQ(spec->source.clean.target_vertices, 3000);
  EXPECT_TRUE(spec->correspond.rigid_icp);
  EXPECT_TRUE(spec->landmarks.empty());
  EXPECT_EQ(spec->map.space.radius_edge_ratio, 1.6);
}

TEST_F(PairSpecTest, EveryFieldIsRead) {
  const char* text = R"(version: 1
source:
  mesh: a.obj
  units: 0.01
  up: z
  placement: {center: true, yaw_deg: 90, translation: [0.1, 0, -0.2]}
  clean: {resolution: 80}
target:
  mesh: b.obj
  units: auto
  up: y
  placement: file
floor: false
landmarks:
  - {name: seat_center, source: [0, 0.45, 0], target: [0, 0.4, 0]}
  - name: back_top
    source: [0, 0.9, -0.2]
    target: [0, 0.8, -0.25]
clean: {resolution: 40, target_vertices: 1200, fill_max_voxels: 3, shrink_steps: 90}
correspond:
  rigid_icp: false
  rigid_iterations: 12
  rigid_trim_fraction: 0.8
  rigid_max_angle_deg: 45
  stiffness: [30, 3]
  iterations_per_stiffness: 2
  landmark_weight: 5
  max_match_distance: 0.2
  max_normal_angle_deg: 45
  match_facing: true
  alignment: revolution
map:
  radius_m: 2.5
  quality: 2.0
  max_tet_volume_m3: 0.001
  outer_edge_m: auto
  floor_sink_m: 0.002
  untangle: false
  untangle_time_limit_s: 5
  lbfgs_history: 16
  contact_slack_factor: 50
)";
  auto spec = parse(text);
  ASSERT_TRUE(spec.ok()) << spec.status().to_string();
  const PairSpec& s = *spec;
  EXPECT_EQ(s.source.import.metres_per_unit, 0.01);
  EXPECT_EQ(s.source.import.up, UpAxis::kZ);
  EXPECT_EQ(s.source.placement.mode, Placement::Mode::kExplicit);
  EXPECT_EQ(s.source.placement.translation_m, Vec3(0.1, 0, -0.2));
  EXPECT_EQ(s.source.placement.yaw_deg, 90.0);
  EXPECT_TRUE(s.source.placement.center);
  EXPECT_FALSE(s.target.placement.center);
  EXPECT_EQ(s.source.clean.surface.cells, 80);      // the object's own override
  EXPECT_EQ(s.source.clean.target_vertices, 1200);  // from the shared block
  EXPECT_EQ(s.target.clean.surface.cells, 40);
  EXPECT_EQ(s.target.clean.surface.fill_max_voxels, 3.0);
  EXPECT_EQ(s.target.clean.shrink.max_steps, 90);
  EXPECT_EQ(s.target.import.metres_per_unit, 0.0);
  EXPECT_EQ(s.target.import.up, UpAxis::kY);
  EXPECT_EQ(s.target.placement.mode, Placement::Mode::kFile);
  EXPECT_FALSE(s.floor);
  EXPECT_FALSE(s.map.space.floor_mode);
  EXPECT_FALSE(s.correspond.floor);
  ASSERT_EQ(s.landmarks.size(), 2u);
  EXPECT_EQ(s.landmarks[1].name, "back_top");
  EXPECT_EQ(s.landmarks[1].target, Vec3(0, 0.8, -0.25));
  EXPECT_FALSE(s.correspond.rigid_icp);
  EXPECT_EQ(s.correspond.rigid.max_iterations, 12);
  EXPECT_EQ(s.correspond.rigid.trim_fraction, 0.8);
  EXPECT_EQ(s.correspond.rigid.max_angle_deg, 45.0);
  EXPECT_EQ(s.correspond.stiffness, (std::vector<double>{30, 3}));
  EXPECT_EQ(s.correspond.iterations_per_stiffness, 2);
  EXPECT_EQ(s.correspond.landmark_weight, 5.0);
  EXPECT_EQ(s.correspond.max_match_distance, 0.2);
  EXPECT_EQ(s.correspond.max_normal_angle_deg, 45.0);
  EXPECT_TRUE(s.correspond.match_facing);
  EXPECT_EQ(s.correspond.alignment, CorrespondOptions::Alignment::kRevolution);
  EXPECT_EQ(s.map.space.outer_radius_m, 2.5);
  EXPECT_EQ(s.map.space.radius_edge_ratio, 2.0);
  EXPECT_EQ(s.map.space.max_tet_volume_m3, 0.001);
  EXPECT_EQ(s.map.space.outer_edge_m, 0.0);
  EXPECT_EQ(s.floor_sink_m, 0.002);
  EXPECT_FALSE(s.map.untangle_enabled);
  EXPECT_EQ(s.map.untangle.time_limit_s, 5.0);
  EXPECT_EQ(s.map.untangle.lbfgs_history, 16);
  EXPECT_EQ(s.map.contact_slack_factor, 50.0);
  EXPECT_TRUE(s.auto_landmarks);  // the default
}

struct BadCase {
  const char* yaml;
  const char* where;  // "line:column: key.path"
  const char* what;
};

// Each malformed spec is refused with the key path and the position of the offending node.
TEST_F(PairSpecTest, MalformedSpecsNameTheKeyAndTheLine) {
  const BadCase cases[] = {
      {"source:\n  mesh: a.obj\n  colour: red\ntarget:\n  mesh: b.obj\n",
       "pair.yaml:3:3: source.colour", "unknown key"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nflor: true\n", "pair.yaml:5:1: flor",
       "unknown key"},
      {"source:\n  mesh: a.obj\n  units: cm\ntarget:\n  mesh: b.obj\n",
       "pair.yaml:3:10: source.units", "expected a number or \"auto\""},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nfloor: 3\n", "pair.yaml:5:8: floor",
       "expected true or false"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nclean:\n  resolution: 4\n",
       "pair.yaml:6:15: clean.resolution", "must lie in [8, 512]"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nmap:\n  contact_slack_factor: 0.5\n",
       "pair.yaml:6:25: map.contact_slack_factor", "must lie in [1, 1e+06]"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nclean:\n  resolution: \"64\"\n",
       "pair.yaml:6:15: clean.resolution", "expected an integer"},
      {"source:\n  mesh: missing.obj\ntarget:\n  mesh: b.obj\n", "pair.yaml:2:9: source.mesh",
       "does not exist"},
      {"source:\n  mesh: a.obj\ntarget:\n  up: y\n", "pair.yaml:4:3: target",
       "missing required key 'mesh'"},
      {"source:\n  mesh: a.obj\n", "pair.yaml:1:1", "missing required key 'target'"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nlandmarks:\n  - {name: a, source: [0, 1], "
       "target: [0, 1, 2]}\n",
       "pair.yaml:6:23: landmarks[0].source", "three numbers"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nlandmarks:\n  - {name: a, source: [0, 0, "
       "0], target: [0, 1, 2]}\n"
       "  - {name: a, source: [0, 0, 0], target: [0, 1, 2]}\n",
       "pair.yaml:7:12: landmarks[1].name", "named twice"},
      {"source:\n  mesh: a.obj\n  placement: centre\ntarget:\n  mesh: b.obj\n",
       "pair.yaml:3:14: source.placement", "expected auto, file or a map"},
      {"source:\n  mesh: a.obj\n  up: x\ntarget:\n  mesh: b.obj\n", "pair.yaml:3:7: source.up",
       "expected file, y or z"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\ncorrespond:\n  stiffness: [10, -1]\n",
       "pair.yaml:6:19: correspond.stiffness[1]", "must lie in"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\ncorrespond: {alignment: pca}\n",
       "pair.yaml:5:25: correspond.alignment", "expected bbox or revolution"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\ncorrespond: {alignment: revolution}\n",
       "pair.yaml", "revolution alignment is for objects without a floor"},
      {"source:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\nmap: {quality: fine}\n",
       "pair.yaml:5:16: map.quality", "expected a number"},
      {"version: 2\nsource:\n  mesh: a.obj\ntarget:\n  mesh: b.obj\n", "pair.yaml:1:10: version",
       "unsupported spec version 2"},
      {"source:\n  mesh: a.obj\n  mesh: b.obj\ntarget:\n  mesh: b.obj\n",
       "pair.yaml:3:3: source.mesh", "duplicate key"},
      {"source: [a.obj]\ntarget:\n  mesh: b.obj\n", "pair.yaml:1:9: source", "expected a map"},
      {"source:\n  mesh: a.obj\n target: 1\n", "pair.yaml:3:", "not valid YAML"},
      {"", "pair.yaml", "expected a map"},
  };
  for (const BadCase& c : cases) {
    auto spec = parse(c.yaml);
    ASSERT_FALSE(spec.ok()) << c.yaml;
    EXPECT_THAT(spec.status().message(), HasSubstr(c.where)) << c.yaml;
    EXPECT_THAT(spec.status().message(), HasSubstr(c.what)) << c.yaml;
  }
}

TEST_F(PairSpecTest, EveryProblemIsListedAndMissingFilesAreNotFound) {
  auto spec = parse("source:\n  mesh: nope.obj\n  units: -1\ntarget:\n  mesh: b.obj\n  extra: 1\n");
  ASSERT_FALSE(spec.ok());
  const std::string& m = spec.status().message();
  EXPECT_THAT(m, HasSubstr("source.mesh"));
  EXPECT_THAT(m, HasSubstr("source.units"));
  EXPECT_THAT(m, HasSubstr("target.extra"));
  EXPECT_EQ(spec.status().code(), StatusCode::kInvalidArgument);
  auto missing = parse("source:\n  mesh: nope.obj\ntarget:\n  mesh: b.obj\n");
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(load_pair_spec((dir_ / "no_such_spec.yaml").string()).status().code(),
            StatusCode::kNotFound);
}

TEST_F(PairSpecTest, RelativeMeshPathsResolveAgainstTheSpecFile) {
  const std::filesystem::path sub = dir_ / "specs";
  std::filesystem::create_directories(sub);
  std::ofstream(sub / "pair.yaml")
      << "source:\n  mesh: ../a.obj\ntarget:\n  mesh: " << (dir_ / "b.obj").string() << "\n";
  auto spec = load_pair_spec((sub / "pair.yaml").string());
  ASSERT_TRUE(spec.ok()) << spec.status().to_string();
  EXPECT_EQ(std::filesystem::path(spec->source.mesh), (dir_ / "a.obj").lexically_normal());
}

// Seeded mutations of a valid spec (bytes dropped, duplicated, replaced) never crash the reader:
// each either parses or fails with a message.
TEST_F(PairSpecTest, MutatedSpecsNeverCrash) {
  const std::string valid =
      "source:\n  mesh: a.obj\n  units: 0.01\n  placement: {translation: [0, 0, 0], yaw_deg: "
      "10}\ntarget:\n  mesh: b.obj\n"
      "landmarks:\n  - {name: s, source: [0, 1, 0], target: [0, 1, 0]}\nclean: {resolution: "
      "40}\nmap: {quality: 1.8}\n";
  std::mt19937 rng(31);
  int refused = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string text = valid;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text.erase(at, 1);
          break;
        case 1:
          text.insert(at, 1, text[rng() % text.size()]);
          break;
        default:
          text[at] = "-:[]{}, \n\"'#!&*9x"[rng() % 18];
          break;
      }
    }
    auto spec = parse(text);
    if (!spec.ok()) {
      ++refused;
      EXPECT_FALSE(spec.status().message().empty());
      EXPECT_NE(spec.status().code(), StatusCode::kInternal) << text << "\n"
                                                             << spec.status().to_string();
    }
  }
  EXPECT_GT(refused, 100);
}

TEST(Landmarks, AFileHoldsTheListAloneOrUnderItsKey) {
  auto a = parse_landmarks("- {name: seat, source: [0, 0.45, 0], target: [0, 0.4, 0]}\n", "l.yaml");
  ASSERT_TRUE(a.ok()) << a.status().to_string();
  ASSERT_EQ(a->size(), 1u);
  EXPECT_EQ((*a)[0].target, Vec3(0, 0.4, 0));
  auto b = parse_landmarks(
      "landmarks:\n  - {name: seat, source: [0, 0.45, 0], target: [0, 0.4, 0]}\n"
      "  - {name: back, source: [0, 0.9, 0], target: [0, 0.8, 0]}\n",
      "l.yaml");
  ASSERT_TRUE(b.ok()) << b.status().to_string();
  EXPECT_EQ(b->size(), 2u);
  auto c = parse_landmarks("landmarks:\n  - {name: seat, source: [0, 0.45], target: [0, 0.4, 0]}\n",
                           "l.yaml");
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(c.status().message(), HasSubstr("l.yaml:2:"));
  EXPECT_FALSE(parse_landmarks("marks: []\n", "l.yaml").ok());
  EXPECT_FALSE(parse_landmarks("{}\n", "l.yaml").ok());
  EXPECT_FALSE(parse_landmarks("[unclosed\n", "l.yaml").ok());
}

TEST(Placement, AutoCentresOnTheFloorAndExplicitTurnsAboutY) {
  geo::TriMesh m = test::box_mesh(Vec3(1, 2, 3), Vec3(2, 4, 5));
  apply_placement({}, &m);
  const auto box = geo::bounding_box(m);
  EXPECT_LT((box.min() - Vec3(-0.5, 0, -1)).norm(), 1e-12);
  geo::TriMesh n = test::box_mesh(Vec3(1, 0, 0), Vec3(2, 1, 1));
  apply_placement(
      {.mode = Placement::Mode::kExplicit, .translation_m = Vec3(0, 0, 1), .yaw_deg = 90}, &n);
  // (1, 0, 0) turned 90° counter-clockwise seen from above goes to (0, 0, -1), then + (0, 0, 1).
  EXPECT_LT((n.positions[0] - Vec3(0, 0, 0)).norm(), 1e-12);
  // Centred first, then turned: the box's centre stays on the axis.
  geo::TriMesh c = test::box_mesh(Vec3(1, 2, 3), Vec3(2, 4, 5));
  apply_placement({.mode = Placement::Mode::kExplicit, .yaw_deg = 90, .center = true}, &c);
  const auto cbox = geo::bounding_box(c);
  EXPECT_LT((cbox.min() - Vec3(-1, 0, -0.5)).norm(), 1e-12);
  geo::TriMesh f = test::box_mesh(Vec3(1, 2, 3), Vec3(2, 4, 5));
  apply_placement({.mode = Placement::Mode::kFile}, &f);
  EXPECT_EQ(f.positions, test::box_mesh(Vec3(1, 2, 3), Vec3(2, 4, 5)).positions);
}

}  // namespace
}  // namespace hoi::pre
