#pragma once
// Rigid transforms and small rotation helpers. Notation (Drake style): X_AB is the pose of frame B
// in frame A, p_AB a position, R_AB a rotation. Metres and radians throughout.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace baustelle {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Pose = Eigen::Isometry3d;

/// A pose from a position and a unit quaternion (w, x, y, z). The quaternion is normalised.
Pose makePose(const Vec3& p, const Quat& q);

/// The skew-symmetric matrix [v]x such that [v]x * w = v.cross(w).
Mat3 skew(const Vec3& v);

/// Rotation vector (axis * angle, angle in [0, pi]) of R. Inverse of expSO3.
Vec3 logSO3(const Mat3& R);

/// Rotation matrix of the rotation vector w (Rodrigues).
Mat3 expSO3(const Vec3& w);

/// The smallest rotation taking direction a to direction b (both non-zero; Eigen's
/// Quaternion::FromTwoVectors, instantiated once here: its SVD fallback for opposite directions
/// took seconds of compile time in every file that used it).
Mat3 rotationBetween(const Vec3& a, const Vec3& b);

/// Angle in radians between two rotations, in [0, pi].
double rotationAngle(const Mat3& R_a, const Mat3& R_b);

/// The 6-D error (position, rotation vector) of X_b relative to X_a, both in world:
/// [p_b - p_a; log(R_a^T R_b) expressed in world].
Eigen::Matrix<double, 6, 1> poseError(const Pose& X_a, const Pose& X_b);

}  // namespace baustelle
