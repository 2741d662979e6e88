// Both solvers against reference optima (Hock-Schittkowski, analytic KKT solutions) and against
// each other (same problem, same result struct).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "optim/augmented_lagrangian.hpp"
#include "optim/ipopt_solver.hpp"
#include "optim/test/path_problem.hpp"
#include "optim/test/test_problems.hpp"

namespace baustelle {
namespace {

using test::startAt;

struct Both {
  NlpResult ours, ipopt;
};

Both solveBoth(NlpProblem& problem, const Eigen::VectorXd& x0,
               AugmentedLagrangianOptions alOptions = {}, IpoptOptions ipOptions = {}) {
  AugmentedLagrangianSolver al(alOptions);
  IpoptSolver ip(ipOptions);
  return {al.solve(problem, startAt(x0)), ip.solve(problem, startAt(x0))};
}

void expectSolved(const NlpResult& r, const char* who) {
  EXPECT_EQ(r.status, NlpStatus::kConverged) << who << ": " << toString(r.status);
  EXPECT_TRUE(r.feasible) << who << " violation " << r.maxViolation;
  EXPECT_LE(r.maxViolation, 1e-6) << who;
}

TEST(Solvers, Hs71MatchesKnownOptimumAndMultipliers) {
  DenseNlpProblem p = test::hs71();
  ASSERT_LT(maxJacobianError(p, Eigen::Vector4d(1.5, 4.0, 3.5, 1.5)), 1e-6);
  const Both r = solveBoth(p, Eigen::Vector4d(1, 5, 5, 1));
  const Eigen::Vector4d xStar(1.0, 4.7429994, 3.8211503, 1.3794082);
  for (const NlpResult* res : {&r.ours, &r.ipopt}) {
    const char* who = res == &r.ours ? "ours" : "ipopt";
    expectSolved(*res, who);
    EXPECT_NEAR(res->cost, 17.0140173, 1e-5) << who;
    EXPECT_LT((res->x - xStar).cwiseAbs().maxCoeff(), 1e-5) << who << " x=" << res->x.transpose();
    // Stationarity of L = f + kappa h + lambda g + nu^T x holds with these multipliers (the
    // Ipopt documentation lists 0.161469, 0.552294 and z_L1 = 1.08787 for this optimum).
    EXPECT_NEAR(res->equalityMultipliers[0], 0.161469, 1e-4) << who;
    EXPECT_NEAR(res->inequalityMultipliers[0], 0.552294, 1e-4) << who;
    EXPECT_NEAR(res->boundMultipliers[0], -1.087871, 1e-4) << who;
  }
  EXPECT_GT(r.ours.outerIterations, 1);
}

TEST(Solvers, Hs21ActiveLowerBoundInactiveInequality) {
  DenseNlpProblem p = test::hs21();
  const Both r = solveBoth(p, Eigen::Vector2d(-1.0, -1.0));  // outside the box: projected
  for (const NlpResult* res : {&r.ours, &r.ipopt}) {
    const char* who = res == &r.ours ? "ours" : "ipopt";
    expectSolved(*res, who);
    EXPECT_NEAR(res->cost, 0.04, 1e-7) << who;
    EXPECT_NEAR(res->x[0], 2.0, 1e-7) << who;
    EXPECT_NEAR(res->x[1], 0.0, 1e-5) << who;
    EXPECT_NEAR(res->inequalityMultipliers[0], 0.0, 1e-6) << who;
    EXPECT_NEAR(res->boundMultipliers[0], -0.04, 1e-5) << who;
  }
  EXPECT_GE(r.ours.x[0], 2.0);  // bounds hold exactly for ours
}

TEST(Solvers, Hs35BoundsAndActiveInequality) {
  DenseNlpProblem p = test::hs35();
  const double offset = test::hs35Data().offset;
  IpoptOptions gn;
  gn.hessian = IpoptHessian::kGaussNewton;  // exact here: linear residuals and constraints
  const Both r = solveBoth(p, Eigen::Vector3d(0.5, 0.5, 0.5), {}, gn);
  const Eigen::Vector3d xStar(4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0);
  for (const NlpResult* res : {&r.ours, &r.ipopt}) {
    const char* who = res == &r.ours ? "ours" : "ipopt";
    expectSolved(*res, who);
    EXPECT_NEAR(res->cost + offset, 1.0 / 9.0, 1e-7) << who;
    EXPECT_LT((res->x - xStar).cwiseAbs().maxCoeff(), 1e-5) << who;
    EXPECT_NEAR(res->inequalityMultipliers[0], 2.0 / 9.0, 1e-5) << who;
    EXPECT_GE(res->x.minCoeff(), 0.0) << who;
  }
}

TEST(Solvers, RosenbrockUnconstrained) {
  DenseNlpProblem p = test::rosenbrock();
  const Both r = solveBoth(p, Eigen::Vector2d(-1.2, 1.0));
  for (const NlpResult* res : {&r.ours, &r.ipopt}) {
    const char* who = res == &r.ours ? "ours" : "ipopt";
    expectSolved(*res, who);
    EXPECT_LT((res->x - Eigen::Vector2d(1, 1)).norm(), 1e-6) << who;
    EXPECT_LT(res->cost, 1e-12) << who;
  }
  EXPECT_EQ(r.ours.outerIterations, 1);
}

// min |A x - b|^2 s.t. C x = d has the KKT system [2 A^T A, C^T; C, 0] [x; kappa] = [2 A^T b; d].
TEST(Solvers, EqualityConstrainedLeastSquaresMatchesKkt) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const int n = 6, nr = 9, nh = 2;
  const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(nr, n, [&] { return normal(rng); });
  const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(nr, [&] { return normal(rng); });
  const Eigen::MatrixXd C = Eigen::MatrixXd::NullaryExpr(nh, n, [&] { return normal(rng); });
  const Eigen::VectorXd d = Eigen::VectorXd::NullaryExpr(nh, [&] { return normal(rng); });
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + nh, n + nh);
  K.topLeftCorner(n, n) = 2.0 * A.transpose() * A;
  K.topRightCorner(n, nh) = C.transpose();
  K.bottomLeftCorner(nh, n) = C;
  Eigen::VectorXd rhs(n + nh);
  rhs << 2.0 * A.transpose() * b, d;
  const Eigen::VectorXd kkt = K.fullPivLu().solve(rhs);

  DenseNlpProblem p(n);
  p.setResiduals(nr, [&](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r = A * x - b;
    J = A;
  });
  p.setEqualities(nh, [&](const Eigen::VectorXd& x, Eigen::VectorXd& h, Eigen::MatrixXd& J) {
    h = C * x - d;
    J = C;
  });
  IpoptOptions gn;
  gn.hessian = IpoptHessian::kGaussNewton;
  const Both r = solveBoth(p, Eigen::VectorXd::Zero(n), {}, gn);
  for (const NlpResult* res : {&r.ours, &r.ipopt}) {
    const char* who = res == &r.ours ? "ours" : "ipopt";
    expectSolved(*res, who);
    EXPECT_LT((res->x - kkt.head(n)).cwiseAbs().maxCoeff(), 1e-6) << who;
    EXPECT_LT((res->equalityMultipliers - kkt.tail(nh)).cwiseAbs().maxCoeff(), 1e-5) << who;
  }
}

// x = 0 and x = 1 cannot both hold: the least violation is 0.5 at x = 0.5.
TEST(Solvers, ContradictoryEqualitiesReportedInfeasible) {
  DenseNlpProblem p(2);
  p.setResiduals(2, [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r = 0.1 * x;
    J = 0.1 * Eigen::Matrix2d::Identity();
  });
  p.setEqualities(2, [](const Eigen::VectorXd& x, Eigen::VectorXd& h, Eigen::MatrixXd& J) {
    h << x[0], x[0] - 1.0;
    J << 1.0, 0.0, 1.0, 0.0;
  });
  const Both r = solveBoth(p, Eigen::Vector2d(3.0, 1.0));
  EXPECT_EQ(r.ours.status, NlpStatus::kInfeasible) << toString(r.ours.status);
  EXPECT_FALSE(r.ours.feasible);
  EXPECT_NEAR(r.ours.maxViolation, 0.5, 1e-6);
  EXPECT_NEAR(r.ours.x[0], 0.5, 1e-6);
  EXPECT_FALSE(r.ipopt.feasible);
  EXPECT_NE(r.ipopt.status, NlpStatus::kConverged);
  EXPECT_GE(r.ipopt.maxViolation, 0.5 - 1e-9);
}

// x^2 + y^2 <= 1 and x >= 2: max(x^2 - 1, 2 - x) >= 0.6972 (at x = (sqrt(13) - 1) / 2).
TEST(Solvers, DisjointInequalitiesReportedInfeasible) {
  DenseNlpProblem p(2);
  p.setResiduals(2, [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r = 0.1 * x;
    J = 0.1 * Eigen::Matrix2d::Identity();
  });
  p.setInequalities(2, [](const Eigen::VectorXd& x, Eigen::VectorXd& g, Eigen::MatrixXd& J) {
    g << x.squaredNorm() - 1.0, 2.0 - x[0];
    J << 2.0 * x[0], 2.0 * x[1], -1.0, 0.0;
  });
  const double lowest = 2.0 - (std::sqrt(13.0) - 1.0) / 2.0;
  const Both r = solveBoth(p, Eigen::Vector2d(0.0, 0.5));
  for (const NlpResult* res : {&r.ours, &r.ipopt}) {
    const char* who = res == &r.ours ? "ours" : "ipopt";
    EXPECT_FALSE(res->feasible) << who;
    EXPECT_NE(res->status, NlpStatus::kConverged) << who;
    EXPECT_GE(res->maxViolation, lowest - 1e-9) << who;
    EXPECT_LT(res->maxViolation, 1.5) << who << " should end near the least violation";
  }
  EXPECT_EQ(r.ours.status, NlpStatus::kInfeasible);
}

void expectSamePathOptimum(const test::PathProblemOptions& options) {
  test::PathProblem p(options);
  const Eigen::VectorXd x0 = p.initialGuess();
  ASSERT_LT(maxJacobianError(p, x0 + Eigen::VectorXd::Constant(x0.size(), 0.01), 1e-6), 1e-4);
  IpoptOptions gn;  // L-BFGS needs thousands of iterations on this stiff path
  gn.hessian = IpoptHessian::kGaussNewton;
  const Both r = solveBoth(p, x0, {}, gn);
  expectSolved(r.ours, "ours");
  expectSolved(r.ipopt, "ipopt");
  EXPECT_NEAR(r.ours.cost, r.ipopt.cost, 1e-5 * r.ipopt.cost);
  EXPECT_LT((r.ours.x - r.ipopt.x).cwiseAbs().maxCoeff(), 1e-3);
  // The obstacle really bends the path: some inequality is active.
  EXPECT_GT(r.ours.inequalityMultipliers.maxCoeff(), 1e-3);
  const NlpBounds b = p.bounds();
  EXPECT_TRUE((r.ours.x.array() >= b.lower.array()).all());
  EXPECT_TRUE((r.ours.x.array() <= b.upper.array()).all());
}

TEST(Solvers, BandedPathAroundSphereMatchesIpopt) {
  test::PathProblemOptions o;
  o.numPoints = 100;
  expectSamePathOptimum(o);
}

TEST(Solvers, PathWithSharedGraspColumnsMatchesIpopt) {
  test::PathProblemOptions o;
  o.numPoints = 60;
  o.numObstacles = 2;
  o.withGrasp = true;
  expectSamePathOptimum(o);
}

}  // namespace
}  // namespace baustelle
