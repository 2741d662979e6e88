#pragma once
// Reading a plan file (docs/plan-format.md) for the independent verifier and the frames export:
// the document is read and validated by src/plan (InputError naming the file, the JSON path and
// the problem), the design is loaded or regenerated and its hash checked, the robots are loaded
// from the data directory with this module's own kinematics, and everything the checks need is
// decoded once into plain arrays (poses, times, configurations, grasps, placements, parts as
// design indices). Nothing here uses the planner or komo.
//
// Frames: W world (z up, ground z = 0), B a robot's root, H a robot's tool frame, P a part's
// design frame (parts are used scaled by site.part_scale about their volume centroid).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "geometry/shape.hpp"
#include "plan/plan.hpp"
#include "robot/model.hpp"
#include "robot/team.hpp"

namespace baustelle::verify {

/// One robot of the plan: its URDF model and what the plan says about it.
struct PlanRobot {
  RobotModel model;              ///< from the URDF in the data directory
  Pose X_WB = Pose::Identity();  ///< root pose
  int tool_frame = -1;           ///< H
  /// Collision bodies of the tool (the bodies of the tool frame's link or, through fixed joints,
  /// its nearest ancestor that has bodies): the holder's shapes at a grasp.
  std::vector<int> tool_bodies;
  Eigen::VectorXd lower, upper;  ///< the plan's limits (robots.R.lower/upper), per q entry
  /// Bodies that touch the ground by design (never checked against it): the URDF's
  /// <disable_ground_collision> links plus, for the mobile robot, mobile_base/base and
  /// mobile_mast/mast (as the planner's scene).
  std::vector<char> ground_contact;
};

/// A grasp record: part P at X_WH(q(t)) * X_HP for samples begin..end (inclusive).
struct PlanGrasp {
  int part = -1;
  int robot = kCrane;
  double t_begin = 0, t_end = 0;
  int begin = -1, end = -1;  ///< sample indices of t_begin and t_end (-1: not a sample time)
  Pose X_HP = Pose::Identity();
};

/// A placement record.
struct PlanPlacement {
  int part = -1;
  double t = 0;
  int sample = -1;  ///< sample index of t (-1: not a sample time)
  int subgoal = -1;
};

/// A subgoal's time span.
struct PlanSubgoal {
  double t_begin = 0, t_end = 0;
  int begin = -1, end = -1;  ///< sample indices (-1: not a sample time)
  std::vector<int> parts;    ///< parts it places (design indices)
};

/// A temporary prop as a solid (plan/prop_body.hpp), built from its record and the design.
struct PlanProp {
  int record = -1;  ///< index in plan.props
  int part = -1;    ///< the part it carries (-1: none of the design's; the stability check says so)
  Shape shape;      ///< a Cylinder
  Pose X_WS = Pose::Identity();
  /// It stands over the trajectory from t_installed to t_removed (-1: to the end): times in the
  /// crew's windows (docs/plan-format.md), t_removed after the trajectory's end for the props
  /// taken out after the last subgoal.
  double t_installed = 0, t_removed = -1;
};

/// Everything decoded from a plan (see the file comment). Read-only after loadPlan.
struct PlanContext {
  std::string file;  ///< the plan's path, for messages
  plan::Plan plan;   ///< the document as read
  Design design;
  RobotModel crane, mobile;                  ///< the URDF models (also in robots[r].model)
  std::array<PlanRobot, kNumRobots> robots;  ///< kCrane, kMobile
  bool complete = false;
  double part_scale = 1;
  std::vector<Shape> part_shape;    ///< per part: Convex, scaled about its centroid, in P
  std::vector<double> part_radius;  ///< per part: max distance of a scaled vertex from P's origin
  std::vector<Pose> X_WP_stock;     ///< per part
  std::vector<char> has_stock;      ///< per part: listed in site.stock
  std::vector<double> t;            ///< trajectory times
  std::array<std::vector<Eigen::VectorXd>, kNumRobots> q;  ///< per robot, per sample
  std::vector<PlanSubgoal> subgoals;
  std::vector<PlanGrasp> grasps;
  std::vector<PlanPlacement> placements;
  std::vector<int> unplaced;  ///< parts listed in "unplaced"
  /// The props' radius (options.prop_radius, the plan's claim; stability::PropOptions' default
  /// for a plan without it) and the props with a solid (a head above the clearance).
  double prop_radius = 0;
  std::vector<PlanProp> props;
  int numSamples() const { return static_cast<int>(t.size()); }
  int numParts() const { return design.size(); }
  /// Indices of placements in time order (file order for ties).
  std::vector<int> placementOrder() const;
};

/// Reads and validates the plan at plan_path, loads the design (design_override when not empty,
/// else plan.design.file, else regenerated from plan.design.origin) and refuses it when its hash
/// differs from plan.design.hash, and loads the robots' URDFs from data_dir (robots.R.urdf is
/// relative to it; the URDF's hash must match robots.R.urdf_hash). Throws InputError(file, JSON
/// path or "", problem) for every problem (also an options.prop_radius that is not a number in
/// (0, 10] m).
PlanContext loadPlan(const std::string& plan_path, const std::string& design_override,
                     const std::string& data_dir);

/// The same from a read plan; file names it in errors.
PlanContext planContext(plan::Plan plan, const std::string& file,
                        const std::string& design_override, const std::string& data_dir);

/// The same with the design in memory (a Python caller's), refused when its hash differs.
PlanContext planContext(plan::Plan plan, const std::string& file, Design design,
                        const std::string& data_dir);

/// The same from a parsed document (plan::fromJson validates it).
PlanContext planFromJson(const nlohmann::json& plan, const std::string& file,
                         const std::string& design_override, const std::string& data_dir);

}  // namespace baustelle::verify
