#pragma once
// Conservative reach tests of the two robot kinds, derived from a model's kinematics and joint
// limits: a point passes only when some configuration within the limits puts the tool frame's
// origin within the given tolerance of it (self-collision and obstacles are ignored; the planner
// checks those). Each workspace is a subset of the true one (e.g. the crane's hook pitch and roll
// and the mobile robot's wrist roll are held at 0), which makes the test conservative: a pass is a
// kinematic witness, a failure may in rare corner cases be a false alarm.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "robot/model.hpp"

namespace baustelle {

/// The tool workspace of a tower crane: q = [slew (vertical axis, full turn), trolley (prismatic,
/// radial), hoist (prismatic, vertical), ...]; the remaining joints are held at 0. In the base
/// frame B, the tool origin covers the annular cylinder r_min <= |p_xy - axis_xy| <= r_max,
/// z_min <= p_z <= z_max.
struct CraneReach {
  Eigen::Vector2d axis_B = Eigen::Vector2d::Zero();  ///< slew axis position in B, m
  double r_min = 0, r_max = 0;                       ///< m, tool's distance from the slew axis
  double z_min = 0, z_max = 0;                       ///< m, tool height in B
  // The affine maps behind the annulus, for witness configurations.
  Eigen::VectorXd q_rest;  ///< the configuration the workspace is computed about
  double heading = 0;      ///< rad, direction of the tool from the axis at slew 0, in B
  double slew_sign = 1;    ///< +1 when the slew axis is +z of B
  double slew_lo = 0;      ///< rad, lower slew limit (may be -inf)
  double trolley_lo = 0, trolley_hi = 0, r_at_lo = 0, r_at_hi = 0;  ///< r affine in the trolley
  double hoist_lo = 0, hoist_hi = 0, z_at_lo = 0, z_at_hi = 0;      ///< z affine in the hoist
};

/// The tool workspace of a mobile manipulator: q = [base x, base y (prismatic along the base
/// frame's x and y), base yaw (vertical axis, full turn), lift (prismatic, vertical), arm pitch
/// (revolute), ...]; the remaining joints are held at 0. For each sampled pitch, the tool origin is
/// rho from the yaw axis horizontally and between z_low and z_high over the lift range.
struct MobileReach {
  /// Box the yaw axis can reach in the base frame B (the x, y limits plus the axis offset), m.
  Eigen::Vector2d axis_lo = Eigen::Vector2d::Zero(), axis_hi = Eigen::Vector2d::Zero();
  Eigen::Vector2d axis_at_zero = Eigen::Vector2d::Zero();  ///< yaw axis at base x = y = 0, in B
  Eigen::Vector2d base_sign = Eigen::Vector2d::Ones();     ///< +-1: base x, y axes along +-x, +-y
  double yaw_sign = 1;                                     ///< +1 when the yaw axis is +z of B
  double yaw_lo = 0;                                       ///< rad, lower yaw limit (may be -inf)
  double lift_lo = 0, lift_hi = 0;                         ///< lift limits, m
  Eigen::VectorXd q_rest;  ///< the configuration the workspace is computed about
  struct Sample {
    double pitch = 0;                 ///< rad
    double rho = 0;                   ///< m, horizontal distance of the tool from the yaw axis
    double heading = 0;               ///< rad, direction of the tool from the axis at yaw 0, in B
    double z_at_lo = 0, z_at_hi = 0;  ///< m, tool height in B at the lowest and highest lift
    double z_low = 0, z_high = 0;     ///< m, min and max of the two
  };
  std::vector<Sample> profile;  ///< ascending pitch, both limits included
  double rho_max = 0;           ///< m, max of profile rho
};

/// The crane's workspace with joint limits [lower, upper] (normally the model's). tool is a frame
/// index. Throws InputError (file = crane.source) naming the joint when the model is not of the
/// tower-crane kind described at CraneReach.
CraneReach computeCraneReach(const RobotModel& crane, int tool,
                             const Eigen::Ref<const Eigen::VectorXd>& lower,
                             const Eigen::Ref<const Eigen::VectorXd>& upper);

/// The mobile robot's workspace with joint limits [lower, upper], sampled at pitch_samples arm
/// pitches. Throws InputError naming the joint when the model is not of the kind described at
/// MobileReach.
MobileReach computeMobileReach(const RobotModel& mobile, int tool,
                               const Eigen::Ref<const Eigen::VectorXd>& lower,
                               const Eigen::Ref<const Eigen::VectorXd>& upper,
                               int pitch_samples = 65);

/// Distance (m) from p_B (a point in the crane's base frame) to the crane's tool workspace.
double craneReachGap(const CraneReach& reach, const Vec3& p_B);

/// A configuration of the crane within the limits of computeCraneReach whose tool origin is the
/// point of the workspace nearest to p_B (a witness for craneReachGap).
Eigen::VectorXd craneReachConfiguration(const CraneReach& reach, const Vec3& p_B);

/// The hoist value of craneReachConfiguration for a tool height z_B (in B), within the limits.
double craneHoistAt(const CraneReach& reach, double z_B);

/// Distance (m) from p_B (in the mobile robot's base frame) to the sampled tool workspace: the
/// smallest vertical gap over the pitch samples at which the yaw axis can stand at distance rho
/// from p_B horizontally; +inf when it can stand nowhere.
double mobileReachGap(const MobileReach& reach, const Vec3& p_B);

/// A configuration of the mobile robot within the limits of computeMobileReach whose tool origin
/// lies mobileReachGap(reach, p_B) from p_B (a witness); false (q untouched) when the gap is
/// infinite.
bool mobileReachConfiguration(const MobileReach& reach, const Vec3& p_B, Eigen::VectorXd& q);

}  // namespace baustelle
