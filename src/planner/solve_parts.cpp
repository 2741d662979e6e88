#include "planner/solve_parts.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"

namespace baustelle::planner {

BoundKind parseSolveBound(const std::string& name) {
  const std::optional<BoundKind> kind = parseBoundName(name);
  if (!kind || *kind == BoundKind::kStab)
    throw InputError("--bound", name, "unknown bound (use pose, seq, full or rrt)");
  return *kind;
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
                       const std::vector<std::string>& placed, BoundKind bound,
                       const SolvePartsOptions& options, std::uint64_t seed) {
  if (parts.empty()) throw InputError("--part", "", "no part to solve for");
  const std::vector<int> active = resolvePartIds(design, parts, "--part");
  const std::vector<int> built = resolvePartIds(design, placed, "--placed");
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

  const std::unique_ptr<komo::Bound> target =
      bound == BoundKind::kRrt ? std::unique_ptr<komo::Bound>(
                                     std::make_unique<motion::RrtBound>(options.bound, options.rrt))
                               : std::make_unique<komo::KomoBound>(bound, options.bound);
  komo::BoundQuery query;
  query.scene = &scene;
  query.skeleton = &skeleton;
  query.start = &start;
  query.placed = built;
  query.new_parts = active;

  SolveReport report;
  report.bound = target->kind();
  report.skeleton = komo::formatSkeleton(skeleton, design);
  komo::BoundVerdict seq;
  if (bound == BoundKind::kFull || bound == BoundKind::kRrt) {
    komo::KomoBound p_seq(BoundKind::kSeq, options.bound);
    seq = p_seq.solve(query, p_seq.defaultBudget(), rng);
    query.previous = &seq;
  }
  report.verdict = target->solve(query, target->defaultBudget(), rng);
  report.seq_seconds = seq.seconds;
  report.restarts = query.previous ? seq.restarts : report.verdict.restarts;
  report.solves = seq.solves + report.verdict.solves;
  report.seconds = seq.seconds + report.verdict.seconds;
  return report;
}

nlohmann::json toJson(const SolveReport& r, const Design& design) {
  const komo::BoundVerdict& v = r.verdict;
  nlohmann::json recheck = {{"ok", v.recheck.ok},
                            {"samples", v.recheck.samples},
                            {"violations", v.recheck.violations},
                            {"num_violations", v.recheck.num_violations}};
  recheck["min_distance"] = std::isfinite(v.recheck.min_distance)
                                ? nlohmann::json(v.recheck.min_distance)
                                : nlohmann::json(nullptr);
  const bool solved = !v.solution.times.empty();
  nlohmann::json j = {{"bound", boundName(r.bound)},
                      {"feasible", v.feasible},
                      {"reason", v.reason},
                      {"skeleton", r.skeleton},
                      {"seconds", r.seconds},
                      {"seq_seconds", r.seq_seconds},
                      {"restarts", r.restarts},
                      {"solves", r.solves},
                      {"cost", v.cost},
                      {"violation", v.violation},
                      {"recheck", recheck},
                      {"solution", solved ? komo::toJson(v.solution, design) : nullptr}};
  if (r.bound == BoundKind::kRrt) j["rrt"] = v.details;
  return j;
}

}  // namespace baustelle::planner
