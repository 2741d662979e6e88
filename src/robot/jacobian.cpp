#include "robot/jacobian.hpp"

#include <cassert>

namespace baustelle {

namespace {
// Linear (and optionally angular) columns for the support of frame at world point p_W.
template <bool kAngular>
void fillJacobian(const RobotModel& model, const RobotData& data, int frame, const Vec3& p_W,
                  Eigen::Ref<Eigen::MatrixXd> J) {
  J.setZero();
  for (const int k : model.links[frame].support) {
    const Joint& joint = model.joints[k];
    const Vec3& a = data.a_WJ[k];
    const int col = joint.q_index;
    if (joint.type == JointType::kPrismatic) {
      J.template block<3, 1>(0, col) = a;
    } else {
      J.template block<3, 1>(0, col) = a.cross(p_W - data.p_WJ[k]);
      if constexpr (kAngular) J.template block<3, 1>(3, col) = a;
    }
  }
}
}  // namespace

void frameJacobian(const RobotModel& model, const RobotData& data, int frame,
                   Eigen::Ref<Eigen::MatrixXd> J_WF) {
  assert(frame >= 0 && frame < model.numLinks() && "frameJacobian: bad frame index");
  assert(J_WF.rows() == 6 && J_WF.cols() == model.nq && "frameJacobian: J_WF must be 6 x nq");
  fillJacobian<true>(model, data, frame, data.X_WL[frame].translation(), J_WF);
}

void pointJacobian(const RobotModel& model, const RobotData& data, int frame, const Vec3& p_W,
                   Eigen::Ref<Eigen::MatrixXd> J_v) {
  assert(frame >= 0 && frame < model.numLinks() && "pointJacobian: bad frame index");
  assert(J_v.rows() == 3 && J_v.cols() == model.nq && "pointJacobian: J_v must be 3 x nq");
  fillJacobian<false>(model, data, frame, p_W, J_v);
}

void pointJacobianInFrame(const RobotModel& model, const RobotData& data, int frame,
                          const Vec3& p_F, Eigen::Ref<Eigen::MatrixXd> J_v) {
  pointJacobian(model, data, frame, data.X_WL[frame] * p_F, J_v);
}

}  // namespace baustelle
