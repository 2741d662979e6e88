#pragma once
// Planar helpers: footprints of parts in plan, polygons in a face's plane.

#include <vector>

#include <Eigen/Core>

namespace baustelle {

/// Convex hull of 2-D points, counter-clockwise, without collinear points (Andrew's monotone
/// chain). Fewer than three points are returned sorted by x, then y.
std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points);

}  // namespace baustelle
