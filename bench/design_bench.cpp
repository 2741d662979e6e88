// Design generation benchmarks: the default BUGA-like pavilion (376 cassettes, 60 Lloyd steps),
// with and without finalizeDesign (neighbour graph, interfaces, overlap validation), the
// statistics and the SVG picture of it.

#include <benchmark/benchmark.h>

#include "design/finalize.hpp"
#include "design/generate.hpp"
#include "design/statistics.hpp"
#include "report/design_picture.hpp"

namespace {

using namespace baustelle;

void BM_GenerateBugaGeometry(benchmark::State& state) {
  for (auto _ : state) {
    Design d = generateDesignUnfinalized("buga", {}, 1);
    benchmark::DoNotOptimize(d.parts.data());
  }
  state.counters["parts"] = 376;
}
BENCHMARK(BM_GenerateBugaGeometry)->Unit(benchmark::kMillisecond);

void BM_GenerateBugaFinalized(benchmark::State& state) {
  for (auto _ : state) {
    Design d = generateDesign("buga", {}, 1);
    benchmark::DoNotOptimize(d.neighbours.data());
  }
}
BENCHMARK(BM_GenerateBugaFinalized)->Unit(benchmark::kMillisecond);

// Cost of the cell count: N cells, Lloyd steps fixed at 60.
void BM_GenerateBugaCells(benchmark::State& state) {
  const GeneratorParams params = {{"cells", static_cast<double>(state.range(0))}};
  for (auto _ : state) {
    Design d = generateDesignUnfinalized("buga", params, 1);
    benchmark::DoNotOptimize(d.parts.data());
  }
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_GenerateBugaCells)
    ->Arg(100)
    ->Arg(376)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

void BM_DesignStatistics(benchmark::State& state) {
  const Design d = generateDesign("buga", {}, 1);
  for (auto _ : state) benchmark::DoNotOptimize(designStatistics(d).shell_area);
}
BENCHMARK(BM_DesignStatistics)->Unit(benchmark::kMillisecond);

void BM_DesignSvg(benchmark::State& state) {
  const Design d = generateDesign("buga", {}, 1);
  for (auto _ : state) benchmark::DoNotOptimize(designSvg(d).size());
}
BENCHMARK(BM_DesignSvg)->Unit(benchmark::kMillisecond);

}  // namespace
