// evaluate() of the KOMO problems does not allocate after its first call (DESIGN.md 9, STYLE.md:
// hot paths allocation-free). Counts malloc calls by interposing glibc's malloc; not under the
// sanitizers, which interpose it themselves.

#include <atomic>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "komo/bounds.hpp"
#include "komo/initialisation.hpp"

#include "testing/count_allocations.hpp"

#if defined(BAUSTELLE_COUNT_ALLOCATIONS)
#define BAUSTELLE_KOMO_COUNT_MALLOC 1
#else
#define BAUSTELLE_KOMO_COUNT_MALLOC 0
#endif

namespace baustelle::komo {
namespace {

long mallocsDuring(KomoProblem& problem, const Eigen::VectorXd& x) {
  NlpEvaluation e;
  e.resize(problem.structure());
  problem.evaluate(x, e);  // warm-up
  baustelle::testing::allocations = 0;
  baustelle::testing::counting = true;
  for (int i = 0; i < 3; ++i) problem.evaluate(x, e);
  baustelle::testing::counting = false;
  return baustelle::testing::allocations.load();
}

TEST(Allocation, EvaluateDoesNotAllocate) {
  if (!BAUSTELLE_KOMO_COUNT_MALLOC) GTEST_SKIP() << "malloc is the sanitizer's here";
  const auto& w = test::pavilion();
  const int part = w.design.indexOf("P201");
  const Scene scene = test::sceneFor(w, {part}, test::neighboursBelow(w.design, part));
  const Skeleton skeleton = sequentialSkeleton({part});
  const StartState start = siteStartState(w.layout);
  KomoProblem pose(scene, skeleton, start, ProblemKind::kPose);
  EXPECT_EQ(mallocsDuring(pose, initialisePose(pose)), 0);
  KomoProblem seq(scene, skeleton, start, ProblemKind::kSequence);
  const Eigen::VectorXd xs = initialiseSequence(seq);
  EXPECT_EQ(mallocsDuring(seq, xs), 0);
  KomoProblem full(scene, skeleton, start, ProblemKind::kFull);
  EXPECT_EQ(mallocsDuring(full, initialiseFull(full, extractSolution(seq, xs))), 0);
  // The counter works: an allocation is seen.
  baustelle::testing::allocations = 0;
  baustelle::testing::counting = true;
  std::vector<double>* v = new std::vector<double>(100);
  baustelle::testing::counting = false;
  delete v;
  EXPECT_GE(baustelle::testing::allocations.load(), 1);
}

}  // namespace
}  // namespace baustelle::komo
