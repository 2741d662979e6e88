#pragma once
// Summary numbers of a design, as printed by `baustelle generate` and `baustelle inspect`, and as
// compared with the prototype numbers of DESIGN.md section 8.

#include <map>
#include <string>
#include <vector>

#include "design/design.hpp"

namespace baustelle {

/// Statistics of a design at its target poses (full-size parts, world frame W).
struct DesignStatistics {
  int parts = 0;
  Vec3 extent_W = Vec3::Zero();  ///< m: size of the bounding box of all parts (x, y: plan)
  double apex = 0;               ///< m: highest z of any part
  /// m^2: sum of the parts' face areas. A part's face area is the mean area of its two largest
  /// faces: for a shell cassette the mean of its top and bottom faces, which equals its
  /// mid-surface area up to O(thickness^2 * curvature); for a brick its bed area.
  double shell_area = 0;
  double face_area_mean = 0;  ///< m^2, over parts
  double face_area_min = 0;   ///< m^2
  double face_area_max = 0;   ///< m^2
  /// Side count -> number of parts. A part's side count is its number of faces minus 2 (top
  /// and bottom): the number of edges of a cassette's cell polygon, 4 for a box.
  std::map<int, int> sides_histogram;
  /// Mean number of neighbours per part (design.neighbours; if that is empty, the part-part
  /// interfaces).
  double mean_degree = 0;
  int ground_parts = 0;
  /// Sizes of the connected groups of ground parts (connected through neighbours that are
  /// themselves ground parts), largest first: the feet of a shell.
  std::vector<int> ground_groups;
  bool neighbour_graph_connected = false;  ///< every part reachable from every other
  double total_mass = 0;                   ///< kg
  int interfaces = 0;                      ///< part-part interfaces
  int ground_interfaces = 0;               ///< part-ground interfaces
};

/// Computes the statistics of design (finalized or not; without neighbours the graph is taken
/// from the interfaces).
DesignStatistics designStatistics(const Design& design);

/// Multi-line, human-readable report, e.g.
///   parts            376
///   plan extents     31.46 x 25.25 m, apex 7.19 m
///   ...
std::string formatDesignStatistics(const DesignStatistics& stats);

}  // namespace baustelle
