#pragma once
// One call for the CLI (`baustelle solve --design FILE --part ID[,ID...] [--placed ID,...]
// --bound pose|seq|full --seed S --out FILE`): lays out the site, builds the scene with the
// placed parts, the sequential skeleton (pick, liftUp, handover, place per part, in the given
// order) from the site's start configurations, runs the bound and returns the verdict, times,
// restarts, violation, the re-check and the solution as JSON.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "komo/bounds.hpp"
#include "robot/model.hpp"
#include "site/layout.hpp"

namespace baustelle::komo {

/// Options of solveParts: the bound's, and the site layout's (its part_scale is used for the
/// scene too).
struct SolvePartsOptions {
  BoundOptions bound;
  SiteOptions site;
};

/// What solveParts found.
struct SolveReport {
  ProblemKind bound = ProblemKind::kSequence;
  bool feasible = false;
  std::string reason;      ///< why not ("" when feasible)
  std::string skeleton;    ///< formatSkeleton of the solved skeleton
  double seconds = 0;      ///< total wall time of the bound(s), s (P_full includes its P_seq)
  double seq_seconds = 0;  ///< P_full only: the P_seq it was initialised from
  int restarts = 0;        ///< of P_pose / P_seq (P_full: of its P_seq)
  int solves = 0;          ///< NLP solves
  double cost = 0;
  double violation = 0;     ///< max constraint violation of the solution
  RecheckReport recheck;    ///< independent re-check of the solution
  nlohmann::json solution;  ///< toJson(Solution) (null when no solve ran)
};

/// "pose", "seq" or "full" to a ProblemKind; throws InputError("--bound", value, ...) otherwise.
ProblemKind parseBoundKind(const std::string& name);

/// Design indices of part ids given with flag (e.g. "--part"). Throws InputError(flag, id, ...)
/// for an unknown id or one listed twice.
std::vector<int> resolvePartIds(const Design& design, const std::vector<std::string>& ids,
                                const char* flag);

/// Solves placing `parts` (ids, in this order) with `placed` (ids) already built. Throws
/// InputError naming the flag and the id for an unknown id, a part listed twice or both placed
/// and to be placed, or an empty part list.
SolveReport solveParts(const Design& design, const RobotModel& crane, const RobotModel& mobile,
                       const std::vector<std::string>& parts,
                       const std::vector<std::string>& placed, ProblemKind bound,
                       const SolvePartsOptions& options, std::uint64_t seed);

/// JSON form of a report: {"bound", "feasible", "reason", "skeleton", "seconds", "seq_seconds",
/// "restarts", "solves", "cost", "violation", "recheck": {"ok", "samples", "min_distance",
/// "violations"}, "solution"}.
nlohmann::json toJson(const SolveReport& report);

}  // namespace baustelle::komo
