#include "geometry/polygon2d.hpp"

#include <gtest/gtest.h>

#include <random>

namespace baustelle {
namespace {

double signedArea(const std::vector<Eigen::Vector2d>& poly) {
  double a = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

TEST(ConvexHull2d, SquareWithInteriorAndCollinearPoints) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}, {0.5, 1.5}};
  const auto hull = convexHull2d(pts);
  ASSERT_EQ(hull.size(), 4u);  // the collinear (1, 0) and the interior points are dropped
  EXPECT_NEAR(signedArea(hull), 4.0, 1e-12);  // positive: counter-clockwise
}

TEST(ConvexHull2d, RandomPointsAreAllInsideTheHull) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i < 300; ++i) pts.emplace_back(u(rng), u(rng));
  const auto hull = convexHull2d(pts);
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    for (const auto& p : pts) {
      const Eigen::Vector2d d = p - hull[i];
      EXPECT_GE(e.x() * d.y() - e.y() * d.x(), -1e-12);
    }
  }
}

}  // namespace
}  // namespace baustelle
