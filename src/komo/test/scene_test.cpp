#include "komo/scene.hpp"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "geometry/distance.hpp"

namespace baustelle::komo {
namespace {

// The static world through the collision layer finds exactly the pairs a brute-force loop over
// the statics finds (a robot's own fixed bodies excepted).
TEST(Scene, CollisionSceneQueryEqualsBruteForce) {
  const auto& w = test::pavilion();
  const Scene scene = test::sceneFor(w, {100}, {101, 102});
  ASSERT_EQ(scene.collision.size(), static_cast<int>(scene.statics.size()));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Shape probe = Box{Vec3(2.0, 1.0, 0.5)};
  CollisionWorkspace ws;
  std::vector<CollisionPair> pairs;
  int found = 0;
  for (int q = 0; q < 200; ++q) {
    // Near a random static object, so that some pairs are within the margin.
    const StaticObject& near = scene.statics[rng() % scene.statics.size()];
    Pose X = Pose::Identity();
    X.linear() = expSO3(Vec3(u(rng), u(rng), u(rng)));
    X.translation() = near.X_WS.translation() + Vec3(u(rng), u(rng), u(rng)) * 1.5;
    const std::array<CollisionObject, 1> moving = {
        CollisionObject{probe, X, robotOwner(kCrane), static_cast<int>(scene.statics.size())}};
    CollisionQueryOptions options;
    options.margin = 0.3;
    options.moving_pairs = false;
    options.ground = false;
    collisionPairs(scene.collision, moving, scene.allowed, options, ws, pairs);
    std::vector<int> got;
    for (const CollisionPair& p : pairs) got.push_back(p.id_b);
    std::sort(got.begin(), got.end());
    std::vector<int> want;
    for (int i = 0; i < static_cast<int>(scene.statics.size()); ++i) {
      const StaticObject& o = scene.statics[i];
      if (o.robot == kCrane) continue;  // the crane's own mast
      if (signedDistance(probe, X, o.shape, o.X_WS).distance < 0.3) want.push_back(i);
    }
    EXPECT_EQ(got, want);
    found += static_cast<int>(got.size());
  }
  EXPECT_GT(found, 50);
}

TEST(GroundDistance, MatchesSignedDistanceToALargeBox) {
  const Shape ground = Box{Vec3(400, 400, 40)};
  Pose X_ground = Pose::Identity();
  X_ground.translation() = Vec3(0, 0, -20);
  const auto& world = test::pavilion();
  const std::vector<Shape> shapes = {
      Sphere{0.3}, Box{Vec3(1.2, 0.8, 0.3)}, Capsule{0.12, 6.5}, Cylinder{0.2, 1.0},
      Convex{std::make_shared<const ConvexPolytope>(world.design.parts[10].geometry)}};
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Shape& shape : shapes)
    for (int trial = 0; trial < 20; ++trial) {
      Pose X = Pose::Identity();
      X.linear() = expSO3(Vec3(u(rng), u(rng), u(rng)) * 2.0);
      X.translation() = Vec3(u(rng) * 5, u(rng) * 5, u(rng) * 2.0);  // above and below z = 0
      const SignedDistance a = groundDistance(shape, X);
      const SignedDistance b = signedDistance(shape, X, ground, X_ground);
      EXPECT_NEAR(a.distance, b.distance, 1e-6) << shapeKind(shape);
      EXPECT_NEAR(a.p_Wa.z(), a.distance, 1e-12);
    }
}

TEST(Scene, PlacedAndStockedPartsFormTheStaticWorld) {
  const auto& w = test::pavilion();
  const std::vector<int> placed = {370, 371};
  const Scene scene = test::sceneFor(w, {360}, placed);
  int placed_count = 0, stock_count = 0, robot_count = 0;
  for (const StaticObject& o : scene.statics) {
    if (o.part < 0) {
      ++robot_count;
      EXPECT_EQ(o.robot, kCrane);  // the mast: the crane's root body
      continue;
    }
    EXPECT_NE(o.part, 360);  // active parts are not static
    const bool at_target =
        (o.X_WS.translation() - w.design.parts[o.part].X_WP.translation()).norm() < 1e-12;
    (at_target ? placed_count : stock_count)++;
  }
  EXPECT_EQ(placed_count, 2);
  EXPECT_EQ(stock_count, w.design.size() - 3);
  EXPECT_EQ(robot_count, 1);
  // Part geometry is scaled about the volume centroid.
  const ConvexPolytope& full = w.design.parts[360].geometry;
  EXPECT_NEAR(volume(scene.polytope(360)), std::pow(0.8, 3) * volume(full), 1e-9);
  EXPECT_LT((volumeCentroid(scene.polytope(360)) - volumeCentroid(full)).norm(), 1e-9);
  // Tool bodies: the crane's hook and the mobile robot's gripper.
  EXPECT_EQ(scene.model(kCrane).bodies[scene.robots[kCrane].tool_body].name,
            "crane_hook_body/hook");
  EXPECT_EQ(scene.model(kMobile).bodies[scene.robots[kMobile].tool_body].name,
            "mobile_wrist/gripper");
  EXPECT_THROW(test::sceneFor(w, {370}, placed), std::invalid_argument);
}

}  // namespace
}  // namespace baustelle::komo
