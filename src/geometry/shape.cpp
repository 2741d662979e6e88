#include "geometry/shape.hpp"

namespace baustelle {

namespace {
template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// Box of a segment along z of half-length h swept by radius r, placed at X.
Aabb sweptSegment(double h, double r, const Pose& X) {
  Aabb box;
  const Vec3 axis = X.linear().col(2) * h;
  box.extend(X.translation() + axis);
  box.extend(X.translation() - axis);
  box.lo.array() -= r;
  box.hi.array() += r;
  return box;
}
}  // namespace

Aabb boundingBox(const Shape& shape, const Pose& X) {
  return std::visit(Overloaded{
                        [&](const Sphere& s) { return sweptSegment(0, s.radius, X); },
                        [&](const Box& b) {
                          const Vec3 half = X.linear().cwiseAbs() * (0.5 * b.size);
                          Aabb box;
                          box.extend(X.translation() - half);
                          box.extend(X.translation() + half);
                          return box;
                        },
                        [&](const Capsule& c) { return sweptSegment(0.5 * c.length, c.radius, X); },
                        [&](const Cylinder& c) {
                          // Exact: the disc extent along axis i is r * sqrt(1 - a_i^2).
                          const Vec3 a = X.linear().col(2);
                          Aabb box;
                          const Vec3 h = 0.5 * c.length * a.cwiseAbs();
                          const Vec3 disc =
                              (Vec3::Ones() - a.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt() * c.radius;
                          box.lo = X.translation() - h - disc;
                          box.hi = X.translation() + h + disc;
                          return box;
                        },
                        [&](const Convex& c) { return boundingBox(*c.polytope, X); },
                    },
                    shape);
}

const char* shapeKind(const Shape& shape) {
  static constexpr const char* kNames[] = {"sphere", "box", "capsule", "cylinder", "convex"};
  return kNames[shape.index()];
}

}  // namespace baustelle
