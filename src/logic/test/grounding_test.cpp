#include "logic/grounding.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <algorithm>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "core/error.hpp"
#include "logic/construction.hpp"
#include "logic/pddl_parser.hpp"
#include "logic/search.hpp"
#include "logic/test/construction_domain.hpp"

namespace baustelle::logic {
namespace {

using test::constructionDomain;

// p0 (ground) - p1 - p2.
ConstructionSpec threeParts() {
  ConstructionSpec spec;
  spec.parts = indexedPartNames(3);
  spec.ground = {0};
  spec.neighbours = {{0, 1}, {1, 2}};
  return spec;
}

std::set<std::string> names(const GroundTask& t, const std::vector<int>& actions) {
  std::set<std::string> out;
  for (int a : actions) out.insert(t.actionName(a));
  return out;
}

TEST(Grounding, ThreePartDesignGroundsToFourActionsPerPart) {
  const ConstructionSpec spec = threeParts();
  const GroundTask t = groundTask(constructionDomain(), constructionProblem(spec));
  EXPECT_EQ(t.numActions(), 4 * 3);
  for (const char* schema : {"pick", "liftUp", "handover", "place"}) {
    int n = 0;
    for (int a = 0; a < t.numActions(); ++a) n += t.schema_names[t.action_schema[a]] == schema;
    EXPECT_EQ(n, 3) << schema;
  }
  // Fluent atoms: instock, lifted, placed per part, free per robot, holds per robot and part.
  EXPECT_EQ(t.numAtoms(), 3 * 3 + 2 + 2 * 3);
  EXPECT_FALSE(t.predicate_fluent[t.predicateId("ground")]);
  EXPECT_FALSE(t.predicate_fluent[t.predicateId("neighbor")]);
  EXPECT_TRUE(t.predicate_fluent[t.predicateId("placed")]);
  EXPECT_EQ(t.atomId("ground", {"p0"}), -1);  // static: not a state atom
  EXPECT_TRUE(t.isStaticFact(t.predicateId("ground"), std::vector<int>{t.objectId("p0")}));

  // The support rule, grounded over the actual neighbours.
  EXPECT_EQ(t.preconditionText(t.actionId("place", {"mobile", "p0"})), "(holds mobile p0)");
  EXPECT_EQ(t.preconditionText(t.actionId("place", {"mobile", "p1"})),
            "(and (holds mobile p1) (or (placed p0) (placed p2)))");
  EXPECT_EQ(t.preconditionText(t.actionId("place", {"mobile", "p2"})),
            "(and (holds mobile p2) (placed p1))");
  EXPECT_EQ(t.preconditionText(t.actionId("handover", {"mobile", "p1", "crane"})),
            "(and (free mobile) (holds crane p1) (lifted p1))");
  // Initial state: every part in stock, both robots free, nothing else.
  std::set<std::string> init;
  for (int x : t.initial.trueAtoms()) init.insert(t.atomName(x));
  EXPECT_EQ(init, (std::set<std::string>{"(free crane)", "(free mobile)", "(instock p0)",
                                         "(instock p1)", "(instock p2)"}));
  EXPECT_FALSE(isGoal(t, t.initial));
}

TEST(Grounding, ApplicabilityFollowsWhoHoldsWhat) {
  const GroundTask t = groundTask(constructionDomain(), constructionProblem(threeParts()));
  auto act = [&](const std::string& schema, std::vector<std::string> args) {
    const int a = t.actionId(schema, args);
    EXPECT_GE(a, 0) << schema;
    return a;
  };
  State s = t.initial;
  // Only the crane can act first: it may pick any stocked part.
  EXPECT_EQ(names(t, applicableActions(t, s)),
            (std::set<std::string>{"(pick crane p0)", "(pick crane p1)", "(pick crane p2)"}));
  s = successor(t, s, act("pick", {"crane", "p1"}));
  EXPECT_EQ(names(t, applicableActions(t, s)), (std::set<std::string>{"(liftUp crane p1)"}));
  s = successor(t, s, act("liftUp", {"crane", "p1"}));
  EXPECT_EQ(names(t, applicableActions(t, s)),
            (std::set<std::string>{"(handover mobile p1 crane)"}));
  s = successor(t, s, act("handover", {"mobile", "p1", "crane"}));
  // The mobile robot holds p1, but p1 is not a ground part and no neighbour is placed yet.
  EXPECT_FALSE(isApplicable(t, s, act("place", {"mobile", "p1"})));
  EXPECT_EQ(names(t, applicableActions(t, s)),
            (std::set<std::string>{"(pick crane p0)", "(pick crane p2)"}));

  // The ground part can be placed, but only after the handover.
  State g = t.initial;
  const int place0 = act("place", {"mobile", "p0"});
  for (const char* schema : {"pick", "liftUp", "handover"}) {
    EXPECT_FALSE(isApplicable(t, g, place0)) << "before " << schema;
    std::vector<std::string> args = {std::string(schema) == "handover" ? "mobile" : "crane", "p0"};
    if (std::string(schema) == "handover") args.push_back("crane");
    g = successor(t, g, act(schema, args));
  }
  EXPECT_TRUE(isApplicable(t, g, place0));
  g = successor(t, g, place0);
  EXPECT_TRUE(g.test(t.atomId("placed", {"p0"})));
  EXPECT_TRUE(g.test(t.atomId("free", {"mobile"})));
  EXPECT_FALSE(g.test(t.atomId("lifted", {"p0"})));
  // Now p1 has a placed neighbour.
  for (auto [schema, args] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"pick", {"crane", "p1"}},
           {"liftUp", {"crane", "p1"}},
           {"handover", {"mobile", "p1", "crane"}}}) {
    g = successor(t, g, act(schema, args));
  }
  EXPECT_TRUE(isApplicable(t, g, act("place", {"mobile", "p1"})));
}

// Random connected-ish design: a path through all parts plus random chords.
ConstructionSpec randomSpec(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  ConstructionSpec spec;
  spec.parts = indexedPartNames(n);
  for (int i = 0; i < n; ++i) {
    if (rng() % 4 == 0) spec.ground.push_back(i);
    if (i > 0) spec.neighbours.emplace_back(static_cast<int>(rng() % i), i);
    if (i > 1 && rng() % 2) spec.neighbours.emplace_back(static_cast<int>(rng() % (i - 1)), i);
  }
  if (spec.ground.empty()) spec.ground.push_back(0);
  return spec;
}

TEST(Grounding, ApplicabilityMatchesTheSupportRuleAndABruteForceScan) {
  const ConstructionSpec spec = randomSpec(12, 7);
  const GroundTask t = groundTask(constructionDomain(), constructionProblem(spec));
  const ConstructionIndex ix = constructionIndex(t, spec);
  std::vector<std::set<int>> nbr(spec.parts.size());
  for (auto [a, b] : spec.neighbours) {
    nbr[a].insert(b);
    nbr[b].insert(a);
  }
  std::mt19937_64 rng(11);
  int placements_seen = 0;
  for (int walk = 0; walk < 200; ++walk) {
    State s = t.initial;
    for (int step = 0; step < 40; ++step) {
      std::vector<int> fast = applicableActions(t, s);
      std::sort(fast.begin(), fast.end());
      std::vector<int> scan;
      for (int a = 0; a < t.numActions(); ++a) {
        if (isApplicable(t, s, a)) scan.push_back(a);
      }
      ASSERT_EQ(fast, scan);
      for (std::size_t p = 0; p < spec.parts.size(); ++p) {
        bool supported = std::count(spec.ground.begin(), spec.ground.end(), p) > 0;
        for (int q : nbr[p]) supported = supported || s.test(ix.placed[q]);
        const bool expect = s.test(ix.mobile_holds[p]) && supported;
        ASSERT_EQ(ix.place[p] >= 0 && isApplicable(t, s, ix.place[p]), expect) << "part " << p;
        placements_seen += expect;
      }
      if (fast.empty()) break;
      s = successor(t, s, fast[rng() % fast.size()]);
    }
  }
  EXPECT_GT(placements_seen, 50);  // the walks did exercise the support rule
}

// Evaluates a lifted formula directly by enumerating every object for quantifiers: an
// independent reference for the grounder's static-guided expansion.
bool naiveHolds(const GroundTask& t, const State& s, const Formula& f,
                std::map<std::string, int>& b) {
  auto term = [&](const std::string& x) { return x[0] == '?' ? b.at(x) : t.objectId(x); };
  using K = Formula::Kind;
  switch (f.kind) {
    case K::kTrue:
      return true;
    case K::kAtom: {
      std::vector<int> args;
      for (const std::string& x : f.atom.args) args.push_back(term(x));
      const int p = t.predicateId(f.atom.predicate);
      if (!t.predicate_fluent[p]) return t.isStaticFact(p, args);
      const int atom = t.atomId(p, args);
      return atom >= 0 && s.test(atom);
    }
    case K::kEquals:
      return term(f.atom.args[0]) == term(f.atom.args[1]);
    case K::kNot:
      return !naiveHolds(t, s, f.children[0], b);
    case K::kAnd:
      return std::all_of(f.children.begin(), f.children.end(),
                         [&](const Formula& c) { return naiveHolds(t, s, c, b); });
    case K::kOr:
      return std::any_of(f.children.begin(), f.children.end(),
                         [&](const Formula& c) { return naiveHolds(t, s, c, b); });
    case K::kImply:
      return !naiveHolds(t, s, f.children[0], b) || naiveHolds(t, s, f.children[1], b);
    case K::kExists:
    case K::kForall: {
      const bool exists = f.kind == K::kExists;
      std::function<bool(std::size_t)> rec = [&](std::size_t i) -> bool {
        if (i == f.variables.size()) return naiveHolds(t, s, f.children[0], b);
        const int type = t.typeId(f.variables[i].type);
        for (int o = 0; o < t.numObjects(); ++o) {
          if (!t.objectIsA(o, type)) continue;
          b[f.variables[i].name] = o;
          const bool v = rec(i + 1);
          if (v == exists) return exists;
        }
        return !exists;
      };
      auto saved = b;
      const bool v = rec(0);
      b = saved;
      return v;
    }
  }
  return false;
}

const char* kToyDomain = R"((define (domain toy)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions
                 :quantified-preconditions :equality :conditional-effects)
  (:types block - thing small - block)
  (:constants table - thing)
  (:predicates (on ?x - block ?y - thing) (clear ?x - thing) (heavy ?x - block)
               (adj ?x ?y - block) (marked ?x - block))
  (:action stack
    :parameters (?x - block ?y - thing)
    :precondition (and (not (= ?x ?y)) (clear ?x) (clear ?y)
                       (imply (heavy ?x) (not (= ?y table))))
    :effect (and (on ?x ?y) (not (clear ?y))))
  (:action sweep
    :parameters (?x - block)
    :precondition (forall (?y - block) (imply (adj ?x ?y) (clear ?y)))
    :effect (forall (?z - small) (marked ?z)))
  (:action probe
    :parameters (?x - block)
    :precondition (or (exists (?y - block) (and (adj ?x ?y) (marked ?y) (not (clear ?y))))
                      (not (exists (?y - small) (on ?y ?x))))
    :effect (clear ?x))
  (:action pair
    :parameters (?x ?y - block)
    :precondition (and (adj ?x ?y) (not (heavy ?y))
                       (exists (?z - block) (and (adj ?y ?z) (not (= ?z ?x)) (on ?z ?x))))
    :effect (marked ?x)))
)";

const char* kToyProblem = R"((define (problem toy1) (:domain toy)
  (:objects b1 b2 b3 - block s1 s2 - small)
  (:init (heavy b1) (adj b1 b2) (adj b2 b1) (adj b2 s1) (adj s1 s2) (adj s2 b3) (adj b3 b1)
         (clear b1) (clear s1) (on b2 table) (marked s2))
  (:goal (and (marked b1) (forall (?x - small) (clear ?x)))))
)";

TEST(Grounding, QuantifiedPreconditionsMatchANaiveEvaluator) {
  const Domain d = parseDomain(kToyDomain, "toy.pddl");
  const Problem p = parseProblem(kToyProblem, d, "toy1.pddl");
  const GroundTask t = groundTask(d, p);
  std::mt19937_64 rng(3);
  std::vector<State> states;
  for (int k = 0; k < 300; ++k) {
    State s(t.numAtoms());
    for (int x = 0; x < t.numAtoms(); ++x) s.assign(x, rng() % 2);
    states.push_back(s);
  }
  int applicable = 0, dropped = 0;
  for (const ActionSchema& schema : d.actions) {
    // Every type-correct binding of the parameters.
    std::vector<std::vector<int>> bindings = {{}};
    for (const TypedName& v : schema.parameters) {
      std::vector<std::vector<int>> next;
      for (const auto& b : bindings) {
        for (int o = 0; o < t.numObjects(); ++o) {
          if (!t.objectIsA(o, t.typeId(v.type))) continue;
          next.push_back(b);
          next.back().push_back(o);
        }
      }
      bindings = std::move(next);
    }
    for (const auto& args : bindings) {
      const int a = t.actionId(t.schemaId(schema.name), args);
      dropped += a < 0;
      std::map<std::string, int> b;
      for (std::size_t i = 0; i < args.size(); ++i) b[schema.parameters[i].name] = args[i];
      for (const State& s : states) {
        const bool want = naiveHolds(t, s, schema.precondition, b);
        const bool got = a >= 0 && isApplicable(t, s, a);
        ASSERT_EQ(got, want) << schema.name << " " << (a >= 0 ? t.actionName(a) : "(dropped)");
        applicable += got;
      }
    }
  }
  EXPECT_GT(applicable, 100);
  EXPECT_GT(dropped, 0);  // pair and stack bindings with false static preconditions

  // forall in an effect: sweep marks every small block.
  std::set<std::string> adds;
  for (int x : t.adds(t.actionId("sweep", {"b1"}))) adds.insert(t.atomName(x));
  EXPECT_EQ(adds, (std::set<std::string>{"(marked s1)", "(marked s2)"}));
  // The goal's forall expands to both small blocks.
  std::map<std::string, int> none;
  for (const State& s : states) ASSERT_EQ(isGoal(t, s), naiveHolds(t, s, p.goal, none));
}

TEST(Grounding, ProgrammaticProblemErrorsNameThePlace) {
  const Domain& d = constructionDomain();
  auto errorOf = [&](const Problem& p) -> InputError {
    try {
      groundTask(d, p);
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << "no error";
    return InputError("", "", "");
  };
  Problem p;
  p.addObject("crane", "crane").addObject("x", "brick");
  InputError e = errorOf(p);
  EXPECT_EQ(e.where(), "object 2");
  EXPECT_NE(std::string(e.what()).find("unknown type 'brick'"), std::string::npos);

  Problem q;
  q.addObject("crane", "crane").addObject("p0", "part").addFact("holds", {"crane"});
  e = errorOf(q);
  EXPECT_EQ(e.where(), "init fact 1");
  EXPECT_NE(std::string(e.what()).find("wrong arity"), std::string::npos) << e.what();

  Problem r;
  r.addObject("p0", "part").addFact("instock", {"p0"}).addFact("grip", {"p0"});
  e = errorOf(r);
  EXPECT_EQ(e.where(), "init fact 2");
  EXPECT_NE(std::string(e.what()).find("undeclared predicate 'grip'"), std::string::npos);

  Problem g;
  g.addObject("p0", "part").addGoal("placed", {"p9"});
  e = errorOf(g);
  EXPECT_EQ(e.where(), "goal");
  EXPECT_NE(std::string(e.what()).find("unknown object 'p9'"), std::string::npos);

  ConstructionSpec bad;
  bad.parts = {"part 1"};
  EXPECT_THROW(constructionProblem(bad), InputError);
}

TEST(Grounding, LargeDesignGroundsSupportClausesOverActualNeighbours) {
  // 376 parts on a hexagonal grid of 16 columns, row 0 on the ground (as in bench/).
  constexpr int kParts = 376, kCols = 16;
  ConstructionSpec spec;
  spec.parts = indexedPartNames(kParts);
  for (int i = 0; i < kParts; ++i) {
    const int r = i / kCols, c = i % kCols;
    if (r == 0) spec.ground.push_back(i);
    if (c > 0) spec.neighbours.emplace_back(i - 1, i);
    if (r > 0) {
      const int shift = r % 2 == 0 ? -1 : 0;
      for (int c2 : {c + shift, c + shift + 1}) {
        if (c2 >= 0 && c2 < kCols) spec.neighbours.emplace_back((r - 1) * kCols + c2, i);
      }
    }
  }
  const double mean_degree = 2.0 * static_cast<double>(spec.neighbours.size()) / kParts;
  EXPECT_GT(mean_degree, 5.3);
  EXPECT_LT(mean_degree, 6.0);

  const GroundTask t = groundTask(constructionDomain(), constructionProblem(spec));
  const ConstructionIndex ix = constructionIndex(t, spec);
  EXPECT_EQ(t.numActions(), 4 * kParts);
  EXPECT_EQ(t.numAtoms(), 5 * kParts + 2);
  std::vector<std::set<int>> nbr(kParts);
  for (auto [a, b] : spec.neighbours) {
    nbr[a].insert(ix.placed[b]);
    nbr[b].insert(ix.placed[a]);
  }
  std::size_t clause_literals = 0;
  for (int p = 0; p < kParts; ++p) {
    const int a = ix.place[p];
    ASSERT_GE(a, 0);
    const bool ground = p < kCols;
    std::set<int> lits;
    for (int c = t.clauseFirst(a); c < t.clauseEnd(a); ++c) {
      for (int lit : t.clause(c)) {
        EXPECT_FALSE(literalNegated(lit));
        lits.insert(literalAtom(lit));
      }
    }
    for (int x : t.prePos(a)) {
      if (x != ix.mobile_holds[p]) lits.insert(x);  // a single neighbour becomes a unit
    }
    EXPECT_EQ(lits, ground ? std::set<int>{} : nbr[p]) << "part " << p;
    clause_literals += lits.size();
  }
  EXPECT_LT(clause_literals, 2 * spec.neighbours.size());  // never all parts per clause
}

}  // namespace
}  // namespace baustelle::logic
