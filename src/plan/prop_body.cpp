#include "plan/prop_body.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/convex.hpp"

namespace baustelle::plan {

namespace {
/// The lowest z of the part's hull over the disc of `radius` about (x, y), from below: each face
/// that faces down bounds the hull's underside from below by its plane (the underside of a
/// convex body is the upper envelope of those planes), and the plane's lowest point over the
/// disc is at its centre minus radius times its slope. The tightest of these bounds.
double undersideOverDisc(const Part& part, double x, double y, double radius) {
  const ConvexPolytope& hull = partHull(part);
  double best = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < static_cast<int>(hull.faces.size()); ++f) {
    const Vec3 n = part.X_WP.linear() * faceNormal(hull, f);
    if (n.z() > -1e-6) continue;
    const Vec3 p = part.X_WP * hull.vertices[hull.faces[f][0]];
    // n . (x, y, z) = n . p on the plane.
    const double z_centre = (n.dot(p) - n.x() * x - n.y() * y) / n.z();
    best = std::max(best, z_centre - radius * std::hypot(n.x(), n.y()) / -n.z());
  }
  return best;
}
}  // namespace

std::optional<PropBody> propBody(const Vec3& top_W, double radius, const Part* supported) {
  // A site is on a face at most 60 degrees steep (stability/props.hpp), so its underside is at
  // most radius tan 60 below the head over the shaft: the bound of a head that is not under
  // its part (the verifier's business) cannot take the shaft away.
  double head = top_W.z();
  if (supported != nullptr)
    head -= std::clamp(head - undersideOverDisc(*supported, top_W.x(), top_W.y(), radius), 0.0,
                       radius * std::sqrt(3.0));
  head -= kPropHeadClearance;
  if (!(head > 0)) return std::nullopt;
  PropBody b;
  b.shape = Cylinder{radius, head};
  b.X_WS.translation() = Vec3(top_W.x(), top_W.y(), 0.5 * head);
  return b;
}

}  // namespace baustelle::plan
