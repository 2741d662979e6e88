#pragma once
// Initialisations of the KOMO problems (they decide which local optimum the solver finds):
//   - crane: analytic inverse kinematics (site/reach.hpp's witness: slew = atan2, trolley = radial
//     distance, hoist from the height), hook at the centre of the stocked part's top face;
//   - mobile robot: analytic inverse kinematics of its x-y-yaw-lift-pitch-roll chain, with the
//     gripper's tip flush against one face of the part at its target; every face is tried and
//     scored (reachability within the limits, the same face's approach at the handover, clearance
//     of the robot's bodies from the static world), the best one wins;
//   - P_seq: the switch configurations from those (the part hangs above its target at the
//     handover, turned about z towards its target orientation), the rest interpolated;
//   - P_full: keyframes from the P_seq solution (its switch configurations, the slice before each
//     switch repeating it, the approach/retreat poses by inverse kinematics), a smooth step
//     between keyframes; the crane's hoist moves last when descending onto a stocked part and
//     first when lifting it off;
//   - restarts: the mobile robot's base x, y drawn around each part's target, all else kept.

#include <random>

#include <Eigen/Core>

#include "komo/problem.hpp"
#include "komo/scene.hpp"
#include "komo/solution.hpp"

namespace baustelle::komo {

/// A crane configuration putting the hook frame's origin at p_W (or the nearest reachable point)
/// with the hook's world yaw hook_yaw_W (rad), pitch and roll 0; continuous joints unwrapped to
/// the nearest of q_ref.
Eigen::VectorXd craneConfigurationAt(const Scene& scene, const Vec3& p_W, double hook_yaw_W,
                                     const Eigen::VectorXd& q_ref);

/// A mobile-robot configuration whose gripper frame is at X_WG, by the analytic inverse
/// kinematics of the chain; joints clamped into their limits when X_WG is out of reach (then the
/// return value is false). The yaw is unwrapped to the nearest of q_ref. Throws
/// std::invalid_argument when the model is not of the x-y-yaw-lift-pitch-roll kind.
bool mobileConfigurationFor(const Scene& scene, const Pose& X_WG, const Eigen::VectorXd& q_ref,
                            Eigen::VectorXd& q);

/// The mobile robot's grasp of a part at its target chosen by the face heuristic (file comment).
struct MobileGraspChoice {
  int face = -1;           ///< face of the scaled polytope touched by the gripper tip
  Eigen::VectorXd q;       ///< mobile configuration at the target
  Pose X_HP;               ///< part in the gripper frame
  double score = 0;        ///< lower is better; 0 = reachable, level-approachable, clear
  bool reachable = false;  ///< inverse kinematics exact within the limits
};

/// Chooses the mobile grasp for placing part (design index) with `static_parts` (design indices
/// at their targets, beyond the scene's static world) around it.
MobileGraspChoice chooseMobileGrasp(const Scene& scene, int part, const Eigen::VectorXd& q_ref,
                                    const std::vector<int>& static_parts, double margin);

/// Initial point of a P_pose problem (sets the grasps' nominal rotations).
Eigen::VectorXd initialisePose(KomoProblem& problem);

/// Initial point of a P_seq problem (sets the grasps' nominal rotations).
Eigen::VectorXd initialiseSequence(KomoProblem& problem);

/// Initial point of a P_full problem from the P_seq solution of the same skeleton (smooth step
/// per phase between its switch configurations; its grasps become the nominals). Throws
/// std::invalid_argument when seq is not a P_seq solution of the same skeleton.
Eigen::VectorXd initialiseFull(KomoProblem& full, const Solution& seq);

/// The restart perturbation: for every placed part, one base x, y of the mobile robot drawn
/// uniformly from the annulus around the part's target that its arm can reach (within the base
/// limits), written into the slices where the mobile robot handles that part (P_pose: the place
/// slice; P_seq: the handover and place slices). Every other variable is kept.
void randomiseMobileBase(const KomoProblem& problem, Eigen::VectorXd& x, std::mt19937_64& rng);

}  // namespace baustelle::komo
