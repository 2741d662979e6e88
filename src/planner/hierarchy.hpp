#pragma once
// The hierarchy of bounds (DESIGN.md 4) as the planner walks it: a list of stages, each a
// komo::Bound with a role. P_stab ranks every candidate before any geometry runs; for the
// candidate being evaluated the necessary bounds (P_pose, P_seq) must all pass, in order, and
// then the first sufficient bound that succeeds (P_full, else P_RRT) gives the trajectory. An
// ablation (drop P_pose, P_RRT first, a fake bound in a test) is a change of the list.

#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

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

/// Walks the necessary and sufficient stages for query (file comment), each with
/// budget(bound), all drawing from rng in order; query.previous is set to the last necessary
/// verdict for the stages after it. label names the candidate in the log.
Evaluation evaluateCandidate(const Hierarchy& hierarchy, komo::BoundQuery query,
                             const BudgetFor& budget, std::mt19937_64& rng,
                             const VerdictObserver& observe, const std::string& label);

}  // namespace baustelle::planner
