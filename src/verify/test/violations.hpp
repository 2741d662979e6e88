#pragma once
// Picking violations out of a verifier report, for assertions with readable failure output.

#include <string>
#include <vector>

#include "verify/verify.hpp"

namespace baustelle::verify::test {

/// The report's violations of one kind ("collision", "insertion", ...).
inline std::vector<Violation> ofKind(const VerifyReport& r, const std::string& kind) {
  std::vector<Violation> out;
  for (const Violation& v : r.violations)
    if (v.kind == kind) out.push_back(v);
  return out;
}

}  // namespace baustelle::verify::test
