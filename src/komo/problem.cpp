#include "komo/problem.hpp"

#include <algorithm>

#include "komo/features.hpp"
#include "komo/so3.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::komo {

KomoProblem::KomoProblem(const Scene& scene, const Skeleton& skeleton, const StartState& start,
                         ProblemKind kind, const KomoOptions& options)
    : model_(scene, skeleton, start, kind, options),
      grasp_R0_(model_.numGrasps(), Mat3::Identity()),
      bounds_(model_.bounds()),
      workspace_(model_) {}

void KomoProblem::evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) {
  BAUSTELLE_NLP_ASSERT(x.size() == model_.structure().numVariables, "komo: x has the wrong size");
  computeKinematics(model_, grasp_R0_, workspace_, x);
  evaluateObjectives(model_, workspace_, x, out);
}

void KomoProblem::fixGrasps(const Eigen::VectorXd& x) {
  for (int g = 0; g < numGrasps(); ++g) {
    const int off = graspOffset(g);
    bounds_.lower.segment<6>(off) = x.segment<6>(off);
    bounds_.upper.segment<6>(off) = x.segment<6>(off);
  }
}

void KomoProblem::recentreGrasps(Eigen::VectorXd& x) {
  for (int g = 0; g < numGrasps(); ++g) {
    const int off = graspOffset(g);
    grasp_R0_[g] = grasp_R0_[g] * expSO3(x.segment<3>(off + 3));
    x.segment<3>(off + 3).setZero();
  }
}

Pose KomoProblem::graspPose(const Eigen::VectorXd& x, int g) const {
  const int off = graspOffset(g);
  Pose X = Pose::Identity();
  X.translation() = x.segment<3>(off);
  X.linear() = grasp_R0_[g] * expSO3(x.segment<3>(off + 3));
  return X;
}

void KomoProblem::setGraspPose(Eigen::VectorXd& x, int g, const Pose& X_HP) const {
  const int off = graspOffset(g);
  x.segment<3>(off) = X_HP.translation();
  x.segment<3>(off + 3) = logSO3(grasp_R0_[g].transpose() * X_HP.linear());
}

Pose KomoProblem::partPose(const Eigen::VectorXd& x, int slice, int i) const {
  const Scene& scene = model_.scene();
  const int part = schedule()[i].part;
  switch (partMode(slice, i)) {
    case PartMode::kStock:
      return scene.X_WP_stock[part];
    case PartMode::kPlaced:
      return scene.X_WP_target[part];
    case PartMode::kHeldByCrane:
    case PartMode::kHeldByMobile: {
      const int g = partGrasp(slice, i);
      const int r = grasp(g).robot;
      RobotData data(scene.model(r));
      data.X_WB = scene.robots[r].X_WB;
      forwardKinematics(scene.model(r), data, model_.q(x, slice, r));
      return data.X_WL[scene.robots[r].tool_frame] * graspPose(x, g);
    }
  }
  return Pose::Identity();
}

std::vector<KomoProblem::Violation> KomoProblem::violations(const Eigen::VectorXd& x,
                                                            double tolerance) {
  NlpEvaluation e;
  e.resize(structure());
  workspace_.record_worst = true;
  evaluate(x, e);
  workspace_.record_worst = false;
  std::vector<Violation> out;
  for (int i = 0; i < numObjectives(); ++i) {
    const Objective& o = model_.objective(i);
    const ObjectiveScratch& s = workspace_.objectives[i];
    if (o.block == RowBlock::kResidual) continue;
    const double v = o.block == RowBlock::kEquality ? s.value.cwiseAbs().maxCoeff()
                                                    : std::max(0.0, s.value.maxCoeff());
    if (v <= tolerance) continue;
    out.push_back({s.worst.empty() ? o.name : o.name + " (" + s.worst + ")", v});
  }
  std::sort(out.begin(), out.end(),
            [](const Violation& a, const Violation& b) { return a.value > b.value; });
  return out;
}

}  // namespace baustelle::komo
