#pragma once
// Design generators: parametric buildings for experiments and tests (DESIGN.md section 8).
//
//   buga   a BUGA-like segmented timber shell: convex cassettes on a tangent-plane envelope of a
//          synclastic height field, three arched openings, three feet (default 376 parts)
//   wall   a running-bond brick wall
//   arch   a semicircular arch of voussoirs on two piers
//   dome   a hemispherical dome of voussoir rings with an oculus
//   tower  a stack of block layers, alternating direction (Jenga-like)
//
// Every generator is deterministic in (params, seed). Part ids are "P000", "P001", ... (at least
// three digits, zero-padded to the width of the largest index). Each part's frame P sits at the
// volume centroid of its geometry; for shell cassettes and voussoirs z_P is the outward normal of
// the part's outer face, for bricks and blocks P is axis-aligned with the world (z_P up). Exact
// contact interfaces (shared faces and ground contacts) are filled by the generators.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "design/design.hpp"

namespace baustelle {

/// Generator parameters by name (SI units and degrees as listed by generatorParams). Missing
/// entries take their defaults.
using GeneratorParams = std::map<std::string, double>;

/// One generator parameter, for --help and validation.
struct ParamInfo {
  std::string name;
  double default_value = 0;
  std::string meaning;
  std::string unit;  ///< "m", "deg", "kg/m^2", "kg/m^3", or "" for counts and ratios
  double min = 0;    ///< valid range, inclusive
  double max = 0;
  bool integer = false;  ///< the value must be a whole number
};

/// Names of the built-in generators, in the order shown by --help.
std::vector<std::string> generatorNames();

/// The parameters of generator name with defaults and valid ranges. Throws InputError
/// ("<generator:NAME>", "", ...) for an unknown generator.
std::vector<ParamInfo> generatorParams(const std::string& name);

/// One-line description of generator name (for --help). Throws InputError if unknown.
std::string generatorDescription(const std::string& name);

/// Generates design name with params (defaults for missing entries) and seed, then finalizes it
/// (finalizeDesign: index, neighbour graph, validation). source = "generator:NAME".
/// Throws InputError("<generator:NAME>", "--param", problem) for an unknown generator, an
/// unknown parameter, a non-integer count or a value out of range.
Design generateDesign(const std::string& name, const GeneratorParams& params = {},
                      uint64_t seed = 1);

/// As generateDesign but without finalizeDesign: parts and the generator's exact interfaces
/// only (neighbours and index_by_id empty). For tests and tools that finalize themselves.
Design generateDesignUnfinalized(const std::string& name, const GeneratorParams& params = {},
                                 uint64_t seed = 1);

}  // namespace baustelle
