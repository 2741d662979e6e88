#include "logic/grounding.hpp"

#include <algorithm>
#include <cstring>
#include <functional>
#include <numeric>
#include <tuple>

#include "core/error.hpp"

namespace baustelle::logic {
namespace {

std::string packKey(int head, std::span<const int> args) {
  std::string k(sizeof(int) * (1 + args.size()), '\0');
  std::memcpy(k.data(), &head, sizeof(int));
  if (!args.empty()) std::memcpy(k.data() + sizeof(int), args.data(), sizeof(int) * args.size());
  return k;
}

// A ground formula in negation normal form over fluent literals, simplified on construction.
struct GF {
  enum class K { kTrue, kFalse, kLit, kAnd, kOr };
  K k = K::kTrue;
  int lit = 0;
  std::vector<GF> ch;
};

GF constant(bool v) {
  GF g;
  g.k = v ? GF::K::kTrue : GF::K::kFalse;
  return g;
}

GF literalFormula(int lit) {
  GF g;
  g.k = GF::K::kLit;
  g.lit = lit;
  return g;
}

// Conjunction (is_and) or disjunction, flattened, with constants absorbed.
GF junction(std::vector<GF> items, bool is_and) {
  const GF::K self = is_and ? GF::K::kAnd : GF::K::kOr;
  const GF::K unit = is_and ? GF::K::kTrue : GF::K::kFalse;  // neutral element
  const GF::K zero = is_and ? GF::K::kFalse : GF::K::kTrue;  // absorbing element
  GF out;
  out.k = self;
  for (GF& g : items) {
    if (g.k == unit) continue;
    if (g.k == zero) return constant(!is_and);
    if (g.k == self) {
      for (GF& c : g.ch) out.ch.push_back(std::move(c));
    } else {
      out.ch.push_back(std::move(g));
    }
  }
  if (out.ch.empty()) return constant(is_and);
  if (out.ch.size() == 1) return std::move(out.ch[0]);
  return out;
}

using Clauses = std::vector<std::vector<int>>;

struct CnfTooLarge {};

// Conjunctive normal form by distribution; throws CnfTooLarge past the literal cap.
Clauses toCnf(const GF& g, std::size_t cap) {
  switch (g.k) {
    case GF::K::kTrue:
      return {};
    case GF::K::kFalse:
      return {{}};
    case GF::K::kLit:
      return {{g.lit}};
    case GF::K::kAnd: {
      Clauses out;
      std::size_t lits = 0;
      for (const GF& c : g.ch) {
        for (auto& cl : toCnf(c, cap)) {
          lits += cl.size();
          if (lits > cap) throw CnfTooLarge{};
          out.push_back(std::move(cl));
        }
      }
      return out;
    }
    case GF::K::kOr: {
      Clauses acc = {{}};
      for (const GF& c : g.ch) {
        const Clauses cc = toCnf(c, cap);
        Clauses next;
        std::size_t lits = 0;
        for (const auto& a : acc) {
          for (const auto& b : cc) {
            std::vector<int> cl = a;
            cl.insert(cl.end(), b.begin(), b.end());
            lits += cl.size();
            if (lits > cap) throw CnfTooLarge{};
            next.push_back(std::move(cl));
          }
        }
        acc = std::move(next);
      }
      return acc;
    }
  }
  return {};
}

// Positive and negative unit literals plus the remaining clauses, or infeasible.
struct Cnf {
  std::vector<int> pos, neg;
  Clauses clauses;
  bool infeasible = false;
};

Cnf simplify(Clauses clauses) {
  Cnf out;
  for (auto& cl : clauses) {
    std::sort(cl.begin(), cl.end());
    cl.erase(std::unique(cl.begin(), cl.end()), cl.end());
  }
  // Drop tautologies (x or not x).
  std::erase_if(clauses, [](const std::vector<int>& cl) {
    for (std::size_t i = 1; i < cl.size(); ++i) {
      if (literalAtom(cl[i]) == literalAtom(cl[i - 1])) return true;
    }
    return false;
  });
  // Unit propagation to a fixpoint: units become pos/neg, satisfied clauses go, falsified
  // literals are removed.
  std::vector<int> units;  // literals
  bool changed = true;
  while (changed) {
    changed = false;
    for (auto& cl : clauses) {
      if (cl.size() == 1) {
        units.push_back(cl[0]);
        cl.clear();
        cl.push_back(-1);  // marker: consumed
        changed = true;
      }
    }
    std::erase_if(clauses, [](const std::vector<int>& cl) { return cl.size() == 1 && cl[0] < 0; });
    std::sort(units.begin(), units.end());
    units.erase(std::unique(units.begin(), units.end()), units.end());
    for (std::size_t i = 1; i < units.size(); ++i) {
      if (literalAtom(units[i]) == literalAtom(units[i - 1])) {
        out.infeasible = true;
        return out;
      }
    }
    for (auto& cl : clauses) {
      if (cl.empty()) {
        out.infeasible = true;
        return out;
      }
      bool satisfied = false;
      std::vector<int> kept;
      for (int lit : cl) {
        if (std::binary_search(units.begin(), units.end(), lit)) satisfied = true;
        if (!std::binary_search(units.begin(), units.end(), lit ^ 1)) kept.push_back(lit);
      }
      if (satisfied) {
        cl = {-1};
        changed = true;
      } else if (kept.size() != cl.size()) {
        if (kept.empty()) {
          out.infeasible = true;
          return out;
        }
        cl = std::move(kept);
        changed = true;
      }
    }
    std::erase_if(clauses, [](const std::vector<int>& cl) { return cl.size() == 1 && cl[0] < 0; });
  }
  for (const auto& cl : clauses) {
    if (cl.empty()) {
      out.infeasible = true;
      return out;
    }
  }
  for (int u : units) (literalNegated(u) ? out.neg : out.pos).push_back(literalAtom(u));
  std::sort(clauses.begin(), clauses.end());
  clauses.erase(std::unique(clauses.begin(), clauses.end()), clauses.end());
  out.clauses = std::move(clauses);
  return out;
}

struct RawAction {
  int schema = 0;
  std::vector<int> args;
  Cnf pre;
  std::vector<int> add, del;
};

class Grounder {
 public:
  Grounder(const Domain& d, const Problem& p, const GroundingOptions& o)
      : d_(d), p_(p), opt_(o), problem_file_(p.file.empty() ? "<programmatic>" : p.file) {}

  GroundTask run();

 private:
  [[noreturn]] void problemError(const std::string& where, const std::string& problem) const {
    throw InputError(problem_file_, where, problem);
  }
  [[noreturn]] void domainError(SourceLocation loc, const std::string& problem) const {
    throw InputError(d_.file.empty() ? "<domain>" : d_.file, describe(loc), problem);
  }
  std::string problemWhere(SourceLocation loc, const std::string& fallback) const {
    return loc.known() ? describe(loc) : fallback;
  }

  int typeId(const std::string& type, SourceLocation loc, bool in_problem,
             const std::string& where) const {
    auto it = type_id_.find(type);
    if (it != type_id_.end()) return it->second;
    if (in_problem) problemError(problemWhere(loc, where), "unknown type '" + type + "'");
    domainError(loc, "unknown type '" + type + "'");
  }
  bool isSubtype(int t, int super) const {
    for (; t >= 0; t = type_parent_[t]) {
      if (t == super) return true;
    }
    return false;
  }

  void setUpTypesAndObjects();
  void setUpPredicates();
  void readInit();
  void groundActions();
  Cnf groundGoal();

  int intern(int pred, std::span<const int> args);
  int resolveTerm(const std::string& term, SourceLocation loc, bool in_goal) const;
  GF atomFormula(const Atom& a, bool negated, bool in_goal);
  GF ground(const Formula& f, bool negated, bool in_goal);
  GF quantify(const Formula& f, bool negated, bool existential, bool in_goal);
  void enumerate(const std::vector<TypedName>& vars, std::size_t first, std::size_t slot0,
                 const std::function<bool()>& visit);
  void groundEffect(const Effect& e, std::vector<int>& add, std::vector<int>& del);
  const std::vector<int>& staticIndex(int pred, int pos, int object);

  const Domain& d_;
  const Problem& p_;
  GroundingOptions opt_;
  std::size_t bindings_ = 0;
  /// One more binding of a variable (declared at loc); InputError past opt_.max_bindings.
  void countBinding(SourceLocation loc) {
    if (++bindings_ > opt_.max_bindings)
      domainError(loc, "grounding takes more than " + std::to_string(opt_.max_bindings) +
                           " bindings of variables to objects: fewer parameters or quantified "
                           "variables, or fewer parts");
  }
  std::string problem_file_;

  std::unordered_map<std::string, int> type_id_;
  std::vector<int> type_parent_;
  std::vector<std::string> obj_name_;
  std::vector<int> obj_type_;
  std::unordered_map<std::string, int> obj_id_;
  std::vector<std::vector<int>> objs_of_type_;

  std::unordered_map<std::string, int> pred_id_;
  std::vector<int> arity_;
  std::vector<char> fluent_;
  std::vector<std::vector<int>> param_type_;  // per predicate

  std::vector<std::vector<int>> static_tuples_;  // per predicate, flat
  std::unordered_set<std::string> static_set_;
  // [pred][pos] -> per object, tuple indices; built on first use
  std::vector<std::vector<std::vector<std::vector<int>>>> static_index_;

  std::unordered_map<std::string, int> atom_id_;
  std::vector<int> atom_pred_;
  std::vector<std::vector<int>> atom_args_;
  std::vector<int> init_atoms_;

  struct Binding {
    const std::string* name;
    int object;
  };
  std::vector<Binding> scope_;

  std::vector<RawAction> actions_;
};

void Grounder::setUpTypesAndObjects() {
  type_id_["object"] = 0;
  type_parent_.push_back(-1);
  for (const TypeDecl& t : d_.types) {
    if (type_id_.count(t.name)) domainError(t.loc, "type '" + t.name + "' declared twice");
    type_id_[t.name] = static_cast<int>(type_parent_.size());
    type_parent_.push_back(-1);
  }
  for (const TypeDecl& t : d_.types) {
    type_parent_[type_id_[t.name]] = typeId(t.parent, t.loc, false, "");
  }
  for (std::size_t t = 0; t < type_parent_.size(); ++t) {  // cycles in programmatic domains
    int cur = static_cast<int>(t);
    for (std::size_t steps = 0; cur > 0; ++steps, cur = type_parent_[cur]) {
      if (steps > type_parent_.size()) domainError({}, "type hierarchy has a cycle");
    }
  }
  objs_of_type_.assign(type_parent_.size(), {});
  auto addObject = [&](const TypedName& o, bool constant, std::size_t index) {
    const std::string where = (constant ? "constant " : "object ") + std::to_string(index + 1);
    if (o.name.empty() || o.name[0] == '?' || o.name[0] == ':') {
      if (constant) domainError(o.loc, "invalid constant name '" + o.name + "'");
      problemError(problemWhere(o.loc, where), "invalid object name '" + o.name + "'");
    }
    if (obj_id_.count(o.name)) {
      if (constant) domainError(o.loc, "constant '" + o.name + "' declared twice");
      problemError(problemWhere(o.loc, where), "object '" + o.name + "' declared twice");
    }
    const int type = typeId(o.type, o.loc, !constant, where);
    const int id = static_cast<int>(obj_name_.size());
    obj_id_[o.name] = id;
    obj_name_.push_back(o.name);
    obj_type_.push_back(type);
    for (int t = type; t >= 0; t = type_parent_[t]) objs_of_type_[t].push_back(id);
  };
  for (std::size_t i = 0; i < d_.constants.size(); ++i) addObject(d_.constants[i], true, i);
  for (std::size_t i = 0; i < p_.objects.size(); ++i) addObject(p_.objects[i], false, i);
}

void Grounder::setUpPredicates() {
  for (const PredicateDecl& pd : d_.predicates) {
    if (pred_id_.count(pd.name)) domainError(pd.loc, "predicate '" + pd.name + "' declared twice");
    pred_id_[pd.name] = static_cast<int>(arity_.size());
    arity_.push_back(static_cast<int>(pd.parameters.size()));
    std::vector<int> types;
    for (const TypedName& v : pd.parameters) types.push_back(typeId(v.type, v.loc, false, ""));
    param_type_.push_back(std::move(types));
  }
  fluent_.assign(arity_.size(), 0);
  std::function<void(const Effect&)> mark = [&](const Effect& e) {
    if (e.kind == Effect::Kind::kAdd || e.kind == Effect::Kind::kDelete) {
      auto it = pred_id_.find(e.atom.predicate);
      if (it == pred_id_.end()) {
        domainError(e.atom.loc, "undeclared predicate '" + e.atom.predicate + "'");
      }
      fluent_[it->second] = 1;
    }
    for (const Effect& c : e.children) mark(c);
  };
  for (const ActionSchema& a : d_.actions) mark(a.effect);
  static_tuples_.assign(arity_.size(), {});
  static_index_.assign(arity_.size(), {});
}

int Grounder::intern(int pred, std::span<const int> args) {
  std::string key = packKey(pred, args);
  auto [it, inserted] = atom_id_.try_emplace(std::move(key), static_cast<int>(atom_pred_.size()));
  if (inserted) {
    atom_pred_.push_back(pred);
    atom_args_.emplace_back(args.begin(), args.end());
  }
  return it->second;
}

void Grounder::readInit() {
  for (std::size_t i = 0; i < p_.init.size(); ++i) {
    const Atom& a = p_.init[i];
    const std::string where = problemWhere(a.loc, "init fact " + std::to_string(i + 1));
    auto pit = pred_id_.find(a.predicate);
    if (pit == pred_id_.end()) problemError(where, "undeclared predicate '" + a.predicate + "'");
    const int pred = pit->second;
    if (static_cast<int>(a.args.size()) != arity_[pred]) {
      problemError(where, "wrong arity: predicate '" + a.predicate + "' takes " +
                              std::to_string(arity_[pred]) + " arguments, got " +
                              std::to_string(a.args.size()));
    }
    std::vector<int> args;
    for (std::size_t k = 0; k < a.args.size(); ++k) {
      auto oit = obj_id_.find(a.args[k]);
      if (oit == obj_id_.end()) problemError(where, "unknown object '" + a.args[k] + "'");
      if (!isSubtype(obj_type_[oit->second], param_type_[pred][k])) {
        const int ot = obj_type_[oit->second];
        problemError(where, "type mismatch: argument " + std::to_string(k + 1) + " of '" +
                                a.predicate + "' is " + a.args[k] + " of type " +
                                (ot == 0 ? std::string("object") : d_.types[ot - 1].name) +
                                ", expected " + d_.predicates[pred].parameters[k].type);
      }
      args.push_back(oit->second);
    }
    if (fluent_[pred]) {
      init_atoms_.push_back(intern(pred, args));
    } else if (static_set_.insert(packKey(pred, args)).second) {
      static_tuples_[pred].insert(static_tuples_[pred].end(), args.begin(), args.end());
    }
  }
}

const std::vector<int>& Grounder::staticIndex(int pred, int pos, int object) {
  auto& per_pos = static_index_[pred];
  if (per_pos.empty()) {
    const int n = arity_[pred];
    per_pos.assign(n, std::vector<std::vector<int>>(obj_name_.size()));
    const auto& tuples = static_tuples_[pred];
    for (std::size_t t = 0; t * n < tuples.size(); ++t) {
      for (int k = 0; k < n; ++k) per_pos[k][tuples[t * n + k]].push_back(static_cast<int>(t));
    }
  }
  return per_pos[pos][object];
}

int Grounder::resolveTerm(const std::string& term, SourceLocation loc, bool in_goal) const {
  if (!term.empty() && term[0] == '?') {
    for (auto it = scope_.rbegin(); it != scope_.rend(); ++it) {
      if (*it->name == term) return it->object;
    }
    if (in_goal) problemError(problemWhere(loc, "goal"), "unbound variable " + term);
    domainError(loc, "unbound variable " + term);
  }
  auto it = obj_id_.find(term);
  if (it == obj_id_.end()) {
    if (in_goal) problemError(problemWhere(loc, "goal"), "unknown object '" + term + "'");
    domainError(loc, "unknown object or constant '" + term + "'");
  }
  return it->second;
}

GF Grounder::atomFormula(const Atom& a, bool negated, bool in_goal) {
  auto pit = pred_id_.find(a.predicate);
  if (pit == pred_id_.end()) {
    if (in_goal) {
      problemError(problemWhere(a.loc, "goal"), "undeclared predicate '" + a.predicate + "'");
    }
    domainError(a.loc, "undeclared predicate '" + a.predicate + "'");
  }
  const int pred = pit->second;
  if (static_cast<int>(a.args.size()) != arity_[pred]) {
    const std::string msg = "wrong arity: predicate '" + a.predicate + "' takes " +
                            std::to_string(arity_[pred]) + " arguments, got " +
                            std::to_string(a.args.size());
    if (in_goal) problemError(problemWhere(a.loc, "goal"), msg);
    domainError(a.loc, msg);
  }
  int buf[8];
  std::vector<int> heap;
  int* args = buf;
  if (a.args.size() > 8) {
    heap.resize(a.args.size());
    args = heap.data();
  }
  for (std::size_t k = 0; k < a.args.size(); ++k) {
    args[k] = resolveTerm(a.args[k], a.loc, in_goal);
    if (in_goal && !isSubtype(obj_type_[args[k]], param_type_[pred][k])) {
      problemError(problemWhere(a.loc, "goal"), "type mismatch: argument " + std::to_string(k + 1) +
                                                    " of '" + a.predicate + "' is " + a.args[k] +
                                                    ", expected type " +
                                                    d_.predicates[pred].parameters[k].type);
    }
  }
  const std::span<const int> view(args, a.args.size());
  if (!fluent_[pred]) return constant(static_set_.count(packKey(pred, view)) != negated);
  return literalFormula(makeLiteral(intern(pred, view), negated));
}

// The items of f seen as a conjunction (conj) or disjunction, with their effective polarity.
void junctions(const Formula& f, bool negated, bool conj,
               std::vector<std::pair<const Formula*, bool>>& out) {
  using K = Formula::Kind;
  if ((f.kind == K::kAnd && negated != conj) || (f.kind == K::kOr && negated == conj)) {
    for (const Formula& c : f.children) junctions(c, negated, conj, out);
  } else if (f.kind == K::kNot) {
    junctions(f.children[0], !negated, conj, out);
  } else if (f.kind == K::kImply && negated == conj) {
    junctions(f.children[0], !negated, conj, out);
    junctions(f.children[1], negated, conj, out);
  } else {
    out.emplace_back(&f, negated);
  }
}

GF Grounder::ground(const Formula& f, bool negated, bool in_goal) {
  using K = Formula::Kind;
  switch (f.kind) {
    case K::kTrue:
      return constant(!negated);
    case K::kAtom:
      return atomFormula(f.atom, negated, in_goal);
    case K::kEquals: {
      const int a = resolveTerm(f.atom.args.at(0), f.loc, in_goal);
      const int b = resolveTerm(f.atom.args.at(1), f.loc, in_goal);
      return constant((a == b) != negated);
    }
    case K::kNot:
      return ground(f.children.at(0), !negated, in_goal);
    case K::kAnd:
    case K::kOr: {
      std::vector<GF> ch;
      const bool is_and = (f.kind == K::kAnd) != negated;
      for (const Formula& c : f.children) {
        ch.push_back(ground(c, negated, in_goal));
        // Short-circuit on the absorbing element.
        if (ch.back().k == (is_and ? GF::K::kFalse : GF::K::kTrue)) return constant(!is_and);
      }
      return junction(std::move(ch), is_and);
    }
    case K::kImply: {
      std::vector<GF> ch;
      ch.push_back(ground(f.children.at(0), !negated, in_goal));
      ch.push_back(ground(f.children.at(1), negated, in_goal));
      return junction(std::move(ch), negated);  // (a -> b) = (not a or b); negated: a and not b
    }
    case K::kExists:
      return quantify(f, negated, !negated, in_goal);
    case K::kForall:
      return quantify(f, negated, negated, in_goal);
  }
  return constant(true);
}

void Grounder::enumerate(const std::vector<TypedName>& vars, std::size_t first, std::size_t slot0,
                         const std::function<bool()>& visit) {
  // Binds the still unbound variables vars[first..] (scope slots slot0 + i) by type.
  std::size_t i = first;
  while (i < vars.size() && scope_[slot0 + i].object >= 0) ++i;
  if (i == vars.size()) {
    visit();
    return;
  }
  const int type = typeId(vars[i].type, vars[i].loc, false, "");
  for (int o : objs_of_type_[type]) {
    countBinding(vars[i].loc);
    scope_[slot0 + i].object = o;
    bool stop = false;
    enumerate(vars, i + 1, slot0, [&] {
      stop = !visit();
      return !stop;
    });
    scope_[slot0 + i].object = -1;
    if (stop) return;
  }
}

GF Grounder::quantify(const Formula& f, bool negated, bool existential, bool in_goal) {
  const std::vector<TypedName>& vars = f.variables;
  const Formula& body = f.children.at(0);
  const std::size_t slot0 = scope_.size();
  for (const TypedName& v : vars) scope_.push_back({&v.name, -1});
  auto varIndex = [&](const std::string& t) -> int {
    for (std::size_t i = vars.size(); i-- > 0;) {
      if (vars[i].name == t) return static_cast<int>(i);
    }
    return -1;
  };

  // A guard is a static atom that must hold for the binding to matter: a positive conjunct of an
  // existential body, a negated disjunct of a universal one. Only its static tuples are visited.
  std::vector<std::pair<const Formula*, bool>> items;
  junctions(body, negated, existential, items);
  const Atom* guard = nullptr;
  int guard_cover = 0;
  for (const auto& [g, neg] : items) {
    if (g->kind != Formula::Kind::kAtom || neg == existential) continue;
    auto pit = pred_id_.find(g->atom.predicate);
    if (pit == pred_id_.end() || fluent_[pit->second]) continue;
    int cover = 0;
    for (const std::string& t : g->atom.args) cover += varIndex(t) >= 0;
    if (cover > guard_cover) {
      guard = &g->atom;
      guard_cover = cover;
    }
  }

  std::vector<GF> parts;
  const GF::K absorbing = existential ? GF::K::kTrue : GF::K::kFalse;
  bool absorbed = false;
  auto visit = [&]() {
    GF g = ground(body, negated, in_goal);
    if (g.k == absorbing) {
      absorbed = true;
      return false;
    }
    parts.push_back(std::move(g));
    return true;
  };

  if (guard) {
    const int pred = pred_id_.at(guard->predicate);
    const int n = arity_[pred];
    std::vector<int> fixed(n, -1), slot(n, -1);
    for (int k = 0; k < n; ++k) {
      const int vi = varIndex(guard->args[k]);
      if (vi >= 0) {
        slot[k] = vi;
      } else {
        fixed[k] = resolveTerm(guard->args[k], guard->loc, in_goal);
      }
    }
    // Visit the tuples through the index of a fixed argument, or all of them.
    const std::vector<int>* candidates = nullptr;
    for (int k = 0; k < n; ++k) {
      if (fixed[k] < 0) continue;
      const std::vector<int>& c = staticIndex(pred, k, fixed[k]);
      if (!candidates || c.size() < candidates->size()) candidates = &c;
    }
    const std::vector<int>& tuples = static_tuples_[pred];
    const std::size_t num_tuples = n > 0 ? tuples.size() / n : 0;
    const std::size_t count = candidates ? candidates->size() : num_tuples;
    for (std::size_t c = 0; c < count && !absorbed; ++c) {
      const std::size_t t = candidates ? static_cast<std::size_t>((*candidates)[c]) : c;
      const int* tuple = tuples.data() + t * n;
      bool ok = true;
      for (int k = 0; k < n && ok; ++k) {
        if (fixed[k] >= 0) {
          ok = tuple[k] == fixed[k];
          continue;
        }
        Binding& b = scope_[slot0 + slot[k]];
        if (b.object >= 0) {
          ok = b.object == tuple[k];
        } else {
          const int type = typeId(vars[slot[k]].type, vars[slot[k]].loc, false, "");
          ok = isSubtype(obj_type_[tuple[k]], type);
          if (ok) b.object = tuple[k];
        }
      }
      if (ok) enumerate(vars, 0, slot0, visit);
      for (std::size_t i = 0; i < vars.size(); ++i) scope_[slot0 + i].object = -1;
    }
  } else {
    enumerate(vars, 0, slot0, visit);
  }
  scope_.resize(slot0);
  if (absorbed) return constant(existential);
  return junction(std::move(parts), !existential);
}

void Grounder::groundEffect(const Effect& e, std::vector<int>& add, std::vector<int>& del) {
  switch (e.kind) {
    case Effect::Kind::kAnd:
      for (const Effect& c : e.children) groundEffect(c, add, del);
      return;
    case Effect::Kind::kAdd:
    case Effect::Kind::kDelete: {
      const GF g = atomFormula(e.atom, false, false);
      (e.kind == Effect::Kind::kAdd ? add : del).push_back(literalAtom(g.lit));
      return;
    }
    case Effect::Kind::kForall: {
      const std::size_t slot0 = scope_.size();
      for (const TypedName& v : e.variables) scope_.push_back({&v.name, -1});
      enumerate(e.variables, 0, slot0, [&] {
        groundEffect(e.children.at(0), add, del);
        return true;
      });
      scope_.resize(slot0);
      return;
    }
  }
}

void Grounder::groundActions() {
  for (std::size_t s = 0; s < d_.actions.size(); ++s) {
    const ActionSchema& schema = d_.actions[s];
    const std::size_t n = schema.parameters.size();
    scope_.clear();
    for (const TypedName& v : schema.parameters) scope_.push_back({&v.name, -1});
    std::vector<int> types;
    for (const TypedName& v : schema.parameters) types.push_back(typeId(v.type, v.loc, false, ""));

    // Top-level static literals over parameters only, checked as soon as they are bound.
    std::vector<std::pair<const Formula*, bool>> items;
    junctions(schema.precondition, false, true, items);
    std::vector<std::vector<std::pair<const Formula*, bool>>> filters(n + 1);
    for (const auto& item : items) {
      const Formula& g = *item.first;
      if (g.kind == Formula::Kind::kAtom) {
        auto pit = pred_id_.find(g.atom.predicate);
        if (pit == pred_id_.end() || fluent_[pit->second]) continue;
      } else if (g.kind != Formula::Kind::kEquals) {
        continue;
      }
      int last = -1;
      bool params_only = true;
      for (const std::string& t : g.atom.args) {
        if (t.empty() || t[0] != '?') continue;
        int idx = -1;
        for (std::size_t i = 0; i < n; ++i) {
          if (schema.parameters[i].name == t) idx = static_cast<int>(i);
        }
        if (idx < 0) params_only = false;
        last = std::max(last, idx);
      }
      if (params_only) filters[last + 1].push_back(item);
    }
    auto passes = [&](std::size_t level) {
      for (const auto& [g, neg] : filters[level]) {
        if (ground(*g, neg, false).k == GF::K::kFalse) return false;
      }
      return true;
    };
    if (!passes(0)) continue;

    std::function<void(std::size_t)> bind = [&](std::size_t i) {
      if (i == n) {
        GF pre = ground(schema.precondition, false, false);
        if (pre.k == GF::K::kFalse) return;
        RawAction a;
        a.schema = static_cast<int>(s);
        for (const Binding& b : scope_) a.args.push_back(b.object);
        try {
          a.pre = simplify(toCnf(pre, opt_.max_cnf_literals));
        } catch (const CnfTooLarge&) {
          domainError(schema.loc, "precondition of '" + schema.name +
                                      "' grows past max_cnf_literals in conjunctive normal form");
        }
        if (a.pre.infeasible) return;
        groundEffect(schema.effect, a.add, a.del);
        std::sort(a.add.begin(), a.add.end());
        a.add.erase(std::unique(a.add.begin(), a.add.end()), a.add.end());
        std::sort(a.del.begin(), a.del.end());
        a.del.erase(std::unique(a.del.begin(), a.del.end()), a.del.end());
        std::erase_if(a.del,
                      [&](int x) { return std::binary_search(a.add.begin(), a.add.end(), x); });
        actions_.push_back(std::move(a));
        return;
      }
      for (int o : objs_of_type_[types[i]]) {
        countBinding(schema.parameters[i].loc);
        scope_[i].object = o;
        if (passes(i + 1)) bind(i + 1);
      }
      scope_[i].object = -1;
    };
    bind(0);
  }
  scope_.clear();
}

Cnf Grounder::groundGoal() {
  scope_.clear();
  const GF goal = ground(p_.goal, false, true);
  try {
    return simplify(toCnf(goal, opt_.max_cnf_literals));
  } catch (const CnfTooLarge&) {
    problemError(problemWhere(p_.goal.loc, "goal"),
                 "goal grows past max_cnf_literals in conjunctive normal form");
  }
}

GroundTask Grounder::run() {
  setUpTypesAndObjects();
  setUpPredicates();
  readInit();
  groundActions();
  const Cnf goal = groundGoal();

  // Atom ids sorted by (predicate, arguments), so the atoms of one predicate are contiguous.
  const int na = static_cast<int>(atom_pred_.size());
  std::vector<int> order(na);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::tie(atom_pred_[a], atom_args_[a]) < std::tie(atom_pred_[b], atom_args_[b]);
  });
  std::vector<int> new_id(na);
  for (int i = 0; i < na; ++i) new_id[order[i]] = i;
  auto remapAtoms = [&](std::vector<int> v) {
    for (int& x : v) x = new_id[x];
    std::sort(v.begin(), v.end());
    return v;
  };
  auto remapClause = [&](std::vector<int> v) {
    for (int& x : v) x = makeLiteral(new_id[literalAtom(x)], literalNegated(x));
    std::sort(v.begin(), v.end());
    return v;
  };

  GroundTask t;
  t.domain_name = d_.name;
  t.problem_name = p_.name;
  t.object_names = obj_name_;
  t.object_type = obj_type_;
  t.type_names.push_back("object");
  for (const TypeDecl& td : d_.types) t.type_names.push_back(td.name);
  t.type_parent = type_parent_;
  t.predicate_param_types = param_type_;
  for (std::size_t o = 0; o < obj_name_.size(); ++o)
    t.object_index[obj_name_[o]] = static_cast<int>(o);
  for (std::size_t p = 0; p < d_.predicates.size(); ++p) {
    t.predicate_names.push_back(d_.predicates[p].name);
    t.predicate_index[d_.predicates[p].name] = static_cast<int>(p);
  }
  t.predicate_arity = arity_;
  t.predicate_fluent = fluent_;
  for (std::size_t s = 0; s < d_.actions.size(); ++s) {
    t.schema_names.push_back(d_.actions[s].name);
    t.schema_index[d_.actions[s].name] = static_cast<int>(s);
  }

  t.atom_args_begin.push_back(0);
  t.unary_atom.assign(arity_.size() * obj_name_.size(), -1);
  for (int i = 0; i < na; ++i) {
    const int old = order[i];
    t.atom_predicate.push_back(atom_pred_[old]);
    t.atom_args.insert(t.atom_args.end(), atom_args_[old].begin(), atom_args_[old].end());
    t.atom_args_begin.push_back(static_cast<int>(t.atom_args.size()));
    t.atom_index[packKey(atom_pred_[old], atom_args_[old])] = i;
    if (atom_args_[old].size() == 1) {
      t.unary_atom[static_cast<std::size_t>(atom_pred_[old]) * obj_name_.size() +
                   atom_args_[old][0]] = i;
    }
  }
  t.initial = State(na);
  for (int a : init_atoms_) t.initial.set(new_id[a]);

  auto pushRange = [](std::vector<int>& begin, std::vector<int>& items, const std::vector<int>& v) {
    if (begin.empty()) begin.push_back(0);
    items.insert(items.end(), v.begin(), v.end());
    begin.push_back(static_cast<int>(items.size()));
  };
  t.clause_begin.push_back(0);
  t.pre_clause_begin.push_back(0);
  for (std::size_t a = 0; a < actions_.size(); ++a) {
    const RawAction& r = actions_[a];
    t.action_schema.push_back(r.schema);
    pushRange(t.action_args_begin, t.action_args, r.args);
    t.action_index[packKey(r.schema, r.args)] = static_cast<int>(a);
    pushRange(t.pre_pos_begin, t.pre_pos, remapAtoms(r.pre.pos));
    pushRange(t.pre_neg_begin, t.pre_neg, remapAtoms(r.pre.neg));
    for (const auto& cl : r.pre.clauses) {
      const std::vector<int> mapped = remapClause(cl);
      t.clause_literals.insert(t.clause_literals.end(), mapped.begin(), mapped.end());
      t.clause_begin.push_back(static_cast<int>(t.clause_literals.size()));
    }
    t.pre_clause_begin.push_back(static_cast<int>(t.clause_begin.size()) - 1);
    pushRange(t.add_begin, t.add, remapAtoms(r.add));
    pushRange(t.del_begin, t.del, remapAtoms(r.del));
  }
  for (auto* begin :
       {&t.action_args_begin, &t.pre_pos_begin, &t.pre_neg_begin, &t.add_begin, &t.del_begin}) {
    if (begin->empty()) begin->push_back(0);
  }
  t.goal_unsatisfiable = goal.infeasible;
  t.goal_pos = remapAtoms(goal.pos);
  t.goal_neg = remapAtoms(goal.neg);
  t.goal_clause_first = static_cast<int>(t.clause_begin.size()) - 1;
  for (const auto& cl : goal.clauses) {
    const std::vector<int> mapped = remapClause(cl);
    t.clause_literals.insert(t.clause_literals.end(), mapped.begin(), mapped.end());
    t.clause_begin.push_back(static_cast<int>(t.clause_literals.size()));
  }
  t.goal_clause_end = static_cast<int>(t.clause_begin.size()) - 1;

  // Anchors: prefer an atom false initially (holds, lifted: rarely true), then the one shared by
  // the most actions (free crane: when false, hundreds of picks are skipped at once).
  const int nact = t.numActions();
  std::vector<int> share(na, 0);
  for (int x : t.pre_pos) ++share[x];
  t.anchor_of_action.assign(nact, -1);
  std::vector<int> count(na + 1, 0);
  for (int a = 0; a < nact; ++a) {
    int best = -1;
    for (int x : t.prePos(a)) {
      if (best < 0) {
        best = x;
        continue;
      }
      const auto key = [&](int y) { return std::make_pair(!t.initial.test(y), share[y]); };
      if (key(x) > key(best)) best = x;
    }
    t.anchor_of_action[a] = best;
    if (best < 0) {
      t.unanchored_actions.push_back(a);
    } else {
      ++count[best + 1];
    }
  }
  for (int i = 0; i < na; ++i) count[i + 1] += count[i];
  t.anchor_begin = count;
  t.anchor_actions.assign(count[na], 0);
  std::vector<int> fill(count.begin(), count.end() - 1);
  for (int a = 0; a < nact; ++a) {
    if (t.anchor_of_action[a] >= 0) t.anchor_actions[fill[t.anchor_of_action[a]]++] = a;
  }
  t.anchor_mask.assign(t.numWords(), 0);
  for (int i = 0; i < na; ++i) {
    if (t.anchor_begin[i + 1] > t.anchor_begin[i]) t.anchor_mask[wordOf(i)] |= bitOf(i);
  }
  t.static_facts = static_set_;
  return t;
}

}  // namespace

GroundTask groundTask(const Domain& domain, const Problem& problem,
                      const GroundingOptions& options) {
  return Grounder(domain, problem, options).run();
}

int GroundTask::objectId(std::string_view name) const {
  auto it = object_index.find(std::string(name));
  return it == object_index.end() ? -1 : it->second;
}

int GroundTask::predicateId(std::string_view name) const {
  auto it = predicate_index.find(std::string(name));
  return it == predicate_index.end() ? -1 : it->second;
}

int GroundTask::schemaId(std::string_view name) const {
  auto it = schema_index.find(std::string(name));
  return it == schema_index.end() ? -1 : it->second;
}

int GroundTask::typeId(std::string_view name) const {
  auto it = std::find(type_names.begin(), type_names.end(), name);
  return it == type_names.end() ? -1 : static_cast<int>(it - type_names.begin());
}

int GroundTask::atomId(int predicate, std::span<const int> args) const {
  auto it = atom_index.find(packKey(predicate, args));
  return it == atom_index.end() ? -1 : it->second;
}

namespace {
bool objectIds(const GroundTask& t, const std::vector<std::string>& names, std::vector<int>& ids) {
  for (const std::string& n : names) {
    ids.push_back(t.objectId(n));
    if (ids.back() < 0) return false;
  }
  return true;
}
}  // namespace

int GroundTask::atomId(std::string_view predicate, const std::vector<std::string>& args) const {
  const int p = predicateId(predicate);
  std::vector<int> ids;
  if (p < 0 || !objectIds(*this, args, ids)) return -1;
  return atomId(p, ids);
}

int GroundTask::actionId(int schema, std::span<const int> args) const {
  auto it = action_index.find(packKey(schema, args));
  return it == action_index.end() ? -1 : it->second;
}

int GroundTask::actionId(std::string_view schema, const std::vector<std::string>& args) const {
  const int s = schemaId(schema);
  std::vector<int> ids;
  if (s < 0 || !objectIds(*this, args, ids)) return -1;
  return actionId(s, ids);
}

bool GroundTask::isStaticFact(int predicate, std::span<const int> args) const {
  return static_facts.count(packKey(predicate, args)) > 0;
}

std::string GroundTask::atomName(int atom) const {
  std::string s = "(" + predicate_names[atom_predicate[atom]];
  for (int o : atomArgs(atom)) s += " " + object_names[o];
  return s + ")";
}

std::string GroundTask::actionName(int a) const {
  std::string s = "(" + schema_names[action_schema[a]];
  for (int o : actionArgs(a)) s += " " + object_names[o];
  return s + ")";
}

std::string GroundTask::preconditionText(int a) const {
  std::vector<std::string> items;
  for (int x : prePos(a)) items.push_back(atomName(x));
  for (int x : preNeg(a)) items.push_back("(not " + atomName(x) + ")");
  for (int c = clauseFirst(a); c < clauseEnd(a); ++c) {
    std::string s = "(or";
    for (int lit : clause(c)) {
      const std::string n = atomName(literalAtom(lit));
      s += " " + (literalNegated(lit) ? "(not " + n + ")" : n);
    }
    items.push_back(s + ")");
  }
  if (items.size() == 1) return items[0];
  std::string s = "(and";
  for (const std::string& i : items) s += " " + i;
  return s + ")";
}

}  // namespace baustelle::logic
