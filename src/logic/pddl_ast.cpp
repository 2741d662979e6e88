#include "logic/pddl_ast.hpp"

#include <algorithm>

namespace baustelle::logic {

std::string describe(SourceLocation loc) {
  if (!loc.known()) return "";
  return "line " + std::to_string(loc.line) + ", column " + std::to_string(loc.column);
}

Formula Formula::makeAtom(Atom a) {
  Formula f;
  f.kind = Kind::kAtom;
  f.loc = a.loc;
  f.atom = std::move(a);
  return f;
}

Formula Formula::makeNot(Formula g) {
  Formula f;
  f.kind = Kind::kNot;
  f.loc = g.loc;
  f.children.push_back(std::move(g));
  return f;
}

Formula Formula::makeAnd(std::vector<Formula> children) {
  Formula f;
  f.kind = Kind::kAnd;
  f.children = std::move(children);
  return f;
}

namespace {

// Requirements implied by the umbrella requirements of PDDL 1.2/2.1.
bool implies(std::string_view declared, std::string_view wanted) {
  if (declared == wanted) return true;
  if (declared == ":adl") {
    return wanted == ":strips" || wanted == ":typing" || wanted == ":negative-preconditions" ||
           wanted == ":disjunctive-preconditions" || wanted == ":equality" ||
           wanted == ":quantified-preconditions" || wanted == ":existential-preconditions" ||
           wanted == ":universal-preconditions" || wanted == ":conditional-effects";
  }
  if (declared == ":quantified-preconditions") {
    return wanted == ":existential-preconditions" || wanted == ":universal-preconditions";
  }
  return false;
}

}  // namespace

bool Domain::hasRequirement(std::string_view requirement) const {
  return std::any_of(requirements.begin(), requirements.end(),
                     [&](const std::string& r) { return implies(r, requirement); });
}

bool Domain::hasType(std::string_view type) const {
  if (type == "object") return true;
  return std::any_of(types.begin(), types.end(), [&](const TypeDecl& t) { return t.name == type; });
}

bool Domain::isSubtype(std::string_view sub, std::string_view super) const {
  if (!hasType(sub)) return false;
  // Walk up the parent chain; the parser rejects cycles, the bound guards programmatic domains.
  std::string_view t = sub;
  for (std::size_t steps = 0; steps <= types.size() + 1; ++steps) {
    if (t == super) return true;
    if (t == "object") return false;
    auto it =
        std::find_if(types.begin(), types.end(), [&](const TypeDecl& d) { return d.name == t; });
    if (it == types.end()) return false;
    t = it->parent;
  }
  return false;
}

const PredicateDecl* Domain::findPredicate(std::string_view n) const {
  auto it = std::find_if(predicates.begin(), predicates.end(),
                         [&](const PredicateDecl& p) { return p.name == n; });
  return it == predicates.end() ? nullptr : &*it;
}

const ActionSchema* Domain::findAction(std::string_view n) const {
  auto it = std::find_if(actions.begin(), actions.end(),
                         [&](const ActionSchema& a) { return a.name == n; });
  return it == actions.end() ? nullptr : &*it;
}

const TypedName* Domain::findConstant(std::string_view n) const {
  auto it = std::find_if(constants.begin(), constants.end(),
                         [&](const TypedName& c) { return c.name == n; });
  return it == constants.end() ? nullptr : &*it;
}

Problem& Problem::addObject(std::string object, std::string type) {
  objects.push_back({std::move(object), std::move(type), {}});
  return *this;
}

Problem& Problem::addFact(std::string predicate, std::vector<std::string> args) {
  init.push_back({std::move(predicate), std::move(args), {}});
  return *this;
}

Problem& Problem::addGoal(std::string predicate, std::vector<std::string> args, bool positive) {
  Formula lit = Formula::makeAtom({std::move(predicate), std::move(args), {}});
  if (!positive) lit = Formula::makeNot(std::move(lit));
  if (goal.kind == Formula::Kind::kTrue) {
    goal = Formula::makeAnd({});
  } else if (goal.kind != Formula::Kind::kAnd) {
    Formula old = std::move(goal);
    goal = Formula::makeAnd({});
    goal.children.push_back(std::move(old));
  }
  goal.children.push_back(std::move(lit));
  return *this;
}

}  // namespace baustelle::logic
