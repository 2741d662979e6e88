#pragma once
// Every option of the LGP planner (DESIGN.md 4-5), with its documented default. The plan file
// records them under "options" with the CLI's flag names (toJson), and `--resume` reads them back
// (optionsFromJson), so a resumed run continues with exactly the options it started with.
//
// Determinism: every budget that decides what the plan contains is a count (expansions,
// candidates, restarts, NLP iterations). The wall-clock budgets (t_max_*) are safety nets set
// well above what a count-bounded solve needs; a run that hits one says so in its log.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "komo/bounds.hpp"
#include "motion/rrt.hpp"
#include "stability/bound.hpp"
#include "stability/connections.hpp"
#include "stability/props.hpp"

namespace baustelle::planner {

/// How stability decides (--stability).
enum class StabilityMode {
  kCertify,  ///< a candidate is admissible only if every state it leaves stands with its props
  kRank,     ///< psi only ranks the candidates (the reference paper's planner)
};

/// "certify", "rank"; nullopt otherwise.
std::optional<StabilityMode> parseStabilityMode(std::string_view name);
std::string_view toString(StabilityMode mode);

struct PlannerOptions {
  /// Stability cost that ranks candidate skeletons (--psi).
  PsiKind psi = PsiKind::kNeighbors;
  /// --stability (issue 14): with kCertify a candidate subgoal is admissible only if the state
  /// after each of its parts stands with the temporary props then standing plus the fewest new
  /// ones (stability/props.hpp); the number of new props ranks first, psi second. Each prop
  /// comes out after the first subgoal after which the structure stands without it.
  /// Not yet the default: on the pavilion its LPs cost more than the geometry (issue 14's
  /// closing note has the numbers); it becomes the default once they are incremental.
  StabilityMode stability = StabilityMode::kRank;
  /// The connections the certificate assumes (docs/design-format.md, "Connections"): friction
  /// coefficient of every interface (--mu), tension capacity in N of every part-part interface
  /// (--bolt-tension) and of every ground interface (--ground-bolt-tension). Negative: the
  /// design's default (connectionDefaults); the plan records the values used.
  double mu = -1;
  double bolt_tension = -1;
  double ground_bolt_tension = -1;
  /// The temporary props (--prop-capacity, --prop-max-length, --prop-radius,
  /// --prop-event-seconds).
  PropOptions props;
  /// Longest horizon n_max (--n-max): parts placed per subgoal at most; the adaptive horizon
  /// starts here, drops by one when a subgoal finds nothing, and climbs back after two
  /// consecutive successes.
  int n_max = 1;

  // Tree search per subgoal (DESIGN.md 5).
  /// Logic node expansions per subgoal (--expansions).
  std::size_t max_expansions = 200'000;
  /// |B'| minimum before the epsilon rule may stop collecting (--min-candidates).
  int min_candidates = 4;
  /// The epsilon rule: collecting stops once |B'| >= min_candidates and the psi gap between the
  /// second-best and the best skeleton is at most epsilon * |B'| / min_candidates (the tolerated
  /// gap grows with the number of skeletons seen) (--epsilon).
  double epsilon = 0.25;
  /// Candidates evaluated through the geometric bounds per subgoal at n_h > 1 before the horizon
  /// is shortened (--max-candidates). At n_h = 1 every supported part is tried before the run
  /// gives up, so a buildable part is never missed.
  int max_candidates = 6;

  // Geometric bounds.
  bool use_rrt = true;  ///< P_RRT when P_full fails (--no-rrt disables)
  /// P_RRT's options; max_iterations per phase is --rrt-iterations (the deterministic budget).
  motion::RrtOptions rrt;
  /// RRT-Connect iterations per phase when a part whose bounds failed before (alone or in a
  /// longer subgoal) is tried again (--rrt-retry-iterations): by then the shell has closed
  /// around it, so it gets the larger budget (its time safety net grows in proportion).
  int rrt_retry_iterations = 10'000;
  /// P_pose and P_seq restarts when such a part is tried again (--retry-restarts): its grasp
  /// and base position may now be boxed in by its neighbours (the restarts draw new ones).
  int retry_restarts = 64;
  /// The bounds' options; the planner's defaults differ from komo's in the budgets: restarts are
  /// counted (max_restarts) and t_max is a safety net.
  komo::BoundOptions bound = defaultBoundOptions();
  /// --part-scale (DESIGN.md 1): 1 places the parts at their true size, flush against their
  /// interface partners (issue 13); 0.8 reproduces the reference paper's experiment (the parts
  /// shrunk about their centroids, a gap around each).
  double part_scale = 1.0;
  /// The grippers insert parts from above: a candidate goes after the others while placing it
  /// would turn an unplaced neighbour's insertion direction from at least this far up (its z
  /// component) to less, or close it; it would have to slide in sideways under the candidate
  /// (--min-insertion-up; 0 defers only candidates that close a neighbour's insertion).
  double min_insertion_up = 0.5;
  /// Likewise while placing it would leave an unplaced neighbour only insertion directions within
  /// this many degrees of one of its contact planes: boxed in on all sides, it would slide in with
  /// millimetres of clearance (--min-insertion-angle; 0 disables).
  double min_insertion_angle = 10;

  /// Threads the planner may use (--threads; default: the machine's cores). Not recorded in the
  /// plan: the plan is the same for any number (planner.hpp, "Threads").
  int threads = defaultThreads();

  /// The planner's bound defaults (see bound).
  static komo::BoundOptions defaultBoundOptions();
  /// std::thread::hardware_concurrency(), at least 1.
  static int defaultThreads();
};

/// Options as JSON (all but threads, which does not change the plan), keys named after the CLI
/// flags ("psi", "n_max", "expansions",
/// "min_candidates", "epsilon", "max_candidates", "rrt", "part_scale", "n_t", "phase_duration",
/// "max_restarts", "t_max_pose", "t_max_seq", "t_max_full", "rrt_iterations",
/// "rrt_retry_iterations", "retry_restarts", "rrt_resolution", "robot_margin",
/// "placing_margin", "gripper_margin", "part_margin", "contact_tolerance", "insertion_distance",
/// "max_insertion_distance",
/// "insertion_slices", "min_insertion_up", "min_insertion_angle", "stability", "mu",
/// "bolt_tension", "ground_bolt_tension", "prop_capacity", "prop_max_length", "prop_radius",
/// "prop_event_seconds").
nlohmann::json toJson(const PlannerOptions& options);

/// The inverse of toJson (threads: the default); missing keys keep their defaults, except
/// "stability": a plan written before certification (without the key) continues as it was made,
/// ranking only. Throws InputError(file, "/options/KEY", problem) for a wrong type or an invalid
/// value.
PlannerOptions optionsFromJson(const nlohmann::json& j, const std::string& file);

/// Throws InputError("--FLAG", value, problem) for nonsense (n_max < 1, n_t < 2, negative
/// budgets, part_scale outside [0.1, 1], or beyond the upper bounds that keep a run's memory and
/// time finite, e.g. n_t > 500).
void validate(const PlannerOptions& options);

/// The equilibrium options of the certificate: the connections of `options`, each negative one
/// replaced by the design's default (connectionDefaults).
EquilibriumOptions connectionOptions(const PlannerOptions& options, const Design& design);

}  // namespace baustelle::planner
