#pragma once
// The hierarchy of bounds (DESIGN.md 4) as the planner walks it: a list of stages, each a
// komo::Bound with a role. P_stab ranks every candidate before any geometry runs; for the
// candidate being evaluated the necessary bounds (P_pose, P_seq) must all pass, in order, and
// then the first sufficient bound that succeeds (P_full, else P_RRT) gives the trajectory. An
// ablation (drop P_pose, P_RRT first, a fake bound in a test) is a change of the list.
//
// Threads: the bounds of one hierarchy may run concurrently (the sufficient ones of one
// candidate, evaluateCandidate), each bound object on one thread at a time; a hierarchy is
// evaluated by one candidate at a time (the planner builds one per concurrent candidate).

#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/stop_flag.hpp"
#include "komo/bound.hpp"
#include "planner/options.hpp"
#include "stability/bound.hpp"
#include "stability/model.hpp"

namespace baustelle::planner {

/// P_stab as a komo::Bound: cost = psi(W | U) of the configured kind (query.placed,
/// query.new_parts); always feasible (it ranks, it never refutes).
class StabBound final : public komo::Bound {
 public:
  StabBound(const StabilityModel& model, PsiKind kind) : psi_(model, kind) {}
  BoundKind kind() const override { return BoundKind::kStab; }
  komo::BoundBudget defaultBudget() const override { return {}; }
  komo::BoundVerdict solve(const komo::BoundQuery& query, const komo::BoundBudget& budget,
                           std::mt19937_64& rng) override;

 private:
  StabilityBound psi_;
};

/// What a stage's verdict means for the candidate.
enum class StageRole {
  kRank,        ///< its cost orders the candidates (evaluated for all of them first)
  kNecessary,   ///< failing it rejects the candidate
  kSufficient,  ///< passing it accepts the candidate with its solution; failing it tries the next
};

struct Stage {
  StageRole role = StageRole::kNecessary;
  std::unique_ptr<komo::Bound> bound;
};
using Hierarchy = std::vector<Stage>;

/// DESIGN.md 4 with the planner's options: P_stab (rank), P_pose, P_seq (necessary), P_full,
/// P_RRT when options.use_rrt (sufficient).
Hierarchy defaultHierarchy(const PlannerOptions& options, const StabilityModel& stability);

/// The rank stage's bound, or nullptr when the hierarchy has none (every psi is then 0).
komo::Bound* rankBound(const Hierarchy& hierarchy);

/// The budget of bound for a candidate: its default, or, for a candidate with a part that
/// failed before (retried), options.retry_restarts restarts for P_pose and P_seq and
/// options.rrt_retry_iterations iterations for P_RRT (where they are larger), their time safety
/// nets grown in proportion: by then the shell may have closed around the part, and its grasp
/// and base position may be boxed in (the restarts draw new ones).
komo::BoundBudget retryBudget(const komo::Bound& bound, bool retried,
                              const PlannerOptions& options);

/// The budget of a bound for the candidate being evaluated.
using BudgetFor = std::function<komo::BoundBudget(const komo::Bound&)>;
/// Called with every verdict of a geometric stage (the planner counts them per bound).
using VerdictObserver = std::function<void(const komo::BoundVerdict&)>;

/// The outcome of one candidate through the geometric stages.
struct Evaluation {
  bool accepted = false;
  komo::BoundVerdict verdict;  ///< the sufficient bound's that accepted it
  /// Why not: "P_pose: <reason>" for a necessary bound, "P_full: <reason>; P_RRT: <reason>"
  /// when every sufficient bound failed.
  std::string reason;
};

/// How evaluateCandidate may spend threads and when it may give up.
struct EvaluationOptions {
  /// At least 2: every sufficient stage after the first runs on a thread of its own beside it
  /// (P_RRT beside P_full), stopped as soon as a stage before it succeeds.
  int threads = 1;
  /// Requested when the caller no longer needs the evaluation (a speculative candidate after
  /// one that was accepted): the bounds stop soon, the result is meaningless.
  const StopFlag* stop = nullptr;
};

/// Walks the necessary stages for query (file comment), in order, each with budget(bound), all
/// drawing from rng in order; then the sufficient stages, each from its own copy of rng as the
/// necessary stages left it, so that every verdict depends on its inputs only and the verdicts
/// (and what observe sees: the stages a walk in order reaches, in order) are the same for any
/// options.threads. query.previous is set to the last necessary verdict for the stages after
/// it. label names the candidate in the log. observe is called on the calling thread.
Evaluation evaluateCandidate(const Hierarchy& hierarchy, komo::BoundQuery query,
                             const BudgetFor& budget, std::mt19937_64& rng,
                             const VerdictObserver& observe, const std::string& label,
                             const EvaluationOptions& how = {});

}  // namespace baustelle::planner
