#include "motion/solve_parts.hpp"

#include <algorithm>
#include <random>

#include "core/error.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"

namespace baustelle::motion {

RrtSolveReport solvePartsRrt(const Design& design, const RobotModel& crane,
                             const RobotModel& mobile, const std::vector<std::string>& parts,
                             const std::vector<std::string>& placed,
                             const komo::SolvePartsOptions& options, const RrtOptions& rrt,
                             std::uint64_t seed) {
  if (parts.empty()) throw InputError("--part", "", "no part to solve for");
  const std::vector<int> active = komo::resolvePartIds(design, parts, "--part");
  const std::vector<int> built = komo::resolvePartIds(design, placed, "--placed");
  for (const int p : active)
    if (std::find(built.begin(), built.end(), p) != built.end())
      throw InputError("--placed", design.parts[p].id, "part is both placed and to be placed");

  const SiteLayout layout = computeSiteLayout(design, crane, mobile, options.site);
  komo::SceneOptions scene_options;
  scene_options.part_scale = options.site.part_scale;
  scene_options.crane_tool = options.site.crane_tool;
  scene_options.mobile_tool = options.site.mobile_tool;
  const komo::Scene scene =
      komo::makeScene(design, crane, mobile, layout, built, active, scene_options);
  const komo::Skeleton skeleton = komo::sequentialSkeleton(active);
  const komo::StartState start = komo::siteStartState(layout);
  std::mt19937_64 rng(seed);

  RrtSolveReport out;
  komo::SolveReport& report = out.report;
  report.bound = komo::ProblemKind::kFull;
  report.skeleton = komo::formatSkeleton(skeleton, design);
  const komo::BoundResult seq = komo::solveSequence(scene, skeleton, start, options.bound, rng);
  const RrtBoundResult result = solveRrt(scene, skeleton, start, options.bound, rrt, rng, seq);
  out.stats = result.stats;
  report.seq_seconds = seq.seconds;
  report.restarts = seq.restarts;
  report.solves = seq.solves + result.bound.solves;
  report.seconds = seq.seconds + result.bound.seconds;
  report.feasible = result.bound.feasible;
  report.reason = result.bound.reason;
  report.cost = result.bound.cost;
  report.violation = result.bound.violation;
  report.recheck = result.bound.recheck;
  if (!result.bound.solution.times.empty())
    report.solution = komo::toJson(result.bound.solution, design);
  return out;
}

nlohmann::json toJson(const RrtStats& s) {
  std::vector<std::string> robots;
  for (const int r : s.robots) robots.push_back(r == 3 ? "both" : r == 1 ? "crane" : "mobile");
  return {{"used", s.used},
          {"seconds", s.seconds},
          {"rrt_seconds", s.rrt_seconds},
          {"phases", s.phases},
          {"tree_sizes", s.tree_sizes},
          {"iterations", s.iterations},
          {"robots", robots},
          {"phase_seconds", s.phase_seconds},
          {"path_length_before", s.path_length_before},
          {"path_length_shortcut", s.path_length_shortcut},
          {"path_length_after", s.path_length_after},
          {"smoothed", s.smoothed},
          {"smoothing_reason", s.smoothing_reason},
          {"validity_checks", s.validity_checks},
          {"failed_phase", s.failed_phase}};
}

}  // namespace baustelle::motion
