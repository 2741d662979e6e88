#pragma once
// Reader for the PDDL subset of pddl_ast.hpp: domain files and problem files.
//
// Every error in the input throws baustelle::InputError with the file, "line L, column C" and
// the problem, e.g. "construction.pddl: line 12, column 7: undeclared predicate 'hold'". Checked:
// balanced parentheses, section and action keywords, requirements (a construct needs its
// requirement: '-' needs :typing, not needs :negative-preconditions, or/imply
// :disjunctive-preconditions, exists/forall :existential-/:universal-preconditions, = :equality),
// declared types, predicates, constants and objects, arities and argument types, bound variables.
// Bounded (so that no file makes the parser or the grounding overflow its stack): lists nest at
// most 128 deep, a parameter list, predicate or quantifier has at most 16 variables; the text
// must be UTF-8 (its names go into plan files).

#include <string>
#include <string_view>

#include "logic/pddl_ast.hpp"

namespace baustelle::logic {

/// Parses a domain from text. file is used in error messages only.
Domain parseDomain(std::string_view text, std::string file = "<string>");
/// Reads and parses a domain file (e.g. data/domains/construction.pddl).
Domain parseDomainFile(const std::string& path);

/// Parses a problem for domain from text; object types and predicates are checked against it.
Problem parseProblem(std::string_view text, const Domain& domain, std::string file = "<string>");
/// Reads and parses a problem file.
Problem parseProblemFile(const std::string& path, const Domain& domain);

}  // namespace baustelle::logic
