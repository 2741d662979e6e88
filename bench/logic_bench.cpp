// Logic benchmarks (DESIGN.md section 2: "thousands of expansions per millisecond"): grounding,
// successor generation and skeleton enumeration on a 376-part construction problem with a
// synthetic neighbour graph of the BUGA pavilion's size (hexagonal cells, mean degree ~5.6,
// 16 ground parts).
//
// Counters are rates per second of CPU time (the machine is shared): expansions = states whose
// applicable actions were enumerated (and, for the successor benchmark, every successor built);
// divide by 1000 for expansions per millisecond.

#include <benchmark/benchmark.h>

#include <fmt/format.h>
#include <random>

#include "logic/construction.hpp"
#include "logic/grounding.hpp"
#include "logic/pddl_parser.hpp"
#include "logic/search.hpp"

#ifndef BAUSTELLE_SOURCE_DIR
#define BAUSTELLE_SOURCE_DIR "."
#endif

namespace {

using namespace baustelle::logic;

constexpr int kParts = 376;
constexpr int kColumns = 16;

// Hexagonal cells in offset rows; row 0 stands on the ground. Row-major order is a valid
// construction order (every cell above row 0 touches the row below).
ConstructionSpec pavilionLikeSpec() {
  ConstructionSpec spec;
  spec.parts = indexedPartNames(kParts);
  auto id = [](int r, int c) { return r * kColumns + c; };
  for (int i = 0; i < kParts; ++i) {
    const int r = i / kColumns, c = i % kColumns;
    if (r == 0) spec.ground.push_back(i);
    auto link = [&](int r2, int c2) {
      if (c2 < 0 || c2 >= kColumns || r2 < 0) return;
      const int j = id(r2, c2);
      if (j < i) spec.neighbours.emplace_back(j, i);
    };
    link(r, c - 1);
    const int shift = r % 2 == 0 ? -1 : 0;  // even rows sit half a cell to the left
    link(r - 1, c + shift);
    link(r - 1, c + shift + 1);
  }
  return spec;
}

struct Fixture {
  Domain domain =
      parseDomainFile(fmt::format("{}/{}", BAUSTELLE_SOURCE_DIR, kConstructionDomainPath));
  ConstructionSpec spec = pavilionLikeSpec();
  GroundTask task = groundTask(domain, constructionProblem(spec));
  ConstructionIndex index = constructionIndex(task, spec);
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

State halfBuilt(const Fixture& f, int placed) {
  std::vector<int> parts(placed);
  for (int i = 0; i < placed; ++i) parts[i] = i;
  return constructionState(f.task, f.index, parts);
}

void BM_Grounding(benchmark::State& state) {
  const Fixture& f = fixture();
  const Problem problem = constructionProblem(f.spec);
  for (auto _ : state) {
    GroundTask t = groundTask(f.domain, problem);
    benchmark::DoNotOptimize(t.numActions());
  }
  state.counters["atoms"] = f.task.numAtoms();
  state.counters["actions"] = f.task.numActions();
  state.counters["mean_degree"] = 2.0 * static_cast<double>(f.spec.neighbours.size()) / kParts;
}
BENCHMARK(BM_Grounding)->Unit(benchmark::kMillisecond);

// States met in construction: random walks (seeded) from half-built structures.
std::vector<State> sampleStates(const Fixture& f, int count) {
  std::mt19937_64 rng(42);
  std::vector<State> out;
  std::vector<int> app;
  while (static_cast<int>(out.size()) < count) {
    State s = halfBuilt(f, 100 + static_cast<int>(rng() % 150));
    for (int step = 0; step < 12; ++step) {
      app.clear();
      applicableActions(f.task, s, app);
      if (app.empty()) break;
      s = successor(f.task, s, app[rng() % app.size()]);
      out.push_back(s);
    }
  }
  out.resize(count);
  return out;
}

void BM_ApplicableAndSuccessors(benchmark::State& state) {
  const Fixture& f = fixture();
  const std::vector<State> states = sampleStates(f, 1024);
  std::vector<int> app;
  State child = states[0];
  std::size_t expansions = 0, successors = 0;
  for (auto _ : state) {
    for (const State& s : states) {
      app.clear();
      applicableActions(f.task, s, app);
      for (int a : app) {
        std::copy(s.words().begin(), s.words().end(), child.words().begin());
        applyAction(f.task, a, child.data());
        benchmark::DoNotOptimize(child.data());
      }
      ++expansions;
      successors += app.size();
    }
  }
  state.counters["expansions_rate"] =
      benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
  state.counters["successors_rate"] =
      benchmark::Counter(static_cast<double>(successors), benchmark::Counter::kIsRate);
  state.counters["mean_branching"] =
      static_cast<double>(successors) / static_cast<double>(std::max<std::size_t>(expansions, 1));
}
BENCHMARK(BM_ApplicableAndSuccessors)->Unit(benchmark::kMicrosecond);

// One subgoal's skeleton enumeration from a half-built structure, as the planner calls it.
// Arguments: n_h, pruning on (1) or off (0), max_open (0: no limit, 1: one part at a time),
// expansion budget in thousands.
void BM_EnumerateSkeletons(benchmark::State& state) {
  const Fixture& f = fixture();
  const State root = halfBuilt(f, 188);
  SkeletonSearchOptions opt;
  opt.n_h = static_cast<int>(state.range(0));
  opt.prune = state.range(1) != 0;
  opt.max_open = static_cast<int>(state.range(2));
  opt.max_expansions = static_cast<std::size_t>(state.range(3)) * 1000;
  SkeletonSearchWorkspace ws;
  std::size_t expansions = 0, skeletons = 0;
  bool exhausted = true;
  for (auto _ : state) {
    const SkeletonSearchResult r = enumerateSkeletons(f.task, root, opt, ws);
    expansions += r.expansions;
    skeletons = r.skeletons.size();
    exhausted = exhausted && r.exhausted;
  }
  state.counters["expansions_rate"] =
      benchmark::Counter(static_cast<double>(expansions), benchmark::Counter::kIsRate);
  state.counters["expansions"] =
      static_cast<double>(expansions) / static_cast<double>(state.iterations());
  state.counters["skeletons"] = static_cast<double>(skeletons);
  state.counters["exhausted"] = exhausted ? 1 : 0;
}
BENCHMARK(BM_EnumerateSkeletons)
    ->Args({1, 1, 0, 200})
    ->Args({1, 0, 0, 200})
    ->Args({2, 1, 0, 200})
    ->Args({2, 0, 0, 200})
    ->Args({2, 1, 1, 200})
    ->Args({3, 1, 1, 2000})
    ->Args({3, 1, 0, 2000})
    ->Unit(benchmark::kMillisecond);

}  // namespace
