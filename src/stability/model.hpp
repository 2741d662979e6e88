#pragma once
// The statics view of a design, built once and shared read-only by every stability function
// (psi.hpp, equilibrium.hpp): each part's centre of mass and weight, and each contact interface
// re-oriented so that its normal points from the supporting body into the supported one.

#include <string>
#include <vector>

#include "design/design.hpp"

namespace baustelle {

/// Standard gravity, m/s^2 (acts along -z).
inline constexpr double kGravity = 9.81;

/// Mass properties of one part at its target pose (world frame W).
struct StabilityPart {
  Vec3 com_W = Vec3::Zero();    ///< centre of mass (volume centroid of the geometry at X_WP), m
  double weight = 0;            ///< N: mass * kGravity
  double length = 1;            ///< m: largest distance from com_W to a vertex (moment scale)
  bool on_ground = false;       ///< Part::ground, or the part has an interface with the ground
  std::vector<int> interfaces;  ///< indices into StabilityModel::interfaces, ascending
  std::vector<int> neighbours;  ///< design neighbours plus interface partners, sorted, unique
};

/// One contact interface in world coordinates. body0 supports body1: the normal points from
/// body0 into body1, so a compressive contact force on body1 is along +normal_W. body0 may be
/// Interface::kGround; body1 is always a part. Part-part interfaces are oriented so that the
/// normal has a non-negative z component (body1 is the upper part), which is how equilibrium.hpp
/// attributes excess tension to the part resting on the interface.
struct ContactInterface {
  int body0 = Interface::kGround;
  int body1 = 0;
  Vec3 normal_W = Vec3::UnitZ();  ///< unit, from body0 into body1
  /// Unit tangent along the interface's steepest descent (downhill) direction; for a horizontal
  /// interface, along its first polygon edge. t2_W = normal_W x t1_W.
  Vec3 t1_W = Vec3::UnitX();
  Vec3 t2_W = Vec3::UnitY();
  Vec3 centroid_W = Vec3::Zero();  ///< area centroid of the polygon ("midpoint"), m
  std::vector<Vec3> vertices_W;    ///< polygon corners (duplicates and collinear points removed)
  double area = 0;                 ///< m^2
  int source = -1;                 ///< index into Design::interfaces
  /// From the design's connection of its two bodies (Design::connections), where it has one;
  /// negative: the equilibrium options' (mu, bolt_tension or ground_bolt_tension).
  double mu = -1;
  double tension = -1;  ///< N: its bolts' tension capacity
};

/// The bolts a connection puts across one of its interfaces: its `count` shared among the pair's
/// interfaces in proportion to area (`share`, so a fraction where there are several), or one
/// every `spacing` along the interface's longest extent (the largest distance between two of its
/// corners), at least one.
double boltsAcross(const Bolts& bolts, const ContactInterface& c, double share);

/// Immutable statics model of a design (Pinocchio-style Model: build once, share read-only).
struct StabilityModel {
  std::vector<std::string> ids;      ///< part ids, by part index
  std::vector<StabilityPart> parts;  ///< by part index
  std::vector<ContactInterface> interfaces;

  /// Mean part weight (N) and mean part length (m): the scales of the LP's forces and moments.
  double force_scale = 1;
  double length_scale = 1;

  int size() const { return static_cast<int>(parts.size()); }

  /// The other body of interface k seen from part i (Interface::kGround for the ground).
  int otherBody(int k, int i) const {
    const ContactInterface& c = interfaces[k];
    return c.body1 == i ? c.body0 : c.body1;
  }
};

/// Builds the statics model of a finalised design (design.neighbours and design.interfaces
/// filled). Throws std::invalid_argument for a broken design invariant: an interface naming a
/// part out of range or the same part twice, a polygon with fewer than 3 distinct corners, a
/// or a negative mass. A part-part interface's normal is oriented by the parts' centres when it
/// separates them, else (interlocking, non-convex parts) taken as the design gives it, from a
/// into b; for ground interfaces the normal is oriented into the part from the geometry.
StabilityModel makeStabilityModel(const Design& design);

}  // namespace baustelle
