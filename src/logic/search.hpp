#pragma once
// Search primitives over a GroundTask: applicability, successors, goal test, and the breadth-first
// skeleton enumeration the LGP tree search calls once per subgoal (DESIGN.md section 5).
//
// Skeleton: a sequence of ground actions from a state that makes exactly n_h new atoms of the
// goal predicate true (n_h new (placed ?p) facts: any parts, any order) and leaves no part half
// handled: every object of the goal predicate's type that an action of the skeleton takes as an
// argument (a "handled" part) has its goal atom true at the end. So a skeleton never ends with
// the crane holding a part it picked on the side; from a state where both robots are free, every
// skeleton has exactly 4 n_h actions. Skeletons are returned in breadth-first order; two orders
// of the same actions (the crane picking the next part before or after the mobile robot places
// the last one) are distinct skeletons.
//
// Pruning (on by default) removes only branches that cannot become skeletons, so the result is
// the same set as without it, just found with far fewer expansions:
//  - support rank r(g): the least number of new goal atoms that must be achieved to achieve g
//    (g included), from the goal atoms the achievers of g require (for place: p itself if it is
//    a ground part, else one placed neighbour more). Computed once per call by value iteration.
//  - an action may handle a new object o only if r(goal(o)) in the current state is at most the
//    number of placements left, and placements so far plus objects still open (handled, not yet
//    placed) never exceed n_h.
// A part that cannot be placed within the horizon is therefore never picked, which keeps the
// tree at (placeable parts)^n_h instead of (all parts)^n_h.

#include <cstdint>
#include <string>
#include <vector>

#include "logic/grounding.hpp"
#include "logic/state.hpp"

namespace baustelle::logic {

/// True when action a's precondition holds in the state given by its bitset words.
inline bool isApplicable(const GroundTask& t, const std::uint64_t* s, int a) {
  for (int i = t.pre_pos_begin[a], e = t.pre_pos_begin[a + 1]; i < e; ++i) {
    if (!testAtom(s, t.pre_pos[i])) return false;
  }
  for (int i = t.pre_neg_begin[a], e = t.pre_neg_begin[a + 1]; i < e; ++i) {
    if (testAtom(s, t.pre_neg[i])) return false;
  }
  for (int c = t.pre_clause_begin[a], ce = t.pre_clause_begin[a + 1]; c < ce; ++c) {
    bool any = false;
    for (int i = t.clause_begin[c], e = t.clause_begin[c + 1]; i < e && !any; ++i) {
      const int lit = t.clause_literals[i];
      any = testAtom(s, literalAtom(lit)) != literalNegated(lit);
    }
    if (!any) return false;
  }
  return true;
}
inline bool isApplicable(const GroundTask& t, const State& s, int a) {
  return isApplicable(t, s.data(), a);
}

/// Applies action a to the state words in place: deletes, then adds. Does not check it applies.
inline void applyAction(const GroundTask& t, int a, std::uint64_t* s) {
  for (int i = t.del_begin[a], e = t.del_begin[a + 1]; i < e; ++i) {
    s[wordOf(t.del[i])] &= ~bitOf(t.del[i]);
  }
  for (int i = t.add_begin[a], e = t.add_begin[a + 1]; i < e; ++i) {
    s[wordOf(t.add[i])] |= bitOf(t.add[i]);
  }
}

/// The state after applying a in s (a must be applicable).
State successor(const GroundTask& t, const State& s, int a);

/// Appends the actions applicable in s to out, found through the anchor index: only the actions
/// filed under a true anchor atom are checked. Order: by anchor atom, then action id.
void applicableActions(const GroundTask& t, const State& s, std::vector<int>& out);
std::vector<int> applicableActions(const GroundTask& t, const State& s);

/// True when s satisfies the problem's goal.
bool isGoal(const GroundTask& t, const State& s);

/// Limits and target of one skeleton enumeration.
struct SkeletonSearchOptions {
  int n_h = 1;                            ///< new goal atoms each skeleton achieves (1..255)
  std::string goal_predicate = "placed";  ///< a unary fluent predicate
  /// Node expansions before the search stops with what it has. The main knob: the tree grows
  /// roughly as (placeable parts)^n_h times the interleavings of the two robots.
  std::size_t max_expansions = 1'000'000;
  std::size_t max_nodes = 4'000'000;  ///< generated nodes kept (12 bytes each)
  std::size_t max_skeletons = 0;      ///< stop after this many skeletons; 0: no limit
  int max_length = 0;                 ///< longest skeleton in actions; 0: no limit
  /// Most objects handled but not yet placed at any time. 1: one part at a time (the crane
  /// does not fetch the next part before the last one is placed), which keeps only one
  /// interleaving per placement order and shrinks the tree several-fold at n_h = 3; 0: no limit.
  int max_open = 0;
  bool prune = true;  ///< support-rank pruning (exact, see the file comment)
};

struct SkeletonSearchResult {
  std::vector<std::vector<int>> skeletons;  ///< ground action ids, shortest first
  std::size_t expansions = 0;               ///< nodes whose successors were generated
  std::size_t generated = 0;                ///< successor nodes created
  bool exhausted = false;                   ///< the whole tree was searched (no limit stopped it)
};

/// Scratch memory reused across calls (the planner keeps one per search thread).
struct SkeletonSearchWorkspace {
  struct Node {
    std::int32_t parent;
    std::int32_t action;
    std::uint16_t depth;
    std::uint8_t achieved;  ///< new goal atoms so far
    std::uint8_t open;      ///< handled objects whose goal atom is not yet true
  };
  std::vector<Node> nodes;
  State state;
  std::vector<int> path, applicable, open_objects, new_focus;
  // Per call.
  int goal_predicate = -1;
  bool goal_monotone = true;             ///< no action deletes a goal atom
  std::vector<int> goal_atom_of_object;  ///< -1 for objects not of the goal type (or no atom)
  std::vector<int> support_rank;         ///< per atom; kUnreachable past n_h
  std::vector<int> achiever_begin, achievers;
  std::vector<int> anchor_begin, anchor_actions, unanchored;
  std::vector<std::uint64_t> anchor_mask;
};

/// Enumerates skeletons breadth-first from root (see the file comment). Stops at the first limit
/// reached; result.exhausted tells whether the set is complete.
SkeletonSearchResult enumerateSkeletons(const GroundTask& t, const State& root,
                                        const SkeletonSearchOptions& options,
                                        SkeletonSearchWorkspace& workspace);
SkeletonSearchResult enumerateSkeletons(const GroundTask& t, const State& root,
                                        const SkeletonSearchOptions& options);

/// The objects whose goal atom the skeleton makes true, in order (e.g. the parts it places).
std::vector<int> achievedObjects(const GroundTask& t, const std::vector<int>& skeleton,
                                 const std::string& goal_predicate = "placed");

/// "(pick crane p1) (liftUp crane p1) ..." for logs and test messages.
std::string skeletonText(const GroundTask& t, const std::vector<int>& skeleton);

}  // namespace baustelle::logic
