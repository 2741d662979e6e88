#include "motion/validity.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "geometry/distance.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::motion {

PhaseValidity::PhaseValidity(const komo::Scene& scene, const komo::Solution& seq, int phase,
                             double tolerance)
    : scene_(scene),
      tolerance_(tolerance),
      data_{RobotData(scene.model(kCrane)), RobotData(scene.model(kMobile))} {
  const int K = static_cast<int>(seq.skeleton.size());
  if (seq.kind != komo::ProblemKind::kSequence || phase < 0 || phase >= K ||
      seq.numSlices() != K + 1)
    throw std::invalid_argument("motion: PhaseValidity needs a P_seq solution and a phase in it");
  for (int r = 0; r < kNumRobots; ++r) {
    data_[r].X_WB = scene.robots[r].X_WB;
    from_[r] = seq.q[r][phase];
    to_[r] = seq.q[r][phase + 1];
    moving_[r] = (to_[r] - from_[r]).cwiseAbs().maxCoeff() > 1e-9;
    forwardKinematics(scene.model(r), data_[r], from_[r]);
    computeCollisionPoses(scene.model(r), data_[r]);
  }
  // Modes at slice `phase` (seq: action a ends at slice a + 1).
  for (const int part : scene.active_parts) {
    int pick = -1, handover = -1, place = -1;
    for (int a = 0; a < K; ++a) {
      if (seq.skeleton[a].part != part) continue;
      if (seq.skeleton[a].kind == komo::ActionKind::kPick) pick = a + 1;
      if (seq.skeleton[a].kind == komo::ActionKind::kHandover) handover = a + 1;
      if (seq.skeleton[a].kind == komo::ActionKind::kPlace) place = a + 1;
    }
    const int t = phase;
    if (pick < 0 || t < pick) {
      resting_.push_back(Thing{&scene.part_shape[part], scene.X_WP_stock[part],
                               boundingBox(scene.part_shape[part], scene.X_WP_stock[part]), -100});
    } else if (t >= place) {
      resting_.push_back(Thing{&scene.part_shape[part], scene.X_WP_target[part],
                               boundingBox(scene.part_shape[part], scene.X_WP_target[part]), -100});
    } else {
      const int holder = t < handover ? kCrane : kMobile;
      Held h{part, holder, Pose::Identity()};
      bool found = false;
      for (const komo::Solution::Grasp& g : seq.grasps)
        if (g.part == part && g.robot == holder) {
          h.X_HP = g.X_HP;
          found = true;
        }
      if (!found) throw std::invalid_argument("motion: P_seq solution lacks a grasp");
      held_.push_back(h);
    }
  }
  for (int r = 0; r < kNumRobots; ++r) {
    const RobotModel& m = scene.model(r);
    for (const int b : scene.robots[r].moving_bodies) {
      Thing t;
      t.shape = &m.bodies[b].shape;
      t.robot = r;
      t.body = b;
      t.ground_contact = scene.robots[r].ground_contact[b] != 0;
      t.moves = moving_[r];
      things_.push_back(t);
    }
    if (moving_[r]) ++num_tracked_;
  }
  for (int i = 0; i < static_cast<int>(held_.size()); ++i) {
    Thing t;
    t.shape = &scene.part_shape[held_[i].part];
    t.robot = -1 - held_[i].robot;
    t.held = i;
    t.moves = moving_[held_[i].robot];
    things_.push_back(t);
    if (t.moves) num_tracked_ += static_cast<int>(scene.polytope(held_[i].part).vertices.size());
  }
  ground_.shape = Box{Vec3(2000.0, 2000.0, 20.0)};
  ground_.X_WS.translation() = Vec3(0, 0, -10.0);
  ground_.box = boundingBox(ground_.shape, ground_.X_WS);
  updateThings();
}

void PhaseValidity::updateThings() {
  for (Thing& t : things_) {
    if (t.held >= 0) {
      const Held& h = held_[t.held];
      t.X = data_[h.robot].X_WL[scene_.robots[h.robot].tool_frame] * h.X_HP;
    } else {
      t.X = data_[t.robot].X_WS[t.body];
    }
    t.box = boundingBox(*t.shape, t.X);
  }
}

void PhaseValidity::setConfiguration(const std::array<Eigen::VectorXd, kNumRobots>& q) {
  for (int r = 0; r < kNumRobots; ++r) {
    if (!moving_[r]) continue;
    forwardKinematics(scene_.model(r), data_[r], q[r]);
    computeCollisionPoses(scene_.model(r), data_[r]);
  }
  updateThings();
}

bool PhaseValidity::pairOk(const Thing& a, const Shape& shape_b, const Pose& X_b,
                           const Aabb& box_b) {
  if (!a.box.overlaps(box_b, tolerance_)) return true;
  return signedDistance(*a.shape, a.X, shape_b, X_b).distance >= -tolerance_;
}

bool PhaseValidity::valid() {
  ++checks_;
  failure_.clear();
  for (int r = 0; r < kNumRobots; ++r) {
    if (!moving_[r]) continue;
    const RobotModel& m = scene_.model(r);
    const Eigen::VectorXd& q = data_[r].q;
    for (int i = 0; i < m.nq; ++i)
      if (!(q[i] >= m.q_lower[i] - 1e-9 && q[i] <= m.q_upper[i] + 1e-9)) {
        failure_ = fmt::format("{} joint {} outside its limits", robotName(r), m.qName(i));
        return false;
      }
  }
  const auto name = [&](const Thing& t) {
    if (t.held >= 0) return scene_.design->parts[held_[t.held].part].id;
    return fmt::format("{} {}", robotName(t.robot), scene_.model(t.robot).bodies[t.body].name);
  };
  for (std::size_t i = 0; i < things_.size(); ++i) {
    const Thing& a = things_[i];
    for (std::size_t j = 0; j < things_.size(); ++j) {
      const Thing& b = things_[j];
      // Each pair once, and only pairs with a moving member (the rest is as at the switch).
      if (j == i || (!a.moves && !b.moves) || (j < i && b.moves)) continue;
      if (a.robot >= 0 && a.robot == b.robot) continue;
      if (!a.moves) continue;
      if (!pairOk(a, *b.shape, b.X, b.box)) {
        failure_ = name(a) + " vs " + name(b);
        return false;
      }
    }
    if (!a.moves) continue;
    // The scene statics whose boxes come within the tolerance of a's, from the scene's tree.
    const komo::StaticObject* hit = nullptr;
    scene_.collision.overlapping(a.box, tolerance_, stack_, [&](int id) {
      const komo::StaticObject& so = scene_.statics[id];
      if (hit != nullptr || (so.robot >= 0 && so.robot == a.robot)) return;
      if (!pairOk(a, so.shape, so.X_WS, so.box)) hit = &so;
    });
    if (hit != nullptr) {
      failure_ = name(a) + " vs " + hit->name;
      return false;
    }
    for (const Thing& b : resting_)
      if (!pairOk(a, *b.shape, b.X, b.box)) {
        failure_ = name(a) + " vs a part at rest";
        return false;
      }
    if (!a.ground_contact && !pairOk(a, ground_.shape, ground_.X_WS, ground_.box)) {
      failure_ = name(a) + " vs the ground";
      return false;
    }
  }
  return true;
}

void PhaseValidity::trackedPoints(std::vector<Vec3>& out) const {
  out.resize(num_tracked_);
  int k = 0;
  for (int r = 0; r < kNumRobots; ++r)
    if (moving_[r]) out[k++] = data_[r].X_WL[scene_.robots[r].tool_frame].translation();
  for (const Thing& t : things_) {
    if (t.held < 0 || !t.moves) continue;
    for (const Vec3& v : scene_.polytope(held_[t.held].part).vertices) out[k++] = t.X * v;
  }
}

double PhaseValidity::trackedRadius(int robot, int qi) const {
  const RobotData& d = data_[robot];
  const int j = scene_.model(robot).q_joint[qi];
  const Vec3& p = d.p_WJ[j];
  const Vec3& a = d.a_WJ[j];
  const auto radius = [&](const Vec3& x) {
    const Vec3 v = x - p;
    return (v - v.dot(a) * a).norm();
  };
  double r = radius(d.X_WL[scene_.robots[robot].tool_frame].translation());
  for (const Thing& t : things_)
    if (t.held >= 0 && held_[t.held].robot == robot)
      for (const Vec3& v : scene_.polytope(held_[t.held].part).vertices)
        r = std::max(r, radius(t.X * v));
  return r;
}

}  // namespace baustelle::motion
