#pragma once
// The plan file (docs/plan-format.md, "baustelle-plan" version 1) as a typed document. The
// planner fills it; readPlan (plan_io.hpp) is the one reader, toText and PlanWriter the one
// writer. Numbers are kept as the file has them (a pose as its 7 numbers, not as a rotation
// matrix), so a plan read and written again is the same text to the last digit.
//
// What the document does not know is the design and the robot models: it names them (file,
// generator, hashes). plan_design.hpp finds a plan's design; the verifier loads the robots
// itself, so its checks stay independent of the planner's.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "geometry/pose.hpp"
#include "plan/bound_kind.hpp"
#include "robot/team.hpp"

namespace baustelle::plan {

/// The schema version this build writes and reads.
inline constexpr int kVersion = 1;
inline constexpr const char* kFormat = "baustelle-plan";

/// A pose as the file holds it: [x, y, z, qw, qx, qy, qz] (unit quaternion, w first).
using PoseRecord = std::array<double, 7>;
/// The record of X (its rotation as Eigen's quaternion of the rotation matrix).
PoseRecord toRecord(const Pose& X);
/// The pose of a record (the quaternion normalised).
Pose toPose(const PoseRecord& r);

/// Which design the plan is for.
struct DesignRef {
  std::string name;
  int parts = 0;
  std::string hash;                    ///< fnv1a64 of designToJson(design)
  std::optional<std::string> file;     ///< as given to the planner; nullopt for a generated one
  std::optional<DesignOrigin> origin;  ///< how to regenerate it, when it was generated
};

/// One robot of the team as planned for.
struct RobotRecord {
  std::string urdf;                  ///< relative to the data directory
  std::string urdf_hash;             ///< fnv1a64 of the URDF's bytes
  PoseRecord X_WB{};                 ///< root pose
  std::string tool;                  ///< tool frame H
  std::vector<std::string> joints;   ///< the order of every q
  std::vector<double> lower, upper;  ///< the limits the plan respects (continuous: -+1e30)
  bool operator==(const RobotRecord&) const = default;
};

struct StockRecord {
  std::string part;
  PoseRecord X_WP{};
  bool operator==(const StockRecord&) const = default;
};

struct SiteRecord {
  double part_scale = 1;  ///< parts are used scaled by this about their volume centroid
  std::vector<StockRecord> stock;
  bool operator==(const SiteRecord&) const = default;
};

/// The PDDL domain the plan was made with: its whole text, so that --resume continues with the
/// same logic without trusting a path (the file it came from may have changed or gone).
struct DomainRecord {
  std::string file;  ///< as given to the planner (for messages only; never read back)
  std::string hash;  ///< fnv1a64 of text
  std::string text;
  bool operator==(const DomainRecord&) const = default;
};

/// What a plan says before its first subgoal.
struct Header {
  DesignRef design;
  std::array<RobotRecord, kNumRobots> robots;
  SiteRecord site;
  /// Every planner option under its CLI name (planner/options.hpp owns the keys).
  nlohmann::json options = nlohmann::json::object();
  std::uint64_t seed = 0;
  /// nullopt in plans written before the domain was recorded (they still read, verify and
  /// export; --resume then needs --domain).
  std::optional<DomainRecord> domain;
};

/// Per bound: what the candidates of one subgoal cost it (P_pose, P_seq, P_full, P_RRT).
struct BoundAttempts {
  int calls = 0;      ///< candidates that reached the bound
  int solves = 0;     ///< NLP solves
  int restarts = 0;   ///< stochastic restarts
  int restarted = 0;  ///< calls that needed a restart
  int feasible = 0;   ///< calls that succeeded
};

/// The bounds whose attempts a subgoal records, in the file's order of keys.
inline constexpr std::array<BoundKind, 4> kGeometricBounds = {BoundKind::kPose, BoundKind::kSeq,
                                                              BoundKind::kFull, BoundKind::kRrt};

/// What the logic found for a subgoal.
struct CandidateCounts {
  std::uint64_t skeletons = 0, expansions = 0;
  int evaluated = 0;  ///< candidates tried through the geometric bounds
  bool exhausted = false;
};

/// One committed subgoal ("subgoals[i]").
struct Subgoal {
  int index = 0;
  int n_h = 1;
  std::vector<std::string> parts;  ///< ids placed, in order
  std::string skeleton;
  double t_begin = 0, t_end = 0;
  double psi = 0;
  CandidateCounts candidates;
  BoundKind bound_used = BoundKind::kFull;  ///< P_full or P_RRT: which produced the trajectory
  std::array<BoundAttempts, kNumBoundKinds> attempts{};  ///< by BoundKind (P_stab unused)
  std::vector<int> failed_horizons;
  /// Wall-clock s by BoundKind (kStab: logic and P_stab) and in all.
  std::array<double, kNumBoundKinds> seconds{};
  double total_seconds = 0;

  BoundAttempts& attemptsOf(BoundKind k) { return attempts[static_cast<int>(k)]; }
  const BoundAttempts& attemptsOf(BoundKind k) const { return attempts[static_cast<int>(k)]; }
  double& secondsOf(BoundKind k) { return seconds[static_cast<int>(k)]; }
  double secondsOf(BoundKind k) const { return seconds[static_cast<int>(k)]; }
};

/// The robots' joint trajectory over the whole run: one time grid, per robot a q per time.
struct Trajectory {
  std::vector<double> t;
  std::array<std::vector<Eigen::VectorXd>, kNumRobots> q;
  int numSamples() const { return static_cast<int>(t.size()); }
  /// Appends the samples of more (which continue this trajectory's times).
  void append(const Trajectory& more) {
    t.insert(t.end(), more.t.begin(), more.t.end());
    for (std::size_t r = 0; r < q.size(); ++r)
      q[r].insert(q[r].end(), more.q[r].begin(), more.q[r].end());
  }
};

/// Part P at X_WH(q(t)) * X_HP from t_begin to t_end (inclusive).
struct Grasp {
  std::string part;
  Robot robot = kCrane;
  double t_begin = 0, t_end = 0;
  std::array<double, 3> p_HP{};
  std::array<double, 4> q_HP{1, 0, 0, 0};  ///< w, x, y, z
  int subgoal = 0;
  Pose X_HP() const;
};

/// A straight final approach: from t_begin to the placement the part moves from `distance` off
/// its target along `direction` (unit, the part's insertion direction) into it, orientation
/// fixed.
struct InsertionRecord {
  std::array<double, 3> direction{0, 0, 1};
  double distance = 0;
  double t_begin = 0;
};

struct Placement {
  std::string part;
  double t = 0;
  int subgoal = 0;
  std::optional<InsertionRecord> insertion;  ///< none: the part approached freely
};

struct Unplaced {
  std::string part;
  std::string reason;
};

/// A temporary prop (issue 14): a vertical shore from the ground at (top.x, top.y, 0) up to
/// `top` on the underside of `part`. The crew installs it before subgoal installed_before and
/// removes it after subgoal removed_after (-1: it still stands); while it stands it carries up
/// to the plan's prop_capacity (options) straight up.
struct PropRecord {
  std::string id;  ///< "S1", "S2", ... in order of installation
  std::string part;
  int site = 0;  ///< index into stability::propSites(design, the plan's prop options)
  std::array<double, 3> top{};
  int installed_before = 0;
  int removed_after = -1;
  double t_installed = 0;  ///< the trajectory time it stands from (its subgoal's start)
  double t_removed = -1;   ///< the time it stands until (its last subgoal's end); -1 standing

  /// Whether it stands while subgoal `subgoal` is executed: installed before it and not removed
  /// after an earlier one.
  bool standsDuring(int subgoal) const {
    return installed_before <= subgoal && (removed_after < 0 || removed_after >= subgoal);
  }
};

/// A part whose bounds failed, as the planner remembers it (planner/failure_memory.hpp).
struct FailureRecord {
  std::string part;
  std::string reason;
  bool failing = false;
  int retry_at = -1;  ///< subgoal from which it ranks normally again; -1 never
  int tenure = 0;     ///< subgoals it waited after its last failure
};

/// What --resume needs beyond the subgoals.
struct PlannerState {
  int n_h = 1;
  int successes_in_row = 0;
  std::vector<FailureRecord> failures;
};

/// The reference paper's table for the run so far (planner/statistics.hpp computes it).
struct Statistics {
  int parts_placed = 0, parts_total = 0, subgoals = 0;
  int nlp_instances = 0;             ///< P_pose and P_seq calls
  double nlp_restarted_percent = 0;  ///< of them, the share that needed a restart
  int motion_problems = 0;           ///< committed subgoals
  double rrt_percent = 0;            ///< of them, the share solved by P_RRT
  std::vector<int> n_h;              ///< per subgoal
  double logic_stab_seconds = 0, pose_seconds = 0, seq_seconds = 0, rrt_full_seconds = 0,
         total_seconds = 0;
};

/// The keys after the subgoals: how the run stands.
struct Status {
  bool complete = false;
  std::vector<Unplaced> unplaced;
  PlannerState planner_state;
  Statistics statistics;
};

/// A whole plan file.
struct Plan {
  Header header;
  std::vector<Subgoal> subgoals;
  Trajectory trajectory;
  std::vector<Grasp> grasps;
  std::vector<Placement> placements;
  /// Every prop installed so far, in order of installation (empty in plans made without
  /// --stability certify, and in plans written before props existed).
  std::vector<PropRecord> props;
  Status status;
};

}  // namespace baustelle::plan
