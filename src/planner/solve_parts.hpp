#pragma once
// One call for `baustelle solve --design FILE --part ID[,ID...] [--placed ID,...] --bound
// pose|seq|full|rrt --seed S --out FILE`: lays out the site, builds the scene with the placed
// parts, the sequential skeleton (pick, liftUp, handover, place per part, in the given order)
// from the site's start configurations, and runs the bound through the hierarchy's bounds:
// P_pose or P_seq alone; P_full and P_RRT from a P_seq solved first (as the planner does).

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "komo/bounds.hpp"
#include "motion/rrt.hpp"
#include "robot/model.hpp"
#include "site/layout.hpp"

namespace baustelle::planner {

/// Options of solveParts: the bounds', P_RRT's and the site layout's (its part_scale is used
/// for the scene too).
struct SolvePartsOptions {
  komo::BoundOptions bound;
  motion::RrtOptions rrt;
  SiteOptions site;
};

/// What solveParts found.
struct SolveReport {
  BoundKind bound = BoundKind::kSeq;
  std::string skeleton;        ///< formatSkeleton of the solved skeleton
  komo::BoundVerdict verdict;  ///< the bound's
  double seconds = 0;          ///< total wall time, s (P_full, P_RRT: with their P_seq)
  double seq_seconds = 0;      ///< P_full, P_RRT: the P_seq they started from
  int restarts = 0;            ///< of P_pose / P_seq (P_full, P_RRT: of their P_seq)
  int solves = 0;              ///< NLP solves, P_seq's included
};

/// "pose", "seq", "full" or "rrt"; throws InputError("--bound", value, ...) otherwise.
BoundKind parseSolveBound(const std::string& name);

/// Design indices of part ids given with flag (e.g. "--part"). Throws InputError(flag, id, ...)
/// for an unknown id or one listed twice.
std::vector<int> resolvePartIds(const Design& design, const std::vector<std::string>& ids,
                                const char* flag);

/// Solves placing `parts` (ids, in this order) with `placed` (ids) already built. Throws
/// InputError naming the flag and the id for an unknown id, a part listed twice or both placed
/// and to be placed, or an empty part list.
SolveReport solveParts(const Design& design, const RobotModel& crane, const RobotModel& mobile,
                       const std::vector<std::string>& parts,
                       const std::vector<std::string>& placed, BoundKind bound,
                       const SolvePartsOptions& options, std::uint64_t seed);

/// JSON form of a report: {"bound", "feasible", "reason", "skeleton", "seconds", "seq_seconds",
/// "restarts", "solves", "cost", "violation", "recheck": {"ok", "samples", "min_distance",
/// "violations", "num_violations"}, "solution" (null when no solve ran)} and, for P_RRT,
/// "rrt": its statistics.
nlohmann::json toJson(const SolveReport& report, const Design& design);

}  // namespace baustelle::planner
