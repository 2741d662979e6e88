#pragma once
// The scratch of evaluating a KomoModel (Pinocchio's Data): kinematics per slice and substep,
// grasp poses, each objective's value and Jacobian, the collision query's buffers. Sized once
// from the model, so an evaluation allocates nothing after its first call; it holds no
// reference to the model and no state that outlives an evaluation. One per thread; the
// functions filling it are in komo/features.hpp.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "collision/scene.hpp"
#include "komo/model.hpp"
#include "robot/data.hpp"

namespace baustelle::komo {

/// One grasp at x: X_HP = (p_HP, R0 exp(w)) and the right Jacobian J_r(w) of exp.
struct GraspState {
  Vec3 p_HP = Vec3::Zero();
  Mat3 R_HP = Mat3::Identity();
  Mat3 Jr = Mat3::Identity();
};

/// One objective's values and dense Jacobian over its columns (Objective::cols).
struct ObjectiveScratch {
  Eigen::MatrixXd J;      ///< rows x num_cols
  Eigen::VectorXd value;  ///< rows
  std::string worst;      ///< worst pair (collisions, when record_worst)
};

/// The scratch of evaluating one KomoModel (file comment).
struct KomoWorkspace {
  /// Sizes every buffer for model.
  explicit KomoWorkspace(const KomoModel& model);

  std::array<std::vector<RobotData>, kNumRobots> data;      ///< per robot, per slice
  std::array<std::vector<RobotData>, kNumRobots> data_sub;  ///< per robot, per substep
  Eigen::VectorXd q_sub;                                    ///< an interpolated configuration
  std::vector<GraspState> grasps;                           ///< per grasp
  std::vector<ObjectiveScratch> objectives;  ///< per objective, as KomoModel::objective
  std::array<CollisionObject, 1> moving;     ///< the one moving shape of a static-world query
  CollisionWorkspace collision;
  std::vector<CollisionPair> pairs;
  std::array<Eigen::MatrixXd, kNumRobots> Jp, J6;  ///< per robot 3 x nq, 6 x nq
  /// Name the worst pair of every collision objective (ObjectiveScratch::worst); for reports,
  /// it allocates.
  bool record_worst = false;
};

/// RobotData of robot at slice, or at substep sub of the interval (slice, slice + 1).
inline const RobotData& robotDataAt(const KomoModel& model, const KomoWorkspace& ws, int robot,
                                    int slice, int sub) {
  return sub == 0 ? ws.data[robot][slice]
                  : ws.data_sub[robot][slice * (model.substeps() - 1) + sub - 1];
}

}  // namespace baustelle::komo
