#pragma once
// A banded "path" NLP shaped like KOMO's: a chain of points p_0..p_{N-1} in R^3 (metres) with
// velocity, acceleration and regularisation residuals (banded in time), fixed endpoints
// (equalities), spherical obstacles (inequalities R - |p_i + o - c| <= 0), a floor bound on z and,
// optionally, a 3-D "grasp" offset o shared by every slice (dense columns: the arrow structure of
// KOMO's grasp variables), box-bounded. Used by the optim tests and bench/optim_bench.cpp.
// Header-only, evaluate() does not allocate.

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "optim/nlp.hpp"

namespace baustelle::test {

struct PathProblemOptions {
  int numPoints = 100;                 ///< N slices
  int numObstacles = 1;                ///< 1 or 2 spheres
  int constraintStride = 1;            ///< obstacle inequality on every stride-th interior point
  bool withGrasp = false;              ///< add the shared offset o (3 variables, dense columns)
  double length = 3.0;                 ///< distance between the endpoints (m)
  double velocityWeight = 1.0;         ///< residual weight of p_{i+1} - p_i (scaled by N)
  double accelerationWeight = 1.0;     ///< weight of p_{i-1} - 2 p_i + p_{i+1} (scaled by N^2)
  double regularisationWeight = 0.05;  ///< weight of p_i - (straight line)_i
  double graspWeight = 1.0;            ///< weight of o
  double graspLimit = 0.1;             ///< |o_k| <= this (m)
  double floorHeight = -0.1;           ///< p_z >= this (m)
};

class PathProblem final : public NlpProblem {
 public:
  explicit PathProblem(PathProblemOptions options = {}) : o_(options) {
    const int N = o_.numPoints;
    const double L = o_.length;
    a_ = Eigen::Vector3d::Zero();
    b_ = Eigen::Vector3d(L, 0.0, 0.0);
    // Both spheres sit on the +y, +z side of the straight line, so the optimum passes both on
    // the -y, -z side (one homotopy class: solvers agree).
    centers_.push_back(Eigen::Vector3d(L * (o_.numObstacles == 1 ? 0.5 : 0.33), 0.2, 0.2));
    radii_.push_back(0.5);
    if (o_.numObstacles >= 2) {
      centers_.push_back(Eigen::Vector3d(L * 0.67, 0.2, 0.2));
      radii_.push_back(0.4);
    }
    graspIndex_ = 3 * N;
    NlpStructure& s = s_;
    s.numVariables = 3 * N + (o_.withGrasp ? 3 : 0);
    int row = 0;
    for (int i = 0; i + 1 < N; ++i)  // velocities
      for (int d = 0; d < 3; ++d, ++row) {
        s.residualJacobian.add(row, 3 * i + d);
        s.residualJacobian.add(row, 3 * (i + 1) + d);
      }
    for (int i = 1; i + 1 < N; ++i)  // accelerations
      for (int d = 0; d < 3; ++d, ++row) {
        s.residualJacobian.add(row, 3 * (i - 1) + d);
        s.residualJacobian.add(row, 3 * i + d);
        s.residualJacobian.add(row, 3 * (i + 1) + d);
      }
    for (int i = 0; i < N; ++i)  // regularisation
      for (int d = 0; d < 3; ++d, ++row) s.residualJacobian.add(row, 3 * i + d);
    if (o_.withGrasp)
      for (int d = 0; d < 3; ++d, ++row) s.residualJacobian.add(row, graspIndex_ + d);
    s.numResiduals = row;

    s.numEqualities = 6;
    for (int d = 0; d < 3; ++d) s.equalityJacobian.add(d, d);
    for (int d = 0; d < 3; ++d) s.equalityJacobian.add(3 + d, 3 * (N - 1) + d);

    row = 0;
    for (std::size_t c = 0; c < centers_.size(); ++c)
      for (int i = 1; i + 1 < N; i += o_.constraintStride, ++row) {
        constrained_.push_back({static_cast<int>(c), i});
        s.inequalityJacobian.addBlock(row, 1, 3 * i, 3);
        if (o_.withGrasp) s.inequalityJacobian.addBlock(row, 1, graspIndex_, 3);
      }
    s.numInequalities = row;

    bounds_.lower = Eigen::VectorXd::Constant(s.numVariables, -kInf);
    bounds_.upper = Eigen::VectorXd::Constant(s.numVariables, kInf);
    for (int i = 0; i < N; ++i) bounds_.lower[3 * i + 2] = o_.floorHeight;
    if (o_.withGrasp)
      for (int d = 0; d < 3; ++d) {
        bounds_.lower[graspIndex_ + d] = -o_.graspLimit;
        bounds_.upper[graspIndex_ + d] = o_.graspLimit;
      }
  }

  const NlpStructure& structure() const override { return s_; }
  NlpBounds bounds() const override { return bounds_; }

  /// The straight line from a to b, the initial guess.
  Eigen::VectorXd initialGuess() const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(s_.numVariables);
    for (int i = 0; i < o_.numPoints; ++i) x.segment<3>(3 * i) = straight(i);
    return x;
  }

  void evaluate(const Eigen::VectorXd& x, NlpEvaluation& e) override {
    const int N = o_.numPoints;
    const double wv = o_.velocityWeight * N, wa = o_.accelerationWeight * N * N;
    const double wr = o_.regularisationWeight;
    int row = 0, k = 0;
    for (int i = 0; i + 1 < N; ++i)
      for (int d = 0; d < 3; ++d, ++row) {
        e.residuals[row] = wv * (x[3 * (i + 1) + d] - x[3 * i + d]);
        e.residualJacobian[k++] = -wv;
        e.residualJacobian[k++] = wv;
      }
    for (int i = 1; i + 1 < N; ++i)
      for (int d = 0; d < 3; ++d, ++row) {
        e.residuals[row] = wa * (x[3 * (i - 1) + d] - 2.0 * x[3 * i + d] + x[3 * (i + 1) + d]);
        e.residualJacobian[k++] = wa;
        e.residualJacobian[k++] = -2.0 * wa;
        e.residualJacobian[k++] = wa;
      }
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d line = straight(i);
      for (int d = 0; d < 3; ++d, ++row) {
        e.residuals[row] = wr * (x[3 * i + d] - line[d]);
        e.residualJacobian[k++] = wr;
      }
    }
    if (o_.withGrasp)
      for (int d = 0; d < 3; ++d, ++row) {
        e.residuals[row] = o_.graspWeight * x[graspIndex_ + d];
        e.residualJacobian[k++] = o_.graspWeight;
      }

    for (int d = 0; d < 3; ++d) {
      e.equalities[d] = x[d] - a_[d];
      e.equalities[3 + d] = x[3 * (N - 1) + d] - b_[d];
      e.equalityJacobian[d] = 1.0;
      e.equalityJacobian[3 + d] = 1.0;
    }

    k = 0;
    const Eigen::Vector3d offset =
        o_.withGrasp ? Eigen::Vector3d(x.segment<3>(graspIndex_)) : Eigen::Vector3d::Zero();
    for (std::size_t r = 0; r < constrained_.size(); ++r) {
      const auto [c, i] = constrained_[r];
      const Eigen::Vector3d diff = x.segment<3>(3 * i) + offset - centers_[c];
      const double distance = diff.norm();
      e.inequalities[r] = radii_[c] - distance;
      const Eigen::Vector3d grad =
          distance > 1e-12 ? Eigen::Vector3d(-diff / distance) : Eigen::Vector3d::Zero();
      for (int d = 0; d < 3; ++d) e.inequalityJacobian[k++] = grad[d];
      if (o_.withGrasp)
        for (int d = 0; d < 3; ++d) e.inequalityJacobian[k++] = grad[d];
    }
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d straight(int i) const {
    return a_ + (b_ - a_) * (static_cast<double>(i) / (o_.numPoints - 1));
  }
  struct Constrained {
    int obstacle, point;
  };
  PathProblemOptions o_;
  NlpStructure s_;
  NlpBounds bounds_;
  Eigen::Vector3d a_, b_;
  std::vector<Eigen::Vector3d> centers_;
  std::vector<double> radii_;
  std::vector<Constrained> constrained_;
  int graspIndex_ = 0;
};

}  // namespace baustelle::test
