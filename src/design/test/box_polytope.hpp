#pragma once
// The axis-aligned box the design tests build parts from (finalize_test.cpp, io_test.cpp; one
// definition, so that a unity build of design_test sees it once).

#include "geometry/convex.hpp"

namespace baustelle::test {

// Axis-aligned box [lo, hi] as a polytope, faces counter-clockwise from outside.
inline ConvexPolytope boxPolytope(const Vec3& lo, const Vec3& hi) {
  ConvexPolytope box;
  for (int i = 0; i < 8; ++i) {
    box.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                              i & 4 ? hi.z() : lo.z());
  }
  box.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  return box;
}

}  // namespace baustelle::test
