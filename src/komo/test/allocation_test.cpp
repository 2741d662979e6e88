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

#if defined(__SANITIZE_ADDRESS__)
#define BAUSTELLE_KOMO_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BAUSTELLE_KOMO_COUNT_MALLOC 0
#endif
#endif
#ifndef BAUSTELLE_KOMO_COUNT_MALLOC
#define BAUSTELLE_KOMO_COUNT_MALLOC 1
#endif

namespace {
std::atomic<long> g_mallocs{0};
std::atomic<bool> g_counting{false};
}  // namespace

#if BAUSTELLE_KOMO_COUNT_MALLOC
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
  return __libc_realloc(p, n);
}
#endif

namespace baustelle::komo {
namespace {

long mallocsDuring(KomoProblem& problem, const Eigen::VectorXd& x) {
  NlpEvaluation e;
  e.resize(problem.structure());
  problem.evaluate(x, e);  // warm-up
  g_mallocs = 0;
  g_counting = true;
  for (int i = 0; i < 3; ++i) problem.evaluate(x, e);
  g_counting = false;
  return g_mallocs.load();
}

TEST(Allocation, EvaluateDoesNotAllocate) {
  if (!BAUSTELLE_KOMO_COUNT_MALLOC) GTEST_SKIP() << "malloc is the sanitizer's here";
  const auto& w = test::pavilion();
  const int part = w.design.indexOf("P201");
  const Scene scene = test::sceneFor(w, {part}, test::neighboursBelow(w.design, part));
  const Skeleton skeleton = sequentialSkeleton({part});
  const StartState start = siteStartState(w.layout);
  KomoProblem pose(scene, skeleton, start, BoundKind::kPose);
  EXPECT_EQ(mallocsDuring(pose, initialisePose(pose)), 0);
  KomoProblem seq(scene, skeleton, start, BoundKind::kSequence);
  const Eigen::VectorXd xs = initialiseSequence(seq);
  EXPECT_EQ(mallocsDuring(seq, xs), 0);
  KomoProblem full(scene, skeleton, start, BoundKind::kFull);
  EXPECT_EQ(mallocsDuring(full, initialiseFull(full, extractSolution(seq, xs))), 0);
  // The counter works: an allocation is seen.
  g_mallocs = 0;
  g_counting = true;
  std::vector<double>* v = new std::vector<double>(100);
  g_counting = false;
  delete v;
  EXPECT_GE(g_mallocs.load(), 1);
}

}  // namespace
}  // namespace baustelle::komo
