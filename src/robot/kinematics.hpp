#pragma once
// Forward kinematics: the world pose of every link (frame) of a robot instance for a
// configuration q. Allocation-free; cost linear in the number of links.

#include <Eigen/Core>

#include "robot/data.hpp"
#include "robot/model.hpp"

namespace baustelle {

/// Fills data.q, data.X_WL (world pose of every link, root at data.X_WB), data.p_WJ and data.a_WJ
/// (world origin and unit axis of every joint) for the configuration q (size model.nq; rad for
/// revolute and continuous joints, taken as is without wrapping; m for prismatic ones). Limits are
/// not checked here (see RobotModel::withinLimits). Asserts q.size() == model.nq.
void forwardKinematics(const RobotModel& model, RobotData& data,
                       const Eigen::Ref<const Eigen::VectorXd>& q);

/// World pose of frame (a link index) after forwardKinematics.
inline const Pose& framePose(const RobotData& data, int frame) { return data.X_WL[frame]; }

/// Fills data.X_WS, the world pose of every collision body's shape, from data.X_WL: call it after
/// forwardKinematics when the collision layer needs the shapes.
void computeCollisionPoses(const RobotModel& model, RobotData& data);

}  // namespace baustelle
