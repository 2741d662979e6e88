#include "verify/frames.hpp"

#include <ostream>
#include <stdexcept>

#include "robot/data.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::verify {

namespace {

nlohmann::json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json shapeJson(const std::string& name, const std::string& owner, const Shape& shape) {
  nlohmann::json j = {{"name", name}, {"owner", owner}, {"type", shapeKind(shape)}};
  if (const auto* s = std::get_if<Sphere>(&shape)) {
    j["radius"] = s->radius;
  } else if (const auto* b = std::get_if<Box>(&shape)) {
    j["size"] = vec(b->size);
  } else if (const auto* c = std::get_if<Capsule>(&shape)) {
    j["radius"] = c->radius;
    j["length"] = c->length;
  } else if (const auto* c = std::get_if<Cylinder>(&shape)) {
    j["radius"] = c->radius;
    j["length"] = c->length;
  } else {
    // A non-convex part is its exact surface ("mesh", with faces), not its hull.
    const Convex& convex = std::get<Convex>(shape);
    nlohmann::json vertices = nlohmann::json::array();
    for (const Vec3& v : convex.pieces ? convex.pieces->mesh.vertices : convex.polytope->vertices)
      vertices.push_back(vec(v));
    j["vertices"] = std::move(vertices);
    if (convex.pieces) {
      j["type"] = "mesh";
      j["faces"] = convex.pieces->mesh.faces;
    }
  }
  return j;
}

}  // namespace

namespace {

// Calls visit(i, poses, listed) for every exported sample i: the world pose of every shape (in
// the order of frameShapes) and whether it is listed (false: only_moving and unchanged).
template <class Visit>
void forEachFrame(const PlanContext& c, const FramesOptions& options, Visit&& visit) {
  if (options.stride < 1) throw std::invalid_argument("exportFrames: stride must be >= 1");
  const int ns = c.numSamples();
  const int n = c.numParts();
  // Samples to export: every stride-th, the switches (subgoal ends, grasp ends, placements),
  // the last.
  std::vector<char> keep(ns, 0);
  for (int i = 0; i < ns; i += options.stride) keep[i] = 1;
  keep[ns - 1] = 1;
  auto mark = [&](int i) {
    if (i >= 0 && i < ns) keep[i] = 1;
  };
  for (const PlanSubgoal& s : c.subgoals) {
    mark(s.begin);
    mark(s.end);
  }
  for (const PlanGrasp& g : c.grasps) {
    mark(g.begin);
    mark(g.end);
  }
  for (const PlanPlacement& pl : c.placements) mark(pl.sample);

  std::vector<int> placed_at(n, ns);  // sample of the (first) placement
  for (const PlanPlacement& pl : c.placements)
    if (pl.sample >= 0) placed_at[pl.part] = std::min(placed_at[pl.part], pl.sample);
  std::vector<std::vector<const PlanGrasp*>> grasps(n);
  for (const PlanGrasp& g : c.grasps)
    if (g.begin >= 0 && g.end >= 0) grasps[g.part].push_back(&g);

  std::array<RobotData, kNumRobots> data = {RobotData(c.robots[0].model),
                                            RobotData(c.robots[1].model)};
  std::vector<Pose> poses, previous;
  std::vector<char> listed;
  for (int i = 0; i < ns; ++i) {
    if (!keep[i]) continue;
    poses.clear();
    for (int r = 0; r < kNumRobots; ++r) {
      data[r].X_WB = c.robots[r].X_WB;
      forwardKinematics(c.robots[r].model, data[r], c.q[r][i]);
      computeCollisionPoses(c.robots[r].model, data[r]);
      for (const Pose& X : data[r].X_WS) poses.push_back(X);
    }
    for (int p = 0; p < n; ++p) {
      const PlanGrasp* holder = nullptr;
      for (const PlanGrasp* g : grasps[p])
        if (g->begin <= i && i <= g->end) holder = g;  // the later one at a handover
      Pose X = c.X_WP_stock[p];
      if (holder != nullptr) {
        X = framePose(data[holder->robot], c.robots[holder->robot].tool_frame) * holder->X_HP;
      } else if (i >= placed_at[p] || !c.has_stock[p]) {
        X = c.design.parts[p].X_WP;
      }
      poses.push_back(X);
    }
    for (const PlanProp& prop : c.props) poses.push_back(prop.X_WS);
    listed.assign(poses.size(), 1);
    if (options.only_moving && !previous.empty())
      for (std::size_t k = 0; k < poses.size(); ++k)
        listed[k] = poses[k].matrix() != previous[k].matrix();
    visit(i, poses, listed);
    previous = poses;
  }
}

nlohmann::json frameShapes(const PlanContext& c) {
  nlohmann::json shapes = nlohmann::json::array();
  for (int r = 0; r < kNumRobots; ++r)
    for (const CollisionBody& b : c.robots[r].model.bodies)
      shapes.push_back(shapeJson(b.name, robotName(r), b.shape));
  for (const Part& part : c.design.parts)
    shapes.push_back(
        shapeJson(part.id, "part:" + part.id, c.part_shape[&part - c.design.parts.data()]));
  // A prop's pose never changes; when it stands is the shape's.
  for (const PlanProp& prop : c.props) {
    const std::string& id = c.plan.props[prop.record].id;
    nlohmann::json j = shapeJson(id, "prop:" + id, prop.shape);
    j["t_installed"] = prop.t_installed;
    j["t_removed"] = prop.t_removed;
    shapes.push_back(std::move(j));
  }
  return shapes;
}

}  // namespace

nlohmann::json exportFrames(const PlanContext& c, const FramesOptions& options) {
  nlohmann::json samples = nlohmann::json::array();
  forEachFrame(c, options,
               [&](int i, const std::vector<Pose>& poses, const std::vector<char>& listed) {
                 nlohmann::json out = nlohmann::json::array();
                 for (std::size_t k = 0; k < poses.size(); ++k)
                   out.push_back(listed[k] ? nlohmann::json(plan::toRecord(poses[k]))
                                           : nlohmann::json(nullptr));
                 samples.push_back({{"t", c.t[i]}, {"poses", std::move(out)}});
               });
  return {{"format", "baustelle-frames"},
          {"version", 1},
          {"design", c.design.name},
          {"shapes", frameShapes(c)},
          {"samples", std::move(samples)}};
}

void writeFrames(const PlanContext& c, const FramesOptions& options, std::ostream& out) {
  const nlohmann::json head = {{"format", "baustelle-frames"},
                               {"version", 1},
                               {"design", c.design.name},
                               {"shapes", frameShapes(c)}};
  std::string text = head.dump();
  text.pop_back();  // the closing brace
  out << text << ",\"samples\":[\n";
  bool first = true;
  std::string line;
  forEachFrame(c, options,
               [&](int i, const std::vector<Pose>& poses, const std::vector<char>& listed) {
                 line = first ? "" : ",\n";
                 first = false;
                 line += "{\"t\":" + nlohmann::json(c.t[i]).dump() + ",\"poses\":[";
                 for (std::size_t k = 0; k < poses.size(); ++k) {
                   if (k) line += ',';
                   line += listed[k] ? nlohmann::json(plan::toRecord(poses[k])).dump() : "null";
                 }
                 line += "]}";
                 out << line;
               });
  out << "\n]}\n";
}

}  // namespace baustelle::verify
