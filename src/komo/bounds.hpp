#pragma once
// The KOMO bounds of DESIGN.md 4: solver functions (skeleton + scene (world state) + start +
// options + RNG -> BoundVerdict, with the verdict, cost, constraint violation, time, restarts,
// solves, the solution and its independent re-check) and, over them, KomoBound, the hierarchy's
// komo::Bound for each of them (komo/bound.hpp).
//
//   P_pose  solvePose      per place action one slice: the mobile robot holds the part exactly at
//                          its target (fitPose, touch), collision-free against what is placed
//                          before it, within limits
//   P_seq   solveSequence  the K + 1 switch configurations jointly (slice 0 = the start), both
//                          robots, all grasps, the handover; cost = squared slice differences
//   P_full  solveFull      n_t slices per phase, accelerations as cost, zero velocity at the
//                          switches, collisions at every slice; initialised from P_seq
//
// Stochastic restarts (P_pose, P_seq): when a solve fails, re-solve from the previous final
// state with only the mobile robot's base x, y randomised (initialisation.hpp), until success or
// the bound's time budget t_max; `restarts` counts them. The RNG is passed in (seeded by the
// caller), so a run is reproducible.

#include <random>
#include <string>

#include "komo/bound.hpp"
#include "komo/problem.hpp"
#include "komo/recheck.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"
#include "komo/solution.hpp"
#include "optim/augmented_lagrangian.hpp"
#include "optim/ipopt_solver.hpp"

namespace baustelle::komo {

/// Which NLP solver a bound uses (Ipopt for cross-checks and benchmarks).
enum class SolverKind { kAugmentedLagrangian, kIpopt };

/// The bounds' augmented-Lagrangian defaults: constraint tolerance 1e-4 (0.1 mm, well inside the
/// re-check's 1 mm), initial penalty 3000, at most 100 outer and 10 inner iterations.
AugmentedLagrangianOptions defaultBoundSolverOptions();
/// The bounds' Ipopt defaults: L-BFGS, tolerance 1e-6, constraint tolerance 1e-4.
IpoptOptions defaultBoundIpoptOptions();

/// Options of the bounds, with documented defaults.
struct BoundOptions {
  KomoOptions komo;  ///< margins, weights, n_t, phase duration
  /// Augmented-Lagrangian settings (its timeBudget is capped by the bound's remaining budget).
  AugmentedLagrangianOptions solver = defaultBoundSolverOptions();
  SolverKind solver_kind = SolverKind::kAugmentedLagrangian;
  IpoptOptions ipopt = defaultBoundIpoptOptions();
  /// Time budgets t_max per bound in s: restarts stop when spent; the bound is then infeasible.
  double t_max_pose = 1.0;
  double t_max_seq = 2.0;
  double t_max_full = 5.0;
  bool restarts = true;  ///< stochastic restarts for P_pose and P_seq
  int max_restarts = 1000;
  /// A solve counts as feasible when its max constraint violation is at most this (m, rad),
  /// whatever the solver's status: the solvers aim at their own, tighter tolerance and may stall
  /// just above it; the re-check (1 mm, 0.1 degree) then has the last word.
  double accept_violation = 5e-4;
  /// Re-check every NLP solution independently; a failed re-check counts as a failed solve
  /// (so restarts continue) and the verdict is infeasible with the re-check's reason.
  bool recheck = true;
  /// Tolerances of the re-check (its lift and handover margins are taken from komo).
  RecheckOptions recheck_options;
};

/// P_pose (file comment).
BoundVerdict solvePose(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                       const BoundOptions& options, std::mt19937_64& rng);

/// P_seq (file comment).
BoundVerdict solveSequence(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                           const BoundOptions& options, std::mt19937_64& rng);

/// P_full (file comment), initialised from seq (a feasible P_seq result of the same skeleton);
/// without one it runs solveSequence first and fails with its reason when that fails.
BoundVerdict solveFull(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                       const BoundOptions& options, std::mt19937_64& rng,
                       const BoundVerdict* seq = nullptr);

/// P_full initialised from a given path instead of from P_seq (e.g. a sampling-based planner's,
/// motion/rrt.hpp): init must be a kFull solution of the same skeleton on the P_full time grid
/// (options.komo.slices_per_phase slices per phase); its grasps become the grasps' nominals and
/// initial values, its q every slice's initial value. Budget options.t_max_full, one solve, the
/// re-check as for solveFull. Throws std::invalid_argument when init does not fit the problem.
BoundVerdict solveFullFrom(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                           const BoundOptions& options, const Solution& init);

/// The parameters of a bound's options that its budget replaces, and what they are by default:
/// P_pose and P_seq: max_restarts and t_max_pose / t_max_seq; P_full: t_max_full.
BoundBudget komoBudget(BoundKind kind, const BoundOptions& options);

/// P_pose, P_seq or P_full as a komo::Bound (komo/bound.hpp). P_full starts from
/// query.previous when that is a P_seq verdict of the same skeleton, else it solves P_seq
/// itself (as solveFull does).
class KomoBound final : public Bound {
 public:
  /// kind: kPose, kSeq or kFull (std::invalid_argument otherwise).
  KomoBound(BoundKind kind, BoundOptions options);
  BoundKind kind() const override { return kind_; }
  BoundBudget defaultBudget() const override { return komoBudget(kind_, options_); }
  BoundVerdict solve(const BoundQuery& query, const BoundBudget& budget,
                     std::mt19937_64& rng) override;

 private:
  BoundKind kind_;
  BoundOptions options_;
};

/// The re-check's options of a bound's: its tolerances, with komo's lift and handover margins.
RecheckOptions recheckOptions(const BoundOptions& options);

}  // namespace baustelle::komo
