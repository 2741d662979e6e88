#pragma once
// The mutable workspace of the kinematics algorithms for one robot instance (Pinocchio's Data):
// every buffer is sized once from the model, so forwardKinematics and the Jacobians never
// allocate. One RobotData per robot instance and thread; many may share one RobotModel.

#include <vector>

#include <Eigen/Core>

#include "robot/model.hpp"

namespace baustelle {

struct RobotData {
  /// Sizes every buffer for model; X_WB starts at the identity.
  explicit RobotData(const RobotModel& model);

  /// Pose of the robot's root link in the world (the robot instance's base pose). Set it before
  /// forwardKinematics; it is an input, never changed by the algorithms.
  Pose X_WB = Pose::Identity();

  // Outputs of forwardKinematics (robot/kinematics.hpp), valid for the configuration q below.
  Eigen::VectorXd q;       ///< the configuration of the last forwardKinematics call
  std::vector<Pose> X_WL;  ///< world pose of every link (= frame), by link index
  std::vector<Vec3> p_WJ;  ///< world position of every joint's origin (after its parent), by joint
  std::vector<Vec3> a_WJ;  ///< world direction of every joint's unit axis, by joint
  // Output of computeCollisionPoses (robot/kinematics.hpp).
  std::vector<Pose> X_WS;  ///< world pose of every collision body's shape, by body index
};

}  // namespace baustelle
