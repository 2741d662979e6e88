#pragma once
// Analytic geometric Jacobians in the world frame, for frames and for points fixed to a frame.
// All of them read the joint origins and axes that forwardKinematics stored in RobotData, so call
// forwardKinematics(model, data, q) first with the configuration of interest. Allocation-free;
// the output matrices must be pre-sized (they may be blocks of a larger matrix, e.g. one robot's
// columns of a stacked Jacobian). Columns of joints that do not move the frame are set to zero.
//
// Column i of a Jacobian is the velocity caused by dq_i = 1: for a revolute or continuous joint
// with world axis a through p_J, the linear part at a point p is a x (p - p_J) and the angular part
// a; for a prismatic joint the linear part is a and the angular part zero.

#include <Eigen/Core>

#include "robot/data.hpp"
#include "robot/model.hpp"

namespace baustelle {

/// J_WF (6 x nq): rows 0-2 d(p_WF)/dq, the velocity of frame F's origin in world (m per unit of
/// q), rows 3-5 the angular velocity of F in world (rad per unit of q), so that
/// [v_WF; w_WF] = J_WF * dq/dt. frame is a link index. Asserts the size of J_WF.
void frameJacobian(const RobotModel& model, const RobotData& data, int frame,
                   Eigen::Ref<Eigen::MatrixXd> J_WF);

/// J_v (3 x nq) = d(p_W)/dq for a point rigidly attached to frame, currently at p_W (world
/// coordinates, m), e.g. a collision witness point on a link's shape. Asserts the size of J_v.
void pointJacobian(const RobotModel& model, const RobotData& data, int frame, const Vec3& p_W,
                   Eigen::Ref<Eigen::MatrixXd> J_v);

/// Same as pointJacobian for the point given in frame coordinates: p_W = X_WF * p_F.
void pointJacobianInFrame(const RobotModel& model, const RobotData& data, int frame,
                          const Vec3& p_F, Eigen::Ref<Eigen::MatrixXd> J_v);

}  // namespace baustelle
