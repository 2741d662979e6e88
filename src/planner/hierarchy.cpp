#include "planner/hierarchy.hpp"

#include <spdlog/spdlog.h>

#include "komo/bounds.hpp"
#include "motion/rrt.hpp"

namespace baustelle::planner {

komo::BoundVerdict StabBound::solve(const komo::BoundQuery& q, const komo::BoundBudget&,
                                    std::mt19937_64&) {
  komo::BoundVerdict v;
  v.kind = BoundKind::kStab;
  v.feasible = true;
  v.cost = psi_.evaluate(q.placed, q.new_parts);
  return v;
}

Hierarchy defaultHierarchy(const PlannerOptions& options, const StabilityModel& stability) {
  Hierarchy h;
  h.push_back({StageRole::kRank, std::make_unique<StabBound>(stability, options.psi)});
  h.push_back(
      {StageRole::kNecessary, std::make_unique<komo::KomoBound>(BoundKind::kPose, options.bound)});
  h.push_back(
      {StageRole::kNecessary, std::make_unique<komo::KomoBound>(BoundKind::kSeq, options.bound)});
  h.push_back(
      {StageRole::kSufficient, std::make_unique<komo::KomoBound>(BoundKind::kFull, options.bound)});
  if (options.use_rrt)
    h.push_back(
        {StageRole::kSufficient, std::make_unique<motion::RrtBound>(options.bound, options.rrt)});
  return h;
}

komo::Bound* rankBound(const Hierarchy& hierarchy) {
  for (const Stage& s : hierarchy)
    if (s.role == StageRole::kRank) return s.bound.get();
  return nullptr;
}

komo::BoundBudget retryBudget(const komo::Bound& bound, bool retried,
                              const PlannerOptions& options) {
  komo::BoundBudget b = bound.defaultBudget();
  if (!retried) return b;
  switch (bound.kind()) {
    case BoundKind::kPose:
    case BoundKind::kSeq:
      if (options.retry_restarts > b.max_restarts) {
        b.t_max *= (options.retry_restarts + 1.0) / (b.max_restarts + 1.0);
        b.max_restarts = options.retry_restarts;
      }
      break;
    case BoundKind::kRrt:
      if (options.rrt_retry_iterations > b.max_iterations) {
        b.t_max *= static_cast<double>(options.rrt_retry_iterations) /
                   static_cast<double>(b.max_iterations);
        b.max_iterations = options.rrt_retry_iterations;
      }
      break;
    case BoundKind::kStab:
    case BoundKind::kFull:
      break;
  }
  return b;
}

Evaluation evaluateCandidate(const Hierarchy& hierarchy, komo::BoundQuery query,
                             const BudgetFor& budget, std::mt19937_64& rng,
                             const VerdictObserver& observe, const std::string& label) {
  Evaluation out;
  komo::BoundVerdict necessary;  // the last necessary verdict, for the stages after it
  std::string sufficient_failures;
  for (const Stage& stage : hierarchy) {
    if (stage.role == StageRole::kRank) continue;
    komo::Bound& bound = *stage.bound;
    komo::BoundVerdict v = bound.solve(query, budget(bound), rng);
    if (observe) observe(v);
    const char* title = boundTitle(bound.kind());
    if (stage.role == StageRole::kNecessary) {
      if (!v.feasible) {
        spdlog::info("{}: {} failed: {}", label, title, v.reason);
        out.reason = fmt::format("{}: {}", title, v.reason);
        return out;
      }
      necessary = std::move(v);
      query.previous = &necessary;
      continue;
    }
    if (v.feasible) {
      out.accepted = true;
      out.verdict = std::move(v);
      return out;
    }
    spdlog::info("{}: {} failed: {}", label, title, v.reason);
    if (!sufficient_failures.empty()) sufficient_failures += "; ";
    sufficient_failures += fmt::format("{}: {}", title, v.reason);
  }
  out.reason = sufficient_failures;
  return out;
}

}  // namespace baustelle::planner
