#pragma once
// Evaluating a KomoModel at x into a KomoWorkspace (Pinocchio's algorithms over Model and Data):
// first the kinematics, then every objective's values and analytic Jacobian. Allocation-free
// after the first call on a workspace (unless KomoWorkspace::record_worst).

#include <span>

#include <Eigen/Core>

#include "komo/model.hpp"
#include "komo/workspace.hpp"
#include "optim/nlp.hpp"

namespace baustelle::komo {

/// FK and collision poses of every present robot at every slice and substep (joints
/// interpolated linearly between slices), and every grasp's X_HP = (p_HP, R0 exp(w)) with
/// grasp_R0[g] its nominal rotation (one per grasp).
void computeKinematics(const KomoModel& model, std::span<const Mat3> grasp_R0, KomoWorkspace& ws,
                       const Eigen::VectorXd& x);

/// Every objective's values and Jacobian at x into ws.objectives and out (sized for
/// model.structure()), from the kinematics computeKinematics put into ws for the same x.
void evaluateObjectives(const KomoModel& model, KomoWorkspace& ws, const Eigen::VectorXd& x,
                        NlpEvaluation& out);

}  // namespace baustelle::komo
