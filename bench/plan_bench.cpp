// The plan writer over a whole run of the pavilion's size (376 subgoals of 80 samples, an 8 MB
// file; docs/plan-format.md "The journal"): the file rewritten whole after every subgoal (the
// writer before journals, range 0) against PlanWriter::checkpoint and one final write (range 1).
// Counter "MB": the bytes a run passes to write(2), the file's and the journal's. The time
// includes building the records (the same in both).

#include <unistd.h>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "core/file.hpp"
#include "core/hash.hpp"
#include "plan/plan_io.hpp"

namespace {

using namespace baustelle;
using namespace baustelle::plan;

constexpr int kSubgoals = 376, kSamples = 80, kCraneJoints = 5, kMobileJoints = 7;

Header pavilionHeader() {
  Header h;
  h.design = {"buga", kSubgoals, fnv1a64("design"), std::nullopt, std::nullopt};
  auto robot = [](const char* urdf, const char* tool, int n) {
    return RobotRecord{urdf,
                       fnv1a64(urdf),
                       {0, 0, 0, 1, 0, 0, 0},
                       tool,
                       std::vector<std::string>(n, "joint"),
                       std::vector<double>(n, -1),
                       std::vector<double>(n, 1)};
  };
  h.robots[kCrane] = robot("robots/crane.urdf", "crane_hook", kCraneJoints);
  h.robots[kMobile] = robot("robots/mobile.urdf", "mobile_gripper", kMobileJoints);
  h.site.part_scale = 1;
  for (int i = 0; i < kSubgoals; ++i)
    h.site.stock.push_back({fmt::format("P{:03}", i), {0.1 * i, 0.2, 0.3, 1, 0, 0, 0}});
  h.options = {{"n_max", 2}};
  return h;
}

/// Subgoal i: one part, kSamples samples after t, two grasps, a placement.
SubgoalBlock subgoal(int i, double t) {
  SubgoalBlock b;
  const std::string part = fmt::format("P{:03}", i);
  b.subgoal.index = i;
  b.subgoal.parts = {part};
  b.subgoal.skeleton = fmt::format(
      "(pick crane {0}) (liftUp crane {0}) (handover crane mobile {0}) (place mobile {0})", part);
  b.subgoal.t_begin = t;
  for (int s = 0; s < kSamples; ++s) {
    t += 0.123456789;
    b.samples.t.push_back(t);
    b.samples.q[kCrane].push_back(Eigen::VectorXd::Random(kCraneJoints));
    b.samples.q[kMobile].push_back(Eigen::VectorXd::Random(kMobileJoints));
  }
  b.subgoal.t_end = t;
  b.grasps.push_back({part, kCrane, t - 3, t - 2, {0.1, 0, 0}, {1, 0, 0, 0}, i});
  b.grasps.push_back({part, kMobile, t - 2, t, {0.1, 0, 0}, {1, 0, 0, 0}, i});
  b.placements.push_back({part, t, i, std::nullopt});
  return b;
}

/// The bytes this process has passed to write(2) so far (/proc/self/io "wchar").
double writtenBytes() {
  std::ifstream io("/proc/self/io");
  std::string key;
  double value = 0;
  while (io >> key >> value)
    if (key == "wchar:") return value;
  return 0;
}

/// A whole run's writes to a file in the temporary folder; range(0): 1 with the journal.
void BM_PlanWriterRun(benchmark::State& state) {
  const bool journal = state.range(0) == 1;
  const std::string path =
      (std::filesystem::temp_directory_path() / fmt::format("plan_bench_{}.json", ::getpid()))
          .string();
  double bytes = 0;
  for (auto _ : state) {
    PlanWriter w(startPlan(pavilionHeader(), Eigen::VectorXd::Zero(kCraneJoints),
                           Eigen::VectorXd::Zero(kMobileJoints)));
    const double before = writtenBytes();
    for (int i = 0; i < kSubgoals; ++i) {
      w.append(subgoal(i, w.plan().trajectory.t.back()));
      w.status().statistics.n_h.push_back(1);
      if (journal)
        w.checkpoint(path);
      else
        w.write(path);
    }
    w.status().complete = true;
    w.write(path);
    bytes = writtenBytes() - before;
  }
  removeFile(path);
  state.counters["MB"] = bytes / 1e6;
}
BENCHMARK(BM_PlanWriterRun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
