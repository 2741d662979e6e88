#include "logic/pddl_parser.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"

namespace baustelle::logic {
namespace {

// ---------------------------------------------------------------------------------------------
// S-expressions

struct SExpr {
  bool list = false;
  std::string text;  // symbol text when !list
  std::vector<SExpr> items;
  SourceLocation loc;  // of the symbol, or of the opening '('
};

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

[[noreturn]] void fail(const std::string& file, SourceLocation loc, const std::string& problem) {
  throw InputError(file, describe(loc), problem);
}

bool isSectionKeyword(std::string_view s) {
  static const std::array<std::string_view, 13> kSections = {
      ":requirements", ":types",           ":constants", ":predicates", ":functions",
      ":action",       ":durative-action", ":derived",   ":objects",    ":init",
      ":goal",         ":metric",          ":domain"};
  const std::string l = lower(s);
  return std::find(kSections.begin(), kSections.end(), l) != kSections.end();
}

// Reads all top-level forms. An unmatched ')' is reported where it stands; an unclosed '(' at
// the innermost list that was still open when a section keyword appeared nested too deep (the
// usual symptom of a missing ')'), else at the innermost list still open at the end. Lists
// nest at most limits::kMaxNesting deep: the formula parser and the formulas' evaluation recurse
// once per level. Symbols go into plan files (skeletons), so the text must be UTF-8.
std::vector<SExpr> readSExprs(std::string_view text, const std::string& file) {
  requireUtf8(text, file);
  std::vector<SExpr> top;
  std::vector<SExpr> stack;
  std::optional<SourceLocation> suspect;
  std::optional<SExpr> suspect_section;
  int line = 1;
  int col = 1;
  std::size_t i = 0;
  const std::size_t n = text.size();
  auto append = [&](SExpr e) {
    if (stack.empty()) {
      if (!e.list) fail(file, e.loc, "unexpected '" + e.text + "' outside parentheses");
      top.push_back(std::move(e));
    } else {
      stack.back().items.push_back(std::move(e));
    }
  };
  while (i < n) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      col = 1;
      ++i;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++col;
      ++i;
      continue;
    }
    if (c == ';') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    const SourceLocation loc{line, col};
    if (c == '(') {
      if (stack.size() >= static_cast<std::size_t>(limits::kMaxNesting))
        fail(file, loc,
             "lists nested deeper than " + std::to_string(limits::kMaxNesting) + " levels");
      SExpr e;
      e.list = true;
      e.loc = loc;
      stack.push_back(std::move(e));
      ++i;
      ++col;
      continue;
    }
    if (c == ')') {
      if (stack.empty()) fail(file, loc, "unbalanced parenthesis: ')' has no matching '('");
      SExpr e = std::move(stack.back());
      stack.pop_back();
      append(std::move(e));
      ++i;
      ++col;
      continue;
    }
    std::size_t j = i;
    while (j < n && !std::isspace(static_cast<unsigned char>(text[j])) && text[j] != '(' &&
           text[j] != ')' && text[j] != ';') {
      ++j;
    }
    SExpr sym;
    sym.text = std::string(text.substr(i, j - i));
    sym.loc = loc;
    // A section keyword heading a list nested deeper than (define (section ...)).
    if (!suspect && stack.size() > 2 && stack.back().items.empty() && isSectionKeyword(sym.text)) {
      suspect = stack[stack.size() - 2].loc;
      suspect_section = sym;
      suspect_section->loc = stack.back().loc;
    }
    col += static_cast<int>(j - i);
    i = j;
    append(std::move(sym));
  }
  if (!stack.empty()) {
    if (suspect) {
      fail(file, *suspect,
           "unbalanced parenthesis: '(' is not closed before (" + suspect_section->text + " at " +
               describe(suspect_section->loc));
    }
    fail(file, stack.back().loc, "unbalanced parenthesis: '(' is never closed");
  }
  return top;
}

// ---------------------------------------------------------------------------------------------
// Semantic parser shared by domains and problems.

enum class Section { kDomain, kProblem };

/// Variables of one parameter list, predicate or quantifier at most (the shipped domain has 3).
constexpr std::size_t kMaxVariables = 16;

class Parser {
 public:
  Parser(std::string file, Domain& domain) : file_(std::move(file)), d_(domain) {}

  Domain parseDomainForm(const SExpr& form);
  Problem parseProblemForm(const SExpr& form);

 private:
  [[noreturn]] void error(SourceLocation loc, const std::string& problem) const {
    fail(file_, loc, problem);
  }

  const std::string& symbol(const SExpr& e, const std::string& what) const {
    if (e.list) error(e.loc, "expected " + what + ", got a list");
    return e.text;
  }
  const SExpr& list(const SExpr& e, const std::string& what) const {
    if (!e.list) error(e.loc, "expected " + what + " in parentheses, got '" + e.text + "'");
    return e;
  }
  static bool isKeyword(const SExpr& e, std::string_view kw) {
    return !e.list && lower(e.text) == kw;
  }
  void require(std::string_view req, SourceLocation loc, const std::string& what) const {
    if (!d_.hasRequirement(req)) {
      error(loc, what + " needs requirement " + std::string(req) + " in (:requirements ...)");
    }
  }
  std::string name(const SExpr& e, const std::string& what) const {
    const std::string& s = symbol(e, what);
    if (s.empty() || s[0] == '?' || s[0] == ':' || s == "-") {
      error(e.loc, "expected " + what + ", got '" + s + "'");
    }
    return s;
  }
  void checkType(const std::string& type, SourceLocation loc) const {
    if (!d_.hasType(type)) error(loc, "unknown type '" + type + "'");
  }

  enum class ListKind { kTypes, kNames, kVariables };
  std::vector<TypedName> typedList(const std::vector<SExpr>& items, std::size_t begin,
                                   ListKind kind) const;
  void parseRequirements(const SExpr& section, std::vector<std::string>& out) const;
  void parseTypes(const SExpr& section);
  void parsePredicates(const SExpr& section);
  ActionSchema parseAction(const SExpr& section) const;

  using Scope = std::vector<TypedName>;
  std::string termType(const SExpr& term, const Scope& scope) const;
  Atom parseAtom(const SExpr& e, const Scope& scope, bool ground_only) const;
  Formula parseFormula(const SExpr& e, Scope& scope) const;
  Effect parseEffect(const SExpr& e, Scope& scope) const;
  std::vector<TypedName> quantifiedVariables(const SExpr& e, const Scope& scope) const;

  std::string file_;
  Domain& d_;  // the domain being built (domain files) or a copy of it (problem files)
  std::map<std::string, std::string> objects_;  // problem objects -> type
  std::set<std::string> implicit_types_;
};

std::vector<TypedName> Parser::typedList(const std::vector<SExpr>& items, std::size_t begin,
                                         ListKind kind) const {
  std::vector<TypedName> out;
  std::size_t pending = 0;  // names since the last "- type"
  const std::string what = kind == ListKind::kVariables ? "a variable '?x'"
                           : kind == ListKind::kTypes   ? "a type name"
                                                        : "a name";
  for (std::size_t i = begin; i < items.size(); ++i) {
    const SExpr& it = items[i];
    if (isKeyword(it, "-")) {
      require(":typing", it.loc, "a typed list");
      if (pending == 0) error(it.loc, "'-' must follow at least one name");
      if (i + 1 >= items.size()) error(it.loc, "'-' must be followed by a type");
      const SExpr& t = items[i + 1];
      if (t.list) {
        if (!t.items.empty() && isKeyword(t.items[0], "either")) {
          error(t.loc, "'either' types are not supported");
        }
        error(t.loc, "expected a type name after '-', got a list");
      }
      const std::string type = name(t, "a type name");
      if (kind != ListKind::kTypes) checkType(type, t.loc);
      for (std::size_t k = out.size() - pending; k < out.size(); ++k) out[k].type = type;
      pending = 0;
      ++i;
      continue;
    }
    if (it.list) error(it.loc, "expected " + what + ", got a list");
    if (kind == ListKind::kVariables) {
      if (it.text.size() < 2 || it.text[0] != '?') {
        error(it.loc, "expected a variable '?x', got '" + it.text + "'");
      }
      out.push_back({it.text, "object", it.loc});
    } else {
      out.push_back({name(it, what), "object", it.loc});
    }
    ++pending;
  }
  // Grounding binds every variable of a list to every object of its type (exponential in their
  // number) and recurses once per variable.
  if (kind == ListKind::kVariables && out.size() > kMaxVariables)
    error(out[kMaxVariables].loc,
          "more than " + std::to_string(kMaxVariables) + " variables in one list");
  return out;
}

void Parser::parseRequirements(const SExpr& section, std::vector<std::string>& out) const {
  static const std::set<std::string> kSupported = {":strips",
                                                   ":typing",
                                                   ":negative-preconditions",
                                                   ":disjunctive-preconditions",
                                                   ":equality",
                                                   ":existential-preconditions",
                                                   ":universal-preconditions",
                                                   ":quantified-preconditions",
                                                   ":conditional-effects",
                                                   ":adl"};
  static const std::set<std::string> kUnsupported = {
      ":numeric-fluents",       ":fluents",
      ":object-fluents",        ":durative-actions",
      ":duration-inequalities", ":continuous-effects",
      ":derived-predicates",    ":timed-initial-literals",
      ":preferences",           ":constraints",
      ":action-costs"};
  for (std::size_t i = 1; i < section.items.size(); ++i) {
    const SExpr& r = section.items[i];
    const std::string req = lower(symbol(r, "a requirement"));
    if (kUnsupported.count(req)) {
      error(r.loc, "unsupported requirement " + req +
                       " (Baustelle reads STRIPS with typing, negative, disjunctive and "
                       "quantified preconditions)");
    }
    if (!kSupported.count(req)) error(r.loc, "unknown requirement '" + req + "'");
    out.push_back(req);
  }
}

void Parser::parseTypes(const SExpr& section) {
  require(":typing", section.loc, "(:types ...)");
  for (const TypedName& t : typedList(section.items, 1, ListKind::kTypes)) {
    if (t.name == "object") error(t.loc, "type 'object' is built in and cannot be declared");
    auto it = std::find_if(d_.types.begin(), d_.types.end(),
                           [&](const TypeDecl& x) { return x.name == t.name; });
    if (it != d_.types.end()) {
      if (!implicit_types_.count(t.name)) error(t.loc, "type '" + t.name + "' declared twice");
      implicit_types_.erase(t.name);
      it->parent = t.type;
      it->loc = t.loc;
    } else {
      d_.types.push_back({t.name, t.type, t.loc});
    }
    // A supertype named only after '-' is declared implicitly, as most planners accept.
    if (!d_.hasType(t.type)) {
      d_.types.push_back({t.type, "object", t.loc});
      implicit_types_.insert(t.type);
    }
  }
  for (const TypeDecl& t : d_.types) {
    std::string cur = t.name;
    for (std::size_t steps = 0; cur != "object"; ++steps) {
      if (steps > d_.types.size()) {
        error(t.loc, "type hierarchy has a cycle through '" + t.name + "'");
      }
      auto it = std::find_if(d_.types.begin(), d_.types.end(),
                             [&](const TypeDecl& x) { return x.name == cur; });
      cur = it->parent;
    }
  }
}

void Parser::parsePredicates(const SExpr& section) {
  for (std::size_t i = 1; i < section.items.size(); ++i) {
    const SExpr& p = list(section.items[i], "a predicate declaration");
    if (p.items.empty()) error(p.loc, "empty predicate declaration");
    if (!p.items[0].list && isSectionKeyword(p.items[0].text)) {
      error(p.loc, "expected a predicate declaration, got (" + p.items[0].text +
                       " (is a ')' missing before it?)");
    }
    PredicateDecl decl;
    decl.name = name(p.items[0], "a predicate name");
    decl.loc = p.items[0].loc;
    if (d_.findPredicate(decl.name)) {
      error(decl.loc, "predicate '" + decl.name + "' declared twice");
    }
    decl.parameters = typedList(p.items, 1, ListKind::kVariables);
    for (std::size_t a = 0; a < decl.parameters.size(); ++a) {
      for (std::size_t b = 0; b < a; ++b) {
        if (decl.parameters[a].name == decl.parameters[b].name) {
          error(decl.parameters[a].loc, "variable " + decl.parameters[a].name + " listed twice");
        }
      }
    }
    d_.predicates.push_back(std::move(decl));
  }
}

std::string Parser::termType(const SExpr& term, const Scope& scope) const {
  const std::string& t = symbol(term, "a term");
  if (!t.empty() && t[0] == '?') {
    for (auto it = scope.rbegin(); it != scope.rend(); ++it) {
      if (it->name == t) return it->type;
    }
    error(term.loc, "unbound variable " + t);
  }
  if (const TypedName* c = d_.findConstant(t)) return c->type;
  if (auto it = objects_.find(t); it != objects_.end()) return it->second;
  error(term.loc, "unknown object or constant '" + t + "'");
}

Atom Parser::parseAtom(const SExpr& e, const Scope& scope, bool ground_only) const {
  Atom a;
  a.loc = e.loc;
  a.predicate = symbol(e.items[0], "a predicate name");
  const PredicateDecl* decl = d_.findPredicate(a.predicate);
  if (!decl) error(e.items[0].loc, "undeclared predicate '" + a.predicate + "'");
  const std::size_t arity = decl->parameters.size();
  if (e.items.size() - 1 != arity) {
    error(e.loc, "wrong arity: predicate '" + a.predicate + "' takes " + std::to_string(arity) +
                     (arity == 1 ? " argument" : " arguments") + ", got " +
                     std::to_string(e.items.size() - 1));
  }
  for (std::size_t k = 0; k < arity; ++k) {
    const SExpr& term = e.items[k + 1];
    if (term.list) error(term.loc, "expected a term, got a list");
    if (ground_only && !term.text.empty() && term.text[0] == '?') {
      error(term.loc, "variable " + term.text + " in a ground fact");
    }
    const std::string type = termType(term, scope);
    const std::string& want = decl->parameters[k].type;
    if (!d_.isSubtype(type, want)) {
      error(term.loc, "type mismatch: argument " + std::to_string(k + 1) + " of '" + a.predicate +
                          "' is " + term.text + " of type " + type + ", expected " + want);
    }
    a.args.push_back(term.text);
  }
  return a;
}

std::vector<TypedName> Parser::quantifiedVariables(const SExpr& e, const Scope& scope) const {
  const SExpr& vars = list(e, "a variable list");
  std::vector<TypedName> out = typedList(vars.items, 0, ListKind::kVariables);
  if (out.empty()) error(vars.loc, "a quantifier needs at least one variable");
  for (std::size_t a = 0; a < out.size(); ++a) {
    for (std::size_t b = 0; b < a; ++b) {
      if (out[a].name == out[b].name)
        error(out[a].loc, "variable " + out[a].name + " listed twice");
    }
  }
  (void)scope;  // shadowing an outer variable is allowed, as in PDDL
  return out;
}

Formula Parser::parseFormula(const SExpr& e, Scope& scope) const {
  if (!e.list) error(e.loc, "expected a formula in parentheses, got '" + e.text + "'");
  Formula f;
  f.loc = e.loc;
  if (e.items.empty()) return f;  // () is the empty conjunction
  const SExpr& head = e.items[0];
  if (head.list) error(head.loc, "expected a predicate or a connective, got a list");
  const std::string kw = lower(head.text);
  const std::size_t nargs = e.items.size() - 1;
  auto expectArgs = [&](std::size_t want) {
    if (nargs != want) {
      error(e.loc, "'" + kw + "' takes " + std::to_string(want) +
                       (want == 1 ? " argument" : " arguments") + ", got " + std::to_string(nargs));
    }
  };
  if (kw == "and" || kw == "or") {
    if (kw == "or") require(":disjunctive-preconditions", head.loc, "'or'");
    f.kind = kw == "and" ? Formula::Kind::kAnd : Formula::Kind::kOr;
    for (std::size_t i = 1; i < e.items.size(); ++i) {
      f.children.push_back(parseFormula(e.items[i], scope));
    }
    return f;
  }
  if (kw == "imply") {
    require(":disjunctive-preconditions", head.loc, "'imply'");
    expectArgs(2);
    f.kind = Formula::Kind::kImply;
    f.children.push_back(parseFormula(e.items[1], scope));
    f.children.push_back(parseFormula(e.items[2], scope));
    return f;
  }
  if (kw == "not") {
    expectArgs(1);
    f.kind = Formula::Kind::kNot;
    f.children.push_back(parseFormula(e.items[1], scope));
    const Formula::Kind ck = f.children[0].kind;
    if (ck == Formula::Kind::kAtom || ck == Formula::Kind::kEquals) {
      require(":negative-preconditions", head.loc, "a negative literal");
    } else {
      require(":disjunctive-preconditions", head.loc, "'not' over a compound formula");
    }
    return f;
  }
  if (kw == "exists" || kw == "forall") {
    require(kw == "exists" ? ":existential-preconditions" : ":universal-preconditions", head.loc,
            "'" + kw + "'");
    expectArgs(2);
    f.kind = kw == "exists" ? Formula::Kind::kExists : Formula::Kind::kForall;
    f.variables = quantifiedVariables(e.items[1], scope);
    const std::size_t mark = scope.size();
    scope.insert(scope.end(), f.variables.begin(), f.variables.end());
    f.children.push_back(parseFormula(e.items[2], scope));
    scope.resize(mark);
    return f;
  }
  if (kw == "=") {
    require(":equality", head.loc, "'='");
    expectArgs(2);
    f.kind = Formula::Kind::kEquals;
    f.atom.predicate = "=";
    f.atom.loc = e.loc;
    for (int k = 1; k <= 2; ++k) {
      if (e.items[k].list) error(e.items[k].loc, "expected a term, got a list");
      termType(e.items[k], scope);
      f.atom.args.push_back(e.items[k].text);
    }
    return f;
  }
  static const std::set<std::string> kUnsupported = {
      "when", "increase", "decrease",   "assign", "scale-up", "scale-down", "<",       ">",
      "<=",   ">=",       "preference", "at",     "over",     "either",     "sometime"};
  if (kUnsupported.count(kw)) error(head.loc, "unsupported construct '" + kw + "'");
  f.kind = Formula::Kind::kAtom;
  f.atom = parseAtom(e, scope, false);
  return f;
}

Effect Parser::parseEffect(const SExpr& e, Scope& scope) const {
  if (!e.list) error(e.loc, "expected an effect in parentheses, got '" + e.text + "'");
  Effect f;
  f.loc = e.loc;
  if (e.items.empty()) return f;
  const SExpr& head = e.items[0];
  if (head.list) error(head.loc, "expected a predicate or a connective, got a list");
  const std::string kw = lower(head.text);
  if (kw == "and") {
    for (std::size_t i = 1; i < e.items.size(); ++i) {
      f.children.push_back(parseEffect(e.items[i], scope));
    }
    return f;
  }
  if (kw == "not") {
    if (e.items.size() != 2) error(e.loc, "'not' in an effect takes one atom");
    const SExpr& a = list(e.items[1], "an atom");
    if (a.items.empty() || a.items[0].list || lower(a.items[0].text) == "and" ||
        lower(a.items[0].text) == "not" || lower(a.items[0].text) == "forall") {
      error(a.loc, "'not' in an effect takes one atom");
    }
    f.kind = Effect::Kind::kDelete;
    f.atom = parseAtom(a, scope, false);
    return f;
  }
  if (kw == "forall") {
    if (!d_.hasRequirement(":conditional-effects") &&
        !d_.hasRequirement(":universal-preconditions")) {
      error(head.loc,
            "'forall' in an effect needs requirement :conditional-effects or "
            ":universal-preconditions");
    }
    if (e.items.size() != 3) error(e.loc, "'forall' takes 2 arguments");
    f.kind = Effect::Kind::kForall;
    f.variables = quantifiedVariables(e.items[1], scope);
    const std::size_t mark = scope.size();
    scope.insert(scope.end(), f.variables.begin(), f.variables.end());
    f.children.push_back(parseEffect(e.items[2], scope));
    scope.resize(mark);
    return f;
  }
  if (kw == "when") error(head.loc, "conditional effects ('when') are not supported");
  static const std::set<std::string> kNumeric = {"increase", "decrease",   "assign",
                                                 "scale-up", "scale-down", "="};
  if (kNumeric.count(kw)) error(head.loc, "numeric effect '" + kw + "' is not supported");
  if (kw == "or" || kw == "exists" || kw == "imply") {
    error(head.loc, "'" + kw + "' is not allowed in an effect");
  }
  f.kind = Effect::Kind::kAdd;
  f.atom = parseAtom(e, scope, false);
  return f;
}

ActionSchema Parser::parseAction(const SExpr& section) const {
  if (section.items.size() < 2) error(section.loc, "(:action ...) needs a name");
  ActionSchema a;
  a.name = name(section.items[1], "an action name");
  a.loc = section.items[1].loc;
  const SExpr* params = nullptr;
  const SExpr* pre = nullptr;
  const SExpr* eff = nullptr;
  for (std::size_t i = 2; i < section.items.size(); i += 2) {
    const SExpr& key = section.items[i];
    if (key.list) {
      error(key.loc,
            "expected an action keyword (:parameters, :precondition or :effect), got a "
            "list");
    }
    const std::string kw = lower(key.text);
    const SExpr** slot = kw == ":parameters"     ? &params
                         : kw == ":precondition" ? &pre
                         : kw == ":effect"       ? &eff
                                                 : nullptr;
    if (!slot) {
      error(key.loc, "unknown action keyword '" + key.text +
                         "' (expected :parameters, :precondition or :effect)");
    }
    if (*slot) error(key.loc, "action keyword " + kw + " given twice");
    if (i + 1 >= section.items.size()) error(key.loc, "action keyword " + kw + " has no value");
    *slot = &section.items[i + 1];
  }
  Scope scope;
  if (params) {
    a.parameters = typedList(list(*params, "a parameter list").items, 0, ListKind::kVariables);
    for (std::size_t x = 0; x < a.parameters.size(); ++x) {
      for (std::size_t y = 0; y < x; ++y) {
        if (a.parameters[x].name == a.parameters[y].name) {
          error(a.parameters[x].loc, "parameter " + a.parameters[x].name + " listed twice");
        }
      }
    }
    scope = a.parameters;
  }
  if (pre) a.precondition = parseFormula(*pre, scope);
  if (eff) a.effect = parseEffect(*eff, scope);
  return a;
}

Domain Parser::parseDomainForm(const SExpr& form) {
  if (form.items.empty() || !isKeyword(form.items[0], "define")) {
    error(form.loc, "expected (define (domain NAME) ...)");
  }
  if (form.items.size() < 2 || !form.items[1].list || form.items[1].items.size() != 2 ||
      !isKeyword(form.items[1].items[0], "domain")) {
    error(form.items.size() < 2 ? form.loc : form.items[1].loc, "expected (domain NAME)");
  }
  d_.name = name(form.items[1].items[1], "a domain name");
  for (std::size_t i = 2; i < form.items.size(); ++i) {
    const SExpr& s = list(form.items[i], "a section such as (:predicates ...)");
    if (s.items.empty() || s.items[0].list) error(s.loc, "expected a section keyword");
    const SExpr& head = s.items[0];
    const std::string kw = lower(head.text);
    if (kw == ":requirements") {
      parseRequirements(s, d_.requirements);
    } else if (kw == ":types") {
      parseTypes(s);
    } else if (kw == ":constants") {
      for (TypedName& c : typedList(s.items, 1, ListKind::kNames)) {
        if (d_.findConstant(c.name)) error(c.loc, "constant '" + c.name + "' declared twice");
        d_.constants.push_back(std::move(c));
      }
    } else if (kw == ":predicates") {
      parsePredicates(s);
    } else if (kw == ":action") {
      ActionSchema a = parseAction(s);
      if (d_.findAction(a.name)) error(a.loc, "action '" + a.name + "' declared twice");
      d_.actions.push_back(std::move(a));
    } else if (kw == ":functions" || kw == ":durative-action" || kw == ":derived" ||
               kw == ":constraints") {
      error(head.loc, "unsupported section " + kw);
    } else {
      error(head.loc, "unknown keyword '" + head.text + "'");
    }
  }
  return d_;
}

Problem Parser::parseProblemForm(const SExpr& form) {
  Problem p;
  p.file = file_;
  if (form.items.empty() || !isKeyword(form.items[0], "define")) {
    error(form.loc, "expected (define (problem NAME) ...)");
  }
  if (form.items.size() < 2 || !form.items[1].list || form.items[1].items.size() != 2 ||
      !isKeyword(form.items[1].items[0], "problem")) {
    error(form.items.size() < 2 ? form.loc : form.items[1].loc, "expected (problem NAME)");
  }
  p.name = name(form.items[1].items[1], "a problem name");
  bool have_domain = false;
  for (std::size_t i = 2; i < form.items.size(); ++i) {
    const SExpr& s = list(form.items[i], "a section such as (:init ...)");
    if (s.items.empty() || s.items[0].list) error(s.loc, "expected a section keyword");
    const SExpr& head = s.items[0];
    const std::string kw = lower(head.text);
    if (kw == ":domain") {
      if (s.items.size() != 2) error(s.loc, "expected (:domain NAME)");
      p.domain = name(s.items[1], "a domain name");
      if (p.domain != d_.name) {
        error(s.items[1].loc,
              "problem is for domain '" + p.domain + "' but the domain is '" + d_.name + "'");
      }
      have_domain = true;
    } else if (kw == ":requirements") {
      parseRequirements(s, p.requirements);
      d_.requirements.insert(d_.requirements.end(), p.requirements.begin(), p.requirements.end());
    } else if (kw == ":objects") {
      for (TypedName& o : typedList(s.items, 1, ListKind::kNames)) {
        if (objects_.count(o.name)) error(o.loc, "object '" + o.name + "' declared twice");
        if (d_.findConstant(o.name)) {
          error(o.loc, "object '" + o.name + "' is already a constant of the domain");
        }
        objects_[o.name] = o.type;
        p.objects.push_back(std::move(o));
      }
    } else if (kw == ":init") {
      const Scope none;
      for (std::size_t k = 1; k < s.items.size(); ++k) {
        const SExpr& fact = list(s.items[k], "a fact");
        if (fact.items.empty() || fact.items[0].list) error(fact.loc, "expected a ground atom");
        const std::string fk = lower(fact.items[0].text);
        if (fk == "not") {
          error(fact.loc, "negative fact in :init (the initial state is closed-world: omit it)");
        }
        if (fk == "=" || fk == "at") error(fact.loc, "unsupported fact '" + fk + "' in :init");
        p.init.push_back(parseAtom(fact, none, true));
      }
    } else if (kw == ":goal") {
      if (s.items.size() != 2) error(s.loc, "expected (:goal FORMULA)");
      Scope scope;
      p.goal = parseFormula(s.items[1], scope);
    } else if (kw == ":metric" || kw == ":constraints") {
      error(head.loc, "unsupported section " + kw);
    } else {
      error(head.loc, "unknown keyword '" + head.text + "'");
    }
  }
  if (!have_domain) error(form.loc, "missing (:domain NAME)");
  return p;
}

std::string readFile(const std::string& path) { return readTextFile(path, limits::kPddlBytes); }

const SExpr& singleForm(const std::vector<SExpr>& forms, const std::string& file,
                        const char* what) {
  if (forms.empty()) throw InputError(file, "", std::string("no ") + what + " definition found");
  if (forms.size() > 1) fail(file, forms[1].loc, "unexpected content after the definition");
  return forms[0];
}

}  // namespace

Domain parseDomain(std::string_view text, std::string file) {
  const std::vector<SExpr> forms = readSExprs(text, file);
  Domain d;
  d.file = file;
  Parser parser(file, d);
  return parser.parseDomainForm(singleForm(forms, file, "(define (domain ...))"));
}

Domain parseDomainFile(const std::string& path) { return parseDomain(readFile(path), path); }

Problem parseProblem(std::string_view text, const Domain& domain, std::string file) {
  const std::vector<SExpr> forms = readSExprs(text, file);
  Domain copy = domain;  // problem requirements are added to the copy
  Parser parser(file, copy);
  return parser.parseProblemForm(singleForm(forms, file, "(define (problem ...))"));
}

Problem parseProblemFile(const std::string& path, const Domain& domain) {
  return parseProblem(readFile(path), domain, path);
}

}  // namespace baustelle::logic
