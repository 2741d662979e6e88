// The Model/Data split of the KOMO NLP: any workspace evaluates a KomoModel to the same bits (no
// state survives an evaluation in a workspace), the objectives' rows tile each block in build
// order, and what a solve changes (fixed grasps) is the problem's, not the model's.

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "komo/features.hpp"
#include "komo/initialisation.hpp"
#include "komo/problem.hpp"

namespace baustelle::komo {
namespace {

void expectSameBits(const NlpEvaluation& a, const NlpEvaluation& b) {
  EXPECT_TRUE(a.residuals == b.residuals);
  EXPECT_TRUE(a.equalities == b.equalities);
  EXPECT_TRUE(a.inequalities == b.inequalities);
  EXPECT_TRUE(a.residualJacobian == b.residualJacobian);
  EXPECT_TRUE(a.equalityJacobian == b.equalityJacobian);
  EXPECT_TRUE(a.inequalityJacobian == b.inequalityJacobian);
}

struct OnePart {
  Scene scene;
  Skeleton skeleton;
  StartState start;
};

OnePart onePart(int part) {
  const auto& w = test::pavilion();
  return {test::sceneFor(w, {part}, test::neighboursBelow(w.design, part)),
          sequentialSkeleton({part}), siteStartState(w.layout)};
}

TEST(Model, WorkspacesOfOneModelAgreeBitForBit) {
  const OnePart p = onePart(300);
  KomoProblem seq(p.scene, p.skeleton, p.start, ProblemKind::kSequence);
  const Eigen::VectorXd xs = initialiseSequence(seq);
  KomoProblem full(p.scene, p.skeleton, p.start, ProblemKind::kFull);
  const Eigen::VectorXd x = initialiseFull(full, extractSolution(seq, xs));
  const Eigen::VectorXd x_other = x.array() + 0.01;
  const KomoModel& model = full.model();
  std::vector<Mat3> R0;
  for (int g = 0; g < full.numGrasps(); ++g) R0.push_back(full.graspNominal(g));

  NlpEvaluation e_fresh, e_reused, e_problem;
  for (NlpEvaluation* e : {&e_fresh, &e_reused, &e_problem}) e->resize(model.structure());
  KomoWorkspace fresh(model), reused(model);
  computeKinematics(model, R0, fresh, x);
  evaluateObjectives(model, fresh, x, e_fresh);
  // A workspace that evaluated another point first.
  computeKinematics(model, R0, reused, x_other);
  evaluateObjectives(model, reused, x_other, e_reused);
  computeKinematics(model, R0, reused, x);
  evaluateObjectives(model, reused, x, e_reused);
  full.evaluate(x, e_problem);
  expectSameBits(e_fresh, e_reused);
  expectSameBits(e_fresh, e_problem);
  EXPECT_GT(maxInequalityViolation(e_fresh) + costOf(e_fresh), 0.0);
}

TEST(Model, ObjectiveRowsTileEachBlockInBuildOrder) {
  const OnePart p = onePart(201);
  for (const ProblemKind kind : {ProblemKind::kPose, ProblemKind::kSequence, ProblemKind::kFull}) {
    const KomoModel model(p.scene, p.skeleton, p.start, kind);
    int next[3] = {0, 0, 0};
    for (const KomoModel::ObjectiveRows& o : model.objectiveRows()) {
      EXPECT_EQ(o.row0, next[o.block]) << o.name;
      EXPECT_GT(o.rows, 0) << o.name;
      next[o.block] += o.rows;
    }
    EXPECT_EQ(next[0], model.structure().numResiduals) << problemName(kind);
    EXPECT_EQ(next[1], model.structure().numEqualities) << problemName(kind);
    EXPECT_EQ(next[2], model.structure().numInequalities) << problemName(kind);
  }
}

TEST(Model, FixedGraspsAreTheProblemsBoundsNotTheModels) {
  const OnePart p = onePart(201);
  KomoProblem seq(p.scene, p.skeleton, p.start, ProblemKind::kSequence);
  const Eigen::VectorXd x = initialiseSequence(seq);
  seq.fixGrasps(x);
  for (int g = 0; g < seq.numGrasps(); ++g) {
    const int off = seq.graspOffset(g);
    EXPECT_TRUE(seq.bounds().lower.segment<6>(off) == x.segment<6>(off));
    EXPECT_TRUE(seq.bounds().upper.segment<6>(off) == x.segment<6>(off));
    EXPECT_LT(seq.model().bounds().lower[off + 3], seq.model().bounds().upper[off + 3]);
  }
}

}  // namespace
}  // namespace baustelle::komo
