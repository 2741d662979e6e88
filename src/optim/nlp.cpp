#include "optim/nlp.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace baustelle {

namespace detail {
void nlpAssertionFailed(const char* condition, const char* file, int line,
                        const std::string& message) {
  std::fprintf(stderr, "NLP contract violated: %s\n  (check `%s` failed at %s:%d)\n",
               message.c_str(), condition, file, line);
  std::fflush(stderr);
  std::abort();
}
}  // namespace detail

void JacobianPattern::addBlock(int row0, int numRows, int col0, int numCols) {
  for (int i = 0; i < numRows; ++i)
    for (int j = 0; j < numCols; ++j) add(row0 + i, col0 + j);
}

namespace {
void checkPattern(const JacobianPattern& pattern, int numRows, int numCols, const char* name) {
  BAUSTELLE_NLP_ASSERT(pattern.rows.size() == pattern.cols.size(),
                       fmt::format("{} has {} row indices but {} column indices", name,
                                   pattern.rows.size(), pattern.cols.size()));
  for (int k = 0; k < pattern.size(); ++k) {
    const int r = pattern.rows[k], c = pattern.cols[k];
    BAUSTELLE_NLP_ASSERT(r >= 0 && r < numRows && c >= 0 && c < numCols,
                         fmt::format("{} entry {} is ({}, {}), outside the {} x {} block", name, k,
                                     r, c, numRows, numCols));
  }
}

void checkSize(Eigen::Index actual, int declared, const char* what) {
  BAUSTELLE_NLP_ASSERT(
      actual == declared,
      fmt::format("NlpProblem::evaluate left {} values in {} but the structure declares {} "
                  "(write into the pre-sized vector, one value per declared pattern entry, in "
                  "pattern order)",
                  actual, what, declared));
}
}  // namespace

void checkStructure(const NlpStructure& s) {
  BAUSTELLE_NLP_ASSERT(
      s.numVariables >= 0 && s.numResiduals >= 0 && s.numEqualities >= 0 && s.numInequalities >= 0,
      fmt::format("negative dimension in NlpStructure (n={}, nr={}, nh={}, ng={})", s.numVariables,
                  s.numResiduals, s.numEqualities, s.numInequalities));
  checkPattern(s.residualJacobian, s.numResiduals, s.numVariables, "residualJacobian");
  checkPattern(s.equalityJacobian, s.numEqualities, s.numVariables, "equalityJacobian");
  checkPattern(s.inequalityJacobian, s.numInequalities, s.numVariables, "inequalityJacobian");
}

void NlpEvaluation::resize(const NlpStructure& s) {
  residuals.setZero(s.numResiduals);
  equalities.setZero(s.numEqualities);
  inequalities.setZero(s.numInequalities);
  residualJacobian.setZero(s.residualJacobian.size());
  equalityJacobian.setZero(s.equalityJacobian.size());
  inequalityJacobian.setZero(s.inequalityJacobian.size());
}

void NlpEvaluation::swap(NlpEvaluation& other) {
  residuals.swap(other.residuals);
  equalities.swap(other.equalities);
  inequalities.swap(other.inequalities);
  residualJacobian.swap(other.residualJacobian);
  equalityJacobian.swap(other.equalityJacobian);
  inequalityJacobian.swap(other.inequalityJacobian);
}

void checkEvaluation(const NlpStructure& s, const NlpEvaluation& e) {
  checkSize(e.residuals.size(), s.numResiduals, "residuals");
  checkSize(e.equalities.size(), s.numEqualities, "equalities");
  checkSize(e.inequalities.size(), s.numInequalities, "inequalities");
  checkSize(e.residualJacobian.size(), s.residualJacobian.size(), "residualJacobian");
  checkSize(e.equalityJacobian.size(), s.equalityJacobian.size(), "equalityJacobian");
  checkSize(e.inequalityJacobian.size(), s.inequalityJacobian.size(), "inequalityJacobian");
}

double costOf(const NlpEvaluation& e) { return e.residuals.squaredNorm(); }

double maxEqualityViolation(const NlpEvaluation& e) {
  return e.equalities.size() == 0 ? 0.0 : e.equalities.cwiseAbs().maxCoeff();
}

double maxInequalityViolation(const NlpEvaluation& e) {
  return e.inequalities.size() == 0 ? 0.0 : std::max(0.0, e.inequalities.maxCoeff());
}

namespace {
Eigen::MatrixXd denseJacobian(const JacobianPattern& pattern, const Eigen::VectorXd& values,
                              int rows, int cols) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, cols);
  for (int k = 0; k < pattern.size(); ++k) J(pattern.rows[k], pattern.cols[k]) += values[k];
  return J;
}
}  // namespace

double maxJacobianError(NlpProblem& problem, const Eigen::VectorXd& x, double step) {
  const NlpStructure& s = problem.structure();
  const int n = s.numVariables;
  NlpEvaluation e, plus, minus;
  e.resize(s);
  plus.resize(s);
  minus.resize(s);
  problem.evaluate(x, e);
  checkEvaluation(s, e);
  const Eigen::MatrixXd Jr =
      denseJacobian(s.residualJacobian, e.residualJacobian, s.numResiduals, n);
  const Eigen::MatrixXd Jh =
      denseJacobian(s.equalityJacobian, e.equalityJacobian, s.numEqualities, n);
  const Eigen::MatrixXd Jg =
      denseJacobian(s.inequalityJacobian, e.inequalityJacobian, s.numInequalities, n);
  double error = 0.0;
  Eigen::VectorXd xp = x, xm = x;
  for (int j = 0; j < n; ++j) {
    xp[j] = x[j] + step;
    xm[j] = x[j] - step;
    problem.evaluate(xp, plus);
    problem.evaluate(xm, minus);
    xp[j] = xm[j] = x[j];
    const auto column = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
      return ((a - b) / (2.0 * step)).eval();
    };
    if (s.numResiduals > 0)
      error = std::max(error,
                       (column(plus.residuals, minus.residuals) - Jr.col(j)).cwiseAbs().maxCoeff());
    if (s.numEqualities > 0)
      error = std::max(
          error, (column(plus.equalities, minus.equalities) - Jh.col(j)).cwiseAbs().maxCoeff());
    if (s.numInequalities > 0)
      error = std::max(
          error, (column(plus.inequalities, minus.inequalities) - Jg.col(j)).cwiseAbs().maxCoeff());
  }
  return error;
}

DenseNlpProblem::DenseNlpProblem(int numVariables) {
  BAUSTELLE_NLP_ASSERT(numVariables >= 0, "DenseNlpProblem needs numVariables >= 0");
  structure_.numVariables = numVariables;
}

void DenseNlpProblem::setBlock(Block& block, int& count, JacobianPattern& pattern, int newCount,
                               BlockFunction f) {
  BAUSTELLE_NLP_ASSERT(newCount >= 0, "DenseNlpProblem block count must be >= 0");
  count = newCount;
  pattern = {};
  pattern.addBlock(0, newCount, 0, structure_.numVariables);
  block.f = std::move(f);
  block.value.setZero(newCount);
  block.jacobian.setZero(newCount, structure_.numVariables);
}

DenseNlpProblem& DenseNlpProblem::setResiduals(int count, BlockFunction f) {
  setBlock(residuals_, structure_.numResiduals, structure_.residualJacobian, count, std::move(f));
  return *this;
}
DenseNlpProblem& DenseNlpProblem::setEqualities(int count, BlockFunction f) {
  setBlock(equalities_, structure_.numEqualities, structure_.equalityJacobian, count, std::move(f));
  return *this;
}
DenseNlpProblem& DenseNlpProblem::setInequalities(int count, BlockFunction f) {
  setBlock(inequalities_, structure_.numInequalities, structure_.inequalityJacobian, count,
           std::move(f));
  return *this;
}

DenseNlpProblem& DenseNlpProblem::setBounds(Eigen::VectorXd lower, Eigen::VectorXd upper) {
  BAUSTELLE_NLP_ASSERT(
      lower.size() == structure_.numVariables && upper.size() == structure_.numVariables,
      "DenseNlpProblem::setBounds needs vectors of size n");
  bounds_.lower = std::move(lower);
  bounds_.upper = std::move(upper);
  return *this;
}

void DenseNlpProblem::evaluateBlock(Block& block, const Eigen::VectorXd& x, Eigen::VectorXd& value,
                                    Eigen::VectorXd& jacobianValues) {
  if (block.value.size() == 0) return;
  block.value.setZero();
  block.jacobian.setZero();
  block.f(x, block.value, block.jacobian);
  value = block.value;
  // Pattern order is row-major (addBlock).
  const Eigen::Index cols = block.jacobian.cols();
  for (Eigen::Index i = 0; i < block.jacobian.rows(); ++i)
    for (Eigen::Index j = 0; j < cols; ++j) jacobianValues[i * cols + j] = block.jacobian(i, j);
}

void DenseNlpProblem::evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) {
  evaluateBlock(residuals_, x, out.residuals, out.residualJacobian);
  evaluateBlock(equalities_, x, out.equalities, out.equalityJacobian);
  evaluateBlock(inequalities_, x, out.inequalities, out.inequalityJacobian);
}

const char* toString(NlpStatus status) {
  switch (status) {
    case NlpStatus::kConverged:
      return "converged";
    case NlpStatus::kInfeasible:
      return "infeasible";
    case NlpStatus::kIterationLimit:
      return "iteration-limit";
    case NlpStatus::kTimeLimit:
      return "time-limit";
    case NlpStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

NlpStart warmStartFrom(const NlpResult& result, bool keepPenalty) {
  NlpStart start;
  start.x = result.x;
  start.equalityMultipliers = result.equalityMultipliers;
  start.inequalityMultipliers = result.inequalityMultipliers;
  start.boundMultipliers = result.boundMultipliers;
  start.penalty = keepPenalty ? result.penalty : 0.0;
  return start;
}

}  // namespace baustelle
