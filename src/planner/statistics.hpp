#pragma once
// The run's statistics (the reference paper's Table I) from the plan's subgoals.

#include <string>

#include "plan/plan.hpp"

namespace baustelle::planner {

/// Statistics of a plan so far: % restarts over the P_pose and P_seq calls, % P_RRT over the
/// committed subgoals, time per bound (P_RRT and P_full together, as the paper's table), n_h per
/// subgoal. parts_total is the design's part count as the plan records it.
plan::Statistics statisticsOf(const plan::Plan& plan);

/// The table row as fixed-width text lines.
std::string formatStatistics(const plan::Statistics& statistics);

}  // namespace baustelle::planner
