#include "geometry/distance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpaPenetrationDepthSolver.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/NarrowPhaseCollision/btPointCollector.h>
#include <BulletCollision/NarrowPhaseCollision/btVoronoiSimplexSolver.h>

#include "geometry/gjk.hpp"

namespace baustelle {
namespace {

constexpr double kPi = std::numbers::pi;

Pose translation(double x, double y, double z) {
  Pose X = Pose::Identity();
  X.translation() = Vec3(x, y, z);
  return X;
}
Pose rotationAbout(const Vec3& axis, double angle, const Vec3& p = Vec3::Zero()) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  X.translation() = p;
  return X;
}
Pose randomPose(std::mt19937_64& rng, double spread) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(-spread, spread);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  return makePose(Vec3(u(rng), u(rng), u(rng)), q);
}
Shape convexOf(ConvexPolytope poly) {
  return Convex{std::make_shared<const ConvexPolytope>(std::move(poly))};
}
Shape boxPolytope(const Vec3& size) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) {
    pts.emplace_back((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                     (i & 4 ? 0.5 : -0.5) * size.z());
  }
  return convexOf(convexHull(pts));
}
ConvexPolytope randomPolytope(std::mt19937_64& rng, int n_points, double radius) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> stretch(0.3, 1.0);
  const Vec3 axes(stretch(rng), stretch(rng), stretch(rng));
  std::vector<Vec3> pts;
  for (int i = 0; i < n_points; ++i) {
    Vec3 p(n(rng), n(rng), n(rng));
    pts.push_back(radius * p.normalized().cwiseProduct(axes) * std::cbrt(stretch(rng)));
  }
  return convexHull(pts);
}

/// Signed distance of a point (shape frame) to the shape's boundary; used to check witnesses.
double surfaceDistance(const Shape& shape, const Vec3& p) {
  if (const auto* s = std::get_if<Sphere>(&shape)) return p.norm() - s->radius;
  if (const auto* b = std::get_if<Box>(&shape)) {
    const Vec3 q = p.cwiseAbs() - 0.5 * b->size;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  if (const auto* c = std::get_if<Capsule>(&shape)) {
    const double z = std::clamp(p.z(), -0.5 * c->length, 0.5 * c->length);
    return (p - Vec3(0, 0, z)).norm() - c->radius;
  }
  if (const auto* c = std::get_if<Cylinder>(&shape)) {
    const double dr = std::hypot(p.x(), p.y()) - c->radius;
    const double dz = std::abs(p.z()) - 0.5 * c->length;
    return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
  }
  // Convex: on or inside the surface the largest face-plane distance is the signed distance.
  const ConvexPolytope& poly = *std::get<Convex>(shape).polytope;
  double worst = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < static_cast<int>(poly.faces.size()); ++f) {
    worst = std::max(worst, faceNormal(poly, f).dot(p - poly.vertices[poly.faces[f][0]]));
  }
  return worst;
}

void expectConsistent(const SignedDistance& sd, const Shape& a, const Pose& X_Wa, const Shape& b,
                      const Pose& X_Wb, double tol = 1e-9) {
  EXPECT_NEAR(sd.normal_W.norm(), 1.0, 1e-12);
  EXPECT_LT((sd.p_Wb - sd.p_Wa - sd.distance * sd.normal_W).norm(), tol);
  EXPECT_NEAR(surfaceDistance(a, X_Wa.inverse() * sd.p_Wa), 0.0, tol) << shapeKind(a);
  EXPECT_NEAR(surfaceDistance(b, X_Wb.inverse() * sd.p_Wb), 0.0, tol) << shapeKind(b);
}

TEST(SignedDistance, SphereSphereSeparatedAndOverlapping) {
  const Shape a = Sphere{1.0}, b = Sphere{0.5};
  const Pose X_Wa = translation(1, 2, 3);
  const Vec3 u = Vec3(1, -2, 0.5).normalized();
  for (double gap : {1.5, 0.0, -0.4}) {
    Pose X_Wb = X_Wa;
    X_Wb.translation() += (1.5 + gap) * u;
    const SignedDistance sd = signedDistance(a, X_Wa, b, X_Wb);
    EXPECT_NEAR(sd.distance, gap, 1e-12);
    EXPECT_LT((sd.normal_W - u).norm(), 1e-12);
    EXPECT_LT((sd.p_Wa - (X_Wa.translation() + u)).norm(), 1e-12);
    expectConsistent(sd, a, X_Wa, b, X_Wb);
  }
}

TEST(SignedDistance, SphereBoxFaceEdgeVertexAndInside) {
  const Shape box = Box{Vec3(2, 4, 6)};
  const Shape ball = Sphere{0.5};
  const Pose X_Wbox = rotationAbout(Vec3(1, 2, 3), 0.7, Vec3(-1, 0.5, 2));
  struct Case {
    Vec3 p_box;  // sphere centre in the box frame
    double expected;
  };
  const Case cases[] = {
      {{0, 0, 3 + 1.2}, 0.7},                     // above a face
      {{1 + 0.3, 2 + 0.4, 0}, 0.5 - 0.5},         // beside an edge, touching
      {{2, 3, 4}, std::sqrt(1 + 1 + 1.0) - 0.5},  // off a vertex
      {{0.2, 0.1, 2.9}, -(0.1 + 0.5)},            // centre inside, nearest face z
      {{0.9, -1.0, 0.3}, -(0.1 + 0.5)},           // centre inside, nearest face x
  };
  for (const Case& c : cases) {
    const Pose X_Wball = X_Wbox * translation(c.p_box.x(), c.p_box.y(), c.p_box.z());
    const SignedDistance sd = signedDistance(box, X_Wbox, ball, X_Wball);
    EXPECT_NEAR(sd.distance, c.expected, 1e-9) << c.p_box.transpose();
    expectConsistent(sd, box, X_Wbox, ball, X_Wball);
    // Swapped arguments: same distance, opposite normal.
    const SignedDistance rev = signedDistance(ball, X_Wball, box, X_Wbox);
    EXPECT_NEAR(rev.distance, c.expected, 1e-9);
    EXPECT_LT((rev.normal_W + sd.normal_W).norm(), 1e-6);
  }
}

TEST(SignedDistance, BoxBoxAtKnownOffsetsAndRotations) {
  const Shape unit = Box{Vec3(1, 1, 1)};
  // B turned 45 degrees about z: its corner points at A along x.
  EXPECT_NEAR(signedDistance(unit, Pose::Identity(), unit,
                             rotationAbout(Vec3::UnitZ(), kPi / 4, Vec3(1.5, 0, 0)))
                  .distance,
              1.5 - 0.5 - std::sqrt(0.5), 1e-12);
  // B standing on a corner (body diagonal along z) above A's top face.
  const Pose corner =
      rotationAbout(Vec3(1, -1, 0), std::acos(1 / std::sqrt(3.0)), Vec3(0.1, 0.2, 2));
  const SignedDistance sd = signedDistance(unit, Pose::Identity(), unit, corner);
  EXPECT_NEAR(sd.distance, 2 - 0.5 - std::sqrt(3.0) / 2, 1e-12);
  EXPECT_LT((sd.normal_W - Vec3::UnitZ()).norm(), 1e-9);
  expectConsistent(sd, unit, Pose::Identity(), unit, corner);
  // Edge-edge: both turned 45 degrees, about x and about y.
  const Pose X_a = rotationAbout(Vec3::UnitX(), kPi / 4);
  const Pose X_b = rotationAbout(Vec3::UnitY(), kPi / 4, Vec3(0, 0, 2));
  EXPECT_NEAR(signedDistance(unit, X_a, unit, X_b).distance, 2 - std::sqrt(2.0), 1e-12);
  // The same pair rigidly moved anywhere in the world keeps its distance.
  std::mt19937_64 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Pose X = randomPose(rng, 100);
    const SignedDistance moved = signedDistance(unit, X * X_a, unit, X * X_b);
    EXPECT_NEAR(moved.distance, 2 - std::sqrt(2.0), 1e-11);
    expectConsistent(moved, unit, X * X_a, unit, X * X_b);
  }
}

TEST(SignedDistance, OverlappingBoxesPenetrationDepth) {
  const Shape a = Box{Vec3(1, 1, 1)};
  const Shape b = Box{Vec3(1, 1, 1)};
  for (double angle : {0.0, 0.1, 0.3}) {
    const Pose X_Wb = rotationAbout(Vec3::UnitX(), angle, Vec3(0.8, 0.1, 0.05));
    const SignedDistance sd = signedDistance(a, Pose::Identity(), b, X_Wb);
    EXPECT_NEAR(sd.distance, -0.2, 1e-10) << angle;
    EXPECT_LT((sd.normal_W - Vec3::UnitX()).norm(), 1e-9);
    expectConsistent(sd, a, Pose::Identity(), b, X_Wb);
  }
  // A small box deep inside a big one leaves through the nearest face.
  const Shape big = Box{Vec3(4, 4, 4)}, small = Box{Vec3(0.2, 0.2, 0.2)};
  const SignedDistance deep =
      signedDistance(big, Pose::Identity(), small, translation(0.3, -1.2, 0.5));
  EXPECT_NEAR(deep.distance, -(2 - 1.2 + 0.1), 1e-10);
  EXPECT_LT((deep.normal_W + Vec3::UnitY()).norm(), 1e-9);
  // Coincident cubes: depth is the full width.
  EXPECT_NEAR(signedDistance(a, Pose::Identity(), b, Pose::Identity()).distance, -1.0, 1e-10);
}

TEST(SignedDistance, CapsulesCrossedParallelAndThroughEachOther) {
  const Shape a = Capsule{0.2, 2.0}, b = Capsule{0.3, 1.0};
  // Crossed at right angles, cores 1 m apart.
  const Pose X_b = rotationAbout(Vec3::UnitX(), kPi / 2, Vec3(1, 0.3, 0.2));
  SignedDistance sd = signedDistance(a, Pose::Identity(), b, X_b);
  EXPECT_NEAR(sd.distance, 1 - 0.5, 1e-12);
  EXPECT_LT((sd.normal_W - Vec3::UnitX()).norm(), 1e-12);
  expectConsistent(sd, a, Pose::Identity(), b, X_b);
  // Parallel, side by side.
  sd = signedDistance(a, Pose::Identity(), b, translation(0, 0.7, 0.4));
  EXPECT_NEAR(sd.distance, 0.7 - 0.5, 1e-12);
  // End to end along the axis.
  sd = signedDistance(a, Pose::Identity(), b, translation(0, 0, 1 + 0.5 + 0.6));
  EXPECT_NEAR(sd.distance, 0.6 - 0.5, 1e-12);
  // Cores crossing: depth is the sum of radii, normal perpendicular to both axes.
  const Pose X_cross = rotationAbout(Vec3::UnitY(), kPi / 2, Vec3(0, 0, 0.3));
  sd = signedDistance(a, Pose::Identity(), b, X_cross);
  EXPECT_NEAR(sd.distance, -0.5, 1e-12);
  EXPECT_NEAR(std::abs(sd.normal_W.y()), 1.0, 1e-12);
  expectConsistent(sd, a, Pose::Identity(), b, X_cross);
  // Capsule through a box: core segment inside, EPA on the core.
  const Shape box = Box{Vec3(1, 1, 1)};
  sd = signedDistance(box, Pose::Identity(), a, translation(0.4, 0, 0));
  EXPECT_NEAR(sd.distance, -(0.1 + 0.2), 1e-10);
  EXPECT_LT((sd.normal_W - Vec3::UnitX()).norm(), 1e-9);
}

TEST(SignedDistance, CylinderAgainstBoxAndSphere) {
  const Shape cyl = Cylinder{0.5, 2.0};
  const Shape box = Box{Vec3(1, 1, 1)};
  // Standing above a box: flat cap over face.
  SignedDistance sd =
      signedDistance(box, Pose::Identity(), cyl, translation(0.2, 0.1, 0.5 + 1 + 0.3));
  EXPECT_NEAR(sd.distance, 0.3, 1e-9);
  // Lying on its side, rim towards the box.
  const Pose lying = rotationAbout(Vec3::UnitX(), kPi / 2, Vec3(0, 0, 0.5 + 0.5 + 0.25));
  sd = signedDistance(box, Pose::Identity(), cyl, lying);
  EXPECT_NEAR(sd.distance, 0.25, 1e-8);
  expectConsistent(sd, box, Pose::Identity(), cyl, lying, 1e-8);
  // Sphere off the rim at 45 degrees in the r-z plane.
  const Vec3 rim(0.5, 0, 1.0);
  const Vec3 c = rim + 0.8 * Vec3(1, 0, 1).normalized();
  sd = signedDistance(cyl, Pose::Identity(), Sphere{0.3}, translation(c.x(), c.y(), c.z()));
  EXPECT_NEAR(sd.distance, 0.5, 1e-8);
  // Penetrating a box's face sideways by 0.1.
  const Pose into = rotationAbout(Vec3::UnitX(), kPi / 2, Vec3(0, 0, 0.5 + 0.5 - 0.1));
  sd = signedDistance(box, Pose::Identity(), cyl, into);
  EXPECT_NEAR(sd.distance, -0.1, 1e-6);
  EXPECT_LT((sd.normal_W - Vec3::UnitZ()).norm(), 1e-4);
}

TEST(SignedDistance, ConvexPolytopeMatchesBoxPrimitive) {
  const Vec3 size(0.7, 1.3, 0.4);
  const Shape prim = Box{size}, poly = boxPolytope(size);
  std::mt19937_64 rng(5);
  const Shape other = convexOf(randomPolytope(rng, 12, 0.6));
  for (int i = 0; i < 200; ++i) {
    const Pose X_a = randomPose(rng, 1.0), X_b = randomPose(rng, 1.0);
    const double d_prim = signedDistance(prim, X_a, other, X_b).distance;
    const double d_poly = signedDistance(poly, X_a, other, X_b).distance;
    EXPECT_NEAR(d_prim, d_poly, 1e-10);
  }
}

// Exactly shared faces are the normal case in our designs: two parts cut from one solid.
TEST(SignedDistance, ExactlyTouchingFacesGiveZero) {
  const Shape unit = Box{Vec3(1, 1, 1)};
  std::mt19937_64 rng(17);
  for (int i = 0; i < 200; ++i) {
    const Pose X = randomPose(rng, 10);
    // Stacked, offsets that put edges on edges (0.5, 1.0) and in the middle.
    const double dx = 0.25 * (i % 5), dy = 0.25 * ((i / 5) % 5);
    const Pose X_b = X * translation(dx, dy, 1.0);
    const SignedDistance sd = signedDistance(unit, X, unit, X_b);
    EXPECT_NEAR(sd.distance, 0.0, 1e-12) << i;
    if (dx < 1 && dy < 1) {
      EXPECT_LT((sd.normal_W - X.linear().col(2)).norm(), 1e-9) << i;
    }
    const SignedDistance side =
        signedDistance(unit, X, boxPolytope(Vec3(1, 1, 1)), X * translation(1.0, dy, dx));
    EXPECT_NEAR(side.distance, 0.0, 1e-12) << i;
  }
}

/// Exact brute-force reference: SAT over all candidate axes for overlapping pairs, all
/// vertex-face and edge-edge feature pairs for separated ones.
double bruteForceDistance(const ConvexPolytope& pa, const Pose& X_a, const ConvexPolytope& pb,
                          const Pose& X_b) {
  const ConvexPolytope A = transformed(pa, X_a), B = transformed(pb, X_b);
  auto support = [](const ConvexPolytope& P, const Vec3& d) {
    double best = -std::numeric_limits<double>::infinity();
    for (const Vec3& v : P.vertices) best = std::max(best, v.dot(d));
    return best;
  };
  auto edges = [](const ConvexPolytope& P) {
    std::vector<std::pair<int, int>> out;
    for (const auto& f : P.faces) {
      for (size_t k = 0; k < f.size(); ++k) {
        const int i = f[k], j = f[(k + 1) % f.size()];
        if (i < j) out.emplace_back(i, j);
      }
    }
    return out;
  };
  const auto ea = edges(A), eb = edges(B);
  std::vector<Vec3> axes;
  for (int f = 0; f < static_cast<int>(A.faces.size()); ++f) axes.push_back(-faceNormal(A, f));
  for (int f = 0; f < static_cast<int>(B.faces.size()); ++f) axes.push_back(faceNormal(B, f));
  for (const auto& [i, j] : ea) {
    for (const auto& [k, l] : eb) {
      const Vec3 c = (A.vertices[j] - A.vertices[i]).cross(B.vertices[l] - B.vertices[k]);
      if (c.norm() > 1e-9) {
        axes.push_back(c.normalized());
        axes.push_back(-c.normalized());
      }
    }
  }
  // h_{B-A}(n) = h_B(n) + h_A(-n); the penetration depth is its minimum over facet normals.
  double depth = std::numeric_limits<double>::infinity();
  for (const Vec3& n : axes) depth = std::min(depth, support(B, n) + support(A, -n));
  if (depth >= 0) return -depth;
  auto pointTriangle = [](const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    // Closest point on triangle by minimising over the face and its edges.
    const Vec3 n = (b - a).cross(c - a).normalized();
    const Vec3 q = p - n * n.dot(p - a);
    const bool inside = n.dot((b - a).cross(q - a)) >= 0 && n.dot((c - b).cross(q - b)) >= 0 &&
                        n.dot((a - c).cross(q - c)) >= 0;
    if (inside) return std::abs(n.dot(p - a));
    auto seg = [&](const Vec3& s, const Vec3& t) {
      const double x = std::clamp((p - s).dot(t - s) / (t - s).squaredNorm(), 0.0, 1.0);
      return (s + x * (t - s) - p).norm();
    };
    return std::min({seg(a, b), seg(b, c), seg(c, a)});
  };
  auto pointSegment = [](const Vec3& p, const Vec3& s, const Vec3& t) {
    const double x = std::clamp((p - s).dot(t - s) / (t - s).squaredNorm(), 0.0, 1.0);
    return (s + x * (t - s) - p).norm();
  };
  auto segSeg = [&](const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
    // Either both closest points are interior (the lines' common perpendicular) or one is an
    // endpoint.
    double best = std::min({pointSegment(p1, p2, q2), pointSegment(q1, p2, q2),
                            pointSegment(p2, p1, q1), pointSegment(q2, p1, q1)});
    const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
    const double a = d1.dot(d1), b = d1.dot(d2), e = d2.dot(d2), c = d1.dot(r), f = d2.dot(r);
    const double den = a * e - b * b;
    if (den > 1e-12 * a * e) {
      const double s = (b * f - c * e) / den, t = (a * f - b * c) / den;
      if (s > 0 && s < 1 && t > 0 && t < 1)
        best = std::min(best, (p1 + s * d1 - p2 - t * d2).norm());
    }
    return best;
  };
  double best = std::numeric_limits<double>::infinity();
  auto vertexFaces = [&](const ConvexPolytope& P, const ConvexPolytope& Q) {
    for (const Vec3& p : P.vertices) {
      for (const auto& f : Q.faces) {
        for (size_t k = 1; k + 1 < f.size(); ++k) {
          best = std::min(
              best, pointTriangle(p, Q.vertices[f[0]], Q.vertices[f[k]], Q.vertices[f[k + 1]]));
        }
      }
    }
  };
  vertexFaces(A, B);
  vertexFaces(B, A);
  for (const auto& [i, j] : ea) {
    for (const auto& [k, l] : eb) {
      best = std::min(best, segSeg(A.vertices[i], A.vertices[j], B.vertices[k], B.vertices[l]));
    }
  }
  return best;
}

/// Splits poly by the plane n.x = c into the part below and the part above; both share the cut
/// face with identical vertex coordinates.
bool splitByPlane(const ConvexPolytope& poly, const Vec3& n, double c, ConvexPolytope& below,
                  ConvexPolytope& above) {
  std::vector<Vec3> lo, hi;
  for (const Vec3& v : poly.vertices) (n.dot(v) < c ? lo : hi).push_back(v);
  for (const auto& face : poly.faces) {
    for (size_t k = 0; k < face.size(); ++k) {
      const Vec3& p = poly.vertices[face[k]];
      const Vec3& q = poly.vertices[face[(k + 1) % face.size()]];
      const double sp = n.dot(p) - c, sq = n.dot(q) - c;
      if ((sp < 0) != (sq < 0) && face[k] < face[(k + 1) % face.size()]) {
        const Vec3 x = p + (sp / (sp - sq)) * (q - p);
        lo.push_back(x);
        hi.push_back(x);
      }
    }
  }
  try {
    below = convexHull(lo);
    above = convexHull(hi);
  } catch (const std::invalid_argument&) {
    return false;
  }
  return true;
}

TEST(SignedDistance, PolytopesCutFromOneSolidTouch) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> g(0, 1);
  int tested = 0;
  for (int i = 0; i < 250; ++i) {
    const ConvexPolytope solid = randomPolytope(rng, 20, 1.0);
    const Vec3 n = Vec3(g(rng), g(rng), g(rng)).normalized();
    ConvexPolytope lo, hi;
    if (!splitByPlane(solid, n, 0.2 * g(rng), lo, hi)) continue;
    ++tested;
    const Shape a = convexOf(lo), b = convexOf(hi);
    const Pose X = randomPose(rng, 5);
    const SignedDistance sd = signedDistance(a, X, b, X);
    EXPECT_NEAR(sd.distance, 0.0, 1e-11) << i;
    EXPECT_LT((sd.normal_W - X.linear() * n).norm(), 1e-6) << i;
    // Slid a little along the cut: touching while the cut faces still overlap.
    const Vec3 t = 0.05 * n.unitOrthogonal();
    const Pose X_slid = X * translation(t.x(), t.y(), t.z());
    const SignedDistance slid = signedDistance(a, X, b, X_slid);
    EXPECT_NEAR(slid.distance, bruteForceDistance(lo, X, hi, X_slid), 1e-11) << i;
  }
  EXPECT_GT(tested, 150);
}

TEST(SignedDistance, GradientIsNormalAndWitnessesOnSurfaces) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(0.2, 0.8);
  auto randomShape = [&](int kind) -> Shape {
    switch (kind) {
      case 0:
        return Sphere{u(rng)};
      case 1:
        return Box{Vec3(u(rng), u(rng), u(rng)) * 2};
      case 2:
        return Capsule{0.5 * u(rng), 2 * u(rng)};
      case 3:
        return Cylinder{u(rng), 2 * u(rng)};
      default:
        return convexOf(randomPolytope(rng, 16, 1.0));
    }
  };
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const Shape a = randomShape(i % 5), b = randomShape((i / 5) % 5);
    const Pose X_a = randomPose(rng, 1.0);
    const Pose X_b = randomPose(rng, 1.0);
    const SignedDistance sd = signedDistance(a, X_a, b, X_b);
    // Curved surfaces converge to a tolerance; flat and rounded ones are exact.
    const bool curved = a.index() == 3 || b.index() == 3;
    expectConsistent(sd, a, X_a, b, X_b, curved ? 1e-6 : 1e-9);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Pose plus = X_b, minus = X_b;
      plus.translation()[k] += h;
      minus.translation()[k] -= h;
      const double fd =
          (signedDistance(a, X_a, b, plus).distance - signedDistance(a, X_a, b, minus).distance) /
          (2 * h);
      // Non-smooth points (several closest features) are measure zero; allow a few percent of
      // misses only for the curved shapes' tolerance.
      EXPECT_NEAR(fd, sd.normal_W[k], curved ? 1e-3 : 1e-5)
          << i << " " << shapeKind(a) << "-" << shapeKind(b) << " d=" << sd.distance;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 500);
}

// --- Cross-checks on random polytope pairs -----------------------------------------------

// Pairs moved to within 1e-12..1e-6 of contact along their own normal, on both sides: the sign
// must survive GJK's noisy direction near contact (these caught three bugs).
TEST(SignedDistance, NearContactPairsKeepTheirSign) {
  std::mt19937_64 rng(37);
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u01(0, 1);
  const double offsets[] = {0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3};
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    ConvexPolytope pa = randomPolytope(rng, 4 + (i * 7) % 14, 1.0);
    const ConvexPolytope pb = randomPolytope(rng, 4 + (i * 13) % 14, i % 11 == 0 ? 0.02 : 1.0);
    if (i % 3 == 0) {
      for (Vec3& v : pa.vertices) v.z() *= 0.2;  // flat, cassette-like
    }
    const Shape a = convexOf(pa), b = convexOf(pb);
    const Pose X_a = randomPose(rng, 10);
    Pose X_b = randomPose(rng, 0);
    X_b.translation() = X_a.translation() + u01(rng) * Vec3(g(rng), g(rng), g(rng)).normalized();
    const SignedDistance start = signedDistance(a, X_a, b, X_b);
    for (double eps : offsets) {
      Pose X = X_b;
      X.translation() += (eps - start.distance) * start.normal_W;
      const SignedDistance sd = signedDistance(a, X_a, b, X);
      const double ref = bruteForceDistance(pa, Pose::Identity(), pb, X_a.inverse() * X);
      EXPECT_NEAR(sd.distance, ref, 1e-9) << i << " eps=" << eps;
      EXPECT_LT((sd.p_Wb - sd.p_Wa - sd.distance * sd.normal_W).norm(), 1e-9);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 200 * 8);
}

struct BulletAnswer {
  double distance;
  Vec3 normal_W;  // from a towards b
};
BulletAnswer bulletDistance(const ConvexPolytope& pa, const Pose& X_a, const ConvexPolytope& pb,
                            const Pose& X_b) {
  auto hull = [](const ConvexPolytope& p) {
    btConvexHullShape shape;
    for (const Vec3& v : p.vertices) shape.addPoint(btVector3(v.x(), v.y(), v.z()), false);
    shape.recalcLocalAabb();
    shape.setMargin(0);
    return shape;
  };
  auto transform = [](const Pose& X) {
    const Mat3& R = X.linear();
    btTransform t;
    t.setBasis(btMatrix3x3(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                           R(2, 2)));
    t.setOrigin(btVector3(X.translation().x(), X.translation().y(), X.translation().z()));
    return t;
  };
  btConvexHullShape a = hull(pa), b = hull(pb);
  btVoronoiSimplexSolver simplex;
  btGjkEpaPenetrationDepthSolver epa;
  btGjkPairDetector detector(&a, &b, &simplex, &epa);
  btDiscreteCollisionDetectorInterface::ClosestPointInput input;
  input.m_transformA = transform(X_a);
  input.m_transformB = transform(X_b);
  btPointCollector out;
  detector.getClosestPoints(input, out, nullptr);
  const btVector3& n = out.m_normalOnBInWorld;
  return {out.m_distance, -Vec3(n.x(), n.y(), n.z())};
}

struct Agreement {
  int count = 0, within_1e9 = 0, within_1e6 = 0;
  double max_error = 0;
  std::vector<double> errors;
  void add(double e) {
    ++count;
    within_1e9 += e <= 1e-9;
    within_1e6 += e <= 1e-6;
    max_error = std::max(max_error, e);
    errors.push_back(e);
  }
  double median() {
    std::sort(errors.begin(), errors.end());
    return errors.empty() ? 0 : errors[errors.size() / 2];
  }
  void print(const char* what) {
    std::cout << what << ": " << count << " pairs, " << within_1e9 << " within 1e-9 m, "
              << within_1e6 << " within 1e-6 m, median error " << median() << " m, max error "
              << max_error << " m\n";
  }
};

TEST(SignedDistance, AgreesWithBruteForceAndBulletOnRandomPolytopes) {
  std::mt19937_64 rng(31);
  std::uniform_int_distribution<int> n_points(4, 16);
  std::uniform_real_distribution<double> offset(0.0, 2.4);
  std::normal_distribution<double> g(0, 1);
  Agreement brute_sep, brute_pen, bullet_all, bullet_normal;
  const int kPairs = 2000;
  for (int i = 0; i < kPairs; ++i) {
    const ConvexPolytope pa = randomPolytope(rng, n_points(rng), 1.0);
    const ConvexPolytope pb = randomPolytope(rng, n_points(rng), 1.0);
    const Pose X_a = randomPose(rng, 3.0);
    Pose X_b = randomPose(rng, 0.0);
    X_b.translation() = X_a.translation() + offset(rng) * Vec3(g(rng), g(rng), g(rng)).normalized();
    const Shape a = convexOf(pa), b = convexOf(pb);
    const SignedDistance sd = signedDistance(a, X_a, b, X_b);
    expectConsistent(sd, a, X_a, b, X_b);
    const double ref = bruteForceDistance(pa, X_a, pb, X_b);
    (ref > 0 ? brute_sep : brute_pen).add(std::abs(sd.distance - ref));
    EXPECT_NEAR(sd.distance, ref, 1e-9) << i;
    const BulletAnswer bt = bulletDistance(pa, X_a, pb, X_b);
    bullet_all.add(std::abs(sd.distance - bt.distance));
    if (std::abs(sd.distance) > 1e-6) bullet_normal.add((bt.normal_W - sd.normal_W).norm());
  }
  brute_sep.print("vs brute force, separated");
  brute_pen.print("vs brute force, penetrating");
  bullet_all.print("vs Bullet btGjkPairDetector, distance");
  bullet_normal.print("vs Bullet, normal (|dn|)");
  EXPECT_GT(brute_sep.count, 300);
  EXPECT_GT(brute_pen.count, 300);
  // Bullet has rare failures of its own; we must agree with it almost always.
  EXPECT_GE(bullet_all.within_1e6, kPairs * 995 / 1000);
}

TEST(SignedDistance, CoreApiAndEarlyOutAgreeWithFullAnswer) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(0.2, 0.8), bound(-0.5, 1.5);
  const Shape shapes[] = {Sphere{0.3}, Box{Vec3(0.4, 0.9, 0.3)}, Capsule{0.2, 0.7},
                          Cylinder{0.3, 0.5}, convexOf(randomPolytope(rng, 14, 0.7))};
  int below = 0;
  for (int i = 0; i < 500; ++i) {
    const Shape& a = shapes[i % 5];
    const Shape& b = shapes[(i / 5) % 5];
    const Pose X_a = randomPose(rng, 1.5), X_b = randomPose(rng, 1.5);
    const SignedDistance full = signedDistance(a, X_a, b, X_b);
    const SignedDistance core = signedDistance(convexCore(a), X_a, convexCore(b), X_b);
    EXPECT_EQ(full.distance, core.distance);
    const double limit = bound(rng);
    SignedDistance early;
    const bool is_below = signedDistanceBelow(convexCore(a), X_a, convexCore(b), X_b, limit, early);
    EXPECT_EQ(is_below, full.distance < limit) << i << " d=" << full.distance << " bound=" << limit;
    if (is_below) {
      EXPECT_EQ(early.distance, full.distance);
      EXPECT_EQ(early.normal_W, full.normal_W);
      ++below;
    }
  }
  EXPECT_GT(below, 100);
}

}  // namespace
}  // namespace baustelle
