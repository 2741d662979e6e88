#include "komo/scene.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "plan/prop_body.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::komo {

// ---------------------------------------------------------------------------------------------
// Scene

const ConvexPolytope& Scene::polytope(int part) const {
  return *std::get<Convex>(part_shape[part]).polytope;
}

namespace {

RobotInstance makeRobot(const RobotModel& model, const Pose& X_WB, const std::string& tool,
                        const SceneOptions& options) {
  RobotInstance r;
  r.model = std::make_shared<const RobotModel>(model);
  r.X_WB = X_WB;
  r.tool_frame = model.frameIndex(tool);
  if (r.tool_frame < 0)
    throw std::invalid_argument(
        fmt::format("komo: robot '{}' has no tool frame '{}'", model.name, tool));
  // Walk up through fixed joints to the first link with a collision body.
  int link = r.tool_frame;
  while (link >= 0) {
    const auto it = std::find_if(model.bodies.begin(), model.bodies.end(),
                                 [&](const CollisionBody& b) { return b.link == link; });
    if (it != model.bodies.end()) {
      r.tool_link = link;
      r.tool_body = static_cast<int>(it - model.bodies.begin());
      break;
    }
    const int joint = model.links[link].joint;
    if (joint < 0 || model.joints[joint].type != JointType::kFixed) break;
    link = model.links[link].parent;
  }
  if (r.tool_body < 0)
    throw std::invalid_argument(
        fmt::format("komo: robot '{}': no collision body rigidly attached to tool frame '{}'",
                    model.name, tool));
  RobotData data(*r.model);
  data.X_WB = X_WB;
  forwardKinematics(*r.model, data, r.model->neutralConfiguration());
  r.X_HS_tool =
      data.X_WL[r.tool_frame].inverse() * data.X_WL[r.tool_link] * model.bodies[r.tool_body].X_LS;
  const Vec3 to_tool = -r.X_HS_tool.translation();
  r.approach_H = to_tool.norm() > 1e-9 ? Vec3(to_tool.normalized()) : Vec3(-Vec3::UnitZ());
  const int nb = static_cast<int>(model.bodies.size());
  r.is_tool_body.assign(nb, 0);
  r.ground_contact.assign(nb, 0);
  for (int b = 0; b < nb; ++b) {
    const CollisionBody& body = model.bodies[b];
    if (body.link == r.tool_link) r.is_tool_body[b] = 1;
    if (!model.links[body.link].support.empty()) r.moving_bodies.push_back(b);
    for (const std::string& name : options.ground_contact_bodies)
      if (body.name == name) r.ground_contact[b] = 1;
  }
  return r;
}

}  // namespace

bool Scene::touches(int a, int b) const {
  if (b == Interface::kGround) return ground_contact[a] != 0;
  return std::binary_search(contacts[a].begin(), contacts[a].end(), b);
}

Scene makeScene(const Design& design, const RobotModel& crane, const RobotModel& mobile,
                const SiteLayout& layout, std::span<const int> placed, std::span<const int> active,
                const SceneOptions& options, std::span<const SceneProp> props) {
  const int n = design.size();
  if (static_cast<int>(layout.X_WP_stock.size()) != n)
    throw std::invalid_argument("komo: the site layout was computed for another design");
  if (!(options.part_scale > 0.0)) throw std::invalid_argument("komo: part_scale must be positive");
  Scene s;
  s.design = &design;
  s.part_scale = options.part_scale;
  s.robots[kCrane] = makeRobot(withJointLimits(crane, layout.crane_q_lower, layout.crane_q_upper),
                               layout.crane_X_WB, options.crane_tool, options);
  s.robots[kMobile] =
      makeRobot(withJointLimits(mobile, layout.mobile_q_lower, layout.mobile_q_upper),
                layout.mobile_X_WB, options.mobile_tool, options);
  s.mobile_area = layout.mobile_area;
  s.crane_reach = layout.crane_reach;

  s.part_shape.reserve(n);
  for (const Part& part : design.parts) {
    const Vec3 c = volumeCentroid(part.geometry);
    s.p_PCentroid.push_back(c);
    s.part_shape.push_back(scaledPartShape(part, options.part_scale));
    s.X_WP_target.push_back(part.X_WP);
  }
  s.X_WP_stock = layout.X_WP_stock;
  s.placed.assign(n, 0);
  std::vector<char> is_active(n, 0);
  for (const int p : placed) {
    if (p < 0 || p >= n) throw std::invalid_argument(fmt::format("komo: bad placed part {}", p));
    s.placed[p] = 1;
  }
  for (const int p : active) {
    if (p < 0 || p >= n) throw std::invalid_argument(fmt::format("komo: bad active part {}", p));
    if (s.placed[p])
      throw std::invalid_argument(
          fmt::format("komo: part {} is both placed and to be placed", design.parts[p].id));
    if (!is_active[p]) s.active_parts.push_back(p);
    is_active[p] = 1;
  }

  s.contacts.assign(n, {});
  s.ground_contact.assign(n, 0);
  for (const Interface& f : design.interfaces) {
    if (f.b == Interface::kGround) {
      s.ground_contact[f.a] = 1;
      continue;
    }
    s.contacts[f.a].push_back(f.b);
    s.contacts[f.b].push_back(f.a);
  }
  for (std::vector<int>& c : s.contacts) {
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }
  s.insertion.resize(n);
  std::vector<char> built = s.placed;
  for (const int p : s.active_parts) {
    s.insertion[p] = insertionOf(design, p, built);
    built[p] = 1;
  }

  for (int p = 0; p < n; ++p) {
    if (is_active[p]) continue;
    StaticObject o;
    o.shape = s.part_shape[p];
    o.X_WS = s.placed[p] ? s.X_WP_target[p] : s.X_WP_stock[p];
    o.box = boundingBox(o.shape, o.X_WS);
    o.part = p;
    o.name = design.parts[p].id + (s.placed[p] ? " (placed)" : " (stock)");
    s.statics.push_back(std::move(o));
  }
  // Bodies on a robot's root link never move: they belong to the static world.
  for (int r = 0; r < kNumRobots; ++r) {
    const RobotModel& model = s.model(r);
    RobotData data(model);
    data.X_WB = s.robots[r].X_WB;
    forwardKinematics(model, data, model.neutralConfiguration());
    computeCollisionPoses(model, data);
    for (std::size_t b = 0; b < model.bodies.size(); ++b) {
      if (!model.links[model.bodies[b].link].support.empty()) continue;
      StaticObject o;
      o.shape = model.bodies[b].shape;
      o.X_WS = data.X_WS[b];
      o.box = boundingBox(o.shape, o.X_WS);
      o.robot = r;
      o.name = std::string(robotName(r)) + " " + model.bodies[b].name;
      s.statics.push_back(std::move(o));
    }
  }
  for (const SceneProp& prop : props) {
    if (prop.part < 0 || prop.part >= n)
      throw std::invalid_argument(
          fmt::format("komo: prop {} under bad part {}", prop.id, prop.part));
    const std::optional<plan::PropBody> body =
        plan::propBody(prop.top_W, options.prop_radius, &design.parts[prop.part]);
    if (!body) continue;
    StaticObject o;
    o.shape = body->shape;
    o.X_WS = body->X_WS;
    o.box = boundingBox(o.shape, o.X_WS);
    o.prop = true;
    o.name = fmt::format("prop {} (under {})", prop.id, design.parts[prop.part].id);
    s.statics.push_back(std::move(o));
  }
  for (int i = 0; i < static_cast<int>(s.statics.size()); ++i) {
    const StaticObject& o = s.statics[i];
    const int owner = o.part >= 0 ? o.part : o.prop ? kPropOwner : robotOwner(o.robot);
    s.collision.add(CollisionObject{o.shape, o.X_WS, owner, i});
  }
  for (int r = 0; r < kNumRobots; ++r) s.allowed.allowOwners(robotOwner(r), robotOwner(r));
  return s;
}

bool retreatsAlongLine(const Scene& scene, const StartState& start, double distance) {
  if (!start.mobile_released || start.release_direction.squaredNorm() == 0) return false;
  const RobotInstance& mobile = scene.robots[kMobile];
  RobotData data(scene.model(kMobile));
  data.X_WB = mobile.X_WB;
  forwardKinematics(scene.model(kMobile), data, start.q_mobile);
  const Vec3 back_W = -(data.X_WL[mobile.tool_frame].linear() * mobile.approach_H);
  if (start.release_direction.dot(back_W) < 0) return false;
  computeCollisionPoses(scene.model(kMobile), data);
  for (const int b : mobile.moving_bodies) {
    if (!mobile.is_tool_body[b]) continue;
    const Shape& shape = scene.model(kMobile).bodies[b].shape;
    Pose X_out = data.X_WS[b];
    X_out.translation() += distance * start.release_direction;
    for (const StaticObject& o : scene.statics) {
      if (o.part < 0) continue;
      const double after = signedDistance(shape, X_out, o.shape, o.X_WS).distance;
      if (after >= 0) continue;
      if (after < std::min(0.0, signedDistance(shape, data.X_WS[b], o.shape, o.X_WS).distance))
        return false;
    }
  }
  return true;
}

StartState siteStartState(const SiteLayout& layout) {
  return StartState{layout.crane_q_start, layout.mobile_q_start};
}

SignedDistance groundDistance(const Shape& shape, const Pose& X_WS) {
  const Mat3& R = X_WS.linear();
  const Vec3 down_S = R.transpose() * Vec3(0, 0, -1);  // -z in the shape frame
  Vec3 p_S = Vec3::Zero();
  double extra = 0.0;  // radius to subtract below the support point of the core
  switch (shape.index()) {
    case 0:
      extra = std::get<Sphere>(shape).radius;
      break;
    case 1: {
      const Vec3 h = 0.5 * std::get<Box>(shape).size;
      p_S = Vec3(down_S.x() >= 0 ? h.x() : -h.x(), down_S.y() >= 0 ? h.y() : -h.y(),
                 down_S.z() >= 0 ? h.z() : -h.z());
      break;
    }
    case 2: {
      const Capsule& cap = std::get<Capsule>(shape);
      p_S = Vec3(0, 0, down_S.z() >= 0 ? 0.5 * cap.length : -0.5 * cap.length);
      extra = cap.radius;
      break;
    }
    case 3: {
      const Cylinder& cyl = std::get<Cylinder>(shape);
      const double s = std::hypot(down_S.x(), down_S.y());
      p_S.z() = down_S.z() >= 0 ? 0.5 * cyl.length : -0.5 * cyl.length;
      if (s > 1e-12) p_S.head<2>() = cyl.radius * down_S.head<2>() / s;
      break;
    }
    case 4: {
      const ConvexPolytope& poly = *std::get<Convex>(shape).polytope;
      double best = std::numeric_limits<double>::infinity();
      for (const Vec3& v : poly.vertices) {
        const double z = R.row(2).dot(v);
        if (z < best) {
          best = z;
          p_S = v;
        }
      }
      break;
    }
  }
  SignedDistance d;
  d.p_Wa = X_WS * p_S - Vec3(0, 0, extra);
  d.p_Wb = Vec3(d.p_Wa.x(), d.p_Wa.y(), 0.0);
  d.distance = d.p_Wa.z();
  d.normal_W = Vec3(0, 0, -1);
  return d;
}

}  // namespace baustelle::komo
