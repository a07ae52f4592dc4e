// Contact targets (core/retarget/contacts.h) with known answers: I2 a translated or turned copy
// of I1 carries the person's offset along; raw fields given as planes move the target by the
// difference of the raw distances, scaled by the trust; degenerate triangles give nothing.
#include "core/retarget/contacts.h"

#include <gtest/gtest.h>

#include <numbers>

namespace hoi::retarget {
namespace {

// The unit square y = 0, x and z in [0, 1], as two triangles (normal +y).
geo::TriMesh square() {
  geo::TriMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(1, 0, 0)};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

// The field of the plane y = height (negative below) on a 5 cm grid around the square.
geo::DistanceGrid plane_field(double height) {
  geo::DistanceGrid g;
  g.origin = Vec3(-0.5, -0.5, -0.5);
  g.cell_m = 0.05;
  g.points = Eigen::Vector3i(41, 41, 41);
  g.values.resize(41u * 41u * 41u);
  for (std::size_t k = 0; k < 41; ++k) {
    for (std::size_t j = 0; j < 41; ++j) {
      for (std::size_t i = 0; i < 41; ++i) {
        g.values[i + 41 * (j + 41 * k)] =
            static_cast<float>(-0.5 + 0.05 * static_cast<double>(j) - height);
      }
    }
  }
  return g;
}

// The closest point of p on the square (p above it).
geo::ClosestPoint hit_above(const Vec3& p) {
  geo::ClosestPoint h;
  h.point = Vec3(p.x(), 0, p.z());
  h.distance = p.y();
  h.triangle = p.x() >= p.z() ? 1 : 0;  // {0,2,3} holds x > z
  return h;
}

TEST(Contacts, ATranslatedTargetCarriesTheOffset) {
  const geo::TriMesh i1 = square();
  geo::TriMesh i2 = i1;
  for (Vec3& v : i2.positions) v += Vec3(0.1, 0.2, -0.05);
  const ContactSurfaces s{&i1, &i2};
  for (const Vec3& p : {Vec3(0.3, 0.05, 0.4), Vec3(0.7, 0.02, 0.2), Vec3(0.5, 0.0, 0.5)}) {
    const auto t = object_contact_target(s, hit_above(p), p);
    ASSERT_TRUE(t.has_value());
    EXPECT_NEAR((*t - (p + Vec3(0.1, 0.2, -0.05))).norm(), 0.0, 1e-12) << p.transpose();
  }
}

TEST(Contacts, ATurnedTargetTurnsTheOffset) {
  // I2: the square turned 90° about z (its normal +y becomes −x): the joint 5 cm above the
  // square ends 5 cm beside the turned one, at the turned point.
  const geo::TriMesh i1 = square();
  geo::TriMesh i2 = i1;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ()).toRotationMatrix();
  for (Vec3& v : i2.positions) v = r * v;
  const ContactSurfaces s{&i1, &i2};
  const Vec3 p(0.3, 0.05, 0.4);
  const auto t = object_contact_target(s, hit_above(p), p);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR((*t - r * p).norm(), 0.0, 1e-12);
}

TEST(Contacts, AStretchedTargetKeepsTheDistanceNotTheScale) {
  // I2 twice as large in x and z: the corresponding point scales, the 5 cm offset does not.
  const geo::TriMesh i1 = square();
  geo::TriMesh i2 = i1;
  for (Vec3& v : i2.positions) v = Vec3(2 * v.x(), v.y(), 2 * v.z());
  const ContactSurfaces s{&i1, &i2};
  const Vec3 p(0.3, 0.05, 0.4);
  const auto t = object_contact_target(s, hit_above(p), p);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR((*t - Vec3(0.6, 0.05, 0.8)).norm(), 0.0, 1e-12);
}

TEST(Contacts, RawFieldsMoveTheTargetByTheDifferenceOfTheRawDistances) {
  // The raw source's top is 0.5 cm above I1, the raw target's 1.5 cm above I2 (I2 = I1): the
  // joint rises 1 cm, keeping the person's distance to the real surface. With the raw target
  // 3 cm above I2 the surfaces are 3 cm apart, the trust is 1/2: it rises 1.25 cm of 2.5.
  const geo::TriMesh i1 = square();
  const geo::DistanceGrid src = plane_field(0.005), near = plane_field(0.015),
                          far = plane_field(0.03);
  const Vec3 p(0.3, 0.05, 0.4);
  const ContactSurfaces full{&i1, &i1, &src, &near};
  const auto t = object_contact_target(full, hit_above(p), p);
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR((*t - (p + Vec3(0, 0.01, 0))).norm(), 0.0, 1e-6);
  const ContactSurfaces half{&i1, &i1, &src, &far};
  const auto h = object_contact_target(half, hit_above(p), p);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR((*h - (p + Vec3(0, 0.0125, 0))).norm(), 0.0, 1e-6);
  ContactSurfaces off = full;
  off.raw_contacts = false;
  EXPECT_NEAR((*object_contact_target(off, hit_above(p), p) - p).norm(), 0.0, 1e-12);
  const ContactSurfaces no_source{&i1, &i1, nullptr, &near};
  EXPECT_NEAR((*object_contact_target(no_source, hit_above(p), p) - p).norm(), 0.0, 1e-12);
}

TEST(Contacts, TrustFadesFromTwoToFourCentimetres) {
  EXPECT_DOUBLE_EQ(raw_contact_trust(0.0), 1.0);
  EXPECT_DOUBLE_EQ(raw_contact_trust(0.02), 1.0);
  EXPECT_DOUBLE_EQ(raw_contact_trust(0.03), 0.5);
  EXPECT_DOUBLE_EQ(raw_contact_trust(0.04), 0.0);
  EXPECT_DOUBLE_EQ(raw_contact_trust(1.0), 0.0);
}

TEST(Contacts, DegenerateTrianglesGiveNoTarget) {
  const geo::TriMesh i1 = square();
  geo::TriMesh flat = i1;
  flat.positions[2] = flat.positions[0];  // triangle {0, 1, 2} collapses on I2
  const Vec3 p(0.2, 0.05, 0.6);           // above triangle 0
  EXPECT_FALSE(object_contact_target(ContactSurfaces{&i1, &flat}, hit_above(p), p).has_value());
  EXPECT_FALSE(object_contact_target(ContactSurfaces{&flat, &i1}, hit_above(p), p).has_value());
}

}  // namespace
}  // namespace hoi::retarget
