#include "robot/model.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "robot/data.hpp"

namespace baustelle {

const char* jointTypeName(JointType type) {
  switch (type) {
    case JointType::kFixed:
      return "fixed";
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "?";
}

int RobotModel::frameIndex(std::string_view frame_name) const {
  for (int i = 0; i < numLinks(); ++i) {
    if (links[i].name == frame_name) return i;
  }
  return -1;
}

int RobotModel::jointIndex(std::string_view joint_name) const {
  for (int i = 0; i < static_cast<int>(joints.size()); ++i) {
    if (joints[i].name == joint_name) return i;
  }
  return -1;
}

Eigen::VectorXd RobotModel::neutralConfiguration() const {
  Eigen::VectorXd q(nq);
  for (int i = 0; i < nq; ++i) {
    q[i] = (std::isfinite(q_lower[i]) && std::isfinite(q_upper[i]))
               ? 0.5 * (q_lower[i] + q_upper[i])
               : 0.0;
  }
  return q;
}

bool RobotModel::withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q, double tol) const {
  if (q.size() != nq) return false;
  for (int i = 0; i < nq; ++i) {
    if (!std::isfinite(q[i]) || q[i] < q_lower[i] - tol || q[i] > q_upper[i] + tol) return false;
  }
  return true;
}

RobotModel withJointLimits(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& lower,
                           const Eigen::Ref<const Eigen::VectorXd>& upper) {
  if (lower.size() != model.nq || upper.size() != model.nq) {
    throw std::invalid_argument(
        fmt::format("withJointLimits: {} limits for a robot with nq = {}", lower.size(), model.nq));
  }
  RobotModel out = model;
  for (int i = 0; i < model.nq; ++i) {
    if (!(lower[i] <= upper[i]) || lower[i] < model.q_lower[i] || upper[i] > model.q_upper[i]) {
      throw std::invalid_argument(
          fmt::format("withJointLimits: [{}, {}] for joint '{}' is empty or outside its limits "
                      "[{}, {}]",
                      lower[i], upper[i], model.qName(i), model.q_lower[i], model.q_upper[i]));
    }
    out.q_lower[i] = lower[i];
    out.q_upper[i] = upper[i];
    Joint& joint = out.joints[model.q_joint[i]];
    joint.lower = lower[i];
    joint.upper = upper[i];
  }
  return out;
}

RobotData::RobotData(const RobotModel& model)
    : q(Eigen::VectorXd::Zero(model.nq)),
      X_WL(model.links.size(), Pose::Identity()),
      p_WJ(model.joints.size(), Vec3::Zero()),
      a_WJ(model.joints.size(), Vec3::UnitZ()),
      X_WS(model.bodies.size(), Pose::Identity()) {}

}  // namespace baustelle
