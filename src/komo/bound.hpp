#pragma once
// The bounds of DESIGN.md 4 behind one interface, as OMPL's planners are behind ob::Planner: a
// query (the candidate skeleton in a world state, and what the previous bound found) and a
// budget go in, a verdict comes out, and the caller never needs to know which solver ran.
//
//   P_stab   planner/hierarchy.hpp   psi of the placement sequence (ranks, never refutes)
//   P_pose   komo/bounds.hpp         each place action's slice alone
//   P_seq    komo/bounds.hpp         the switch configurations jointly
//   P_full   komo/bounds.hpp         n_t slices per phase, from P_seq's switches
//   P_RRT    motion/rrt.hpp          RRT-Connect between P_seq's switches, smoothed by P_full
//
// The planner walks them as a list (planner/hierarchy.hpp), so dropping, reordering or faking a
// bound is a change of that list.

#include <random>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "core/stop_flag.hpp"
#include "komo/recheck.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"
#include "komo/solution.hpp"
#include "optim/nlp.hpp"
#include "plan/bound_kind.hpp"

namespace baustelle::komo {

struct BoundVerdict;

/// What a bound is asked. Pointers are not owned and must outlive the call.
struct BoundQuery {
  const Scene* scene = nullptr;        ///< the world: robots, placed parts, stock, active parts
  const Skeleton* skeleton = nullptr;  ///< the candidate's actions
  const StartState* start = nullptr;   ///< both robots' configurations before the skeleton
  std::span<const int> placed;         ///< U: parts already built (design indices)
  std::span<const int> new_parts;      ///< W: the parts the skeleton places, in order
  /// The verdict of the last necessary bound before this one (P_full and P_RRT start from
  /// P_seq's switch configurations); nullptr when there is none.
  const BoundVerdict* previous = nullptr;
};

/// How much a bound may spend. The counts decide (so that a plan is the same on any machine);
/// t_max is a wall-clock safety net well above what the counts need. A bound ignores what it
/// has no use for.
struct BoundBudget {
  int max_restarts = 0;    ///< P_pose, P_seq: stochastic restarts after the first solve
  int max_iterations = 0;  ///< P_RRT: RRT-Connect iterations per phase
  double t_max = 0;        ///< s: P_pose, P_seq, P_full per call; P_RRT per phase
  /// Requested when the caller no longer needs the verdict (a speculative solve, planner/
  /// hierarchy.hpp): the bound returns soon, with any verdict (the caller discards it).
  const StopFlag* stop = nullptr;
};

/// A bound's answer.
struct BoundVerdict {
  BoundKind kind = BoundKind::kPose;  ///< the bound that produced it
  bool feasible = false;
  /// Why infeasible ("" when feasible). No wall times (those are in seconds), so the same
  /// solve gives the same reason on any machine (the plan file records reasons).
  std::string reason;
  double cost = 0;             ///< the bound's cost of the solution (P_stab: psi)
  double violation = 0;        ///< max constraint violation of the solution
  double seconds = 0;          ///< wall time of this bound (P_full: excluding the P_seq it ran)
  double recheck_seconds = 0;  ///< of which spent in the re-checks
  int restarts = 0;            ///< restarts used (0 = the first solve succeeded)
  int solves = 0;              ///< NLP solves
  Solution solution;           ///< of the last solve (meaningful when feasible)
  NlpResult last;              ///< the last NLP result
  RecheckReport recheck;       ///< of the returned solution (when re-checked)
  bool rechecked = false;
  /// What only this kind of bound reports (P_RRT: motion::toJson(RrtStats)); null otherwise.
  nlohmann::json details;
};

/// One bound of the hierarchy.
class Bound {
 public:
  virtual ~Bound() = default;
  virtual BoundKind kind() const = 0;
  /// The budget its options give (the planner scales it for parts tried again).
  virtual BoundBudget defaultBudget() const = 0;
  /// The verdict on query within budget; rng seeds every random choice.
  virtual BoundVerdict solve(const BoundQuery& query, const BoundBudget& budget,
                             std::mt19937_64& rng) = 0;
};

}  // namespace baustelle::komo
