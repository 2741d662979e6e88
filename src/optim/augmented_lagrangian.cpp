#include "optim/augmented_lagrangian.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "optim/sparse_linear_algebra.hpp"

namespace baustelle {

namespace {
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

bool allFinite(const NlpEvaluation& e) {
  return e.residuals.allFinite() && e.equalities.allFinite() && e.inequalities.allFinite() &&
         e.residualJacobian.allFinite() && e.equalityJacobian.allFinite() &&
         e.inequalityJacobian.allFinite();
}

double violationOf(const NlpEvaluation& e) {
  return std::max(maxEqualityViolation(e), maxInequalityViolation(e));
}

enum class InnerExit { kConverged, kStuck, kIterationLimit, kTimeLimit };

/// Birgin and Martinez's initial penalty (ALGENCAN, "Practical Augmented Lagrangian Methods for
/// Constrained Optimization", SIAM 2014): 10 max(1, f) / max(1, |c+|^2 / 2), which balances
/// cost and penalty at the start whatever the scale of the cost.
double automaticPenalty(const NlpEvaluation& e, double maxPenalty) {
  const double violation2 = e.equalities.squaredNorm() + e.inequalities.cwiseMax(0.0).squaredNorm();
  const double mu = 10.0 * std::max(1.0, costOf(e)) / std::max(1.0, 0.5 * violation2);
  return std::clamp(mu, 1e-8, maxPenalty);
}
}  // namespace

/// Everything sized once per problem structure.
struct AugmentedLagrangianSolver::Workspace {
  NlpStructure structure;  // copy, to detect a changed pattern
  int n = 0, nr = 0, nh = 0, ng = 0, m = 0;
  StackedJacobian J;
  SparseGram gram;
  SparseLdlt ldlt;
  std::vector<int> newIndex;  // variable -> position in the permuted system

  NlpEvaluation current, trial;
  Eigen::VectorXd x, xTrial, xOuterStart, step, dx, rhs;
  Eigen::VectorXd weights, shifted;  // w and rho of Phi (stacked rows)
  Eigen::VectorXd weightedResidual;  // w .* rho
  Eigen::VectorXd gradient;          // J^T W rho (half the gradient of Phi)
  Eigen::VectorXd Js;                // J * step
  Eigen::VectorXd modelGradient;     // gradient + H dx (bound refinement)
  Eigen::VectorXd kappa, lambda;
  std::vector<double> gramValues, systemValues;
  std::vector<signed char> fixed;  // -1 / +1: held at its lower / upper bound in this step
  Eigen::VectorXd displacement;    // bound - x for fixed variables
  Eigen::VectorXd cauchy, candidate, direction;  // bounded step search
  Eigen::VectorXd rowScratch;                    // size m
  Eigen::VectorXd lower, upper;
  bool hasBounds = false;

  explicit Workspace(const NlpStructure& s)
      : structure(s),
        n(s.numVariables),
        nr(s.numResiduals),
        nh(s.numEqualities),
        ng(s.numInequalities),
        m(nr + nh + ng) {
    const std::array<StackedJacobian::Block, 3> blocks = {
        StackedJacobian::Block{&s.residualJacobian, nr},
        StackedJacobian::Block{&s.equalityJacobian, nh},
        StackedJacobian::Block{&s.inequalityJacobian, ng}};
    J = StackedJacobian(blocks, n);
    newIndex = fillReducingOrdering(J);
    gram = SparseGram(J, newIndex);
    ldlt.analyze(n, gram.colStart(), gram.rowIndex());
    current.resize(s);
    trial.resize(s);
    x.setZero(n);
    xTrial.setZero(n);
    xOuterStart.setZero(n);
    step.setZero(n);
    dx.setZero(n);
    rhs.setZero(n);
    gradient.setZero(n);
    modelGradient.setZero(n);
    displacement.setZero(n);
    cauchy.setZero(n);
    candidate.setZero(n);
    direction.setZero(n);
    rowScratch.setZero(m);
    weights.setZero(m);
    shifted.setZero(m);
    weightedResidual.setZero(m);
    Js.setZero(m);
    kappa.setZero(nh);
    lambda.setZero(ng);
    gramValues.assign(gram.nonZeros(), 0.0);
    systemValues.assign(gram.nonZeros(), 0.0);
    fixed.assign(n, 0);
  }

  /// Phi at an evaluation for the current multipliers and mu; fills weights/shifted when asked.
  double merit(const NlpEvaluation& e, double mu, bool fillRows) {
    double phi = e.residuals.squaredNorm();
    const double half = 0.5 / mu;
    for (int j = 0; j < nh; ++j) {
      const double t = e.equalities[j] + kappa[j] * half;
      phi += mu * t * t;
      if (fillRows) {
        weights[nr + j] = mu;
        shifted[nr + j] = t;
      }
    }
    for (int k = 0; k < ng; ++k) {
      const double t = std::max(0.0, e.inequalities[k] + lambda[k] * half);
      phi += mu * t * t;
      if (fillRows) {
        weights[nr + nh + k] = t > 0.0 ? mu : 0.0;
        shifted[nr + nh + k] = t;
      }
    }
    if (fillRows) {
      weights.head(nr).setOnes();
      shifted.head(nr) = e.residuals;
    }
    return phi;
  }

  void loadJacobian(const NlpEvaluation& e) {
    const std::array<const Eigen::VectorXd*, 3> values = {&e.residualJacobian, &e.equalityJacobian,
                                                          &e.inequalityJacobian};
    J.load(values);
  }

  /// dx minimising the damped Gauss-Newton model 2 b^T dx + dx^T (A + delta I) dx on the face
  /// where fixed[i] = -1 / +1 holds variable i at its lower / upper bound (dx_i = bound - x_i:
  /// its row and column become the identity, the coupling moves to the right-hand side; the
  /// pattern never changes). False when the factorisation fails.
  bool solveOnFace(double damping) {
    std::copy(gramValues.begin(), gramValues.end(), systemValues.begin());
    for (int i = 0; i < n; ++i) systemValues[gram.diagonalIndex(i)] += damping;
    bool anyFixed = false;
    for (int i = 0; i < n; ++i) {
      displacement[i] = fixed[i] < 0 ? lower[i] - x[i] : fixed[i] > 0 ? upper[i] - x[i] : 0.0;
      anyFixed = anyFixed || fixed[i] != 0;
      modelGradient[i] = -gradient[i];
    }
    if (anyFixed) {
      for (int k = 0; k < gram.nonZeros(); ++k) {
        const int a = gram.entryVariableA(k), b = gram.entryVariableB(k);
        if (!fixed[a] && !fixed[b]) continue;
        if (a != b) {
          if (!fixed[a]) modelGradient[a] -= gramValues[k] * displacement[b];
          if (!fixed[b]) modelGradient[b] -= gramValues[k] * displacement[a];
        }
        systemValues[k] = 0.0;
      }
      for (int i = 0; i < n; ++i)
        if (fixed[i]) {
          systemValues[gram.diagonalIndex(i)] = 1.0;
          modelGradient[i] = displacement[i];
        }
    }
    if (!ldlt.factorize(systemValues)) return false;
    for (int i = 0; i < n; ++i) rhs[newIndex[i]] = modelGradient[i];
    ldlt.solveInPlace(rhs);
    for (int i = 0; i < n; ++i) dx[i] = rhs[newIndex[i]];
    return true;
  }

  /// Damped model m(s) = 2 b^T s + s^T (J^T W J + delta I) s (Phi(x + s) - Phi(x) to second
  /// order, plus the damping term). Uses Js as scratch.
  double model(const Eigen::VectorXd& s, double damping) {
    J.multiply(s, Js);
    return 2.0 * gradient.dot(s) + Js.cwiseAbs2().dot(weights) + damping * s.squaredNorm();
  }

  /// out = P(x + scale v) - x, the step to the projection of x + scale v onto the box (out may
  /// alias v).
  void projectedStep(double scale, const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
    out = (x + scale * v).cwiseMax(lower).cwiseMin(upper) - x;
  }

  /// out = b + (J^T W J + delta I) s, the gradient of m/2 at s. Uses Js and rowScratch.
  void modelGradientAt(const Eigen::VectorXd& s, double damping, Eigen::VectorXd& out) {
    J.multiply(s, Js);
    rowScratch = weights.cwiseProduct(Js);
    J.multiplyTransposed(rowScratch, out);
    out += gradient + damping * s;
  }

  bool insideBox(const Eigen::VectorXd& s) const {
    for (int i = 0; i < n; ++i)
      if (x[i] + s[i] < lower[i] || x[i] + s[i] > upper[i]) return false;
    return true;
  }

  /// The damped Gauss-Newton step within the box, i.e. an approximate minimiser of the model m
  /// over the box, in the manner of Moré and Toraldo ("On the solution of large quadratic
  /// programming problems with bound constraints", SIAM J. Optim. 1(1), 1991) and TRON:
  /// (1) guess the active set from the gradient and take the step on that face if it satisfies
  /// the box-constrained model's KKT conditions (one solve: the usual case);
  /// (2) otherwise a Cauchy step along the projected steepest-descent path, backtracked until m
  /// decreases sufficiently; (3) up to kRounds times: hold the variables that are on a bound
  /// with the model gradient pointing outwards, minimise m over the others (one solve on the
  /// fixed pattern), and search along the projected path towards that minimiser keeping m
  /// decreasing. Every step thus decreases the model at least as much as the Cauchy step, and
  /// many bounds become active at once. (Clipping the plain Newton step instead zig-zags along
  /// active bounds and can lose descent.) Leaves the step in dx; false when a factorisation
  /// fails.
  bool boundedStep(double damping) {
    constexpr int kRounds = 4;
    // (1) Guess the active set: variables on a bound with the gradient pointing outwards. If
    // the step on that face stays in the box and the model gradient still points outwards at
    // every held variable, it solves the box-constrained model (KKT): one solve.
    for (int i = 0; i < n; ++i)
      fixed[i] = !hasBounds                              ? 0
                 : x[i] <= lower[i] && gradient[i] > 0.0 ? -1
                 : x[i] >= upper[i] && gradient[i] < 0.0 ? 1
                                                         : 0;
    if (!solveOnFace(damping)) return false;
    if (!hasBounds) return true;
    if (insideBox(dx)) {
      modelGradientAt(dx, damping, modelGradient);
      bool kkt = true;
      for (int i = 0; i < n && kkt; ++i)
        kkt =
            !((fixed[i] < 0 && modelGradient[i] < 0.0) || (fixed[i] > 0 && modelGradient[i] > 0.0));
      if (kkt) return true;
    }

    // (2) Cauchy step: steepest descent -b without the bound-blocked components.
    for (int i = 0; i < n; ++i)
      candidate[i] =
          (x[i] <= lower[i] && gradient[i] > 0.0) || (x[i] >= upper[i] && gradient[i] < 0.0)
              ? 0.0
              : -gradient[i];
    const double slope = candidate.squaredNorm();  // -b^T d
    cauchy.setZero();
    double mCurrent = 0.0;
    if (slope > 0.0) {
      const double curvature = model(candidate, damping) + 2.0 * slope;  // d^T (A + delta I) d
      double t = curvature > 0.0 ? slope / curvature : 1.0;
      for (int k = 0; k < 30; ++k, t *= 0.5) {
        projectedStep(t, candidate, cauchy);
        mCurrent = model(cauchy, damping);
        if (mCurrent <= 0.01 * 2.0 * gradient.dot(cauchy)) break;
      }
      if (!(mCurrent < 0.0)) {
        cauchy.setZero();
        mCurrent = 0.0;
      }
    }

    // (3) Face minimisations with projected searches, starting at the Cauchy point.
    for (int round = 0; round < kRounds; ++round) {
      modelGradientAt(cauchy, damping, modelGradient);
      for (int i = 0; i < n; ++i) {
        const double xi = x[i] + cauchy[i];
        fixed[i] = xi <= lower[i] && modelGradient[i] > 0.0   ? -1
                   : xi >= upper[i] && modelGradient[i] < 0.0 ? 1
                                                              : 0;
      }
      if (!solveOnFace(damping)) return false;
      bool accepted = false, clipped = false;
      double alpha = 1.0;
      for (int k = 0; k < 10 && !accepted; ++k, alpha *= 0.5) {
        direction = cauchy + alpha * (dx - cauchy);
        projectedStep(1.0, direction, candidate);
        const double mCandidate = model(candidate, damping);
        if (mCandidate <= mCurrent) {
          accepted = true;
          clipped = (candidate - direction).cwiseAbs().maxCoeff() > 0.0;
          mCurrent = mCandidate;
          cauchy = candidate;
        }
      }
      if (!accepted || (alpha == 1.0 && !clipped)) break;
    }
    dx = cauchy;
    return true;
  }

  /// How close x is to a stationary point of the violation |c+|^2 (c+ = [h; max(0, g)]):
  /// |P(Jc^T c+)|_inf / (|c+|_inf max_j |grad c_j|), P dropping components blocked by a bound.
  /// Near 0 means no direction reduces the violation: the constraints are locally infeasible.
  /// Needs the Jacobian of `current` loaded.
  double violationStationarity() {
    rowScratch.setZero();
    double largest = 0.0, rowNorm = 0.0;
    for (int r = nr; r < m; ++r) {
      const double c = r < nr + nh ? current.equalities[r - nr]
                                   : std::max(0.0, current.inequalities[r - nr - nh]);
      rowScratch[r] = c;
      largest = std::max(largest, std::abs(c));
      double norm2 = 0.0;
      for (int p = J.rowStart()[r]; p < J.rowStart()[r + 1]; ++p)
        norm2 += J.values()[p] * J.values()[p];
      rowNorm = std::max(rowNorm, std::sqrt(norm2));
    }
    J.multiplyTransposed(rowScratch, candidate);
    double projected = 0.0;
    for (int i = 0; i < n; ++i) {
      const bool blocked = hasBounds && ((x[i] <= lower[i] && candidate[i] > 0.0) ||
                                         (x[i] >= upper[i] && candidate[i] < 0.0));
      if (!blocked) projected = std::max(projected, std::abs(candidate[i]));
    }
    return largest > 0.0 && rowNorm > 0.0 ? projected / (largest * rowNorm) : 0.0;
  }

  void project(Eigen::VectorXd& v) const {
    if (hasBounds) v = v.cwiseMax(lower).cwiseMin(upper);
  }
};

AugmentedLagrangianSolver::AugmentedLagrangianSolver(AugmentedLagrangianOptions options)
    : options_(options) {}
AugmentedLagrangianSolver::~AugmentedLagrangianSolver() = default;
AugmentedLagrangianSolver::AugmentedLagrangianSolver(AugmentedLagrangianSolver&&) noexcept =
    default;
AugmentedLagrangianSolver& AugmentedLagrangianSolver::operator=(
    AugmentedLagrangianSolver&&) noexcept = default;

int AugmentedLagrangianSolver::factorNonZeros() const {
  return workspace_ ? workspace_->ldlt.factorNonZeros() : 0;
}

NlpResult AugmentedLagrangianSolver::solve(NlpProblem& problem, const NlpStart& start) {
  const Clock::time_point t0 = Clock::now();
  const AugmentedLagrangianOptions& o = options_;
  const NlpStructure& s = problem.structure();
  if (!workspace_ || !(workspace_->structure == s)) {
    checkStructure(s);
    workspace_ = std::make_unique<Workspace>(s);
  }
  Workspace& w = *workspace_;
  const int n = w.n;

  BAUSTELLE_NLP_ASSERT(start.x.size() == n, fmt::format("NlpStart::x has size {}, the problem "
                                                        "has {} variables",
                                                        start.x.size(), n));
  const NlpBounds bounds = problem.bounds();
  w.hasBounds = bounds.lower.size() > 0 || bounds.upper.size() > 0;
  if (w.hasBounds) {
    BAUSTELLE_NLP_ASSERT(bounds.lower.size() == n && bounds.upper.size() == n,
                         "NlpBounds::lower and upper must both be empty or both have size n");
    BAUSTELLE_NLP_ASSERT((bounds.lower.array() <= bounds.upper.array()).all(),
                         "NlpBounds: lower > upper for some variable");
    w.lower = bounds.lower;
    w.upper = bounds.upper;
  }
  w.kappa.setZero();
  w.lambda.setZero();
  if (start.equalityMultipliers.size() > 0) {
    BAUSTELLE_NLP_ASSERT(start.equalityMultipliers.size() == w.nh,
                         "NlpStart::equalityMultipliers must be empty or of size nh");
    w.kappa = start.equalityMultipliers;
  }
  if (start.inequalityMultipliers.size() > 0) {
    BAUSTELLE_NLP_ASSERT(start.inequalityMultipliers.size() == w.ng,
                         "NlpStart::inequalityMultipliers must be empty or of size ng");
    w.lambda = start.inequalityMultipliers.cwiseMax(0.0);
  }
  double mu = start.penalty > 0.0 ? start.penalty : o.initialPenalty;

  NlpResult result;
  result.status = NlpStatus::kIterationLimit;
  w.x = start.x;
  w.project(w.x);
  problem.evaluate(w.x, w.current);
  ++result.evaluations;
  checkEvaluation(s, w.current);

  const bool constrained = w.nh + w.ng > 0;
  if (!(mu > 0.0)) mu = automaticPenalty(w.current, o.maxPenalty);
  double phi = w.merit(w.current, mu, true);
  double damping = o.initialDamping;
  double previousViolation = violationOf(w.current);
  int stalls = 0;
  bool failed = !allFinite(w.current);
  if (failed) result.status = NlpStatus::kFailed;

  // One Gauss-Newton / LM inner loop on Phi with fixed multipliers and mu.
  const auto innerLoop = [&]() -> InnerExit {
    w.loadJacobian(w.current);
    double nu = 2.0;
    for (int it = 0; it < o.maxInnerIterations; ++it) {
      if (seconds(t0) > o.timeBudget || stopRequested(o.stop)) return InnerExit::kTimeLimit;
      w.weightedResidual = w.weights.cwiseProduct(w.shifted);
      w.J.multiplyTransposed(w.weightedResidual, w.gradient);
      w.gram.assemble(w.J, w.weights, w.gramValues);
      for (;;) {  // damping retries
        bool decreased = false;
        ++result.innerIterations;
        if (w.boundedStep(damping)) {
          w.xTrial = w.x + w.dx;
          w.project(w.xTrial);
          w.step = w.xTrial - w.x;
          const double stepNorm = w.step.size() ? w.step.cwiseAbs().maxCoeff() : 0.0;
          if (stepNorm < o.stepTolerance) return InnerExit::kConverged;
          // Gauss-Newton model decrease for the projected step.
          w.J.multiply(w.step, w.Js);
          const double predicted =
              -(2.0 * w.gradient.dot(w.step) + w.Js.cwiseAbs2().dot(w.weights));
          problem.evaluate(w.xTrial, w.trial);
          ++result.evaluations;
          if (predicted > 0.0 && allFinite(w.trial)) {
            const double phiTrial = w.merit(w.trial, mu, false);
            const double ratio = (phi - phiTrial) / predicted;
            if (ratio > 1e-4) {
              decreased = true;
              damping *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * ratio - 1.0, 3));
              damping = std::max(damping, o.minDamping);
              nu = 2.0;
              w.x.swap(w.xTrial);
              w.current.swap(w.trial);
              phi = w.merit(w.current, mu, true);
              w.loadJacobian(w.current);
            }
          }
        }
        if (decreased) break;
        damping *= nu;
        nu *= 2.0;
        if (damping > o.maxDamping) {
          damping = o.maxDamping;
          return InnerExit::kStuck;
        }
        if (seconds(t0) > o.timeBudget || stopRequested(o.stop)) return InnerExit::kTimeLimit;
      }
    }
    return InnerExit::kIterationLimit;
  };

  for (int outer = 0; outer < o.maxOuterIterations && !failed; ++outer) {
    ++result.outerIterations;
    w.xOuterStart = w.x;
    const InnerExit exit = innerLoop();
    const double violation = violationOf(w.current);
    const double moved = (w.x - w.xOuterStart).cwiseAbs().maxCoeff();
    if (o.onOuterIteration)
      o.onOuterIteration({result.outerIterations, result.innerIterations, costOf(w.current),
                          violation, mu, moved});
    if (constrained) {
      // First-order multiplier update: the KKT multipliers of the inner solution.
      w.kappa += 2.0 * mu * w.current.equalities;
      w.lambda = (w.lambda + 2.0 * mu * w.current.inequalities).cwiseMax(0.0);
    }
    if (exit == InnerExit::kTimeLimit) {
      result.status = NlpStatus::kTimeLimit;
      break;
    }
    const bool innerDone = exit != InnerExit::kIterationLimit;
    if (!constrained) {
      if (innerDone) {
        result.status = NlpStatus::kConverged;
        break;
      }
      continue;
    }
    if (violation <= o.constraintTolerance && moved <= o.outerStepTolerance && innerDone) {
      result.status = NlpStatus::kConverged;
      break;
    }
    if (violation > o.constraintTolerance && violation > 0.9 * previousViolation &&
        w.violationStationarity() <= 1e-2)
      ++stalls;
    else
      stalls = 0;
    if (stalls >= o.infeasibleStallIterations) {
      result.status = NlpStatus::kInfeasible;
      break;
    }
    if (violation > o.violationDecrease * previousViolation)
      mu = std::min(mu * o.penaltyGrowth, o.maxPenalty);
    previousViolation = violation;
    phi = w.merit(w.current, mu, true);
  }

  result.x = w.x;
  result.cost = costOf(w.current);
  result.equalityViolation = maxEqualityViolation(w.current);
  result.inequalityViolation = maxInequalityViolation(w.current);
  result.maxViolation = std::max(result.equalityViolation, result.inequalityViolation);
  result.feasible = !failed && result.maxViolation <= o.constraintTolerance;
  if (result.status == NlpStatus::kIterationLimit && !result.feasible && mu >= o.maxPenalty)
    result.status = NlpStatus::kInfeasible;
  result.penalty = mu;
  result.equalityMultipliers = w.kappa;
  result.inequalityMultipliers = w.lambda;
  // Bound multipliers nu = -dL/dx at variables on a bound (L with the final multipliers).
  result.boundMultipliers.setZero(n);
  if (w.hasBounds && !failed) {
    Eigen::VectorXd v(w.m);
    v << 2.0 * w.current.residuals, w.kappa, w.lambda;
    w.loadJacobian(w.current);
    w.J.multiplyTransposed(v, w.gradient);
    for (int i = 0; i < n; ++i) {
      const double gi = w.gradient[i];
      if ((w.x[i] <= w.lower[i] && gi > 0.0) || (w.x[i] >= w.upper[i] && gi < 0.0))
        result.boundMultipliers[i] = -gi;
    }
  }
  result.wallTime = seconds(t0);
  return result;
}

}  // namespace baustelle
