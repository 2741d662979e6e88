#include "verify/verify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include <fmt/format.h>

#include "collision/aabb_tree.hpp"
#include "geometry/distance.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"
#include "stability/model.hpp"
#include "stability/report.hpp"

namespace baustelle::verify {

namespace {

/// States checked between two samples at most (a legitimate interval of the pavilion's plan needs
/// a few thousand at the finest resolution).
constexpr double kMaxStatesPerInterval = 1e6;
/// And in all: the pavilion's plan needs about 10^6 at the defaults; this bounds the time of a
/// verification (an hour at most) whatever the plan.
constexpr double kMaxStates = 1e9;

constexpr double kInf = std::numeric_limits<double>::infinity();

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

// The lowest z of a shape at X_WS (the ground penetrates it when below 0).
double lowestPoint(const Shape& shape, const Pose& X) {
  const double z = X.translation().z();
  const Mat3 R = X.rotation();
  if (const auto* s = std::get_if<Sphere>(&shape)) return z - s->radius;
  if (const auto* b = std::get_if<Box>(&shape))
    return z - 0.5 * (std::abs(R(2, 0)) * b->size.x() + std::abs(R(2, 1)) * b->size.y() +
                      std::abs(R(2, 2)) * b->size.z());
  if (const auto* c = std::get_if<Capsule>(&shape))
    return z - 0.5 * std::abs(R(2, 2)) * c->length - c->radius;
  if (const auto* c = std::get_if<Cylinder>(&shape))
    return z - 0.5 * std::abs(R(2, 2)) * c->length -
           c->radius * std::sqrt(std::max(0.0, 1 - R(2, 2) * R(2, 2)));
  const auto& poly = *std::get<Convex>(shape).polytope;
  double lo = kInf;
  for (const Vec3& v : poly.vertices) lo = std::min(lo, (X * v).z());
  return lo;
}

// Radius of a shape's bounding sphere about its frame's origin.
double shapeRadius(const Shape& shape) {
  const Aabb box = boundingBox(shape, Pose::Identity());
  return box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).norm();
}

Aabb grown(const Aabb& box, double d) {
  Aabb out = box;
  out.lo.array() -= d;
  out.hi.array() += d;
  return out;
}

Aabb intersection(const Aabb& a, const Aabb& b) {
  Aabb out;
  out.lo = a.lo.cwiseMax(b.lo);
  out.hi = a.hi.cwiseMin(b.hi);
  return out;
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
    for (int r = 0; r < kNumRobots; ++r) data_b_.emplace_back(c_.robots[r].model);
  }

  void run() {
    checkTimes();
    checkJoints();
    checkPartsAndGrasps();
    checkSupport();
    checkCollisions();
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

  // Placement order (by time, file order for ties).
  std::vector<int> placementOrder() const {
    std::vector<int> order(c_.placements.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return c_.placements[a].t < c_.placements[b].t; });
    return order;
  }

  void checkSupport() {
    std::vector<double> placed_at(c_.numParts(), kInf);
    for (const int k : placementOrder()) {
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
    std::vector<int> order;
    std::vector<double> times;
    std::vector<char> seen(c_.numParts(), 0);
    for (const int k : placementOrder()) {
      const int p = c_.placements[k].part;
      if (seen[p]) continue;
      seen[p] = 1;
      order.push_back(p);
      times.push_back(c_.placements[k].t);
    }
    report_.stability_checked = true;
    if (order.empty()) return;
    const StabilityModel model = makeStabilityModel(c_.design);
    EquilibriumOptions eq;
    eq.mu = o_.mu;
    eq.bolt_tension = o_.bolt_tension;
    eq.ground_bolt_tension = o_.ground_bolt_tension;
    const std::vector<EquilibriumResult> states = equilibriumSequence(model, order, eq, 2);
    for (std::size_t s = 0; s < states.size(); ++s) {
      const EquilibriumResult& e = states[s];
      if (e.stands) continue;
      UnstableStep u;
      u.step = static_cast<int>(s);
      u.t = times[s];
      u.part = id(order[s]);
      u.objective = e.objective;
      for (const PartImbalance& b : e.unbalanced) u.unbalanced.push_back(id(b.part));
      if (o_.require_stable) {
        std::string names;
        for (std::size_t k = 0; k < u.unbalanced.size() && k < 8; ++k)
          names += (k ? ", " : "") + u.unbalanced[k];
        if (u.unbalanced.size() > 8) names += ", ...";
        add(u.t, "unstable", u.part,
            fmt::format("after placing {} the structure does not stand without support "
                        "(imbalance {:.3g} of the weight; falling: {})",
                        u.part, u.objective, names));
      }
      report_.unstable_steps.push_back(std::move(u));
    }
  }

  // ---- collisions ---------------------------------------------------------------------------

  struct Moving {
    int robot = -1;  // the robot that moves it (the holder for a held part)
    int body = -1;   // robot body, or -1 for a held part
    int part = -1;   // held part, or -1
    const PlanGrasp* grasp = nullptr;
    int link = -1;  // the link it moves with (the tool frame for a held part)
    const Shape* shape = nullptr;
    double radius = 0;
    bool ground_ok = false;
    Pose X_a, X_b, X;  // at the interval's ends and at the current state
    double disp = 0;   // bound on any point's displacement over the interval
    Aabb swept;
    std::uint64_t code = 0;
  };
  struct Static {
    const Shape* shape = nullptr;
    Pose X = Pose::Identity();
    int robot = -1;  // owner robot of a fixed robot body, -1 for parts
    int part = -1;
    int body = -1;
    int leaf = -1;
    std::uint64_t code = 0;
  };
  static std::uint64_t partCode(int p) { return static_cast<std::uint64_t>(p) + 1; }
  static std::uint64_t bodyCode(int r, int b) {
    return 1000000ull + static_cast<std::uint64_t>(r) * 100000ull + static_cast<std::uint64_t>(b);
  }
  static constexpr std::uint64_t kGroundCode = 2000000ull;

  std::string movingName(const Moving& m) const {
    return m.part >= 0 ? id(m.part) : bodyName(m.robot, m.body);
  }
  std::string staticName(const Static& s) const {
    return s.part >= 0 ? id(s.part) : bodyName(s.robot, s.body);
  }

  // Contacts allowed by design: a robot with itself, a held part with its holder's tool.
  bool allowed(const Moving& a, int b_robot, int b_body, int b_part) const {
    if (a.part < 0 && b_part < 0) return a.robot == b_robot;
    if (a.part >= 0 && b_part < 0 && b_robot == a.robot) {
      const auto& tool = c_.robots[a.robot].tool_bodies;
      return std::find(tool.begin(), tool.end(), b_body) != tool.end();
    }
    return false;
  }
  bool allowedMoving(const Moving& a, const Moving& b) const {
    if (b.part >= 0 && a.part < 0) return allowed(b, a.robot, a.body, -1);
    return allowed(a, b.robot, b.body, b.part);
  }

  // Upper bound of the displacement of any point of an object on `link` of robot r (bounding
  // sphere radius about its frame's origin at p_W) when q moves by dq, with data at one end.
  double displacementBound(int r, int link, const Vec3& p_W, double radius,
                           const Eigen::VectorXd& dq, const RobotData& d) const {
    const RobotModel& m = c_.robots[r].model;
    double disp = 0;
    for (const int j : m.links[link].support) {
      const Joint& joint = m.joints[j];
      const double step = std::abs(dq[joint.q_index]);
      if (joint.type == JointType::kPrismatic) {
        disp += step;
      } else {
        disp += step * ((p_W - d.p_WJ[j]).norm() + radius);
      }
    }
    return disp;
  }

  void checkCollisions() {
    const int n = c_.numParts();
    const int ns = c_.numSamples();
    // Static world: parts (in the stock until picked, at the target from the placement on) and
    // the robots' fixed bodies (the crane's mast).
    std::vector<Static> statics(n);
    for (int p = 0; p < n; ++p) {
      statics[p].shape = &c_.part_shape[p];
      statics[p].part = p;
      statics[p].code = partCode(p);
    }
    for (int r = 0; r < kNumRobots; ++r) {
      const RobotModel& m = c_.robots[r].model;
      kinematics(c_.robots[r], data_[r], c_.q[r][0]);
      for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
        if (!m.links[m.bodies[b].link].support.empty()) continue;
        Static s;
        s.shape = &m.bodies[b].shape;
        s.X = data_[r].X_WS[b];
        s.robot = r;
        s.body = b;
        s.code = bodyCode(r, b);
        statics.push_back(s);
      }
    }
    AabbTree tree;
    auto insert = [&](int k) {
      if (statics[k].leaf >= 0) tree.remove(statics[k].leaf);
      statics[k].leaf = tree.insert(boundingBox(*statics[k].shape, statics[k].X), k);
    };
    auto erase = [&](int k) {
      if (statics[k].leaf >= 0) tree.remove(statics[k].leaf);
      statics[k].leaf = -1;
    };
    for (int k = n; k < static_cast<int>(statics.size()); ++k) insert(k);

    // Events per sample: picks (leave the stock), placements (appear at the target).
    std::vector<std::vector<int>> picks(ns), places(ns), grasp_starts(ns);
    std::vector<int> first_grasp(n, -1);
    for (std::size_t k = 0; k < c_.grasps.size(); ++k) {
      const PlanGrasp& g = c_.grasps[k];
      if (g.begin < 0 || g.end < 0 || g.end <= g.begin) continue;
      grasp_starts[g.begin].push_back(static_cast<int>(k));
      if (first_grasp[g.part] < 0 || g.begin < first_grasp[g.part]) first_grasp[g.part] = g.begin;
    }
    for (int p = 0; p < n; ++p)
      if (first_grasp[p] >= 0) picks[first_grasp[p]].push_back(p);
    for (const PlanPlacement& pl : c_.placements)
      if (pl.sample >= 0) places[pl.sample].push_back(pl.part);
    for (int p = 0; p < n; ++p) {
      if (!c_.has_stock[p] || first_grasp[p] == 0) continue;
      statics[p].X = c_.X_WP_stock[p];
      insert(p);
    }

    // Moving robot bodies (fixed ones are static).
    std::vector<Moving> robot_moving;
    for (int r = 0; r < kNumRobots; ++r) {
      const RobotModel& m = c_.robots[r].model;
      for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
        if (m.links[m.bodies[b].link].support.empty()) continue;
        Moving mv;
        mv.robot = r;
        mv.body = b;
        mv.link = m.bodies[b].link;
        mv.shape = &m.bodies[b].shape;
        mv.radius = shapeRadius(m.bodies[b].shape);
        mv.ground_ok = c_.robots[r].ground_contact[b];
        mv.code = bodyCode(r, b);
        robot_moving.push_back(mv);
      }
    }

    std::vector<const PlanGrasp*> active;
    std::vector<Moving> moving;
    std::vector<int> stack;
    struct Pair {
      int a = -1;       // moving index
      int b = -1;       // moving index, or -1
      int s = -1;       // static index, or -1 (both -1: the ground)
      double step = 0;  // bound on how much their distance can shrink from one state to the next
      int next = 0;     // the next state at which it can be closer than the tolerance
    };
    std::vector<Pair> pairs;
    std::vector<char> involved;
    std::array<RobotData*, kNumRobots> da{}, db{};
    for (int r = 0; r < kNumRobots; ++r) {
      da[r] = &data_[r];
      db[r] = &data_b_[r];
      kinematics(c_.robots[r], *da[r], c_.q[r][0]);
    }
    std::array<RobotData, kNumRobots> ds = {RobotData(c_.robots[0].model),
                                            RobotData(c_.robots[1].model)};
    report_.min_distance = kInf;
    long long state_base = 0;

    for (int i = 0; i + 1 < ns; ++i) {
      for (const int p : picks[i]) erase(p);
      for (const int p : places[i]) {
        statics[p].X = c_.design.parts[p].X_WP;
        insert(p);
      }
      for (const int k : grasp_starts[i]) active.push_back(&c_.grasps[k]);
      std::erase_if(active, [&](const PlanGrasp* g) { return g->end <= i; });

      for (int r = 0; r < kNumRobots; ++r) kinematics(c_.robots[r], *db[r], c_.q[r][i + 1]);
      std::array<Eigen::VectorXd, kNumRobots> dq;
      for (int r = 0; r < kNumRobots; ++r) dq[r] = c_.q[r][i + 1] - c_.q[r][i];

      moving = robot_moving;
      for (const PlanGrasp* g : active) {
        Moving mv;
        mv.robot = g->robot;
        mv.part = g->part;
        mv.grasp = g;
        mv.link = c_.robots[g->robot].tool_frame;
        mv.shape = &c_.part_shape[g->part];
        mv.radius = c_.part_radius[g->part];
        mv.code = partCode(g->part);
        moving.push_back(mv);
      }
      for (Moving& mv : moving) {
        const RobotData& a = *da[mv.robot];
        const RobotData& b = *db[mv.robot];
        if (mv.part >= 0) {
          mv.X_a = a.X_WL[mv.link] * mv.grasp->X_HP;
          mv.X_b = b.X_WL[mv.link] * mv.grasp->X_HP;
        } else {
          mv.X_a = a.X_WS[mv.body];
          mv.X_b = b.X_WS[mv.body];
        }
        mv.disp = std::max(
            displacementBound(mv.robot, mv.link, mv.X_a.translation(), mv.radius, dq[mv.robot], a),
            displacementBound(mv.robot, mv.link, mv.X_b.translation(), mv.radius, dq[mv.robot], b));
        mv.swept = intersection(grown(boundingBox(*mv.shape, mv.X_a), mv.disp),
                                grown(boundingBox(*mv.shape, mv.X_b), mv.disp));
      }
      // Broadphase over the interval's swept boxes.
      pairs.clear();
      const int nm = static_cast<int>(moving.size());
      for (int a = 0; a < nm; ++a) {
        const Moving& mv = moving[a];
        if (!mv.ground_ok && mv.swept.lo.z() < -o_.penetration_tolerance)
          pairs.push_back({a, -1, -1});
        tree.query(mv.swept, 0.0, stack, [&](int k) {
          const Static& s = statics[k];
          if (!allowed(mv, s.robot, s.body, s.part)) pairs.push_back({a, -1, k});
        });
        for (int b = a + 1; b < nm; ++b)
          if (mv.swept.overlaps(moving[b].swept, 0.0) && !allowedMoving(mv, moving[b]))
            pairs.push_back({a, b, -1});
      }
      if (pairs.empty()) {
        std::swap(da, db);
        continue;
      }
      // Resolution from the objects involved.
      involved.assign(nm, 0);
      for (const Pair& pr : pairs) {
        involved[pr.a] = 1;
        if (pr.b >= 0) involved[pr.b] = 1;
      }
      std::array<bool, kNumRobots> robot_involved{false, false};
      double disp = 0;
      for (int a = 0; a < nm; ++a)
        if (involved[a]) {
          disp = std::max(disp, moving[a].disp);
          robot_involved[moving[a].robot] = true;
        }
      double angle = 0;
      for (int r = 0; r < kNumRobots; ++r) {
        if (!robot_involved[r]) continue;
        const RobotModel& m = c_.robots[r].model;
        for (int j = 0; j < m.nq; ++j)
          if (m.joints[m.q_joint[j]].type != JointType::kPrismatic)
            angle = std::max(angle, std::abs(dq[r][j]));
      }
      // A motion too large to check in kMaxStatesPerInterval states (a point moving kilometres
      // between two samples, which no velocity limit allows) is a violation, not a hang.
      const double wanted =
          std::max({1.0, std::ceil(disp / o_.max_step), std::ceil(angle / o_.max_angle_step)});
      if (!(wanted <= kMaxStatesPerInterval)) {
        add(c_.t[i], "collision", "",
            fmt::format("not checked: between t = {} s and {} s a point moves {:.3g} m and a joint "
                        "turns {:.3g} rad, more than {:g} checked states can cover",
                        c_.t[i], c_.t[i + 1], disp, angle, kMaxStatesPerInterval));
        std::swap(da, db);
        continue;
      }
      if (static_cast<double>(report_.states_checked) + wanted > kMaxStates) {
        add(c_.t[i], "collision", "",
            fmt::format("not checked from t = {} s on: the plan needs more than {:g} checked "
                        "states (--max-step and --max-angle-step set the resolution)",
                        c_.t[i], kMaxStates));
        break;
      }
      const int steps = static_cast<int>(wanted);
      for (Pair& pr : pairs) {
        const double d_b = pr.b >= 0 ? moving[pr.b].disp : 0.0;
        pr.step = (moving[pr.a].disp + d_b) / steps;
        pr.next = 0;
      }
      // The states s = 0..steps; a pair whose distance at state s is d cannot come closer than
      // -tolerance before state s + (d + tolerance) / step, so it is skipped until then.
      for (int s = 0; s <= steps;) {
        const double f = static_cast<double>(s) / steps;
        const double t = c_.t[i] + f * (c_.t[i + 1] - c_.t[i]);
        for (int r = 0; r < kNumRobots; ++r) {
          if (!robot_involved[r]) continue;
          if (s == 0) {
            ds[r].X_WL = da[r]->X_WL;
            ds[r].X_WS = da[r]->X_WS;
          } else if (s == steps) {
            ds[r].X_WL = db[r]->X_WL;
            ds[r].X_WS = db[r]->X_WS;
          } else {
            kinematics(c_.robots[r], ds[r], c_.q[r][i] + f * dq[r]);
          }
        }
        for (int a = 0; a < nm; ++a) {
          if (!involved[a]) continue;
          Moving& mv = moving[a];
          mv.X = mv.part >= 0 ? ds[mv.robot].X_WL[mv.link] * mv.grasp->X_HP
                              : ds[mv.robot].X_WS[mv.body];
        }
        ++report_.states_checked;
        int next = steps + 1;
        for (Pair& pr : pairs) {
          if (pr.next > s) {
            next = std::min(next, pr.next);
            continue;
          }
          const Moving& a = moving[pr.a];
          double d;
          if (pr.b >= 0) {
            d = signedDistance(*a.shape, a.X, *moving[pr.b].shape, moving[pr.b].X).distance;
          } else if (pr.s >= 0) {
            d = signedDistance(*a.shape, a.X, *statics[pr.s].shape, statics[pr.s].X).distance;
          } else {
            d = lowestPoint(*a.shape, a.X);
          }
          ++report_.distance_queries;
          report_.min_distance = std::min(report_.min_distance, d);
          const double room = d + o_.penetration_tolerance;
          if (room < 0) {
            std::string other;
            std::uint64_t other_code;
            if (pr.b >= 0) {
              other = movingName(moving[pr.b]);
              other_code = moving[pr.b].code;
            } else if (pr.s >= 0) {
              other = staticName(statics[pr.s]);
              other_code = statics[pr.s].code;
            } else {
              other = "ground";
              other_code = kGroundCode;
            }
            const std::string names = movingName(a) + ", " + other;
            episodes_.hit(pairKey(a.code, other_code), state_base + s, t, -d, "collision", names,
                          names + " overlap", "mm", 1e3);
            pr.next = s + 1;
          } else if (!o_.distance_skipping) {
            pr.next = s + 1;
          } else if (pr.step > 0) {
            pr.next = s + static_cast<int>(std::max(1.0, std::min(std::floor(room / pr.step),
                                                                  static_cast<double>(steps) + 1)));
          } else {
            pr.next = steps + 1;  // neither moves
          }
          next = std::min(next, pr.next);
        }
        s = next;
      }
      state_base += steps + 1;
      std::swap(da, db);
    }
  }

  const PlanContext& c_;
  const VerifyOptions& o_;
  VerifyReport& report_;
  std::vector<RobotData> data_, data_b_;
  Episodes episodes_;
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
  for (const double v : {o.penetration_tolerance, o.limit_tolerance, o.velocity_tolerance, o.mu,
                         o.bolt_tension, o.ground_bolt_tension})
    if (!(v >= 0 && std::isfinite(v)))
      throw std::invalid_argument(fmt::format("verify option = {}: must be finite and >= 0", v));
}

}  // namespace

VerifyReport verifyPlan(const PlanContext& plan, const VerifyOptions& options) {
  requireValid(options);
  const auto start = std::chrono::steady_clock::now();
  VerifyReport report;
  report.samples = plan.numSamples();
  report.parts_total = plan.numParts();
  report.complete = plan.complete;
  Verifier verifier(plan, options, report);
  verifier.run();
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
          {"stability", {{"checked", r.stability_checked}, {"unstable_steps", unstable}}},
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
  if (r.num_violations > static_cast<int>(r.violations.size()))
    out += fmt::format("  ... and {} more\n",
                       r.num_violations - static_cast<int>(r.violations.size()));
  if (r.stability_checked) {
    if (r.unstable_steps.empty()) {
      out += "stability: every placement step stands without temporary support\n";
    } else {
      // The first steps (a whole shell can list hundreds; --json has them all).
      constexpr std::size_t kListed = 20;
      out += fmt::format(
          "stability: {} placement step(s) would not stand without temporary "
          "support{}:\n",
          r.unstable_steps.size(),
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
