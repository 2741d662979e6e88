// Behaviour of AugmentedLagrangianSolver beyond reaching optima: bounds at every iterate, warm
// starts, determinism, re-analysis on a changed pattern, budgets, the contract assertions and an
// allocation-free inner loop.
#include "optim/augmented_lagrangian.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <vector>

#include "optim/ipopt_solver.hpp"
#include "optim/sparse_linear_algebra.hpp"
#include "optim/test/path_problem.hpp"
#include "optim/test/test_problems.hpp"

// Counting allocations: glibc lets a program replace malloc and friends. Not under ASan, which
// owns the allocator.
#include "testing/count_allocations.hpp"

namespace baustelle {
namespace {

using test::startAt;

/// Wraps a problem and records whether every evaluated x was inside the bounds.
class BoundsWatcher final : public NlpProblem {
 public:
  explicit BoundsWatcher(NlpProblem& inner) : inner_(inner), bounds_(inner.bounds()) {}
  const NlpStructure& structure() const override { return inner_.structure(); }
  NlpBounds bounds() const override { return bounds_; }
  void evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) override {
    ++evaluations;
    if ((x.array() < bounds_.lower.array()).any() || (x.array() > bounds_.upper.array()).any())
      ++outside;
    inner_.evaluate(x, out);
  }
  int evaluations = 0, outside = 0;

 private:
  NlpProblem& inner_;
  NlpBounds bounds_;
};

TEST(AugmentedLagrangian, EveryIterateStaysInsideTheBounds) {
  DenseNlpProblem hs71 = test::hs71();  // sqrt(f) is only defined inside the box
  BoundsWatcher watched(hs71);
  AugmentedLagrangianSolver solver;
  const NlpResult r = solver.solve(watched, startAt(Eigen::Vector4d(1, 5, 5, 1)));
  EXPECT_TRUE(r.feasible);
  EXPECT_EQ(r.evaluations, watched.evaluations);
  EXPECT_EQ(watched.outside, 0);

  test::PathProblemOptions o;
  o.numPoints = 50;
  test::PathProblem path(o);
  BoundsWatcher watchedPath(path);
  const NlpResult rp = solver.solve(watchedPath, startAt(path.initialGuess()));
  EXPECT_TRUE(rp.feasible);
  EXPECT_EQ(watchedPath.outside, 0);
  // The floor bound is active somewhere and carries a (negative: lower) multiplier.
  EXPECT_LT(rp.boundMultipliers.minCoeff(), -1e-3);
}

TEST(AugmentedLagrangian, WarmStartFromTheSolutionConvergesImmediately) {
  test::PathProblemOptions o;
  o.numPoints = 60;
  o.numObstacles = 2;
  o.withGrasp = true;
  test::PathProblem p(o);
  AugmentedLagrangianSolver solver;
  const NlpResult cold = solver.solve(p, startAt(p.initialGuess()));
  ASSERT_TRUE(cold.feasible);
  const NlpResult warm = solver.solve(p, warmStartFrom(cold));
  EXPECT_EQ(warm.status, NlpStatus::kConverged);
  EXPECT_LE(warm.outerIterations, 2);
  EXPECT_LT(warm.innerIterations, cold.innerIterations / 4);
  EXPECT_LT((warm.x - cold.x).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-6 * cold.cost);
}

TEST(AugmentedLagrangian, IsDeterministicAndReanalysesAChangedPattern) {
  test::PathProblemOptions small, large;
  small.numPoints = 30;
  large.numPoints = 45;
  large.withGrasp = true;
  test::PathProblem a(small), b(large);
  AugmentedLagrangianSolver reused;
  const NlpResult a1 = reused.solve(a, startAt(a.initialGuess()));
  const int fillA = reused.factorNonZeros();
  const NlpResult b1 = reused.solve(b, startAt(b.initialGuess()));
  const NlpResult a2 = reused.solve(a, startAt(a.initialGuess()));
  EXPECT_EQ(reused.factorNonZeros(), fillA);
  AugmentedLagrangianSolver fresh;
  const NlpResult b2 = fresh.solve(b, startAt(b.initialGuess()));
  EXPECT_TRUE(a1.feasible && b1.feasible);
  // Bitwise: same arithmetic in the same order, whatever was solved before.
  EXPECT_EQ(a1.x, a2.x);
  EXPECT_EQ(b1.x, b2.x);
  EXPECT_EQ(a1.innerIterations, a2.innerIterations);
}

TEST(AugmentedLagrangian, TimeBudgetStopsWithTheCurrentIterate) {
  test::PathProblem p;
  AugmentedLagrangianOptions o;
  o.timeBudget = 0.0;
  AugmentedLagrangianSolver solver(o);
  const NlpResult r = solver.solve(p, startAt(p.initialGuess()));
  EXPECT_EQ(r.status, NlpStatus::kTimeLimit);
  EXPECT_FALSE(r.feasible);  // the straight line cuts the sphere
  EXPECT_GT(r.maxViolation, 0.1);
  EXPECT_EQ(r.x.size(), p.dimension());
}

TEST(AugmentedLagrangian, ReportsProgressAfterEveryOuterIteration) {
  DenseNlpProblem p = test::hs71();
  AugmentedLagrangianOptions o;
  std::vector<AugmentedLagrangianProgress> log;
  o.onOuterIteration = [&](const AugmentedLagrangianProgress& g) { log.push_back(g); };
  AugmentedLagrangianSolver solver(o);
  const NlpResult r = solver.solve(p, startAt(Eigen::Vector4d(1, 5, 5, 1)));
  ASSERT_EQ(static_cast<int>(log.size()), r.outerIterations);
  for (std::size_t k = 1; k < log.size(); ++k) {
    EXPECT_EQ(log[k].outerIteration, log[k - 1].outerIteration + 1);
    EXPECT_GE(log[k].innerIterations, log[k - 1].innerIterations);
    EXPECT_GE(log[k].penalty, log[k - 1].penalty);
  }
  EXPECT_NEAR(log.back().cost, r.cost, 1e-12);
}

// Evaluate resizes a Jacobian vector: a contract violation the solvers must catch loudly.
class WrongCountProblem final : public NlpProblem {
 public:
  WrongCountProblem() {
    s_.numVariables = 2;
    s_.numResiduals = 2;
    s_.residualJacobian.addBlock(0, 2, 0, 2);
  }
  const NlpStructure& structure() const override { return s_; }
  void evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) override {
    out.residuals = x;
    out.residualJacobian = Eigen::VectorXd::Ones(3);  // the pattern declares 4
  }

 private:
  NlpStructure s_;
};

TEST(NlpContractDeathTest, JacobianValueCountMismatchAborts) {
  WrongCountProblem p;
  EXPECT_DEATH(
      {
        AugmentedLagrangianSolver solver;
        solver.solve(p, startAt(Eigen::Vector2d(1, 1)));
      },
      "left 3 values in residualJacobian but the structure declares 4");
  EXPECT_DEATH(
      {
        IpoptSolver solver;
        solver.solve(p, startAt(Eigen::Vector2d(1, 1)));
      },
      "left 3 values in residualJacobian but the structure declares 4");
}

TEST(NlpContractDeathTest, PatternEntryOutOfRangeAborts) {
  DenseNlpProblem p(2);
  p.setResiduals(1, [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r[0] = x[0];
    J(0, 0) = 1.0;
  });
  NlpStructure s = p.structure();
  s.residualJacobian.add(0, 5);
  EXPECT_DEATH(checkStructure(s), "residualJacobian entry 2 is \\(0, 5\\), outside the 1 x 2");
}

#if defined(BAUSTELLE_COUNT_ALLOCATIONS)
// After the first solve of a structure, solve() allocates a fixed number of times (bounds copy,
// result vectors) however many iterations it runs: the inner loop does not allocate.
TEST(AugmentedLagrangian, InnerLoopDoesNotAllocate) {
  test::PathProblemOptions po;
  po.numPoints = 40;
  po.withGrasp = true;
  test::PathProblem p(po);
  const NlpStart start = startAt(p.initialGuess());
  AugmentedLagrangianOptions shortRun, longRun;
  shortRun.maxOuterIterations = 1;
  shortRun.maxInnerIterations = 2;
  AugmentedLagrangianSolver solver;
  solver.solve(p, start);  // set-up
  const auto count = [&](const AugmentedLagrangianOptions& o, int& inner) {
    solver.setOptions(o);
    baustelle::testing::allocations = 0;
    baustelle::testing::counting = true;
    const NlpResult r = solver.solve(p, start);
    baustelle::testing::counting = false;
    inner = r.innerIterations;
    return baustelle::testing::allocations.load();
  };
  int innerShort = 0, innerLong = 0;
  const long allocationsShort = count(shortRun, innerShort);
  const long allocationsLong = count(longRun, innerLong);
  EXPECT_GT(innerLong, innerShort + 10);
  EXPECT_EQ(allocationsShort, allocationsLong);
  EXPECT_LE(allocationsLong, 12);
}

// The path problem's normal matrix stays on the sparse kernel (AMD order); the bordered-band
// kernel's factorize and solve are checked here, where the allocation counter lives.
TEST(SparseLdlt, BorderedBandFactorizeAndSolveDoNotAllocate) {
  const int m = 45, k = 5, n = m + k;
  // Upper triangle, CSC: a band of half-bandwidth 2, then k columns dense against everything;
  // diagonally dominant.
  std::vector<int> colStart{0}, rowIndex;
  std::vector<double> values;
  for (int j = 0; j < n; ++j) {
    for (int i = j < m ? std::max(0, j - 2) : 0; i <= j; ++i) {
      rowIndex.push_back(i);
      values.push_back(i == j ? 2.0 * n : 0.1 + 0.01 * ((i + j) % 7));
    }
    colStart.push_back(static_cast<int>(rowIndex.size()));
  }
  SparseLdlt ldlt;
  ldlt.analyze(n, colStart, rowIndex, LdltKernel::kBanded);
  ASSERT_TRUE(ldlt.isBanded());
  ASSERT_EQ(ldlt.borderSize(), k);
  Eigen::VectorXd x = Eigen::VectorXd::Ones(n);
  baustelle::testing::allocations = 0;
  baustelle::testing::counting = true;
  const bool ok = ldlt.factorize(values);
  ldlt.solveInPlace(x);
  values[0] = -1.0;
  const bool rejected = !ldlt.factorize(values);
  baustelle::testing::counting = false;
  EXPECT_TRUE(ok);
  EXPECT_TRUE(rejected);
  EXPECT_EQ(baustelle::testing::allocations.load(), 0);
}
#endif

}  // namespace
}  // namespace baustelle
