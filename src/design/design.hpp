#pragma once
// The design model: the parts of a building with their target poses, which of them stand on the
// ground, and the neighbour graph with the contact interfaces between parts. Built once on load
// and shared read-only (a DesignModel in the Pinocchio sense).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "geometry/convex.hpp"
#include "geometry/shape.hpp"

namespace baustelle {

/// One rigid part. Geometry is in the part frame P; X_WP places it at its target in the world.
/// A convex part is its geometry; a non-convex one is the closed mesh geometry (faces planar
/// convex polygons, CCW from outside) and its exact convex pieces (docs/design-format.md).
struct Part {
  std::string id;           ///< unique, user-visible
  ConvexPolytope geometry;  ///< in the part frame, full size: the exact surface
  /// Null for a convex part; otherwise its convex decomposition in the part frame (pieces->mesh
  /// is geometry again, pieces->hull its convex hull).
  std::shared_ptr<const ConvexPieces> pieces;
  Pose X_WP = Pose::Identity();  ///< target pose in the world
  double mass = 0;               ///< kg
  bool ground = false;           ///< touches the ground in the design
};

/// The convex hull of the part in its frame: geometry itself when the part is convex.
const ConvexPolytope& partHull(const Part& part);
/// Number of convex pieces the part's collision geometry has (1 when convex).
int pieceCount(const Part& part);
/// The part as a collision shape in its frame: a Convex, with its pieces when it is not convex.
Shape partShape(const Part& part);
/// The same scaled by s about the part's volume centroid (every vertex mapped, also for s = 1).
Shape scaledPartShape(const Part& part, double s);

/// The contact polygon between two neighbouring parts (or a ground part and the ground), in
/// world coordinates, counter-clockwise about normal. normal points from part a into part b (for
/// the ground: from the ground up into the part, b = kGround).
struct Interface {
  static constexpr int kGround = -1;
  int a = 0;
  int b = kGround;
  std::vector<Vec3> polygon_W;
  Vec3 normal_W = Vec3::UnitZ();
  double area = 0;
};

/// Where a generated design came from, so it can be reproduced (written into design files).
struct DesignOrigin {
  std::string generator;                 ///< empty for designs not made by a generator
  uint64_t seed = 0;                     ///< the generator's seed
  std::map<std::string, double> params;  ///< every parameter, defaults included
};

/// Bolts (or, at the ground, anchors) across the interfaces of a connection.
struct Bolts {
  int count = 0;       ///< given; 0: from spacing
  double spacing = 0;  ///< m along the interface's longest extent (when count is 0)
  double tension = 0;  ///< N each carries in tension
  double shear = 0;    ///< N each carries in shear (recorded: the LP's friction carries shear)
};

/// What the design file says holds two touching parts, or a part and the ground (b = kGround),
/// together (docs/design-format.md, "Connections"). At the interfaces between them it replaces
/// the generator's defaults and the command line's values.
struct Connection {
  int a = 0;
  int b = Interface::kGround;
  double mu = -1;              ///< Coulomb friction coefficient; < 0: not given
  std::optional<Bolts> bolts;  ///< none given: the defaults' tension capacity
};

struct Design {
  std::string name;
  std::string source;  ///< file it was loaded from, or "generator:NAME"
  DesignOrigin origin;
  std::vector<Part> parts;
  /// neighbours[i]: indices of parts within the neighbour distance of part i, sorted.
  std::vector<std::vector<int>> neighbours;
  /// Shared faces between neighbours and with the ground (see Interface).
  std::vector<Interface> interfaces;
  /// The file's connections, at most one a pair of parts (see Connection).
  std::vector<Connection> connections;

  int size() const { return static_cast<int>(parts.size()); }
  /// Index of the part with this id, or -1.
  int indexOf(const std::string& id) const;
  /// Indices of the ground parts, ascending.
  std::vector<int> groundParts() const;
  /// World-frame vertices of part i at its target (full size).
  std::vector<Vec3> worldVertices(int i) const;
  /// Bounding box of all parts at their targets.
  Aabb bounds() const;

  std::unordered_map<std::string, int> index_by_id;  ///< filled by finalizeDesign
};

/// Options for the derived data computed on load.
struct DesignOptions {
  double neighbour_distance = 0.05;  ///< m: parts closer than this are neighbours (DESIGN.md 1)
  double coplanar_tolerance = 2e-3;  ///< m: faces this close and parallel form an interface
  double min_interface_area = 1e-4;  ///< m^2: smaller overlaps are ignored
  double ground_tolerance = 1e-3;    ///< m: a part within this of z=0 is a ground part (imports)
  /// m: parts penetrating deeper than their overlap tolerance are an error; the tolerance of a
  /// pair is the larger of this and overlap_fraction times the thinner part's thickness.
  double overlap_tolerance = 1e-3;
  /// Overlap tolerance as a fraction of the thinner part's thickness (partThickness in
  /// finalize.hpp): twice LoadOptions::planarity_fraction, because a shared face twisted by d
  /// makes the convex hulls of the two blocks on it overlap by up to 2 d (docs/design-format.md).
  double overlap_fraction = 0.01;
  /// m: planarity/convexity tolerance of part geometry (absorbs rounding in exported files).
  double geometry_tolerance = 1e-5;
};

}  // namespace baustelle
