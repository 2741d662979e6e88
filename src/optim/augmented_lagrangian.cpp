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
  Eigen::VectorXd x, xTrial, step, dx, rhs;
  Eigen::VectorXd weights, shifted;  // w and rho of Phi (stacked rows)
  Eigen::VectorXd weightedResidual;  // w .* rho
  Eigen::VectorXd gradient;          // J^T W rho (half the gradient of Phi)
  Eigen::VectorXd Js;                // J * step
  Eigen::VectorXd kappa, lambda;
  std::vector<double> gramValues, systemValues;
  std::vector<char> fixed;  // variable held at its bound in this step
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
    step.setZero(n);
    dx.setZero(n);
    rhs.setZero(n);
    gradient.setZero(n);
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
      if (seconds(t0) > o.timeBudget) return InnerExit::kTimeLimit;
      w.weightedResidual = w.weights.cwiseProduct(w.shifted);
      w.J.multiplyTransposed(w.weightedResidual, w.gradient);
      bool anyFixed = false;
      if (w.hasBounds)
        for (int i = 0; i < n; ++i) {
          const bool f = (w.x[i] <= w.lower[i] && w.gradient[i] > 0.0) ||
                         (w.x[i] >= w.upper[i] && w.gradient[i] < 0.0);
          w.fixed[i] = f;
          anyFixed = anyFixed || f;
        }
      w.gram.assemble(w.J, w.weights, w.gramValues);
      for (;;) {  // damping retries
        std::copy(w.gramValues.begin(), w.gramValues.end(), w.systemValues.begin());
        for (int i = 0; i < n; ++i) w.systemValues[w.gram.diagonalIndex(i)] += damping;
        if (anyFixed) {
          for (int k = 0; k < w.gram.nonZeros(); ++k)
            if (w.fixed[w.gram.entryVariableA(k)] || w.fixed[w.gram.entryVariableB(k)])
              w.systemValues[k] = 0.0;
          for (int i = 0; i < n; ++i)
            if (w.fixed[i]) w.systemValues[w.gram.diagonalIndex(i)] = 1.0;
        }
        ++result.innerIterations;
        bool decreased = false;
        if (w.ldlt.factorize(w.systemValues)) {
          for (int i = 0; i < n; ++i) w.rhs[w.newIndex[i]] = w.fixed[i] ? 0.0 : -w.gradient[i];
          w.ldlt.solveInPlace(w.rhs);
          for (int i = 0; i < n; ++i) w.dx[i] = w.rhs[w.newIndex[i]];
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
        if (seconds(t0) > o.timeBudget) return InnerExit::kTimeLimit;
      }
    }
    return InnerExit::kIterationLimit;
  };

  Eigen::VectorXd xOuterStart = w.x;  // the one allocation of the loop, before it
  for (int outer = 0; outer < o.maxOuterIterations && !failed; ++outer) {
    ++result.outerIterations;
    xOuterStart = w.x;
    const InnerExit exit = innerLoop();
    const double violation = violationOf(w.current);
    const double moved = (w.x - xOuterStart).cwiseAbs().maxCoeff();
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
    if (violation > o.constraintTolerance && violation > 0.9 * previousViolation)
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
