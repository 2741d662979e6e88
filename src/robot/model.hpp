#pragma once
// The robot model: an immutable kinematic tree with joint limits and collision shapes, built once
// (from URDF, robot/urdf.hpp) and shared read-only by every algorithm. Per-query state lives in
// RobotData (robot/data.hpp), as Pinocchio separates Model and Data.
//
// Conventions. Links are stored in depth-first order from the root (a parent before its
// children, siblings in the order of their joints in the URDF); link 0 is the root, whose world
// pose is RobotData::X_WB. Every link is also a frame (a frame index is a link index); tool frames
// are massless links on fixed joints. The configuration q holds one value per movable joint, in
// link order: an angle in rad for revolute and continuous joints, a displacement in m along the
// axis for prismatic joints. Continuous joints are not wrapped: q is the angle itself, FK is
// 2*pi-periodic in it, and their limits are -inf/+inf.

#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "geometry/pose.hpp"
#include "geometry/shape.hpp"

namespace baustelle {

enum class JointType { kFixed, kRevolute, kContinuous, kPrismatic };

/// A short name of the joint type as in URDF: "fixed", "revolute", "continuous", "prismatic".
const char* jointTypeName(JointType type);

/// The joint between a link and its parent. The child link frame C is X_PC = X_PJ * motion(q),
/// motion(q) a rotation by q about axis_J (revolute, continuous) or a translation q * axis_J
/// (prismatic); the axis passes through the joint frame's origin.
struct Joint {
  std::string name;
  JointType type = JointType::kFixed;
  int parent_link = -1;
  int child_link = -1;
  Pose X_PJ = Pose::Identity();  ///< joint frame J in the parent link frame P (URDF <origin>)
  Vec3 axis_J = Vec3::UnitX();   ///< unit axis in J (URDF <axis>); unused for fixed joints
  int q_index = -1;              ///< index into q; -1 for fixed joints
  double lower = 0;              ///< rad or m; -inf for continuous joints
  double upper = 0;              ///< rad or m; +inf for continuous joints
  double velocity = std::numeric_limits<double>::infinity();  ///< rad/s or m/s (URDF <limit>)
  double effort = std::numeric_limits<double>::infinity();    ///< N m or N (URDF <limit>)
};

/// A link (and frame) of the tree.
struct Link {
  std::string name;
  int parent = -1;  ///< parent link index; -1 for the root
  int joint = -1;   ///< index of the joint whose child this link is; -1 for the root
  /// Movable joints between the root and this link (indices into RobotModel::joints), root first:
  /// exactly the columns of q on which this frame's pose depends.
  std::vector<int> support;
};

/// One collision shape rigidly attached to a link.
struct CollisionBody {
  std::string name;  ///< "<link>/<collision name>" (or "<link>/<index>" when unnamed)
  int link = -1;
  Shape shape;                   ///< in its own frame S (geometry/shape.hpp conventions)
  Pose X_LS = Pose::Identity();  ///< shape frame S in the link frame L (URDF <collision><origin>)
};

/// The kinematic tree, limits and collision geometry of one robot. Build it with loadUrdf or
/// loadUrdfString (robot/urdf.hpp); treat it as read-only afterwards (share by const reference
/// or std::shared_ptr<const RobotModel>).
struct RobotModel {
  std::string name;           ///< URDF <robot name>
  std::string source;         ///< file it was loaded from, or the name given to loadUrdfString
  std::vector<Link> links;    ///< depth-first from the root (see the file comment)
  std::vector<Joint> joints;  ///< joints[k] is the parent joint of links[k + 1]
  std::vector<CollisionBody> bodies;  ///< all collision shapes, grouped by link in link order
  int nq = 0;                         ///< number of movable joints (= size of q)
  std::vector<int> q_joint;           ///< joint index of each entry of q
  Eigen::VectorXd q_lower;            ///< per q entry; -inf for continuous joints
  Eigen::VectorXd q_upper;            ///< per q entry; +inf for continuous joints
  Eigen::VectorXd velocity_limit;     ///< per q entry, rad/s or m/s
  /// Link pairs (a < b) whose shapes are never checked against each other, from the URDF's
  /// <disable_collisions link1=".." link2=".."/> (SRDF syntax), e.g. the crane's cable and jib.
  std::vector<std::pair<int, int>> disabled_link_pairs;
  /// Links whose shapes may touch or cross the ground plane z = 0, from the URDF's
  /// <disable_ground_collision link=".."/>, e.g. a base standing on it. Ascending.
  std::vector<int> ground_links;

  int numLinks() const { return static_cast<int>(links.size()); }
  /// Index of the frame (link) with this name, or -1.
  int frameIndex(std::string_view frame_name) const;
  /// Index of the joint with this name, or -1.
  int jointIndex(std::string_view joint_name) const;
  /// Name of the joint behind entry i of q.
  const std::string& qName(int i) const { return joints[q_joint[i]].name; }
  /// The configuration with every entry at the middle of its limits (0 for continuous joints).
  Eigen::VectorXd neutralConfiguration() const;
  /// True when q has nq entries, all finite and within [q_lower - tol, q_upper + tol].
  bool withinLimits(const Eigen::Ref<const Eigen::VectorXd>& q, double tol = 0) const;
};

/// True when no other link with collision shapes lies on the tree path between links a and b
/// (a parent and its child, or two links joined only through shapeless frames). Such neighbours
/// overlap at their joint by construction and are not checked for self-collision.
bool linksAdjacent(const RobotModel& model, int a, int b);

/// The pairs (i < j) of collision bodies to check for self-collision: on different links that are
/// neither adjacent (linksAdjacent) nor disabled (RobotModel::disabled_link_pairs).
std::vector<std::pair<int, int>> selfCollisionPairs(const RobotModel& model);

/// True when the shapes of link may touch the ground (RobotModel::ground_links).
bool groundContactAllowed(const RobotModel& model, int link);

/// A copy of model with the limits of q narrowed to [lower, upper] (e.g. the base x, y of a mobile
/// robot restricted to the site of one design). Each new interval must lie inside the model's own
/// limits and be non-empty; otherwise std::invalid_argument names the joint. Continuous joints may
/// be given finite limits this way.
RobotModel withJointLimits(const RobotModel& model, const Eigen::Ref<const Eigen::VectorXd>& lower,
                           const Eigen::Ref<const Eigen::VectorXd>& upper);

}  // namespace baustelle
