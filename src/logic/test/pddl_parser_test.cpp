#include "logic/pddl_parser.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <string>

#include "core/error.hpp"
#include "logic/construction.hpp"
#include "logic/grounding.hpp"
#include "logic/pddl_writer.hpp"

namespace baustelle::logic {
namespace {

std::string domainPath() {
  return fmt::format("{}/{}", BAUSTELLE_SOURCE_DIR, kConstructionDomainPath);
}

// Line and column (1-based) of the n-th occurrence of needle, found by plain text search
// independent of the parser.
std::string locate(const std::string& text, const std::string& needle, int occurrence = 1) {
  std::size_t pos = std::string::npos;
  for (int k = 0; k < occurrence; ++k) {
    pos = text.find(needle, pos == std::string::npos ? 0 : pos + 1);
    if (pos == std::string::npos) return "<not found>";
  }
  int line = 1, col = 1;
  for (std::size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// The InputError of parsing a domain text, or a failure.
InputError domainError(const std::string& text) {
  try {
    parseDomain(text, "bad.pddl");
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", "", "");
}

TEST(PddlParser, ShippedDomainHasTheFourActionsAndTypes) {
  const Domain d = parseDomainFile(domainPath());
  EXPECT_EQ(d.name, "construction");
  ASSERT_EQ(d.actions.size(), 4u);
  EXPECT_EQ(d.actions[0].name, "pick");
  EXPECT_EQ(d.actions[1].name, "liftUp");
  EXPECT_EQ(d.actions[2].name, "handover");
  EXPECT_EQ(d.actions[3].name, "place");
  // Parameter lists exactly as in DESIGN.md section 2.
  auto params = [&](int a) {
    std::string s;
    for (const TypedName& p : d.actions[a].parameters) s += p.name + ":" + p.type + " ";
    return s;
  };
  EXPECT_EQ(params(0), "?c:crane ?p:part ");
  EXPECT_EQ(params(1), "?c:crane ?p:part ");
  EXPECT_EQ(params(2), "?m:mobile ?p:part ?c:crane ");
  EXPECT_EQ(params(3), "?m:mobile ?p:part ");
  EXPECT_TRUE(d.isSubtype("crane", "robot"));
  EXPECT_TRUE(d.isSubtype("mobile", "robot"));
  EXPECT_FALSE(d.isSubtype("part", "robot"));
  EXPECT_TRUE(d.isSubtype("part", "object"));
  EXPECT_TRUE(d.hasRequirement(":negative-preconditions"));
  // The support rule is an existential over neighbours.
  const std::string place = toPddl(d.actions[3].precondition);
  EXPECT_NE(place.find("(exists (?q - part) (and (neighbor ?p ?q) (placed ?q)))"),
            std::string::npos)
      << place;
  EXPECT_NE(place.find("(ground ?p)"), std::string::npos) << place;
}

TEST(PddlParser, DomainRoundTripIsAFixpoint) {
  const Domain d = parseDomainFile(domainPath());
  const std::string once = toPddl(d);
  const Domain again = parseDomain(once, "round-trip.pddl");
  EXPECT_EQ(toPddl(again), once);
  EXPECT_EQ(again.types.size(), d.types.size());
  EXPECT_EQ(again.predicates.size(), d.predicates.size());
}

// A small well-formed domain; the error tests below break one thing at a time.
const std::string kGood = R"((define (domain d)
  (:requirements :strips :typing :negative-preconditions)
  (:types part)
  (:predicates (p ?x - part) (q ?x ?y - part))
  (:action a
    :parameters (?x - part ?y - part)
    :precondition (and (p ?x) (not (q ?x ?y)))
    :effect (and (q ?x ?y) (not (p ?x))))
)
)";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(PddlParser, GoodDomainParses) {
  const Domain d = parseDomain(kGood);
  ASSERT_EQ(d.actions.size(), 1u);
  EXPECT_EQ(d.predicates.size(), 2u);
}

TEST(PddlParser, StrayClosingParenthesisIsReportedWhereItStands) {
  const std::string text = kGood + ")\n";
  const InputError e = domainError(text);
  EXPECT_EQ(e.file(), "bad.pddl");
  EXPECT_EQ(e.where(), "line 10, column 1");  // hand-counted: kGood has 9 lines
  EXPECT_NE(std::string(e.what()).find("unbalanced parenthesis"), std::string::npos) << e.what();
}

TEST(PddlParser, UnclosedListIsReportedAtItsOpeningParenthesis) {
  // (:predicates lacks its ')': the next section then appears nested inside it.
  const std::string text = replaced(kGood, "(q ?x ?y - part))\n", "(q ?x ?y - part)\n");
  const InputError e = domainError(text);
  EXPECT_EQ(e.where(), locate(text, "(:predicates"));
  EXPECT_EQ(e.where(), "line 4, column 3");
  EXPECT_NE(std::string(e.what()).find("not closed before (:action"), std::string::npos)
      << e.what();
}

TEST(PddlParser, UnknownActionKeyword) {
  const std::string text = replaced(kGood, ":precondition", ":precond");
  const InputError e = domainError(text);
  EXPECT_EQ(e.where(), locate(text, ":precond"));
  EXPECT_EQ(e.where(), "line 7, column 5");
  EXPECT_NE(std::string(e.what()).find("unknown action keyword ':precond'"), std::string::npos)
      << e.what();
}

TEST(PddlParser, UndeclaredPredicate) {
  const std::string text = replaced(kGood, "(and (p ?x)", "(and (pp ?x)");
  const InputError e = domainError(text);
  EXPECT_EQ(e.where(), locate(text, "pp ?x"));
  EXPECT_NE(std::string(e.what()).find("undeclared predicate 'pp'"), std::string::npos) << e.what();
}

TEST(PddlParser, WrongArity) {
  const std::string text = replaced(kGood, "(not (q ?x ?y))", "(not (q ?x))");
  const InputError e = domainError(text);
  EXPECT_EQ(e.where(), locate(text, "(q ?x)"));
  EXPECT_NE(std::string(e.what()).find("wrong arity: predicate 'q' takes 2 arguments, got 1"),
            std::string::npos)
      << e.what();
}

TEST(PddlParser, UnknownType) {
  const std::string text = replaced(kGood, "(?x - part ?y", "(?x - prat ?y");
  const InputError e = domainError(text);
  EXPECT_EQ(e.where(), locate(text, "prat"));
  EXPECT_NE(std::string(e.what()).find("unknown type 'prat'"), std::string::npos) << e.what();
}

TEST(PddlParser, OtherErrors) {
  struct Case {
    std::string from, to, needle, message;
  };
  const std::vector<Case> cases = {
      {":strips", ":fluents", ":fluents", "unsupported requirement :fluents"},
      {":strips", ":strip", ":strip", "unknown requirement ':strip'"},
      {"(:types part)", "(:typs part)", ":typs", "unknown keyword ':typs'"},
      {"(and (p ?x)", "(and (p ?z)", "?z", "unbound variable ?z"},
      {"(and (p ?x)", "(and (p ?x) (or (p ?y))", "or (p ?y)", "'or' needs requirement"},
      {"(and (q ?x ?y)", "(and (when (p ?x) (q ?x ?y))", "when", "'when'"},
      {"(and (p ?x)", "(and (p c1)", "c1", "unknown object or constant 'c1'"},
      {" :negative-preconditions", "", "not (q", "needs requirement :negative-preconditions"},
  };
  for (const Case& c : cases) {
    const std::string text = replaced(kGood, c.from, c.to);
    const InputError e = domainError(text);
    EXPECT_EQ(e.where(), locate(text, c.needle)) << c.message;
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos)
        << "expected '" << c.message << "' in: " << e.what();
  }
}

TEST(PddlParser, TypeMismatchOfAnArgument) {
  const std::string text = R"((define (domain d)
  (:requirements :strips :typing)
  (:types robot part)
  (:predicates (holds ?r - robot ?p - part))
  (:action a :parameters (?r - robot ?p - part)
    :precondition (holds ?p ?r) :effect (holds ?r ?p)))
)";
  const InputError e = domainError(text);
  EXPECT_EQ(e.where(), locate(text, "?p ?r"));
  EXPECT_NE(std::string(e.what()).find("type mismatch"), std::string::npos) << e.what();
}

TEST(PddlParser, ProblemFileParsesAndChecksAgainstTheDomain) {
  const Domain d = parseDomainFile(domainPath());
  const std::string text = R"(; three parts, p0 on the ground
(define (problem tiny)
  (:domain construction)
  (:objects crane - crane mobile - mobile p0 p1 p2 - part)
  (:init (free crane) (free mobile)
         (instock p0) (instock p1) (instock p2)
         (ground p0) (neighbor p0 p1) (neighbor p1 p0) (neighbor p1 p2) (neighbor p2 p1))
  (:goal (and (placed p0) (placed p1) (placed p2))))
)";
  const Problem p = parseProblem(text, d, "tiny.pddl");
  EXPECT_EQ(p.name, "tiny");
  EXPECT_EQ(p.objects.size(), 5u);
  EXPECT_EQ(p.objects[2].type, "part");
  EXPECT_EQ(p.init.size(), 10u);
  EXPECT_EQ(toPddl(p.goal), "(and (placed p0) (placed p1) (placed p2))");

  auto problemError = [&](const std::string& bad) -> InputError {
    try {
      parseProblem(bad, d, "bad-problem.pddl");
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << bad;
    return InputError("", "", "");
  };
  const std::string unknown_obj = replaced(text, "(neighbor p1 p2)", "(neighbor p1 p9)");
  InputError e = problemError(unknown_obj);
  EXPECT_EQ(e.where(), locate(unknown_obj, "p9"));
  EXPECT_NE(std::string(e.what()).find("unknown object or constant 'p9'"), std::string::npos);

  const std::string wrong_domain = replaced(text, "(:domain construction)", "(:domain blocks)");
  e = problemError(wrong_domain);
  EXPECT_EQ(e.where(), locate(wrong_domain, "blocks"));

  const std::string bad_type = replaced(text, "(free mobile)", "(free p0)");
  e = problemError(bad_type);
  EXPECT_NE(std::string(e.what()).find("type mismatch"), std::string::npos) << e.what();

  const std::string negative = replaced(text, "(ground p0)", "(not (ground p1))");
  e = problemError(negative);
  EXPECT_NE(std::string(e.what()).find("closed-world"), std::string::npos) << e.what();
}

TEST(PddlParser, ProblemRoundTripGroundsToTheSameTask) {
  const Domain d = parseDomainFile(domainPath());
  ConstructionSpec spec;
  spec.parts = indexedPartNames(5);
  spec.ground = {0, 4};
  spec.neighbours = {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {1, 3}};
  spec.placed = {0};
  const Problem p = constructionProblem(spec, "round-trip");
  const std::string text = toPddl(p);
  const Problem q = parseProblem(text, d, "round-trip.pddl");

  ASSERT_EQ(q.objects.size(), p.objects.size());
  for (std::size_t i = 0; i < p.objects.size(); ++i) {
    EXPECT_EQ(q.objects[i].name, p.objects[i].name);
    EXPECT_EQ(q.objects[i].type, p.objects[i].type);
  }
  ASSERT_EQ(q.init.size(), p.init.size());
  for (std::size_t i = 0; i < p.init.size(); ++i) {
    EXPECT_EQ(q.init[i].predicate, p.init[i].predicate);
    EXPECT_EQ(q.init[i].args, p.init[i].args);
  }
  EXPECT_EQ(toPddl(q.goal), toPddl(p.goal));
  EXPECT_EQ(toPddl(q), text);

  const GroundTask a = groundTask(d, p);
  const GroundTask b = groundTask(d, q);
  ASSERT_EQ(a.numAtoms(), b.numAtoms());
  ASSERT_EQ(a.numActions(), b.numActions());
  for (int x = 0; x < a.numAtoms(); ++x) EXPECT_EQ(a.atomName(x), b.atomName(x));
  for (int x = 0; x < a.numActions(); ++x) {
    EXPECT_EQ(a.actionName(x), b.actionName(x));
    EXPECT_EQ(a.preconditionText(x), b.preconditionText(x));
  }
  EXPECT_EQ(a.initial, b.initial);
}

TEST(PddlParser, MissingFileIsAnInputError) {
  EXPECT_THROW(parseDomainFile("/nonexistent/domain.pddl"), InputError);
}

// Issue 18: a precondition of 30000 nested (and ...) overflowed the formula parser's stack;
// symbols go into plan files (JSON), so they must be UTF-8; a device is not a domain file.
TEST(PddlParser, DeepNestingNonUtf8AndDevicesAreInputErrors) {
  std::string deep;
  for (int i = 0; i < 30000; ++i) deep += "(and ";
  deep += "(p ?x)" + std::string(30000, ')');
  const std::string text = replaced(kGood, "(and (p ?x)", deep + " (and (p ?x)");
  const InputError e = domainError(text);
  EXPECT_NE(std::string(e.what()).find("lists nested deeper than 128 levels"), std::string::npos)
      << e.what();
  EXPECT_EQ(domainError("(define (domain d\xff))").where(), "line 1, column 18");
  try {
    parseDomainFile("/dev/zero");
    ADD_FAILURE() << "/dev/zero read as a domain";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
}

// Grounding is exponential in the variables of an action: bounded per list (the parser) and in
// all (GroundingOptions::max_bindings), so that a domain cannot make `plan` run for years.
TEST(PddlParser, VariablesAndBindingsAreBounded) {
  std::string many;
  for (int i = 0; i < 17; ++i) many += " ?v" + std::to_string(i);
  const std::string seventeen = replaced(kGood, "(p ?x - part)", "(p ?x - part) (r" + many + ")");
  EXPECT_NE(std::string(domainError(seventeen).what()).find("more than 16 variables"),
            std::string::npos);

  const std::string six_parts = R"((define (domain d)
  (:requirements :strips :typing)
  (:types crane mobile - robot part)
  (:predicates (instock ?p - part) (free ?r - robot) (holds ?r - robot ?p - part)
               (lifted ?p - part) (placed ?p - part) (ground ?p - part) (neighbor ?p ?q - part))
  (:action place6
    :parameters (?a ?b ?c ?d ?e ?f - part)
    :precondition (placed ?a)
    :effect (placed ?f))))";
  const Domain domain = parseDomain(six_parts, "six.pddl");
  ConstructionSpec spec;
  spec.parts = indexedPartNames(376);
  spec.ground = {0};
  GroundingOptions options;
  options.max_bindings = 100000;
  try {
    groundTask(domain, constructionProblem(spec), options);
    FAIL() << "376^6 bindings grounded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "six.pddl");
    EXPECT_NE(std::string(e.what()).find("grounding takes more than 100000 bindings"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace baustelle::logic
