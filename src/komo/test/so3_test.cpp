#include "komo/so3.hpp"

#include <random>

#include <gtest/gtest.h>

namespace baustelle::komo {
namespace {

Vec3 randomVector(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return Vec3(n(rng), n(rng), n(rng));
}

// Rotation vector of a small world-frame rotation increment: vee of (R' R^T - I).
TEST(So3, RightJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 w = randomVector(rng, trial < 5 ? 1e-7 : 1.0);
    const Vec3 v = randomVector(rng, 1.0);
    const Mat3 R0 = expSO3(randomVector(rng, 1.0));
    // d/dw [R0 exp(w) v] = -R0 exp(w) [v]x J_r(w).
    const Eigen::Matrix3d analytic = -R0 * expSO3(w) * skew(v) * rightJacobianSO3(w);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      const Vec3 e = Vec3::Unit(i) * h;
      const Vec3 fd = (R0 * expSO3(w + e) * v - R0 * expSO3(w - e) * v) / (2 * h);
      EXPECT_LT((fd - analytic.col(i)).norm(), 1e-7) << "trial " << trial << " column " << i;
    }
  }
}

TEST(So3, RotationErrorIsTheRelativeRotationVector) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Mat3 R_b = expSO3(randomVector(rng, 2.0));
    const Vec3 phi = randomVector(rng, 0.8);
    const Mat3 R_a = R_b * expSO3(phi);
    EXPECT_LT((rotationError(R_a, R_b) - phi).norm(), 1e-12);
  }
  // No spurious zero at half a turn, unlike the skew-part error.
  const Mat3 R_half = expSO3(Vec3(0, 0, 3.1));
  EXPECT_NEAR(rotationError(R_half, Mat3::Identity()).norm(), 3.1, 1e-12);
}

TEST(So3, RotationErrorJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Mat3 R_b = expSO3(randomVector(rng, 2.0));
    const Mat3 R_a = R_b * expSO3(randomVector(rng, trial < 5 ? 1e-6 : 1.0));
    const Mat3 D = rotationErrorJacobian(R_a, R_b);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      // World-frame increments of a (positive) and of b (negative sign in the Jacobian).
      const Vec3 e = Vec3::Unit(i) * h;
      const Vec3 fd_a =
          (rotationError(expSO3(e) * R_a, R_b) - rotationError(expSO3(-e) * R_a, R_b)) / (2 * h);
      const Vec3 fd_b =
          (rotationError(R_a, expSO3(e) * R_b) - rotationError(R_a, expSO3(-e) * R_b)) / (2 * h);
      EXPECT_LT((fd_a - D.col(i)).norm(), 1e-6) << "trial " << trial;
      EXPECT_LT((fd_b + D.col(i)).norm(), 1e-6) << "trial " << trial;
    }
    EXPECT_LT((leftJacobianInverseSO3(Vec3::Zero()) - Mat3::Identity()).norm(), 1e-15);
  }
}

}  // namespace
}  // namespace baustelle::komo
