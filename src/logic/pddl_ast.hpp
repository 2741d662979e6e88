#pragma once
// Abstract syntax of the PDDL subset Baustelle reads (DESIGN.md section 2): STRIPS with :typing,
// :negative-preconditions, :disjunctive-preconditions (or, imply, not over formulas),
// :existential-/:universal-preconditions (exists, forall), :equality, and forall in effects.
// No numeric fluents, durative actions, derived predicates or conditional (when) effects.
//
// Names are kept as written and compared case-sensitively; keywords (define, and, :action ...)
// are case-insensitive. A term starting with '?' is a variable, any other term names an object
// (problem) or constant (domain).

#include <string>
#include <string_view>
#include <vector>

namespace baustelle::logic {

/// 1-based line and column of a token in its file; {0, 0} for programmatic input.
struct SourceLocation {
  int line = 0;
  int column = 0;
  bool known() const { return line > 0; }
};

/// "line L, column C" for InputError::where, or "" when the location is unknown.
std::string describe(SourceLocation loc);

/// A typed name: a variable ("?p - part"), an object or constant ("p3 - part"), or a type.
struct TypedName {
  std::string name;
  std::string type = "object";
  SourceLocation loc;
};

/// A predicate applied to terms (variables "?x" or object/constant names).
struct Atom {
  std::string predicate;
  std::vector<std::string> args;
  SourceLocation loc;
};

/// A precondition or goal formula.
struct Formula {
  enum class Kind { kTrue, kAtom, kEquals, kNot, kAnd, kOr, kImply, kExists, kForall };
  Kind kind = Kind::kTrue;
  Atom atom;                         ///< kAtom; kEquals uses atom.args (two terms)
  std::vector<Formula> children;     ///< kNot: 1, kImply: 2 (if, then), kExists/kForall: 1 (body)
  std::vector<TypedName> variables;  ///< kExists, kForall
  SourceLocation loc;

  static Formula makeAtom(Atom a);
  static Formula makeNot(Formula f);
  static Formula makeAnd(std::vector<Formula> children);
};

/// An action effect: a conjunction of add and delete effects, possibly universally quantified.
struct Effect {
  enum class Kind { kAnd, kAdd, kDelete, kForall };
  Kind kind = Kind::kAnd;
  Atom atom;                         ///< kAdd, kDelete
  std::vector<Effect> children;      ///< kAnd: any, kForall: 1 (body)
  std::vector<TypedName> variables;  ///< kForall
  SourceLocation loc;
};

struct TypeDecl {
  std::string name;
  std::string parent = "object";
  SourceLocation loc;
};

struct PredicateDecl {
  std::string name;
  std::vector<TypedName> parameters;
  SourceLocation loc;
};

struct ActionSchema {
  std::string name;
  std::vector<TypedName> parameters;
  Formula precondition;  ///< kTrue when absent
  Effect effect;         ///< empty kAnd when absent
  SourceLocation loc;
};

/// A parsed (or programmatically built) domain. Built once, read-only afterwards.
struct Domain {
  std::string name;
  std::string file;                       ///< source path, or "<string>"
  std::vector<std::string> requirements;  ///< lower case with ':' as written
  std::vector<TypeDecl> types;            ///< every type except the root "object"
  std::vector<TypedName> constants;
  std::vector<PredicateDecl> predicates;
  std::vector<ActionSchema> actions;

  /// True when the requirement is declared directly or implied (:adl, :quantified-preconditions).
  bool hasRequirement(std::string_view requirement) const;
  /// True for "object" and every declared type.
  bool hasType(std::string_view type) const;
  /// True when sub equals super or descends from it. Unknown types are subtypes of nothing.
  bool isSubtype(std::string_view sub, std::string_view super) const;
  const PredicateDecl* findPredicate(std::string_view name) const;
  const ActionSchema* findAction(std::string_view name) const;
  const TypedName* findConstant(std::string_view name) const;
};

/// A planning problem: objects, initial facts (closed world) and a goal.
struct Problem {
  std::string name;
  std::string domain;  ///< domain name
  std::string file;    ///< source path, or "<programmatic>"
  std::vector<std::string> requirements;
  std::vector<TypedName> objects;
  std::vector<Atom> init;
  Formula goal;  ///< kTrue when absent

  /// Builders for programmatic problems; they do not validate (grounding does).
  Problem& addObject(std::string object, std::string type);
  Problem& addFact(std::string predicate, std::vector<std::string> args);
  /// Appends a (possibly negated) atom to the goal conjunction.
  Problem& addGoal(std::string predicate, std::vector<std::string> args, bool positive = true);
};

}  // namespace baustelle::logic
