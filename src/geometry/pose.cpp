#include "geometry/pose.hpp"

#include <algorithm>
#include <cmath>

namespace baustelle {

Pose makePose(const Vec3& p, const Quat& q) {
  Pose X = Pose::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = p;
  return X;
}

Mat3 skew(const Vec3& v) {
  Mat3 S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

Vec3 logSO3(const Mat3& R) {
  Eigen::AngleAxisd aa(R);
  double angle = aa.angle();
  if (angle > M_PI) angle -= 2 * M_PI;
  return aa.axis() * angle;
}

Mat3 expSO3(const Vec3& w) {
  const double angle = w.norm();
  if (angle < 1e-15) return Mat3::Identity() + skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

double rotationAngle(const Mat3& R_a, const Mat3& R_b) {
  const double c = std::clamp(((R_a.transpose() * R_b).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

Eigen::Matrix<double, 6, 1> poseError(const Pose& X_a, const Pose& X_b) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = X_b.translation() - X_a.translation();
  e.tail<3>() = X_a.linear() * logSO3(X_a.linear().transpose() * X_b.linear());
  return e;
}

Mat3 rotationBetween(const Vec3& a, const Vec3& b) {
  return Quat::FromTwoVectors(a, b).toRotationMatrix();
}

}  // namespace baustelle
