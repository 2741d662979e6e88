#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <map>
#include <random>
#include <set>

#include "collision/aabb_tree.hpp"
#include "collision/scene.hpp"

// Counts heap allocations while armed, to show that a steady-state query allocates nothing.
// glibc lets a program replace malloc; not under ASan, which owns the allocator.
#include "testing/count_allocations.hpp"

namespace baustelle {
namespace {

Pose randomPose(std::mt19937_64& rng, double spread) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-spread, spread);
  return makePose(Vec3(u(rng), u(rng), u(rng)), Quat(n(rng), n(rng), n(rng), n(rng)));
}

Shape randomShape(std::mt19937_64& rng, int kind) {
  std::uniform_real_distribution<double> u(0.1, 0.5);
  std::normal_distribution<double> n(0, 1);
  switch (kind % 5) {
    case 0:
      return Sphere{u(rng)};
    case 1:
      return Box{Vec3(u(rng), u(rng), u(rng)) * 2};
    case 2:
      return Capsule{0.5 * u(rng), 2 * u(rng)};
    case 3:
      return Cylinder{u(rng), 2 * u(rng)};
    default: {
      std::vector<Vec3> pts;
      const double r = 2 * u(rng);
      for (int i = 0; i < 12; ++i) pts.push_back(r * Vec3(n(rng), n(rng), n(rng)).normalized());
      return Convex{std::make_shared<const ConvexPolytope>(convexHull(pts))};
    }
  }
}

std::vector<int> overlapping(const std::vector<std::pair<Aabb, int>>& boxes, const Aabb& q,
                             double margin) {
  std::vector<int> out;
  for (const auto& [box, v] : boxes) {
    if (box.overlaps(q, margin)) out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(AabbTree, InsertRemoveQueryMatchBruteForce) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> pos(-20, 20), size(0.1, 3);
  AabbTree tree;
  std::map<int, int> leaf_of;  // value -> leaf
  std::vector<std::pair<Aabb, int>> boxes;
  std::vector<int> stack;
  auto randomBox = [&] {
    Aabb b;
    const Vec3 c(pos(rng), pos(rng), pos(rng));
    b.extend(c);
    b.extend(c + Vec3(size(rng), size(rng), size(rng)));
    return b;
  };
  int next = 0;
  for (int round = 0; round < 40; ++round) {
    for (int k = 0; k < 30; ++k) {
      const Aabb b = randomBox();
      leaf_of[next] = tree.insert(b, next);
      boxes.emplace_back(b, next);
      ++next;
    }
    for (int k = 0; k < 15 && !boxes.empty(); ++k) {  // remove random ones
      const size_t i = std::uniform_int_distribution<size_t>(0, boxes.size() - 1)(rng);
      tree.remove(leaf_of[boxes[i].second]);
      leaf_of.erase(boxes[i].second);
      boxes.erase(boxes.begin() + static_cast<long>(i));
    }
    ASSERT_EQ(tree.validate(), "");
    ASSERT_EQ(tree.size(), static_cast<int>(boxes.size()));
    // Balanced: height within a small factor of log2(n).
    EXPECT_LE(tree.height(), 2 * std::log2(static_cast<double>(boxes.size())) + 2);
    for (int q = 0; q < 20; ++q) {
      const Aabb query = randomBox();
      const double margin = q % 2 ? 0.5 : 0.0;
      std::vector<int> got;
      tree.query(query, margin, stack, [&](int v) { got.push_back(v); });
      std::sort(got.begin(), got.end());
      EXPECT_EQ(got, overlapping(boxes, query, margin));
    }
  }
  for (const auto& [v, leaf] : leaf_of) tree.remove(leaf);
  EXPECT_EQ(tree.size(), 0);
  EXPECT_EQ(tree.height(), -1);
  EXPECT_EQ(tree.validate(), "");
}

struct Key {
  int index_a, id_b;
  bool operator<(const Key& o) const {
    return std::tie(index_a, id_b) < std::tie(o.index_a, o.id_b);
  }
};

/// All pairs by brute force: the reference the broadphase must reproduce exactly.
std::map<Key, SignedDistance> bruteForcePairs(const std::vector<CollisionObject>& statics,
                                              const std::set<int>& disabled,
                                              const std::vector<CollisionObject>& moving,
                                              const AllowedContacts& allowed, double margin,
                                              bool ground, int ground_id, int ground_owner) {
  std::map<Key, SignedDistance> out;
  for (int i = 0; i < static_cast<int>(moving.size()); ++i) {
    const CollisionObject& a = moving[i];
    if (ground && !allowed.allowed(a.id, a.owner, ground_id, ground_owner)) {
      const SignedDistance sd = groundDistance(convexCore(a.shape), a.X_WO, 0.0);
      if (sd.distance < margin) out[{i, ground_id}] = sd;
    }
    for (const CollisionObject& b : statics) {
      if (disabled.count(b.id) || allowed.allowed(a.id, a.owner, b.id, b.owner)) continue;
      const SignedDistance sd = signedDistance(a.shape, a.X_WO, b.shape, b.X_WO);
      if (sd.distance < margin) out[{i, b.id}] = sd;
    }
    for (int j = i + 1; j < static_cast<int>(moving.size()); ++j) {
      const CollisionObject& b = moving[j];
      if (allowed.allowed(a.id, a.owner, b.id, b.owner)) continue;
      const SignedDistance sd = signedDistance(a.shape, a.X_WO, b.shape, b.X_WO);
      if (sd.distance < margin) out[{i, b.id}] = sd;
    }
  }
  return out;
}

void expectSamePairs(const std::vector<CollisionPair>& got,
                     const std::map<Key, SignedDistance>& want,
                     const std::vector<CollisionObject>& moving) {
  std::map<Key, SignedDistance> got_map;
  for (const CollisionPair& p : got) {
    EXPECT_EQ(p.id_a, moving[p.index_a].id);
    EXPECT_EQ(p.owner_a, moving[p.index_a].owner);
    if (p.index_b >= 0) {
      EXPECT_EQ(p.id_b, moving[p.index_b].id);
    }
    EXPECT_TRUE(got_map.emplace(Key{p.index_a, p.id_b}, p.sd).second) << "duplicate pair";
  }
  ASSERT_EQ(got_map.size(), want.size());
  for (const auto& [key, sd] : want) {
    const auto it = got_map.find(key);
    ASSERT_NE(it, got_map.end()) << "missing pair " << key.index_a << "-" << key.id_b;
    EXPECT_NEAR(it->second.distance, sd.distance, 1e-12);
    EXPECT_LT((it->second.normal_W - sd.normal_W).norm(), 1e-9);
    EXPECT_LT((it->second.p_Wa - sd.p_Wa).norm(), 1e-9);
  }
}

TEST(CollisionPairs, MatchBruteForceOnRandomScenes) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u01(0, 1);
  int total_pairs = 0;
  for (int scene_index = 0; scene_index < 12; ++scene_index) {
    CollisionScene scene;
    std::vector<CollisionObject> statics;
    for (int k = 0; k < 150; ++k) {
      CollisionObject o{randomShape(rng, k), randomPose(rng, 4), k / 3, 1000 + k};
      o.X_WO.translation().z() += 4;  // mostly above the ground
      statics.push_back(o);
      scene.add(o);
    }
    scene.setGround(7, 77);
    std::set<int> disabled;
    for (int k = 0; k < 150; k += 13) {
      scene.setEnabled(1000 + k, false);
      disabled.insert(1000 + k);
    }
    std::vector<CollisionObject> moving;
    for (int k = 0; k < 14; ++k) {
      CollisionObject o{randomShape(rng, k + scene_index), randomPose(rng, 4), 500 + k / 4, k};
      o.X_WO.translation().z() += 3.5;
      moving.push_back(o);
    }
    moving[0].X_WO.translation().z() = 0.05;  // near the ground
    AllowedContacts allowed;
    allowed.allowIds(0, 1);                       // consecutive links
    allowed.allowIds(2, 1000 + 3);                // a grasp
    allowed.allowOwners(501, 501);                // one robot's links never collide
    allowed.allowOwners(502, 10);                 // a robot and a part's owner
    if (scene_index % 2) allowed.allowIds(0, 7);  // the base on the ground
    const CollisionQueryOptions options{.margin = 0.05 + 0.1 * u01(rng)};
    CollisionWorkspace ws;
    std::vector<CollisionPair> pairs;
    collisionPairs(scene, moving, allowed, options, ws, pairs);
    const auto want =
        bruteForcePairs(statics, disabled, moving, allowed, options.margin, true, 7, 77);
    expectSamePairs(pairs, want, moving);
    total_pairs += static_cast<int>(pairs.size());
  }
  EXPECT_GT(total_pairs, 100);  // the scenes are dense enough to test something
}

TEST(CollisionPairs, IncrementalEditsKeepMatchingBruteForce) {
  std::mt19937_64 rng(3);
  CollisionScene scene;
  std::map<int, CollisionObject> statics;
  int next_id = 100;
  std::vector<CollisionObject> moving;
  for (int k = 0; k < 10; ++k) moving.push_back({randomShape(rng, k), randomPose(rng, 3), -1, k});
  CollisionWorkspace ws;
  std::vector<CollisionPair> pairs;
  const AllowedContacts none;
  for (int step = 0; step < 30; ++step) {
    for (int k = 0; k < 12; ++k) {  // parts get placed
      CollisionObject o{randomShape(rng, next_id), randomPose(rng, 3), next_id, next_id};
      scene.add(o);
      statics.emplace(next_id++, o);
    }
    for (int k = 0; k < 5; ++k) {  // stock parts get picked
      auto it = statics.begin();
      std::advance(it, std::uniform_int_distribution<int>(0, statics.size() - 1)(rng));
      scene.remove(it->first);
      statics.erase(it);
    }
    const int moved = std::next(statics.begin(), step % statics.size())->first;
    const Pose X = randomPose(rng, 3);
    scene.setPose(moved, X);
    statics.at(moved).X_WO = X;
    ASSERT_EQ(scene.tree().validate(), "");
    for (CollisionObject& o : moving) o.X_WO = randomPose(rng, 3);
    collisionPairs(scene, moving, none, {.margin = 0.1, .ground = false}, ws, pairs);
    std::vector<CollisionObject> list;
    for (const auto& [id, o] : statics) list.push_back(o);
    expectSamePairs(pairs, bruteForcePairs(list, {}, moving, none, 0.1, false, -1, -1), moving);
  }
  EXPECT_EQ(scene.size(), static_cast<int>(statics.size()));
}

#if defined(BAUSTELLE_COUNT_ALLOCATIONS)
TEST(CollisionPairs, SteadyStateQueryDoesNotAllocate) {
  std::mt19937_64 rng(4);
  CollisionScene scene;
  for (int k = 0; k < 300; ++k) scene.add({randomShape(rng, k), randomPose(rng, 5), k, 100 + k});
  scene.setGround(1, 1);
  std::vector<CollisionObject> moving;
  for (int k = 0; k < 13; ++k) moving.push_back({randomShape(rng, k), randomPose(rng, 5), -1, k});
  AllowedContacts allowed;
  allowed.allowIds(0, 1);
  CollisionWorkspace ws;
  std::vector<CollisionPair> pairs;
  const CollisionQueryOptions options{.margin = 0.2};
  baustelle::testing::allocations = 0;
  baustelle::testing::counting = true;
  collisionPairs(scene, moving, allowed, options, ws, pairs);  // grows the buffers
  baustelle::testing::counting = false;
  EXPECT_GT(baustelle::testing::allocations.load(), 0);  // the counter is live
  pairs.reserve(4 * pairs.size() + 64);
  ws.stack.reserve(256);
  baustelle::testing::allocations = 0;
  baustelle::testing::counting = true;
  for (int q = 0; q < 20; ++q) {
    for (CollisionObject& o : moving) o.X_WO.translation() += Vec3(0.01, -0.02, 0.005);
    collisionPairs(scene, moving, allowed, options, ws, pairs);
  }
  baustelle::testing::counting = false;
  EXPECT_EQ(baustelle::testing::allocations.load(), 0);
  EXPECT_FALSE(pairs.empty());
}
#endif

TEST(CollisionPairs, GroundDistanceIsTheLowestPoint) {
  const Pose tilted = makePose(Vec3(1, 2, 1.0), Quat(Eigen::AngleAxisd(0.3, Vec3::UnitX())));
  // Box 1 x 1 x 1 tilted by 0.3 rad about x: lowest corner 0.5 (cos + sin) below the centre.
  const Shape cube = Box{Vec3(1, 1, 1)}, capsule = Capsule{0.15, 1.0};
  SignedDistance sd = groundDistance(convexCore(cube), tilted, 0.0);
  EXPECT_NEAR(sd.distance, 1.0 - 0.5 * (std::cos(0.3) + std::sin(0.3)), 1e-12);
  EXPECT_EQ(sd.normal_W, -Vec3::UnitZ());
  EXPECT_LT((sd.p_Wb - sd.p_Wa - sd.distance * sd.normal_W).norm(), 1e-12);
  // Capsule lying below z = 0.2: penetrates.
  const Pose lying = makePose(Vec3(0, 0, 0.1), Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY())));
  sd = groundDistance(convexCore(capsule), lying, 0.2);
  EXPECT_NEAR(sd.distance, 0.1 - 0.15 - 0.2, 1e-12);
  // Agrees with a big box as the ground.
  std::mt19937_64 rng(5);
  const Shape slab = Box{Vec3(200, 200, 10)};
  const Pose X_slab = makePose(Vec3(0, 0, -5), Quat::Identity());
  for (int k = 0; k < 50; ++k) {
    const Shape s = randomShape(rng, k);
    Pose X = randomPose(rng, 1);
    X.translation().z() += 0.3;
    EXPECT_NEAR(groundDistance(convexCore(s), X, 0).distance,
                signedDistance(s, X, slab, X_slab).distance, 1e-9)
        << shapeKind(s);
  }
}

// The broadphase alone: exactly the enabled objects whose world boxes overlap the query box
// grown by the margin, against a brute-force scan of the same boxes.
TEST(CollisionScene, OverlappingIsTheBruteForceBoxTest) {
  std::mt19937_64 rng(11);
  CollisionScene scene;
  std::vector<std::pair<Aabb, int>> enabled;
  for (int id = 0; id < 200; ++id) {
    const CollisionObject o{randomShape(rng, id), randomPose(rng, 10), id, id};
    scene.add(o);
    if (id % 7 == 3) {
      scene.setEnabled(id, false);
    } else {
      enabled.emplace_back(boundingBox(o.shape, o.X_WO), id);
    }
  }
  std::vector<int> stack;
  for (int k = 0; k < 50; ++k) {
    const Shape q = randomShape(rng, k);
    const Aabb box = boundingBox(q, randomPose(rng, 10));
    const double margin = 0.5 * (k % 3);
    std::vector<int> got;
    scene.overlapping(box, margin, stack, [&](int id) { got.push_back(id); });
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, overlapping(enabled, box, margin)) << k;
  }
}

TEST(CollisionScene, RejectsDuplicateAndUnknownIds) {
  CollisionScene scene;
  scene.add({Sphere{1}, Pose::Identity(), 0, 5});
  EXPECT_THROW(scene.add({Sphere{1}, Pose::Identity(), 0, 5}), std::invalid_argument);
  EXPECT_THROW(scene.remove(6), std::invalid_argument);
  EXPECT_THROW(scene.setGround(5, 0), std::invalid_argument);
  EXPECT_THROW(
      scene.add({Convex{std::make_shared<const ConvexPolytope>()}, Pose::Identity(), 0, 9}),
      std::invalid_argument);
  scene.remove(5);
  EXPECT_FALSE(scene.contains(5));
  EXPECT_EQ(scene.size(), 0);
}

TEST(AllowedContacts, IdsAndOwnersAreSymmetric) {
  AllowedContacts a;
  a.allowIds(3, 1);
  a.allowOwners(7, 7);
  EXPECT_TRUE(a.allowed(1, 0, 3, 0));
  EXPECT_TRUE(a.allowed(3, 0, 1, 0));
  EXPECT_FALSE(a.allowed(1, 0, 2, 0));
  EXPECT_TRUE(a.allowed(10, 7, 11, 7));
  EXPECT_FALSE(a.allowed(10, 7, 11, 8));
  a.disallowIds(1, 3);
  EXPECT_FALSE(a.allowed(1, 0, 3, 0));
  EXPECT_TRUE(AllowedContacts().empty());
}

}  // namespace
}  // namespace baustelle
