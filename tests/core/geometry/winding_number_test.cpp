#include "core/geometry/winding_number.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/assets/chair_template.h"
#include "tests/core/test_meshes.h"

namespace hoi::geo {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(SolidAngle, OctantTriangle) {
  // (e1, e2, e3) seen from the origin covers one octant: 4π/8. Its right-hand normal points
  // away from the origin, so the origin is behind it: positive.
  EXPECT_NEAR(solid_angle(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()), kPi / 2,
              1e-14);
  EXPECT_NEAR(solid_angle(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitZ(), Vec3::UnitY()), -kPi / 2,
              1e-14);
  // Seen from the far side the same triangle covers less and has the opposite sign.
  EXPECT_LT(solid_angle(Vec3::Constant(1.0), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()), 0.0);
}

TEST(SolidAngle, TinyWhenFarAndZeroInPlaneOutside) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  const double far = solid_angle(Vec3(0.3, 0.3, -1000.0), a, b, c);
  EXPECT_GT(far, 0.0);
  EXPECT_NEAR(far, 0.5 / (1000.0 * 1000.0), 1e-9);  // area / distance^2
  EXPECT_NEAR(solid_angle(Vec3(5, 5, 0), a, b, c), 0.0, 1e-15);
}

TEST(SolidAngle, ApproachesHalfSphereJustBehindTheCentroid) {
  const Vec3 a(-1, -1, 0), b(1, -1, 0), c(0, 1, 0);
  EXPECT_NEAR(solid_angle(Vec3(0, -0.2, -1e-9), a, b, c), 2 * kPi, 1e-6);
  EXPECT_NEAR(solid_angle(Vec3(0, -0.2, 1e-9), a, b, c), -2 * kPi, 1e-6);
}

TEST(WindingNumber, CubeInsideOneOutsideZero) {
  const TriMesh cube = test::cube();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 2.0);
  int inside = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double dist_to_surface =
        std::min(p.array().abs().minCoeff(), (p.array() - 1.0).abs().minCoeff());
    if (dist_to_surface < 1e-6) continue;
    const bool in = (p.array() > 0.0).all() && (p.array() < 1.0).all();
    inside += in ? 1 : 0;
    EXPECT_NEAR(winding_number(cube, p), in ? 1.0 : 0.0, 1e-9) << p.transpose();
  }
  EXPECT_GT(inside, 40);  // the cube is 1/27 of the sampled volume
}

TEST(WindingNumber, NearTheSurfaceAndFarAway) {
  const TriMesh cube = test::cube();
  EXPECT_NEAR(winding_number(cube, Vec3(0.3, 0.6, 1e-7)), 1.0, 1e-6);
  EXPECT_NEAR(winding_number(cube, Vec3(0.3, 0.6, -1e-7)), 0.0, 1e-6);
  EXPECT_NEAR(winding_number(cube, Vec3(1e6, -3e6, 2e6)), 0.0, 1e-12);
  EXPECT_NEAR(winding_number(cube, Vec3::Constant(0.5)), 1.0, 1e-14);
}

TEST(WindingNumber, ReversedOrientationIsMinusOne) {
  TriMesh cube = test::cube();
  for (auto& t : cube.triangles) std::swap(t[1], t[2]);
  EXPECT_NEAR(winding_number(cube, Vec3::Constant(0.5)), -1.0, 1e-14);
}

TEST(WindingNumber, OpenMeshGivesFractionalValues) {
  TriMesh cube = test::cube();
  cube.triangles.erase(cube.triangles.begin() + 2, cube.triangles.begin() + 4);  // drop x = 1
  const double w = winding_number(cube, Vec3::Constant(0.5));
  // The missing face subtends a sixth of the sphere from the centre.
  EXPECT_NEAR(w, 5.0 / 6.0, 1e-12);
}

TEST(WindingNumber, NestedAndDisjointShells) {
  const TriMesh outer = test::cube(Vec3::Constant(-2.0), 4.0);
  const TriMesh inner = test::cube();
  const TriMesh both = test::merge(outer, inner);
  EXPECT_NEAR(winding_number(both, Vec3::Constant(0.5)), 2.0, 1e-12);
  EXPECT_NEAR(winding_number(both, Vec3::Constant(-1.0)), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(both, Vec3::Constant(3.0)), 0.0, 1e-12);
}

TEST(WindingNumber, InvariantUnderRigidMotionAndScale) {
  const TriMesh cube = test::cube();
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  std::uniform_real_distribution<double> shift(-5.0, 5.0);
  std::uniform_real_distribution<double> scale(0.1, 10.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 r = test::random_rotation(rng);
    const double s = scale(rng);
    const Vec3 b(shift(rng), shift(rng), shift(rng));
    const TriMesh moved = test::transformed(cube, s * r, b);
    for (int i = 0; i < 20; ++i) {
      const Vec3 p(u(rng), u(rng), u(rng));
      EXPECT_NEAR(winding_number(moved, s * r * p + b), winding_number(cube, p), 1e-9);
    }
  }
}

// With back_angle_rad = 0 the chair is exactly a union of boxes, which is the oracle.
struct Box {
  Vec3 lo, hi;
  bool contains(const Vec3& p) const {
    return (p.array() > lo.array()).all() && (p.array() < hi.array()).all();
  }
  double distance_to_boundary(const Vec3& p) const {
    return std::min((p - lo).cwiseAbs().minCoeff(), (p - hi).cwiseAbs().minCoeff());
  }
};

std::vector<Box> chair_boxes(const assets::ChairParams& c, bool armrests) {
  const double w = c.seat_width_m / 2, d = c.seat_depth_m / 2, t = c.leg_thickness_m;
  const double h = c.seat_height_m, st = c.seat_thickness_m;
  std::vector<Box> boxes;
  for (double x : {-w, w - t}) {
    for (double z : {-d, d - t}) boxes.push_back({Vec3(x, 0, z), Vec3(x + t, h - st, z + t)});
  }
  boxes.push_back({Vec3(-w, h - st, -d), Vec3(w, h, d)});
  boxes.push_back({Vec3(-w, h, -d), Vec3(w, h + c.back_height_m, -d + t)});
  if (armrests) {
    const double a0 = h + c.armrest_height_m, a1 = a0 + c.armrest_thickness_m;
    for (double x : {-w, w - t}) boxes.push_back({Vec3(x, a0, -d + t), Vec3(x + t, a1, d)});
  }
  return boxes;
}

TEST(WindingNumber, ChairInsideOneOutsideZero) {
  assets::ChairParams params;
  params.back_angle_rad = 0.0;
  for (bool armrests : {false, true}) {
    const Result<TriMesh> chair = assets::make_chair(params, {armrests, 1});
    ASSERT_TRUE(chair.ok()) << chair.status().to_string();
    const std::vector<Box> boxes = chair_boxes(params, armrests);
    const Eigen::AlignedBox3d bounds = bounding_box(*chair);
    std::mt19937 rng(armrests ? 13 : 14);
    int inside = 0, tested = 0;
    for (int i = 0; i < 1500; ++i) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        std::uniform_real_distribution<double> u(bounds.min()[a] - 0.05, bounds.max()[a] + 0.05);
        p[a] = u(rng);
      }
      bool in = false;
      bool near = false;
      for (const Box& b : boxes) {
        in = in || b.contains(p);
        near = near || b.distance_to_boundary(p) < 1e-4;
      }
      if (near) continue;
      ++tested;
      inside += in ? 1 : 0;
      EXPECT_NEAR(winding_number(*chair, p), in ? 1.0 : 0.0, 1e-6)
          << p.transpose() << " armrests " << armrests;
    }
    EXPECT_GT(inside, 30);
    EXPECT_GT(tested, 1000);
  }
}

TEST(WindingNumber, TiltedChairSeatAndLegsAreInside) {
  const assets::ChairParams params;  // default tilt
  const Result<TriMesh> chair = assets::make_chair(params, {true, 2});
  ASSERT_TRUE(chair.ok());
  const double h = params.seat_height_m, w = params.seat_width_m / 2;
  const double d = params.seat_depth_m / 2, t = params.leg_thickness_m;
  EXPECT_NEAR(winding_number(*chair, Vec3(0, h - params.seat_thickness_m / 2, 0)), 1.0, 1e-9);
  EXPECT_NEAR(winding_number(*chair, Vec3(w - t / 2, 0.1, d - t / 2)), 1.0, 1e-9);
  EXPECT_NEAR(winding_number(*chair, Vec3(0, 0.1, 0)), 0.0, 1e-9);               // under the seat
  EXPECT_NEAR(winding_number(*chair, Vec3(0, h + 0.1, 0)), 0.0, 1e-9);           // sitting space
  EXPECT_NEAR(winding_number(*chair, Vec3(0, h + 0.1, -d + t / 2)), 1.0, 1e-9);  // low back
  EXPECT_NEAR(winding_number(*chair, Vec3(0, 5, 0)), 0.0, 1e-9);
}

}  // namespace
}  // namespace hoi::geo

namespace hoi::geo {
namespace {

// On the surface the winding number is 1/2: the mean of the limits from either side. At a face
// centroid the face itself contributes its principal value 0, the rest of a closed surface half
// of the full sphere.
Vec3 centroid(const TriMesh& m, const std::array<std::int32_t, 3>& t) {
  return (m.positions[static_cast<std::size_t>(t[0])] +
          m.positions[static_cast<std::size_t>(t[1])] +
          m.positions[static_cast<std::size_t>(t[2])]) /
         3.0;
}

TEST(WindingNumber, HalfAtEveryFaceCentroidOfAClosedMesh) {
  for (const TriMesh& mesh : {test::cube(), assets::make_chair({}, {true, 2}).value()}) {
    double worst = 0.0;
    for (const auto& t : mesh.triangles)
      worst = std::max(worst, std::abs(winding_number(mesh, centroid(mesh, t)) - 0.5));
    EXPECT_LT(worst, 1e-9) << mesh.triangles.size() << " triangles";
  }
}

// Solid angle of the unit square {x = 1, 0 <= y, z <= 1} seen from p (x < 1), by the closed form
// for a rectangle seen from above one corner, atan(ab / (d sqrt(a² + b² + d²))), combined over
// the four corners with signs (inclusion–exclusion); independent of solid_angle().
double unit_square_solid_angle(const Vec3& p) {
  const double d = 1.0 - p.x();
  auto corner = [&](double a, double b) {
    return std::atan(a * b / (d * std::sqrt(a * a + b * b + d * d)));
  };
  const double y0 = -p.y(), y1 = 1.0 - p.y(), z0 = -p.z(), z1 = 1.0 - p.z();
  return corner(y1, z1) - corner(y0, z1) - corner(y1, z0) + corner(y0, z0);
}

// A cube without its x = 1 face: at a centroid of the remaining faces the value is 1/2 minus
// what the missing face would have added, Ω/4π.
TEST(WindingNumber, OnTheSurfaceOfAMeshWithAHole) {
  TriMesh open = test::cube();
  open.triangles.erase(open.triangles.begin() + 2, open.triangles.begin() + 4);  // the x = 1 quad
  int tested = 0;
  for (const auto& t : open.triangles) {
    const Vec3 c = centroid(open, t);
    const double expected = 0.5 - unit_square_solid_angle(c) / (4.0 * kPi);
    EXPECT_NEAR(winding_number(open, c), expected, 1e-9) << c.transpose();
    EXPECT_GT(unit_square_solid_angle(c), 0.1);  // the hole is seen: not just 1/2 again
    ++tested;
  }
  EXPECT_EQ(tested, 10);
}

}  // namespace
}  // namespace hoi::geo
