#include "collision/scene.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>

#include <fmt/format.h>

namespace baustelle {

std::uint64_t AllowedContacts::key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

void AllowedContacts::insert(std::vector<std::uint64_t>& v, std::uint64_t k) {
  const auto it = std::lower_bound(v.begin(), v.end(), k);
  if (it == v.end() || *it != k) v.insert(it, k);
}

void AllowedContacts::erase(std::vector<std::uint64_t>& v, std::uint64_t k) {
  const auto it = std::lower_bound(v.begin(), v.end(), k);
  if (it != v.end() && *it == k) v.erase(it);
}

bool AllowedContacts::allowed(int id_a, int owner_a, int id_b, int owner_b) const {
  return (!ids_.empty() && std::binary_search(ids_.begin(), ids_.end(), key(id_a, id_b))) ||
         (!owners_.empty() &&
          std::binary_search(owners_.begin(), owners_.end(), key(owner_a, owner_b)));
}

int CollisionScene::slotOf(int id) const {
  const auto it = slot_of_id_.find(id);
  if (it == slot_of_id_.end()) {
    throw std::invalid_argument(fmt::format("collision scene has no object with id {}", id));
  }
  return it->second;
}

void CollisionScene::add(CollisionObject object) {
  if (slot_of_id_.count(object.id) || (has_ground_ && object.id == ground_id_)) {
    throw std::invalid_argument(
        fmt::format("collision scene already has an object with id {}", object.id));
  }
  if (const auto* c = std::get_if<Convex>(&object.shape);
      c && (!c->polytope || c->polytope->vertices.empty())) {
    throw std::invalid_argument(
        fmt::format("collision object {} is a convex shape without vertices", object.id));
  }
  int slot;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
  } else {
    slot = static_cast<int>(entries_.size());
    entries_.emplace_back();
  }
  Entry& e = entries_[slot];
  e.object = std::move(object);
  e.core = convexCore(e.object.shape);
  e.box = boundingBox(e.object.shape, e.object.X_WO);
  e.leaf = tree_.insert(e.box, slot);
  e.enabled = true;
  slot_of_id_.emplace(e.object.id, slot);
}

void CollisionScene::remove(int id) {
  const int slot = slotOf(id);
  Entry& e = entries_[slot];
  tree_.remove(e.leaf);
  e = Entry{};
  slot_of_id_.erase(id);
  free_slots_.push_back(slot);
}

void CollisionScene::setPose(int id, const Pose& X_WO) {
  Entry& e = entries_[slotOf(id)];
  e.object.X_WO = X_WO;
  tree_.remove(e.leaf);
  e.box = boundingBox(e.object.shape, X_WO);
  e.leaf = tree_.insert(e.box, slotOf(id));
}

void CollisionScene::setEnabled(int id, bool enabled) { entries_[slotOf(id)].enabled = enabled; }

bool CollisionScene::enabled(int id) const { return entries_[slotOf(id)].enabled; }

const CollisionObject& CollisionScene::object(int id) const { return entries_[slotOf(id)].object; }

std::vector<int> CollisionScene::ids() const {
  std::vector<int> out;
  out.reserve(slot_of_id_.size());
  for (const auto& [id, slot] : slot_of_id_) out.push_back(id);
  return out;
}

void CollisionScene::clear() {
  entries_.clear();
  free_slots_.clear();
  slot_of_id_.clear();
  tree_.clear();
  has_ground_ = false;
}

void CollisionScene::setGround(int id, int owner, double z) {
  if (slot_of_id_.count(id)) {
    throw std::invalid_argument(fmt::format("ground id {} is taken by a scene object", id));
  }
  has_ground_ = true;
  ground_id_ = id;
  ground_owner_ = owner;
  ground_z_ = z;
}

SignedDistance groundDistance(const ConvexCore& core, const Pose& X_WO, double z_ground) {
  const Mat3& R = X_WO.linear();
  const Vec3 lowest_core = X_WO * core.support(-R.row(2).transpose());
  SignedDistance sd;
  sd.p_Wa = lowest_core - Vec3(0, 0, core.radius);
  sd.p_Wb = Vec3(sd.p_Wa.x(), sd.p_Wa.y(), z_ground);
  sd.distance = sd.p_Wa.z() - z_ground;
  sd.normal_W = -Vec3::UnitZ();
  return sd;
}

struct CollisionQueryAccess {
  static void run(const CollisionScene& scene, std::span<const CollisionObject> moving,
                  const AllowedContacts& allowed, const CollisionQueryOptions& options,
                  CollisionWorkspace& ws, std::vector<CollisionPair>& out) {
    out.clear();
    const int m = static_cast<int>(moving.size());
    ws.cores.resize(m);
    ws.boxes.resize(m);
    for (int i = 0; i < m; ++i) {
      ws.cores[i] = convexCore(moving[i].shape);
      ws.boxes[i] = boundingBox(moving[i].shape, moving[i].X_WO);
      assert(!scene.slot_of_id_.count(moving[i].id) && "moving id also in the scene");
      for (int j = 0; j < i; ++j) assert(moving[j].id != moving[i].id && "duplicate moving id");
    }
    const double margin = options.margin;
    SignedDistance sd;
    for (int i = 0; i < m; ++i) {
      const CollisionObject& a = moving[i];
      const ConvexCore& core_a = ws.cores[i];
      if (options.ground && scene.has_ground_ && ws.boxes[i].lo.z() < scene.ground_z_ + margin &&
          !allowed.allowed(a.id, a.owner, scene.ground_id_, scene.ground_owner_)) {
        sd = groundDistance(core_a, a.X_WO, scene.ground_z_);
        if (sd.distance < margin) {
          out.push_back({i, -1, a.id, scene.ground_id_, a.owner, scene.ground_owner_, sd});
        }
      }
      scene.tree_.query(ws.boxes[i], margin, ws.stack, [&](int slot) {
        const CollisionScene::Entry& e = scene.entries_[slot];
        if (!e.enabled) return;
        const CollisionObject& b = e.object;
        if (allowed.allowed(a.id, a.owner, b.id, b.owner)) return;
        if (signedDistanceBelow(core_a, a.X_WO, e.core, b.X_WO, margin, sd)) {
          out.push_back({i, -1, a.id, b.id, a.owner, b.owner, sd});
        }
      });
      if (!options.moving_pairs) continue;
      for (int j = i + 1; j < m; ++j) {
        const CollisionObject& b = moving[j];
        if (!ws.boxes[i].overlaps(ws.boxes[j], margin)) continue;
        if (allowed.allowed(a.id, a.owner, b.id, b.owner)) continue;
        if (signedDistanceBelow(core_a, a.X_WO, ws.cores[j], b.X_WO, margin, sd)) {
          out.push_back({i, j, a.id, b.id, a.owner, b.owner, sd});
        }
      }
    }
  }
};

void collisionPairs(const CollisionScene& scene, std::span<const CollisionObject> moving,
                    const AllowedContacts& allowed, const CollisionQueryOptions& options,
                    CollisionWorkspace& workspace, std::vector<CollisionPair>& out) {
  CollisionQueryAccess::run(scene, moving, allowed, options, workspace, out);
}

}  // namespace baustelle
