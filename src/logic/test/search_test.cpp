#include "logic/search.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <algorithm>
#include <random>
#include <set>

#include "logic/construction.hpp"
#include "logic/pddl_parser.hpp"
#include "logic/test/construction_domain.hpp"

namespace baustelle::logic {
namespace {

using test::constructionDomain;

struct Instance {
  ConstructionSpec spec;
  GroundTask task;
  ConstructionIndex ix;
  explicit Instance(ConstructionSpec s)
      : spec(std::move(s)),
        task(groundTask(constructionDomain(), constructionProblem(spec))),
        ix(constructionIndex(task, spec)) {}
};

using Skeleton = std::vector<int>;

std::set<Skeleton> asSet(const std::vector<Skeleton>& v) { return {v.begin(), v.end()}; }

std::string describe(const GroundTask& t, const std::set<Skeleton>& s) {
  std::string out;
  for (const Skeleton& k : s) out += skeletonText(t, k) + "\n";
  return out;
}

// Chain p0 - p1 - p2 - p3.
ConstructionSpec chain(std::vector<int> ground) {
  ConstructionSpec spec;
  spec.parts = indexedPartNames(4);
  spec.ground = std::move(ground);
  spec.neighbours = {{0, 1}, {1, 2}, {2, 3}};
  return spec;
}

// Hand-derived skeleton sets. Placing a alone: P_a L_a H_a X_a (pick, liftUp, handover, place).
// Placing a then b: the crane may pick b only once it handed a over, the mobile robot may take b
// only once it placed a, so X_a goes before P_b, between P_b and L_b, or between L_b and H_b:
// three interleavings per ordered pair.
Skeleton single(const ConstructionIndex& ix, int a) {
  return {ix.pick[a], ix.lift_up[a], ix.handover[a], ix.place[a]};
}
std::set<Skeleton> pairs(const ConstructionIndex& ix, int a, int b) {
  const int Pa = ix.pick[a], La = ix.lift_up[a], Ha = ix.handover[a], Xa = ix.place[a];
  const int Pb = ix.pick[b], Lb = ix.lift_up[b], Hb = ix.handover[b], Xb = ix.place[b];
  return {{Pa, La, Ha, Xa, Pb, Lb, Hb, Xb},
          {Pa, La, Ha, Pb, Xa, Lb, Hb, Xb},
          {Pa, La, Ha, Pb, Lb, Xa, Hb, Xb}};
}

SkeletonSearchResult search(const Instance& in, const State& root, int n_h, bool prune,
                            int max_length = 0) {
  SkeletonSearchOptions o;
  o.n_h = n_h;
  o.prune = prune;
  o.max_length = max_length;
  return enumerateSkeletons(in.task, root, o);
}

TEST(SkeletonSearch, ChainWithOneGroundPart) {
  const Instance in(chain({0}));
  for (bool prune : {true, false}) {
    const auto r1 = search(in, in.task.initial, 1, prune);
    EXPECT_TRUE(r1.exhausted);
    EXPECT_EQ(asSet(r1.skeletons), (std::set<Skeleton>{single(in.ix, 0)}))
        << describe(in.task, asSet(r1.skeletons));
    const auto r2 = search(in, in.task.initial, 2, prune);
    EXPECT_TRUE(r2.exhausted);
    EXPECT_EQ(r2.skeletons.size(), 3u);
    EXPECT_EQ(asSet(r2.skeletons), pairs(in.ix, 0, 1)) << describe(in.task, asSet(r2.skeletons));
  }
}

TEST(SkeletonSearch, ChainWithGroundPartsAtBothEnds) {
  const Instance in(chain({0, 3}));
  for (bool prune : {true, false}) {
    const auto r1 = search(in, in.task.initial, 1, prune);
    EXPECT_EQ(asSet(r1.skeletons), (std::set<Skeleton>{single(in.ix, 0), single(in.ix, 3)}));
    // Ordered pairs: p0 then p1 or p3; p3 then p2 or p0. 4 pairs x 3 interleavings.
    std::set<Skeleton> want;
    for (auto [a, b] : std::vector<std::pair<int, int>>{{0, 1}, {0, 3}, {3, 2}, {3, 0}}) {
      want.merge(pairs(in.ix, a, b));
    }
    const auto r2 = search(in, in.task.initial, 2, prune);
    EXPECT_EQ(r2.skeletons.size(), 12u);
    EXPECT_EQ(asSet(r2.skeletons), want) << describe(in.task, asSet(r2.skeletons));
    EXPECT_TRUE(r2.exhausted);
  }
  // One part at a time: only the sequential interleaving of each ordered pair remains.
  SkeletonSearchOptions sequential;
  sequential.n_h = 2;
  sequential.max_open = 1;
  std::set<Skeleton> want_sequential;
  for (auto [a, b] : std::vector<std::pair<int, int>>{{0, 1}, {0, 3}, {3, 2}, {3, 0}}) {
    Skeleton k = single(in.ix, a);
    const Skeleton kb = single(in.ix, b);
    k.insert(k.end(), kb.begin(), kb.end());
    want_sequential.insert(k);
  }
  EXPECT_EQ(asSet(enumerateSkeletons(in.task, in.task.initial, sequential).skeletons),
            want_sequential);
  // Pruning never picks p1 or p2 for n_h = 1: far fewer expansions than the plain search.
  EXPECT_LT(search(in, in.task.initial, 1, true).expansions,
            search(in, in.task.initial, 1, false).expansions);
}

TEST(SkeletonSearch, NoSkeletonWhenTheMobileHoldsAnUnsupportedPart) {
  const Instance in(chain({0}));
  State s = in.task.initial;
  for (int a : {in.ix.pick[2], in.ix.lift_up[2], in.ix.handover[2]}) {
    ASSERT_TRUE(isApplicable(in.task, s, a));
    s = successor(in.task, s, a);
  }
  for (bool prune : {true, false}) {
    const auto r = search(in, s, 1, prune);
    EXPECT_TRUE(r.skeletons.empty());
    EXPECT_TRUE(r.exhausted);
  }
}

// Replays a skeleton and checks the definition: applicable throughout, exactly n_h new placed
// parts, and every handled part placed at the end.
void expectValidSkeleton(const Instance& in, const State& root, const Skeleton& k, int n_h) {
  State s = root;
  std::set<int> handled;
  for (int a : k) {
    ASSERT_TRUE(isApplicable(in.task, s, a)) << skeletonText(in.task, k);
    for (int obj : in.task.actionArgs(a)) {
      if (in.ix.partOfObject(obj) >= 0) handled.insert(in.ix.partOfObject(obj));
    }
    s = successor(in.task, s, a);
  }
  int fresh = 0;
  for (std::size_t p = 0; p < in.spec.parts.size(); ++p) {
    fresh += s.test(in.ix.placed[p]) && !root.test(in.ix.placed[p]);
  }
  EXPECT_EQ(fresh, n_h) << skeletonText(in.task, k);
  for (int p : handled) EXPECT_TRUE(s.test(in.ix.placed[p])) << skeletonText(in.task, k);
}

ConstructionSpec randomSpec(int n, std::mt19937_64& rng) {
  ConstructionSpec spec;
  spec.parts = indexedPartNames(n);
  for (int i = 0; i < n; ++i) {
    if (rng() % 3 == 0) spec.ground.push_back(i);
    for (int j = 0; j < i; ++j) {
      if (rng() % 3 == 0) spec.neighbours.emplace_back(j, i);
    }
  }
  if (spec.ground.empty()) spec.ground.push_back(static_cast<int>(rng() % n));
  return spec;
}

TEST(SkeletonSearch, PruningKeepsExactlyTheSkeletonsOfThePlainSearch) {
  std::mt19937_64 rng(2024);
  int compared = 0, nonempty = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Instance in(randomSpec(5 + trial % 3, rng));
    // Roots mid-construction, often with parts in the robots' hands: a few committed one-part
    // skeletons, then a prefix of another one; every fourth trial a raw random walk (which often
    // ends in a dead state, e.g. the mobile robot holding an unsupported part).
    State root = in.task.initial;
    if (trial % 4 == 3) {
      const int steps = static_cast<int>(rng() % 9);
      for (int i = 0; i < steps; ++i) {
        const std::vector<int> app = applicableActions(in.task, root);
        if (app.empty()) break;
        root = successor(in.task, root, app[rng() % app.size()]);
      }
    } else {
      const int commits = static_cast<int>(rng() % 3);
      for (int c = 0; c <= commits; ++c) {
        const auto r = search(in, root, 1, true);
        if (r.skeletons.empty()) break;
        const Skeleton& k = r.skeletons[rng() % r.skeletons.size()];
        const std::size_t len = c < commits ? k.size() : rng() % k.size();
        for (std::size_t i = 0; i < len; ++i) root = successor(in.task, root, k[i]);
      }
    }
    for (int n_h = 1; n_h <= 3; ++n_h) {
      const int max_length = 4 * n_h + 3;
      const auto plain = search(in, root, n_h, false, max_length);
      const auto pruned = search(in, root, n_h, true, max_length);
      ASSERT_TRUE(plain.exhausted);
      ASSERT_TRUE(pruned.exhausted);
      ASSERT_EQ(asSet(pruned.skeletons), asSet(plain.skeletons))
          << "trial " << trial << " n_h " << n_h << "\npruned:\n"
          << describe(in.task, asSet(pruned.skeletons)) << "plain:\n"
          << describe(in.task, asSet(plain.skeletons));
      EXPECT_EQ(pruned.skeletons.size(), asSet(pruned.skeletons).size());  // no duplicates
      EXPECT_LE(pruned.expansions, plain.expansions);
      for (const Skeleton& k : pruned.skeletons) expectValidSkeleton(in, root, k, n_h);
      // Breadth-first: lengths never decrease.
      for (std::size_t i = 1; i < pruned.skeletons.size(); ++i) {
        EXPECT_LE(pruned.skeletons[i - 1].size(), pruned.skeletons[i].size());
      }
      ++compared;
      nonempty += !plain.skeletons.empty();
    }
  }
  EXPECT_EQ(compared, 120);
  EXPECT_GT(nonempty, 60);  // the comparison was not vacuous
}

// Parts placeable in a state with free robots: ground parts and parts with a placed neighbour.
std::vector<int> frontier(const ConstructionSpec& spec, const std::vector<char>& placed) {
  std::vector<int> out;
  for (int p = 0; p < static_cast<int>(spec.parts.size()); ++p) {
    if (placed[p]) continue;
    bool ok = std::count(spec.ground.begin(), spec.ground.end(), p) > 0;
    for (auto [a, b] : spec.neighbours) {
      ok = ok || (a == p && placed[b]) || (b == p && placed[a]);
    }
    if (ok) out.push_back(p);
  }
  return out;
}

TEST(SkeletonSearch, CountsOnALargerDesignMatchTheCombinatorics) {
  std::mt19937_64 rng(99);
  ConstructionSpec spec;
  const int n = 60;
  spec.parts = indexedPartNames(n);
  spec.ground = {0, 1, 2, 3};
  for (int i = 4; i < n; ++i) {
    spec.neighbours.emplace_back(static_cast<int>(rng() % i), i);
    spec.neighbours.emplace_back(static_cast<int>(rng() % i), i);
  }
  const Instance in(spec);
  std::vector<char> placed(n, 0);
  std::vector<int> placed_list;
  for (int i = 0; i < 25; ++i) {  // a valid prefix: index order respects support
    placed[i] = 1;
    placed_list.push_back(i);
  }
  const State root = constructionState(in.task, in.ix, placed_list);

  // n_h = 1: one skeleton per placeable part.
  const auto r1 = search(in, root, 1, true);
  std::set<Skeleton> want1;
  for (int p : frontier(spec, placed)) want1.insert(single(in.ix, p));
  EXPECT_EQ(asSet(r1.skeletons), want1);

  // n_h = 2: three interleavings per ordered pair (a, b), b placeable once a is placed.
  std::set<Skeleton> want2;
  for (int a : frontier(spec, placed)) {
    std::vector<char> after = placed;
    after[a] = 1;
    for (int b : frontier(spec, after)) want2.merge(pairs(in.ix, a, b));
  }
  const auto r2 = search(in, root, 2, true);
  EXPECT_TRUE(r2.exhausted);
  EXPECT_EQ(r2.skeletons.size(), want2.size());
  EXPECT_EQ(asSet(r2.skeletons), want2);
}

TEST(SkeletonSearch, LimitsStopTheSearch) {
  const Instance in(chain({0, 3}));
  SkeletonSearchOptions o;
  o.n_h = 2;
  o.max_expansions = 5;
  auto r = enumerateSkeletons(in.task, in.task.initial, o);
  EXPECT_FALSE(r.exhausted);
  EXPECT_LE(r.expansions, 5u);
  o.max_expansions = 1'000'000;
  o.max_skeletons = 2;
  r = enumerateSkeletons(in.task, in.task.initial, o);
  EXPECT_EQ(r.skeletons.size(), 2u);
  EXPECT_FALSE(r.exhausted);
  // A workspace reused across calls gives the same answer.
  SkeletonSearchWorkspace ws;
  o.max_skeletons = 0;
  const auto a = enumerateSkeletons(in.task, in.task.initial, o, ws);
  const auto b = enumerateSkeletons(in.task, in.task.initial, o, ws);
  EXPECT_EQ(a.skeletons, b.skeletons);
  EXPECT_EQ(achievedObjects(in.task, a.skeletons[0]).size(), 2u);
  o.goal_predicate = "neighbor";  // static and binary
  EXPECT_THROW(enumerateSkeletons(in.task, in.task.initial, o), std::invalid_argument);
}

TEST(SkeletonSearch, GoalTestOfTheConstructionProblem) {
  const Instance in(chain({0}));
  std::vector<int> all = {0, 1, 2, 3};
  EXPECT_TRUE(isGoal(in.task, constructionState(in.task, in.ix, all)));
  all.pop_back();
  EXPECT_FALSE(isGoal(in.task, constructionState(in.task, in.ix, all)));
  // Placing the whole chain one part at a time reaches the goal.
  State s = in.task.initial;
  for (int k = 0; k < 4; ++k) {
    const auto r = search(in, s, 1, true);
    ASSERT_EQ(r.skeletons.size(), 1u);
    for (int a : r.skeletons[0]) s = successor(in.task, s, a);
  }
  EXPECT_TRUE(isGoal(in.task, s));
}

}  // namespace
}  // namespace baustelle::logic
