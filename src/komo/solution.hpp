#pragma once
// A bound's solution: per robot a time-stamped joint trajectory (the slices), the grasps X_HP of
// every stable mode with their intervals, and the skeleton with the slice at which each action
// ends. Serialised as JSON for the CLI and the plan file.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "komo/problem.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"

namespace baustelle::komo {

struct Solution {
  ProblemKind kind = ProblemKind::kSequence;
  Skeleton skeleton;
  /// Per slice: time in s. P_seq/P_full: slice 0 is the start; P_pose: one slice per place action
  /// (the slices are not a path).
  std::vector<double> times;
  /// Per robot, per slice: q (empty for a robot that takes no part, the crane in P_pose).
  std::array<std::vector<Eigen::VectorXd>, kNumRobots> q;
  std::array<std::vector<std::string>, kNumRobots> joint_names;
  /// A stable mode: part (design index) attached to robot's tool frame H with X_HP from slice
  /// `begin` (the attaching switch) to slice `end` (the releasing switch), both inclusive.
  struct Grasp {
    int part = -1;
    int robot = kCrane;
    Pose X_HP = Pose::Identity();
    int begin = 0, end = 0;
  };
  std::vector<Grasp> grasps;
  std::vector<int> action_slices;  ///< per action: the slice where it ends (-1: not in P_pose)
  /// A straight insertion: from slice `begin` to its place the part moves from `distance` off
  /// its target along d_W (unit, the insertion cone's direction) into it.
  struct Insertion {
    int part = -1;
    Vec3 d_W = Vec3::UnitZ();
    double distance = 0;
    int begin = 0;
  };
  std::vector<Insertion> insertions;
  int slices_per_phase = 1;
  double phase_duration = 0;

  int numSlices() const { return static_cast<int>(times.size()); }
};

/// Reads the solution out of a problem at x.
Solution extractSolution(const KomoProblem& problem, const Eigen::VectorXd& x);

/// JSON form: {"bound", "skeleton": [{"action", "part"}], "action_slices", "slices_per_phase",
/// "phase_duration", "times", "robots": {"crane": {"joints", "q"}, "mobile": ...}, "grasps":
/// [{"part", "robot", "begin", "end", "p_HP", "q_HP" (w, x, y, z)}], "insertions": [{"part",
/// "direction", "distance", "begin"}]}; part ids from design.
nlohmann::json toJson(const Solution& solution, const Design& design);

}  // namespace baustelle::komo
