#pragma once
// Insertion directions (DESIGN.md 1, issue 13). A part that touches its placed neighbours at
// planar interfaces can leave its target along direction d without penetrating them iff
// d . n_i >= 0 for every contact normal n_i (pointing away from neighbour i into the part; the
// ground's is +z): moving the part along d keeps it on its side of every contact plane, which is
// exact for convex parts. The insertion runs the other way, along -d into the target. The planner
// inserts along the cone's deepest direction: the unit d that maximises the smallest d . n_i
// (the sine of the smallest angle to a contact plane). When the cone has no interior (a part
// slides in between two parallel faces, or drops into a box open at the top) the deepest
// direction of its relative interior is used; when it holds only d = 0 the part is blocked: it
// cannot be inserted as a rigid motion once those neighbours are built.

#include <span>
#include <vector>

#include "design/design.hpp"
#include "geometry/pose.hpp"

namespace baustelle {

/// The deepest direction of the cone {d : d . n_i >= 0}.
struct ConeDirection {
  bool blocked = false;    ///< the cone is {0}
  Vec3 d = Vec3::UnitZ();  ///< unit; +z when there are no normals
  /// min_i d . n_i over the normals that are not tight at d (1 without normals); 0 < depth for
  /// an interior direction.
  double depth = 1;
  int tight = 0;  ///< normals with d . n_i = 0 (the cone's implicit equalities, when degenerate)
};

/// The deepest direction of the cone of the unit normals (see the file comment). Exact: the
/// optimum of max min_i d . n_i on the sphere is determined by at most three active normals
/// (their equal-angle direction), and a degenerate cone lies in a plane or on a line spanned by
/// the normals' cross products, whose candidates are enumerated alike.
ConeDirection deepestDirection(std::span<const Vec3> normals);

/// A part's insertion past the placed parts.
struct Insertion {
  ConeDirection cone;
  std::vector<int> contacts;  ///< touching parts it has interfaces with (Interface::kGround)
  std::vector<Vec3> normals;  ///< per contact: n_i
  /// When blocked: a smallest set of those contacts that blocks it on its own.
  std::vector<int> blockers;
};

/// The insertion of part into its target after the parts with placed[q] != 0 (and the ground
/// for a ground part), from design.interfaces.
Insertion insertionOf(const Design& design, int part, std::span<const char> placed);

/// "P012, P017" (the ground as "ground") for messages.
std::string namesOf(const Design& design, std::span<const int> parts);

}  // namespace baustelle
