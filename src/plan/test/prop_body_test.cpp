// A prop's solid (plan/prop_body.hpp): it reaches up to its part, the clearance below it on a flat
// and on an inclined underside, and never into it.
#include "plan/prop_body.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/convex.hpp"
#include "geometry/distance.hpp"

namespace baustelle::plan {
namespace {

/// A 1 x 1 x 0.2 m slab centred at c, turned by angle about y.
Part slab(const Vec3& c, double angle) {
  std::vector<Vec3> corners;
  for (const double x : {-0.5, 0.5})
    for (const double y : {-0.5, 0.5})
      for (const double z : {-0.1, 0.1}) corners.emplace_back(x, y, z);
  Part p;
  p.id = "P";
  p.geometry = convexHull(corners);
  p.X_WP = Pose::Identity();
  p.X_WP.linear() = Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix();
  p.X_WP.translation() = c;
  return p;
}

double distanceTo(const PropBody& b, const Part& part) {
  return signedDistance(b.shape, b.X_WS,
                        Shape(Convex(std::make_shared<ConvexPolytope>(part.geometry))), part.X_WP)
      .distance;
}

TEST(PropBody, StandsOnTheGroundUpToTheClearanceUnderAFlatUnderside) {
  const Part part = slab(Vec3(2, 1, 3.1), 0);
  const std::optional<PropBody> b = propBody(Vec3(2.2, 0.9, 3.0), 0.05, &part);
  ASSERT_TRUE(b);
  EXPECT_DOUBLE_EQ(b->shape.radius, 0.05);
  // The foot on the ground, the axis through the head.
  EXPECT_NEAR(b->X_WS.translation().z() - 0.5 * b->shape.length, 0, 1e-12);
  EXPECT_NEAR(b->X_WS.translation().x(), 2.2, 1e-12);
  EXPECT_NEAR(b->X_WS.translation().y(), 0.9, 1e-12);
  EXPECT_NEAR(b->shape.length, 3.0 - kPropHeadClearance, 1e-12);
  EXPECT_NEAR(distanceTo(*b, part), kPropHeadClearance, 1e-8);
}

TEST(PropBody, KeepsTheClearanceUnderAnInclinedUnderside) {
  const double angle = 30 * std::numbers::pi / 180, r = 0.08;
  const Part part = slab(Vec3(0, 0, 3), angle);
  // The head where the vertical through the centre leaves the underside: 0.1 / cos(angle) below.
  const Vec3 top(0, 0, 3 - 0.1 / std::cos(angle));
  const std::optional<PropBody> b = propBody(top, r, &part);
  ASSERT_TRUE(b);
  // The rim's downhill side is where the underside is lowest over the shaft: r tan(angle) below
  // the head; the gap there is the clearance, vertically, so clearance cos(angle) to the face.
  EXPECT_NEAR(b->shape.length, top.z() - r * std::tan(angle) - kPropHeadClearance, 1e-9);
  EXPECT_NEAR(distanceTo(*b, part), kPropHeadClearance * std::cos(angle), 1e-8);
  // A shaft up to the head would cut into the part.
  PropBody tall = *b;
  tall.shape.length = top.z();
  tall.X_WS.translation().z() = 0.5 * top.z();
  EXPECT_LT(distanceTo(tall, part), -0.01);
}

TEST(PropBody, NoSolidWithoutRoomAboveTheGround) {
  EXPECT_FALSE(propBody(Vec3(0, 0, 0.5 * kPropHeadClearance), 0.05, nullptr));
  const std::optional<PropBody> b = propBody(Vec3(1, 2, 2), 0.05, nullptr);
  ASSERT_TRUE(b);
  EXPECT_NEAR(b->shape.length, 2 - kPropHeadClearance, 1e-12);
}

}  // namespace
}  // namespace baustelle::plan
