#pragma once
// Exact signed distance between two convex shapes (GJK for separated pairs, EPA for overlapping
// ones), with witness points and the contact normal so an optimiser gets a gradient:
// d(distance)/d(p_b) = normal_W, d(distance)/d(p_a) = -normal_W (for a translation of b or a).

#include "geometry/shape.hpp"

namespace baustelle {

struct SignedDistance {
  double distance = 0;        ///< m; > 0 separated, < 0 penetration depth, 0 touching
  Vec3 p_Wa = Vec3::Zero();   ///< witness point on shape a, world frame
  Vec3 p_Wb = Vec3::Zero();   ///< witness point on shape b, world frame
  Vec3 normal_W = Vec3::UnitZ();  ///< unit, from a towards b (p_Wb - p_Wa = distance * normal)
};

/// Signed distance between shape a at X_Wa and shape b at X_Wb. Exact up to tolerance 1e-9 m
/// (relative to the shapes' size). Never aborts: exactly touching faces give distance 0.
SignedDistance signedDistance(const Shape& a, const Pose& X_Wa, const Shape& b, const Pose& X_Wb);

}  // namespace baustelle
