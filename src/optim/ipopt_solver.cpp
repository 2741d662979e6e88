#include "optim/ipopt_solver.hpp"

#include <fmt/format.h>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>

#include "optim/sparse_linear_algebra.hpp"

namespace baustelle {

namespace {
using Clock = std::chrono::steady_clock;
using Ipopt::Index;
using Ipopt::Number;

constexpr double kIpoptInfinity = 1e19;  // Ipopt's default nlp_{lower,upper}_bound_inf

/// The NlpProblem seen as an Ipopt TNLP, with one cached evaluation per x.
class ProblemAdapter final : public Ipopt::TNLP {
 public:
  ProblemAdapter(NlpProblem& problem, const NlpStart& start, const IpoptOptions& options,
                 Clock::time_point t0)
      : problem_(problem),
        s_(problem.structure()),
        start_(start),
        options_(options),
        t0_(t0),
        bounds_(problem.bounds()) {
    const std::array<StackedJacobian::Block, 1> residual = {
        StackedJacobian::Block{&s_.residualJacobian, s_.numResiduals}};
    const std::array<StackedJacobian::Block, 2> constraints = {
        StackedJacobian::Block{&s_.equalityJacobian, s_.numEqualities},
        StackedJacobian::Block{&s_.inequalityJacobian, s_.numInequalities}};
    Jr_ = StackedJacobian(residual, s_.numVariables);
    Jc_ = StackedJacobian(constraints, s_.numVariables);
    if (options.hessian == IpoptHessian::kGaussNewton) {
      gram_ = SparseGram(Jr_, {});
      gramValues_.assign(gram_.nonZeros(), 0.0);
      gramWeights_.setOnes(s_.numResiduals);
    }
    evaluation_.resize(s_);
    x_.setZero(s_.numVariables);
    gradient_.setZero(s_.numVariables);
  }

  int evaluations = 0;
  Ipopt::SolverReturn status = Ipopt::INTERNAL_ERROR;
  Eigen::VectorXd xFinal, lambdaFinal, nuFinal;
  bool timedOut = false;

  bool get_nlp_info(Index& n, Index& m, Index& nnzJac, Index& nnzHess,
                    IndexStyleEnum& style) override {
    n = s_.numVariables;
    m = s_.numEqualities + s_.numInequalities;
    nnzJac = Jc_.nonZeros();
    nnzHess = options_.hessian == IpoptHessian::kGaussNewton ? gram_.nonZeros() : 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    const bool bounded = bounds_.lower.size() > 0;
    for (Index i = 0; i < n; ++i) {
      xl[i] = bounded ? std::max(bounds_.lower[i], -kIpoptInfinity) : -kIpoptInfinity;
      xu[i] = bounded ? std::min(bounds_.upper[i], kIpoptInfinity) : kIpoptInfinity;
    }
    for (Index j = 0; j < m; ++j) {
      gl[j] = j < s_.numEqualities ? 0.0 : -kIpoptInfinity;
      gu[j] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index n, bool initX, Number* x, bool initZ, Number* zL, Number* zU,
                          Index m, bool initLambda, Number* lambda) override {
    if (initX)
      for (Index i = 0; i < n; ++i) x[i] = start_.x[i];
    if (initZ)
      for (Index i = 0; i < n; ++i) {
        const double nu = start_.boundMultipliers.size() == n ? start_.boundMultipliers[i] : 0.0;
        zL[i] = std::max(0.0, -nu);
        zU[i] = std::max(0.0, nu);
      }
    if (initLambda)
      for (Index j = 0; j < m; ++j) {
        const int nh = s_.numEqualities;
        if (j < nh)
          lambda[j] = start_.equalityMultipliers.size() == nh ? start_.equalityMultipliers[j] : 0;
        else
          lambda[j] = start_.inequalityMultipliers.size() == s_.numInequalities
                          ? start_.inequalityMultipliers[j - nh]
                          : 0.0;
      }
    return true;
  }

  bool eval_f(Index, const Number* x, bool newX, Number& f) override {
    if (!update(x, newX)) return false;
    f = evaluation_.residuals.squaredNorm();
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool newX, Number* g) override {
    if (!update(x, newX)) return false;
    Jr_.multiplyTransposed(evaluation_.residuals, gradient_);
    for (Index i = 0; i < n; ++i) g[i] = 2.0 * gradient_[i];
    return true;
  }

  bool eval_g(Index, const Number* x, bool newX, Index, Number* g) override {
    if (!update(x, newX)) return false;
    const int nh = s_.numEqualities;
    for (int j = 0; j < nh; ++j) g[j] = evaluation_.equalities[j];
    for (int k = 0; k < s_.numInequalities; ++k) g[nh + k] = evaluation_.inequalities[k];
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool newX, Index, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      for (int r = 0; r < Jc_.rows(); ++r)
        for (int p = Jc_.rowStart()[r]; p < Jc_.rowStart()[r + 1]; ++p) {
          iRow[p] = r;
          jCol[p] = Jc_.colIndex()[p];
        }
      return true;
    }
    if (!update(x, newX)) return false;
    std::copy(Jc_.values().begin(), Jc_.values().end(), values);
    return true;
  }

  bool eval_h(Index, const Number* x, bool newX, Number sigma, Index, const Number*, bool, Index,
              Index* iRow, Index* jCol, Number* values) override {
    if (options_.hessian != IpoptHessian::kGaussNewton) return false;
    if (values == nullptr) {
      // SparseGram stores the upper triangle by columns; Ipopt wants the lower one.
      for (int col = 0; col < gram_.size(); ++col)
        for (int k = gram_.colStart()[col]; k < gram_.colStart()[col + 1]; ++k) {
          iRow[k] = col;
          jCol[k] = gram_.rowIndex()[k];
        }
      return true;
    }
    if (!update(x, newX)) return false;
    gram_.assemble(Jr_, gramWeights_, gramValues_);
    for (int k = 0; k < gram_.nonZeros(); ++k) values[k] = 2.0 * sigma * gramValues_[k];
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number,
                             Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    timedOut = std::chrono::duration<double>(Clock::now() - t0_).count() > options_.timeBudget;
    return !timedOut;
  }

  void finalize_solution(Ipopt::SolverReturn st, Index n, const Number* x, const Number* zL,
                         const Number* zU, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status = st;
    xFinal = Eigen::Map<const Eigen::VectorXd>(x, n);
    nuFinal = Eigen::Map<const Eigen::VectorXd>(zU, n) - Eigen::Map<const Eigen::VectorXd>(zL, n);
    lambdaFinal = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

  /// Evaluation at the final point (for cost and violation in our definitions).
  const NlpEvaluation& evaluationAt(const Eigen::VectorXd& x) {
    update(x.data(), false);
    return evaluation_;
  }

 private:
  bool update(const Number* x, bool newX) {
    const int n = s_.numVariables;
    if (!newX && valid_ && std::memcmp(x, x_.data(), sizeof(double) * n) == 0) return finite_;
    std::memcpy(x_.data(), x, sizeof(double) * n);
    problem_.evaluate(x_, evaluation_);
    ++evaluations;
    checkEvaluation(s_, evaluation_);
    const std::array<const Eigen::VectorXd*, 1> r = {&evaluation_.residualJacobian};
    const std::array<const Eigen::VectorXd*, 2> c = {&evaluation_.equalityJacobian,
                                                     &evaluation_.inequalityJacobian};
    Jr_.load(r);
    Jc_.load(c);
    valid_ = true;
    finite_ = evaluation_.residuals.allFinite() && evaluation_.equalities.allFinite() &&
              evaluation_.inequalities.allFinite() && evaluation_.residualJacobian.allFinite() &&
              evaluation_.equalityJacobian.allFinite() &&
              evaluation_.inequalityJacobian.allFinite();
    return finite_;
  }

  NlpProblem& problem_;
  const NlpStructure& s_;
  const NlpStart& start_;
  const IpoptOptions& options_;
  Clock::time_point t0_;
  NlpBounds bounds_;
  StackedJacobian Jr_, Jc_;
  SparseGram gram_;
  std::vector<double> gramValues_;
  Eigen::VectorXd gramWeights_;
  NlpEvaluation evaluation_;
  Eigen::VectorXd x_, gradient_;
  bool valid_ = false, finite_ = false;
};

NlpStatus statusOf(Ipopt::ApplicationReturnStatus status, bool timedOut, bool feasible) {
  switch (status) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
      return feasible ? NlpStatus::kConverged : NlpStatus::kInfeasible;
    case Ipopt::Infeasible_Problem_Detected:
      return NlpStatus::kInfeasible;
    case Ipopt::Search_Direction_Becomes_Too_Small:
      // Ipopt's "no further progress possible"; at a feasible point the KKT error is tiny.
      return feasible ? NlpStatus::kConverged : NlpStatus::kFailed;
    case Ipopt::Maximum_Iterations_Exceeded:
      return NlpStatus::kIterationLimit;
    case Ipopt::Maximum_CpuTime_Exceeded:
      return NlpStatus::kTimeLimit;
    case Ipopt::User_Requested_Stop:
      return timedOut ? NlpStatus::kTimeLimit : NlpStatus::kFailed;
    case Ipopt::Restoration_Failed:
      return feasible ? NlpStatus::kFailed : NlpStatus::kInfeasible;
    default:
      return NlpStatus::kFailed;
  }
}
}  // namespace

NlpResult IpoptSolver::solve(NlpProblem& problem, const NlpStart& start) {
  const Clock::time_point t0 = Clock::now();
  const NlpStructure& s = problem.structure();
  checkStructure(s);
  const int n = s.numVariables;
  BAUSTELLE_NLP_ASSERT(
      start.x.size() == n,
      fmt::format("NlpStart::x has size {}, the problem has {} variables", start.x.size(), n));
  const NlpBounds bounds = problem.bounds();
  if (bounds.lower.size() > 0 || bounds.upper.size() > 0) {
    BAUSTELLE_NLP_ASSERT(bounds.lower.size() == n && bounds.upper.size() == n,
                         "NlpBounds::lower and upper must both be empty or both have size n");
    BAUSTELLE_NLP_ASSERT((bounds.lower.array() <= bounds.upper.array()).all(),
                         "NlpBounds: lower > upper for some variable");
  }

  Ipopt::SmartPtr<ProblemAdapter> adapter = new ProblemAdapter(problem, start, options_, t0);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& o = *app->Options();
  o.SetStringValue("sb", "yes");  // no banner
  o.SetIntegerValue("print_level", options_.printLevel);
  o.SetNumericValue("tol", options_.tolerance);
  o.SetNumericValue("constr_viol_tol", options_.constraintTolerance);
  o.SetIntegerValue("max_iter", options_.maxIterations);
  o.SetStringValue("linear_solver", options_.linearSolver);
  o.SetStringValue("hessian_approximation",
                   options_.hessian == IpoptHessian::kGaussNewton ? "exact" : "limited-memory");
  const bool warm = start.equalityMultipliers.size() > 0 || start.inequalityMultipliers.size() > 0;
  if (warm) {
    // Ipopt's warm-start recipe: start close to the given point and barrier parameter.
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("warm_start_bound_push", 1e-6);
    o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
    o.SetNumericValue("mu_init", 1e-6);
  }

  NlpResult result;
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(adapter);
  result.outerIterations = 1;
  if (Ipopt::IsValid(app->Statistics()))
    result.innerIterations = app->Statistics()->IterationCount();

  result.x = adapter->xFinal.size() == n ? adapter->xFinal : start.x;
  const NlpEvaluation& e = adapter->evaluationAt(result.x);
  result.evaluations = adapter->evaluations;
  result.cost = costOf(e);
  result.equalityViolation = maxEqualityViolation(e);
  result.inequalityViolation = maxInequalityViolation(e);
  result.maxViolation = std::max(result.equalityViolation, result.inequalityViolation);
  result.feasible =
      std::isfinite(result.maxViolation) && result.maxViolation <= options_.constraintTolerance;
  result.status = statusOf(status, adapter->timedOut, result.feasible);
  const int nh = s.numEqualities;
  if (adapter->lambdaFinal.size() == nh + s.numInequalities) {
    result.equalityMultipliers = adapter->lambdaFinal.head(nh);
    result.inequalityMultipliers = adapter->lambdaFinal.tail(s.numInequalities);
  } else {
    result.equalityMultipliers.setZero(nh);
    result.inequalityMultipliers.setZero(s.numInequalities);
  }
  result.boundMultipliers =
      adapter->nuFinal.size() == n ? adapter->nuFinal : Eigen::VectorXd::Zero(n);
  result.wallTime = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace baustelle
