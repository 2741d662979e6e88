#pragma once
// Convex polytopes: the geometry of every part. Vertices are in the polytope's own frame; each
// face lists vertex indices counter-clockwise seen from outside (right-hand normal points out).

#include <span>
#include <string>
#include <vector>

#include "geometry/pose.hpp"

namespace baustelle {

struct ConvexPolytope {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
};

/// Axis-aligned bounding box.
struct Aabb {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void extend(const Aabb& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  bool empty() const { return (lo.array() > hi.array()).any(); }
  Vec3 size() const { return hi - lo; }
  Vec3 center() const { return 0.5 * (lo + hi); }
  bool overlaps(const Aabb& b, double margin = 0.0) const {
    return ((lo.array() - margin) <= b.hi.array()).all() &&
           ((b.lo.array() - margin) <= hi.array()).all();
  }
};

/// The convex hull of points (Qhull), with coplanar facets merged into polygons ordered
/// counter-clockwise from outside. Throws std::invalid_argument for fewer than 4 points or a
/// degenerate (flat or collinear) point set.
ConvexPolytope convexHull(std::span<const Vec3> points);

/// Unit outward normal of face f (Newell's method, robust for slightly non-planar polygons).
Vec3 faceNormal(const ConvexPolytope& poly, int f);
/// Area of face f.
double faceArea(const ConvexPolytope& poly, int f);
/// Area-weighted centroid of face f.
Vec3 faceCentroid(const ConvexPolytope& poly, int f);
/// Total surface area.
double surfaceArea(const ConvexPolytope& poly);
/// Enclosed volume (positive for outward-oriented faces).
double volume(const ConvexPolytope& poly);
/// Centroid of the solid.
Vec3 volumeCentroid(const ConvexPolytope& poly);
/// Bounding box of the vertices after applying X.
Aabb boundingBox(const ConvexPolytope& poly, const Pose& X = Pose::Identity());

/// Why a polytope is not a valid convex solid; empty when it is.
struct ConvexityReport {
  bool convex = true;       ///< every vertex behind (or on) every face plane
  bool planar = true;       ///< every face's vertices on its plane
  bool oriented = true;     ///< faces counter-clockwise from outside
  bool degenerate = false;  ///< zero volume, a face with fewer than 3 vertices, bad index
  std::string problem;      ///< first problem found, human-readable; empty when valid
  bool valid() const { return problem.empty(); }
};
/// Checks convexity, planarity and orientation with the absolute tolerance tol (metres).
ConvexityReport checkConvexity(const ConvexPolytope& poly, double tol = 1e-6);

/// The polytope with every vertex mapped to center + s * (v - center).
ConvexPolytope scaledAbout(const ConvexPolytope& poly, double s, const Vec3& center);
/// The polytope with every vertex mapped by X (faces unchanged).
ConvexPolytope transformed(const ConvexPolytope& poly, const Pose& X);

}  // namespace baustelle
