#pragma once
// Writes domains and problems back as PDDL text that parseDomain and parseProblem read back to the
// same AST (round trip), e.g. to dump the grounded construction problem of a design for an external
// planner.

#include <string>

#include "logic/pddl_ast.hpp"

namespace baustelle::logic {

/// A formula in PDDL syntax on one line, e.g. "(and (holds ?m ?p) (not (lifted ?p)))".
std::string toPddl(const Formula& f);
/// An effect in PDDL syntax on one line.
std::string toPddl(const Effect& e);
/// A whole domain file.
std::string toPddl(const Domain& d);
/// A whole problem file (one fact per line).
std::string toPddl(const Problem& p);

}  // namespace baustelle::logic
