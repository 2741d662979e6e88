// KOMO bounds on the default pavilion (generateDesign("buga", {}, 1)), one part at a time with
// its neighbours below already placed, from the site's start configurations:
//   - BM_PavilionTable: over 22 parts from the feet to the crown, the median and 90th
//     percentile wall time of P_pose, P_seq and P_full, their success rates with and without
//     restarts, the mean number of restarts, and the same P_pose/P_seq NLPs (same start) solved
//     by Ipopt as a time ratio ours / Ipopt with both solvers' success. Prints a table and sets
//     the numbers as counters. One iteration (it is a survey, not a micro benchmark).
//   - BM_PoseBound / BM_SequenceBound / BM_FullBound: one mid-height part, repeated.
//   - BM_PoseEvaluate / BM_SequenceEvaluate / BM_FullEvaluate: one evaluate() of the same part's
//     NLP at its initialisation (kinematics, every feature and its Jacobian), the solvers' inner
//     loop without the linear algebra.
//   - BM_PavilionParts: the parts named in BAUSTELLE_BENCH_PARTS (ids, comma-separated), each
//     with P_pose, P_seq and P_full and their reasons and worst violations (a diagnosis aid;
//     skipped when the variable is unset).
//   - BM_PavilionAllParts: the acceptance sweep, P_seq and P_full for all 376 parts, each with
//     its neighbours below placed; prints every failure and the success counts. Takes several
//     minutes, so it runs only with BAUSTELLE_BENCH_ALL=1 (skipped otherwise).
// Run: build/bin/komo_bench [--benchmark_filter=Table]
//      BAUSTELLE_BENCH_ALL=1 build/bin/komo_bench --benchmark_filter=AllParts

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "design/generate.hpp"
#include "komo/bounds.hpp"
#include "komo/initialisation.hpp"
#include "komo/test/fixture.hpp"
#include "robot/urdf.hpp"
#include "site/layout.hpp"

namespace {

using namespace baustelle;
using namespace baustelle::komo;

using test::neighboursBelow;
using test::pavilion;
using test::World;

Scene sceneFor(int part) {
  const World& w = pavilion();
  const std::vector<int> active = {part};
  return makeScene(w.design, w.crane, w.mobile, w.layout, neighboursBelow(w.design, part), active);
}

// Feet to crown: every 16th part by index (the generator numbers parts from the apex down).
std::vector<int> surveyParts() {
  std::vector<int> parts;
  for (int p = 375; p >= 0 && parts.size() < 22; p -= 17) parts.push_back(p);
  return parts;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

void BM_PavilionTable(benchmark::State& state) {
  const World& w = pavilion();
  const std::vector<int> parts = surveyParts();
  for (auto _ : state) {
    struct Row {
      std::vector<double> time;
      int ok = 0, ok_first = 0, restarts = 0, n = 0;
    } pose, seq, full;
    std::vector<double> ratio_pose, ratio_seq, recheck_full;
    int ipopt_pose_ok = 0, ipopt_seq_ok = 0, al_pose_ok = 0, al_seq_ok = 0, ipopt_n_seq = 0;
    std::printf("%-6s %6s | %-18s | %-18s | %-14s\n", "part", "z (m)", "P_pose (s, rst)",
                "P_seq (s, rst)", "P_full (s)");
    for (const int part : parts) {
      const Scene scene = sceneFor(part);
      const Skeleton skeleton = sequentialSkeleton({part});
      const StartState start = siteStartState(w.layout);
      BoundOptions options;
      std::mt19937_64 rng(1);
      const auto record = [](Row& row, const BoundVerdict& r) {
        ++row.n;
        row.ok += r.feasible;
        row.ok_first += r.feasible && r.restarts == 0;
        row.restarts += r.restarts;
        row.time.push_back(r.seconds);
      };
      const BoundVerdict p = solvePose(scene, skeleton, start, options, rng);
      const BoundVerdict s = solveSequence(scene, skeleton, start, options, rng);
      record(pose, p);
      record(seq, s);
      BoundVerdict f;
      if (s.feasible) {
        f = solveFull(scene, skeleton, start, options, rng, &s);
        record(full, f);
      }
      std::printf("%-6s %6.2f | %d %7.4f %4d     | %d %7.4f %4d     | %s %7.4f (re-check %.4f)\n",
                  w.design.parts[part].id.c_str(), w.design.parts[part].X_WP.translation().z(),
                  p.feasible, p.seconds, p.restarts, s.feasible, s.seconds, s.restarts,
                  s.feasible ? (f.feasible ? "1" : "0") : "-", f.seconds, f.recheck_seconds);
      if (s.feasible) recheck_full.push_back(f.recheck_seconds);
      // The same NLPs by Ipopt from the same initialisation (first solve, no restarts).
      for (const ProblemKind kind : {ProblemKind::kPose, ProblemKind::kSequence}) {
        if (kind == ProblemKind::kSequence && ipopt_n_seq >= 6) continue;  // Ipopt is slow here
        KomoProblem problem(scene, skeleton, start, kind, options.komo);
        const Eigen::VectorXd x0 =
            kind == ProblemKind::kPose ? initialisePose(problem) : initialiseSequence(problem);
        NlpStart st;
        st.x = x0;
        AugmentedLagrangianSolver al(options.solver);
        const NlpResult a = al.solve(problem, st);
        IpoptOptions io = options.ipopt;
        io.timeBudget = 5.0;
        IpoptSolver ipopt(io);
        const NlpResult b = ipopt.solve(problem, st);
        const bool a_ok = a.maxViolation <= options.accept_violation;
        const bool b_ok = b.maxViolation <= options.accept_violation;
        (kind == ProblemKind::kPose ? ratio_pose : ratio_seq).push_back(a.wallTime / b.wallTime);
        if (kind == ProblemKind::kPose) {
          al_pose_ok += a_ok;
          ipopt_pose_ok += b_ok;
        } else {
          al_seq_ok += a_ok;
          ipopt_seq_ok += b_ok;
          ++ipopt_n_seq;
        }
      }
    }
    const auto summary = [&](const char* name, const Row& r, const char* key) {
      std::printf(
          "%-7s median %.4f s  p90 %.4f s  success %d/%d (without restarts %d/%d)  mean "
          "restarts %.2f\n",
          name, quantile(r.time, 0.5), quantile(r.time, 0.9), r.ok, r.n, r.ok_first, r.n,
          r.n ? static_cast<double>(r.restarts) / r.n : 0.0);
      const std::string k = key;
      state.counters[k + "_median_s"] = quantile(r.time, 0.5);
      state.counters[k + "_p90_s"] = quantile(r.time, 0.9);
      state.counters[k + "_success"] = r.n ? static_cast<double>(r.ok) / r.n : 0.0;
      state.counters[k + "_success_first"] = r.n ? static_cast<double>(r.ok_first) / r.n : 0.0;
      state.counters[k + "_restarts"] = r.n ? static_cast<double>(r.restarts) / r.n : 0.0;
    };
    summary("P_pose", pose, "pose");
    summary("P_seq", seq, "seq");
    summary("P_full", full, "full");
    std::printf("P_full re-check (400 samples): median %.4f s\n", quantile(recheck_full, 0.5));
    state.counters["full_recheck_median_s"] = quantile(recheck_full, 0.5);
    std::printf(
        "Ipopt (same NLP, same start, first solve): P_pose time ratio ours/Ipopt median %.4f, "
        "success ours %d/%zu Ipopt %d/%zu; P_seq ratio median %.4f, success ours %d/%d Ipopt "
        "%d/%d\n",
        quantile(ratio_pose, 0.5), al_pose_ok, ratio_pose.size(), ipopt_pose_ok, ratio_pose.size(),
        quantile(ratio_seq, 0.5), al_seq_ok, ipopt_n_seq, ipopt_seq_ok, ipopt_n_seq);
    state.counters["pose_ratio_ours_ipopt"] = quantile(ratio_pose, 0.5);
    state.counters["seq_ratio_ours_ipopt"] = quantile(ratio_seq, 0.5);
  }
}
BENCHMARK(BM_PavilionTable)->Iterations(1)->Unit(benchmark::kSecond);

std::vector<std::string> splitIds(const std::string& list) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    if (comma > start) out.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return out;
}

void BM_PavilionParts(benchmark::State& state) {
  const char* env = std::getenv("BAUSTELLE_BENCH_PARTS");
  if (env == nullptr) {
    state.SkipWithError("set BAUSTELLE_BENCH_PARTS=P035,P018,... to run");
    return;
  }
  const World& w = pavilion();
  for (auto _ : state) {
    for (const std::string& id : splitIds(env)) {
      const int part = w.design.indexOf(id);
      const Scene scene = sceneFor(part);
      const Skeleton skeleton = sequentialSkeleton({part});
      const StartState start = siteStartState(w.layout);
      const BoundOptions options;
      std::mt19937_64 rng(1);
      const BoundVerdict p = solvePose(scene, skeleton, start, options, rng);
      const BoundVerdict s = solveSequence(scene, skeleton, start, options, rng);
      const BoundVerdict f = solveFull(scene, skeleton, start, options, rng, &s);
      std::printf("%s (z %.2f, %zu neighbours below placed)\n", id.c_str(),
                  w.design.parts[part].X_WP.translation().z(),
                  neighboursBelow(w.design, part).size());
      for (const BoundVerdict* r : {&p, &s, &f})
        std::printf("  %-4s %d %.4f s rst %d viol %.3g  %s\n", boundName(r->kind), r->feasible,
                    r->seconds, r->restarts, r->violation, r->reason.c_str());
    }
  }
}
BENCHMARK(BM_PavilionParts)->Iterations(1)->Unit(benchmark::kSecond);

void BM_PavilionAllParts(benchmark::State& state) {
  const char* env = std::getenv("BAUSTELLE_BENCH_ALL");
  if (env == nullptr || std::string(env) != "1") {
    state.SkipWithError("set BAUSTELLE_BENCH_ALL=1 to run the sweep over all parts");
    return;
  }
  const World& w = pavilion();
  const int n = static_cast<int>(w.design.parts.size());
  for (auto _ : state) {
    int seq_ok = 0, seq_first = 0, full_ok = 0;
    std::vector<double> seq_time, full_time;
    std::vector<std::string> seq_fail, full_fail;
    for (int part = n - 1; part >= 0; --part) {
      const Scene scene = sceneFor(part);
      const Skeleton skeleton = sequentialSkeleton({part});
      const StartState start = siteStartState(w.layout);
      const BoundOptions options;
      std::mt19937_64 rng(1);
      const BoundVerdict s = solveSequence(scene, skeleton, start, options, rng);
      seq_time.push_back(s.seconds);
      seq_ok += s.feasible;
      seq_first += s.feasible && s.restarts == 0;
      const std::string& id = w.design.parts[part].id;
      const double z = w.design.parts[part].X_WP.translation().z();
      if (!s.feasible) {
        seq_fail.push_back(id);
        std::printf("FAIL P_seq  %s z %.2f: %s\n", id.c_str(), z, s.reason.c_str());
        std::fflush(stdout);
        continue;
      }
      const BoundVerdict f = solveFull(scene, skeleton, start, options, rng, &s);
      full_time.push_back(f.seconds);
      full_ok += f.feasible;
      if (!f.feasible) {
        full_fail.push_back(id);
        std::printf("FAIL P_full %s z %.2f: %s\n", id.c_str(), z, f.reason.c_str());
        std::fflush(stdout);
      }
    }
    const auto join = [](const std::vector<std::string>& v) {
      std::string out;
      for (const std::string& s : v) out += (out.empty() ? "" : ",") + s;
      return out;
    };
    std::printf(
        "All %d parts: P_seq %d/%d (without restarts %d), median %.4f s p90 %.4f s; P_full %d/%d "
        "of those, median %.4f s p90 %.4f s\nP_seq failures: %s\nP_full failures: %s\n",
        n, seq_ok, n, seq_first, quantile(seq_time, 0.5), quantile(seq_time, 0.9), full_ok, seq_ok,
        quantile(full_time, 0.5), quantile(full_time, 0.9), join(seq_fail).c_str(),
        join(full_fail).c_str());
    state.counters["seq_success"] = static_cast<double>(seq_ok) / n;
    state.counters["full_success"] = seq_ok ? static_cast<double>(full_ok) / seq_ok : 0.0;
  }
}
BENCHMARK(BM_PavilionAllParts)->Iterations(1)->Unit(benchmark::kSecond);

template <ProblemKind kKind>
void BM_Bound(benchmark::State& state) {
  const World& w = pavilion();
  const int part = w.design.indexOf("P201");
  const Scene scene = sceneFor(part);
  const Skeleton skeleton = sequentialSkeleton({part});
  const StartState start = siteStartState(w.layout);
  const BoundOptions options;
  std::mt19937_64 rng(1);
  const BoundVerdict seq = solveSequence(scene, skeleton, start, options, rng);
  int feasible = 0;
  for (auto _ : state) {
    std::mt19937_64 r(1);
    const BoundVerdict res =
        kKind == ProblemKind::kFull   ? solveFull(scene, skeleton, start, options, r, &seq)
        : kKind == ProblemKind::kPose ? solvePose(scene, skeleton, start, options, r)
                                      : solveSequence(scene, skeleton, start, options, r);
    feasible += res.feasible;
    benchmark::DoNotOptimize(res.cost);
  }
  state.counters["feasible"] = static_cast<double>(feasible) / state.iterations();
}
BENCHMARK(BM_Bound<ProblemKind::kPose>)->Name("BM_PoseBound")->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bound<ProblemKind::kSequence>)
    ->Name("BM_SequenceBound")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bound<ProblemKind::kFull>)->Name("BM_FullBound")->Unit(benchmark::kMillisecond);

template <ProblemKind kKind>
void BM_Evaluate(benchmark::State& state) {
  const World& w = pavilion();
  const int part = w.design.indexOf("P201");
  const Scene scene = sceneFor(part);
  const Skeleton skeleton = sequentialSkeleton({part});
  const StartState start = siteStartState(w.layout);
  const KomoOptions options;
  KomoProblem seq(scene, skeleton, start, ProblemKind::kSequence, options);
  const Eigen::VectorXd x_seq = initialiseSequence(seq);
  KomoProblem problem(scene, skeleton, start, kKind, options);
  const Eigen::VectorXd x = kKind == ProblemKind::kPose ? initialisePose(problem)
                            : kKind == ProblemKind::kSequence
                                ? initialiseSequence(problem)
                                : initialiseFull(problem, extractSolution(seq, x_seq));
  NlpEvaluation e;
  e.resize(problem.structure());
  for (auto _ : state) {
    problem.evaluate(x, e);
    benchmark::DoNotOptimize(e.inequalities.data());
  }
  state.counters["objectives"] = problem.numObjectives();
}
BENCHMARK(BM_Evaluate<ProblemKind::kPose>)->Name("BM_PoseEvaluate")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Evaluate<ProblemKind::kSequence>)
    ->Name("BM_SequenceEvaluate")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Evaluate<ProblemKind::kFull>)->Name("BM_FullEvaluate")->Unit(benchmark::kMicrosecond);

}  // namespace
