#pragma once
// The LGP planner (DESIGN.md 2-5): receding horizon over subgoals, each a limited-horizon tree
// search. One subgoal:
//   1. logic: enumerate, breadth-first, the skeletons that place n_h more parts from the current
//      symbolic state (support rule in the domain), within the expansion budget;
//   2. P_stab: rank them by psi; the epsilon rule decides how many (B') are collected;
//   3. geometry: the best candidate through P_pose -> P_seq -> P_full -> (P_RRT + smoothing); on
//      a failure the next candidate;
//   4. commit the first candidate that passes: its trajectory (re-timed so no joint exceeds its
//      velocity limit), grasps and placements are appended to the plan file, written atomically.
// Adaptive horizon: start at n_max; a subgoal that finds nothing retries at n_h - 1; two
// consecutive successes raise n_h by one (up to n_max). At n_h = 1 every supported part is tried
// before the run stops; it then reports the parts left and why (which bound failed for which
// candidate) and keeps the plan of everything placed.
//
// Reproducible: the random numbers of subgoal i, horizon n_h, candidate c come from a generator
// seeded by (seed, i, n_h, c), so a run resumed from its plan file continues exactly as the
// uninterrupted run would.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "logic/pddl_ast.hpp"
#include "planner/options.hpp"
#include "planner/plan_document.hpp"
#include "robot/model.hpp"

namespace baustelle::planner {

/// What the planner plans for. Pointers are not owned and must outlive the call.
struct PlanInput {
  const Design* design = nullptr;
  std::string design_file;  ///< as given by the user; "" for a generated design
  const RobotModel* crane = nullptr;
  const RobotModel* mobile = nullptr;
  /// URDF paths relative to the data directory ("robots/crane.urdf") and their text (hashed).
  std::string crane_urdf, mobile_urdf;
  std::string crane_urdf_text, mobile_urdf_text;
  const logic::Domain* domain = nullptr;
};

/// Reported after every subgoal attempt.
struct Progress {
  int placed = 0, total = 0;
  int subgoal = 0;              ///< committed subgoals so far
  int n_h = 1;                  ///< the horizon of the next attempt
  double elapsed = 0, eta = 0;  ///< s (this run; eta from the mean time per part so far)
  std::string message;          ///< what just happened, one line
};
using ProgressCallback = std::function<void(const Progress&)>;

/// A part the run could not place, and why.
struct Unplaced {
  std::string part;
  std::string reason;
};

struct PlanResult {
  bool complete = false;
  int placed = 0, total = 0;
  int subgoals = 0;
  std::vector<Unplaced> unplaced;
  nlohmann::json statistics;
  double seconds = 0;  ///< this run's wall time
};

/// Plans input with options and seed, writing the plan to out_path after every committed
/// subgoal. resume: a plan of the same design to continue (options and seed are then taken from
/// it, not from the arguments). Throws InputError for a resume plan of another design or robots.
PlanResult runPlanner(const PlanInput& input, const PlannerOptions& options, std::uint64_t seed,
                      const std::string& out_path, const nlohmann::json* resume,
                      const std::string& resume_file, const ProgressCallback& progress);

/// The reference paper's table row of a plan's statistics, as fixed-width text lines.
std::string formatStatistics(const nlohmann::json& statistics);

/// Per-phase time scaling: phase k's slice interval dt is stretched (never shrunk) so that no
/// joint of either robot moves faster than its velocity limit times (1 - margin). Returns the new
/// slice times, starting at times[0]. q[r][s]: robot r's configuration at slice s; velocity[r]:
/// its limits. The path is unchanged, only its timing.
std::vector<double> retimeToVelocityLimits(const std::vector<double>& times, int slices_per_phase,
                                           const std::vector<std::vector<Eigen::VectorXd>>& q,
                                           const std::vector<Eigen::VectorXd>& velocity,
                                           double margin = 0.05);

}  // namespace baustelle::planner
