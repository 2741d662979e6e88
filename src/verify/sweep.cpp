#include "verify/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "collision/aabb_tree.hpp"
#include "geometry/distance.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::verify {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

std::uint64_t partCode(int p) { return static_cast<std::uint64_t>(p) + 1; }
std::uint64_t bodyCode(int r, int b) {
  return 1000000ull + static_cast<std::uint64_t>(r) * 100000ull + static_cast<std::uint64_t>(b);
}
constexpr std::uint64_t kGroundCode = 2000000ull;
std::uint64_t propCode(int k) { return 3000000ull + static_cast<std::uint64_t>(k); }

std::uint64_t pairKey(std::uint64_t a, std::uint64_t b) {
  if (a > b) std::swap(a, b);
  return (a << 32) | b;
}

struct Moving {
  int robot = -1;  // the robot that moves it (the holder for a held part)
  int body = -1;   // robot body, or -1 for a held part
  int part = -1;   // held part, or -1
  const PlanGrasp* grasp = nullptr;
  int link = -1;  // the link it moves with (the tool frame for a held part)
  const Shape* shape = nullptr;
  double radius = 0;
  bool ground_ok = false;
  bool tool = false;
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
  int prop = -1;  // index in PlanContext::props
  int leaf = -1;
  std::uint64_t code = 0;
};

struct Pair {
  int a = -1;  // moving index
  int b = -1;  // moving index, or -1
  int s = -1;  // static index, or -1 (both -1: the ground)
  double tolerance = 0;
  double step = 0;  // bound on how much their distance can shrink from one state to the next
  int next = 0;     // the next state at which it can be closer than the tolerance (or window)
};

}  // namespace

struct CollisionSweep::Impl {
  const PlanContext& c;
  const SweepOptions& o;
  std::array<PlanRobot, kNumRobots> robots;  // the plan's, with the sweep's base poses
  std::array<Eigen::VectorXd, kNumRobots> q_offset;
  std::vector<std::vector<int>> partners;  // per part: sorted interface partners
  std::vector<char> on_ground;             // per part: has a ground interface
  std::array<RobotData, kNumRobots> data_a, data_b, data_s;
  std::vector<Static> statics;
  int first_prop = 0;           // statics[first_prop + k] is prop k
  std::vector<char> at_target;  // per part: at its target (placed) at the current interval
  std::vector<Moving> robot_moving, moving;
  AabbTree tree;
  std::vector<int> stack;
  std::vector<Pair> pairs;
  std::vector<char> involved;

  Impl(const PlanContext& plan, const SweepOptions& options, const SweepRobots& sweep)
      : c(plan),
        o(options),
        robots(plan.robots),
        data_a{RobotData(plan.robots[0].model), RobotData(plan.robots[1].model)},
        data_b{RobotData(plan.robots[0].model), RobotData(plan.robots[1].model)},
        data_s{RobotData(plan.robots[0].model), RobotData(plan.robots[1].model)} {
    for (int r = 0; r < kNumRobots; ++r) {
      robots[r].X_WB = sweep.X_WB[r];
      q_offset[r] = sweep.q_offset[r].size() == robots[r].model.nq
                        ? sweep.q_offset[r]
                        : Eigen::VectorXd::Zero(robots[r].model.nq);
    }
    const int n = c.numParts();
    partners.assign(n, {});
    on_ground.assign(n, 0);
    for (const Interface& f : c.design.interfaces) {
      if (f.b == Interface::kGround) {
        on_ground[f.a] = 1;
        continue;
      }
      partners[f.a].push_back(f.b);
      partners[f.b].push_back(f.a);
    }
    for (auto& p : partners) std::sort(p.begin(), p.end());
  }

  bool arePartners(int a, int b) const {
    if (b < 0) return on_ground[a] != 0;
    return std::binary_search(partners[a].begin(), partners[a].end(), b);
  }

  Eigen::VectorXd q(int r, int sample) const { return c.q[r][sample] + q_offset[r]; }

  void kinematics(int r, RobotData& d, const Eigen::VectorXd& q) const {
    d.X_WB = robots[r].X_WB;
    forwardKinematics(robots[r].model, d, q);
    computeCollisionPoses(robots[r].model, d);
  }

  bool isTool(int r, int b) const {
    const auto& tool = robots[r].tool_bodies;
    return std::find(tool.begin(), tool.end(), b) != tool.end();
  }

  // Contacts allowed by design: a robot with itself, a held part with its holder's tool.
  bool allowed(const Moving& a, int b_robot, int b_body, int b_part) const {
    if (a.part < 0 && b_part < 0) return a.robot == b_robot;
    if (a.part >= 0 && b_part < 0 && b_robot == a.robot) return isTool(a.robot, b_body);
    return false;
  }
  bool allowedMoving(const Moving& a, const Moving& b) const {
    if (b.part >= 0 && a.part < 0) return allowed(b, a.robot, a.body, -1);
    return allowed(a, b.robot, b.body, b.part);
  }

  // Robustness replays: the contacts the plan makes on purpose (SweepOptions).
  bool designContact(const Moving& a, bool b_tool, int b_part, bool b_ground,
                     const std::vector<char>& handled) const {
    if (!o.skip_design_contacts) return false;
    const auto heldContact = [&](bool other_tool, int other_part, bool ground) {
      return other_tool || ground ? true : other_part >= 0 && partnerContact(a, other_part);
    };
    if (a.part >= 0 && heldContact(b_tool, b_part, b_ground)) return true;
    if (b_part >= 0 && a.tool && handled[b_part]) return true;
    return false;
  }

  // A held part near its target against an interface partner at its own (SweepOptions::
  // contact_distance).
  bool partnerContact(const Moving& a, int b_part) const {
    if (a.part < 0 || !arePartners(a.part, b_part) || !at_target[b_part]) return false;
    const Vec3& target = c.design.parts[a.part].X_WP.translation();
    return std::min((a.X_a.translation() - target).norm(), (a.X_b.translation() - target).norm()) <=
           o.contact_distance;
  }

  // The penetration a pair may have: contact_tolerance for a held part and its partners near
  // its target, and for a ground part and the ground.
  double tolerance(const Moving& a, int b_part, bool b_ground) const {
    if ((b_part >= 0 && partnerContact(a, b_part)) ||
        (a.part >= 0 && b_ground && arePartners(a.part, -1)))
      return o.contact_tolerance;
    return o.penetration_tolerance;
  }

  // Upper bound of the displacement of any point of an object on `link` of robot r (bounding
  // sphere radius about its frame's origin at p_W) when q moves by dq, with data at one end.
  double displacementBound(int r, int link, const Vec3& p_W, double radius,
                           const Eigen::VectorXd& dq, const RobotData& d) const {
    const RobotModel& m = robots[r].model;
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

  void insert(int k) {
    if (statics[k].leaf >= 0) tree.remove(statics[k].leaf);
    statics[k].leaf = tree.insert(boundingBox(*statics[k].shape, statics[k].X), k);
  }
  void erase(int k) {
    if (statics[k].leaf >= 0) tree.remove(statics[k].leaf);
    statics[k].leaf = -1;
  }

  // Samples [from, to) of the intervals over which prop k stands: from its installation's
  // sample to its removal's (the interval starting there is after it), by time (1e-9 s).
  std::pair<int, int> propSpan(int k) const {
    const PlanProp& p = c.props[k];
    const auto at = [&](double t) {
      return static_cast<int>(std::lower_bound(c.t.begin(), c.t.end(), t - 1e-9) - c.t.begin());
    };
    return {at(p.t_installed), p.t_removed < 0 ? c.numSamples() : at(p.t_removed)};
  }

  // The static world: parts (the plan's state at sample first: in the stock until picked, at the
  // target from the placement on), the robots' fixed bodies (the crane's mast) and the props
  // standing over the interval from first.
  void buildStatics(int first) {
    const int n = c.numParts();
    tree = AabbTree();
    statics.assign(n, Static{});
    at_target.assign(n, 0);
    for (int p = 0; p < n; ++p) {
      statics[p].shape = &c.part_shape[p];
      statics[p].part = p;
      statics[p].code = partCode(p);
    }
    robot_moving.clear();
    for (int r = 0; r < kNumRobots; ++r) {
      const RobotModel& m = robots[r].model;
      kinematics(r, data_a[r], q(r, 0));
      for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
        if (!m.links[m.bodies[b].link].support.empty()) {
          Moving mv;
          mv.robot = r;
          mv.body = b;
          mv.link = m.bodies[b].link;
          mv.shape = &m.bodies[b].shape;
          mv.radius = shapeRadius(m.bodies[b].shape);
          mv.ground_ok = robots[r].ground_contact[b];
          mv.tool = isTool(r, b);
          mv.code = bodyCode(r, b);
          robot_moving.push_back(mv);
          continue;
        }
        Static s;
        s.shape = &m.bodies[b].shape;
        s.X = data_a[r].X_WS[b];
        s.robot = r;
        s.body = b;
        s.code = bodyCode(r, b);
        statics.push_back(s);
      }
    }
    for (int k = n; k < static_cast<int>(statics.size()); ++k) insert(k);
    first_prop = static_cast<int>(statics.size());
    for (int k = 0; k < static_cast<int>(c.props.size()); ++k) {
      Static s;
      s.shape = &c.props[k].shape;
      s.X = c.props[k].X_WS;
      s.prop = k;
      s.code = propCode(k);
      statics.push_back(s);
      const auto [from, to] = propSpan(k);
      if (from <= first && first < to) insert(first_prop + k);
    }
    std::vector<int> first_grasp(n, -1), placed_at(n, -1);
    for (const PlanGrasp& g : c.grasps)
      if (g.begin >= 0 && g.end > g.begin &&
          (first_grasp[g.part] < 0 || g.begin < first_grasp[g.part]))
        first_grasp[g.part] = g.begin;
    for (const PlanPlacement& pl : c.placements)
      if (pl.sample >= 0) placed_at[pl.part] = pl.sample;
    for (int p = 0; p < n; ++p) {
      if (placed_at[p] >= 0 && placed_at[p] < first) {
        statics[p].X = c.design.parts[p].X_WP;
        at_target[p] = 1;
        insert(p);
      } else if (c.has_stock[p] && (first_grasp[p] < 0 || first_grasp[p] > first)) {
        statics[p].X = c.X_WP_stock[p];
        insert(p);
      }
    }
  }

  SweepResult run(int first, int last, const std::function<void(const SweepPair&)>& visit) {
    SweepResult result;
    result.min_distance = kInf;
    const int ns = c.numSamples();
    last = std::min(last, ns - 1);
    if (first < 0 || first >= last) return result;
    buildStatics(first);

    // Events per sample: picks (leave the stock), placements (appear at the target), grasps.
    const int n = c.numParts();
    std::vector<std::vector<int>> picks(ns), places(ns), grasp_starts(ns);
    std::vector<int> first_grasp(n, -1);
    std::vector<const PlanGrasp*> active;
    std::vector<char> handled(n, 0);  // parts held or placed within [first, last]
    for (std::size_t k = 0; k < c.grasps.size(); ++k) {
      const PlanGrasp& g = c.grasps[k];
      if (g.begin < 0 || g.end < 0 || g.end <= g.begin) continue;
      if (g.begin < first && g.end > first) active.push_back(&g);
      if (g.begin >= first) grasp_starts[g.begin].push_back(static_cast<int>(k));
      if (g.end >= first && g.begin <= last) handled[g.part] = 1;
      if (first_grasp[g.part] < 0 || g.begin < first_grasp[g.part]) first_grasp[g.part] = g.begin;
    }
    for (int p = 0; p < n; ++p)
      if (first_grasp[p] >= first && first_grasp[p] > 0) picks[first_grasp[p]].push_back(p);
    for (const PlanPlacement& pl : c.placements)
      if (pl.sample >= first) places[pl.sample].push_back(pl.part);
    std::vector<std::vector<int>> props_in(ns), props_out(ns);  // props installed, removed
    for (int k = 0; k < static_cast<int>(c.props.size()); ++k) {
      const auto [from, to] = propSpan(k);
      if (to <= from) continue;  // stands over no interval
      if (from > first && from < ns) props_in[from].push_back(k);
      if (to > first && to < ns) props_out[to].push_back(k);
    }

    std::array<RobotData*, kNumRobots> da{}, db{};
    for (int r = 0; r < kNumRobots; ++r) {
      da[r] = &data_a[r];
      db[r] = &data_b[r];
      kinematics(r, *da[r], q(r, first));
    }
    long long state_base = 0;
    for (int i = first; i < last; ++i) {
      for (const int p : picks[i]) erase(p);
      for (const int k : props_out[i]) erase(first_prop + k);
      for (const int k : props_in[i]) insert(first_prop + k);
      for (const int p : places[i]) {
        statics[p].X = c.design.parts[p].X_WP;
        at_target[p] = 1;
        insert(p);
      }
      for (const int k : grasp_starts[i]) active.push_back(&c.grasps[k]);
      std::erase_if(active, [&](const PlanGrasp* g) { return g->end <= i; });

      for (int r = 0; r < kNumRobots; ++r) kinematics(r, *db[r], q(r, i + 1));
      std::array<Eigen::VectorXd, kNumRobots> dq;
      for (int r = 0; r < kNumRobots; ++r) dq[r] = c.q[r][i + 1] - c.q[r][i];

      moving = robot_moving;
      for (const PlanGrasp* g : active) {
        Moving mv;
        mv.robot = g->robot;
        mv.part = g->part;
        mv.grasp = g;
        mv.link = robots[g->robot].tool_frame;
        mv.shape = &c.part_shape[g->part];
        mv.radius = c.part_radius[g->part];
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
        mv.swept = grown(intersection(grown(boundingBox(*mv.shape, mv.X_a), mv.disp),
                                      grown(boundingBox(*mv.shape, mv.X_b), mv.disp)),
                         o.clearance_window);
      }
      broadphase(handled);
      if (!pairs.empty() && !sweepInterval(i, dq, da, db, state_base, visit, result)) {
        result.stopped_at = i;
        result.stopped_t = c.t[i];
        break;
      }
      std::swap(da, db);
    }
    return result;
  }

  // The candidate pairs of the interval from the moving objects' swept boxes.
  void broadphase(const std::vector<char>& handled) {
    pairs.clear();
    const int nm = static_cast<int>(moving.size());
    for (int a = 0; a < nm; ++a) {
      const Moving& mv = moving[a];
      if (!mv.ground_ok && mv.swept.lo.z() < -o.penetration_tolerance &&
          !designContact(mv, false, -1, true, handled))
        pairs.push_back({a, -1, -1, tolerance(mv, -1, true)});
      tree.query(mv.swept, 0.0, stack, [&](int k) {
        const Static& s = statics[k];
        if (allowed(mv, s.robot, s.body, s.part)) return;
        if (designContact(mv, s.robot >= 0 && isTool(s.robot, s.body), s.part, false, handled))
          return;
        pairs.push_back({a, -1, k, tolerance(mv, s.part, false)});
      });
      for (int b = a + 1; b < nm; ++b) {
        const Moving& other = moving[b];
        if (!mv.swept.overlaps(other.swept, 0.0) || allowedMoving(mv, other)) continue;
        if (designContact(mv, other.tool, other.part, false, handled) ||
            designContact(other, mv.tool, mv.part, false, handled))
          continue;
        pairs.push_back(
            {a, b, -1,
             std::max(tolerance(mv, other.part, false), tolerance(other, mv.part, false))});
      }
    }
  }

  // The states of interval i at the resolution of the objects involved; each pair is measured
  // at the states where it can be closer than its tolerance (or the clearance window). An
  // interval too large to check is recorded in result.unchecked; false when checking it would
  // exceed the run's state budget (nothing checked).
  bool sweepInterval(int i, const std::array<Eigen::VectorXd, kNumRobots>& dq,
                     const std::array<RobotData*, kNumRobots>& da,
                     const std::array<RobotData*, kNumRobots>& db, long long& state_base,
                     const std::function<void(const SweepPair&)>& visit, SweepResult& result) {
    const int nm = static_cast<int>(moving.size());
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
      const RobotModel& m = robots[r].model;
      for (int j = 0; j < m.nq; ++j)
        if (m.joints[m.q_joint[j]].type != JointType::kPrismatic)
          angle = std::max(angle, std::abs(dq[r][j]));
    }
    // In double: a motion of 1e300 m would overflow an int (and, in states, never finish).
    const double wanted =
        std::max({1.0, std::ceil(disp / o.max_step), std::ceil(angle / o.max_angle_step)});
    if (!(wanted <= kMaxStatesPerInterval)) {
      result.unchecked.push_back({i, c.t[i], c.t[i + 1], disp, angle});
      return true;
    }
    if (static_cast<double>(result.states_checked) + wanted > o.max_states) return false;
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
      const double t = c.t[i] + f * (c.t[i + 1] - c.t[i]);
      for (int r = 0; r < kNumRobots; ++r) {
        if (!robot_involved[r]) continue;
        if (s == 0) {
          data_s[r].X_WL = da[r]->X_WL;
          data_s[r].X_WS = da[r]->X_WS;
        } else if (s == steps) {
          data_s[r].X_WL = db[r]->X_WL;
          data_s[r].X_WS = db[r]->X_WS;
        } else {
          kinematics(r, data_s[r], q(r, i) + f * dq[r]);
        }
      }
      for (int a = 0; a < nm; ++a) {
        if (!involved[a]) continue;
        Moving& mv = moving[a];
        mv.X = mv.part >= 0 ? data_s[mv.robot].X_WL[mv.link] * mv.grasp->X_HP
                            : data_s[mv.robot].X_WS[mv.body];
      }
      ++result.states_checked;
      int next = steps + 1;
      for (Pair& pr : pairs) {
        if (pr.next > s) {
          next = std::min(next, pr.next);
          continue;
        }
        const double d = measure(pr, state_base + s, i, t, visit);
        ++result.distance_queries;
        result.min_distance = std::min(result.min_distance, d);
        // The window only widens the broadphase: a pair in it is measured at the interval's
        // first state and then as often as the collision check needs.
        const double room = d + pr.tolerance;
        if (room < 0 || !o.distance_skipping) {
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
    return true;
  }

  double measure(const Pair& pr, long long state, int i, double t,
                 const std::function<void(const SweepPair&)>& visit) const {
    const Moving& a = moving[pr.a];
    SweepPair out;
    out.state = state;
    out.interval = i;
    out.t = t;
    out.tolerance = pr.tolerance;
    out.a_robot = a.robot;
    out.a_body = a.body;
    out.a_part = a.part;
    out.a_tool = a.tool;
    std::uint64_t other;
    if (pr.b >= 0) {
      const Moving& b = moving[pr.b];
      out.distance = signedDistance(*a.shape, a.X, *b.shape, b.X).distance;
      out.b_robot = b.robot;
      out.b_body = b.body;
      out.b_part = b.part;
      out.b_tool = b.tool;
      other = b.code;
    } else if (pr.s >= 0) {
      const Static& s = statics[pr.s];
      out.distance = signedDistance(*a.shape, a.X, *s.shape, s.X).distance;
      out.b_robot = s.robot;
      out.b_body = s.body;
      out.b_part = s.part;
      out.b_prop = s.prop;
      out.b_static = true;
      other = s.code;
    } else {
      out.distance = lowestPoint(*a.shape, a.X);
      out.b_static = true;
      other = kGroundCode;
    }
    out.key = pairKey(a.code, other);
    if (visit) visit(out);
    return out.distance;
  }
};

SweepRobots planRobots(const PlanContext& plan) {
  SweepRobots r;
  for (int k = 0; k < kNumRobots; ++k) {
    r.X_WB[k] = plan.robots[k].X_WB;
    r.q_offset[k] = Eigen::VectorXd::Zero(plan.robots[k].model.nq);
  }
  return r;
}

CollisionSweep::CollisionSweep(const PlanContext& plan, const SweepOptions& options,
                               const SweepRobots& robots)
    : impl_(std::make_unique<Impl>(plan, options, robots)) {}

CollisionSweep::~CollisionSweep() = default;

SweepResult CollisionSweep::run(int first, int last,
                                const std::function<void(const SweepPair&)>& visit) {
  return impl_->run(first, last, visit);
}

bool CollisionSweep::partners(int a, int b) const { return impl_->arePartners(a, b); }

std::string CollisionSweep::names(const SweepPair& p) const {
  const auto one = [&](int robot, int body, int part) {
    if (p.b_prop >= 0 && robot < 0 && part < 0)
      return "prop " + impl_->c.plan.props[impl_->c.props[p.b_prop].record].id;
    if (part >= 0) return impl_->c.design.parts[part].id;
    if (robot >= 0)
      return fmt::format("{}/{}", robotName(robot), impl_->robots[robot].model.bodies[body].name);
    return std::string("ground");
  };
  return one(p.a_robot, p.a_body, p.a_part) + ", " + one(p.b_robot, p.b_body, p.b_part);
}

}  // namespace baustelle::verify
