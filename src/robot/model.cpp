#include "robot/model.hpp"

#include <algorithm>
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

bool linksAdjacent(const RobotModel& model, int a, int b) {
  if (a == b) return false;
  std::vector<bool> has_shapes(model.links.size(), false);
  for (const CollisionBody& body : model.bodies) has_shapes[body.link] = true;
  // Links are in depth-first order, so an ancestor has the smaller index: stepping the larger of
  // the two up walks both paths to the common ancestor, visiting every link between a and b.
  int x = a, y = b;
  while (x != y) {
    int& moved = x > y ? x : y;
    moved = model.links[moved].parent;
    if (moved < 0) return false;  // two trees: impossible for a loaded model
    if (moved != a && moved != b && has_shapes[moved]) return false;
  }
  return true;
}

std::vector<std::pair<int, int>> selfCollisionPairs(const RobotModel& model) {
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(model.bodies.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const int a = std::min(model.bodies[i].link, model.bodies[j].link);
      const int b = std::max(model.bodies[i].link, model.bodies[j].link);
      if (a == b || linksAdjacent(model, a, b)) continue;
      if (std::find(model.disabled_link_pairs.begin(), model.disabled_link_pairs.end(),
                    std::make_pair(a, b)) != model.disabled_link_pairs.end()) {
        continue;
      }
      pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

bool groundContactAllowed(const RobotModel& model, int link) {
  return std::binary_search(model.ground_links.begin(), model.ground_links.end(), link);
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
