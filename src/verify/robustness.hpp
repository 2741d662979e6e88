#pragma once
// The robustness check (issue 13): a plan is executed with errors. Each placement's subgoal is
// replayed `samples` times with both robots' base poses off by up to position_error (a random
// offset in the ball) and angle_error (a rotation about a random axis) and every joint off by up
// to angle_error (revolute) or position_error (prismatic), constant over the replay; a replay is
// collision-free when the collision sweep (verify/sweep.hpp) finds no penetration beyond the
// penetration tolerance, not counting the contacts the plan makes on purpose (a held part with
// its partners, the ground and the tools; the tools with the parts they handle). Seeded: the
// same seed gives the same report.

#include <cstdint>
#include <string>
#include <vector>

#include "verify/plan.hpp"
#include "verify/sweep.hpp"

namespace baustelle::verify {

struct RobustnessOptions {
  int samples = 0;                             ///< replays per placement (0: no check)
  double position_error = 5e-3;                ///< m
  double angle_error = 3.4906585039886592e-3;  ///< rad (0.2 degree)
  std::uint64_t seed = 1;
};

/// One placement's replays.
struct PlacementRobustness {
  int subgoal = 0;
  std::string parts;  ///< the subgoal's parts
  int free = 0;       ///< collision-free replays
  int samples = 0;
  std::string collision;  ///< the first collision of a failed replay ("" if none)
};

struct RobustnessReport {
  bool checked = false;
  int placements = 0;         ///< subgoals replayed
  int robust_placements = 0;  ///< of them, collision-free in every replay
  int samples = 0, free_samples = 0;
  std::vector<PlacementRobustness> per_placement;
  double share() const { return placements > 0 ? double(robust_placements) / placements : 1; }
};

/// The robustness check of every subgoal of plan (file comment) with the sweep's settings.
RobustnessReport checkRobustness(const PlanContext& plan, const SweepOptions& sweep,
                                 const RobustnessOptions& options);

}  // namespace baustelle::verify
