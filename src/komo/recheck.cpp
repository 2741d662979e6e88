#include "komo/recheck.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "geometry/distance.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::komo {

std::string RecheckReport::summary() const {
  if (ok) return fmt::format("ok ({} samples, min distance {:.4f} m)", samples, min_distance);
  return fmt::format("{} violation(s), first: {}", num_violations,
                     violations.empty() ? std::string("?") : violations.front());
}

namespace {

// Everything the re-check derives from the solution for one part.
struct PartTrack {
  int part = -1;
  int crane = -1, mobile = -1;                          // grasp indices into solution.grasps
  int pick = -1, lift = -1, handover = -1, place = -1;  // slices
  std::array<std::string, 3> names;                     // at rest, held by crane, by mobile
};

class Checker {
 public:
  Checker(const Scene& scene, const Solution& sol, const RecheckOptions& o)
      : scene_(scene),
        sol_(sol),
        o_(o),
        data_{RobotData(scene.model(kCrane)), RobotData(scene.model(kMobile))} {
    for (int r = 0; r < kNumRobots; ++r) {
      data_[r].X_WB = scene.robots[r].X_WB;
      const RobotModel& m = scene.model(r);
      for (const CollisionBody& b : m.bodies)
        body_names_[r].push_back(fmt::format("{} {}", robotName(r), b.name));
    }
    ground_.shape = Box{Vec3(2000.0, 2000.0, 20.0)};
    ground_.X_WS = Pose::Identity();
    ground_.X_WS.translation() = Vec3(0, 0, -10.0);
    ground_.box = boundingBox(ground_.shape, ground_.X_WS);
    for (int g = 0; g < static_cast<int>(sol.grasps.size()); ++g) {
      PartTrack& t = track(sol.grasps[g].part);
      (sol.grasps[g].robot == kCrane ? t.crane : t.mobile) = g;
    }
    for (int k = 0; k < static_cast<int>(sol.skeleton.size()); ++k) {
      PartTrack& t = track(sol.skeleton[k].part);
      const int s = sol.action_slices[k];
      switch (sol.skeleton[k].kind) {
        case ActionKind::kPick:
          t.pick = s;
          break;
        case ActionKind::kLiftUp:
          t.lift = s;
          break;
        case ActionKind::kHandover:
          t.handover = s;
          break;
        case ActionKind::kPlace:
          t.place = s;
          break;
      }
    }
  }

  RecheckReport run() {
    const int S = sol_.numSlices();
    if (sol_.kind == ProblemKind::kFull) {
      // substeps samples per slice interval, then bisection wherever the clearance at both ends
      // of a piece does not prove that nothing can meet inside it (file comment). The start is
      // the previous subgoal's end, checked then, and counts as clearance 0; only the props
      // installed since are new to it.
      if (std::any_of(scene_.statics.begin(), scene_.statics.end(),
                      [](const StaticObject& o) { return o.prop; })) {
        props_only_ = true;
        sample(0, 0.0);
        props_only_ = false;
      }
      const int sub = std::max(1, o_.substeps);
      double d_prev = 0.0;
      for (int t = 0; t + 1 < S; ++t) {
        const double travel = o_.max_step > 0 ? travelOf(t) : 0.0;
        for (int j = 0; j < sub; ++j) {
          const double u0 = static_cast<double>(j) / sub, u1 = static_cast<double>(j + 1) / sub;
          const double d1 = j + 1 < sub ? sample(t, u1) : sample(t + 1, 0.0);
          refine(t, u0, d_prev, u1, d1, travel / sub);
          d_prev = d1;
        }
      }
    } else {
      for (int t = sol_.kind == ProblemKind::kPose ? 0 : 1; t < S; ++t) sample(t, 0.0);
    }
    checkSwitches();
    checkInsertions();
    return report_;
  }

 private:
  PartTrack& track(int part) {
    for (PartTrack& t : tracks_)
      if (t.part == part) return t;
    PartTrack& t = tracks_.emplace_back();
    t.part = part;
    const std::string& id = scene_.design->parts[part].id;
    t.names = {id, fmt::format("{} (held by the {})", id, robotName(kCrane)),
               fmt::format("{} (held by the {})", id, robotName(kMobile))};
    return t;
  }

  void fail(const std::string& message) {
    report_.ok = false;
    ++report_.num_violations;
    if (static_cast<int>(report_.violations.size()) < o_.max_messages)
      report_.violations.push_back(message);
  }

  bool present(int r) const { return !sol_.q[r].empty(); }

  // Radius about its frame's origin of a shape (bounds how far its points move when it turns).
  static double radius(const Shape& shape) {
    const Aabb box = boundingBox(shape, Pose::Identity());
    return box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).norm();
  }

  // Bound on how far any point of a moving body or held part travels over slice interval t
  // (|dp| <= |do| + angle * radius per body, between the interval's ends).
  double travelOf(int t) {
    double travel = 0;
    std::array<std::vector<Pose>, kNumRobots> before;
    std::array<Pose, kNumRobots> tool_before;
    for (int r = 0; r < kNumRobots; ++r) {
      if (!present(r)) continue;
      forward(r, sol_.q[r][t]);
      before[r] = data_[r].X_WS;
      tool_before[r] = toolPose(r);
    }
    auto moved = [](const Pose& a, const Pose& b, double rad) {
      return (b.translation() - a.translation()).norm() +
             rotationAngle(a.linear(), b.linear()) * rad;
    };
    for (int r = 0; r < kNumRobots; ++r) {
      if (!present(r)) continue;
      forward(r, sol_.q[r][t + 1]);
      const RobotModel& m = scene_.model(r);
      for (const int b : scene_.robots[r].moving_bodies)
        travel = std::max(travel, moved(before[r][b], data_[r].X_WS[b], radius(m.bodies[b].shape)));
      for (const PartTrack& p : tracks_) {
        if (t < p.pick || t >= p.place) continue;
        const int g = t < p.handover ? p.crane : p.mobile;
        if (sol_.grasps[g].robot != r) continue;
        const Pose& X_HP = sol_.grasps[g].X_HP;
        travel = std::max(travel, moved(tool_before[r] * X_HP, toolPose(r) * X_HP,
                                        radius(scene_.part_shape[p.part])));
      }
    }
    return travel;
  }

  // Piece [u0, u1] of slice interval t, with clearances d0, d1 at its ends and every point
  // travelling at most `travel` over it: two things that both move close by at most 2 travel,
  // so d0 + d1 > 2 travel proves they cannot meet inside; otherwise bisect, down to max_step.
  void refine(int t, double u0, double d0, double u1, double d1, double travel) {
    if (travel <= o_.max_step || d0 + d1 > 2.0 * travel + 2.0 * o_.penetration_tolerance) return;
    if (++refinements_ > o_.max_refinements) return;
    const double um = 0.5 * (u0 + u1);
    const double dm = sample(t, um);
    refine(t, u0, d0, um, dm, 0.5 * travel);
    refine(t, um, dm, u1, d1, 0.5 * travel);
  }

  Eigen::VectorXd interpolate(int r, int t, double u) const {
    if (u == 0.0) return sol_.q[r][t];
    return (1.0 - u) * sol_.q[r][t] + u * sol_.q[r][t + 1];
  }

  void forward(int r, const Eigen::VectorXd& q) {
    forwardKinematics(scene_.model(r), data_[r], q);
    computeCollisionPoses(scene_.model(r), data_[r]);
  }

  const Pose& toolPose(int r) const { return data_[r].X_WL[scene_.robots[r].tool_frame]; }

  // Where part p is at slice t (modes by the slice), and which robot holds it (-1 if none).
  Pose partPose(const PartTrack& p, int t, int& holder) const {
    holder = -1;
    if (sol_.kind == ProblemKind::kPose)
      return t >= p.place ? scene_.X_WP_target[p.part] : scene_.X_WP_stock[p.part];
    if (t < p.pick) return scene_.X_WP_stock[p.part];
    if (t >= p.place) return scene_.X_WP_target[p.part];
    const int g = t < p.handover ? p.crane : p.mobile;
    holder = sol_.grasps[g].robot;
    return toolPose(holder) * sol_.grasps[g].X_HP;
  }

  static double boxGap(const Aabb& a, const Aabb& b) {
    const Vec3 gap = (a.lo - b.hi).cwiseMax(b.lo - a.hi).cwiseMax(0.0);
    return gap.norm();
  }

  // rigid: the two move as one (a held part and its holder's tool), so their distance says
  // nothing about what happens between samples and is left out of the clearance.
  void pair(const Shape& a, const Pose& X_a, const Aabb& box_a, const Shape& b, const Pose& X_b,
            const Aabb& box_b, const std::string& name_a, const std::string& name_b, double time,
            bool rigid = false) {
    if (!box_a.overlaps(box_b, o_.penetration_tolerance)) {
      if (!rigid) clearance_ = std::min(clearance_, boxGap(box_a, box_b));
      return;
    }
    const double d = signedDistance(a, X_a, b, X_b).distance;
    if (!rigid) clearance_ = std::min(clearance_, std::max(d, 0.0));
    ++report_.distance_queries;
    report_.min_distance = std::min(report_.min_distance, d);
    if (d < -o_.penetration_tolerance)
      fail(fmt::format("t = {:.3f} s: {} and {} penetrate by {:.4f} m", time, name_a, name_b, -d));
  }

  // Checks the state at u in [0, 1) of slice interval t; returns its clearance: the least
  // distance over the pairs that can change (a lower bound: box gaps for pairs not evaluated).
  double sample(int t, double u) {
    ++report_.samples;
    clearance_ = std::numeric_limits<double>::infinity();
    const double time = (1.0 - u) * sol_.times[t] + (u > 0 ? u * sol_.times[t + 1] : 0.0);
    for (int r = 0; r < kNumRobots; ++r) {
      if (!present(r)) continue;
      const Eigen::VectorXd q = interpolate(r, t, u);
      const RobotModel& m = scene_.model(r);
      for (int i = 0; i < m.nq; ++i)
        if (!(q[i] >= m.q_lower[i] - o_.limit_tolerance &&
              q[i] <= m.q_upper[i] + o_.limit_tolerance))
          fail(fmt::format("t = {:.3f} s: {} joint {} = {:.5f} outside [{:.5f}, {:.5f}]", time,
                           robotName(r), m.qName(i), q[i], m.q_lower[i], m.q_upper[i]));
      forward(r, q);
    }
    // Moving things: robot bodies and held parts; static things: parts at rest, scene statics.
    moving_.clear();
    resting_.clear();
    for (int r = 0; r < kNumRobots; ++r) {
      if (!present(r)) continue;
      const RobotModel& m = scene_.model(r);
      for (const int b : scene_.robots[r].moving_bodies)
        moving_.push_back({&m.bodies[b].shape, data_[r].X_WS[b],
                           boundingBox(m.bodies[b].shape, data_[r].X_WS[b]), r,
                           scene_.robots[r].ground_contact[b] != 0, &body_names_[r][b],
                           scene_.robots[r].is_tool_body[b] != 0});
    }
    for (const PartTrack& p : tracks_) {
      int holder = -1;
      const Pose X = partPose(p, t, holder);
      const Aabb box = boundingBox(scene_.part_shape[p.part], X);
      if (holder >= 0)
        moving_.push_back(
            {&scene_.part_shape[p.part], X, box, -1 - holder, false, &p.names[1 + holder]});
      else
        resting_.push_back({&scene_.part_shape[p.part], X, box, -1, false, &p.names[0]});
    }
    for (std::size_t i = 0; i < moving_.size(); ++i) {
      const Thing& a = moving_[i];
      // The scene statics within kBroadphase of a's box, from the scene's AABB tree; the others
      // are farther than that, which caps the clearance (a lower bound stays one).
      scene_.collision.overlapping(a.box, kBroadphase, stack_, [&](int id) {
        const StaticObject& so = scene_.statics[id];
        if ((so.robot < 0 || so.robot != a.robot) && (so.prop || !props_only_))
          pair(*a.shape, a.X, a.box, so.shape, so.X_WS, so.box, *a.name, so.name, time);
      });
      if (props_only_) continue;
      clearance_ = std::min(clearance_, kBroadphase);
      for (const Thing& b : resting_)
        pair(*a.shape, a.X, a.box, *b.shape, b.X, b.box, *a.name, *b.name, time);
      if (!a.ground_contact)
        pair(*a.shape, a.X, a.box, ground_.shape, ground_.X_WS, ground_.box, *a.name, ground_name_,
             time);
      for (std::size_t j = i + 1; j < moving_.size(); ++j) {
        const Thing& b = moving_[j];
        // Robot self-pairs are excluded by the models' design (robot >= 0 on both, equal).
        if (a.robot >= 0 && a.robot == b.robot) continue;
        const bool rigid =
            (a.tool && b.robot == -1 - a.robot) || (b.tool && a.robot == -1 - b.robot);
        pair(*a.shape, a.X, a.box, *b.shape, b.X, b.box, *a.name, *b.name, time, rigid);
      }
    }
    return clearance_;
  }

  void checkPose(const Pose& X, const Pose& X_ref, const std::string& what) {
    const double dp = (X.translation() - X_ref.translation()).norm();
    const double da = rotationAngle(X.linear(), X_ref.linear());
    if (dp > o_.position_tolerance || da > o_.angle_tolerance)
      fail(fmt::format("{}: pose off by {:.5f} m and {:.4f} deg", what, dp, da * 180.0 / M_PI));
  }

  Pose heldAt(int g, int t) {
    const Solution::Grasp& grasp = sol_.grasps[g];
    forward(grasp.robot, sol_.q[grasp.robot][t]);
    return toolPose(grasp.robot) * grasp.X_HP;
  }

  void checkTouch(int g, int t) {
    const Solution::Grasp& grasp = sol_.grasps[g];
    const RobotInstance& robot = scene_.robots[grasp.robot];
    forward(grasp.robot, sol_.q[grasp.robot][t]);
    const Pose X_WP = toolPose(grasp.robot) * grasp.X_HP;
    const double d = signedDistance(scene_.model(grasp.robot).bodies[robot.tool_body].shape,
                                    data_[grasp.robot].X_WS[robot.tool_body],
                                    scene_.part_shape[grasp.part], X_WP)
                         .distance;
    if (std::abs(d) > o_.touch_tolerance)
      fail(fmt::format("touch {} {}: distance {:.5f} m", robotName(grasp.robot),
                       scene_.design->parts[grasp.part].id, d));
  }

  double lowest(int part, const Pose& X) const {
    double z = std::numeric_limits<double>::infinity();
    for (const Vec3& v : scene_.polytope(part).vertices) z = std::min(z, (X * v).z());
    return z;
  }

  void zeroVelocity(int r, int s, const std::string& what) {
    if (s < 1) return;
    const double dq = (sol_.q[r][s] - sol_.q[r][s - 1]).cwiseAbs().maxCoeff();
    if (dq > o_.velocity_tolerance)
      fail(fmt::format("{}: the {} moves by {:.5f} per slice at the switch", what, robotName(r),
                       dq));
  }

  void checkSwitches() {
    for (const PartTrack& p : tracks_) {
      const std::string& id = scene_.design->parts[p.part].id;
      if (sol_.kind == ProblemKind::kPose) {
        if (p.mobile < 0 || p.place < 0) continue;
        checkPose(heldAt(p.mobile, p.place), scene_.X_WP_target[p.part], "place " + id);
        checkTouch(p.mobile, p.place);
        continue;
      }
      if (p.crane < 0 || p.mobile < 0) {
        fail("part " + id + " lacks a grasp");
        continue;
      }
      checkPose(heldAt(p.crane, p.pick), scene_.X_WP_stock[p.part], "pick " + id);
      checkTouch(p.crane, p.pick);
      const Pose X_c = heldAt(p.crane, p.handover);
      checkPose(heldAt(p.mobile, p.handover), X_c, "handover " + id);
      checkTouch(p.mobile, p.handover);
      checkPose(heldAt(p.mobile, p.place), scene_.X_WP_target[p.part], "place " + id);
      if (p.lift >= 0) {
        const double z = lowest(p.part, heldAt(p.crane, p.lift));
        if (z < o_.lift_margin - o_.position_tolerance)
          fail(fmt::format("postLift {}: lowest point at {:.4f} m", id, z));
      }
      double z_top = -std::numeric_limits<double>::infinity();
      for (const Vec3& v : scene_.polytope(p.part).vertices)
        z_top = std::max(z_top, (scene_.X_WP_target[p.part] * v).z());
      const double z_ho = lowest(p.part, X_c);
      if (z_ho < z_top + o_.handover_margin - o_.position_tolerance)
        fail(fmt::format("preHandover {}: lowest point {:.4f} m, target top {:.4f} m", id, z_ho,
                         z_top));
      if (sol_.kind == ProblemKind::kFull) {
        zeroVelocity(kCrane, p.pick, "pick " + id);
        zeroVelocity(kCrane, p.handover, "handover " + id);
        zeroVelocity(kMobile, p.handover, "handover " + id);
        zeroVelocity(kMobile, p.place, "place " + id);
      }
    }
  }

  // The insertions (P_full): from the line's first slice to the place, the held part stays on
  // the line (within position_tolerance across it and off its ends) with its target's
  // orientation (angle_tolerance), also between slices, joints interpolated linearly as the
  // verifier does.
  void checkInsertions() {
    constexpr int kSteps = 32;  // per slice interval: the line's slices are centimetres apart
    for (const Solution::Insertion& ins : sol_.insertions) {
      const PartTrack* p = nullptr;
      for (const PartTrack& t : tracks_)
        if (t.part == ins.part) p = &t;
      if (p == nullptr || p->mobile < 0 || p->place < 0) continue;
      const Solution::Grasp& g = sol_.grasps[p->mobile];
      const Pose& X_target = scene_.X_WP_target[ins.part];
      double worst = 0, worst_t = 0;
      for (int t = ins.begin; t < p->place; ++t)
        for (int j = 0; j < kSteps; ++j) {
          const double u = static_cast<double>(j) / kSteps;
          forward(g.robot, (1 - u) * sol_.q[g.robot][t] + u * sol_.q[g.robot][t + 1]);
          const Pose X = toolPose(g.robot) * g.X_HP;
          const Vec3 off = X.translation() - X_target.translation();
          const double along = off.dot(ins.d_W);
          const double out =
              std::max({(off - along * ins.d_W).norm(), -along, along - ins.distance});
          const double turn = rotationAngle(X.linear(), X_target.linear());
          const double v = std::max(out / o_.position_tolerance, turn / o_.angle_tolerance);
          if (v > worst)
            worst = v, worst_t = sol_.times[t] + u * (sol_.times[t + 1] - sol_.times[t]);
        }
      if (worst > 1)
        fail(fmt::format("insertion {}: off its line at t = {:.3f} s ({:.2f} x the tolerance)",
                         scene_.design->parts[ins.part].id, worst_t, worst));
    }
  }

  const Scene& scene_;
  const Solution& sol_;
  const RecheckOptions& o_;
  std::array<RobotData, kNumRobots> data_;
  StaticObject ground_;
  const std::string ground_name_ = "the ground";
  std::vector<PartTrack> tracks_;
  RecheckReport report_;
  double clearance_ = 0;     // of the current sample (see sample)
  bool props_only_ = false;  // sample checks the props alone (the start of P_full)
  int refinements_ = 0;
  // Moving things (robot bodies, held parts) and parts at rest of the current sample (reused).
  struct Thing {
    const Shape* shape;
    Pose X;
    Aabb box;
    int robot;  // robot it belongs to / is held by (-1 - robot for a held part; -1: at rest)
    bool ground_contact;
    const std::string* name;
    bool tool = false;  // the robot's tool body
  };
  static constexpr double kBroadphase = 1.0;  // m (see sample)
  std::array<std::vector<std::string>, kNumRobots> body_names_;
  std::vector<Thing> moving_, resting_;
  std::vector<int> stack_;
};

}  // namespace

RecheckReport recheckSolution(const Scene& scene, const Solution& solution,
                              const RecheckOptions& options) {
  return Checker(scene, solution, options).run();
}

}  // namespace baustelle::komo
