#pragma once
// Primitive collision shapes, each in its own frame (centred at the origin; capsules and
// cylinders along their z axis). Robots use all of them; parts are Convex.

#include <memory>
#include <variant>

#include "geometry/convex.hpp"

namespace baustelle {

struct Sphere {
  double radius = 0;
};
struct Box {
  Vec3 size = Vec3::Zero();  ///< full edge lengths along x, y, z
};
struct Capsule {
  double radius = 0;
  double length = 0;  ///< distance between the two sphere centres, along z
};
struct Cylinder {
  double radius = 0;
  double length = 0;  ///< along z
};
struct Convex {
  std::shared_ptr<const ConvexPolytope> polytope;  ///< shared, immutable
};

using Shape = std::variant<Sphere, Box, Capsule, Cylinder, Convex>;

/// Bounding box of the shape placed at X.
Aabb boundingBox(const Shape& shape, const Pose& X);

/// A short name of the shape kind: "sphere", "box", "capsule", "cylinder", "convex".
const char* shapeKind(const Shape& shape);

}  // namespace baustelle
