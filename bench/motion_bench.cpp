// P_RRT on the default pavilion (generateDesign("buga", {}, 1)):
//   BM_RrtPavilionSurvey  for parts from the feet to the crown (each with its neighbours below
//                         placed): P_seq, P_full, and P_RRT (our settings) on the same P_seq
//                         solution; median RRT-Connect time per phase, the share of placements
//                         where P_full failed and P_RRT rescued them, and OMPL's RRT-Connect
//                         with its own defaults (time budget, its discrete motion validator,
//                         GNAT, its RNG) on the same phases: the ratio of the medians. A
//                         slotted-wall case (the narrow passage of src/motion/test) is added.
//   BM_ValidityCheck      our per-state validity check (FK of both robots, held part, all
//                         pairs) in the handover phase of a foot part: uniformly random states
//                         (/0, most fail early) and the valid states of its P_full path (/1).
// One iteration for the survey (it is a table, not a micro benchmark).

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "design/generate.hpp"
#include "komo/bounds.hpp"
#include "komo/scene.hpp"
#include "komo/test/fixture.hpp"
#include "motion/rrt.hpp"
#include "motion/validity.hpp"
#include "robot/kinematics.hpp"
#include "robot/urdf.hpp"
#include "site/layout.hpp"

namespace {

using namespace baustelle;
using namespace baustelle::komo;

using test::neighboursBelow;
using test::pavilion;
using test::World;

Scene sceneFor(const World& w, int part) {
  const std::vector<int> active = {part};
  return makeScene(w.design, w.crane, w.mobile, w.layout, neighboursBelow(w.design, part), active);
}

// The slotted wall of src/motion/test/rrt_test.cpp across the handover sweep of part.
void addSlottedWall(Scene& scene, const Solution& s) {
  Pose X_HP = Pose::Identity();
  for (const auto& g : s.grasps)
    if (g.robot == kCrane) X_HP = g.X_HP;
  RobotData data(scene.model(kCrane));
  data.X_WB = scene.robots[kCrane].X_WB;
  const auto partAt = [&](double u) -> Vec3 {
    forwardKinematics(scene.model(kCrane), data, (1 - u) * s.q[kCrane][2] + u * s.q[kCrane][3]);
    return (data.X_WL[scene.robots[kCrane].tool_frame] * X_HP).translation();
  };
  const Vec3 p = partAt(0.5);
  Vec3 t = partAt(0.55) - partAt(0.45);
  t.z() = 0;
  t.normalize();
  const Vec3 n(-t.y(), t.x(), 0);
  for (const auto& [n0, n1] : {std::pair{-3.0, 9.0}, std::pair{-10.0, -6.0}}) {
    StaticObject o;
    o.shape = Box{Vec3(0.4, n1 - n0, 12.0)};
    o.X_WS = Pose::Identity();
    o.X_WS.linear().col(0) = t;
    o.X_WS.linear().col(1) = n;
    o.X_WS.linear().col(2) = Vec3::UnitZ();
    o.X_WS.translation() = Vec3(p.x(), p.y(), 6.0) + 0.5 * (n0 + n1) * n;
    o.box = boundingBox(o.shape, o.X_WS);
    o.name = "wall";
    scene.statics.push_back(o);
    const int id = static_cast<int>(scene.statics.size()) - 1;
    scene.collision.add(CollisionObject{o.shape, o.X_WS, -1000 - id, id});
  }
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

const std::vector<std::string> kSpread = {
    "P371", "P361", "P351", "P341", "P331", "P321", "P301", "P281", "P261", "P241", "P221",
    "P201", "P171", "P151", "P131", "P121", "P101", "P081", "P071", "P061", "P051", "P041"};

void BM_RrtPavilionSurvey(benchmark::State& state) {
  const World& w = pavilion();
  for (auto _ : state) {
    std::vector<double> ours_phase, ompl_phase, ratio, ours_total, smooth_total;
    int placements = 0, full_failed = 0, rescued = 0, rrt_ok = 0, ompl_ok = 0, ompl_recheck = 0,
        smoothed = 0;
    long checks = 0;
    std::printf("%-10s | %-6s | %-28s | %-30s | %s\n", "part", "P_full", "P_RRT (ours) s, trees",
                "phase s (ours)", "phase s (OMPL defaults)");
    for (int c = 0; c <= static_cast<int>(kSpread.size()); ++c) {
      const bool walled = c == static_cast<int>(kSpread.size());
      const std::string id = walled ? "P371+wall" : kSpread[c];
      const int part = w.design.indexOf(walled ? "P371" : id);
      Scene scene = sceneFor(w, part);
      const Skeleton skeleton = sequentialSkeleton({part});
      const StartState start = siteStartState(w.layout);
      BoundOptions options;
      std::mt19937_64 rng(1);
      const BoundVerdict seq = solveSequence(scene, skeleton, start, options, rng);
      if (!seq.feasible) {
        std::printf("%-10s | P_seq infeasible, skipped\n", id.c_str());
        continue;
      }
      if (walled) addSlottedWall(scene, seq.solution);
      ++placements;
      const BoundVerdict full = solveFull(scene, skeleton, start, options, rng, &seq);
      motion::RrtOptions ours;
      std::mt19937_64 rng_rrt(2);
      const motion::RrtRun r = motion::runRrt(scene, skeleton, start, options, ours, rng_rrt, seq);
      motion::RrtOptions defaults;
      defaults.ompl_defaults = true;
      defaults.smooth = false;
      defaults.t_max = 5.0;
      std::mt19937_64 rng_ompl(2);
      const motion::RrtRun d =
          motion::runRrt(scene, skeleton, start, options, defaults, rng_ompl, seq);
      if (!full.feasible) ++full_failed;
      if (!full.feasible && r.bound.feasible) ++rescued;
      if (r.bound.feasible) ++rrt_ok;
      if (r.stats.smoothed) ++smoothed;
      if (d.stats.failed_phase < 0 && d.stats.used) ++ompl_ok;
      if (d.bound.feasible) ++ompl_recheck;
      checks += r.stats.validity_checks;
      ours_total.push_back(r.stats.seconds);
      std::string ours_s, ompl_s, trees;
      for (std::size_t k = 0; k < r.stats.phase_seconds.size(); ++k) {
        ours_phase.push_back(r.stats.phase_seconds[k]);
        ours_s += fmt::format("{:.3f} ", r.stats.phase_seconds[k]);
        trees += fmt::format("{} ", r.stats.tree_sizes[k]);
        if (k < d.stats.phase_seconds.size() && d.stats.phase_seconds[k] > 0)
          ratio.push_back(r.stats.phase_seconds[k] / d.stats.phase_seconds[k]);
      }
      for (const double s : d.stats.phase_seconds) {
        ompl_phase.push_back(s);
        ompl_s += fmt::format("{:.3f} ", s);
      }
      std::printf("%-10s | %-6s | %d %6.3f %s%-14s | %-30s | %s%s\n", id.c_str(),
                  full.feasible ? "ok" : "FAIL", r.bound.feasible, r.stats.seconds,
                  r.stats.smoothed ? "sm " : "sc ", trees.c_str(), ours_s.c_str(), ompl_s.c_str(),
                  d.bound.feasible ? "" : "(re-check failed or not found)");
    }
    const double n = std::max(1, placements);
    std::printf(
        "%d placements: P_full failed %d, P_RRT rescued %d of them; P_RRT feasible %d (smoothed "
        "%d)\n",
        placements, full_failed, rescued, rrt_ok, smoothed);
    std::printf(
        "RRT-Connect per phase: ours median %.4f s (p90 %.4f), OMPL defaults median %.4f s (p90 "
        "%.4f); median ratio ours/OMPL %.2f; OMPL defaults connected %d, passed the re-check %d\n",
        quantile(ours_phase, 0.5), quantile(ours_phase, 0.9), quantile(ompl_phase, 0.5),
        quantile(ompl_phase, 0.9), quantile(ratio, 0.5), ompl_ok, ompl_recheck);
    std::printf("validity checks of ours (RRT, shortcuts, re-sampling): %ld\n", checks);
    state.counters["placements"] = placements;
    state.counters["full_failed"] = full_failed;
    state.counters["rescued_share"] = full_failed ? static_cast<double>(rescued) / full_failed : 0;
    state.counters["rrt_feasible_share"] = rrt_ok / n;
    state.counters["ours_phase_median_s"] = quantile(ours_phase, 0.5);
    state.counters["ompl_phase_median_s"] = quantile(ompl_phase, 0.5);
    state.counters["ratio_ours_ompl"] = quantile(ratio, 0.5);
    state.counters["ours_total_median_s"] = quantile(ours_total, 0.5);
  }
}
BENCHMARK(BM_RrtPavilionSurvey)->Iterations(1)->Unit(benchmark::kSecond);

void BM_ValidityCheck(benchmark::State& state) {
  const World& w = pavilion();
  const int part = w.design.indexOf("P371");
  const Scene scene = sceneFor(w, part);
  const Skeleton skeleton = sequentialSkeleton({part});
  std::mt19937_64 rng(1);
  const BoundVerdict seq = solveSequence(scene, skeleton, siteStartState(w.layout), {}, rng);
  if (!seq.feasible) {
    state.SkipWithError("P_seq infeasible");
    return;
  }
  motion::PhaseValidity validity(scene, seq.solution, 2, 1e-3);  // handover: both robots move
  std::vector<std::array<Eigen::VectorXd, kNumRobots>> states(1024);
  for (auto& q : states)
    for (int r = 0; r < kNumRobots; ++r) {
      const RobotModel& m = scene.model(r);
      q[r].resize(m.nq);
      for (int i = 0; i < m.nq; ++i) {
        const double lo = std::isfinite(m.q_lower[i]) ? m.q_lower[i] : -M_PI;
        const double hi = std::isfinite(m.q_upper[i]) ? m.q_upper[i] : M_PI;
        q[r][i] = std::uniform_real_distribution<double>(lo, hi)(rng);
      }
    }
  if (state.range(0) == 1) {
    // Valid states: the handover phase of the P_full path (every pair is then evaluated).
    const BoundVerdict full =
        solveFull(scene, skeleton, siteStartState(w.layout), BoundOptions{}, rng, &seq);
    if (!full.feasible) {
      state.SkipWithError("P_full infeasible");
      return;
    }
    states.clear();
    const int n = full.solution.slices_per_phase;
    for (int t = 2 * n; t <= 3 * n; ++t)
      states.push_back({full.solution.q[kCrane][t], full.solution.q[kMobile][t]});
  }
  std::size_t k = 0;
  long valid = 0;
  for (auto _ : state) {
    validity.setConfiguration(states[k++ % states.size()]);
    const bool ok = validity.valid();
    valid += ok;
    benchmark::DoNotOptimize(ok);
  }
  state.counters["valid_share"] = static_cast<double>(valid) / state.iterations();
}
// Arg 0: uniformly random states (most fail early); 1: the valid states of a P_full path.
BENCHMARK(BM_ValidityCheck)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
