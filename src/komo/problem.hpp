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

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "komo/scene.hpp"
#include "komo/skeleton.hpp"
#include "optim/nlp.hpp"
#include "robot/data.hpp"

namespace baustelle::komo {

/// Which NLP a problem is (DESIGN.md 4): P_pose's place slices, P_seq's switch configurations or
/// P_full's n_t slices per phase (P_RRT's paths and its smoothing live on P_full's grid). Which
/// bound produced a result is a BoundKind (komo/bound.hpp).
enum class ProblemKind { kPose, kSequence, kFull };
/// "pose", "seq", "full".
const char* problemName(ProblemKind kind);

/// Weights, margins and discretisation of the KOMO problems. Distances in m.
struct KomoOptions {
  int slices_per_phase = 20;     ///< n_t of P_full (P_seq always uses 1)
  double phase_duration = 4.0;   ///< s, duration T of every phase (sets the time stamps)
  double robot_margin = 0.1;     ///< robot bodies keep this from everything else
  double part_margin = 0.1;      ///< held parts keep this from the static world and each other
  double lift_margin = 0.3;      ///< postLift: lowest point of the part above the ground
  double handover_margin = 0.2;  ///< preHandover: lowest point above the target's top
  double step_weight = 0.1;      ///< P_seq cost weight of q(t) - q(t-1)
  /// P_full cost weight of the second difference, scaled by n_t^1.5 so that a phase's cost is
  /// comparable to P_seq's step cost for the same motion.
  double acceleration_weight = 0.1;
  double pose_weight = 0.1;      ///< P_pose cost weight of q_mobile - q_mobile(start)
  bool velocity_limits = false;  ///< P_full: enforce the models' joint velocity limits
  /// P_full: two slices before a robot attaches a part and one slice after it releases it, its
  /// tool stands this far back from the grasp along its approach axis (pre-grasp and retreat
  /// poses, m), so the final approach and the retreat are straight; 0 disables them.
  double approach_distance = 0.15;
  /// The crane's touch is a face contact (its tool frame on the part's top face in the stock,
  /// its z axis along the face normal, at least this far inside the face's edges, m): a hook
  /// lifts from above. The mobile robot's touch is the signed distance (file comment).
  double crane_face_inset = 0.05;
  /// P_full: collision samples per slice interval (joints interpolated linearly between slices,
  /// as the re-check does): 1 = at the slices only, 2 = also halfway, 3 = at thirds, ... More
  /// samples leave fewer corners for a fast motion to cut between slices; cost grows linearly.
  int collision_substeps = 2;
  /// P_full: the same for the cross group (robot vs robot, held parts vs robots), which is cheap
  /// and meets the fastest relative motions (the crane's hook sweeps metres per slice).
  int cross_substeps = 4;
};

/// The mode of a skeleton part at one slice.
enum class PartMode { kStock, kHeldByCrane, kHeldByMobile, kPlaced };

/// A grasp variable: part, holder robot and its nominal rotation.
struct GraspInfo {
  int part = -1;
  int robot = kCrane;
  Mat3 R0 = Mat3::Identity();
};

/// The KOMO NLP (file comment). Keeps references to the scene (which must outlive it).
class KomoProblem final : public NlpProblem {
 public:
  KomoProblem(const Scene& scene, const Skeleton& skeleton, const StartState& start,
              ProblemKind kind, const KomoOptions& options = {});

  const NlpStructure& structure() const override { return structure_; }
  NlpBounds bounds() const override { return bounds_; }
  void evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) override;

  // --- layout -----------------------------------------------------------------------------
  ProblemKind kind() const { return kind_; }
  const Scene& scene() const { return scene_; }
  const Skeleton& skeleton() const { return skeleton_; }
  const StartState& start() const { return start_; }
  const KomoOptions& options() const { return options_; }
  const std::vector<PartSchedule>& schedule() const { return schedule_; }
  /// Slices are 0..numSlices()-1; for P_seq/P_full slice 0 is the fixed start.
  int numSlices() const { return static_cast<int>(slices_.size()); }
  /// Slice at which action k ends (P_pose: the slice of a place action, else -1).
  int actionSlice(int k) const { return action_slice_[k]; }
  /// Time stamp of a slice in s.
  double sliceTime(int slice) const { return slices_[slice].time; }
  /// Whether robot takes part at slice (P_pose: the crane does not).
  bool present(int slice, int robot) const { return slices_[slice].present[robot]; }
  /// Offset of q(slice, robot) in x, or -1 when fixed (the start) or absent.
  int qOffset(int slice, int robot) const { return slices_[slice].q_offset[robot]; }
  int numGrasps() const { return static_cast<int>(grasps_.size()); }
  const GraspInfo& grasp(int g) const { return grasps_[g]; }
  int graspOffset(int g) const { return grasp_offset_ + 6 * g; }
  /// Mode of scheduled part i (index into schedule()) at slice, and its grasp when held (-1).
  PartMode partMode(int slice, int i) const { return slices_[slice].mode[i]; }
  int partGrasp(int slice, int i) const { return slices_[slice].grasp[i]; }
  /// Index into schedule() of a design part, or -1.
  int scheduleIndex(int part) const;

  /// Fixes every grasp variable at its value in x (bounds lower = upper), e.g. to re-plan motions
  /// for decided grasps; touch is then constant. The pattern does not change.
  void fixGrasps(const Eigen::VectorXd& x);
  /// Sets the nominal rotation R0 of grasp g (the pattern does not change).
  void setGraspNominal(int g, const Mat3& R0) { grasps_[g].R0 = R0; }
  /// Moves every grasp's rotation into its nominal: R0 <- R0 exp(w), w <- 0 in x (same poses).
  void recentreGrasps(Eigen::VectorXd& x);

  // --- reading a point --------------------------------------------------------------------
  /// q of robot at slice (the start for fixed slices).
  Eigen::VectorXd configuration(const Eigen::VectorXd& x, int slice, int robot) const;
  /// Writes q of robot at slice into x (no-op for fixed slices).
  void setConfiguration(Eigen::VectorXd& x, int slice, int robot, const Eigen::VectorXd& q) const;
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
  struct ObjectiveRows {
    std::string name;
    int block = 0;  ///< 0 residuals, 1 equalities, 2 inequalities
    int row0 = 0, rows = 0;
  };
  std::vector<ObjectiveRows> objectiveRows() const;
  /// Number of objectives (features instantiated over time), for diagnostics.
  int numObjectives() const { return static_cast<int>(objectives_.size()); }

 private:
  enum class Type {
    kCostStep,
    kCostAcceleration,
    kCostPose,
    kTouch,
    kTouchFace,
    kTouchFaceInside,
    kPoseEquality,
    kZeroVelocity,
    kAbove,
    kFootprint,
    kCollisionStatic,  ///< robot (robot) or held part (held >= 0) vs the static world
    kCollisionCross,
    kVelocityLimit,
  };
  enum class Block { kResidual, kEquality, kInequality };
  struct ColBlock {
    int offset = 0;  ///< first column in x
    int size = 0;
  };
  /// One side of a pose equality: a held part (grasp >= 0), a robot's tool frame (tool_robot
  /// >= 0, no grasp) or a fixed pose.
  struct PoseSide {
    int grasp = -1;
    int tool_robot = -1;
    Vec3 offset_H = Vec3::Zero();  ///< held part (tool) shifted by this in H (approach poses)
    Pose X_W = Pose::Identity();
  };
  struct Objective {
    Type type = Type::kCostStep;
    Block block = Block::kResidual;
    std::string name;
    int slice = 0, robot = 0, grasp = -1, sched = -1;
    int sub = 0;  ///< collisions at substep sub of the interval (slice, slice + 1); 0 = at slice
    int rows = 0, row0 = 0, value0 = 0;
    std::vector<ColBlock> cols;
    int num_cols = 0;
    /// Diagonal features (costs and velocities on q): row r depends only on column
    /// r / (rows / size) of each block, so the pattern holds one entry per row and block.
    bool diagonal = false;
    double weight = 1.0, margin = 0.0, z_ref = 0.0;
    PoseSide lhs, rhs;
    std::vector<Eigen::Vector3d> halfplanes;  ///< (a_x, a_y, b): a . p_xy <= b
    /// Face contact (crane touch), in P: outward normal, centroid, in-plane outward edge normals
    /// m_k with offsets m_k . v_k minus the inset.
    Vec3 face_n = Vec3::UnitZ(), face_c = Vec3::Zero();
    std::vector<Vec3> edge_m;
    std::vector<double> edge_b;
    Eigen::MatrixXd J;      ///< rows x num_cols scratch
    Eigen::VectorXd value;  ///< rows scratch
    std::string worst;      ///< worst pair (collisions, when diagnosing)
  };
  struct SliceInfo {
    double time = 0;
    std::array<bool, kNumRobots> present{{false, false}};
    std::array<int, kNumRobots> q_offset{{-1, -1}};
    std::vector<PartMode> mode;  ///< per scheduled part
    std::vector<int> grasp;      ///< per scheduled part, -1 unless held
    /// Per scheduled part: relaxation of (tool of robot r, part): 0 normal, 1 margin 0, 2 skip.
    std::vector<std::array<char, kNumRobots>> tool_rule;
    std::vector<char> ground_skip;  ///< per scheduled part, vs the ground: as tool_rule
    std::vector<char> near_target;  ///< per scheduled part: held at its target (margin 0)
  };
  /// What a world point moves with, for its Jacobian.
  struct Carrier {
    int robot = -1;  ///< robot whose q moves it (-1: static)
    int frame = -1;  ///< link/frame of that robot the point is fixed to
    int grasp = -1;  ///< grasp variable (held parts)
    int slice = 0;
    int sub = 0;                   ///< at substep sub of (slice, slice + 1); 0 = at the slice
    Vec3 offset_H = Vec3::Zero();  ///< grasp position offset in H (approach poses)
  };
  struct GraspState {
    Vec3 p_HP = Vec3::Zero();
    Mat3 R_HP = Mat3::Identity();
    Mat3 Jr = Mat3::Identity();
  };

  void buildSlices();
  void buildObjectives();
  Objective& add(Type type, Block block, std::string name, int rows);
  void addCols(Objective& o, int offset, int size);
  void addSliceCols(Objective& o, int slice, int robot);
  void addGraspCols(Objective& o, int g);
  void finalise();

  void computeKinematics(const Eigen::VectorXd& x);
  void evaluateObjective(Objective& o, const Eigen::VectorXd& x);
  void evalStep(Objective& o, const Eigen::VectorXd& x);
  void evalAcceleration(Objective& o, const Eigen::VectorXd& x);
  void evalPoseCost(Objective& o, const Eigen::VectorXd& x);
  void evalTouch(Objective& o);
  void evalTouchFace(Objective& o);
  void evalTouchFaceInside(Objective& o);
  void evalPoseEquality(Objective& o);
  void evalZeroVelocity(Objective& o, const Eigen::VectorXd& x);
  void evalAbove(Objective& o);
  void evalFootprint(Objective& o);
  void evalCollisionStatic(Objective& o);
  void evalCollisionCross(Objective& o);
  void evalVelocityLimit(Objective& o, const Eigen::VectorXd& x);

  int localCol(const Objective& o, int offset) const;
  /// J(row0..row0+C.rows()) += C * d(p_W)/dx for a point carried by c.
  using Coeff = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor, 6, 3>;
  void addPointJacobian(Objective& o, int row0, const Coeff& C, const Carrier& c, const Vec3& p_W);
  /// J(row0..) += C * d(phi)/dx, phi the world rotation increment of carrier c's frame.
  void addRotationJacobian(Objective& o, int row0, const Coeff& C, const Carrier& c);
  /// World pose of the part of grasp g held at slice (FK of its holder times X_HP).
  Pose graspWorldPose(int slice, int g, int sub = 0, const Vec3& offset_H = Vec3::Zero()) const;
  Carrier graspCarrier(int slice, int g, int sub = 0) const;
  const RobotData& dataAt(int robot, int slice, int sub) const {
    return sub == 0 ? data_[robot][slice] : data_sub_[robot][slice * (substeps_ - 1) + sub - 1];
  }
  /// Margin factor of (tool of robot, scheduled part) at a slice or substep: 1 normal, 0 contact
  /// allowed, < 0 skipped (held); and of (held part, ground).
  double toolFactor(int slice, int sub, int sched, int robot) const;
  /// 0 at a slice where held part sched is at its target, 1 otherwise (blended in between).
  /// Margin factor from the rules of the slices around a sample (problem.cpp).
  double blendedFactor(char rule_a, char rule_b, int sub) const;
  /// min over the scheduled parts of targetFactor: the gripper's margin factor.
  double mobileToolTargetFactor(int slice, int sub) const;
  double targetFactor(int slice, int sub, int sched) const;
  double groundFactor(int slice, int sub, int sched) const;
  Eigen::Ref<const Eigen::VectorXd> q(const Eigen::VectorXd& x, int slice, int robot) const;
  /// Accumulates (margin - d) and the gradient for one pair if d < margin.
  void accumulatePair(Objective& o, double& g, const SignedDistance& d, double margin,
                      const Carrier& a, const Carrier& b, const std::string* name_a,
                      const std::string* name_b, double& worst);
  Carrier heldCarrier(int slice, int sched, int sub = 0) const;
  bool staticPartAt(int slice, int sched, Pose& X_WP) const;

  const Scene& scene_;
  Skeleton skeleton_;
  StartState start_;
  ProblemKind kind_;
  KomoOptions options_;
  std::vector<PartSchedule> schedule_;
  std::vector<int> action_slice_;
  std::vector<SliceInfo> slices_;
  std::vector<GraspInfo> grasps_;
  std::vector<int> grasp_of_action_;  ///< P_pose: grasp of each place action
  int grasp_offset_ = 0;
  std::vector<Objective> objectives_;
  NlpStructure structure_;
  NlpBounds bounds_;

  // Workspace, sized once.
  std::array<std::vector<RobotData>, kNumRobots> data_;      ///< per robot, per slice
  std::array<std::vector<RobotData>, kNumRobots> data_sub_;  ///< per robot, per substep
  int substeps_ = 1;  ///< kinematic samples per slice interval (lcm of the two below)
  int static_substeps_ = 1, cross_substeps_ = 1;
  Eigen::VectorXd q_sub_;
  std::vector<GraspState> grasp_state_;
  std::vector<std::vector<Aabb>> body_box_;  ///< per robot, per body (current slice)
  std::array<CollisionObject, 1> moving_;    ///< the one moving shape of a static-world query
  CollisionWorkspace collision_workspace_;
  std::vector<CollisionPair> pairs_;
  std::array<Eigen::MatrixXd, kNumRobots> Jp_, J6_;  ///< per robot 3 x nq, 6 x nq scratch
  bool diagnose_ = false;
  std::vector<std::vector<std::string>> body_names_;  ///< per robot per body "crane hook"
  std::vector<std::string> part_names_;               ///< per scheduled part
  std::string ground_name_ = "ground";
};

}  // namespace baustelle::komo
