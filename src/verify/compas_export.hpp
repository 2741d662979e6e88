#pragma once
// The COMPAS export (`baustelle export PLAN --compas OUT.json`, docs/plan-format.md "COMPAS
// export"): the plan's design as a compas_assembly Assembly (design/io_compas.hpp writes the
// blocks) whose nodes carry the placement order, the subgoal ("step") of each block and its
// temporary props, and whose attributes carry the robots' motions as compas_fab JointTrajectory
// data, one per robot and phase. compas.json_load reads it (with compas_assembly and compas_fab
// installed); our COMPAS importer reads its blocks back.
//
// It lives here, beside the frames export, because it needs what only a read plan has (the
// design found from the plan, the robot models for joint types); the COMPAS layout of the blocks
// is the design module's, next to its COMPAS reader.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "verify/plan.hpp"

namespace baustelle::verify {

/// One phase of a subgoal: the samples begin..end (inclusive; consecutive phases share their
/// boundary sample) of one action of its skeleton.
struct PlanPhase {
  int subgoal = 0;
  int index = 0;       ///< within the subgoal, 0-based
  std::string action;  ///< "(pick crane P000)", or "" when the samples do not split by action
  int part = -1;       ///< the design index of the part the action moves, or -1
  int begin = 0, end = 0;
};

/// The phases of every subgoal in order. A subgoal of A actions splits into its actions when its
/// samples are P_full's grid: n_t samples an action (the plan's options.n_t, the slices per
/// phase, which the planner keeps when it retimes; without that option span / A), with every
/// grasp end and placement inside it on the grid. Any other subgoal is split at those switch
/// samples, its phases then unnamed. Throws InputError(plan file, "/subgoals/i/t_begin", ...)
/// when a subgoal's span is not made of sample times, InputError(plan file, "/trajectory/t/k",
/// ...) when a time within one is before the one before it.
std::vector<PlanPhase> planPhases(const PlanContext& plan);

/// The document (file comment; layout in docs/plan-format.md). Throws InputError(plan file,
/// "/props/k/part", ...) for a prop under a part the design does not have.
nlohmann::json exportCompas(const PlanContext& plan);

}  // namespace baustelle::verify
