#pragma once
// SO(3) helpers for the grasp variables and pose features of the KOMO layer. A grasp is
// parameterised as X_HP = (p_HP, R0 * exp(w)) with a nominal rotation R0 fixed at build time, so
// w stays small and the parameterisation is singularity-free near the nominal grasp.

#include "geometry/pose.hpp"

namespace baustelle::komo {

/// Right Jacobian of SO(3): exp(w + dw) = exp(w) exp(J_r(w) dw) to first order, so
/// d/dw [R0 exp(w) v] = -R0 exp(w) [v]x J_r(w) for a fixed vector v.
Mat3 rightJacobianSO3(const Vec3& w);

/// Inverse of the left Jacobian of SO(3): log(exp(u) exp(phi)) = phi + J_l^{-1}(phi) u to first
/// order. Finite for |phi| < 2 pi.
Mat3 leftJacobianInverseSO3(const Vec3& phi);

/// The rotation error used by the pose equalities: e(R_a, R_b) = log(R_b^T R_a), the rotation
/// vector of a relative to b (in b). Zero only when R_a = R_b (no spurious root at pi, unlike
/// the skew-part error sin(angle) axis); direction flips at angle pi.
Vec3 rotationError(const Mat3& R_a, const Mat3& R_b);

/// Jacobian of rotationError w.r.t. world-frame rotation increments: de = D (dphi_a - dphi_b)
/// with D = J_l^{-1}(e) R_b^T.
Mat3 rotationErrorJacobian(const Mat3& R_a, const Mat3& R_b);

}  // namespace baustelle::komo
