#include "geometry/convex.hpp"

#include <gtest/gtest.h>

#include <random>

#include "geometry/shape.hpp"

namespace baustelle {
namespace {

std::vector<Vec3> cubeCorners(double s) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(s * (i & 1), s * ((i >> 1) & 1), s * ((i >> 2) & 1));
  return pts;
}

TEST(ConvexHull, CubeHasSixQuadFacesAndKnownVolume) {
  const auto pts = cubeCorners(2.0);
  const ConvexPolytope hull = convexHull(pts);
  EXPECT_EQ(hull.vertices.size(), 8u);
  ASSERT_EQ(hull.faces.size(), 6u);
  for (const auto& f : hull.faces) EXPECT_EQ(f.size(), 4u);
  EXPECT_NEAR(volume(hull), 8.0, 1e-12);
  EXPECT_NEAR(surfaceArea(hull), 24.0, 1e-12);
  EXPECT_TRUE((volumeCentroid(hull) - Vec3(1, 1, 1)).norm() < 1e-12);
  EXPECT_TRUE(checkConvexity(hull).valid()) << checkConvexity(hull).problem;
}

TEST(ConvexHull, InteriorPointsAreDropped) {
  auto pts = cubeCorners(1.0);
  pts.emplace_back(0.5, 0.5, 0.5);
  pts.emplace_back(0.2, 0.7, 0.1);
  EXPECT_EQ(convexHull(pts).vertices.size(), 8u);
}

TEST(ConvexHull, FlatPointSetThrows) {
  std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  EXPECT_THROW(convexHull(pts), std::invalid_argument);
}

TEST(ConvexHull, RandomPointsGiveValidHullContainingAllPoints) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  std::vector<Vec3> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(n(rng), n(rng), n(rng));
  const ConvexPolytope hull = convexHull(pts);
  EXPECT_TRUE(checkConvexity(hull, 1e-9).valid()) << checkConvexity(hull).problem;
  for (int f = 0; f < static_cast<int>(hull.faces.size()); ++f) {
    const Vec3 nrm = faceNormal(hull, f);
    const Vec3 c = faceCentroid(hull, f);
    for (const Vec3& p : pts) EXPECT_LE(nrm.dot(p - c), 1e-9);
  }
}

TEST(Convexity, DetectsNonConvexAndInsideOut) {
  ConvexPolytope cube = convexHull(cubeCorners(1.0));
  ConvexPolytope dented = cube;
  // Push one vertex inwards past its neighbours' planes: faces become non-planar.
  dented.vertices[0] = Vec3(0.5, 0.5, 0.5);
  EXPECT_FALSE(checkConvexity(dented).valid());
  ConvexPolytope flipped = cube;
  for (auto& f : flipped.faces) std::reverse(f.begin(), f.end());
  const ConvexityReport r = checkConvexity(flipped);
  EXPECT_FALSE(r.oriented);
}

TEST(Shape, CylinderBoundingBoxIsExact) {
  const Shape cyl = Cylinder{0.5, 2.0};
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();
  const Aabb box = boundingBox(cyl, X);
  EXPECT_NEAR(box.hi.x(), 0.5, 1e-12);
  EXPECT_NEAR(box.hi.y(), 1.0, 1e-12);
  EXPECT_NEAR(box.hi.z(), 0.5, 1e-12);
}

TEST(Pose, LogExpRoundTrip) {
  const Vec3 w(0.3, -1.2, 0.7);
  EXPECT_TRUE((logSO3(expSO3(w)) - w).norm() < 1e-12);
  EXPECT_NEAR(rotationAngle(Mat3::Identity(), expSO3(w)), w.norm(), 1e-12);
}

}  // namespace
}  // namespace baustelle
