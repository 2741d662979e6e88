#pragma once
// Candidate subgoals (DESIGN.md 5, steps 1-2 of planner.hpp): the logic's skeletons that place
// n_h more parts, and their order of evaluation: the epsilon rule decides how many (B') are
// collected, psi ranks them, and parts whose bounds failed recently wait.

#include <cstddef>
#include <functional>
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
  /// Placing it would leave an unplaced neighbour to be slid in sideways under it
  /// (insertion_order.hpp): it goes after the rest, before the waiting ones.
  bool deferred = false;
  /// A part of it failed before, alone or with others: it gets the retry budgets.
  bool retried = false;
  bool in_prefix = false;  ///< in B' (the epsilon rule's set)
  /// --stability certify: the fewest props (prop site indices) to install before it so that the
  /// state after each of its parts stands; their number ranks before psi.
  std::vector<int> new_props;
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
  /// Throws InputError(domain file, place, problem) for a domain that does not fit the
  /// construction problem: an action other than pick, liftUp, handover and place with the
  /// shipped domain's parameters (the geometry has no meaning for it).
  SkeletonSource(const Design& design, const logic::Domain& domain);

  /// Skeletons placing n_h more parts after `placed`, breadth-first within max_expansions.
  /// Throws InputError(domain file, "", problem) when the domain admits a skeleton the robots
  /// cannot execute (e.g. a place before the handover: komo::analyseSkeleton's rules).
  Enumeration enumerate(std::span<const int> placed, int n_h, std::size_t max_expansions);

 private:
  logic::ConstructionSpec spec_;
  logic::GroundTask task_;
  logic::ConstructionIndex index_;
  logic::SkeletonSearchWorkspace workspace_;
  std::vector<komo::Action> action_of_;  ///< per ground action
  std::string domain_file_;
};

/// The epsilon rule's B' over the breadth-first order: the length of the shortest prefix of at
/// least min_candidates candidates whose best two psi values are within epsilon * size /
/// min_candidates (the tolerated gap grows with the number seen); all of them when none is.
std::size_t epsilonPrefix(std::span<const Candidate> all, int min_candidates, double epsilon);

/// The order in which candidates meet the geometric bounds: B' first (at n_h > 1 only B', at
/// most max_candidates of it; at n_h = 1 every candidate, so that no buildable part is missed),
/// ranked by psi, then breadth-first order; deferred candidates after those, and candidates with
/// a waiting part after all others. Under --stability certify, CertifiedOrder then puts the
/// fewest new props first within each of these tiers.
void rankCandidates(std::vector<Candidate>& all, int n_h, int min_candidates, double epsilon,
                    int max_candidates);

/// The order of evaluation under --stability certify: rankCandidates' order without the
/// inadmissible candidates (a state that no props make stand), the fewest new props first within
/// each tier (same known_failing, deferred and in_prefix), each candidate certified only when
/// the order depends on it. Within a tier `ranked` is in (psi, breadth-first) order, so a
/// certified candidate that needs no new prop precedes every candidate behind it and is handed
/// out at once: when the state stands, one check a subgoal instead of one a candidate. One that
/// needs props waits until its tier is certified to the end. The candidates handed out, and their
/// order, are those of certifying all first (a test checks it).
class CertifiedOrder {
 public:
  /// certify(c): whether c is admissible, with c.new_props set.
  CertifiedOrder(std::vector<Candidate>& ranked, std::function<bool(Candidate&)> certify);
  /// The next candidate, or nullptr when there is none.
  Candidate* next();
  /// Whether next() answers without certifying another candidate (the planner evaluates
  /// candidates ahead only then: a certification a run in order would not make could change
  /// what the certifier remembers).
  bool ready() const;
  int certified() const { return certified_; }

 private:
  bool sameTier(const Candidate& a, const Candidate& b) const;
  /// The position in admitted_ of the best admitted candidate (fewest new props, then rank),
  /// and whether next() hands it out now; admitted_.size() when none is admitted.
  std::size_t best() const;
  bool handsOut(std::size_t best) const;
  std::vector<Candidate>& all_;
  std::function<bool(Candidate&)> certify_;
  std::size_t cursor_ = 0, tier_end_ = 0;
  std::vector<std::size_t> admitted_;  ///< certified, not handed out, all before cursor_
  int certified_ = 0;
};

}  // namespace baustelle::planner
