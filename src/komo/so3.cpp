#include "komo/so3.hpp"

#include <cmath>

namespace baustelle::komo {

Mat3 rightJacobianSO3(const Vec3& w) {
  const double theta2 = w.squaredNorm();
  const Mat3 W = skew(w);
  if (theta2 < 1e-10) return Mat3::Identity() - 0.5 * W + (1.0 / 6.0) * W * W;
  const double theta = std::sqrt(theta2);
  const double a = (1.0 - std::cos(theta)) / theta2;
  const double b = (theta - std::sin(theta)) / (theta2 * theta);
  return Mat3::Identity() - a * W + b * W * W;
}

Mat3 leftJacobianInverseSO3(const Vec3& phi) {
  const double theta2 = phi.squaredNorm();
  const Mat3 W = skew(phi);
  if (theta2 < 1e-10) return Mat3::Identity() - 0.5 * W + (1.0 / 12.0) * W * W;
  const double theta = std::sqrt(theta2);
  const double c = 1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  return Mat3::Identity() - 0.5 * W + c * W * W;
}

Vec3 rotationError(const Mat3& R_a, const Mat3& R_b) { return logSO3(R_b.transpose() * R_a); }

Mat3 rotationErrorJacobian(const Mat3& R_a, const Mat3& R_b) {
  // R_b^T R_a perturbed by world increments: exp([R_b^T (dphi_a - dphi_b)]) R_b^T R_a.
  return leftJacobianInverseSO3(rotationError(R_a, R_b)) * R_b.transpose();
}

}  // namespace baustelle::komo
