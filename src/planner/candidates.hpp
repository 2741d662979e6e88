#pragma once
// Candidate subgoals (DESIGN.md 5, steps 1-2 of planner.hpp): the logic's skeletons that place
// n_h more parts, and their order of evaluation: the epsilon rule decides how many (B') are
// collected, psi ranks them, and parts whose bounds failed recently wait.

#include <cstddef>
#include <span>
#include <vector>

#include "design/design.hpp"
#include "komo/skeleton.hpp"
#include "logic/construction.hpp"
#include "logic/grounding.hpp"
#include "logic/pddl_ast.hpp"
#include "logic/search.hpp"

namespace baustelle::planner {

/// One candidate subgoal.
struct Candidate {
  komo::Skeleton skeleton;
  std::vector<int> parts;  ///< placed by the skeleton, in order
  double psi = 0;          ///< P_stab's cost (lower is better)
  int order = 0;           ///< breadth-first position
  /// A part of it failed recently and still waits (failure_memory.hpp): it goes after the rest.
  bool known_failing = false;
  /// A part of it failed before, alone or with others: it gets the retry budgets.
  bool retried = false;
  bool in_prefix = false;  ///< in B' (the epsilon rule's set)
};

/// What the logic found for one subgoal.
struct Enumeration {
  std::vector<Candidate> candidates;  ///< breadth-first order; psi and flags not yet set
  std::size_t skeletons = 0, expansions = 0;
  bool exhausted = false;
};

/// The construction domain grounded against a design, enumerating skeletons as komo actions.
class SkeletonSource {
 public:
  /// Throws InputError for a domain that does not fit the construction problem.
  SkeletonSource(const Design& design, const logic::Domain& domain);

  /// Skeletons placing n_h more parts after `placed`, breadth-first within max_expansions.
  Enumeration enumerate(std::span<const int> placed, int n_h, std::size_t max_expansions);

 private:
  logic::ConstructionSpec spec_;
  logic::GroundTask task_;
  logic::ConstructionIndex index_;
  logic::SkeletonSearchWorkspace workspace_;
  std::vector<komo::Action> action_of_;  ///< per ground action
};

/// The epsilon rule's B' over the breadth-first order: the length of the shortest prefix of at
/// least min_candidates candidates whose best two psi values are within epsilon * size /
/// min_candidates (the tolerated gap grows with the number seen); all of them when none is.
std::size_t epsilonPrefix(std::span<const Candidate> all, int min_candidates, double epsilon);

/// The order in which candidates meet the geometric bounds: B' first (at n_h > 1 only B', at
/// most max_candidates of it; at n_h = 1 every candidate, so that no buildable part is missed),
/// ranked by psi, then breadth-first order; candidates with a waiting part after all others.
void rankCandidates(std::vector<Candidate>& all, int n_h, int min_candidates, double epsilon,
                    int max_candidates);

}  // namespace baustelle::planner
