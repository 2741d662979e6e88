#include "logic/pddl_writer.hpp"

namespace baustelle::logic {
namespace {

// Concatenation by append: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
template <typename... T>
std::string cat(const T&... parts) {
  std::string s;
  (s.append(parts), ...);
  return s;
}

std::string atomText(const Atom& a) {
  std::string s = cat("(", a.predicate);
  for (const std::string& t : a.args) s.append(" ").append(t);
  return s + ")";
}

// "a b - t c - u d": consecutive names of one type share the "- type"; a trailing group of type
// object is written bare (an earlier one must be explicit, or it would take the next type).
std::string typedList(const std::vector<TypedName>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size();) {
    std::size_t j = i;
    while (j < names.size() && names[j].type == names[i].type) ++j;
    for (std::size_t k = i; k < j; ++k) s.append(s.empty() ? "" : " ").append(names[k].name);
    if (j < names.size() || names[i].type != "object") s.append(" - ").append(names[i].type);
    i = j;
  }
  return s;
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& x : items) s.append(" ").append(x);
  return s;
}

}  // namespace

std::string toPddl(const Formula& f) {
  using K = Formula::Kind;
  auto children = [&](const char* head) {
    std::string s = cat("(", head);
    for (const Formula& c : f.children) s.append(" ").append(toPddl(c));
    return s + ")";
  };
  switch (f.kind) {
    case K::kTrue:
      return "()";
    case K::kAtom:
      return atomText(f.atom);
    case K::kEquals:
      return cat("(= ", f.atom.args.at(0), " ", f.atom.args.at(1), ")");
    case K::kNot:
      return children("not");
    case K::kAnd:
      return children("and");
    case K::kOr:
      return children("or");
    case K::kImply:
      return children("imply");
    case K::kExists:
      return cat("(exists (", typedList(f.variables), ") ", toPddl(f.children.at(0)), ")");
    case K::kForall:
      return cat("(forall (", typedList(f.variables), ") ", toPddl(f.children.at(0)), ")");
  }
  return "()";
}

std::string toPddl(const Effect& e) {
  switch (e.kind) {
    case Effect::Kind::kAnd: {
      std::string s = "(and";
      for (const Effect& c : e.children) s.append(" ").append(toPddl(c));
      return s + ")";
    }
    case Effect::Kind::kAdd:
      return atomText(e.atom);
    case Effect::Kind::kDelete:
      return cat("(not ", atomText(e.atom), ")");
    case Effect::Kind::kForall:
      return cat("(forall (", typedList(e.variables), ") ", toPddl(e.children.at(0)), ")");
  }
  return "()";
}

std::string toPddl(const Domain& d) {
  std::string s = cat("(define (domain ", d.name, ")\n");
  if (!d.requirements.empty()) s += cat("  (:requirements", joined(d.requirements), ")\n");
  if (!d.types.empty()) {
    std::vector<TypedName> types;
    for (const TypeDecl& t : d.types) types.push_back({t.name, t.parent, t.loc});
    s += cat("  (:types ", typedList(types), ")\n");
  }
  if (!d.constants.empty()) s += cat("  (:constants ", typedList(d.constants), ")\n");
  s += "  (:predicates";
  for (const PredicateDecl& p : d.predicates) {
    s += cat("\n    (", p.name, p.parameters.empty() ? "" : " ", typedList(p.parameters), ")");
  }
  s += ")\n";
  for (const ActionSchema& a : d.actions) {
    s += cat("  (:action ", a.name, "\n");
    s += cat("    :parameters (", typedList(a.parameters), ")\n");
    s += cat("    :precondition ", toPddl(a.precondition), "\n");
    s += cat("    :effect ", toPddl(a.effect), ")\n");
  }
  return s + ")\n";
}

std::string toPddl(const Problem& p) {
  std::string s = cat("(define (problem ", p.name, ")\n");
  s += cat("  (:domain ", p.domain, ")\n");
  if (!p.requirements.empty()) s += cat("  (:requirements", joined(p.requirements), ")\n");
  if (!p.objects.empty()) s += cat("  (:objects ", typedList(p.objects), ")\n");
  s += "  (:init";
  for (const Atom& a : p.init) s += cat("\n    ", atomText(a));
  s += ")\n";
  s += cat("  (:goal ", toPddl(p.goal), "))\n");
  return s;
}

}  // namespace baustelle::logic
