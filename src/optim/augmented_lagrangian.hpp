#pragma once
// Augmented Lagrangian solver for least-squares NLPs (nlp.hpp) with a damped Gauss-Newton
// (Levenberg-Marquardt) inner loop on a fixed-pattern sparse LDL^T.
//
// References:
//   M. Toussaint, "A Novel Augmented Lagrangian Approach for Inequalities and Convergent
//   Any-Time Non-Central Updates", arXiv:1412.4329, 2014.
//   M. Toussaint, "Newton methods for k-order Markov Constrained Motion Problems" (KOMO),
//   arXiv:1407.0414, 2014.
//
// Algorithm. With penalty mu and multipliers kappa (equalities), lambda >= 0 (inequalities),
// the inner loop minimises the augmented Lagrangian, written as a sum of squares
//
//   Phi(x) = sum_i r_i^2 + mu sum_j (h_j + kappa_j / (2 mu))^2
//                        + mu sum_k max(0, g_k + lambda_k / (2 mu))^2        (constants dropped)
//
// i.e. the smooth (Powell-Hestenes-Rockafellar) inequality penalty: an inequality row enters the
// Gauss-Newton system exactly when g_k + lambda_k / (2 mu) > 0. (Toussaint's switching penalty
// [g > 0 or lambda > 0](lambda g + mu g^2) stalled on our path problems; see DEPENDENCIES.md.)
// Stacking the rows as rho(x) with weights w (1, mu, mu or 0) and Jacobian J = [Jr; Jh; Jg],
// one inner step solves the normal equations
//
//   (J^T W J + delta I) dx = -J^T W rho
//
// (the Gauss-Newton Hessian of residuals and penalty terms plus Levenberg-Marquardt damping
// delta) with a sparse LDL^T whose pattern (every declared Jacobian entry, inequality rows
// included even when inactive, so it never changes) and fill-reducing ordering are analysed
// once per problem structure. The trial x+ = x + dx is accepted when the actual decrease of Phi
// is at least 1e-4 of the decrease the Gauss-Newton model predicts; delta follows Nielsen's
// schedule (shrink by max(1/3, 1 - (2 rho - 1)^3) on success, grow by 2, 4, 8, ... on failure).
// Box bounds are kept exactly at every iterate: when the unconstrained step leaves the box, the
// step minimises the damped model over the box in the manner of Moré and Toraldo (SIAM J.
// Optim. 1(1), 1991; as in TRON): a Cauchy step along the projected steepest-descent path, then
// up to 4 rounds of "hold the variables on a bound whose model gradient points outwards (their
// rows and columns replaced by the identity: pattern unchanged), minimise over the rest,
// projected search". Clipping the plain Newton step instead zig-zags along active bounds.
//
// After each inner loop (converged, or any-time: after maxInnerIterations steps) the multipliers
// take the first-order update kappa += 2 mu h, lambda = max(0, lambda + 2 mu g) (these are the
// KKT multipliers of the inner solution), and mu grows by penaltyGrowth when the violation fell
// by less than violationDecrease. The initial mu balances cost and penalty (Birgin and
// Martinez's rule, see initialPenalty) unless given. The solve stops
//   - converged: violation <= constraintTolerance and the last outer iteration moved x by less
//     than outerStepTolerance (inf-norm), i.e. the multiplier update no longer changes x;
//     without constraints, when the inner loop converges;
//   - infeasible: the violation failed to drop by 10% in infeasibleStallIterations consecutive
//     outer iterations at points where no direction reduces it (a stationary point of |c+|^2),
//     or mu reached maxPenalty and the outer iterations ran out;
//   - time-limit / iteration-limit: budget spent (the result still reports feasibility).
// The inner loop converges when a step's inf-norm falls below stepTolerance or no damping up to
// maxDamping yields a decrease.
//
// Performance: after the first solve of a structure, solve() allocates only its result; the
// inner loop (evaluation, Jacobian gather, J^T W J scatter, LDL^T, solve) is allocation-free.
// Deterministic: no randomness, fixed iteration order. A solver object is not thread-safe (it
// owns the workspace): use one per thread.

#include <functional>
#include <limits>
#include <memory>

#include "core/stop_flag.hpp"
#include "optim/nlp.hpp"

namespace baustelle {

/// Progress after one outer iteration, for logging and any-time use (see options.onOuterIteration).
struct AugmentedLagrangianProgress {
  int outerIteration = 0;   ///< 1-based
  int innerIterations = 0;  ///< total so far
  double cost = 0.0;        ///< sum r^2 at the current x
  double violation = 0.0;   ///< max(|h|, max(0, g)) at the current x
  double penalty = 0.0;     ///< mu used in this outer iteration
  double moved = 0.0;       ///< inf-norm of the change of x in this outer iteration
};

/// Options of AugmentedLagrangianSolver. Defaults suit problems scaled to O(1) (metres,
/// radians); planning layers usually loosen the tolerances.
struct AugmentedLagrangianOptions {
  /// Feasible when max(|h|, max(0, g)) <= this (same units as h and g).
  double constraintTolerance = 1e-6;
  /// Inner loop converged when an accepted step's inf-norm is below this (units of x).
  double stepTolerance = 1e-7;
  /// Outer loop converged (with feasibility) when one outer iteration moved x by less than this.
  double outerStepTolerance = 1e-5;
  /// Maximum multiplier updates.
  int maxOuterIterations = 50;
  /// Maximum Gauss-Newton steps per outer iteration (an any-time cap: fewer means earlier
  /// multiplier updates).
  int maxInnerIterations = 100;
  /// Wall-clock budget per solve in seconds; the best iterate so far is returned on expiry.
  double timeBudget = std::numeric_limits<double>::infinity();
  /// When stop is requested the solve ends as at the time budget: the caller has no use for
  /// the result any more (a speculative solve whose answer is not needed, planner/hierarchy.hpp).
  const StopFlag* stop = nullptr;

  /// Initial penalty mu (ignored when NlpStart::penalty > 0); <= 0 picks it from the initial
  /// point as 10 max(1, cost) / max(1, |c+|^2 / 2) (Birgin and Martinez, ALGENCAN), which
  /// balances cost and penalty whatever the cost's scale. Larger: fewer outer iterations,
  /// worse conditioning.
  double initialPenalty = 0.0;
  /// mu *= penaltyGrowth when an outer iteration reduced the violation by less than
  /// violationDecrease (factor).
  double penaltyGrowth = 10.0;
  double violationDecrease = 0.25;
  /// Upper limit for mu (conditioning).
  double maxPenalty = 1e8;
  /// Consecutive outer iterations without a 10% drop in violation (above tolerance), at a point
  /// where no direction reduces the violation (|P Jc^T c+| <= 1e-2 |c+| |grad c|), after which
  /// the problem is declared (locally) infeasible.
  int infeasibleStallIterations = 4;

  /// Levenberg-Marquardt damping delta added to the diagonal of the normal equations: initial
  /// value, floor and ceiling (ceiling reached = no decrease possible = inner loop ends).
  double initialDamping = 1e-3;
  double minDamping = 1e-12;
  double maxDamping = 1e12;

  /// Called after every outer iteration when set (logging, any-time visualisation).
  std::function<void(const AugmentedLagrangianProgress&)> onOuterIteration;
};

/// The augmented Lagrangian + Gauss-Newton solver (algorithm above). Keeps its workspace between
/// solves: solving many problems with the same structure (thousands of KOMO calls) analyses the
/// sparsity pattern once; a different structure triggers a new analysis automatically (the
/// structure is compared entry by entry, so a changed pattern is never reused).
class AugmentedLagrangianSolver final : public NlpSolver {
 public:
  explicit AugmentedLagrangianSolver(AugmentedLagrangianOptions options = {});
  ~AugmentedLagrangianSolver() override;
  AugmentedLagrangianSolver(AugmentedLagrangianSolver&&) noexcept;
  AugmentedLagrangianSolver& operator=(AugmentedLagrangianSolver&&) noexcept;

  /// Solves from start (x, optional multipliers and penalty for a warm start).
  NlpResult solve(NlpProblem& problem, const NlpStart& start) override;
  const char* name() const override { return "augmented-lagrangian"; }

  const AugmentedLagrangianOptions& options() const { return options_; }
  void setOptions(const AugmentedLagrangianOptions& options) { options_ = options; }

  /// Nonzeros of the LDL^T factor (below the diagonal) for the last analysed structure; 0 before
  /// the first solve. For diagnostics and benchmarks.
  int factorNonZeros() const;

 private:
  struct Workspace;
  AugmentedLagrangianOptions options_;
  std::unique_ptr<Workspace> workspace_;
};

}  // namespace baustelle
