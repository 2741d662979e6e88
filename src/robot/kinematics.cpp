#include "robot/kinematics.hpp"

#include <cassert>
#include <cmath>

namespace baustelle {

namespace {
// Rotation by angle about the unit axis a (Rodrigues), without Eigen's AngleAxis normalisation.
Mat3 axisRotation(const Vec3& a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  Mat3 R;
  R << t * a.x() * a.x() + c, t * a.x() * a.y() - s * a.z(), t * a.x() * a.z() + s * a.y(),
      t * a.x() * a.y() + s * a.z(), t * a.y() * a.y() + c, t * a.y() * a.z() - s * a.x(),
      t * a.x() * a.z() - s * a.y(), t * a.y() * a.z() + s * a.x(), t * a.z() * a.z() + c;
  return R;
}
}  // namespace

void forwardKinematics(const RobotModel& model, RobotData& data,
                       const Eigen::Ref<const Eigen::VectorXd>& q) {
  assert(q.size() == model.nq && "forwardKinematics: q has the wrong size");
  assert(data.X_WL.size() == model.links.size() && "RobotData built for another model");
  data.q = q;
  data.X_WL[0] = data.X_WB;
  const int n_joints = static_cast<int>(model.joints.size());
  for (int k = 0; k < n_joints; ++k) {
    const Joint& joint = model.joints[k];
    const Pose& X_WP = data.X_WL[joint.parent_link];
    // X_WJ = X_WP * X_PJ, kept as rotation and translation to avoid a 4x4 product.
    const Mat3 R_WJ = X_WP.linear() * joint.X_PJ.linear();
    const Vec3 p_WJ = X_WP.linear() * joint.X_PJ.translation() + X_WP.translation();
    const Vec3 a_W = R_WJ * joint.axis_J;
    data.p_WJ[k] = p_WJ;
    data.a_WJ[k] = a_W;
    Pose& X_WC = data.X_WL[joint.child_link];
    switch (joint.type) {
      case JointType::kFixed:
        X_WC.linear() = R_WJ;
        X_WC.translation() = p_WJ;
        break;
      case JointType::kRevolute:
      case JointType::kContinuous:
        X_WC.linear() = R_WJ * axisRotation(joint.axis_J, q[joint.q_index]);
        X_WC.translation() = p_WJ;
        break;
      case JointType::kPrismatic:
        X_WC.linear() = R_WJ;
        X_WC.translation() = p_WJ + q[joint.q_index] * a_W;
        break;
    }
  }
}

void computeCollisionPoses(const RobotModel& model, RobotData& data) {
  assert(data.X_WS.size() == model.bodies.size() && "RobotData built for another model");
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const CollisionBody& body = model.bodies[b];
    data.X_WS[b] = data.X_WL[body.link] * body.X_LS;
  }
}

}  // namespace baustelle
