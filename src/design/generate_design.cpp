// generateDesign: a generator's output, finalized (kept apart from generate_common.cpp so that
// code using only the raw generators does not need finalize.cpp).

#include "design/finalize.hpp"
#include "design/generate.hpp"

namespace baustelle {

Design generateDesign(const std::string& name, const GeneratorParams& params, uint64_t seed) {
  Design design = generateDesignUnfinalized(name, params, seed);
  finalizeDesign(design);
  return design;
}

}  // namespace baustelle
