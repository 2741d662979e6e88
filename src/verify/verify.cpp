#include "verify/verify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "geometry/distance.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"
#include "verify/robustness.hpp"
#include "verify/stability_check.hpp"
#include "verify/sweep.hpp"

namespace baustelle::verify {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPropRestTolerance = 1e-4;  // m: a prop may touch a part at rest, not enter it

// Runs of a repeated condition (a joint over its limit for 40 samples, two bodies overlapping
// for 200 states) become one violation with its first and last time and its worst value.
class Episodes {
 public:
  struct Episode {
    double t0 = 0, t1 = 0, worst = 0;
    long long last = 0;
    std::string kind, parts, what, unit;
    double scale = 1;
  };
  // A hit of condition `key` at step index `step` (consecutive steps extend an episode).
  void hit(std::uint64_t key, long long step, double t, double value, const std::string& kind,
           const std::string& parts, const std::string& what, const std::string& unit,
           double scale) {
    const auto it = open_.find(key);
    if (it != open_.end()) {
      Episode& e = episodes_[it->second];
      if (e.last >= step - 1) {
        e.t1 = t;
        e.worst = std::max(e.worst, value);
        e.last = step;
        return;
      }
    }
    open_[key] = episodes_.size();
    episodes_.push_back({t, t, value, step, kind, parts, what, unit, scale});
  }
  void emit(std::vector<Violation>& out) const {
    for (const Episode& e : episodes_) {
      std::string message = fmt::format("{} by {:.4g} {}", e.what, e.worst * e.scale, e.unit);
      if (e.t1 > e.t0) message += fmt::format(", from t={:.4f} s to t={:.4f} s", e.t0, e.t1);
      out.push_back({e.t0, e.kind, e.parts, message});
    }
  }

 private:
  std::vector<Episode> episodes_;
  std::unordered_map<std::uint64_t, std::size_t> open_;
};

std::uint64_t pairKey(std::uint64_t a, std::uint64_t b) {
  if (a > b) std::swap(a, b);
  return (a << 32) | b;
}

void kinematics(const PlanRobot& robot, RobotData& data, const Eigen::VectorXd& q) {
  data.X_WB = robot.X_WB;
  forwardKinematics(robot.model, data, q);
  computeCollisionPoses(robot.model, data);
}

// Checks of one plan, sharing the decoded plan, the options and the violation list.
class Verifier {
 public:
  Verifier(const PlanContext& plan, const VerifyOptions& options, VerifyReport& report)
      : c_(plan), o_(options), report_(report) {
    for (int r = 0; r < kNumRobots; ++r) data_.emplace_back(c_.robots[r].model);
  }

  void run() {
    checkTimes();
    checkJoints();
    checkPartsAndGrasps();
    checkSupport();
    checkCollisions();
    checkPropsAmongParts();
    checkInsertions();
    if (o_.stability) checkStability();
    episodes_.emit(violations_);
  }

  std::vector<Violation> violations_;

 private:
  void add(double t, const std::string& kind, const std::string& parts,
           const std::string& message) {
    violations_.push_back({t, kind, parts, message});
  }
  const std::string& id(int part) const { return c_.design.parts[part].id; }
  std::string bodyName(int robot, int body) const {
    return fmt::format("{}/{}", robotName(robot), c_.robots[robot].model.bodies[body].name);
  }

  void checkTimes() {
    const auto& t = c_.t;
    if (t[0] != 0)
      add(t[0], "time", "", fmt::format("the trajectory starts at t={} s, not 0", t[0]));
    for (std::size_t i = 1; i < t.size(); ++i)
      if (!(t[i] > t[i - 1]))
        add(t[i], "time", "",
            fmt::format("sample {} at t={} s does not come after sample {} at t={} s", i, t[i],
                        i - 1, t[i - 1]));
    const auto& s = c_.subgoals;
    for (std::size_t k = 0; k < s.size(); ++k) {
      if (s[k].begin < 0 || s[k].end < 0)
        add(s[k].t_begin, "time", "",
            fmt::format("subgoal {} spans [{}, {}] s, which are not both sample times", k,
                        s[k].t_begin, s[k].t_end));
      if (k > 0 && s[k].t_begin != s[k - 1].t_end)
        add(s[k].t_begin, "time", "",
            fmt::format("subgoal {} begins at t={} s, subgoal {} ended at t={} s", k, s[k].t_begin,
                        k - 1, s[k - 1].t_end));
    }
    if (!s.empty() && (s.front().t_begin != t.front() || s.back().t_end != t.back()))
      add(s.back().t_end, "time", "",
          fmt::format("the subgoals span [{}, {}] s, the trajectory [{}, {}] s", s.front().t_begin,
                      s.back().t_end, t.front(), t.back()));
    if (s.empty() && t.size() > 1)
      add(t.back(), "time", "", "trajectory samples after t=0 but no subgoals");
  }

  void checkJoints() {
    const auto& t = c_.t;
    for (int r = 0; r < kNumRobots; ++r) {
      const PlanRobot& robot = c_.robots[r];
      const RobotModel& m = robot.model;
      for (int i = 0; i < c_.numSamples(); ++i) {
        const Eigen::VectorXd& q = c_.q[r][i];
        for (int j = 0; j < m.nq; ++j) {
          const double over = std::max(robot.lower[j] - q[j], q[j] - robot.upper[j]);
          if (over > o_.limit_tolerance)
            episodes_.hit(pairKey(3000000 + r, 100 + j), i, t[i], over, "joint_limit",
                          fmt::format("{}/{}", robotName(r), m.qName(j)),
                          fmt::format("{} = {:.6g} outside [{:.6g}, {:.6g}]", m.qName(j), q[j],
                                      robot.lower[j], robot.upper[j]),
                          "", 1);
        }
        if (i == 0) continue;
        const double dt = t[i] - t[i - 1];
        if (!(dt > 0)) continue;  // reported by checkTimes
        for (int j = 0; j < m.nq; ++j) {
          const double v = std::abs(q[j] - c_.q[r][i - 1][j]) / dt;
          const double limit = m.velocity_limit[j];
          if (v > limit * (1 + o_.velocity_tolerance) + 1e-9)
            episodes_.hit(pairKey(3000010 + r, 100 + j), i, t[i - 1], v / limit, "velocity",
                          fmt::format("{}/{}", robotName(r), m.qName(j)),
                          fmt::format("{} moves faster than its limit {:.4g}", m.qName(j), limit),
                          "x the limit", 1);
        }
      }
    }
  }

  Pose partPose(const PlanGrasp& g, int sample) {
    RobotData& d = data_[g.robot];
    kinematics(c_.robots[g.robot], d, c_.q[g.robot][sample]);
    return framePose(d, c_.robots[g.robot].tool_frame) * g.X_HP;
  }

  // Smallest |signed distance| between the holder's tool shapes and the part at X_WP, after
  // partPose's kinematics of that robot.
  double toolDistance(int robot, int part, const Pose& X_WP) {
    const PlanRobot& pr = c_.robots[robot];
    double best = kInf;
    for (const int b : pr.tool_bodies) {
      const SignedDistance sd =
          signedDistance(pr.model.bodies[b].shape, data_[robot].X_WS[b], c_.part_shape[part], X_WP);
      ++report_.distance_queries;
      best = std::min(best, std::abs(sd.distance));
    }
    return pr.tool_bodies.empty() ? 0 : best;
  }

  // Position and angle error of X against the reference, as a message or "".
  std::string poseMismatch(const Pose& X, const Pose& X_ref, const std::string& what) const {
    const double dp = (X.translation() - X_ref.translation()).norm();
    const double da = rotationAngle(X.rotation(), X_ref.rotation());
    if (dp <= o_.position_tolerance && da <= o_.angle_tolerance) return "";
    return fmt::format("{} off by {:.2f} mm and {:.3f} degree", what, dp * 1e3, da / kDegree);
  }

  void checkTouch(const PlanGrasp& g, int sample, const Pose& X_WP, const char* kind,
                  const char* when) {
    const double d = toolDistance(g.robot, g.part, X_WP);
    if (d > o_.touch_tolerance)
      add(c_.t[sample], kind, fmt::format("{}, {}", id(g.part), robotName(g.robot)),
          fmt::format("{}'s tool is {:.2f} mm from the part at {} (tolerance {:.2f} mm)",
                      robotName(g.robot), d * 1e3, when, o_.touch_tolerance * 1e3));
  }

  void checkPartsAndGrasps() {
    const int n = c_.numParts();
    std::vector<std::vector<int>> placements(n), grasps(n);
    for (std::size_t k = 0; k < c_.placements.size(); ++k)
      placements[c_.placements[k].part].push_back(static_cast<int>(k));
    for (std::size_t k = 0; k < c_.grasps.size(); ++k)
      grasps[c_.grasps[k].part].push_back(static_cast<int>(k));
    std::vector<char> unplaced(n, 0);
    for (const int p : c_.unplaced) unplaced[p] = 1;

    for (int p = 0; p < n; ++p) {
      const auto& pl = placements[p];
      if (pl.size() > 1)
        add(c_.placements[pl[1]].t, "placement", id(p),
            fmt::format("placed {} times (at t={} s and t={} s{})", pl.size(),
                        c_.placements[pl[0]].t, c_.placements[pl[1]].t,
                        pl.size() > 2 ? ", ..." : ""));
      if (pl.empty() && !grasps[p].empty())
        add(c_.grasps[grasps[p].back()].t_end, "placement", id(p), "picked but never placed");
      else if (pl.empty() && !o_.allow_incomplete)
        add(c_.t.back(), "placement", id(p),
            unplaced[p] ? "never placed (listed as unplaced)" : "never placed");
      if (!pl.empty() && unplaced[p])
        add(c_.placements[pl[0]].t, "placement", id(p), "placed but also listed as unplaced");
      if (pl.empty() && grasps[p].empty()) continue;
      if (!c_.has_stock[p]) {
        add(0, "pick", id(p), "the part has no stock pose in site.stock");
        continue;
      }

      // The grasp chain: stock -> grasp 0 -> grasp 1 -> ... -> target.
      auto& gs = grasps[p];
      std::sort(gs.begin(), gs.end(),
                [&](int a, int b) { return c_.grasps[a].t_begin < c_.grasps[b].t_begin; });
      bool samples_ok = true;
      for (const int k : gs) {
        const PlanGrasp& g = c_.grasps[k];
        if (g.begin < 0 || g.end < 0) {
          add(g.t_begin, "grasp", fmt::format("{}, {}", id(p), robotName(g.robot)),
              fmt::format("grasp [{}, {}] s does not begin and end at sample times", g.t_begin,
                          g.t_end));
          samples_ok = false;
        }
      }
      if (!samples_ok) continue;
      if (!pl.empty() && gs.empty()) {
        add(c_.placements[pl[0]].t, "placement", id(p), "placed without ever being held");
        continue;
      }
      const PlanGrasp& first = c_.grasps[gs.front()];
      {
        const Pose X = partPose(first, first.begin);
        const std::string m = poseMismatch(X, c_.X_WP_stock[p], "the part's pose at the pick");
        if (!m.empty())
          add(first.t_begin, "pick", fmt::format("{}, {}", id(p), robotName(first.robot)),
              m + " from its stock pose");
        checkTouch(first, first.begin, X, "grasp", "the pick");
      }
      for (std::size_t k = 0; k + 1 < gs.size(); ++k) {
        const PlanGrasp& a = c_.grasps[gs[k]];
        const PlanGrasp& b = c_.grasps[gs[k + 1]];
        const std::string parts =
            fmt::format("{}, {}, {}", id(p), robotName(a.robot), robotName(b.robot));
        if (a.t_end != b.t_begin) {
          add(a.t_end, "grasp", parts,
              fmt::format("held until t={} s, next held from t={} s (a {})", a.t_end, b.t_begin,
                          a.t_end < b.t_begin ? "gap" : "overlap"));
          continue;
        }
        const Pose X_a = partPose(a, a.end);
        const double da = toolDistance(a.robot, p, X_a);
        const Pose X_b = partPose(b, b.begin);
        const double db = toolDistance(b.robot, p, X_b);
        const std::string m = poseMismatch(X_b, X_a, "the part's poses from the two holders");
        if (!m.empty()) add(a.t_end, "handover", parts, m);
        for (const auto& [robot, d] : {std::pair{a.robot, da}, std::pair{b.robot, db}})
          if (d > o_.touch_tolerance)
            add(a.t_end, "handover", parts,
                fmt::format("{}'s tool is {:.2f} mm from the part at the handover (tolerance "
                            "{:.2f} mm)",
                            robotName(robot), d * 1e3, o_.touch_tolerance * 1e3));
      }
      if (pl.empty()) continue;
      const PlanPlacement& place = c_.placements[pl[0]];
      const PlanGrasp& last = c_.grasps[gs.back()];
      if (place.sample < 0) {
        add(place.t, "placement", id(p),
            fmt::format("placed at t={} s, not a sample time", place.t));
      } else if (last.t_end != place.t) {
        add(place.t, "placement", id(p),
            fmt::format("placed at t={} s but its last grasp ends at t={} s", place.t, last.t_end));
      } else {
        const Pose X = partPose(last, last.end);
        const std::string m = poseMismatch(X, c_.design.parts[p].X_WP, "the part's pose");
        if (!m.empty())
          add(place.t, "target", fmt::format("{}, {}", id(p), robotName(last.robot)),
              m + " from its target at the placement");
        checkTouch(last, last.end, X, "grasp", "the placement");
      }
    }
    // A robot holds at most one part at a time (grasps may share an end sample).
    for (int r = 0; r < kNumRobots; ++r) {
      std::vector<const PlanGrasp*> held;
      for (const PlanGrasp& g : c_.grasps)
        if (g.robot == r) held.push_back(&g);
      std::sort(held.begin(), held.end(),
                [](const PlanGrasp* a, const PlanGrasp* b) { return a->t_begin < b->t_begin; });
      for (std::size_t k = 1; k < held.size(); ++k)
        if (held[k]->t_begin < held[k - 1]->t_end)
          add(held[k]->t_begin, "grasp",
              fmt::format("{}, {}, {}", id(held[k - 1]->part), id(held[k]->part), robotName(r)),
              fmt::format("{} picks {} at t={} s while holding {} until t={} s", robotName(r),
                          id(held[k]->part), held[k]->t_begin, id(held[k - 1]->part),
                          held[k - 1]->t_end));
    }
  }

  void checkSupport() {
    std::vector<double> placed_at(c_.numParts(), kInf);
    for (const int k : c_.placementOrder()) {
      const PlanPlacement& pl = c_.placements[k];
      const int p = pl.part;
      if (!(placed_at[p] < kInf)) {
        bool supported = c_.design.parts[p].ground;
        for (const int nb : c_.design.neighbours[p]) supported |= placed_at[nb] < pl.t;
        if (!supported)
          add(pl.t, "support", id(p),
              "placed although it is not a ground part and no neighbour is placed before it");
      }
      placed_at[p] = std::min(placed_at[p], pl.t);
    }
    report_.parts_placed = 0;
    for (const double t : placed_at) report_.parts_placed += t < kInf;
    if (c_.complete && report_.parts_placed < c_.numParts())
      add(c_.t.back(), "placement", "",
          fmt::format("the plan says it is complete but places {} of {} parts",
                      report_.parts_placed, c_.numParts()));
  }

  void checkStability() {
    report_.stability_checked = true;
    StabilityCheck s = verify::checkStability(c_, o_);
    for (Violation& v : s.violations) violations_.push_back(std::move(v));
    report_.unstable_steps = std::move(s.unstable_steps);
    report_.props = s.props;
  }

  // ---- collisions, insertions, clearance -------------------------------------------------

  // Per part: the sample of its placement (-1: not placed) and its insertion interval
  // [t_begin, t] (empty without one).
  struct Contact {
    int placed_at = -1;
    double insert_begin = kInf, insert_end = -kInf;
  };

  std::vector<Contact> contacts() const {
    std::vector<Contact> out(c_.numParts());
    for (std::size_t k = 0; k < c_.placements.size(); ++k) {
      const PlanPlacement& pl = c_.placements[k];
      out[pl.part].placed_at = pl.sample;
      out[pl.part].insert_end = pl.t;
      // From the sample before the line's start (the part comes to it, close to partners it
      // slides along), or without a line the last interval before the placement.
      double begin = pl.t;
      if (const auto& ins = c_.plan.placements[k].insertion) begin = ins->t_begin;
      const auto it = std::lower_bound(c_.t.begin(), c_.t.end(), begin - 1e-9);
      if (it != c_.t.begin()) begin = *(it - 1);
      out[pl.part].insert_begin = begin;
    }
    return out;
  }

  // The subgoal of each interval (the one whose span holds it; -1 outside).
  std::vector<int> subgoalOfInterval() const {
    std::vector<int> out(std::max(0, c_.numSamples() - 1), -1);
    for (std::size_t k = 0; k < c_.subgoals.size(); ++k) {
      const PlanSubgoal& s = c_.subgoals[k];
      if (s.begin < 0 || s.end < 0) continue;
      for (int i = s.begin; i < s.end && i < static_cast<int>(out.size()); ++i)
        out[i] = static_cast<int>(k);
    }
    return out;
  }

  // [collision] over the whole trajectory, and each subgoal's clearance: the smallest distance
  // between a moving body or held part and the structure (parts at their targets), outside the
  // contact phase (a part's insertion from the sample before its line starts, during which it
  // and the mobile robot work against its partners; the tools with the parts they handle).
  void checkCollisions() {
    SweepOptions so = sweepOptions(o_, c_);
    so.clearance_window = o_.clearance_window;
    CollisionSweep sweep(c_, so, planRobots(c_));
    const std::vector<Contact> contact = contacts();
    const std::vector<int> subgoal_of = subgoalOfInterval();
    report_.clearance.assign(c_.subgoals.size(), Clearance{});
    for (std::size_t k = 0; k < c_.subgoals.size(); ++k)
      report_.clearance[k].subgoal = static_cast<int>(k);
    const auto inserting = [&](int part, double t) {
      return part >= 0 && t >= contact[part].insert_begin && t <= contact[part].insert_end;
    };
    std::vector<int> mobile_part(c_.numSamples(), -1);  // the part the mobile robot holds
    // Per subgoal, the parts a tool grasps, holds or releases in it (tool contacts by design).
    std::vector<std::vector<int>> handled(c_.subgoals.size());
    for (const PlanGrasp& g : c_.grasps) {
      if (g.begin < 0 || g.end < 0) continue;
      if (g.robot == kMobile)
        for (int i = g.begin; i <= g.end; ++i) mobile_part[i] = g.part;
      for (std::size_t k = 0; k < c_.subgoals.size(); ++k)
        if (g.begin <= c_.subgoals[k].end && g.end >= c_.subgoals[k].begin)
          handled[k].push_back(g.part);
    }
    const SweepResult r = sweep.run(0, c_.numSamples() - 1, [&](const SweepPair& p) {
      if (p.distance + p.tolerance < 0) {
        const std::string names = sweep.names(p);
        // A prop: the crew's, in the robots' way from its installation to its removal.
        episodes_.hit(p.key, p.state, p.t, -p.distance, "collision", names,
                      p.b_prop >= 0 ? names + ": the prop stands there then, and they overlap"
                                    : names + " overlap",
                      "mm", 1e3);
      }
      // Clearance: against the structure only, outside the contact phase.
      if (!p.b_static || p.b_part < 0) return;
      const Contact& b = contact[p.b_part];
      if (b.placed_at < 0 || b.placed_at > p.interval) return;
      if (inserting(p.a_part, p.t)) return;
      if (p.a_robot == kMobile && p.a_part < 0 && inserting(mobile_part[p.interval], p.t)) return;
      const int k = subgoal_of[p.interval];
      if (k < 0) return;
      if (p.a_tool && std::find(handled[k].begin(), handled[k].end(), p.b_part) != handled[k].end())
        return;
      Clearance& cl = report_.clearance[k];
      if (p.distance < cl.min_distance) {
        cl.min_distance = p.distance;
        cl.t = p.t;
        cl.between = sweep.names(p);
      }
    });
    report_.states_checked += r.states_checked;
    report_.distance_queries += r.distance_queries;
    report_.min_distance = r.min_distance;
    // A motion too large to check is a violation, not a hang (verify/sweep.hpp's bounds).
    for (const SweepGap& g : r.unchecked)
      add(g.t0, "collision", "",
          fmt::format("not checked: between t = {} s and {} s a point moves {:.3g} m and a joint "
                      "turns {:.3g} rad, more than {:g} checked states can cover",
                      g.t0, g.t1, g.displacement, g.angle, kMaxStatesPerInterval));
    if (r.stopped_at >= 0)
      add(r.stopped_t, "collision", "",
          fmt::format("not checked from t = {} s on: the plan needs more than {:g} checked "
                      "states (--max-step and --max-angle-step set the resolution)",
                      r.stopped_t, so.max_states));
  }

  // [collision] a prop and the parts at rest while it stands: those at their targets (placed
  // before its removal) and those still in the stock yard (picked after its installation), the
  // part it carries too (its shaft stops below it), at the plan's part scale. The sweep checks
  // the moving bodies; this, what stands still.
  void checkPropsAmongParts() {
    std::vector<double> placed(c_.numParts(), kInf), picked(c_.numParts(), kInf);
    for (const PlanPlacement& pl : c_.placements)
      if (pl.part >= 0) placed[pl.part] = std::min(placed[pl.part], pl.t);
    for (const PlanGrasp& g : c_.grasps)
      if (g.part >= 0) picked[g.part] = std::min(picked[g.part], g.t_begin);
    for (const PlanProp& prop : c_.props) {
      const std::string& name = c_.plan.props[prop.record].id;
      const Aabb box = boundingBox(prop.shape, prop.X_WS);
      const double until = prop.t_removed < 0 ? kInf : prop.t_removed;
      for (int p = 0; p < c_.numParts(); ++p) {
        const auto overlap = [&](const Pose& X_WP, double t, const char* where) {
          if (!box.overlaps(boundingBox(c_.part_shape[p], X_WP))) return;
          const double d = signedDistance(prop.shape, prop.X_WS, c_.part_shape[p], X_WP).distance;
          if (d < -kPropRestTolerance)
            add(t, "collision", fmt::format("prop {}, {}", name, id(p)),
                fmt::format("prop {} stands through {} {} by {:.1f} mm", name, id(p), where,
                            -d * 1e3));
        };
        if (placed[p] <= until)
          overlap(c_.design.parts[p].X_WP, std::max(placed[p], prop.t_installed), "at its target");
        if (c_.has_stock[p] && picked[p] >= prop.t_installed)
          overlap(c_.X_WP_stock[p], prop.t_installed, "in the stock yard");
      }
    }
  }

  // Interpolated states between the check at sample i (of grasp g's robot) and one dq further,
  // for the insertion check: any point of the part moves at most position_tolerance and it
  // turns at most angle_tolerance from one to the next (bounds from the kinematics at i).
  int insertionSteps(const PlanGrasp& g, int i, const Eigen::VectorXd& dq) {
    const PlanRobot& robot = c_.robots[g.robot];
    RobotData& data = data_[g.robot];
    kinematics(robot, data, c_.q[g.robot][i]);
    const Vec3 p = (framePose(data, robot.tool_frame) * g.X_HP).translation();
    const double radius = c_.part_radius[g.part];
    double move = 0, turn = 0;
    for (const int j : robot.model.links[robot.tool_frame].support) {
      const Joint& joint = robot.model.joints[j];
      const double step = std::abs(dq[joint.q_index]);
      if (joint.type == JointType::kPrismatic) {
        move += step;
      } else {
        move += step * ((p - data.p_WJ[j]).norm() + radius);
        turn += step;
      }
    }
    // At most 1e5 states an interval (a jump that large is a joint limit or velocity violation).
    const double steps =
        std::ceil(std::max(move / o_.position_tolerance, turn / o_.angle_tolerance));
    return static_cast<int>(std::clamp(steps, 1.0, 1e5));
  }

  // [insertion] from t_begin to its placement a part recorded as inserted along a line is on
  // that line (within position_tolerance, at the trajectory's samples and at the interpolated
  // states between them, insertionSteps) with its target's orientation, and the line's
  // direction leaves its target without penetrating the partners placed before it (d . n >= 0
  // for every contact normal, from the design's interfaces).
  void checkInsertions() {
    std::vector<int> last_grasp(c_.numParts(), -1);
    for (std::size_t k = 0; k < c_.grasps.size(); ++k) {
      const int p = c_.grasps[k].part;
      if (last_grasp[p] < 0 || c_.grasps[k].t_end > c_.grasps[last_grasp[p]].t_end)
        last_grasp[p] = static_cast<int>(k);
    }
    std::vector<double> placed_t(c_.numParts(), kInf);
    for (const PlanPlacement& pl : c_.placements)
      placed_t[pl.part] = std::min(placed_t[pl.part], pl.t);
    for (std::size_t k = 0; k < c_.placements.size(); ++k) {
      const auto& ins = c_.plan.placements[k].insertion;
      const PlanPlacement& pl = c_.placements[k];
      if (!ins || last_grasp[pl.part] < 0) continue;
      const PlanGrasp& g = c_.grasps[last_grasp[pl.part]];
      const Vec3 d(ins->direction[0], ins->direction[1], ins->direction[2]);
      const Pose& X_target = c_.design.parts[pl.part].X_WP;
      for (const Interface& f : c_.design.interfaces) {
        Vec3 n = f.normal_W;
        int other = f.b == Interface::kGround ? -2 : -1;
        if (f.a == pl.part && f.b != Interface::kGround) {
          other = f.b;
          n = -n;
        } else if (f.b == pl.part) {
          other = f.a;
        } else if (!(f.a == pl.part && f.b == Interface::kGround)) {
          continue;
        }
        if (other >= 0 && !(placed_t[other] < pl.t)) continue;
        if (d.dot(n) < -1e-6)
          add(ins->t_begin, "insertion",
              fmt::format("{}, {}", id(pl.part), other >= 0 ? id(other) : std::string("ground")),
              fmt::format("the insertion direction enters {} (d . n = {:.4f})",
                          other >= 0 ? id(other) : std::string("the ground"), d.dot(n)));
      }
      double worst = 0, worst_t = 0;
      const auto measure = [&](const Pose& X, double t) {
        const Vec3 o = X.translation() - X_target.translation();
        const double along = std::clamp(o.dot(d), 0.0, ins->distance);
        const double off =
            (o - along * d).norm() + rotationAngle(X.rotation(), X_target.rotation()) /
                                         o_.angle_tolerance * o_.position_tolerance;
        if (off > worst) {
          worst = off;
          worst_t = t;
        }
      };
      int prev = -1;
      for (int i = g.begin; i >= 0 && i <= g.end; ++i) {
        if (c_.t[i] < ins->t_begin - 1e-9) continue;
        // Between two samples on the line the robot moves along the linear interpolation of
        // its joints: checked where the part has moved at most position_tolerance and turned
        // at most angle_tolerance since the last check (a turn about its own axis or an arc
        // between samples on the line leaves it too).
        if (prev >= 0) {
          const Eigen::VectorXd& qa = c_.q[g.robot][prev];
          const Eigen::VectorXd dq = c_.q[g.robot][i] - qa;
          const int steps = std::max(insertionSteps(g, prev, dq), insertionSteps(g, i, dq));
          // All insertions together within the sweep's budget (a plan of a million placements
          // of one part, or a million samples on a line, would run for days).
          insertion_states_ += steps;
          if (insertion_states_ > kMaxSweepStates) {
            add(c_.t[prev], "insertion", id(pl.part),
                fmt::format("not checked from t = {} s on: the insertions need more than {:g} "
                            "checked states",
                            c_.t[prev], kMaxSweepStates));
            return;
          }
          for (int s = 1; s < steps; ++s) {
            const double f = static_cast<double>(s) / steps;
            RobotData& data = data_[g.robot];
            kinematics(c_.robots[g.robot], data, qa + f * dq);
            measure(framePose(data, c_.robots[g.robot].tool_frame) * g.X_HP,
                    c_.t[prev] + f * (c_.t[i] - c_.t[prev]));
          }
        }
        measure(partPose(g, i), c_.t[i]);
        prev = i;
      }
      if (worst > o_.position_tolerance)
        add(worst_t, "insertion", id(pl.part),
            fmt::format("off its insertion line by {:.2f} mm (position and rotation, tolerance "
                        "{:.2f} mm and {:.2f} degree)",
                        worst * 1e3, o_.position_tolerance * 1e3, o_.angle_tolerance / kDegree));
    }
  }

  const PlanContext& c_;
  const VerifyOptions& o_;
  VerifyReport& report_;
  std::vector<RobotData> data_;
  Episodes episodes_;
  double insertion_states_ = 0;  // interpolated states of checkInsertions
};

}  // namespace

namespace {

/// Options that would make the checks meaningless or endless are a caller's bug (the CLI bounds
/// them, cli/number_option.hpp).
void requireValid(const VerifyOptions& o) {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0 && std::isfinite(v)))
      throw std::invalid_argument(
          fmt::format("verify option {} = {} must be finite and > 0", name, v));
  };
  positive(o.position_tolerance, "position_tolerance");
  positive(o.angle_tolerance, "angle_tolerance");
  positive(o.touch_tolerance, "touch_tolerance");
  positive(o.max_step, "max_step");
  positive(o.max_angle_step, "max_angle_step");
  for (const double v : {o.penetration_tolerance, o.limit_tolerance, o.velocity_tolerance,
                         o.clearance_window, o.robustness.position_error, o.robustness.angle_error})
    if (!(v >= 0 && std::isfinite(v)))
      throw std::invalid_argument(fmt::format("verify option = {}: must be finite and >= 0", v));
  // The connections: negative stands for the plan's claim.
  for (const double v : {o.mu, o.bolt_tension, o.ground_bolt_tension})
    if (!std::isfinite(v))
      throw std::invalid_argument(fmt::format("verify option = {}: must be finite", v));
  // contact_tolerance < 0 stands for the plan's.
  if (!std::isfinite(o.contact_tolerance) || o.contact_tolerance > limits::kMaxContactTolerance)
    throw std::invalid_argument(
        fmt::format("verify option contact_tolerance = {} must be at most {:g}",
                    o.contact_tolerance, limits::kMaxContactTolerance));
  if (o.robustness.samples < 0)
    throw std::invalid_argument(
        fmt::format("verify option robustness.samples = {} must be >= 0", o.robustness.samples));
}

}  // namespace

SweepOptions sweepOptions(const VerifyOptions& o, const PlanContext& plan) {
  SweepOptions s;
  s.max_step = o.max_step;
  s.max_angle_step = o.max_angle_step;
  s.penetration_tolerance = o.penetration_tolerance;
  s.distance_skipping = o.distance_skipping;
  s.contact_tolerance = o.contact_tolerance;
  if (s.contact_tolerance < 0) {
    // The plan's claim, read as the planner reads its options (exact type, its bounds): a plan
    // may not declare its parts' overlaps allowed.
    const nlohmann::json& options = plan.plan.header.options;
    const auto it = options.find("contact_tolerance");
    s.contact_tolerance = 1e-3;
    if (it != options.end()) {
      if (!it->is_number())
        throw InputError(plan.file, "/options/contact_tolerance",
                         fmt::format("expected a number, got {}", it->type_name()));
      const double v = it->get<double>();
      if (!(v >= 0 && v <= limits::kMaxContactTolerance))
        throw InputError(plan.file, "/options/contact_tolerance",
                         fmt::format("{} is not in [0, {:g}] m", abbreviated(it->dump()),
                                     limits::kMaxContactTolerance));
      s.contact_tolerance = v;
    }
  }
  return s;
}

VerifyReport verifyPlan(const PlanContext& plan, const VerifyOptions& options) {
  requireValid(options);
  const SweepOptions sweep = sweepOptions(options, plan);  // the plan's claims refused first
  const auto start = std::chrono::steady_clock::now();
  VerifyReport report;
  report.samples = plan.numSamples();
  report.parts_total = plan.numParts();
  report.complete = plan.complete;
  Verifier verifier(plan, options, report);
  verifier.run();
  report.robustness = checkRobustness(plan, sweep, options.robustness);
  std::vector<Violation>& v = verifier.violations_;
  std::stable_sort(v.begin(), v.end(),
                   [](const Violation& a, const Violation& b) { return a.t < b.t; });
  report.num_violations = static_cast<int>(v.size());
  report.ok = v.empty();
  if (static_cast<int>(v.size()) > options.max_messages)
    v.resize(std::max(0, options.max_messages));
  report.violations = std::move(v);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

namespace {

nlohmann::json finite(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// Per subgoal, and the smallest and the median over them.
nlohmann::json clearanceJson(const VerifyReport& r) {
  nlohmann::json per = nlohmann::json::array();
  std::vector<double> d;
  for (const Clearance& c : r.clearance) {
    per.push_back({{"subgoal", c.subgoal},
                   {"min_distance", finite(c.min_distance)},
                   {"t", c.t},
                   {"between", c.between}});
    if (std::isfinite(c.min_distance)) d.push_back(c.min_distance);
  }
  std::sort(d.begin(), d.end());
  return {{"min", d.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.front())},
          {"median", d.empty() ? nlohmann::json(nullptr) : nlohmann::json(d[d.size() / 2])},
          {"per_subgoal", per}};
}

nlohmann::json robustnessJson(const RobustnessReport& r) {
  nlohmann::json per = nlohmann::json::array();
  for (const PlacementRobustness& p : r.per_placement)
    per.push_back({{"subgoal", p.subgoal},
                   {"parts", p.parts},
                   {"free", p.free},
                   {"samples", p.samples},
                   {"collision", p.collision}});
  return {{"checked", r.checked},
          {"placements", r.placements},
          {"robust_placements", r.robust_placements},
          {"share", r.share()},
          {"samples", r.samples},
          {"free_samples", r.free_samples},
          {"per_placement", per}};
}

}  // namespace

nlohmann::json toJson(const VerifyReport& r) {
  nlohmann::json violations = nlohmann::json::array();
  for (const Violation& v : r.violations)
    violations.push_back(
        {{"t", v.t}, {"kind", v.kind}, {"parts", v.parts}, {"message", v.message}});
  nlohmann::json unstable = nlohmann::json::array();
  for (const UnstableStep& u : r.unstable_steps)
    unstable.push_back({{"step", u.step},
                        {"t", u.t},
                        {"part", u.part},
                        {"objective", u.objective},
                        {"unbalanced", u.unbalanced}});
  return {{"format", "baustelle-verify"},
          {"version", 1},
          {"ok", r.ok},
          {"num_violations", r.num_violations},
          {"violations", violations},
          {"samples", r.samples},
          {"states_checked", r.states_checked},
          {"distance_queries", r.distance_queries},
          {"min_distance", std::isfinite(r.min_distance) ? nlohmann::json(r.min_distance)
                                                         : nlohmann::json(nullptr)},
          {"parts_placed", r.parts_placed},
          {"parts_total", r.parts_total},
          {"complete", r.complete},
          {"stability",
           {{"checked", r.stability_checked},
            {"unstable_steps", unstable},
            {"certified", r.props.certified},
            {"props",
             {{"installed", r.props.installed},
              {"most_at_once", r.props.most_at_once},
              {"left_standing", r.props.left_standing},
              {"prop_hours", r.props.prop_hours}}}}},
          {"clearance", clearanceJson(r)},
          {"robustness", robustnessJson(r.robustness)},
          {"seconds", r.seconds}};
}

std::string toText(const VerifyReport& r) {
  std::string out = fmt::format(
      "{}: {} of {} parts placed{}, {} samples, {} states checked for collision, {} distance "
      "queries, min distance {:.4g} m, {:.2f} s\n",
      r.ok ? "plan verifies"
           : fmt::format("plan does NOT verify ({} violations)", r.num_violations),
      r.parts_placed, r.parts_total, r.complete ? " (complete)" : "", r.samples, r.states_checked,
      r.distance_queries, r.min_distance, r.seconds);
  for (const Violation& v : r.violations)
    out += fmt::format("  t={:.4f} s  {}  {}: {}\n", v.t, v.kind, v.parts, v.message);
  {
    const nlohmann::json c = clearanceJson(r);
    if (!c["min"].is_null()) {
      const Clearance* worst = nullptr;
      for (const Clearance& k : r.clearance)
        if (!worst || k.min_distance < worst->min_distance) worst = &k;
      out += fmt::format(
          "clearance to the structure outside the contact phase: min {:.1f} mm (subgoal {}, "
          "t={:.3f} s, {}), median over subgoals {:.1f} mm\n",
          worst->min_distance * 1e3, worst->subgoal, worst->t, worst->between,
          c["median"].get<double>() * 1e3);
    }
  }
  if (r.robustness.checked) {
    const RobustnessReport& b = r.robustness;
    out += fmt::format(
        "robustness: {} of {} placements ({:.1f}%) collision-free in all replays, {} of {} "
        "replays free\n",
        b.robust_placements, b.placements, 100 * b.share(), b.free_samples, b.samples);
    int listed = 0;
    for (const PlacementRobustness& p : b.per_placement)
      if (p.free < p.samples && listed++ < 5)
        out += fmt::format("  subgoal {} ({}): {} of {} free; e.g. {}\n", p.subgoal, p.parts,
                           p.free, p.samples, p.collision);
  }
  if (r.num_violations > static_cast<int>(r.violations.size()))
    out += fmt::format("  ... and {} more\n",
                       r.num_violations - static_cast<int>(r.violations.size()));
  if (r.stability_checked && r.props.installed > 0)
    out += fmt::format(
        "props: {} installed, at most {} at once, {} left standing at the end, {:.2f} prop-hours "
        "of plan time\n",
        r.props.installed, r.props.most_at_once, r.props.left_standing, r.props.prop_hours);
  if (r.stability_checked) {
    if (r.unstable_steps.empty()) {
      out += r.props.installed > 0
                 ? "stability: every placement step stands with the props then standing\n"
                 : "stability: every placement step stands without temporary support\n";
    } else {
      // The first steps (a whole shell can list hundreds; --json has them all).
      constexpr std::size_t kListed = 20;
      out += fmt::format(
          "stability: {} placement step(s) would not stand {}{}:\n", r.unstable_steps.size(),
          r.props.installed > 0 ? "with the props then standing" : "without temporary support",
          r.unstable_steps.size() > kListed ? fmt::format(", the first {}", kListed) : "");
      for (std::size_t i = 0; i < r.unstable_steps.size() && i < kListed; ++i) {
        const UnstableStep& u = r.unstable_steps[i];
        std::string names;
        for (std::size_t k = 0; k < u.unbalanced.size() && k < 8; ++k)
          names += (k ? ", " : "") + u.unbalanced[k];
        if (u.unbalanced.size() > 8) names += ", ...";
        out += fmt::format("  step {} t={:.4f} s after {}: imbalance {:.3g}, falling: {}\n", u.step,
                           u.t, u.part, u.objective, names);
      }
      if (r.unstable_steps.size() > kListed)
        out += fmt::format("  ... and {} more (all in the --json report)\n",
                           r.unstable_steps.size() - kListed);
    }
  }
  return out;
}

}  // namespace baustelle::verify
