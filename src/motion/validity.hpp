#pragma once
// The per-state validity check of one phase of a skeleton, for the sampling-based planner: the
// same path constraints as the re-check (komo/recheck.hpp), from plain forward kinematics and
// geometry::signedDistance: joint limits of the robots that move, and collisions of every moving
// robot body and every held part against the static world (placed and stocked parts, the
// crane's mast), the skeleton's parts at rest, the ground, the other robot and the other held
// parts. A pair fails when it penetrates by more than the tolerance (the switch configurations
// touch by design: tool on its part, a part on its neighbours). Robot self-pairs and the bodies
// that touch the ground by design are not checked. Unlike the re-check it stops at the first
// failing pair, and it allocates nothing after construction.
//
// The phase k (0-based) runs from switch slice k to slice k + 1 of the P_seq solution; its modes
// are those of slice k (a mode starts at its switch slice): a part is held by the crane from its
// pick to its handover, by the mobile robot from its handover to its place, with the P_seq grasps.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "komo/scene.hpp"
#include "komo/solution.hpp"
#include "robot/data.hpp"

namespace baustelle::motion {

/// Validity checker of one phase (file comment). Keeps references to scene and seq.
class PhaseValidity {
 public:
  /// phase in [0, K); seq a P_seq solution of K actions; tolerance in m (penetration allowed).
  PhaseValidity(const komo::Scene& scene, const komo::Solution& seq, int phase, double tolerance);

  /// Whether robot r moves in this phase (its switch configurations differ).
  bool moving(int robot) const { return moving_[robot]; }
  /// The fixed configuration of a robot that does not move (its switch configuration), and the
  /// configurations at the phase's ends.
  const Eigen::VectorXd& from(int robot) const { return from_[robot]; }
  const Eigen::VectorXd& to(int robot) const { return to_[robot]; }

  /// Sets the configuration (robots that do not move keep theirs) and computes the kinematics.
  void setConfiguration(const std::array<Eigen::VectorXd, kNumRobots>& q);
  /// Whether the state set last is valid (limits and collisions, file comment).
  bool valid();
  /// World positions of the points whose travel the motion resolution bounds (the tool frames'
  /// origins of the moving robots and the vertices of the parts they hold), for the state set
  /// last; out is resized once.
  void trackedPoints(std::vector<Vec3>& out) const;
  /// Largest distance (m) of robot's tracked points (its tool origin, the part it holds) from the
  /// axis of its joint behind q entry qi, for the state set last: the travel per radian.
  double trackedRadius(int robot, int qi) const;
  /// Number of tracked points.
  int numTrackedPoints() const { return num_tracked_; }
  /// The first failing pair of the last invalid state ("" if none), for diagnostics.
  const std::string& lastFailure() const { return failure_; }
  /// States checked so far.
  long checks() const { return checks_; }

 private:
  struct Thing {
    const Shape* shape = nullptr;
    Pose X = Pose::Identity();
    Aabb box;
    int robot = -1;  ///< owner: robot index for bodies, -1 - holder for held parts, -100 resting
    int body = -1;   ///< body index for robot bodies
    int held = -1;   ///< index into held_ for held parts
    bool ground_contact = false;
    bool moves = false;  ///< changes with the configuration
  };
  struct Held {
    int part = -1, robot = -1;
    Pose X_HP = Pose::Identity();
  };
  bool pairOk(const Thing& a, const Shape& shape_b, const Pose& X_b, const Aabb& box_b);
  void updateThings();

  const komo::Scene& scene_;
  double tolerance_;
  std::array<bool, kNumRobots> moving_{{false, false}};
  std::array<Eigen::VectorXd, kNumRobots> from_, to_;
  std::array<RobotData, kNumRobots> data_;
  std::vector<Held> held_;
  std::vector<Thing> things_;  ///< robot bodies and held parts
  std::vector<Thing> resting_;
  std::vector<const Shape*> resting_shapes_;
  std::vector<int> stack_;  ///< broadphase scratch
  komo::StaticObject ground_;
  int num_tracked_ = 0;
  long checks_ = 0;
  std::string failure_;
};

}  // namespace baustelle::motion
