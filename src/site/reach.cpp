#include "site/reach.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"

namespace baustelle {

namespace {

constexpr double kTol = 1e-9;

[[noreturn]] void notOfKind(const RobotModel& model, int q, const std::string& kind,
                            const std::string& problem) {
  const std::string where =
      q >= 0 && q < model.nq ? fmt::format("joint '{}'", model.qName(q)) : std::string("<robot>");
  throw InputError(model.source, where,
                   fmt::format("the site layout expects a {}: {}", kind, problem));
}

// Joints not swept by the workspace stay at 0, or at the limit nearest to it.
Eigen::VectorXd restConfiguration(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(lower.size());
  for (int i = 0; i < q.size(); ++i) q[i] = std::clamp(0.0, lower[i], upper[i]);
  return q;
}

bool isRotation(JointType t) { return t == JointType::kRevolute || t == JointType::kContinuous; }

// A rotation about the base's vertical that sweeps the full turn; returns the axis' sign.
double requireFullTurnAboutVertical(const RobotModel& model, const RobotData& data, int q,
                                    const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                    const std::string& kind) {
  const int j = model.q_joint[q];
  if (!isRotation(model.joints[j].type)) notOfKind(model, q, kind, "this joint must rotate");
  const Vec3& a = data.a_WJ[j];
  if (std::abs(std::abs(a.z()) - 1) > kTol) {
    notOfKind(model, q, kind, "this joint's axis must be vertical at the rest configuration");
  }
  if (!(upper[q] - lower[q] >= 2 * M_PI - kTol)) {
    notOfKind(model, q, kind, "this joint must turn a full circle");
  }
  return a.z() > 0 ? 1.0 : -1.0;
}

void requirePrismatic(const RobotModel& model, int q, const std::string& kind) {
  if (model.joints[model.q_joint[q]].type != JointType::kPrismatic) {
    notOfKind(model, q, kind, "this joint must be prismatic");
  }
}

Vec3 toolPosition(const RobotModel& model, RobotData& data, int tool, const Eigen::VectorXd& q) {
  forwardKinematics(model, data, q);
  return data.X_WL[tool].translation();
}

double angleOf(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }

// rest + sign * delta, shifted by whole turns into [lo, lo + 2 pi) when lo is finite (the joint
// turns at least a full circle, so that stays within its limits).
double jointAngle(double rest, double sign, double delta, double lo) {
  double angle = rest + sign * std::remainder(delta, 2 * M_PI);
  if (std::isfinite(lo))
    angle = lo + std::fmod(std::fmod(angle - lo, 2 * M_PI) + 2 * M_PI, 2 * M_PI);
  return angle;
}

// Horizontal distance from p to the box [lo, hi], and to its farthest corner.
std::pair<double, double> boxDistanceRange(const Eigen::Vector2d& p, const Eigen::Vector2d& lo,
                                           const Eigen::Vector2d& hi) {
  const Eigen::Vector2d nearest = p.cwiseMax(lo).cwiseMin(hi);
  const Eigen::Vector2d far((p.x() - lo.x() > hi.x() - p.x()) ? lo.x() : hi.x(),
                            (p.y() - lo.y() > hi.y() - p.y()) ? lo.y() : hi.y());
  return {(nearest - p).norm(), (far - p).norm()};
}

}  // namespace

CraneReach computeCraneReach(const RobotModel& crane, int tool,
                             const Eigen::Ref<const Eigen::VectorXd>& lower_in,
                             const Eigen::Ref<const Eigen::VectorXd>& upper_in) {
  const std::string kind = "tower crane (slew, trolley, hoist, ...)";
  if (crane.nq < 3) notOfKind(crane, -1, kind, "it needs at least three joints");
  if (tool < 0 || tool >= crane.numLinks()) notOfKind(crane, -1, kind, "unknown tool frame");
  const Eigen::VectorXd lower = lower_in, upper = upper_in;
  CraneReach reach;
  reach.q_rest = restConfiguration(lower, upper);
  RobotData data(crane);
  forwardKinematics(crane, data, reach.q_rest);
  reach.slew_sign = requireFullTurnAboutVertical(crane, data, 0, lower, upper, kind);
  reach.slew_lo = lower[0];
  requirePrismatic(crane, 1, kind);
  requirePrismatic(crane, 2, kind);
  reach.axis_B = data.p_WJ[crane.q_joint[0]].head<2>();
  if (std::abs(data.a_WJ[crane.q_joint[1]].z()) > kTol) {
    notOfKind(crane, 1, kind, "the trolley must move horizontally");
  }
  if (std::abs(std::abs(data.a_WJ[crane.q_joint[2]].z()) - 1) > kTol) {
    notOfKind(crane, 2, kind, "the hoist must move vertically");
  }
  reach.trolley_lo = lower[1];
  reach.trolley_hi = upper[1];
  reach.hoist_lo = lower[2];
  reach.hoist_hi = upper[2];
  Eigen::VectorXd q = reach.q_rest;
  q[1] = reach.trolley_lo;
  q[2] = reach.hoist_lo;
  const Vec3 p00 = toolPosition(crane, data, tool, q);
  q[1] = reach.trolley_hi;
  const Vec3 p10 = toolPosition(crane, data, tool, q);
  q[1] = reach.trolley_lo;
  q[2] = reach.hoist_hi;
  const Vec3 p01 = toolPosition(crane, data, tool, q);
  const Eigen::Vector2d e = p00.head<2>() - reach.axis_B;
  const Eigen::Vector2d f = p10.head<2>() - reach.axis_B;
  const double cross = e.x() * f.y() - e.y() * f.x();
  if (std::abs(cross) > 1e-9 * (1 + e.norm() * f.norm()) || e.dot(f) < 0) {
    notOfKind(crane, 1, kind, "the trolley must move the tool radially, on one side of the axis");
  }
  if ((p01.head<2>() - p00.head<2>()).norm() > 1e-9) {
    notOfKind(crane, 2, kind, "the hoist must move the tool vertically");
  }
  reach.r_at_lo = e.norm();
  reach.r_at_hi = f.norm();
  reach.r_min = std::min(reach.r_at_lo, reach.r_at_hi);
  reach.r_max = std::max(reach.r_at_lo, reach.r_at_hi);
  reach.heading = angleOf(f.norm() >= e.norm() ? f : e);
  reach.z_at_lo = p00.z();
  reach.z_at_hi = p01.z();
  reach.z_min = std::min(reach.z_at_lo, reach.z_at_hi);
  reach.z_max = std::max(reach.z_at_lo, reach.z_at_hi);
  return reach;
}

double craneReachGap(const CraneReach& reach, const Vec3& p_B) {
  const double r = (p_B.head<2>() - reach.axis_B).norm();
  const double dr = std::max({0.0, reach.r_min - r, r - reach.r_max});
  const double dz = std::max({0.0, reach.z_min - p_B.z(), p_B.z() - reach.z_max});
  return std::hypot(dr, dz);
}

Eigen::VectorXd craneReachConfiguration(const CraneReach& reach, const Vec3& p_B) {
  Eigen::VectorXd q = reach.q_rest;
  const Eigen::Vector2d d = p_B.head<2>() - reach.axis_B;
  const double r = std::clamp(d.norm(), reach.r_min, reach.r_max);
  const double z = std::clamp(p_B.z(), reach.z_min, reach.z_max);
  if (d.norm() > 0) {
    q[0] = jointAngle(reach.q_rest[0], reach.slew_sign, angleOf(d) - reach.heading, reach.slew_lo);
  }
  // Affine inversions; a zero-length range keeps its one value.
  const double dr = reach.r_at_hi - reach.r_at_lo;
  q[1] = std::abs(dr) > 0
             ? reach.trolley_lo + (r - reach.r_at_lo) / dr * (reach.trolley_hi - reach.trolley_lo)
             : reach.trolley_lo;
  q[1] = std::clamp(q[1], reach.trolley_lo, reach.trolley_hi);
  q[2] = craneHoistAt(reach, z);
  return q;
}

double craneHoistAt(const CraneReach& reach, double z_B) {
  const double z = std::clamp(z_B, reach.z_min, reach.z_max);
  const double dz = reach.z_at_hi - reach.z_at_lo;
  const double hoist = std::abs(dz) > 0 ? reach.hoist_lo + (z - reach.z_at_lo) / dz *
                                                               (reach.hoist_hi - reach.hoist_lo)
                                        : reach.hoist_lo;
  return std::clamp(hoist, reach.hoist_lo, reach.hoist_hi);
}

MobileReach computeMobileReach(const RobotModel& mobile, int tool,
                               const Eigen::Ref<const Eigen::VectorXd>& lower_in,
                               const Eigen::Ref<const Eigen::VectorXd>& upper_in,
                               int pitch_samples) {
  const std::string kind = "mobile manipulator (base x, base y, yaw, lift, arm pitch, ...)";
  if (mobile.nq < 5) notOfKind(mobile, -1, kind, "it needs at least five joints");
  if (tool < 0 || tool >= mobile.numLinks()) notOfKind(mobile, -1, kind, "unknown tool frame");
  if (pitch_samples < 2) pitch_samples = 2;
  const Eigen::VectorXd lower = lower_in, upper = upper_in;
  MobileReach reach;
  reach.q_rest = restConfiguration(lower, upper);
  reach.q_rest[0] = reach.q_rest[1] = 0;  // the base box below is relative to x = y = 0
  RobotData data(mobile);
  forwardKinematics(mobile, data, reach.q_rest);
  for (int i = 0; i < 2; ++i) {
    requirePrismatic(mobile, i, kind);
    const Vec3& a = data.a_WJ[mobile.q_joint[i]];
    if (std::abs(std::abs(a[i]) - 1) > kTol) {
      notOfKind(mobile, i, kind, i == 0 ? "base x must move along x" : "base y must move along y");
    }
    reach.base_sign[i] = a[i] > 0 ? 1.0 : -1.0;
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i])) {
      notOfKind(mobile, i, kind, "the base needs finite x and y limits");
    }
  }
  reach.yaw_sign = requireFullTurnAboutVertical(mobile, data, 2, lower, upper, kind);
  reach.yaw_lo = lower[2];
  requirePrismatic(mobile, 3, kind);
  if (std::abs(std::abs(data.a_WJ[mobile.q_joint[3]].z()) - 1) > kTol) {
    notOfKind(mobile, 3, kind, "the lift must move vertically");
  }
  if (!isRotation(mobile.joints[mobile.q_joint[4]].type) || !std::isfinite(lower[4]) ||
      !std::isfinite(upper[4])) {
    notOfKind(mobile, 4, kind, "the arm pitch must be a revolute joint with limits");
  }
  reach.axis_at_zero = data.p_WJ[mobile.q_joint[2]].head<2>();
  for (int i = 0; i < 2; ++i) {
    const double a = reach.axis_at_zero[i] + reach.base_sign[i] * lower[i];
    const double b = reach.axis_at_zero[i] + reach.base_sign[i] * upper[i];
    reach.axis_lo[i] = std::min(a, b);
    reach.axis_hi[i] = std::max(a, b);
  }
  reach.lift_lo = lower[3];
  reach.lift_hi = upper[3];
  Eigen::VectorXd q = reach.q_rest;
  for (int k = 0; k < pitch_samples; ++k) {
    MobileReach::Sample s;
    s.pitch = lower[4] + (upper[4] - lower[4]) * k / (pitch_samples - 1);
    q[4] = s.pitch;
    q[3] = reach.lift_lo;
    const Vec3 low = toolPosition(mobile, data, tool, q);
    q[3] = reach.lift_hi;
    const Vec3 high = toolPosition(mobile, data, tool, q);
    if ((high.head<2>() - low.head<2>()).norm() > 1e-9) {
      notOfKind(mobile, 3, kind, "the lift must move the tool vertically");
    }
    const Eigen::Vector2d d = low.head<2>() - reach.axis_at_zero;
    s.rho = d.norm();
    s.heading = angleOf(d);
    s.z_at_lo = low.z();
    s.z_at_hi = high.z();
    s.z_low = std::min(low.z(), high.z());
    s.z_high = std::max(low.z(), high.z());
    reach.rho_max = std::max(reach.rho_max, s.rho);
    reach.profile.push_back(s);
  }
  return reach;
}

namespace {
// Index of the sample with the smallest vertical gap among those whose circle meets the axis box.
std::pair<int, double> bestMobileSample(const MobileReach& reach, const Vec3& p_B) {
  const auto [d_near, d_far] = boxDistanceRange(p_B.head<2>(), reach.axis_lo, reach.axis_hi);
  int best = -1;
  double gap = std::numeric_limits<double>::infinity();
  for (int k = 0; k < static_cast<int>(reach.profile.size()); ++k) {
    const MobileReach::Sample& s = reach.profile[k];
    if (s.rho < d_near - kTol || s.rho > d_far + kTol) continue;
    const double dz = std::max({0.0, s.z_low - p_B.z(), p_B.z() - s.z_high});
    if (dz < gap) {
      gap = dz;
      best = k;
    }
  }
  return {best, gap};
}
}  // namespace

double mobileReachGap(const MobileReach& reach, const Vec3& p_B) {
  return bestMobileSample(reach, p_B).second;
}

bool mobileReachConfiguration(const MobileReach& reach, const Vec3& p_B, Eigen::VectorXd& q) {
  const auto [k, gap] = bestMobileSample(reach, p_B);
  if (k < 0) return false;
  const MobileReach::Sample& s = reach.profile[k];
  const Eigen::Vector2d p = p_B.head<2>();
  // The axis stands on the circle of radius rho about p, inside the box: bisect on the segment
  // from the box point nearest p to the farthest corner (both in the box, distances bracket rho).
  const Eigen::Vector2d nearest = p.cwiseMax(reach.axis_lo).cwiseMin(reach.axis_hi);
  const Eigen::Vector2d far(
      (p.x() - reach.axis_lo.x() > reach.axis_hi.x() - p.x()) ? reach.axis_lo.x()
                                                              : reach.axis_hi.x(),
      (p.y() - reach.axis_lo.y() > reach.axis_hi.y() - p.y()) ? reach.axis_lo.y()
                                                              : reach.axis_hi.y());
  double a = 0, b = 1;
  for (int it = 0; it < 100; ++it) {
    const double m = 0.5 * (a + b);
    ((nearest + m * (far - nearest) - p).norm() < s.rho ? a : b) = m;
  }
  const Eigen::Vector2d axis = nearest + a * (far - nearest);
  q = reach.q_rest;
  for (int i = 0; i < 2; ++i) {
    q[i] = reach.base_sign[i] * (axis[i] - reach.axis_at_zero[i]);
    // The bracket keeps the axis in the box; clamp only the last rounding.
    const double lo = reach.base_sign[i] > 0 ? reach.axis_lo[i] - reach.axis_at_zero[i]
                                             : reach.axis_at_zero[i] - reach.axis_hi[i];
    q[i] = std::clamp(q[i], lo, lo + (reach.axis_hi[i] - reach.axis_lo[i]));
  }
  const Eigen::Vector2d towards = p - axis;
  if (towards.norm() > 0) {
    q[2] = jointAngle(reach.q_rest[2], reach.yaw_sign, angleOf(towards) - s.heading, reach.yaw_lo);
  }
  const double z = std::clamp(p_B.z(), s.z_low, s.z_high);
  const double dz = s.z_at_hi - s.z_at_lo;
  q[3] = std::abs(dz) > 0 ? reach.lift_lo + (z - s.z_at_lo) / dz * (reach.lift_hi - reach.lift_lo)
                          : reach.lift_lo;
  q[3] = std::clamp(q[3], reach.lift_lo, reach.lift_hi);
  q[4] = s.pitch;
  (void)gap;
  return true;
}

}  // namespace baustelle
