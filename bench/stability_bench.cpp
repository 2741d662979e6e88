// Stability bound and equilibrium LP timings: a synthetic shell (a dome of horizontal courses
// with staggered joints, about 3 interfaces per part; state N = the first N parts, course by
// course) and the generated BUGA-like pavilion (376 parts, 1077 interfaces).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <string>

#include "design/generate.hpp"

#include "stability/connections.hpp"
#include "stability/equilibrium.hpp"
#include "stability/psi.hpp"
#include "stability/report.hpp"
#include "stability/test/design_builders.hpp"

namespace baustelle {
namespace {

const StabilityModel& domeModel() {
  static const StabilityModel model = makeStabilityModel(testing::courseDome());
  return model;
}

int activeInterfaces(const StabilityModel& model, int n) {
  int count = 0;
  for (const ContactInterface& c : model.interfaces) count += (c.body0 < n && c.body1 < n);
  return count;
}

void setCounters(benchmark::State& st, const StabilityModel& model, int n,
                 const EquilibriumResult& r) {
  st.counters["parts"] = n;
  st.counters["interfaces"] = activeInterfaces(model, n);
  st.counters["rows"] = r.rows;
  st.counters["cols"] = r.columns;
  st.counters["iters"] = r.iterations;
  st.counters["stands"] = r.stands;
  st.counters["objective"] = r.objective;
}

// Cold: build the LP and solve it (default: barrier from 600 rows = 100 free parts, else dual).
void BM_EquilibriumCold(benchmark::State& st) {
  const StabilityModel& model = domeModel();
  const int n = static_cast<int>(st.range(0));
  const std::vector<int> parts = testing::firstParts(n);
  EquilibriumResult r;
  for (auto _ : st) {
    r = checkEquilibrium(model, parts);
    benchmark::DoNotOptimize(r.objective);
  }
  setCounters(st, model, n, r);
}
BENCHMARK(BM_EquilibriumCold)->Arg(50)->Arg(200)->Arg(376)->Unit(benchmark::kMillisecond);

// Cold with the dual simplex from the slack basis at every size (what a warm chain starts from).
void BM_EquilibriumColdDualSimplex(benchmark::State& st) {
  const StabilityModel& model = domeModel();
  const int n = static_cast<int>(st.range(0));
  const std::vector<int> parts = testing::firstParts(n);
  EquilibriumOptions o;
  o.barrier_min_rows = 1 << 30;
  EquilibriumResult r;
  for (auto _ : st) {
    r = checkEquilibrium(model, parts, {}, o);
    benchmark::DoNotOptimize(r.objective);
  }
  setCounters(st, model, n, r);
}
BENCHMARK(BM_EquilibriumColdDualSimplex)
    ->Arg(50)
    ->Arg(200)
    ->Arg(376)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Warm: state N-1 solved; add part N-1 (free) and continue the primal simplex.
void BM_EquilibriumWarmAddOne(benchmark::State& st) {
  const StabilityModel& model = domeModel();
  const int n = static_cast<int>(st.range(0));
  const std::vector<int> parts = testing::firstParts(n);
  EquilibriumOptions simplex;  // the checkpoint needs a vertex basis: dual simplex, not barrier
  simplex.barrier_min_rows = 1 << 30;
  EquilibriumSolver solver(model, simplex);
  solver.solve(std::span(parts).first(n - 1));
  solver.saveCheckpoint();
  EquilibriumResult r;
  for (auto _ : st) {
    st.PauseTiming();
    solver.restoreCheckpoint();
    st.ResumeTiming();
    r = solver.solve(parts);
    benchmark::DoNotOptimize(r.objective);
  }
  setCounters(st, model, n, r);
}
BENCHMARK(BM_EquilibriumWarmAddOne)->Arg(50)->Arg(200)->Arg(376)->Unit(benchmark::kMillisecond);

// Warm, as on site: part N-1 placed while held (fixed), then released: two solves.
void BM_EquilibriumWarmPlaceRelease(benchmark::State& st) {
  const StabilityModel& model = domeModel();
  const int n = static_cast<int>(st.range(0));
  const std::vector<int> parts = testing::firstParts(n);
  const std::vector<int> held{n - 1};
  EquilibriumOptions simplex;  // the checkpoint needs a vertex basis: dual simplex, not barrier
  simplex.barrier_min_rows = 1 << 30;
  EquilibriumSolver solver(model, simplex);
  solver.solve(std::span(parts).first(n - 1));
  solver.saveCheckpoint();
  EquilibriumResult r;
  for (auto _ : st) {
    st.PauseTiming();
    solver.restoreCheckpoint();
    st.ResumeTiming();
    solver.solve(parts, held);
    r = solver.solve(parts);
    benchmark::DoNotOptimize(r.objective);
  }
  setCounters(st, model, n, r);
}
BENCHMARK(BM_EquilibriumWarmPlaceRelease)
    ->Arg(50)
    ->Arg(200)
    ->Arg(376)
    ->Unit(benchmark::kMillisecond);

// Every prefix 1..N of the order, warm-started: what the verifier does for a whole plan.
void BM_EquilibriumSequenceWarm(benchmark::State& st) {
  const StabilityModel& model = domeModel();
  const int n = static_cast<int>(st.range(0));
  const std::vector<int> parts = testing::firstParts(n);
  int not_standing = 0;
  for (auto _ : st) {
    EquilibriumSolver solver(model);
    not_standing = 0;
    for (int j = 1; j <= n; ++j) not_standing += !solver.solve(std::span(parts).first(j)).stands;
  }
  st.counters["parts"] = n;
  st.counters["states_not_standing"] = not_standing;
}
BENCHMARK(BM_EquilibriumSequenceWarm)->Arg(376)->Unit(benchmark::kMillisecond)->Iterations(1);

// psi_statics of U + W, |W| = 3, cache off (every query factorises).
void BM_PsiStatics(benchmark::State& st) {
  const StabilityModel& model = domeModel();
  const int n = static_cast<int>(st.range(0));
  const std::vector<int> parts = testing::firstParts(n);
  PsiWorkspace ws(model);
  ws.setCacheEnabled(false);
  const auto u = std::span(parts).first(n - 3);
  const auto w = std::span(parts).last(3);
  for (auto _ : st) benchmark::DoNotOptimize(psiStatics(model, ws, u, w));
  st.counters["parts"] = n;
}
BENCHMARK(BM_PsiStatics)->Arg(50)->Arg(200)->Arg(376)->Unit(benchmark::kMicrosecond);

void BM_PsiNeighbors(benchmark::State& st) {
  const StabilityModel& model = domeModel();
  const int n = static_cast<int>(st.range(0));
  const std::vector<int> parts = testing::firstParts(n);
  PsiWorkspace ws(model);
  const auto u = std::span(parts).first(n - 3);
  const auto w = std::span(parts).last(3);
  for (auto _ : st) benchmark::DoNotOptimize(psiNeighbors(model, ws, u, w));
  st.counters["parts"] = n;
}
BENCHMARK(BM_PsiNeighbors)->Arg(376)->Unit(benchmark::kMicrosecond);

// ---- The BUGA-like pavilion (design module generator), parts in bottom-up order by height.
// With dry contact no state of it stands (a foot cassette alone tips: its centre of mass lies
// outside its ground polygon); with 10 kN bolts the full shell stands.

const StabilityModel& pavilionModel() {
  static const StabilityModel model = makeStabilityModel(generateDesign("buga"));
  return model;
}

std::vector<int> bottomUp(const StabilityModel& model) {
  std::vector<int> order = testing::firstParts(model.size());
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return model.parts[a].com_W.z() < model.parts[b].com_W.z();
  });
  return order;
}

EquilibriumOptions bolted(double tension) {
  EquilibriumOptions o;
  o.bolt_tension = tension;
  o.ground_bolt_tension = tension;
  return o;
}

// The whole pavilion, cold (barrier). Arg: bolt tension in kN (0 = dry).
void BM_PavilionCold(benchmark::State& st) {
  const StabilityModel& model = pavilionModel();
  const std::vector<int> order = bottomUp(model);
  const EquilibriumOptions o = bolted(1e3 * static_cast<double>(st.range(0)));
  EquilibriumResult r;
  for (auto _ : st) {
    r = checkEquilibrium(model, order, {}, o);
    benchmark::DoNotOptimize(r.objective);
  }
  setCounters(st, model, model.size(), r);
  st.counters["interfaces"] = static_cast<double>(model.interfaces.size());
}
BENCHMARK(BM_PavilionCold)->Arg(0)->Arg(10)->Unit(benchmark::kMillisecond);

// Every prefix state of the bottom-up order, warm-started, 10 kN bolts: the verifier's job.
// Counters: ms of the warm solve that adds part 50, 200 and 376.
void BM_PavilionSequenceWarm(benchmark::State& st) {
  const StabilityModel& model = pavilionModel();
  const std::vector<int> order = bottomUp(model);
  const EquilibriumOptions o = bolted(1e4);
  int not_standing = 0;
  long iterations = 0;
  std::map<int, double> step_ms;
  for (auto _ : st) {
    EquilibriumSolver solver(model, o);
    not_standing = 0;
    iterations = 0;
    for (int j = 1; j <= model.size(); ++j) {
      const EquilibriumResult r = solver.solve(std::span(order).first(j));
      not_standing += !r.stands;
      iterations += r.iterations;
      if (j == 50 || j == 200 || j == model.size()) step_ms[j] = 1e3 * r.seconds;
    }
  }
  st.counters["states"] = model.size();
  st.counters["states_not_standing"] = not_standing;
  st.counters["iters"] = static_cast<double>(iterations);
  for (const auto& [j, ms] : step_ms) st.counters["warm_ms_at_" + std::to_string(j)] = ms;
}
BENCHMARK(BM_PavilionSequenceWarm)->Unit(benchmark::kMillisecond)->Iterations(1);

// Every prefix of order, as equilibriumSequence runs it on Arg threads. Counters: states,
// states that stand, simplex iterations.
void runSequence(benchmark::State& st, const Design& design, const std::vector<int>& order) {
  const StabilityModel model = makeStabilityModel(design);
  const EquilibriumOptions o = connectionDefaults(design);
  int standing = 0;
  long iterations = 0;
  for (auto _ : st) {
    const std::vector<EquilibriumResult> seq =
        equilibriumSequence(model, order, o, static_cast<int>(st.range(0)));
    standing = 0;
    iterations = 0;
    for (const EquilibriumResult& r : seq) {
      standing += r.stands;
      iterations += r.iterations;
    }
  }
  st.counters["states"] = static_cast<double>(order.size());
  st.counters["standing"] = standing;
  st.counters["iters"] = static_cast<double>(iterations);
}

// The verifier's job with the design's own connections (connectionDefaults: mu 0.5, 20 kN bolts,
// 50 kN ground anchors) along the bottom-up order, every state standing.
void BM_PavilionVerifierSequence(benchmark::State& st) {
  const Design design = generateDesign("buga");
  runSequence(st, design, bottomUp(makeStabilityModel(design)));
}
BENCHMARK(BM_PavilionVerifierSequence)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// The same along the order of a plan made with --stability rank (tests/data/orders/, 319 of its
// 376 states fall): the verifier's job for today's default plan, where a falling state costs
// far more than a standing one. Run it with /usr/bin/time for the CPU seconds of both threads.
void BM_PavilionRankOrderSequence(benchmark::State& st) {
  const Design design = generateDesign("buga");
  std::ifstream in(BAUSTELLE_SOURCE_DIR "/tests/data/orders/pavilion-rank-seed1.json");
  const nlohmann::json file = nlohmann::json::parse(in);
  std::vector<int> order;
  for (const auto& id : file.at("order")) order.push_back(design.indexOf(id.get<std::string>()));
  runSequence(st, design, order);
}
BENCHMARK(BM_PavilionRankOrderSequence)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// A candidate check as the certified planner makes it: back to the state U (the first Arg
// parts of the bottom-up order, solved), add one part, solve warm. Counters: ms of the return
// to U and of the solve.
void BM_PavilionCandidateCheck(benchmark::State& st) {
  const Design design = generateDesign("buga");
  const StabilityModel model = makeStabilityModel(design);
  const std::vector<int> order = bottomUp(model);
  const int n = static_cast<int>(st.range(0));
  EquilibriumSolver solver(model, connectionDefaults(design));
  for (int j = 1; j < n; ++j) solver.solve(std::span(order).first(j));
  solver.saveCheckpoint();
  double restore = 0, solve = 0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    solver.restoreCheckpoint();
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(solver.solve(std::span(order).first(n)).stands);
    const auto t2 = std::chrono::steady_clock::now();
    restore += std::chrono::duration<double, std::milli>(t1 - t0).count();
    solve += std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  st.counters["restore_ms"] = restore / static_cast<double>(st.iterations());
  st.counters["solve_ms"] = solve / static_cast<double>(st.iterations());
}
BENCHMARK(BM_PavilionCandidateCheck)->Arg(50)->Arg(200)->Arg(376)->Unit(benchmark::kMillisecond);

void BM_PavilionPsiStatics(benchmark::State& st) {
  const StabilityModel& model = pavilionModel();
  const std::vector<int> order = bottomUp(model);
  PsiWorkspace ws(model);
  ws.setCacheEnabled(false);
  const auto u = std::span(order).first(order.size() - 3);
  const auto w = std::span(order).last(3);
  for (auto _ : st) benchmark::DoNotOptimize(psiStatics(model, ws, u, w));
}
BENCHMARK(BM_PavilionPsiStatics)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace baustelle
