#pragma once
// Ipopt (interior point, A. Waechter and L. T. Biegler, "On the implementation of an
// interior-point filter line-search algorithm for large-scale nonlinear programming", Math.
// Programming 106(1), 2006) behind the NlpSolver interface: the independent cross-check of
// AugmentedLagrangianSolver in tests and benchmarks.
//
// Mapping: objective f = sum r_i^2 with gradient 2 Jr^T r; constraints c = [h; g] with bounds
// [0, 0] and [-inf, 0]; variable bounds passed natively (Ipopt keeps iterates strictly inside,
// the final x is projected onto the original bounds). Hessian of the Lagrangian:
//   - IpoptHessian::kLimitedMemory (default): Ipopt's L-BFGS for everything. Works on any
//     problem, but is slow on stiff least-squares paths (the 100-point path test problem needs
//     more than 3000 iterations).
//   - IpoptHessian::kGaussNewton: exact-Hessian mode fed with sigma * 2 Jr^T Jr (the
//     Gauss-Newton Hessian of the cost) and no constraint curvature. (Ipopt cannot mix an exact
//     cost Hessian with a quasi-Newton constraint Hessian.) Ipopt's convergence test uses exact
//     gradients, so a converged point is a true KKT point either way; the missing curvature
//     only slows it down: fast on KOMO-like paths (curvature mostly in the cost), but HS 71,
//     whose constraint curvature matters, does not converge in 3000 iterations.
// Ipopt's multipliers are returned in nlp.hpp's convention (lambda for [h; g], nu = z_U - z_L).
// Output is silenced (print_level 0, no banner). Deterministic (sequential MUMPS).

#include <limits>
#include <string>

#include "optim/nlp.hpp"

namespace baustelle {

/// How Ipopt approximates the Hessian of the Lagrangian (see the file comment).
enum class IpoptHessian { kLimitedMemory, kGaussNewton };

/// Options of IpoptSolver.
struct IpoptOptions {
  /// Ipopt "tol": convergence tolerance on the scaled KKT error.
  double tolerance = 1e-8;
  /// Ipopt "constr_viol_tol", and the threshold for NlpResult::feasible (max |h|, max(0, g)).
  double constraintTolerance = 1e-6;
  /// Ipopt "max_iter".
  int maxIterations = 3000;
  /// Wall-clock budget per solve in seconds (checked every Ipopt iteration).
  double timeBudget = std::numeric_limits<double>::infinity();
  IpoptHessian hessian = IpoptHessian::kLimitedMemory;
  /// Ipopt "print_level" (0 = silent, 5 = Ipopt's default verbosity).
  int printLevel = 0;
  /// Ipopt "linear_solver" (Debian's Ipopt ships MUMPS only).
  std::string linearSolver = "mumps";
};

/// Ipopt as an NlpSolver. A warm start with multipliers switches on Ipopt's
/// warm_start_init_point; without them only x is used.
class IpoptSolver final : public NlpSolver {
 public:
  explicit IpoptSolver(IpoptOptions options = {}) : options_(std::move(options)) {}
  NlpResult solve(NlpProblem& problem, const NlpStart& start) override;
  const char* name() const override { return "ipopt"; }
  const IpoptOptions& options() const { return options_; }
  void setOptions(const IpoptOptions& options) { options_ = options; }

 private:
  IpoptOptions options_;
};

}  // namespace baustelle
