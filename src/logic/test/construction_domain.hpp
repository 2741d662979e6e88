#pragma once
// The shipped construction domain (data/), parsed once per process, for the logic tests (one
// definition, so that a unity build of logic_test sees it once).

#include <fmt/format.h>

#include "logic/construction.hpp"
#include "logic/pddl_parser.hpp"

namespace baustelle::logic::test {

inline const Domain& constructionDomain() {
  static const Domain d =
      parseDomainFile(fmt::format("{}/{}", BAUSTELLE_SOURCE_DIR, kConstructionDomainPath));
  return d;
}

}  // namespace baustelle::logic::test
