// The planner's units: velocity retiming, the epsilon rule and the ranking, the horizon, the
// failure memory, the retry budgets, the walk of the hierarchy (with fake bounds), the
// statistics, and the options' JSON.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "core/error.hpp"
#include "komo/bounds.hpp"
#include "logic/pddl_parser.hpp"
#include "motion/rrt.hpp"
#include "planner/candidates.hpp"
#include "planner/failure_memory.hpp"
#include "planner/hierarchy.hpp"
#include "planner/horizon.hpp"
#include "planner/options.hpp"
#include "planner/plan_records.hpp"
#include "planner/statistics.hpp"

namespace baustelle::planner {
namespace {

// One robot, one joint, two phases of 4 slices of 0.5 s: the first phase turns the joint by
// 2 rad (4 rad/s at the nominal timing), the second by 0.1 rad.
TEST(Retime, StretchesOnlyTheFastPhaseToTheLimit) {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> q;
  for (int s = 0; s <= 8; ++s) {
    times.push_back(0.5 * s);
    const double v = s <= 4 ? 0.5 * s : 2.0 + 0.025 * (s - 4);
    q.push_back(Eigen::VectorXd::Constant(1, v));
  }
  const double limit = 1.0, margin = 0.05;
  const std::vector<double> out =
      retimeToVelocityLimits(times, 4, {q}, {Eigen::VectorXd::Constant(1, limit)}, margin);
  ASSERT_EQ(out.size(), times.size());
  EXPECT_DOUBLE_EQ(out[0], 0.0);
  double fastest = 0;
  for (int s = 0; s < 8; ++s) {
    ASSERT_GT(out[s + 1], out[s]);
    fastest = std::max(fastest, std::abs(q[s + 1][0] - q[s][0]) / (out[s + 1] - out[s]));
  }
  // Phase 1 at exactly (1 - margin) of the limit: 2 rad / 0.95 rad/s.
  EXPECT_NEAR(out[4], 2.0 / (limit * (1 - margin)), 1e-12);
  EXPECT_NEAR(fastest, limit * (1 - margin), 1e-12);
  // Phase 2 was slow enough: its 2 s are kept.
  EXPECT_NEAR(out[8] - out[4], 2.0, 1e-12);
}

TEST(Retime, InfiniteLimitsKeepTheTiming) {
  const std::vector<double> times = {0, 1, 2};
  const std::vector<Eigen::VectorXd> q = {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1) * 50,
                                          Eigen::VectorXd::Ones(1) * 100};
  const Eigen::VectorXd inf = Eigen::VectorXd::Constant(1, INFINITY);
  EXPECT_EQ(retimeToVelocityLimits(times, 2, {q}, {inf}), times);
}

/// Candidates with the given psi values, in breadth-first order.
std::vector<Candidate> withPsi(const std::vector<double>& psi) {
  std::vector<Candidate> out;
  for (std::size_t i = 0; i < psi.size(); ++i) {
    Candidate c;
    c.psi = psi[i];
    c.order = static_cast<int>(i);
    c.parts = {static_cast<int>(i)};
    out.push_back(c);
  }
  return out;
}

std::vector<int> orders(const std::vector<Candidate>& all) {
  std::vector<int> out;
  for (const Candidate& c : all) out.push_back(c.order);
  return out;
}

TEST(EpsilonRule, StopsAtTheFirstPrefixWhoseBestTwoAreCloseEnough) {
  // min 2 candidates, epsilon 0.5: the gap tolerated at size m is 0.5 m / 2.
  // Sizes: 2: best -1, second 0 (gap 1 > 0.5); 3: best -1, second -0.4 (0.6 <= 0.75).
  EXPECT_EQ(epsilonPrefix(withPsi({0, -1, -0.4, -5}), 2, 0.5), 3u);
  // Equal best two: the minimum size is enough.
  EXPECT_EQ(epsilonPrefix(withPsi({-2, -2, -9}), 2, 0.5), 2u);
  // Never close enough: all of them.
  EXPECT_EQ(epsilonPrefix(withPsi({0, -10, -20}), 2, 0.1), 3u);
  // Fewer candidates than the minimum: all of them.
  EXPECT_EQ(epsilonPrefix(withPsi({-1}), 4, 0.25), 1u);
  EXPECT_EQ(epsilonPrefix({}, 4, 0.25), 0u);
}

TEST(Ranking, PrefixByPsiThenTheRestWaitingPartsLast) {
  // B' = the first 3 (as above); at n_h = 1 the rest follows, by psi; a waiting candidate last.
  std::vector<Candidate> all = withPsi({0, -1, -0.4, -5, -3});
  all[1].known_failing = true;
  rankCandidates(all, 1, 2, 0.5, 6);
  EXPECT_EQ(orders(all), (std::vector<int>{2, 0, 3, 4, 1}));
  EXPECT_TRUE(all[0].in_prefix && all[1].in_prefix && !all[2].in_prefix);
  // A deferred candidate goes after the other candidates and before the waiting ones.
  all = withPsi({0, -1, -0.4, -5, -3});
  all[1].known_failing = true;
  all[2].deferred = true;
  rankCandidates(all, 1, 2, 0.5, 6);
  EXPECT_EQ(orders(all), (std::vector<int>{0, 3, 4, 2, 1}));
  // At n_h > 1 only B' is kept, at most max_candidates of it.
  all = withPsi({0, -1, -0.4, -5, -3});
  rankCandidates(all, 2, 2, 0.5, 2);
  EXPECT_EQ(orders(all), (std::vector<int>{1, 2}));
  // Ties in psi keep the breadth-first order.
  all = withPsi({-1, -1, -1});
  rankCandidates(all, 1, 3, 0.0, 6);
  EXPECT_EQ(orders(all), (std::vector<int>{0, 1, 2}));
}

// The lazy order of --stability certify against the eager one (certify every ranked candidate,
// drop the inadmissible, fewest new props first within a tier): the same candidates in the same
// order, on random cases; and one check when the best-ranked candidate needs no new prop.
TEST(CertifiedOrder, HandsOutTheEagerOrderAndCertifiesNoMoreThanNeeded) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 9);
    std::vector<Candidate> all;
    std::vector<int> props_needed(n);
    std::vector<bool> admissible(n);
    for (int i = 0; i < n; ++i) {
      Candidate c;
      c.order = i;
      c.psi = static_cast<double>(rng() % 4);  // ties on purpose
      c.known_failing = rng() % 5 == 0;
      c.deferred = rng() % 4 == 0;
      props_needed[i] = static_cast<int>(rng() % 3);
      admissible[i] = rng() % 6 != 0;
      all.push_back(c);
    }
    const auto certify = [&](Candidate& c) {
      c.new_props.assign(props_needed[c.order], 0);
      return static_cast<bool>(admissible[c.order]);
    };
    rankCandidates(all, 1, 2, 0.5, 6);
    // The reference: certify all, drop the inadmissible, fewest new props first in a tier.
    std::vector<Candidate> eager = all;
    std::erase_if(eager, [&](Candidate& c) { return !certify(c); });
    const auto tier = [](const Candidate& c) {
      return 4 * c.known_failing + 2 * c.deferred + !c.in_prefix;
    };
    std::stable_sort(eager.begin(), eager.end(), [&](const Candidate& x, const Candidate& y) {
      if (tier(x) != tier(y)) return tier(x) < tier(y);
      return x.new_props.size() < y.new_props.size();
    });
    CertifiedOrder lazy(all, certify);
    std::vector<int> handed;
    for (;;) {
      // ready() says whether next() certifies nothing (the planner's candidates ahead).
      const bool ready = lazy.ready();
      const int before = lazy.certified();
      const Candidate* c = lazy.next();
      EXPECT_EQ(ready, lazy.certified() == before) << "trial " << trial;
      if (c == nullptr) break;
      handed.push_back(c->order);
    }
    EXPECT_EQ(handed, orders(eager)) << "trial " << trial;
    EXPECT_EQ(lazy.certified(), n);
  }
  // The first ranked stands as it is: handed out after one check.
  std::vector<Candidate> all = withPsi({-3, -2, -1});
  rankCandidates(all, 1, 2, 10, 6);
  CertifiedOrder lazy(all, [](Candidate& c) { return c.new_props.empty(); });
  ASSERT_NE(lazy.next(), nullptr);
  EXPECT_EQ(lazy.certified(), 1);
}

TEST(Horizon, ShrinksOnFailureAndGrowsAfterTwoSuccesses) {
  Horizon h(3);
  EXPECT_EQ(h.next(10), 3);
  EXPECT_EQ(h.next(2), 2);  // never more than the parts left
  EXPECT_TRUE(h.failed(3));
  EXPECT_EQ(h.n_h(), 2);
  EXPECT_TRUE(h.failed(2));
  EXPECT_EQ(h.n_h(), 1);
  EXPECT_FALSE(h.failed(1));  // stuck
  std::vector<int> seen;
  for (int i = 0; i < 6; ++i) {
    h.succeeded();
    seen.push_back(h.n_h());
  }
  EXPECT_EQ(seen, (std::vector<int>{1, 2, 2, 3, 3, 3}));
  // A failure resets the successes in a row.
  Horizon g(2, 1, 0);
  g.succeeded();
  EXPECT_EQ(g.successesInRow(), 1);
  EXPECT_TRUE(g.failed(2));
  EXPECT_EQ(g.successesInRow(), 0);
  // A resumed horizon continues where it was.
  Horizon r(3, 2, 1);
  r.succeeded();
  EXPECT_EQ(r.n_h(), 3);
  EXPECT_EQ(r.successesInRow(), 0);
}

TEST(FailureMemory, TenureDoublesAndLongerCandidatesOnlyGiveAFirstReason) {
  FailureMemory m(4);
  EXPECT_FALSE(m.failedBefore(0));
  const std::vector<int> one = {0};
  m.recordFailure(one, "P_seq: a", 10);
  EXPECT_EQ(m.tenure(0), FailureMemory::kFirstTenure);
  EXPECT_EQ(m.retryAt(0), 14);
  EXPECT_TRUE(m.waiting(0, 13));
  EXPECT_FALSE(m.waiting(0, 14));
  m.recordFailure(one, "P_full: b", 14);
  EXPECT_EQ(m.tenure(0), 8);
  EXPECT_EQ(m.retryAt(0), 22);
  m.recordFailure(one, "P_full: c", 22);
  EXPECT_EQ(m.tenure(0), 16);
  EXPECT_EQ(*m.reason(0), "P_full: c");
  // A two-part candidate: a reason for parts without one, no waiting.
  const std::vector<int> two = {0, 1};
  m.recordFailure(two, "P_pose: d", 30);
  EXPECT_EQ(*m.reason(0), "P_full: c");
  EXPECT_EQ(*m.reason(1), "P_pose: d");
  EXPECT_TRUE(m.failedBefore(1));
  EXPECT_FALSE(m.waiting(1, 30));
  // Unreachable parts wait for ever, also after failing again.
  m.markUnreachable(2, "outside the reach");
  m.recordFailure(std::vector<int>{2}, "P_pose: e", 40);
  EXPECT_TRUE(m.waiting(2, 1 << 30));
}

TEST(FailureMemory, RecordsRestoreTheSameState) {
  Design d;
  for (const char* id : {"A", "B", "C"}) {
    Part p;
    p.id = id;
    d.parts.push_back(p);
  }
  FailureMemory m(3);
  m.recordFailure(std::vector<int>{2}, "P_seq: x", 5);
  m.markUnreachable(0, "reach");
  const std::vector<plan::FailureRecord> r = m.records(d);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].part, "A");
  EXPECT_EQ(r[0].retry_at, -1);
  EXPECT_EQ(r[1].part, "C");
  EXPECT_EQ(r[1].retry_at, 9);
  FailureMemory back(3);
  back.restore(r, d);
  EXPECT_EQ(back.records(d).size(), 2u);
  EXPECT_EQ(back.retryAt(2), 9);
  EXPECT_TRUE(back.waiting(0, 1 << 30));
  EXPECT_FALSE(back.failedBefore(1));
}

/// A bound that answers as told and remembers what it was asked.
class FakeBound final : public komo::Bound {
 public:
  FakeBound(BoundKind kind, bool feasible, int* calls = nullptr)
      : kind_(kind), feasible_(feasible), calls_(calls) {}
  BoundKind kind() const override { return kind_; }
  komo::BoundBudget defaultBudget() const override { return {.max_restarts = 8, .t_max = 2.0}; }
  komo::BoundVerdict solve(const komo::BoundQuery& q, const komo::BoundBudget& budget,
                           std::mt19937_64& rng) override {
    if (calls_) ++*calls_;
    previous = q.previous ? q.previous->kind : BoundKind::kStab;
    budget_seen = budget;
    komo::BoundVerdict v;
    v.kind = kind_;
    v.feasible = feasible_;
    v.reason = feasible_ ? "" : "no";
    v.cost = static_cast<double>(rng() % 1000);
    return v;
  }
  BoundKind previous = BoundKind::kStab;
  komo::BoundBudget budget_seen;

 private:
  BoundKind kind_;
  bool feasible_;
  int* calls_;
};

Hierarchy fakes(const std::vector<std::tuple<StageRole, BoundKind, bool>>& stages) {
  Hierarchy h;
  for (const auto& [role, kind, ok] : stages)
    h.push_back({role, std::make_unique<FakeBound>(kind, ok)});
  return h;
}

FakeBound& fake(Hierarchy& h, int i) { return static_cast<FakeBound&>(*h[i].bound); }

Evaluation walk(const Hierarchy& h, std::vector<BoundKind>* seen = nullptr) {
  std::mt19937_64 rng(1);
  return evaluateCandidate(
      h, komo::BoundQuery{}, [](const komo::Bound& b) { return b.defaultBudget(); }, rng,
      [&](const komo::BoundVerdict& v) {
        if (seen) seen->push_back(v.kind);
      },
      "test");
}

TEST(Hierarchy, NecessaryBoundsInOrderThenTheFirstSufficientThatSucceeds) {
  using R = StageRole;
  using K = BoundKind;
  Hierarchy h = fakes({{R::kRank, K::kStab, true},
                       {R::kNecessary, K::kPose, true},
                       {R::kNecessary, K::kSeq, true},
                       {R::kSufficient, K::kFull, false},
                       {R::kSufficient, K::kRrt, true}});
  std::vector<BoundKind> seen;
  const Evaluation e = walk(h, &seen);
  EXPECT_TRUE(e.accepted);
  EXPECT_EQ(e.verdict.kind, K::kRrt);
  // P_stab ranks and is not walked; P_full and P_RRT both start from P_seq's verdict.
  EXPECT_EQ(seen, (std::vector<BoundKind>{K::kPose, K::kSeq, K::kFull, K::kRrt}));
  EXPECT_EQ(fake(h, 2).previous, K::kPose);
  EXPECT_EQ(fake(h, 3).previous, K::kSeq);
  EXPECT_EQ(fake(h, 4).previous, K::kSeq);
}

TEST(Hierarchy, AFailedNecessaryBoundStopsTheWalkWithItsReason) {
  using R = StageRole;
  using K = BoundKind;
  Hierarchy h = fakes({{R::kNecessary, K::kPose, false}, {R::kSufficient, K::kFull, true}});
  std::vector<BoundKind> seen;
  const Evaluation e = walk(h, &seen);
  EXPECT_FALSE(e.accepted);
  EXPECT_EQ(e.reason, "P_pose: no");
  EXPECT_EQ(seen, (std::vector<BoundKind>{K::kPose}));
  // Every sufficient bound failing: all their reasons.
  Hierarchy s = fakes({{R::kSufficient, K::kFull, false}, {R::kSufficient, K::kRrt, false}});
  EXPECT_EQ(walk(s).reason, "P_full: no; P_RRT: no");
  // An ablation: without P_pose, P_seq is the first bound and sees no previous verdict.
  Hierarchy a = fakes({{R::kNecessary, K::kSeq, true}, {R::kSufficient, K::kFull, true}});
  EXPECT_TRUE(walk(a).accepted);
  EXPECT_EQ(fake(a, 0).previous, K::kStab);  // none
}

/// A bound that fails only once it is told to stop (or after 20 s), as a long solve would.
class StoppableBound final : public komo::Bound {
 public:
  explicit StoppableBound(BoundKind kind) : kind_(kind) {}
  BoundKind kind() const override { return kind_; }
  komo::BoundBudget defaultBudget() const override { return {}; }
  komo::BoundVerdict solve(const komo::BoundQuery&, const komo::BoundBudget& budget,
                           std::mt19937_64&) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!stopRequested(budget.stop) && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stopped = stopRequested(budget.stop);
    komo::BoundVerdict v;
    v.kind = kind_;
    v.reason = "stopped";
    return v;
  }
  std::atomic<bool> stopped = false;

 private:
  BoundKind kind_;
};

TEST(Hierarchy, ThreadsGiveTheVerdictsAndObservationsOfOneThread) {
  using R = StageRole;
  using K = BoundKind;
  for (const bool full_ok : {false, true}) {
    Hierarchy h = fakes({{R::kNecessary, K::kPose, true},
                         {R::kNecessary, K::kSeq, true},
                         {R::kSufficient, K::kFull, full_ok},
                         {R::kSufficient, K::kRrt, true}});
    std::vector<std::vector<BoundKind>> seen(2);
    std::vector<Evaluation> e;
    for (const int threads : {1, 2}) {
      std::mt19937_64 rng(5);
      e.push_back(evaluateCandidate(
          h, komo::BoundQuery{}, [](const komo::Bound& b) { return b.defaultBudget(); }, rng,
          [&](const komo::BoundVerdict& v) { seen[threads - 1].push_back(v.kind); }, "test",
          {.threads = threads}));
    }
    EXPECT_EQ(seen[0], seen[1]);
    EXPECT_EQ(seen[0].size(), full_ok ? 3u : 4u);  // P_RRT is seen only when P_full failed
    EXPECT_EQ(e[0].verdict.kind, e[1].verdict.kind);
    EXPECT_EQ(e[0].verdict.cost, e[1].verdict.cost);  // the same random numbers
    EXPECT_EQ(e[0].verdict.kind, full_ok ? K::kFull : K::kRrt);
  }
}

TEST(Hierarchy, ABoundBesideOneThatSucceededIsStoppedAndUnseen) {
  using R = StageRole;
  using K = BoundKind;
  Hierarchy h = fakes({{R::kNecessary, K::kPose, true}, {R::kSufficient, K::kFull, true}});
  h.push_back({R::kSufficient, std::make_unique<StoppableBound>(K::kRrt)});
  std::vector<BoundKind> seen;
  std::mt19937_64 rng(1);
  const auto start = std::chrono::steady_clock::now();
  const Evaluation e = evaluateCandidate(
      h, komo::BoundQuery{}, [](const komo::Bound& b) { return b.defaultBudget(); }, rng,
      [&](const komo::BoundVerdict& v) { seen.push_back(v.kind); }, "test", {.threads = 2});
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(10));
  EXPECT_TRUE(e.accepted);
  EXPECT_EQ(e.verdict.kind, K::kFull);
  EXPECT_EQ(seen, (std::vector<BoundKind>{K::kPose, K::kFull}));
  EXPECT_TRUE(static_cast<StoppableBound&>(*h[2].bound).stopped);
  // A speculative candidate the caller gives up stops in whatever bound it is.
  Hierarchy slow;
  slow.push_back({R::kNecessary, std::make_unique<StoppableBound>(K::kPose)});
  StopFlag give_up;
  std::jthread caller([&] {
    std::mt19937_64 r(1);
    EXPECT_FALSE(evaluateCandidate(slow, komo::BoundQuery{},
                                   [](const komo::Bound& b) { return b.defaultBudget(); }, r, {},
                                   "test", {.stop = &give_up})
                     .accepted);
  });
  give_up.request();
  caller.join();
  EXPECT_TRUE(static_cast<StoppableBound&>(*slow[0].bound).stopped);
}

TEST(Hierarchy, DefaultIsStabPoseSeqFullRrt) {
  PlannerOptions o;
  const StabilityModel empty;
  const Hierarchy h = defaultHierarchy(o, empty);
  std::vector<BoundKind> kinds;
  for (const Stage& s : h) kinds.push_back(s.bound->kind());
  EXPECT_EQ(kinds, (std::vector<BoundKind>{BoundKind::kStab, BoundKind::kPose, BoundKind::kSeq,
                                           BoundKind::kFull, BoundKind::kRrt}));
  EXPECT_EQ(rankBound(h)->kind(), BoundKind::kStab);
  o.use_rrt = false;
  EXPECT_EQ(defaultHierarchy(o, empty).size(), 4u);
}

TEST(RetryBudget, GrowsRestartsAndIterationsWithTheirSafetyNets) {
  PlannerOptions o;
  o.retry_restarts = 63;
  o.rrt_retry_iterations = 8000;
  const FakeBound pose(BoundKind::kPose, true);  // 8 restarts, t_max 2 s
  EXPECT_EQ(retryBudget(pose, false, o).max_restarts, 8);
  const komo::BoundBudget b = retryBudget(pose, true, o);
  EXPECT_EQ(b.max_restarts, 63);
  EXPECT_DOUBLE_EQ(b.t_max, 2.0 * 64 / 9);
  // A retry budget below the default keeps the default.
  o.retry_restarts = 4;
  EXPECT_EQ(retryBudget(pose, true, o).max_restarts, 8);
  // P_RRT: iterations per phase.
  const motion::RrtBound rrt(komo::BoundOptions{}, motion::RrtOptions{});  // 2000, 10 s
  const komo::BoundBudget r = retryBudget(rrt, true, o);
  EXPECT_EQ(r.max_iterations, 8000);
  EXPECT_DOUBLE_EQ(r.t_max, 40.0);
  // P_full is not scaled.
  const komo::KomoBound full(BoundKind::kFull, komo::BoundOptions{});
  EXPECT_DOUBLE_EQ(retryBudget(full, true, o).t_max, full.defaultBudget().t_max);
}

plan::Subgoal subgoal(int n_h, BoundKind used, int pose_calls, int pose_restarted, double full_s,
                      double rrt_s) {
  plan::Subgoal s;
  s.n_h = n_h;
  s.bound_used = used;
  s.attemptsOf(BoundKind::kPose) = {pose_calls, pose_calls, 0, pose_restarted, 1};
  s.attemptsOf(BoundKind::kSeq) = {1, 1, 0, 0, 1};
  s.secondsOf(BoundKind::kStab) = 0.25;
  s.secondsOf(BoundKind::kPose) = 0.5;
  s.secondsOf(BoundKind::kSeq) = 1.0;
  s.secondsOf(BoundKind::kFull) = full_s;
  s.secondsOf(BoundKind::kRrt) = rrt_s;
  s.total_seconds = 2.0 + full_s + rrt_s;
  return s;
}

TEST(Statistics, FromAHandMadePlan) {
  plan::Plan p;
  p.header.design.parts = 5;
  p.subgoals = {subgoal(1, BoundKind::kFull, 2, 1, 1.0, 0.0),
                subgoal(2, BoundKind::kRrt, 1, 0, 2.0, 4.0),
                subgoal(1, BoundKind::kFull, 1, 1, 0.5, 0.0)};
  p.placements.resize(4);
  const plan::Statistics s = statisticsOf(p);
  EXPECT_EQ(s.parts_placed, 4);
  EXPECT_EQ(s.parts_total, 5);
  EXPECT_EQ(s.subgoals, 3);
  EXPECT_EQ(s.nlp_instances, 4 + 3);  // P_pose calls + P_seq calls
  EXPECT_DOUBLE_EQ(s.nlp_restarted_percent, 100.0 * 2 / 7);
  EXPECT_EQ(s.motion_problems, 3);
  EXPECT_DOUBLE_EQ(s.rrt_percent, 100.0 / 3);
  EXPECT_EQ(s.n_h, (std::vector<int>{1, 2, 1}));
  EXPECT_DOUBLE_EQ(s.logic_stab_seconds, 0.75);
  EXPECT_DOUBLE_EQ(s.pose_seconds, 1.5);
  EXPECT_DOUBLE_EQ(s.seq_seconds, 3.0);
  EXPECT_DOUBLE_EQ(s.rrt_full_seconds, 3.5 + 4.0);
  EXPECT_DOUBLE_EQ(s.total_seconds, 6.0 + 7.5);
  EXPECT_EQ(statisticsOf(plan::Plan{}).rrt_percent, 0.0);  // no division by zero
  const std::string text = formatStatistics(s);
  EXPECT_NE(text.find("parts placed 4/5 in 3 subgoals"), std::string::npos) << text;
}

TEST(Options, JsonRoundTripAndValidation) {
  PlannerOptions o;
  o.psi = PsiKind::kStatics;
  o.n_max = 3;
  o.epsilon = 0.5;
  o.bound.komo.slices_per_phase = 10;
  const PlannerOptions back = optionsFromJson(toJson(o), "p.json");
  EXPECT_EQ(toJson(back), toJson(o));
  nlohmann::json bad = toJson(o);
  bad["n_max"] = 0;
  EXPECT_THROW(optionsFromJson(bad, "p.json"), InputError);
  bad = toJson(o);
  bad["psi"] = 3;
  EXPECT_THROW(optionsFromJson(bad, "p.json"), InputError);
  // Threads do not change the plan, so the plan does not record them.
  o.threads = 3;
  EXPECT_FALSE(toJson(o).contains("threads"));
  EXPECT_GE(PlannerOptions{}.threads, 1);
  o.threads = 0;
  EXPECT_THROW(validate(o), InputError);
}

// Issue 18: options that a plan file or the CLI may carry but no run can afford (n_t = 100000
// took 1.7 GB in 10 s), and JSON types that nlohmann would silently convert (2.5 -> 2).
TEST(Options, BoundsKeepARunFiniteAndTypesAreExact) {
  auto whereOf = [](const char* key, const nlohmann::json& value) {
    nlohmann::json j = toJson(PlannerOptions{});
    j[key] = value;
    try {
      optionsFromJson(j, "p.json");
    } catch (const InputError& e) {
      return e.where() + ": " + e.what();
    }
    return std::string("accepted");
  };
  EXPECT_NE(whereOf("n_t", 100000).find("--n-t: 100000: must be between 2 and 500"),
            std::string::npos);
  EXPECT_NE(whereOf("n_t", 2.5).find("/options/n_t: expected an integer"), std::string::npos);
  EXPECT_NE(whereOf("n_t", 1e300).find("expected an integer"), std::string::npos);
  EXPECT_NE(whereOf("n_t", "20").find("expected an integer, got string"), std::string::npos);
  EXPECT_NE(whereOf("expansions", -1).find("/options/expansions"), std::string::npos);
  EXPECT_NE(whereOf("rrt_resolution", 1e-12).find("--rrt-resolution"), std::string::npos);
  EXPECT_NE(whereOf("part_scale", 1e-320).find("--part-scale"), std::string::npos);
  EXPECT_NE(whereOf("rrt", 1).find("expected true or false"), std::string::npos);
  EXPECT_EQ(whereOf("n_t", 500), "accepted");
  // The true-size options (margins, tolerances, the insertion line) likewise.
  EXPECT_NE(whereOf("robot_margin", -0.1).find("--robot-margin: -0.1: must be in [0, 1] m"),
            std::string::npos);
  EXPECT_NE(whereOf("part_margin", 1e300).find("--part-margin"), std::string::npos);
  EXPECT_NE(whereOf("gripper_margin", "0.005").find("/options/gripper_margin: expected a number"),
            std::string::npos);
  EXPECT_NE(whereOf("contact_tolerance", 0.5).find("--contact-tolerance"), std::string::npos);
  EXPECT_NE(whereOf("insertion_distance", 3).find("--insertion-distance"), std::string::npos);
  EXPECT_NE(whereOf("insertion_slices", 2.5).find("/options/insertion_slices: expected an integer"),
            std::string::npos);
  EXPECT_NE(whereOf("insertion_slices", 20).find("--insertion-slices"), std::string::npos);
  EXPECT_NE(whereOf("insertion_slices", 1e10).find("expected an integer"), std::string::npos);
  EXPECT_NE(whereOf("min_insertion_up", 1.5).find("--min-insertion-up: 1.5: must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(whereOf("min_insertion_up", true).find("expected a number, got boolean"),
            std::string::npos);
  EXPECT_EQ(whereOf("placing_margin", 0), "accepted");
  EXPECT_EQ(whereOf("insertion_distance", 0), "accepted");
}

// A domain with an action the geometry cannot execute is refused where the action stands
// ("skeleton action 3: no part" before, without file or place).
TEST(SkeletonSource, RefusesADomainActionThePlannerCannotExecute) {
  const std::string domain_text = R"((define (domain d)
  (:requirements :strips :typing)
  (:types crane mobile - robot part)
  (:predicates (instock ?p - part) (free ?r - robot) (holds ?r - robot ?p - part)
               (lifted ?p - part) (placed ?p - part) (ground ?p - part) (neighbor ?p ?q - part))
  (:action place
    :parameters (?m - mobile ?p - part)
    :precondition (instock ?p)
    :effect (placed ?p))
  (:action teleport
    :parameters (?p - part)
    :precondition (instock ?p)
    :effect (placed ?p)))
)";
  Design design;
  Part part;
  part.id = "P0";
  design.parts.push_back(part);
  design.neighbours.resize(1);
  const logic::Domain domain = logic::parseDomain(domain_text, "teleport.pddl");
  try {
    SkeletonSource source(design, domain);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "teleport.pddl");
    EXPECT_EQ(e.where(), "line 10, column 12");
    EXPECT_NE(std::string(e.what()).find("action 'teleport' is not one the robots can execute"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace baustelle::planner
