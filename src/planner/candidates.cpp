#include "planner/candidates.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "core/error.hpp"

namespace baustelle::planner {

SkeletonSource::SkeletonSource(const Design& design, const logic::Domain& domain) {
  spec_.parts = logic::indexedPartNames(design.size());
  spec_.ground = design.groundParts();
  for (int i = 0; i < design.size(); ++i)
    for (const int j : design.neighbours[i])
      if (i < j) spec_.neighbours.emplace_back(i, j);
  task_ = logic::groundTask(domain, logic::constructionProblem(spec_));
  index_ = logic::constructionIndex(task_, spec_);
  action_of_.assign(static_cast<std::size_t>(task_.numActions()), komo::Action{});
  auto file = [&](const std::vector<int>& ids, komo::ActionKind kind) {
    for (int p = 0; p < design.size(); ++p)
      if (ids[p] >= 0) action_of_[ids[p]] = komo::Action{kind, p};
  };
  file(index_.pick, komo::ActionKind::kPick);
  file(index_.lift_up, komo::ActionKind::kLiftUp);
  file(index_.handover, komo::ActionKind::kHandover);
  file(index_.place, komo::ActionKind::kPlace);
  domain_file_ = domain.file;
  for (int a = 0; a < task_.numActions(); ++a) {
    if (action_of_[a].part >= 0) continue;
    const std::string& name = task_.schema_names[task_.action_schema[a]];
    const logic::ActionSchema* schema = domain.findAction(name);
    throw InputError(domain.file, schema ? logic::describe(schema->loc) : "",
                     fmt::format("action '{}' is not one the robots can execute: the planner "
                                 "knows pick (?c - crane ?p - part), liftUp (?c - crane ?p - "
                                 "part), handover (?m - mobile ?p - part ?c - crane) and place "
                                 "(?m - mobile ?p - part), as in data/domains/construction.pddl",
                                 name));
  }
}

Enumeration SkeletonSource::enumerate(std::span<const int> placed, int n_h,
                                      std::size_t max_expansions) {
  const logic::State root =
      logic::constructionState(task_, index_, std::vector<int>(placed.begin(), placed.end()));
  logic::SkeletonSearchOptions so;
  so.n_h = n_h;
  so.max_expansions = max_expansions;
  so.max_open = 1;
  const logic::SkeletonSearchResult found = logic::enumerateSkeletons(task_, root, so, workspace_);
  Enumeration out;
  out.skeletons = found.skeletons.size();
  out.expansions = found.expansions;
  out.exhausted = found.exhausted;
  out.candidates.reserve(found.skeletons.size());
  for (std::size_t i = 0; i < found.skeletons.size(); ++i) {
    Candidate c;
    c.order = static_cast<int>(i);
    for (const int id : found.skeletons[i]) {
      const komo::Action act = action_of_[id];
      c.skeleton.push_back(act);
      if (act.kind == komo::ActionKind::kPlace) c.parts.push_back(act.part);
    }
    try {
      komo::analyseSkeleton(c.skeleton);
    } catch (const std::invalid_argument& e) {
      throw InputError(domain_file_, "",
                       fmt::format("the domain admits a skeleton the robots cannot execute (each "
                                   "part: pick, liftUp, handover, place): {}",
                                   e.what()));
    }
    out.candidates.push_back(std::move(c));
  }
  return out;
}

std::size_t epsilonPrefix(std::span<const Candidate> all, int min_candidates, double epsilon) {
  const std::size_t n_min = static_cast<std::size_t>(min_candidates);
  double best = INFINITY, second = INFINITY;
  for (std::size_t m = 0; m < all.size(); ++m) {
    const double v = all[m].psi;
    if (v < best) {
      second = best;
      best = v;
    } else if (v < second) {
      second = v;
    }
    const std::size_t size = m + 1;
    if (size >= n_min &&
        second - best <= epsilon * static_cast<double>(size) / static_cast<double>(n_min))
      return size;
  }
  return all.size();
}

void rankCandidates(std::vector<Candidate>& all, int n_h, int min_candidates, double epsilon,
                    int max_candidates) {
  const std::size_t prefix = epsilonPrefix(all, min_candidates, epsilon);
  for (std::size_t i = 0; i < all.size(); ++i) all[i].in_prefix = i < prefix;
  if (n_h > 1) all.resize(prefix);
  std::stable_sort(all.begin(), all.end(), [](const Candidate& x, const Candidate& y) {
    if (x.known_failing != y.known_failing) return !x.known_failing;
    if (x.deferred != y.deferred) return !x.deferred;
    if (x.in_prefix != y.in_prefix) return x.in_prefix;
    if (x.psi != y.psi) return x.psi < y.psi;
    return x.order < y.order;
  });
  if (n_h > 1 && all.size() > static_cast<std::size_t>(max_candidates))
    all.resize(static_cast<std::size_t>(max_candidates));
}

CertifiedOrder::CertifiedOrder(std::vector<Candidate>& ranked,
                               std::function<bool(Candidate&)> certify)
    : all_(ranked), certify_(std::move(certify)) {}

bool CertifiedOrder::sameTier(const Candidate& a, const Candidate& b) const {
  return a.known_failing == b.known_failing && a.deferred == b.deferred &&
         a.in_prefix == b.in_prefix;
}

std::size_t CertifiedOrder::best() const {
  // admitted_ is in rank order: the first of the fewest new props.
  const auto it = std::min_element(admitted_.begin(), admitted_.end(), [&](auto x, auto y) {
    return all_[x].new_props.size() < all_[y].new_props.size();
  });
  return static_cast<std::size_t>(it - admitted_.begin());
}

bool CertifiedOrder::handsOut(std::size_t best) const {
  return best < admitted_.size() &&
         (all_[admitted_[best]].new_props.empty() || cursor_ == tier_end_);
}

bool CertifiedOrder::ready() const {
  return handsOut(best()) || (cursor_ == tier_end_ && tier_end_ == all_.size());
}

Candidate* CertifiedOrder::next() {
  for (;;) {
    if (const std::size_t b = best(); handsOut(b)) {
      Candidate* out = &all_[admitted_[b]];
      admitted_.erase(admitted_.begin() + static_cast<std::ptrdiff_t>(b));
      return out;
    }
    if (cursor_ < tier_end_) {
      ++certified_;
      if (certify_(all_[cursor_])) admitted_.push_back(cursor_);
      ++cursor_;
      continue;
    }
    if (tier_end_ == all_.size()) return nullptr;
    while (++tier_end_ < all_.size() && sameTier(all_[tier_end_], all_[cursor_])) {
    }
  }
}

}  // namespace baustelle::planner
