#pragma once
// What the planner writes into the plan (docs/plan-format.md): the header of a run and the record
// of a committed subgoal, with the solution's timing stretched to the robots' velocity limits.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "design/design.hpp"
#include "komo/bound.hpp"
#include "plan/plan_io.hpp"
#include "planner/candidates.hpp"
#include "planner/options.hpp"
#include "robot/model.hpp"
#include "site/layout.hpp"

namespace baustelle::planner {

/// The robot team and site a run plans for, as the plan names them.
struct TeamRecord {
  const RobotModel* crane = nullptr;
  const RobotModel* mobile = nullptr;
  std::string crane_urdf, mobile_urdf;            ///< relative to the data directory
  std::string crane_urdf_text, mobile_urdf_text;  ///< their bytes (hashed)
  std::string crane_tool, mobile_tool;            ///< tool frames
};

/// The plan's header: design_file "" for a generated design.
plan::Header planHeader(const Design& design, const std::string& design_file,
                        const TeamRecord& team, const SiteLayout& layout,
                        const PlannerOptions& options, std::uint64_t seed);

/// Per-bound work of one subgoal, over all its candidates and horizons.
struct SubgoalCounts {
  std::array<plan::BoundAttempts, kNumBoundKinds> attempts{};
  std::array<double, kNumBoundKinds> seconds{};  ///< kStab: logic and P_stab
  void add(const komo::BoundVerdict& v);
  void add(const SubgoalCounts& other);
};

/// How the search went for the committed subgoal.
struct SubgoalSearch {
  plan::CandidateCounts candidates;  ///< of the attempt that succeeded
  int n_h = 1;
  std::vector<int> failed_horizons;  ///< horizons given up before it
};

/// The record of committing `chosen` with verdict as subgoal index, starting at time t0 of
/// the plan: the solution's samples after its first, retimed (retimeToVelocityLimits), its
/// grasps and placements. With crew_seconds > 0 the subgoal opens with the crew's window (props
/// taken out and put in, docs/plan-format.md): one more sample at t0 + crew_seconds with the
/// robots where they were at t0, and the solution's motion after it.
plan::SubgoalBlock subgoalBlock(const Design& design, const TeamRecord& team, int index, double t0,
                                double crew_seconds, const Candidate& chosen,
                                const komo::BoundVerdict& verdict, const SubgoalSearch& search,
                                const SubgoalCounts& counts, double seconds);

/// Per-phase time scaling: phase k's slice interval dt is stretched (never shrunk) so that no
/// joint of either robot moves faster than its velocity limit times (1 - margin). Returns the new
/// slice times, starting at times[0]. q[r][s]: robot r's configuration at slice s; velocity[r]:
/// its limits. The path is unchanged, only its timing.
std::vector<double> retimeToVelocityLimits(const std::vector<double>& times, int slices_per_phase,
                                           const std::vector<std::vector<Eigen::VectorXd>>& q,
                                           const std::vector<Eigen::VectorXd>& velocity,
                                           double margin = 0.05);

}  // namespace baustelle::planner
