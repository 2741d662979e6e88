#pragma once
// Small reference NLPs with known optima (Hock & Schittkowski, "Test Examples for Nonlinear
// Programming Codes", 1981), written in nlp.hpp's least-squares form.

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

#include "optim/nlp.hpp"

namespace baustelle::test {

/// The start of a solve at x (no multipliers).
inline NlpStart startAt(const Eigen::VectorXd& x) {
  NlpStart s;
  s.x = x;
  return s;
}

/// HS 71: min x1 x4 (x1 + x2 + x3) + x3  s.t.  x1 x2 x3 x4 >= 25, sum x^2 = 40, 1 <= x <= 5.
/// The objective is positive on the box, so it is the square of r = sqrt(f).
/// Optimum f* = 17.0140173 at (1, 4.7429994, 3.8211503, 1.3794082).
inline DenseNlpProblem hs71() {
  DenseNlpProblem p(4);
  p.setResiduals(1, [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    const double f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    const double root = std::sqrt(f);
    r[0] = root;
    const Eigen::Vector4d grad(x[3] * (2 * x[0] + x[1] + x[2]), x[0] * x[3], x[0] * x[3] + 1.0,
                               x[0] * (x[0] + x[1] + x[2]));
    J.row(0) = grad.transpose() / (2.0 * root);
  });
  p.setEqualities(1, [](const Eigen::VectorXd& x, Eigen::VectorXd& h, Eigen::MatrixXd& J) {
    h[0] = x.squaredNorm() - 40.0;
    J.row(0) = 2.0 * x.transpose();
  });
  p.setInequalities(1, [](const Eigen::VectorXd& x, Eigen::VectorXd& g, Eigen::MatrixXd& J) {
    g[0] = 25.0 - x.prod();
    J.row(0) << -x[1] * x[2] * x[3], -x[0] * x[2] * x[3], -x[0] * x[1] * x[3], -x[0] * x[1] * x[2];
  });
  p.setBounds(Eigen::Vector4d::Constant(1.0), Eigen::Vector4d::Constant(5.0));
  return p;
}

/// HS 21: min 0.01 x1^2 + x2^2 - 100  s.t.  10 x1 - x2 >= 10, 2 <= x1 <= 50, -50 <= x2 <= 50.
/// Residuals (0.1 x1, x2) drop the constant: optimum cost 0.04 at (2, 0), the lower bound on x1
/// active with multiplier nu_1 = -df/dx1 = -0.04, the inequality inactive.
inline DenseNlpProblem hs21() {
  DenseNlpProblem p(2);
  p.setResiduals(2, [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r << 0.1 * x[0], x[1];
    J << 0.1, 0.0, 0.0, 1.0;
  });
  p.setInequalities(1, [](const Eigen::VectorXd& x, Eigen::VectorXd& g, Eigen::MatrixXd& J) {
    g[0] = 10.0 - 10.0 * x[0] + x[1];
    J << -10.0, 1.0;
  });
  p.setBounds(Eigen::Vector2d(2.0, -50.0), Eigen::Vector2d(50.0, 50.0));
  return p;
}

/// HS 35: min 9 - 8x1 - 6x2 - 4x3 + 2x1^2 + 2x2^2 + x3^2 + 2x1x2 + 2x1x3
///        s.t. x1 + x2 + 2x3 <= 3, x >= 0.
/// f = x^T Q x - d^T x + 9 = |L^T x - c|^2 + (9 - |c|^2) with Q = L L^T, c = L^{-1} d / 2, so the
/// residuals are L^T x - c and hs35Offset() is the dropped constant. Optimum f* = 1/9 at
/// (4/3, 7/9, 4/9) with multiplier 2/9 on the inequality.
struct Hs35Data {
  Eigen::Matrix3d Lt;
  Eigen::Vector3d c;
  double offset;
};
inline Hs35Data hs35Data() {
  Eigen::Matrix3d Q;
  Q << 2, 1, 1, 1, 2, 0, 1, 0, 1;
  const Eigen::Vector3d d(8, 6, 4);
  const Eigen::LLT<Eigen::Matrix3d> llt(Q);
  const Eigen::Matrix3d L = llt.matrixL();
  const Eigen::Vector3d c = L.triangularView<Eigen::Lower>().solve(d) / 2.0;
  return {L.transpose(), c, 9.0 - c.squaredNorm()};
}
inline DenseNlpProblem hs35() {
  const Hs35Data data = hs35Data();
  DenseNlpProblem p(3);
  p.setResiduals(3, [data](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r = data.Lt * x - data.c;
    J = data.Lt;
  });
  p.setInequalities(1, [](const Eigen::VectorXd& x, Eigen::VectorXd& g, Eigen::MatrixXd& J) {
    g[0] = x[0] + x[1] + 2.0 * x[2] - 3.0;
    J << 1.0, 1.0, 2.0;
  });
  p.setBounds(Eigen::Vector3d::Zero(),
              Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()));
  return p;
}

/// Rosenbrock as least squares: r = (10 (x2 - x1^2), 1 - x1), optimum (1, 1), cost 0.
inline DenseNlpProblem rosenbrock() {
  DenseNlpProblem p(2);
  p.setResiduals(2, [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r << 10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0];
    J << -20.0 * x[0], 10.0, -1.0, 0.0;
  });
  return p;
}

}  // namespace baustelle::test
