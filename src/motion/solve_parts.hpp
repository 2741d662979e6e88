#pragma once
// One call for `baustelle solve ... --bound rrt`: like komo::solveParts (site layout, scene with
// the placed parts, the sequential skeleton of the given parts from the site's start), it runs
// P_seq and then P_RRT (motion/rrt.hpp) on its solution, and reports like the other bounds plus
// the RRT statistics.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "komo/solve_parts.hpp"
#include "motion/rrt.hpp"

namespace baustelle::motion {

/// What solvePartsRrt found: the common report (bound "full": the solution is on the P_full
/// grid; seconds include the P_seq, seq_seconds is the P_seq's) and P_RRT's statistics.
struct RrtSolveReport {
  komo::SolveReport report;
  RrtStats stats;
};

/// P_seq then P_RRT for placing `parts` (ids, in this order) with `placed` (ids) built. Throws
/// InputError naming the flag and the id for an unknown id, a part listed twice or both placed
/// and to be placed, or an empty part list.
RrtSolveReport solvePartsRrt(const Design& design, const RobotModel& crane,
                             const RobotModel& mobile, const std::vector<std::string>& parts,
                             const std::vector<std::string>& placed,
                             const komo::SolvePartsOptions& options, const RrtOptions& rrt,
                             std::uint64_t seed);

/// JSON form of the statistics: {"used", "seconds", "rrt_seconds", "phases", "tree_sizes",
/// "iterations", "robots" (per planned phase: "crane", "mobile" or "both"), "phase_seconds",
/// "path_length_before", "path_length_shortcut", "path_length_after", "smoothed",
/// "smoothing_reason", "validity_checks", "failed_phase"}.
nlohmann::json toJson(const RrtStats& stats);

}  // namespace baustelle::motion
