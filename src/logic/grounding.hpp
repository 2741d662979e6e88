#pragma once
// Grounding: a Domain and a Problem become a GroundTask, the immutable model the logic search
// runs on (Pinocchio style: built once, read-only, shared).
//
// - Static predicates (in no effect, e.g. ground, neighbor) are evaluated at grounding time and
//   never stored in states. Only fluent atoms get ids (sorted by predicate, then arguments).
// - A ground action's precondition is compiled to positive atoms, negative atoms and clauses
//   (disjunctions of literals, at least one true). Quantifiers are expanded against the static
//   facts: exists ?q (and (neighbor ?p ?q) (placed ?q)) becomes the clause over (placed q) for
//   the actual neighbours q of p, not over all parts; forall ?q (imply (s ?p ?q) F) likewise.
// - Action parameters are bound type by type, pruning a binding as soon as a top-level static
//   literal over the bound parameters is false. Actions whose precondition is false after static
//   simplification are dropped. No reachability analysis: any state can be searched from.
//
// The task also holds the successor generator's index: each action is filed under one "anchor"
// atom of its positive precondition (preferably one false initially and shared by many actions,
// such as (free crane) or (holds crane p)), so applicable actions are found from the few true
// anchor atoms of a state instead of by scanning every ground action.

#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "logic/pddl_ast.hpp"
#include "logic/state.hpp"

namespace baustelle::logic {

/// A clause literal: 2 * atom for the atom, 2 * atom + 1 for its negation.
inline constexpr int makeLiteral(int atom, bool negated) { return 2 * atom + (negated ? 1 : 0); }
inline constexpr int literalAtom(int literal) { return literal >> 1; }
inline constexpr bool literalNegated(int literal) { return (literal & 1) != 0; }

struct GroundingOptions {
  /// Cap on the literals of one action's precondition (or of the goal) in conjunctive normal
  /// form. Distributing a disjunction of conjunctions can blow up; past the cap grounding throws.
  std::size_t max_cnf_literals = 200000;
  /// Cap on the bindings of variables to objects in all (action parameters and quantified
  /// variables): grounding is exponential in them, so a domain with six part parameters would run
  /// for years on the pavilion's 376 parts. The shipped domain needs about 150000 there; past the
  /// cap grounding throws InputError at the action or quantifier.
  std::size_t max_bindings = 100'000'000;
};

/// The grounded planning task. Index ranges are CSR: the items of action a are
/// pre_pos[pre_pos_begin[a] .. pre_pos_begin[a+1]) and so on. Use the accessors.
struct GroundTask {
  std::string domain_name;
  std::string problem_name;

  // Names. Object ids: domain constants first, then problem objects, in declaration order.
  std::vector<std::string> object_names;
  std::vector<int> object_type;              ///< type id of each object
  std::vector<std::string> type_names;       ///< type 0 is "object", then the domain's types
  std::vector<int> type_parent;              ///< -1 for "object"
  std::vector<std::string> predicate_names;  ///< in domain order
  std::vector<int> predicate_arity;
  std::vector<std::vector<int>> predicate_param_types;  ///< type id per parameter
  std::vector<char> predicate_fluent;                   ///< 0 for static predicates
  std::vector<std::string> schema_names;                ///< action schemas in domain order

  // Fluent ground atoms.
  std::vector<int> atom_predicate;
  std::vector<int> atom_args_begin;  ///< size numAtoms() + 1
  std::vector<int> atom_args;

  // Ground actions, ordered by schema, then parameter objects.
  std::vector<int> action_schema;
  std::vector<int> action_args_begin, action_args;
  std::vector<int> pre_pos_begin, pre_pos;  ///< atoms that must be true
  std::vector<int> pre_neg_begin, pre_neg;  ///< atoms that must be false
  std::vector<int> pre_clause_begin;        ///< action a owns clauses [.., ..) of clause_begin
  std::vector<int> clause_begin, clause_literals;  ///< clauses of all actions, then the goal's
  std::vector<int> add_begin, add;
  std::vector<int> del_begin, del;  ///< deletes that are also added are dropped (add wins)

  // Goal of the problem (conjunctive normal form like the preconditions).
  std::vector<int> goal_pos, goal_neg;
  int goal_clause_first = 0, goal_clause_end = 0;
  bool goal_unsatisfiable = false;  ///< a static part of the goal is false

  State initial;  ///< the fluent facts of :init

  // Successor generator index (see the file comment).
  std::vector<int> anchor_of_action;  ///< -1 when the action has no positive precondition
  std::vector<int> anchor_begin;      ///< per atom, size numAtoms() + 1
  std::vector<int> anchor_actions;
  std::vector<std::uint64_t> anchor_mask;  ///< atoms that anchor at least one action
  std::vector<int> unanchored_actions;

  // Lookups.
  std::unordered_map<std::string, int> object_index, predicate_index, schema_index;
  std::unordered_map<std::string, int> atom_index, action_index;  ///< keyed by packed ids
  std::vector<int> unary_atom;  ///< [predicate * numObjects() + object] -> atom id or -1
  std::unordered_set<std::string> static_facts;  ///< packed (predicate, args)

  int numAtoms() const { return static_cast<int>(atom_predicate.size()); }
  int numActions() const { return static_cast<int>(action_schema.size()); }
  int numObjects() const { return static_cast<int>(object_names.size()); }
  int numWords() const { return (numAtoms() + 63) / 64; }

  /// Id of a name, or -1.
  int objectId(std::string_view name) const;
  int predicateId(std::string_view name) const;
  int schemaId(std::string_view name) const;
  int typeId(std::string_view name) const;
  /// True when the object's type is type or one of its subtypes.
  bool objectIsA(int object, int type) const {
    for (int t = object_type[object]; t >= 0; t = type_parent[t]) {
      if (t == type) return true;
    }
    return false;
  }

  /// Atom id of a fluent atom, or -1 (static predicate, or an atom no action or fact mentions).
  int atomId(int predicate, std::span<const int> args) const;
  int atomId(std::string_view predicate, const std::vector<std::string>& args) const;
  /// Atom id of a unary fluent atom (predicate object), or -1. O(1), for hot loops.
  int unaryAtom(int predicate, int object) const {
    return unary_atom[static_cast<std::size_t>(predicate) * object_names.size() + object];
  }
  /// Ground action id, or -1 (not type-correct, or its precondition is statically false).
  int actionId(int schema, std::span<const int> args) const;
  int actionId(std::string_view schema, const std::vector<std::string>& args) const;
  /// True when the static fact holds in the problem's :init.
  bool isStaticFact(int predicate, std::span<const int> args) const;

  std::span<const int> atomArgs(int atom) const { return range(atom_args_begin, atom_args, atom); }
  std::span<const int> actionArgs(int a) const { return range(action_args_begin, action_args, a); }
  std::span<const int> prePos(int a) const { return range(pre_pos_begin, pre_pos, a); }
  std::span<const int> preNeg(int a) const { return range(pre_neg_begin, pre_neg, a); }
  std::span<const int> adds(int a) const { return range(add_begin, add, a); }
  std::span<const int> dels(int a) const { return range(del_begin, del, a); }
  /// Clause ids of action a's precondition.
  int clauseFirst(int a) const { return pre_clause_begin[a]; }
  int clauseEnd(int a) const { return pre_clause_begin[a + 1]; }
  std::span<const int> clause(int c) const { return range(clause_begin, clause_literals, c); }

  /// "(holds crane p3)".
  std::string atomName(int atom) const;
  /// "(pick crane p3)".
  std::string actionName(int a) const;
  /// "(and (placed p1) (not (lifted p2)) (or ...))" of action a's ground precondition.
  std::string preconditionText(int a) const;

 private:
  static std::span<const int> range(const std::vector<int>& begin, const std::vector<int>& items,
                                    int i) {
    return {items.data() + begin[i], static_cast<std::size_t>(begin[i + 1] - begin[i])};
  }
};

/// Grounds problem against domain. Throws baustelle::InputError for an invalid problem (unknown
/// type, object, predicate, wrong arity or argument type; the location is the problem file's
/// line and column, or "object 3", "init fact 12", "goal" for programmatic problems) and for a
/// precondition whose normal form exceeds options.max_cnf_literals.
GroundTask groundTask(const Domain& domain, const Problem& problem,
                      const GroundingOptions& options = {});

}  // namespace baustelle::logic
