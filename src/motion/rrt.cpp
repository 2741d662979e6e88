#include "motion/rrt.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "core/stopwatch.hpp"
#include "motion/validity.hpp"

namespace baustelle::motion {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// One coordinate of a phase's planning space: entry qi of robot's q, a bounded joint (component
// comp of the real-vector subspace) or a continuous one (its own SO(2) subspace sub).
struct Dim {
  int robot = 0, qi = 0;
  bool continuous = false;
  int sub = 0, comp = 0;
  double lower = 0, upper = 0;
};

// Everything one phase is planned with: the validity check, the coordinates y of the moving
// robots (continuous joints unwrapped), the resolution-checked straight motions between them.
class PhaseContext {
 public:
  PhaseContext(const komo::Scene& scene, const komo::Solution& seq, int phase, const RrtOptions& o)
      : validity_(scene, seq, phase, o.tolerance), resolution_(o.resolution) {
    int nreal = 0;
    for (int r = 0; r < kNumRobots; ++r) {
      if (!validity_.moving(r)) continue;
      const RobotModel& m = scene.model(r);
      for (int i = 0; i < m.nq; ++i) {
        Dim d;
        d.robot = r;
        d.qi = i;
        d.continuous = !std::isfinite(m.q_lower[i]) || !std::isfinite(m.q_upper[i]);
        d.lower = m.q_lower[i];
        d.upper = m.q_upper[i];
        if (!d.continuous) d.comp = nreal++;
        dims_.push_back(d);
      }
    }
    auto space = std::make_shared<ob::CompoundStateSpace>();
    int sub = 0;
    if (nreal > 0) {
      auto real = std::make_shared<ob::RealVectorStateSpace>(nreal);
      ob::RealVectorBounds bounds(nreal);
      for (const Dim& d : dims_)
        if (!d.continuous) {
          bounds.setLow(d.comp, d.lower);
          bounds.setHigh(d.comp, d.upper);
        }
      real->setBounds(bounds);
      space->addSubspace(real, 1.0);
      real_sub_ = sub++;
    }
    // A continuous joint's angle weighs with the radius its tracked points turn on (at the
    // phase's start): distances in the space then approximate tool travel in m (the crane's
    // slew moves the hook tens of metres per radian).
    for (Dim& d : dims_)
      if (d.continuous) {
        const double weight = o.weigh_angles && !o.ompl_defaults
                                  ? std::max(0.1, validity_.trackedRadius(d.robot, d.qi))
                                  : 1.0;
        space->addSubspace(std::make_shared<ob::SO2StateSpace>(), weight);
        d.sub = sub++;
      }
    for (Dim& d : dims_)
      if (!d.continuous) d.sub = real_sub_;
    space->lock();
    space_ = space;
    for (int r = 0; r < kNumRobots; ++r) q_[r] = validity_.from(r);
    y1_.resize(dims());
    y2_.resize(dims());
  }

  int dims() const { return static_cast<int>(dims_.size()); }
  const std::vector<Dim>& coordinates() const { return dims_; }
  PhaseValidity& validity() { return validity_; }
  const ob::StateSpacePtr& space() const { return space_; }

  // y of the phase's ends (q of the moving robots, in dims order).
  Eigen::VectorXd endY(bool to) const {
    Eigen::VectorXd y(dims());
    for (int k = 0; k < dims(); ++k) {
      const Dim& d = dims_[k];
      y[k] = (to ? validity_.to(d.robot) : validity_.from(d.robot))[d.qi];
    }
    return y;
  }

  void toState(const Eigen::VectorXd& y, ob::State* s) const {
    auto* c = s->as<ob::CompoundState>();
    for (int k = 0; k < dims(); ++k) {
      const Dim& d = dims_[k];
      if (d.continuous)
        c->as<ob::SO2StateSpace::StateType>(d.sub)->value = wrapAngle(y[k]);
      else
        c->as<ob::RealVectorStateSpace::StateType>(d.sub)->values[d.comp] = y[k];
    }
  }
  // y of a state, continuous joints unwrapped to the nearest of ref (or wrapped without one).
  void toY(const ob::State* s, Eigen::VectorXd& y, const Eigen::VectorXd* ref = nullptr) const {
    const auto* c = s->as<ob::CompoundState>();
    for (int k = 0; k < dims(); ++k) {
      const Dim& d = dims_[k];
      if (d.continuous) {
        const double a = c->as<ob::SO2StateSpace::StateType>(d.sub)->value;
        y[k] = ref ? (*ref)[k] + wrapAngle(a - (*ref)[k]) : a;
      } else {
        y[k] = c->as<ob::RealVectorStateSpace::StateType>(d.sub)->values[d.comp];
      }
    }
  }

  void set(const Eigen::VectorXd& y) {
    for (int k = 0; k < dims(); ++k) q_[dims_[k].robot][dims_[k].qi] = y[k];
    validity_.setConfiguration(q_);
  }
  bool validY(const Eigen::VectorXd& y) {
    set(y);
    return validity_.valid();
  }
  bool validState(const ob::State* s) {
    toY(s, y1_);
    return validY(y1_);
  }
  // Tracked points' largest displacement between y_a and y_b (chord), m.
  double travel(const Eigen::VectorXd& y_a, const Eigen::VectorXd& y_b) {
    set(y_a);
    validity_.trackedPoints(points_a_);
    set(y_b);
    validity_.trackedPoints(points_b_);
    return maxDisplacement(points_a_, points_b_);
  }

  // The straight motion y_a -> y_b (linear in y) is valid at the resolution; y_a is taken as
  // valid, y_b is checked.
  bool checkMotionY(const Eigen::VectorXd& y_a, const Eigen::VectorXd& y_b) {
    set(y_a);
    validity_.trackedPoints(points_a_);
    set(y_b);
    if (!validity_.valid()) return false;
    validity_.trackedPoints(points_b_);
    return bisect(y_a, points_a_, y_b, points_b_, 0);
  }
  bool checkMotionStates(const ob::State* s1, const ob::State* s2) {
    toY(s1, y1_);
    toY(s2, y2_, &y1_);
    return checkMotionY(y1_, y2_);
  }

 private:
  static constexpr int kMaxDepth = 30;

  static double maxDisplacement(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
    return m;
  }

  // Breadth-first bisection (coarse to fine, like OMPL's discrete validator: a collision is
  // met early): an interval is split while its ends' tracked points are more than the
  // resolution apart. Nodes are pooled across calls.
  bool bisect(const Eigen::VectorXd& y_a, const std::vector<Vec3>& p_a, const Eigen::VectorXd& y_b,
              const std::vector<Vec3>& p_b, int) {
    used_ = 0;
    const int a = node(y_a, p_a), b = node(y_b, p_b);
    queue_.clear();
    queue_.push_back({a, b, 0});
    for (std::size_t head = 0; head < queue_.size(); ++head) {
      const Interval iv = queue_[head];
      if (maxDisplacement(nodes_[iv.a].p, nodes_[iv.b].p) <= resolution_) continue;
      if (iv.depth >= kMaxDepth) return false;
      const int m = used_++;
      if (m >= static_cast<int>(nodes_.size())) nodes_.push_back({});
      nodes_[m].y = 0.5 * (nodes_[iv.a].y + nodes_[iv.b].y);
      set(nodes_[m].y);
      if (!validity_.valid()) return false;
      validity_.trackedPoints(nodes_[m].p);
      queue_.push_back({iv.a, m, iv.depth + 1});
      queue_.push_back({m, iv.b, iv.depth + 1});
    }
    return true;
  }
  int node(const Eigen::VectorXd& y, const std::vector<Vec3>& p) {
    const int m = used_++;
    if (m >= static_cast<int>(nodes_.size())) nodes_.push_back({});
    nodes_[m].y = y;
    nodes_[m].p = p;
    return m;
  }
  struct Node {
    Eigen::VectorXd y;
    std::vector<Vec3> p;
  };
  struct Interval {
    int a = 0, b = 0, depth = 0;
  };
  std::vector<Node> nodes_;
  std::vector<Interval> queue_;
  int used_ = 0;

  PhaseValidity validity_;
  double resolution_;
  std::vector<Dim> dims_;
  int real_sub_ = -1;
  ob::StateSpacePtr space_;
  std::array<Eigen::VectorXd, kNumRobots> q_;
  std::vector<Vec3> points_a_, points_b_;
  Eigen::VectorXd y1_, y2_;
};

class ResolutionMotionValidator final : public ob::MotionValidator {
 public:
  ResolutionMotionValidator(const ob::SpaceInformationPtr& si, PhaseContext* context)
      : ob::MotionValidator(si), context_(context) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok = context_->checkMotionStates(s1, s2);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const bool ok = checkMotion(s1, s2);
    if (!ok) {
      if (last_valid.first) si_->copyState(last_valid.first, s1);
      last_valid.second = 0.0;
    }
    return ok;
  }

 private:
  PhaseContext* context_;
};

// Uniform samples from our own engine (OMPL's global RNG cannot be re-seeded per call).
class SeededSampler final : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, const std::vector<Dim>* dims, std::uint64_t seed)
      : ob::StateSampler(space), dims_(dims), engine_(seed) {}
  void sampleUniform(ob::State* s) override {
    auto* c = s->as<ob::CompoundState>();
    for (const Dim& d : *dims_) {
      if (d.continuous)
        c->as<ob::SO2StateSpace::StateType>(d.sub)->value = uniform(-M_PI, M_PI);
      else
        c->as<ob::RealVectorStateSpace::StateType>(d.sub)->values[d.comp] =
            uniform(d.lower, d.upper);
    }
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double distance) override {
    perturb(s, near, [&] { return uniform(-distance, distance); });
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double stddev) override {
    std::normal_distribution<double> n(0.0, stddev);
    perturb(s, mean, [&] { return n(engine_); });
  }

 private:
  double uniform(double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(engine_);
  }
  template <class F>
  void perturb(ob::State* s, const ob::State* centre, F&& delta) {
    space_->copyState(s, centre);
    auto* c = s->as<ob::CompoundState>();
    for (const Dim& d : *dims_) {
      if (d.continuous)
        c->as<ob::SO2StateSpace::StateType>(d.sub)->value += delta();
      else
        c->as<ob::RealVectorStateSpace::StateType>(d.sub)->values[d.comp] += delta();
    }
    space_->enforceBounds(s);
  }
  const std::vector<Dim>* dims_;
  std::mt19937_64 engine_;
};

struct PhasePlan {
  bool found = false;
  std::vector<Eigen::VectorXd> path;  // y, continuous joints unwrapped from the phase's start
  int tree_size = 0, iterations = 0;
  double seconds = 0;
};

PhasePlan planPhase(PhaseContext& ctx, const RrtOptions& o, std::mt19937_64& rng) {
  PhasePlan plan;
  const Stopwatch clock;
  auto si = std::make_shared<ob::SpaceInformation>(ctx.space());
  si->setStateValidityChecker([&ctx](const ob::State* s) { return ctx.validState(s); });
  std::mt19937_64 seeds(rng());
  if (!o.ompl_defaults) {
    si->setMotionValidator(std::make_shared<ResolutionMotionValidator>(si, &ctx));
    const std::vector<Dim>* dims = &ctx.coordinates();
    ctx.space()->setStateSamplerAllocator([dims, &seeds](const ob::StateSpace* space) {
      return std::make_shared<SeededSampler>(space, dims, seeds());
    });
  }
  si->setup();
  const Eigen::VectorXd y_from = ctx.endY(false), y_to = ctx.endY(true);
  ob::ScopedState<> s_from(si), s_to(si);
  ctx.toState(y_from, s_from.get());
  ctx.toState(y_to, s_to.get());
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s_from, s_to);
  auto planner = std::make_shared<og::RRTConnect>(si);
  if (o.range > 0 && !o.ompl_defaults) planner->setRange(o.range);
  planner->setProblemDefinition(pdef);
  // (setNearestNeighbors sets the planner up; otherwise solve() does.)
  if (!o.ompl_defaults) planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();
  int iterations = 0;
  const bool defaults = o.ompl_defaults;
  const ob::PlannerTerminationCondition ptc([&] {
    if (!defaults && iterations >= o.max_iterations) return true;
    ++iterations;
    return clock.seconds() > o.t_max || stopRequested(o.stop);
  });
  const ob::PlannerStatus status = planner->solve(ptc);
  plan.iterations = iterations;
  ob::PlannerData data(si);
  planner->getPlannerData(data);
  plan.tree_size = static_cast<int>(data.numVertices());
  plan.found = status == ob::PlannerStatus::EXACT_SOLUTION && pdef->hasExactSolution();
  if (plan.found) {
    const auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
    Eigen::VectorXd y = y_from;
    plan.path.push_back(y_from);
    for (std::size_t i = 1; i < path->getStateCount(); ++i) {
      Eigen::VectorXd next(ctx.dims());
      ctx.toY(path->getState(i), next, &y);
      plan.path.push_back(next);
      y = next;
    }
  }
  if (!o.ompl_defaults) ctx.space()->clearStateSamplerAllocator();
  plan.seconds = clock.seconds();
  return plan;
}

double pathTravel(PhaseContext& ctx, const std::vector<Eigen::VectorXd>& path) {
  double sum = 0;
  for (std::size_t i = 1; i < path.size(); ++i) sum += ctx.travel(path[i - 1], path[i]);
  return sum;
}

void shortcut(PhaseContext& ctx, std::vector<Eigen::VectorXd>& path, int attempts,
              std::mt19937_64& rng) {
  // Pairs that failed since the path last changed are not tried again.
  std::vector<std::pair<int, int>> failed;
  for (int a = 0; a < attempts && path.size() > 2; ++a) {
    const int n = static_cast<int>(path.size());
    const int i = std::uniform_int_distribution<int>(0, n - 3)(rng);
    const int j = std::uniform_int_distribution<int>(i + 2, n - 1)(rng);
    if (std::find(failed.begin(), failed.end(), std::make_pair(i, j)) != failed.end()) continue;
    if (ctx.checkMotionY(path[i], path[j])) {
      path.erase(path.begin() + i + 1, path.begin() + j);
      failed.clear();
    } else {
      failed.emplace_back(i, j);
    }
  }
}

// n points on the path (the first its start, the last its end); false when the path has more
// than n - 1 segments and the evenly re-sampled one is not valid.
bool resample(PhaseContext& ctx, const std::vector<Eigen::VectorXd>& path, int n,
              std::vector<Eigen::VectorXd>& out) {
  out.clear();
  const int m = static_cast<int>(path.size()) - 1;
  if (m <= 0) {
    out.assign(n, path.front());
    return true;
  }
  std::vector<double> w(m);
  double total = 0;
  for (int s = 0; s < m; ++s) total += (w[s] = std::max(ctx.travel(path[s], path[s + 1]), 1e-9));
  if (m <= n - 1) {
    // Every vertex kept: each segment gets one interval plus a share of the rest by travel.
    std::vector<int> count(m, 1);
    const int spare = n - 1 - m;
    std::vector<std::pair<double, int>> remainder;
    int given = 0;
    for (int s = 0; s < m; ++s) {
      const double share = spare * w[s] / total;
      count[s] += static_cast<int>(std::floor(share));
      given += static_cast<int>(std::floor(share));
      remainder.push_back({share - std::floor(share), s});
    }
    std::sort(remainder.begin(), remainder.end(), [](const auto& a, const auto& b) {
      return a.first > b.first || (a.first == b.first && a.second < b.second);
    });
    for (int k = 0; k < spare - given; ++k) ++count[remainder[k].second];
    for (int s = 0; s < m; ++s)
      for (int k = 0; k < count[s]; ++k)
        out.push_back(path[s] + (static_cast<double>(k) / count[s]) * (path[s + 1] - path[s]));
    out.push_back(path.back());
    return true;
  }
  // Evenly by travel, then every new segment checked.
  int s = 0;
  double acc = 0;
  for (int k = 0; k < n - 1; ++k) {
    const double target = total * k / (n - 1);
    while (s < m - 1 && acc + w[s] < target) acc += w[s++];
    const double u = std::clamp((target - acc) / w[s], 0.0, 1.0);
    out.push_back(path[s] + u * (path[s + 1] - path[s]));
  }
  out.push_back(path.back());
  for (int k = 0; k + 1 < n; ++k)
    if (!ctx.checkMotionY(out[k], out[k + 1])) return false;
  return true;
}

/// solveRrt's work; its result's details are filled by solveRrt.
komo::BoundVerdict planAndSmooth(const komo::Scene& scene, const komo::Skeleton& skeleton,
                                 const komo::StartState& start, const komo::BoundOptions& options,
                                 const RrtOptions& rrt, std::mt19937_64& rng,
                                 const komo::BoundVerdict& seq, RrtStats& stats) {
  const Stopwatch clock;
  komo::BoundVerdict bound;
  bound.kind = BoundKind::kRrt;
  const komo::Solution& s = seq.solution;
  const int K = static_cast<int>(skeleton.size());
  if (!seq.feasible || s.kind != komo::ProblemKind::kSequence || s.skeleton != skeleton ||
      s.numSlices() != K + 1) {
    bound.reason = "P_RRT not attempted: " +
                   (seq.reason.empty() ? std::string("no P_seq solution") : seq.reason);
    return bound;
  }
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  stats.used = true;
  const int n = std::max(2, options.komo.slices_per_phase);

  komo::Solution path;
  path.kind = komo::ProblemKind::kFull;
  path.skeleton = skeleton;
  path.slices_per_phase = n;
  path.phase_duration = options.komo.phase_duration;
  path.joint_names = s.joint_names;
  for (int t = 0; t <= K * n; ++t) path.times.push_back(t * options.komo.phase_duration / n);
  for (int k = 0; k < K; ++k) path.action_slices.push_back((k + 1) * n);
  path.grasps = s.grasps;
  for (komo::Solution::Grasp& g : path.grasps) {
    g.begin *= n;
    g.end *= n;
  }
  for (int r = 0; r < kNumRobots; ++r) path.q[r].assign(K * n + 1, s.q[r][0]);

  std::array<Eigen::VectorXd, kNumRobots> offset;  // continuous joints' accumulated turns
  for (int r = 0; r < kNumRobots; ++r) offset[r] = Eigen::VectorXd::Zero(s.q[r][0].size());
  for (int k = 0; k < K; ++k) {
    if (stopRequested(rrt.stop)) {  // the caller has no use for the verdict any more
      bound.reason = "P_RRT stopped by the caller";
      stats.seconds = clock.seconds();
      bound.seconds = stats.seconds;
      return bound;
    }
    PhaseContext ctx(scene, s, k, rrt);
    std::vector<Eigen::VectorXd> slices;
    if (ctx.dims() == 0) {
      slices.assign(n, Eigen::VectorXd());
    } else {
      PhasePlan plan = planPhase(ctx, rrt, rng);
      stats.phases += 1;
      stats.tree_sizes.push_back(plan.tree_size);
      stats.iterations.push_back(plan.iterations);
      stats.phase_seconds.push_back(plan.seconds);
      stats.robots.push_back((ctx.validity().moving(kCrane) ? 1 : 0) |
                             (ctx.validity().moving(kMobile) ? 2 : 0));
      stats.rrt_seconds += plan.seconds;
      if (!plan.found) {
        stats.failed_phase = k;
        stats.validity_checks += ctx.validity().checks();
        bound.reason = fmt::format(
            "P_RRT: no path found for phase {} ({} {}) within the budget ({} iterations, {} "
            "states in the trees)",
            k + 1, komo::actionName(skeleton[k].kind), scene.design->parts[skeleton[k].part].id,
            plan.iterations, plan.tree_size);
        stats.seconds = clock.seconds();
        bound.seconds = stats.seconds;
        return bound;
      }
      stats.path_length_before += pathTravel(ctx, plan.path);
      shortcut(ctx, plan.path, rrt.shortcut_attempts, rng);
      stats.path_length_shortcut += pathTravel(ctx, plan.path);
      if (!resample(ctx, plan.path, n, slices)) {
        stats.failed_phase = k;
        bound.reason = fmt::format(
            "P_RRT: the path of phase {} keeps {} segments after shortcutting and does not fit "
            "{} slices collision-free",
            k + 1, plan.path.size() - 1, n);
        stats.seconds = clock.seconds();
        bound.seconds = stats.seconds;
        return bound;
      }
      stats.validity_checks += ctx.validity().checks();
    }
    // Slices k n .. (k + 1) n: the re-sampled path, the last one repeated at the switch.
    std::array<Eigen::VectorXd, kNumRobots> q_end;
    for (int r = 0; r < kNumRobots; ++r) q_end[r] = s.q[r][k + 1] + offset[r];
    for (int i = 0; i < n; ++i) {
      std::array<Eigen::VectorXd, kNumRobots> q{s.q[0][k] + offset[0], s.q[1][k] + offset[1]};
      for (int c = 0; c < ctx.dims(); ++c) {
        const Dim& d = ctx.coordinates()[c];
        q[d.robot][d.qi] = slices[i][c] + offset[d.robot][d.qi];
      }
      for (int r = 0; r < kNumRobots; ++r) path.q[r][k * n + i] = q[r];
      if (i == n - 1)
        for (int r = 0; r < kNumRobots; ++r) q_end[r] = q[r];
    }
    for (int r = 0; r < kNumRobots; ++r) {
      path.q[r][(k + 1) * n] = q_end[r];
      offset[r] = q_end[r] - s.q[r][k + 1];  // multiples of a turn on continuous joints, else 0
    }
  }

  const komo::RecheckOptions check = komo::recheckOptions(options);
  {
    const Stopwatch c;
    bound.recheck = komo::recheckSolution(scene, path, check);
    bound.recheck_seconds += c.seconds();
    bound.rechecked = true;
  }
  bound.solution = path;
  bound.feasible = bound.recheck.ok;
  if (!bound.feasible) bound.reason = "P_RRT path failed the re-check: " + bound.recheck.summary();

  // Smoothing runs even when the path fails the re-check: the path is collision-free at its
  // checked states, and what the finer re-check finds between them (a millimetre at a tight
  // placement) is what P_full's margins push away; the verdict is then the smoothed path's.
  if (rrt.smooth && !stopRequested(rrt.stop)) {
    komo::BoundOptions smoothing = options;
    smoothing.komo.collision_substeps =
        std::max(options.komo.collision_substeps, rrt.smoothing_substeps);
    komo::BoundVerdict smooth = komo::solveFullFrom(scene, skeleton, start, smoothing, path);
    bound.solves += smooth.solves;
    bound.recheck_seconds += smooth.recheck_seconds;
    if (smooth.feasible) {
      const double recheck_seconds = bound.recheck_seconds;
      const int solves = bound.solves;
      bound = smooth;
      bound.kind = BoundKind::kRrt;
      bound.recheck_seconds = recheck_seconds;
      bound.solves = solves;
      stats.smoothed = true;
    } else {
      stats.smoothing_reason = smooth.reason;
      if (!bound.feasible) bound.reason += "; smoothing: " + smooth.reason;
    }
  }
  // Travel of the result, phase by phase, with the phase's tracked points.
  for (int k = 0; k < K; ++k) {
    PhaseContext ctx(scene, s, k, rrt);
    if (ctx.dims() == 0) continue;
    std::vector<Eigen::VectorXd> ys;
    for (int t = k * n; t <= (k + 1) * n; ++t) {
      Eigen::VectorXd y(ctx.dims());
      for (int c = 0; c < ctx.dims(); ++c) {
        const Dim& d = ctx.coordinates()[c];
        y[c] = bound.solution.q[d.robot][t][d.qi];
      }
      ys.push_back(y);
    }
    stats.path_length_after += pathTravel(ctx, ys);
  }
  stats.seconds = clock.seconds();
  bound.seconds = stats.seconds;
  return bound;
}

}  // namespace

komo::BoundVerdict solveRrt(const komo::Scene& scene, const komo::Skeleton& skeleton,
                            const komo::StartState& start, const komo::BoundOptions& options,
                            const RrtOptions& rrt, std::mt19937_64& rng,
                            const komo::BoundVerdict& seq, RrtStats* stats_out) {
  RrtStats stats;
  komo::BoundVerdict verdict = planAndSmooth(scene, skeleton, start, options, rrt, rng, seq, stats);
  verdict.details = toJson(stats);
  if (stats_out != nullptr) *stats_out = std::move(stats);
  return verdict;
}

komo::BoundVerdict RrtBound::solve(const komo::BoundQuery& q, const komo::BoundBudget& budget,
                                   std::mt19937_64& rng) {
  RrtOptions rrt = rrt_;
  rrt.max_iterations = budget.max_iterations;
  rrt.t_max = budget.t_max;
  rrt.stop = budget.stop;
  static const komo::BoundVerdict kNoSequence = [] {
    komo::BoundVerdict v;
    v.kind = BoundKind::kSeq;
    return v;
  }();
  const komo::BoundVerdict& seq =
      q.previous != nullptr && q.previous->kind == BoundKind::kSeq ? *q.previous : kNoSequence;
  komo::BoundOptions options = options_;
  options.solver.stop = budget.stop;  // the smoothing P_full
  return solveRrt(*q.scene, *q.skeleton, *q.start, options, rrt, rng, seq);
}

nlohmann::json toJson(const RrtStats& s) {
  std::vector<std::string> robots;
  for (const int r : s.robots) robots.push_back(r == 3 ? "both" : r == 1 ? "crane" : "mobile");
  return {{"used", s.used},
          {"seconds", s.seconds},
          {"rrt_seconds", s.rrt_seconds},
          {"phases", s.phases},
          {"tree_sizes", s.tree_sizes},
          {"iterations", s.iterations},
          {"robots", robots},
          {"phase_seconds", s.phase_seconds},
          {"path_length_before", s.path_length_before},
          {"path_length_shortcut", s.path_length_shortcut},
          {"path_length_after", s.path_length_after},
          {"smoothed", s.smoothed},
          {"smoothing_reason", s.smoothing_reason},
          {"validity_checks", s.validity_checks},
          {"failed_phase", s.failed_phase}};
}

}  // namespace baustelle::motion
