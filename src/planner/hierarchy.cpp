#include "planner/hierarchy.hpp"

#include <exception>
#include <thread>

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
                             const VerdictObserver& observe, const std::string& label,
                             const EvaluationOptions& how) {
  Evaluation out;
  komo::BoundVerdict necessary;  // the last necessary verdict, for the stages after it
  std::vector<const Stage*> sufficient;
  for (const Stage& stage : hierarchy) {
    if (stage.role == StageRole::kSufficient) sufficient.push_back(&stage);
    if (stage.role != StageRole::kNecessary) continue;
    komo::Bound& bound = *stage.bound;
    komo::BoundBudget b = budget(bound);
    b.stop = how.stop;
    komo::BoundVerdict v = bound.solve(query, b, rng);
    if (observe) observe(v);
    if (!v.feasible) {
      const char* title = boundTitle(bound.kind());
      spdlog::info("{}: {} failed: {}", label, title, v.reason);
      out.reason = fmt::format("{}: {}", title, v.reason);
      return out;
    }
    necessary = std::move(v);
    query.previous = &necessary;
  }

  // The sufficient stages: the first on this thread, the later ones (with threads) beside it,
  // each stopped once a stage before it has succeeded; their verdicts are taken in order.
  const std::size_t n = sufficient.size();
  std::vector<komo::BoundBudget> budgets(n);
  StopFlag spare(how.stop);  // the later stages': requested here or by the caller
  for (std::size_t i = 0; i < n; ++i) {
    budgets[i] = budget(*sufficient[i]->bound);
    budgets[i].stop = i == 0 ? how.stop : &spare;
  }
  std::vector<komo::BoundVerdict> verdicts(n);
  std::vector<std::exception_ptr> errors(n);
  const auto solve = [&](std::size_t i) {
    try {
      std::mt19937_64 own = rng;
      verdicts[i] = sufficient[i]->bound->solve(query, budgets[i], own);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  std::vector<std::jthread> beside;
  if (how.threads >= 2)
    for (std::size_t i = 1; i < n; ++i) beside.emplace_back(solve, i);
  std::string sufficient_failures;
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 || beside.empty())
      solve(i);
    else
      beside[i - 1].join();
    if (errors[i]) {
      spare.request();
      std::rethrow_exception(errors[i]);
    }
    komo::BoundVerdict& v = verdicts[i];
    if (observe) observe(v);
    if (v.feasible) {
      spare.request();  // before the threads beside are joined
      out.accepted = true;
      out.verdict = std::move(v);
      return out;
    }
    const char* title = boundTitle(sufficient[i]->bound->kind());
    spdlog::info("{}: {} failed: {}", label, title, v.reason);
    if (!sufficient_failures.empty()) sufficient_failures += "; ";
    sufficient_failures += fmt::format("{}: {}", title, v.reason);
  }
  out.reason = sufficient_failures;
  return out;
}

}  // namespace baustelle::planner
