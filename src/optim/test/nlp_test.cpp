// The NLP interface helpers: dense adapter pattern order, the finite-difference Jacobian check.
#include "optim/nlp.hpp"

#include <gtest/gtest.h>

#include "optim/test/path_problem.hpp"
#include "optim/test/test_problems.hpp"

namespace baustelle {
namespace {

TEST(DenseNlpProblem, WritesJacobianValuesInRowMajorPatternOrder) {
  DenseNlpProblem p(3);
  p.setEqualities(2, [](const Eigen::VectorXd& x, Eigen::VectorXd& h, Eigen::MatrixXd& J) {
    h << x[0] * x[1], x[2];
    J << x[1], x[0], 0.0, 0.0, 0.0, 1.0;
  });
  const NlpStructure& s = p.structure();
  ASSERT_EQ(s.equalityJacobian.size(), 6);
  NlpEvaluation e;
  e.resize(s);
  p.evaluate(Eigen::Vector3d(2.0, 3.0, 4.0), e);
  checkEvaluation(s, e);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(s.equalityJacobian.rows[k], k / 3);
    EXPECT_EQ(s.equalityJacobian.cols[k], k % 3);
  }
  EXPECT_EQ(e.equalityJacobian[0], 3.0);
  EXPECT_EQ(e.equalityJacobian[1], 2.0);
  EXPECT_EQ(e.equalityJacobian[5], 1.0);
  EXPECT_EQ(maxEqualityViolation(e), 6.0);
}

TEST(MaxJacobianError, AcceptsAnalyticJacobiansAndFlagsWrongOrMissingEntries) {
  DenseNlpProblem hs71 = test::hs71();
  EXPECT_LT(maxJacobianError(hs71, Eigen::Vector4d(1.2, 4.5, 3.9, 1.4)), 1e-6);
  test::PathProblemOptions o;
  o.withGrasp = true;
  o.numPoints = 12;
  test::PathProblem path(o);
  EXPECT_LT(maxJacobianError(path, (path.initialGuess().array() + 0.05).matrix()), 1e-5);

  DenseNlpProblem wrong(2);  // d/dx1 of x0 * x1 is x0, not 2 x0
  wrong.setResiduals(1, [](const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    r[0] = x[0] * x[1];
    J << x[1], 2.0 * x[0];
  });
  EXPECT_NEAR(maxJacobianError(wrong, Eigen::Vector2d(1.5, 2.0)), 1.5, 1e-6);

  // A problem whose pattern omits an entry that is nonzero.
  class Missing final : public NlpProblem {
   public:
    Missing() {
      s_.numVariables = 2;
      s_.numInequalities = 1;
      s_.inequalityJacobian.add(0, 0);
    }
    const NlpStructure& structure() const override { return s_; }
    void evaluate(const Eigen::VectorXd& x, NlpEvaluation& e) override {
      e.inequalities[0] = x[0] + 3.0 * x[1];
      e.inequalityJacobian[0] = 1.0;
    }

   private:
    NlpStructure s_;
  } missing;
  EXPECT_NEAR(maxJacobianError(missing, Eigen::Vector2d(0.3, 0.4)), 3.0, 1e-6);
}

TEST(WarmStartFrom, CarriesPointMultipliersAndPenalty) {
  NlpResult r;
  r.x = Eigen::Vector2d(1, 2);
  r.equalityMultipliers = Eigen::Vector2d(3, 4);
  r.inequalityMultipliers = Eigen::VectorXd::Constant(1, 5.0);
  r.boundMultipliers = Eigen::Vector2d(-1, 0);
  r.penalty = 100.0;
  EXPECT_EQ(warmStartFrom(r).penalty, 0.0);
  const NlpStart s = warmStartFrom(r, true);
  EXPECT_EQ(s.x, r.x);
  EXPECT_EQ(s.equalityMultipliers, r.equalityMultipliers);
  EXPECT_EQ(s.inequalityMultipliers, r.inequalityMultipliers);
  EXPECT_EQ(s.boundMultipliers, r.boundMultipliers);
  EXPECT_EQ(s.penalty, 100.0);
}

}  // namespace
}  // namespace baustelle
