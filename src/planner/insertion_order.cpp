#include "planner/insertion_order.hpp"

#include <vector>

#include "assembly/insertion.hpp"

namespace baustelle::planner {

std::optional<int> closedNeighbour(const Design& design, std::span<const char> placed,
                                   std::span<const int> parts, double min_up) {
  std::vector<char> built(placed.begin(), placed.end());
  for (const int p : parts) built[p] = 1;
  for (const int p : parts) {
    for (const int q : design.neighbours[p]) {
      if (built[q]) continue;
      const ConeDirection after = insertionOf(design, q, built).cone;
      if (!after.blocked && after.d.z() >= min_up) continue;
      const ConeDirection before = insertionOf(design, q, placed).cone;
      if (before.blocked || (!after.blocked && before.d.z() < min_up)) continue;
      return q;
    }
  }
  return std::nullopt;
}

}  // namespace baustelle::planner
