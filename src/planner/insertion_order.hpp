#pragma once
// The order rule of true-size insertion (issue 13): the grippers insert parts from above, so a
// part must not be built over an unplaced neighbour that would then have to slide in sideways
// under it (or could not be inserted at all).

#include <optional>
#include <span>

#include "design/design.hpp"

namespace baustelle::planner {

/// The first unplaced neighbour q of parts whose insertion (assembly/insertion.hpp) placing
/// parts after the placed ones (placed[i] != 0) would close, or turn from a direction whose z
/// component is at least min_up to one below it; nullopt when there is none. A neighbour that
/// is already closed or below min_up does not count: placing parts does not make it worse in
/// kind.
std::optional<int> closedNeighbour(const Design& design, std::span<const char> placed,
                                   std::span<const int> parts, double min_up);

}  // namespace baustelle::planner
