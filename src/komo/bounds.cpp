#include "komo/bounds.hpp"

#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "core/stopwatch.hpp"
#include "komo/initialisation.hpp"

namespace baustelle::komo {

AugmentedLagrangianOptions defaultBoundSolverOptions() {
  // Tuned on the pavilion (bench/komo_bench.cpp): a high initial penalty keeps the feasible
  // initialisations feasible, short inner loops update the multipliers early; 73 Gauss-Newton
  // steps per P_full on average instead of 276 with the library defaults.
  AugmentedLagrangianOptions o;
  o.constraintTolerance = 1e-4;
  o.stepTolerance = 1e-5;
  o.outerStepTolerance = 1e-3;
  o.maxOuterIterations = 100;
  o.maxInnerIterations = 10;
  o.initialPenalty = 3000.0;
  return o;
}

IpoptOptions defaultBoundIpoptOptions() {
  IpoptOptions o;
  o.tolerance = 1e-6;
  o.constraintTolerance = 1e-4;
  o.maxIterations = 3000;
  return o;
}

namespace {

/// The bound that solves problems of a kind alone (P_RRT's problems are P_full's).
BoundKind boundOf(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::kPose:
      return BoundKind::kPose;
    case ProblemKind::kSequence:
      return BoundKind::kSeq;
    case ProblemKind::kFull:
      return BoundKind::kFull;
  }
  return BoundKind::kFull;
}

NlpResult runSolver(const BoundOptions& options, NlpProblem& problem, const Eigen::VectorXd& x,
                    double budget, AugmentedLagrangianSolver& al) {
  NlpStart start;
  start.x = x;
  if (options.solver_kind == SolverKind::kIpopt) {
    IpoptOptions o = options.ipopt;
    o.timeBudget = std::min(o.timeBudget, std::max(budget, 1e-3));
    IpoptSolver ipopt(o);
    return ipopt.solve(problem, start);
  }
  AugmentedLagrangianOptions o = options.solver;
  o.timeBudget = std::min(o.timeBudget, std::max(budget, 1e-3));
  al.setOptions(o);
  return al.solve(problem, start);
}

std::string worstViolations(KomoProblem& problem, const Eigen::VectorXd& x, double tolerance) {
  const std::vector<KomoProblem::Violation> v = problem.violations(x, tolerance);
  std::string out;
  for (std::size_t i = 0; i < v.size() && i < 3; ++i) {
    if (!out.empty()) out += "; ";
    out += fmt::format("{} = {:.4g}", v[i].name, v[i].value);
  }
  if (v.size() > 3) out += fmt::format("; and {} more", v.size() - 3);
  return out;
}

// One solve plus the re-check; fills the result's solution, numbers and (on failure) reason.
bool solveOnce(KomoProblem& problem, const Eigen::VectorXd& x, const BoundOptions& options,
               double budget, AugmentedLagrangianSolver& al, BoundVerdict& out) {
  out.last = runSolver(options, problem, x, budget, al);
  ++out.solves;
  out.cost = out.last.cost;
  out.violation = out.last.maxViolation;
  out.solution = extractSolution(problem, out.last.x);
  out.rechecked = false;
  if (!(out.last.maxViolation <= options.accept_violation)) {
    out.reason = fmt::format("NLP {} with violation {:.4g}: {}", toString(out.last.status),
                             out.last.maxViolation,
                             worstViolations(problem, out.last.x, options.accept_violation));
    return false;
  }
  if (options.recheck) {
    const Stopwatch clock;
    out.recheck = recheckSolution(problem.scene(), out.solution, recheckOptions(options));
    out.recheck_seconds += clock.seconds();
    out.rechecked = true;
    if (!out.recheck.ok) {
      out.reason = "re-check failed: " + out.recheck.summary();
      return false;
    }
  }
  out.reason.clear();
  return true;
}

BoundVerdict solveWithRestarts(ProblemKind kind, const Scene& scene, const Skeleton& skeleton,
                               const StartState& start, const BoundOptions& options,
                               std::mt19937_64& rng) {
  const Stopwatch clock;
  BoundVerdict out;
  out.kind = boundOf(kind);
  const double t_max = kind == ProblemKind::kPose ? options.t_max_pose : options.t_max_seq;
  KomoProblem problem(scene, skeleton, start, kind, options.komo);
  Eigen::VectorXd x =
      kind == ProblemKind::kPose ? initialisePose(problem) : initialiseSequence(problem);
  AugmentedLagrangianSolver al(options.solver);
  while (true) {
    out.feasible = solveOnce(problem, x, options, t_max - clock.seconds(), al, out);
    if (out.feasible) break;
    if (!options.restarts || clock.seconds() >= t_max || out.restarts >= options.max_restarts ||
        stopRequested(options.solver.stop))
      break;
    x = out.last.x;
    problem.recentreGrasps(x);
    randomiseMobileBase(problem, x, rng);
    ++out.restarts;
  }
  out.seconds = clock.seconds();
  if (!out.feasible)
    out.reason = fmt::format("{} infeasible after {} solve(s) ({} restart(s)); last: {}",
                             boundTitle(boundOf(kind)), out.solves, out.restarts, out.reason);
  return out;
}

}  // namespace

RecheckOptions recheckOptions(const BoundOptions& options) {
  RecheckOptions r = options.recheck_options;
  r.lift_margin = options.komo.lift_margin;
  r.handover_margin = options.komo.handover_margin;
  return r;
}

BoundVerdict solvePose(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                       const BoundOptions& options, std::mt19937_64& rng) {
  return solveWithRestarts(ProblemKind::kPose, scene, skeleton, start, options, rng);
}

BoundVerdict solveSequence(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                           const BoundOptions& options, std::mt19937_64& rng) {
  return solveWithRestarts(ProblemKind::kSequence, scene, skeleton, start, options, rng);
}

BoundVerdict solveFull(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                       const BoundOptions& options, std::mt19937_64& rng, const BoundVerdict* seq) {
  BoundVerdict own_seq;
  if (seq == nullptr) {
    own_seq = solveSequence(scene, skeleton, start, options, rng);
    seq = &own_seq;
  }
  BoundVerdict out;
  out.kind = BoundKind::kFull;
  if (!seq->feasible || seq->solution.kind != ProblemKind::kSequence) {
    out.reason = "P_full not attempted: " +
                 (seq->reason.empty() ? std::string("no P_seq solution") : seq->reason);
    return out;
  }
  const Stopwatch clock;
  KomoProblem problem(scene, skeleton, start, ProblemKind::kFull, options.komo);
  const Eigen::VectorXd x = initialiseFull(problem, seq->solution);
  AugmentedLagrangianSolver al(options.solver);
  out.feasible = solveOnce(problem, x, options, options.t_max_full, al, out);
  out.seconds = clock.seconds();
  if (!out.feasible) out.reason = fmt::format("P_full infeasible: {}", out.reason);
  return out;
}

BoundVerdict solveFullFrom(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                           const BoundOptions& options, const Solution& init) {
  BoundVerdict out;
  out.kind = BoundKind::kFull;
  const Stopwatch clock;
  KomoProblem problem(scene, skeleton, start, ProblemKind::kFull, options.komo);
  if (init.kind != ProblemKind::kFull || init.numSlices() != problem.numSlices() ||
      static_cast<int>(init.grasps.size()) != problem.numGrasps())
    throw std::invalid_argument("komo: solveFullFrom needs a P_full path of the skeleton");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(problem.dimension());
  for (int g = 0; g < problem.numGrasps(); ++g) {
    problem.setGraspNominal(g, init.grasps[g].X_HP.linear());
    problem.setGraspPose(x, g, init.grasps[g].X_HP);
  }
  for (int r = 0; r < kNumRobots; ++r) {
    if (init.q[r].empty()) continue;
    for (int t = 0; t < problem.numSlices(); ++t) problem.setConfiguration(x, t, r, init.q[r][t]);
  }
  AugmentedLagrangianSolver al(options.solver);
  out.feasible = solveOnce(problem, x, options, options.t_max_full, al, out);
  out.seconds = clock.seconds();
  if (!out.feasible) out.reason = fmt::format("P_full (from a path) infeasible: {}", out.reason);
  return out;
}

BoundBudget komoBudget(BoundKind kind, const BoundOptions& o) {
  switch (kind) {
    case BoundKind::kPose:
      return {.max_restarts = o.max_restarts, .t_max = o.t_max_pose};
    case BoundKind::kSeq:
      return {.max_restarts = o.max_restarts, .t_max = o.t_max_seq};
    case BoundKind::kFull:
      return {.t_max = o.t_max_full};
    case BoundKind::kStab:
    case BoundKind::kRrt:
      break;
  }
  throw std::invalid_argument(fmt::format("komo: {} is not a KOMO bound", boundTitle(kind)));
}

KomoBound::KomoBound(BoundKind kind, BoundOptions options)
    : kind_(kind), options_(std::move(options)) {
  komoBudget(kind_, options_);  // validates kind
}

BoundVerdict KomoBound::solve(const BoundQuery& q, const BoundBudget& budget,
                              std::mt19937_64& rng) {
  BoundOptions o = options_;
  o.solver.stop = budget.stop;
  switch (kind_) {
    case BoundKind::kPose:
      o.max_restarts = budget.max_restarts;
      o.t_max_pose = budget.t_max;
      return solvePose(*q.scene, *q.skeleton, *q.start, o, rng);
    case BoundKind::kSeq:
      o.max_restarts = budget.max_restarts;
      o.t_max_seq = budget.t_max;
      return solveSequence(*q.scene, *q.skeleton, *q.start, o, rng);
    default: {
      o.t_max_full = budget.t_max;
      const BoundVerdict* seq =
          q.previous != nullptr && q.previous->kind == BoundKind::kSeq ? q.previous : nullptr;
      return solveFull(*q.scene, *q.skeleton, *q.start, o, rng, seq);
    }
  }
}

}  // namespace baustelle::komo
