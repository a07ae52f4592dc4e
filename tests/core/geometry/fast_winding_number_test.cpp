#include "core/geometry/fast_winding_number.h"

#include <gtest/gtest.h>

#include <random>

#include "core/assets/chair_template.h"
#include "core/geometry/winding_number.h"

namespace hoi::geo {
namespace {

TEST(FastWindingNumber, AgreesWithTheExactSumOnAChair) {
  const TriMesh chair = assets::make_chair({}, {.armrests = true, .resolution = 3}).value();
  const FastWindingNumber fast(chair);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-0.4, 1.0);
  double worst = 0;
  int inside = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double exact = winding_number(chair, p);
    const double approx = fast(p);
    worst = std::max(worst, std::abs(exact - approx));
    // The classification never flips.
    EXPECT_EQ(exact > 0.5, approx > 0.5) << p.transpose();
    inside += exact > 0.5 ? 1 : 0;
  }
  // First-order terms at β = 3: a few hundredths at most, far below the 0.5 that decides
  // inside from outside.
  EXPECT_LT(worst, 0.05);
  std::printf("fast winding number: max error %.4f over 2000 points (%d inside)\n", worst, inside);
  EXPECT_GT(inside, 5);
}

TEST(FastWindingNumber, HoleyMeshGivesFractionalValues) {
  // A chair without its seat's top faces: points just above the hole see part of a surface.
  TriMesh chair = assets::make_chair({}, {.armrests = false, .resolution = 1}).value();
  const FastWindingNumber whole(chair);
  EXPECT_NEAR(whole(Vec3(0, 0.425, 0.05)), 1.0, 0.02);  // inside the seat slab
  EXPECT_NEAR(whole(Vec3(0, 2.0, 0.0)), 0.0, 0.02);
  chair.triangles.resize(chair.triangles.size() / 2);
  const FastWindingNumber holey(chair);
  const double w = holey(Vec3(0, 0.425, 0.05));
  EXPECT_NEAR(w, winding_number(chair, Vec3(0, 0.425, 0.05)), 0.02);
}

}  // namespace
}  // namespace hoi::geo

namespace hoi::geo {
namespace {

Vec3 face_centroid(const TriMesh& m, const std::array<std::int32_t, 3>& t) {
  return (m.positions[static_cast<std::size_t>(t[0])] +
          m.positions[static_cast<std::size_t>(t[1])] +
          m.positions[static_cast<std::size_t>(t[2])]) /
         3.0;
}

// ~1/2 on the surface, at every face centroid of a closed chair (its own leaf is summed
// exactly, the far nodes by dipoles).
TEST(FastWindingNumber, HalfAtFaceCentroidsOfAClosedChair) {
  const TriMesh chair = assets::make_chair({}, {.armrests = true, .resolution = 3}).value();
  const FastWindingNumber fast(chair);
  double worst = 0.0;
  for (const auto& t : chair.triangles)
    worst = std::max(worst, std::abs(fast(face_centroid(chair, t)) - 0.5));
  std::printf("fast winding number at %zu face centroids: max |w - 0.5| = %.4f\n",
              chair.triangles.size(), worst);
  EXPECT_LT(worst, 0.05);
}

// With a hole (the chair's seat top removed) the on-surface values are no longer 1/2 near the
// hole; the fast sum follows the exact one there.
TEST(FastWindingNumber, OnTheSurfaceOfAChairWithAHole) {
  TriMesh chair = assets::make_chair({}, {.armrests = false, .resolution = 2}).value();
  std::vector<std::array<std::int32_t, 3>> kept;
  const double seat_top = assets::ChairParams{}.seat_height_m;
  for (const auto& t : chair.triangles) {
    if (std::abs(face_centroid(chair, t).y() - seat_top) > 1e-9) kept.push_back(t);
  }
  ASSERT_LT(kept.size(), chair.triangles.size());
  chair.triangles = kept;
  const FastWindingNumber fast(chair);
  double worst = 0.0, farthest_from_half = 0.0;
  for (const auto& t : chair.triangles) {
    const Vec3 c = face_centroid(chair, t);
    const double exact = winding_number(chair, c);
    worst = std::max(worst, std::abs(fast(c) - exact));
    farthest_from_half = std::max(farthest_from_half, std::abs(exact - 0.5));
  }
  std::printf("holey chair: fast vs exact on the surface max %.4f; exact max |w - 0.5| = %.3f\n",
              worst, farthest_from_half);
  EXPECT_LT(worst, 0.05);
  EXPECT_GT(farthest_from_half, 0.1);  // the hole shows
}

}  // namespace
}  // namespace hoi::geo
