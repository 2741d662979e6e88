#include "geometry/pose.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

namespace baustelle {
namespace {

// rotationBetween takes a's direction to b's with a proper rotation, and for opposite directions
// too (Eigen's SVD branch), and turns by the angle between them (the smallest rotation).
TEST(Pose, RotationBetweenTakesOneDirectionToTheOther) {
  const Vec3 dirs[] = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3(1, 2, 3), Vec3(-0.3, 0.1, -2),
                       Vec3(1, 0, 1e-9)};
  for (const Vec3& a : dirs)
    for (const Vec3& b : dirs) {
      const Mat3 R = rotationBetween(a, b);
      EXPECT_LT((R * a.normalized() - b.normalized()).norm(), 1e-9)
          << a.transpose() << " -> " << b.transpose();
      EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
      const double angle = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
      EXPECT_NEAR(rotationAngle(Mat3::Identity(), R), angle, 1e-6);
    }
}

}  // namespace
}  // namespace baustelle
