#pragma once
// The independent plan verifier (`baustelle verify`): re-checks a plan from the file alone with
// its own forward kinematics (src/robot), exact signed distances (src/geometry) behind an AABB
// tree broadphase (src/collision) and the equilibrium LP (src/stability); never the planner's
// or komo's code. Checks (violation kinds in brackets):
//   [time]        t starts at 0 and strictly increases; subgoal spans are sample times, follow
//                 each other and cover the trajectory
//   [joint_limit] every sample within the plan's limits (which must lie inside the URDF's)
//   [velocity]    |dq| / dt within the URDF velocity limits between consecutive samples
//   [placement]   every part placed exactly once (with allow_incomplete: at most once, and
//                 every part that is picked is placed)
//   [grasp]       grasp records at sample times, chained per part without gaps, a robot holds
//                 one part at a time, the holder's tool touches the part at each grasp's ends
//   [pick]        at its first grasp the part is at its stock pose
//   [handover]    both holders give the same part pose at the handover, both touching it
//   [target]      at its placement the part (from its last grasp) is at its target pose
//   [collision]   no penetration deeper than penetration_tolerance anywhere along the linearly
//                 interpolated trajectories (contact_tolerance for a held part and the parts it
//                 has interfaces with, and the ground for a ground part: they are built flush),
//                 also against each temporary prop from t_installed to t_removed (a cylinder
//                 of options.prop_radius, plan/prop_body.hpp, built from the prop records),
//                 at a resolution where no point of a moving body or held part moves more than
//                 max_step and no joint turns more than max_angle_step between checked states
//                 (verify/sweep.hpp)
//   [insertion]   a part recorded as inserted along a line stays on it (position_tolerance,
//                 angle_tolerance) from the line's start to its placement, and the line's
//                 direction leaves its target without entering a partner placed before it
//   [support]     every placed part is a ground part or has a neighbour placed before it
//   [unstable]    only with require_stable: a placement after which the structure does not stand
//                 (rigid-block equilibrium LP); otherwise reported as information
// Reported besides: each subgoal's clearance (the smallest distance of a moving body or held part
// to the structure outside the contact phase, and where), and with robustness_samples the share
// of placements that stay collision-free when the robots' bases and joints are off by the given
// errors (verify/robustness.hpp).
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "verify/plan.hpp"
#include "verify/robustness.hpp"
#include "verify/sweep.hpp"

namespace baustelle::verify {

inline constexpr double kDegree = 3.14159265358979323846 / 180.0;

/// Tolerances and switches of verifyPlan. Metres, radians.
struct VerifyOptions {
  double position_tolerance = 1e-3;        ///< part poses at pick, handover, place
  double angle_tolerance = 0.1 * kDegree;  ///< the same, rotation
  double touch_tolerance = 1e-3;           ///< |tool-to-part distance| at a grasp's ends
  double max_step = 0.01;                  ///< m: displacement of any point between checks
  double max_angle_step = 0.5 * kDegree;   ///< rad: joint rotation between checks
  double penetration_tolerance = 1e-3;     ///< m: deeper overlaps are collisions
  /// m: penetration allowed between a held part and its interface partners (and the ground);
  /// < 0: the plan's options.contact_tolerance (its claim), else 1 mm.
  double contact_tolerance = -1;
  /// m: pairs within this are measured for the clearance report.
  double clearance_window = 0.1;
  /// Robustness check: perturbed replays per placement (0: none), their errors and seed.
  RobustnessOptions robustness;
  /// Skip a pair for the states in which it provably cannot collide (false: every candidate
  /// pair at every state; the same result, slower, for cross-checks).
  bool distance_skipping = true;
  double limit_tolerance = 1e-6;     ///< rad or m beyond a joint limit
  double velocity_tolerance = 0.01;  ///< fraction above a URDF velocity limit
  /// Parts never picked nor placed are not a violation (a plan being written, or a run that
  /// left parts unplaced).
  bool allow_incomplete = false;
  bool stability = true;  ///< run the equilibrium LP after every placement
  /// A placement after which the structure falls is a violation (always for a plan that claims
  /// --stability certify).
  bool require_stable = false;
  /// The connections of the LP; negative: the plan's claim (its options), else the design's
  /// default (stability/connections.hpp).
  double mu = -1;                   ///< friction coefficient
  double bolt_tension = -1;         ///< N per part-part interface
  double ground_bolt_tension = -1;  ///< N per ground interface
  int max_messages = 50;            ///< violations kept in the report (all are counted)
};

/// One violation: when (s, plan time; the first of an episode), what, which parts or bodies.
struct Violation {
  double t = 0;
  std::string kind;   ///< see the file comment
  std::string parts;  ///< part ids and/or robot bodies involved, e.g. "P012, crane/hook"
  std::string message;
};

/// A placement after which the structure would not stand without temporary support.
struct UnstableStep {
  int step = 0;  ///< index in placement order
  double t = 0;
  std::string part;                     ///< the part placed at this step
  double objective = 0;                 ///< imbalance, fraction of the free weight
  std::vector<std::string> unbalanced;  ///< parts that would fall
};

/// The temporary props of the plan (stability_check.hpp).
struct PropSummary {
  int installed = 0;
  int most_at_once = 0;
  int left_standing = 0;   ///< at the end of the plan
  double prop_hours = 0;   ///< sum over props of the plan time they stand, h
  bool certified = false;  ///< the plan claims --stability certify
};

/// A subgoal's smallest distance between a moving body or held part and the structure, outside
/// the contact phase (inf: nothing came within the clearance window).
struct Clearance {
  int subgoal = 0;
  double min_distance = std::numeric_limits<double>::infinity();
  double t = 0;
  std::string between;  ///< the two objects
};

struct VerifyReport {
  bool ok = true;
  std::vector<Violation> violations;  ///< sorted by time; at most max_messages
  int num_violations = 0;             ///< all of them
  int samples = 0;                    ///< trajectory samples
  long long states_checked = 0;       ///< interpolated states checked for collision
  long long distance_queries = 0;     ///< exact signed-distance evaluations
  double min_distance = 0;            ///< smallest signed distance of a checked pair, m (inf: none)
  int parts_placed = 0, parts_total = 0;
  bool complete = false;  ///< the plan's own claim
  bool stability_checked = false;
  std::vector<UnstableStep> unstable_steps;
  PropSummary props;
  std::vector<Clearance> clearance;  ///< per subgoal
  RobustnessReport robustness;       ///< when options.robustness.samples > 0
  double seconds = 0;                ///< wall time of verifyPlan
};

/// The sweep's settings from the verifier's: resolution, tolerances (the contact tolerance
/// resolved against the plan's claim). Throws InputError(plan file, "/options/contact_tolerance")
/// when the plan claims what is not a number in [0, limits::kMaxContactTolerance].
SweepOptions sweepOptions(const VerifyOptions& options, const PlanContext& plan);

/// Verifies plan (see the file comment).
VerifyReport verifyPlan(const PlanContext& plan, const VerifyOptions& options = {});

/// {"format": "baustelle-verify", "version": 1, "ok", "num_violations", "violations": [{"t",
/// "kind", "parts", "message"}], "samples", "states_checked", "distance_queries",
/// "min_distance", "parts_placed", "parts_total", "complete", "stability": {"checked",
/// "unstable_steps": [{"step", "t", "part", "objective", "unbalanced"}]}, "seconds"}.
nlohmann::json toJson(const VerifyReport& report);

/// Human-readable report: a summary line, one line per violation ("t=12.345 s  kind  parts:
/// message"), the unstable steps.
std::string toText(const VerifyReport& report);

}  // namespace baustelle::verify
