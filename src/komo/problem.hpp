#pragma once
// The KOMO NLP of a skeleton (DESIGN.md 3): decision variables, features and objectives, built
// once with a fixed Jacobian pattern and evaluated allocation-free.
//
// Variables. x = [q_crane(t), q_mobile(t) for t = 1..S] ++ [grasp variables, 6 each] for P_seq
// (S = K, one slice per action) and P_full (S = K n_t); slice 0 is the given start, fixed. P_pose
// has one slice per place action with only the mobile robot: x = [q_mobile(j)] ++ [grasps]. A
// grasp is X_HP = (p_HP, R0 exp(w)), x holding [p_HP (m), w (rad)], R0 a nominal rotation set by
// the initialisation (setGraspNominal). P_seq/P_full have one grasp per stable mode (crane holds
// p, mobile holds p); P_pose one per place action.
//
// Features (each with its analytic Jacobian; order = number of slices they couple minus one):
//   touch(H, p)       on the grasp only (constant over the mode, so evaluated once; the whole
//                     mode then touches). Mobile gripper: signed distance between the tool shape
//                     and the part in H = 0. Crane hook: face contact on the part's top face in
//                     the stock (tool origin on the face plane, tool z along the face normal: 3
//                     equalities; origin inside the face: one inequality per edge).
//   stable switch     6-D pose equality at the switch slice: pick: FK(hook) X_HP = X_WP(stock);
//                     handover: FK(gripper) X_HP' = FK(hook) X_HP; place (fitPose):
//                     FK(gripper) X_HP' = X_WP(target). Rotation error log(R_b^T R_a).
//   postLift          inequalities: every vertex of the held part >= lift_margin above the ground
//   preHandover       inequalities: every vertex >= handover_margin above the target's top, and the
//                     part's centroid inside the target's plan polygon (footprint containment)
//   collisions        one inequality per (slice, moving group): g = sum over pairs closer than the
//                     margin of (margin - d), d the exact signed distance; groups: each robot vs
//                     the static world, each held part vs the static world, and the cross group
//                     (robot vs robot, held parts vs robots and each other). P_full also samples
//                     between slices (joints interpolated linearly, as the re-check does):
//                     collision_substeps for the static groups, cross_substeps for the cross
//                     group (order 1: the rows couple q(t) and q(t + 1))
//   approach/retreat  P_full: 6-D pose equality two slices before a robot attaches a part and one
//                     slice after it releases it: FK(tool) times X_HP shifted back by
//                     approach_distance along the tool's approach axis equals the part's pose
//                     (a straight final approach, as a pre-grasp pose)
//   zero velocity     P_full: q(s) - q(s - 1) = 0 at a switch slice s for the robots the action
//                     involves (KOMO's stable switch)
//   velocity limits   optional, P_full: |q(t) - q(t - 1)| / dt <= the joint's velocity limit
//   joint limits      box bounds on q (exact at every iterate); continuous joints within a turn
//                     of the start; grasps within the part's size and half a turn of the nominal
//   costs             P_seq: squared differences of consecutive slices; P_full: squared
//                     accelerations (slice -1 = slice 0: start at rest); P_pose: squared distance
//                     of the mobile configuration from the start
// Pairs skipped or relaxed: the tool vs its part while held (rigid) and at the slices where the
// switch equalities already make them touch; between slices the margin of such a pair blends
// linearly from the normal margin to 0, so the tool approaches and leaves at a steady pace; the
// picked part vs the ground at the pick (skipped) and until liftUp (margin 0; postLift takes
// over); robot self-collision (by construction of the models) and the bodies that touch the
// ground by design.
// The gripper's touch is the exact signed distance (not a point-on-face contact): it lets the
// solver tilt a grasp onto an edge where a flush grasp is out of reach (near the crown the
// gripper cannot point straight up), at the price of a kink at flush contact that slows the
// solvers near it (Ipopt's quasi-Newton iteration stalls there). The hook lifts from above, so
// its touch is the smooth face contact.
//
// Reference: M. Toussaint, "Newton methods for k-order Markov Constrained Motion Problems",
// arXiv:1407.0414, 2014; M. Toussaint et al., "Differentiable Physics and Stable Modes for
// Tool-Use and Manipulation Planning", RSS 2018.
//
// Code: the structure (slices, modes, objectives, pattern, bounds) is a KomoModel
// (komo/model.hpp, built by komo/model.cpp and the per-feature builders of komo/objectives.cpp),
// the scratch of an evaluation a KomoWorkspace (komo/workspace.hpp), the features free functions
// over the two (komo/features.hpp). KomoProblem binds one of each with the state a solve changes.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "komo/model.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"
#include "komo/workspace.hpp"
#include "optim/nlp.hpp"

namespace baustelle::komo {

/// The KOMO NLP (file comment): a KomoModel, the grasp nominals and bounds, and a workspace.
/// Keeps references to the scene (which must outlive it).
class KomoProblem final : public NlpProblem {
 public:
  KomoProblem(const Scene& scene, const Skeleton& skeleton, const StartState& start,
              ProblemKind kind, const KomoOptions& options = {});

  const NlpStructure& structure() const override { return model_.structure(); }
  NlpBounds bounds() const override { return bounds_; }
  void evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) override;

  const KomoModel& model() const { return model_; }

  // --- layout (the model's) ---------------------------------------------------------------
  ProblemKind kind() const { return model_.kind(); }
  const Scene& scene() const { return model_.scene(); }
  const Skeleton& skeleton() const { return model_.skeleton(); }
  const StartState& start() const { return model_.start(); }
  const KomoOptions& options() const { return model_.options(); }
  const std::vector<PartSchedule>& schedule() const { return model_.schedule(); }
  /// Slices are 0..numSlices()-1; for P_seq/P_full slice 0 is the fixed start.
  int numSlices() const { return model_.numSlices(); }
  /// Slice at which action k ends (P_pose: the slice of a place action, else -1).
  int actionSlice(int k) const { return model_.actionSlice(k); }
  /// Time stamp of a slice in s.
  double sliceTime(int slice) const { return model_.sliceTime(slice); }
  /// Whether robot takes part at slice (P_pose: the crane does not).
  bool present(int slice, int robot) const { return model_.present(slice, robot); }
  /// Offset of q(slice, robot) in x, or -1 when fixed (the start) or absent.
  int qOffset(int slice, int robot) const { return model_.qOffset(slice, robot); }
  int numGrasps() const { return model_.numGrasps(); }
  const GraspInfo& grasp(int g) const { return model_.grasp(g); }
  int graspOffset(int g) const { return model_.graspOffset(g); }
  /// Mode of scheduled part i (index into schedule()) at slice, and its grasp when held (-1).
  PartMode partMode(int slice, int i) const { return model_.partMode(slice, i); }
  int partGrasp(int slice, int i) const { return model_.partGrasp(slice, i); }
  /// Index into schedule() of a design part, or -1.
  int scheduleIndex(int part) const { return model_.scheduleIndex(part); }

  // --- state a solve changes --------------------------------------------------------------
  /// Fixes every grasp variable at its value in x (bounds lower = upper), e.g. to re-plan motions
  /// for decided grasps; touch is then constant. The pattern does not change.
  void fixGrasps(const Eigen::VectorXd& x);
  /// Sets the nominal rotation R0 of grasp g (the pattern does not change).
  void setGraspNominal(int g, const Mat3& R0) { grasp_R0_[g] = R0; }
  const Mat3& graspNominal(int g) const { return grasp_R0_[g]; }
  /// Moves every grasp's rotation into its nominal: R0 <- R0 exp(w), w <- 0 in x (same poses).
  void recentreGrasps(Eigen::VectorXd& x);

  // --- reading a point --------------------------------------------------------------------
  /// q of robot at slice (the start for fixed slices).
  Eigen::VectorXd configuration(const Eigen::VectorXd& x, int slice, int robot) const {
    return model_.configuration(x, slice, robot);
  }
  /// Writes q of robot at slice into x (no-op for fixed slices).
  void setConfiguration(Eigen::VectorXd& x, int slice, int robot, const Eigen::VectorXd& q) const {
    model_.setConfiguration(x, slice, robot, q);
  }
  /// X_HP of grasp g at x.
  Pose graspPose(const Eigen::VectorXd& x, int g) const;
  /// Writes grasp g = X_HP into x with w relative to the current nominal (R0 unchanged).
  void setGraspPose(Eigen::VectorXd& x, int g, const Pose& X_HP) const;
  /// World pose of scheduled part i at slice under the modes (stock, held, placed).
  Pose partPose(const Eigen::VectorXd& x, int slice, int i) const;

  /// One constraint's violation at x, for reports.
  struct Violation {
    std::string name;  ///< e.g. "collision mobile @slice 3 (arm vs P120 (placed))"
    double value = 0;  ///< max |h| or max(0, g) over its rows
  };
  /// The constraints violated by more than tolerance at x, worst first.
  std::vector<Violation> violations(const Eigen::VectorXd& x, double tolerance);

  /// Where one objective's rows sit, for per-feature tests and diagnostics.
  using ObjectiveRows = KomoModel::ObjectiveRows;
  std::vector<ObjectiveRows> objectiveRows() const { return model_.objectiveRows(); }
  /// Number of objectives (features instantiated over time), for diagnostics.
  int numObjectives() const { return model_.numObjectives(); }

 private:
  KomoModel model_;
  // Problem state, changed between solves on purpose. The nominal rotations R0 are the chart of
  // the grasp variables (x holds w in R_HP = R0 exp(w)): the initialisation sets them and
  // recentreGrasps moves them between restarts, so they give x its meaning and change an
  // evaluation's result (not scratch), yet no pattern or objective depends on them (not
  // structure). fixGrasps narrows the bounds, which start as the model's.
  std::vector<Mat3> grasp_R0_;
  NlpBounds bounds_;
  KomoWorkspace workspace_;
};

}  // namespace baustelle::komo
