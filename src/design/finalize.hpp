#pragma once
// Derived data of a design, computed on load or after generation: the index by id, the neighbour
// graph, the interfaces, and validation. Implemented in finalize.cpp.

#include "design/design.hpp"

namespace baustelle {

/// Fills design.index_by_id, design.neighbours and design.interfaces (unless the generator
/// already gave exact interfaces: existing interfaces are kept, missing ones detected), and
/// validates the design. Throws DesignError (design/error.hpp) for duplicate ids, invalid
/// geometry, overlapping parts (> 1 mm, all pairs listed) and a design without ground parts.
void finalizeDesign(Design& design, const DesignOptions& options = {});

}  // namespace baustelle
