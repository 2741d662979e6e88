#include "komo/solve_parts.hpp"

#include <algorithm>
#include <random>

#include <fmt/format.h>

#include "core/error.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"

namespace baustelle::komo {

ProblemKind parseBoundKind(const std::string& name) {
  if (name == "pose") return ProblemKind::kPose;
  if (name == "seq") return ProblemKind::kSequence;
  if (name == "full") return ProblemKind::kFull;
  throw InputError("--bound", name, "unknown bound (use pose, seq, full or rrt)");
}

std::vector<int> resolvePartIds(const Design& design, const std::vector<std::string>& ids,
                                const char* flag) {
  std::vector<int> out;
  for (const std::string& id : ids) {
    const int i = design.indexOf(id);
    if (i < 0) throw InputError(flag, id, "no part with this id in the design");
    if (std::find(out.begin(), out.end(), i) != out.end())
      throw InputError(flag, id, "part listed twice");
    out.push_back(i);
  }
  return out;
}

SolveReport solveParts(const Design& design, const RobotModel& crane, const RobotModel& mobile,
                       const std::vector<std::string>& parts,
                       const std::vector<std::string>& placed, ProblemKind bound,
                       const SolvePartsOptions& options, std::uint64_t seed) {
  if (parts.empty()) throw InputError("--part", "", "no part to solve for");
  const std::vector<int> active = resolvePartIds(design, parts, "--part");
  const std::vector<int> built = resolvePartIds(design, placed, "--placed");
  for (const int p : active)
    if (std::find(built.begin(), built.end(), p) != built.end())
      throw InputError("--placed", design.parts[p].id, "part is both placed and to be placed");

  const SiteLayout layout = computeSiteLayout(design, crane, mobile, options.site);
  SceneOptions scene_options;
  scene_options.part_scale = options.site.part_scale;
  scene_options.crane_tool = options.site.crane_tool;
  scene_options.mobile_tool = options.site.mobile_tool;
  const Scene scene = makeScene(design, crane, mobile, layout, built, active, scene_options);
  const Skeleton skeleton = sequentialSkeleton(active);
  const StartState start = siteStartState(layout);
  std::mt19937_64 rng(seed);

  SolveReport report;
  report.bound = bound;
  report.skeleton = formatSkeleton(skeleton, design);
  BoundResult result;
  if (bound == ProblemKind::kFull) {
    const BoundResult seq = solveSequence(scene, skeleton, start, options.bound, rng);
    result = solveFull(scene, skeleton, start, options.bound, rng, &seq);
    report.seq_seconds = seq.seconds;
    report.restarts = seq.restarts;
    report.solves = seq.solves + result.solves;
    report.seconds = seq.seconds + result.seconds;
  } else {
    result = solveBound(bound, scene, skeleton, start, options.bound, rng);
    report.restarts = result.restarts;
    report.solves = result.solves;
    report.seconds = result.seconds;
  }
  report.feasible = result.feasible;
  report.reason = result.reason;
  report.cost = result.cost;
  report.violation = result.violation;
  report.recheck = result.recheck;
  if (result.solves > 0) report.solution = toJson(result.solution, design);
  return report;
}

nlohmann::json toJson(const SolveReport& r) {
  nlohmann::json recheck = {{"ok", r.recheck.ok},
                            {"samples", r.recheck.samples},
                            {"violations", r.recheck.violations},
                            {"num_violations", r.recheck.num_violations}};
  recheck["min_distance"] = std::isfinite(r.recheck.min_distance)
                                ? nlohmann::json(r.recheck.min_distance)
                                : nlohmann::json(nullptr);
  return {{"bound", problemName(r.bound)}, {"feasible", r.feasible}, {"reason", r.reason},
          {"skeleton", r.skeleton},        {"seconds", r.seconds},   {"seq_seconds", r.seq_seconds},
          {"restarts", r.restarts},        {"solves", r.solves},     {"cost", r.cost},
          {"violation", r.violation},      {"recheck", recheck},     {"solution", r.solution}};
}

}  // namespace baustelle::komo
