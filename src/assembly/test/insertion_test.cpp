#include "assembly/insertion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace baustelle {
namespace {

const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();

/// Whether d is in the cone of normals (brute force).
bool inCone(const Vec3& d, const std::vector<Vec3>& normals) {
  for (const Vec3& n : normals)
    if (n.dot(d) < -1e-12) return false;
  return true;
}

/// max over many random unit directions of min_i d . n_i (the reference for the depth).
double sampledDepth(const std::vector<Vec3>& normals) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  double best = -2;
  for (int k = 0; k < 200000; ++k) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
    double v = 2;
    for (const Vec3& n : normals) v = std::min(v, n.dot(d));
    best = std::max(best, v);
  }
  return best;
}

TEST(InsertionCone, CornerOfTwoWallsIsAQuarterSpace) {
  // Walls at x < 0 and y < 0 push the block towards +x and +y.
  const std::vector<Vec3> n = {X, Y};
  const ConeDirection c = deepestDirection(n);
  ASSERT_FALSE(c.blocked);
  EXPECT_NEAR((c.d - Vec3(1, 1, 0).normalized()).norm(), 0, 1e-12);
  EXPECT_NEAR(c.depth, std::sqrt(0.5), 1e-12);
  EXPECT_EQ(c.tight, 0);
  // The cone is the quarter-space: d is in it iff d_x >= 0 and d_y >= 0; the deepest direction
  // is as deep as the best of many random directions.
  EXPECT_TRUE(inCone(Vec3(1, 0, -1).normalized(), n));
  EXPECT_FALSE(inCone(Vec3(-0.1, 1, 0).normalized(), n));
  EXPECT_NEAR(c.depth, sampledDepth(n), 1e-3);
  // With the floor: the corner's diagonal.
  const ConeDirection f = deepestDirection(std::vector<Vec3>{X, Y, Z});
  EXPECT_NEAR((f.d - Vec3(1, 1, 1).normalized()).norm(), 0, 1e-12);
}

TEST(InsertionCone, KeystoneRisesBetweenItsVoussoirs) {
  // The voussoirs' faces lean 20 degrees off vertical: their normals point up and inwards.
  const double a = 20 * M_PI / 180;
  const std::vector<Vec3> n = {Vec3(std::cos(a), 0, std::sin(a)),
                               Vec3(-std::cos(a), 0, std::sin(a))};
  const ConeDirection c = deepestDirection(n);
  ASSERT_FALSE(c.blocked);
  EXPECT_NEAR((c.d - Z).norm(), 0, 1e-12);
  EXPECT_NEAR(c.depth, std::sin(a), 1e-12);
  EXPECT_NEAR(c.depth, sampledDepth(n), 1e-3);
}

TEST(InsertionCone, BoxedInOnFiveSidesLeavesOneDirection) {
  const std::vector<Vec3> n = {X, -X, Y, -Y, Z};  // four walls and the floor
  const ConeDirection c = deepestDirection(n);
  ASSERT_FALSE(c.blocked);
  EXPECT_NEAR((c.d - Z).norm(), 0, 1e-12);
  EXPECT_EQ(c.tight, 4);
  EXPECT_NEAR(c.depth, 1, 1e-12);
  // Between two parallel walls on the floor: up, sliding along the walls.
  const ConeDirection slot = deepestDirection(std::vector<Vec3>{X, -X, Z});
  EXPECT_NEAR((slot.d - Z).norm(), 0, 1e-12);
  EXPECT_EQ(slot.tight, 2);
  // Three walls at 120 degrees and the floor: only straight up.
  const std::vector<Vec3> three = {X, Vec3(-0.5, std::sqrt(0.75), 0),
                                   Vec3(-0.5, -std::sqrt(0.75), 0), Z};
  const ConeDirection up = deepestDirection(three);
  ASSERT_FALSE(up.blocked);
  EXPECT_NEAR((up.d - Z).norm(), 0, 1e-12);
  EXPECT_EQ(up.tight, 3);
}

TEST(InsertionCone, BoxedInOnSixSidesIsBlocked) {
  EXPECT_TRUE(deepestDirection(std::vector<Vec3>{X, -X, Y, -Y, Z, -Z}).blocked);
  EXPECT_TRUE(deepestDirection(std::vector<Vec3>{X, Vec3(-1, 1, 0).normalized(),
                                                 Vec3(-1, -1, 0).normalized(), Z, -Z})
                  .blocked);
  // No contacts: straight down onto the target, like the cranes.
  const ConeDirection free = deepestDirection({});
  EXPECT_FALSE(free.blocked);
  EXPECT_EQ(free.d, Z);
}

TEST(InsertionCone, RandomConesAgainstSampling) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Vec3> n;
    const int m = 1 + trial % 5;
    // Normals within 70 degrees of a random axis, so that most cones have an interior.
    const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();
    for (int k = 0; k < m; ++k)
      n.push_back((axis + 0.8 * Vec3(g(rng), g(rng), g(rng))).normalized());
    const ConeDirection c = deepestDirection(n);
    const double sampled = sampledDepth(n);
    if (sampled > 1e-2) {
      ASSERT_FALSE(c.blocked) << trial;
      EXPECT_TRUE(inCone(c.d, n)) << trial;
      EXPECT_GE(c.depth, sampled - 1e-9) << trial;  // at least as deep as any sample
      EXPECT_LE(c.depth, sampled + 5e-3) << trial;  // and the samples come close to it
    }
  }
}

/// A design of `parts` parts with the given interfaces (geometry is not needed here).
Design withInterfaces(int parts, const std::vector<Interface>& interfaces) {
  Design d;
  for (int i = 0; i < parts; ++i) {
    Part p;
    p.id = fmt::format("P{:03d}", i);
    d.parts.push_back(p);
  }
  d.interfaces = interfaces;
  return d;
}

Interface between(int a, int b, const Vec3& normal_ab) {
  Interface f;
  f.a = a;
  f.b = b;
  f.normal_W = normal_ab;
  return f;
}

TEST(Insertion, FromTheInterfacesWithPlacedPartsAndTheGround) {
  // P000 in a corner: P001 at -x (normal from P001 into P000: +x), P002 at -y, written the other
  // way round (from P000 into P002: -y), the ground below; P003 above, not placed.
  Design d = withInterfaces(4, {between(1, 0, X), between(0, 2, -Y),
                                between(0, Interface::kGround, Z), between(0, 3, Z)});
  d.parts[0].ground = true;
  std::vector<char> placed = {0, 1, 1, 0};
  const Insertion ins = insertionOf(d, 0, placed);
  EXPECT_EQ(ins.contacts, (std::vector<int>{1, 2, Interface::kGround}));
  ASSERT_FALSE(ins.cone.blocked);
  EXPECT_NEAR((ins.cone.d - Vec3(1, 1, 1).normalized()).norm(), 0, 1e-12);
  // With P003 placed on top too, it can still leave sideways: diagonal in the floor plane is
  // no longer allowed (the floor and the lid are parallel), so it slides between them.
  placed[3] = 1;
  const Insertion lid = insertionOf(d, 0, placed);
  ASSERT_FALSE(lid.cone.blocked);
  EXPECT_NEAR((lid.cone.d - Vec3(1, 1, 0).normalized()).norm(), 0, 1e-12);
}

TEST(Insertion, BlockedNamesASmallestSetOfBlockers) {
  // P000 boxed in by P001..P006 on six sides, and P007 touching it on a seventh face that does
  // not matter (parallel to P001's).
  Design d =
      withInterfaces(8, {between(1, 0, X), between(2, 0, -X), between(3, 0, Y), between(4, 0, -Y),
                         between(5, 0, Z), between(6, 0, -Z), between(7, 0, X)});
  const std::vector<char> placed = {0, 1, 1, 1, 1, 1, 1, 1};
  const Insertion ins = insertionOf(d, 0, placed);
  ASSERT_TRUE(ins.cone.blocked);
  EXPECT_EQ(ins.blockers.size(), 6u);
  EXPECT_EQ(namesOf(d, ins.blockers).find("P00"), 0u);
  // Without the lid P006 it can go up.
  std::vector<char> open = placed;
  open[6] = 0;
  EXPECT_FALSE(insertionOf(d, 0, open).cone.blocked);
  EXPECT_EQ(namesOf(d, std::vector<int>{3, Interface::kGround}), "P003, ground");
}

}  // namespace
}  // namespace baustelle
