#pragma once
// P_RRT, the sampling-based motion bound (DESIGN.md 4, item 5): for each phase k of a skeleton,
// OMPL's RRT-Connect connects the switch configurations x_k and x_{k+1} of a P_seq solution in
// the compound configuration space of the robots that move in that phase (those whose switch
// configurations differ; continuous joints as SO(2) subspaces, so they wrap), with the phase's
// held parts rigidly attached by the P_seq grasps, checking the path constraints of P_full
// (collisions, joint limits; velocities relaxed) per state with motion/validity.hpp. A motion is
// valid when every state on it is, checked by bisection until the tracked points (tool origins,
// held parts' vertices) move at most `resolution` between neighbouring checked states.
// Each phase's path is shortcut (random vertex pairs joined by a valid straight motion), then
// re-sampled onto the P_full time grid (n_t slices per phase, the slice before a switch repeating
// it; the path's vertices kept when it has at most n_t - 1 segments, so the linear interpolation
// between slices is the checked path) and re-checked (komo/recheck.hpp). With `smooth`, a final
// P_full solve starts from that path (komo::solveFullFrom); when it fails, the re-sampled
// shortcut path is the result if it passed the re-check (the smoothing also runs when it did not:
// a path valid at its checked states may graze a neighbour between them by a millimetre, which
// the smoothing's margins remove).
//
// Determinism: OMPL's global RNG (ompl::RNG::setSeed) can be seeded only once per process, so
// nothing here draws from it: states are sampled by our own sampler seeded from the caller's
// rng per phase, nearest neighbours are searched linearly (GNAT draws pivots from OMPL's RNG),
// shortcutting uses our rng, and the budget per phase is a number of RRT-Connect iterations
// (t_max is only a safety net). The same seed gives the same path on any machine as long as
// t_max is not hit.

#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/stop_flag.hpp"
#include "komo/bounds.hpp"

namespace baustelle::motion {

/// Options of solveRrt, with documented defaults.
struct RrtOptions {
  double resolution = 0.02;  ///< m of tool and held-part travel between checked states
  double t_max = 10.0;       ///< s per phase (safety net; the iteration budget decides)
  /// Deterministic budget: RRT-Connect iterations (one sample, extend one tree, connect the
  /// other) per phase; a phase without a path after these is reported as not found.
  int max_iterations = 2000;
  int shortcut_attempts = 60;  ///< random vertex pairs tried per phase
  /// RRT-Connect's step (OMPL's range) in the state space's metric (m of prismatic joints,
  /// weighted radians, see weigh_angles: about m of tool travel); 0 = OMPL's default, a fifth of
  /// the space's extent (tens of metres here, whose long failing edges cost many checks).
  double range = 5.0;
  /// Weigh each continuous joint's SO(2) distance by the radius its tracked points turn on, so
  /// that the state space's metric (nearest neighbours, range) approximates tool travel in m.
  bool weigh_angles = true;
  bool smooth = true;  ///< final P_full from the RRT path
  /// Collision samples per slice interval of the smoothing P_full (KomoOptions::
  /// collision_substeps, at least): as many as the re-check takes, so that the smoothed path
  /// does not cut the corners the RRT path went around (P_full's default 2 does, at walls).
  int smoothing_substeps = 5;
  /// For comparisons only (bench): OMPL's RRT-Connect with its own defaults (its discrete motion
  /// validator at 1% of the space's extent, its sampler and RNG, GNAT nearest neighbours, time
  /// budget t_max only, its range, unweighted angles). Not reproducible and not
  /// resolution-checked.
  bool ompl_defaults = false;
  double tolerance = 1e-3;  ///< m of penetration allowed per pair (the re-check's default)
  /// Requested when the caller no longer needs the verdict: RRT-Connect stops, nothing is
  /// smoothed (komo::BoundBudget::stop).
  const StopFlag* stop = nullptr;
};

/// What P_RRT did.
struct RrtStats {
  bool used = false;            ///< RRT-Connect ran (P_seq was feasible)
  double seconds = 0;           ///< total wall time of P_RRT (RRT, shortcuts, re-checks, smoothing)
  double rrt_seconds = 0;       ///< of which in RRT-Connect
  int phases = 0;               ///< phases planned by RRT-Connect (with a moving robot)
  std::vector<int> tree_sizes;  ///< per planned phase: states in both trees
  std::vector<int> iterations;  ///< per planned phase: RRT-Connect iterations used
  std::vector<int> robots;      ///< per planned phase: 1 crane, 2 mobile, 3 both (bits)
  std::vector<double> phase_seconds;  ///< per planned phase: RRT-Connect time, s
  /// Tool and held-part travel (m, summed over the tracked points' max per segment) of the raw
  /// RRT paths and of the final result (the smoothed or the shortcut path).
  double path_length_before = 0, path_length_after = 0;
  double path_length_shortcut = 0;  ///< after shortcutting, before smoothing
  bool smoothed = false;            ///< the result is the final P_full solve
  std::string smoothing_reason;     ///< why smoothing failed ("" if it succeeded or was off)
  long validity_checks = 0;         ///< states checked
  int failed_phase = -1;            ///< phase (0-based) without a path, -1 if none
};

/// P_RRT (file comment) for skeleton from start, given seq, a feasible P_seq verdict of the same
/// skeleton (otherwise infeasible, "not attempted"). rng seeds the per-phase samplers and the
/// shortcuts. The verdict's kind is kRrt, its solution lies on the P_full time grid (kind
/// ProblemKind::kFull), its details are toJson(stats); feasible when every phase was connected
/// and the result passed the re-check; the reason names the phase not found within the budget.
/// stats, when given, receives what P_RRT did.
komo::BoundVerdict solveRrt(const komo::Scene& scene, const komo::Skeleton& skeleton,
                            const komo::StartState& start, const komo::BoundOptions& options,
                            const RrtOptions& rrt, std::mt19937_64& rng,
                            const komo::BoundVerdict& seq, RrtStats* stats = nullptr);

/// A verdict of solveRrt with its statistics (tests, benchmarks).
struct RrtRun {
  komo::BoundVerdict bound;
  RrtStats stats;
};
/// solveRrt with stats.
inline RrtRun runRrt(const komo::Scene& scene, const komo::Skeleton& skeleton,
                     const komo::StartState& start, const komo::BoundOptions& options,
                     const RrtOptions& rrt, std::mt19937_64& rng, const komo::BoundVerdict& seq) {
  RrtRun r;
  r.bound = solveRrt(scene, skeleton, start, options, rrt, rng, seq, &r.stats);
  return r;
}

/// JSON form of the statistics: {"used", "seconds", "rrt_seconds", "phases", "tree_sizes",
/// "iterations", "robots" (per planned phase: "crane", "mobile" or "both"), "phase_seconds",
/// "path_length_before", "path_length_shortcut", "path_length_after", "smoothed",
/// "smoothing_reason", "validity_checks", "failed_phase"}.
nlohmann::json toJson(const RrtStats& stats);

/// P_RRT as a komo::Bound, from query.previous (P_seq's verdict): budget.max_iterations and
/// budget.t_max replace the RRT options' max_iterations and t_max (per phase); options are the
/// bounds' (its smoothing P_full uses them).
class RrtBound final : public komo::Bound {
 public:
  RrtBound(komo::BoundOptions options, RrtOptions rrt)
      : options_(std::move(options)), rrt_(std::move(rrt)) {}
  BoundKind kind() const override { return BoundKind::kRrt; }
  komo::BoundBudget defaultBudget() const override {
    return {.max_iterations = rrt_.max_iterations, .t_max = rrt_.t_max};
  }
  komo::BoundVerdict solve(const komo::BoundQuery& query, const komo::BoundBudget& budget,
                           std::mt19937_64& rng) override;

 private:
  komo::BoundOptions options_;
  RrtOptions rrt_;
};

}  // namespace baustelle::motion
