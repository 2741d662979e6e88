#pragma once
// The immutable geometric scene of one subgoal, shared read-only by every KOMO problem and bound
// built for it: the two robots (models, base poses, tool frames), the design's parts at part
// scale with their stock and target poses, which parts are already placed, which parts the
// subgoal moves (the active parts), and a static collision world (placed parts, stocked parts
// that the subgoal does not move, the crane's fixed mast, the temporary props standing through
// the subgoal) with a bounding-volume hierarchy over it (collision/scene.hpp). The ground (z = 0)
// is handled analytically (groundDistance).
//
// Frames: W world (z up, ground z = 0), B a robot's root, H a robot's tool (holder) frame, P a
// part frame (the design's; geometry is scaled about the part's volume centroid), S a shape frame.

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "assembly/insertion.hpp"
#include "collision/scene.hpp"
#include "design/design.hpp"
#include "geometry/distance.hpp"
#include "geometry/shape.hpp"
#include "robot/model.hpp"
#include "robot/team.hpp"
#include "site/layout.hpp"

namespace baustelle::komo {

/// Options of makeScene.
struct SceneOptions {
  /// Scale of the parts about their volume centroid (DESIGN.md 1, --part-scale). The reference
  /// paper's 0.8 here, which this module's tests are written at; the product's default (true
  /// size) is PlannerOptions::part_scale, which the planner passes on.
  double part_scale = 0.8;
  std::string crane_tool = "crane_hook";       ///< crane frame that holds parts (H)
  std::string mobile_tool = "mobile_gripper";  ///< mobile robot frame that holds parts (H)
  /// Robot collision bodies that touch the ground by design (never checked against it): the
  /// mobile base and its telescopic mast (see data/robots/mobile.urdf).
  std::vector<std::string> ground_contact_bodies = {"mobile_base/base", "mobile_mast/mast"};
  /// m: the temporary props' radius (--prop-radius; their solid is plan/prop_body.hpp's).
  double prop_radius = 0.05;
};

/// A temporary prop that stands through the subgoal (issue 14): an obstacle of the static world
/// for both robots and the held parts, whose solid stays clear of the part it carries.
struct SceneProp {
  std::string id;  ///< for messages: the plan's prop id
  int part = -1;   ///< the part it carries (design index)
  Vec3 top_W = Vec3::Zero();
};

/// One robot instance in the scene.
struct RobotInstance {
  std::shared_ptr<const RobotModel> model;  ///< with the site's joint limits
  Pose X_WB = Pose::Identity();             ///< root pose
  int tool_frame = -1;                      ///< H, the frame parts are attached to
  /// The link carrying the tool's collision shape (the tool frame or its nearest ancestor with
  /// bodies through fixed joints), and that shape's pose in H (constant).
  int tool_link = -1;
  int tool_body = -1;
  Pose X_HS_tool = Pose::Identity();
  /// Unit direction in H from the tool shape towards a held part (from the shape's centre
  /// through the tool frame's origin): the crane's hook approaches down (-z), the gripper along
  /// its axis (+x).
  Vec3 approach_H = -Vec3::UnitZ();
  /// Bodies that move with q (not on the root link), and per body of the model whether it is the
  /// tool body and whether it touches the ground by design.
  std::vector<int> moving_bodies;
  std::vector<char> is_tool_body;
  std::vector<char> ground_contact;
};

/// A fixed collision object of the static world.
struct StaticObject {
  Shape shape;
  Pose X_WS = Pose::Identity();
  Aabb box;           ///< world box of the shape
  int part = -1;      ///< design index for parts, -1 otherwise (robot bodies)
  int robot = -1;     ///< owner robot of a fixed robot body (never checked against its own robot)
  bool prop = false;  ///< a temporary prop
  std::string name;
};

/// Collision owners of the robots' bodies (parts are owned by their design index): a robot's
/// fixed bodies (the crane's mast) never collide with its own moving ones.
inline int robotOwner(int robot) { return -10 - robot; }
/// The collision owner of the temporary props.
inline constexpr int kPropOwner = -20;

/// The scene of one subgoal (see the file comment). Build with makeScene; read-only afterwards.
struct Scene {
  std::array<RobotInstance, kNumRobots> robots;
  const Design* design = nullptr;  ///< not owned; must outlive the scene
  double part_scale = 0.8;
  /// per part: scaled geometry in P (Convex; with its pieces when not convex)
  std::vector<Shape> part_shape;
  std::vector<Vec3> p_PCentroid;      ///< per part: volume centroid in P
  std::vector<Pose> X_WP_stock;       ///< per part: stock pose (site layout)
  std::vector<Pose> X_WP_target;      ///< per part: target pose (design)
  std::vector<char> placed;           ///< per part: placed before the subgoal
  std::vector<int> active_parts;      ///< parts the subgoal moves (not in the static world)
  std::vector<StaticObject> statics;  ///< the static world (see the file comment)
  /// statics[i] as collision object id i (collision/scene.hpp's AABB tree), and the contacts it
  /// allows (a robot's own bodies).
  CollisionScene collision;
  AllowedContacts allowed;
  /// Per part: the parts it touches at the targets (its interfaces, sorted), and whether it rests
  /// on the ground. Near its target a held part may touch these within the contact tolerance.
  std::vector<std::vector<int>> contacts;
  std::vector<char> ground_contact;
  /// Per active part: its insertion past the placed parts and the active parts before it
  /// (assembly/insertion.hpp); the last part of its place phase runs along -insertion.cone.d.
  std::vector<Insertion> insertion;
  Aabb mobile_area;        ///< world box the mobile robot's base may reach
  CraneReach crane_reach;  ///< for the crane's analytic inverse kinematics

  int numParts() const { return static_cast<int>(part_shape.size()); }
  /// Whether parts a and b touch at their targets (b = Interface::kGround: a rests on it).
  bool touches(int a, int b) const;
  const RobotModel& model(int robot) const { return *robots[robot].model; }
  /// Polytope of part i's scaled geometry (in P): its convex hull when the part is not convex.
  const ConvexPolytope& polytope(int part) const;
};

/// Builds the scene: robots with the layout's base poses and limits (the mobile robot's base x, y
/// narrowed to the site), parts scaled by options.part_scale, `placed` parts at their targets and
/// every other part not in `active` at its stock pose in the static world, and the props (of
/// options.prop_radius); the active parts' insertions in the order given (each after the placed
/// parts and the active ones before it). Throws std::invalid_argument for a bad part index, a
/// part both placed and active, or a missing tool frame.
Scene makeScene(const Design& design, const RobotModel& crane, const RobotModel& mobile,
                const SiteLayout& layout, std::span<const int> placed, std::span<const int> active,
                const SceneOptions& options = {}, std::span<const SceneProp> props = {});

/// The start of a subgoal: both robots' configurations at slice 0.
struct StartState {
  Eigen::VectorXd q_crane;
  Eigen::VectorXd q_mobile;
  /// The mobile robot's gripper has just released a part here (the previous subgoal placed it)
  /// and still touches it: P_full then starts with a straight retreat (KomoOptions::
  /// approach_distance back along the approach axis at slice 1), so the gripper does not cut
  /// through that part or its neighbours on the way out.
  bool mobile_released = false;
  /// When that part was inserted along a line (its cone's direction d, world frame): the
  /// retreat goes back out along d instead, the way the gripper came in with the part. Zero
  /// otherwise.
  Vec3 release_direction = Vec3::Zero();
  const Eigen::VectorXd& q(int robot) const { return robot == kCrane ? q_crane : q_mobile; }
};

/// Whether the retreat from the part the start released goes out along its insertion line
/// (StartState::release_direction) by distance: when it has one, moving the gripper along it
/// takes the gripper off the part (it does not point against the tool's backing-off
/// direction), and does not run the gripper deeper into a part of the static world (the
/// released part's neighbours, which it may overhang: the line of a part boxed in by them runs
/// a few degrees off their faces). Else the gripper backs off along its approach axis.
bool retreatsAlongLine(const Scene& scene, const StartState& start, double distance);

/// The site layout's start configurations.
StartState siteStartState(const SiteLayout& layout);

/// Signed distance of a shape at X_WS to the ground half-space z <= 0, exact: distance = height
/// of the shape's lowest point (negative below ground), p_Wa that point, p_Wb its projection on
/// z = 0, normal_W = -z (from the shape to the ground).
SignedDistance groundDistance(const Shape& shape, const Pose& X_WS);

}  // namespace baustelle::komo
