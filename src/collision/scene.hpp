#pragma once
// The collision layer: a static scene (placed parts, stocked parts, obstacles, the ground) behind
// a dynamic AABB tree, and one query that returns every pair of a moving shape (robot link, held
// part) with the scene or with another moving shape whose signed distance is below a margin,
// with witness points and normal, so the optimiser can build its collision constraints.
//
// Typical use, once per time slice:
//   CollisionScene scene;                              // built once, edited incrementally
//   scene.add({part_shape, X_WP, part_index, id});     // as parts are placed / stocked
//   scene.setGround(kGroundId, kGroundOwner);
//   std::vector<CollisionObject> moving = ...;         // robot bodies + held part, X_WO from FK
//   CollisionWorkspace ws; std::vector<CollisionPair> pairs;   // reused: no allocation
//   collisionPairs(scene, moving, allowed, {.margin = 0.1}, ws, pairs);

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "collision/aabb_tree.hpp"
#include "geometry/distance.hpp"
#include "geometry/gjk.hpp"

namespace baustelle {

/// A convex shape placed in the world. The same type serves static scene entries and moving
/// shapes (whose X_WO the caller refreshes from forward kinematics before each query).
struct CollisionObject {
  Shape shape;
  Pose X_WO = Pose::Identity();  ///< shape frame O in world
  int owner = -1;  ///< who it belongs to (a part index, a robot): allowed contacts may name it
  int id = -1;     ///< unique among the scene and the moving shapes of one query
};

/// Contacts that are allowed by design and skipped by queries: pairs of object ids (the hook and
/// the part it grasps, two consecutive links) and pairs of owners (owner_a == owner_b: objects of
/// that owner never collide with each other). Lookups are binary searches in sorted arrays.
class AllowedContacts {
 public:
  void allowIds(int id_a, int id_b) { insert(ids_, key(id_a, id_b)); }
  void allowOwners(int owner_a, int owner_b) { insert(owners_, key(owner_a, owner_b)); }
  void disallowIds(int id_a, int id_b) { erase(ids_, key(id_a, id_b)); }
  void disallowOwners(int owner_a, int owner_b) { erase(owners_, key(owner_a, owner_b)); }
  void clear() {
    ids_.clear();
    owners_.clear();
  }
  bool empty() const { return ids_.empty() && owners_.empty(); }

  /// Whether the contact of objects (id_a, owner_a) and (id_b, owner_b) is allowed.
  bool allowed(int id_a, int owner_a, int id_b, int owner_b) const;

 private:
  static std::uint64_t key(int a, int b);
  static void insert(std::vector<std::uint64_t>& v, std::uint64_t k);
  static void erase(std::vector<std::uint64_t>& v, std::uint64_t k);
  std::vector<std::uint64_t> ids_, owners_;
};

/// The static part of the world: objects that do not move during a query, in an AABB tree.
/// Adding and removing are O(log n); enabling/disabling is O(1) and keeps the tree as it is (use
/// it for state that flips back and forth, e.g. parts placed in one phase of a skeleton).
class CollisionScene {
 public:
  /// Adds a static object. Throws std::invalid_argument if its id is taken or its shape is empty
  /// (a Convex without vertices).
  void add(CollisionObject object);
  /// Removes the object with this id. Throws std::invalid_argument if there is none.
  void remove(int id);
  /// Moves a static object (e.g. a stock part re-laid out).
  void setPose(int id, const Pose& X_WO);
  /// Disabled objects stay in the tree but queries skip them.
  void setEnabled(int id, bool enabled);
  bool enabled(int id) const;
  bool contains(int id) const { return slot_of_id_.count(id) > 0; }
  const CollisionObject& object(int id) const;
  /// Ids of all static objects (not the ground), in no particular order.
  std::vector<int> ids() const;
  /// Number of static objects (not counting the ground).
  int size() const { return static_cast<int>(slot_of_id_.size()); }
  void clear();

  /// The ground as the half-space z <= z (metres), reported as the object (id, owner). Exact and
  /// cheaper than a big box: the distance is the lowest point of the other shape.
  void setGround(int id, int owner, double z = 0.0);
  void removeGround() { has_ground_ = false; }
  bool hasGround() const { return has_ground_; }
  int groundId() const { return ground_id_; }

  /// The tree, for diagnostics and tests.
  const AabbTree& tree() const { return tree_; }
  /// Broadphase only: calls visit(id) for every enabled static object whose world box overlaps
  /// box grown by margin (not the ground). stack is the caller's scratch (no allocation once
  /// grown). For checkers that run their own narrow phase.
  template <class Visit>
  void overlapping(const Aabb& box, double margin, std::vector<int>& stack, Visit&& visit) const {
    tree_.query(box, margin, stack, [&](int slot) {
      const Entry& e = entries_[slot];
      if (e.enabled) visit(e.object.id);
    });
  }

 private:
  friend struct CollisionQueryAccess;
  struct Entry {
    CollisionObject object;
    ConvexCore core;  // points into object.shape's polytope, which never moves
    Aabb box;
    int leaf = -1;
    bool enabled = true;
  };
  int slotOf(int id) const;

  std::vector<Entry> entries_;
  std::vector<int> free_slots_;
  std::unordered_map<int, int> slot_of_id_;
  AabbTree tree_;
  bool has_ground_ = false;
  int ground_id_ = -1, ground_owner_ = -1;
  double ground_z_ = 0;
};

/// One pair whose signed distance is below the margin. a is always a moving shape; b is static,
/// the ground or another moving shape (then index_b > index_a).
struct CollisionPair {
  int index_a = -1;  ///< index of a in the moving span
  int index_b = -1;  ///< index of b in the moving span, or -1 when b is static or the ground
  int id_a = -1, id_b = -1;
  int owner_a = -1, owner_b = -1;
  SignedDistance sd;  ///< from a to b: normal_W points from a towards b, witness points on both
};

/// What collisionPairs looks for.
struct CollisionQueryOptions {
  /// Report pairs with signed distance below this (metres). Also the broadphase's box growth.
  double margin = 0.05;
  /// Also test moving shapes against each other (pairs not allowed by the contact list).
  bool moving_pairs = true;
  /// Also test moving shapes against the ground, if the scene has one.
  bool ground = true;
};

/// Scratch for collisionPairs; keep one per thread and reuse it: after the first queries have
/// grown its buffers, a query allocates nothing.
struct CollisionWorkspace {
  std::vector<int> stack;
  std::vector<ConvexCore> cores;
  std::vector<Aabb> boxes;
};

/// Every pair (moving, static), (moving, ground) and (moving, moving) whose signed distance is
/// below options.margin and whose contact `allowed` does not allow; disabled static objects are
/// skipped. Clears out and fills it (its capacity is reused). Order: by moving index a, then the
/// ground, static objects in tree order, moving objects by index. Moving ids must be unique and
/// distinct from the scene's (checked by assertion).
void collisionPairs(const CollisionScene& scene, std::span<const CollisionObject> moving,
                    const AllowedContacts& allowed, const CollisionQueryOptions& options,
                    CollisionWorkspace& workspace, std::vector<CollisionPair>& out);

/// Signed distance of a shape at X_WO to the half-space z <= z_ground; normal_W = -z (from the
/// shape towards the ground), p_Wa the shape's lowest point.
SignedDistance groundDistance(const ConvexCore& core, const Pose& X_WO, double z_ground);

}  // namespace baustelle
