#include "verify/plan.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "plan/plan_design.hpp"
#include "plan/plan_io.hpp"
#include "plan/prop_body.hpp"
#include "robot/kinematics.hpp"
#include "robot/urdf.hpp"
#include "stability/props.hpp"

namespace baustelle::verify {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& where,
                       const std::string& problem) {
  throw InputError(file, where, problem);
}

/// Design index of a part id the plan names.
int partIndex(const std::string& file, const Design& design, const std::string& id,
              const std::string& where) {
  const int i = design.indexOf(id);
  if (i < 0) fail(file, where, fmt::format("no part \"{}\" in design {}", id, design.name));
  return i;
}

// Sample index of time t on the grid (exact match within 1e-9 s), or -1.
int sampleAt(const std::vector<double>& t, double time, bool sorted) {
  if (!sorted) {  // reported by the verifier; a linear search here
    for (std::size_t i = 0; i < t.size(); ++i)
      if (std::abs(t[i] - time) <= 1e-9) return static_cast<int>(i);
    return -1;
  }
  const auto it = std::lower_bound(t.begin(), t.end(), time - 1e-9);
  if (it == t.end() || std::abs(*it - time) > 1e-9) return -1;
  return static_cast<int>(it - t.begin());
}

void loadRobot(const std::string& file, const plan::RobotRecord& rec, int robot,
               const std::string& data_dir, PlanRobot& out) {
  const std::string where = fmt::format("/robots/{}", robotName(robot));
  // The plan names its URDFs relative to the data directory; it may not lead out of it.
  const std::optional<std::string> below = pathBelow(rec.urdf);
  if (!below)
    fail(file, where + "/urdf",
         fmt::format("\"{}\" is not a path inside the data directory {}", abbreviated(rec.urdf),
                     data_dir));
  const std::string path = (std::filesystem::path(data_dir) / *below).string();
  const std::string text = readTextFile(path, limits::kUrdfBytes);
  if (fnv1a64(text) != rec.urdf_hash)
    fail(file, where + "/urdf_hash",
         fmt::format("{} has hash {}, the plan was made for {}", path, fnv1a64(text),
                     rec.urdf_hash));
  out.model = loadUrdfString(text, path, std::filesystem::path(path).parent_path().string());
  const RobotModel& m = out.model;
  out.X_WB = plan::toPose(rec.X_WB);
  out.tool_frame = m.frameIndex(rec.tool);
  if (out.tool_frame < 0)
    fail(file, where + "/tool", fmt::format("no frame \"{}\" in {}", rec.tool, path));
  if (static_cast<int>(rec.joints.size()) != m.nq)
    fail(file, where + "/joints",
         fmt::format("{} joints, {} has {}", rec.joints.size(), path, m.nq));
  for (int i = 0; i < m.nq; ++i)
    if (rec.joints[i] != m.qName(i))
      fail(file, fmt::format("{}/joints/{}", where, i),
           fmt::format("\"{}\", the model's joint {} is \"{}\"", rec.joints[i], i, m.qName(i)));
  out.lower = Eigen::Map<const Eigen::VectorXd>(rec.lower.data(), m.nq);
  out.upper = Eigen::Map<const Eigen::VectorXd>(rec.upper.data(), m.nq);
  for (int i = 0; i < m.nq; ++i) {
    // The plan's limits must lie inside the URDF's (continuous joints: +-1e30 stand for inf).
    const double lo = std::max(m.q_lower[i], -1e30), hi = std::min(m.q_upper[i], 1e30);
    if (out.lower[i] > out.upper[i] || out.lower[i] < lo - 1e-9 || out.upper[i] > hi + 1e-9)
      fail(file, where + "/lower",
           fmt::format("limits of {} [{}, {}] are not inside the URDF's [{}, {}]", m.qName(i),
                       out.lower[i], out.upper[i], lo, hi));
  }
  // The tool's bodies: the tool link's or its nearest ancestor's through fixed joints.
  for (int link = out.tool_frame; link >= 0 && out.tool_bodies.empty();) {
    for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b)
      if (m.bodies[b].link == link) out.tool_bodies.push_back(b);
    const int joint = m.links[link].joint;
    if (joint < 0 || m.joints[joint].type != JointType::kFixed) break;
    link = m.links[link].parent;
  }
  out.ground_contact.assign(m.bodies.size(), 0);
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
    const std::string& name = m.bodies[b].name;
    out.ground_contact[b] = groundContactAllowed(m, m.bodies[b].link) ||
                            name == "mobile_base/base" || name == "mobile_mast/mast";
  }
}

/// The plan's claim of the props' radius (read as the planner reads its options: exact type,
/// its bounds), the default for a plan that does not make one.
double propRadius(const std::string& file, const nlohmann::json& options) {
  const auto it = options.find("prop_radius");
  if (it == options.end()) return PropOptions{}.radius;
  if (!it->is_number())
    fail(file, "/options/prop_radius", fmt::format("expected a number, got {}", it->type_name()));
  const double r = it->get<double>();
  if (!(r > 0 && r <= 10))
    fail(file, "/options/prop_radius",
         fmt::format("{} is not in (0, 10] m", abbreviated(it->dump())));
  return r;
}

/// The props' solids, from their records (a head too low for a solid has none).
std::vector<PlanProp> propsOf(const plan::Plan& plan, const Design& design, double radius) {
  std::vector<PlanProp> out;
  for (std::size_t k = 0; k < plan.props.size(); ++k) {
    const plan::PropRecord& r = plan.props[k];
    PlanProp p;
    p.record = static_cast<int>(k);
    p.part = design.indexOf(r.part);
    const std::optional<plan::PropBody> body = plan::propBody(
        Vec3(r.top[0], r.top[1], r.top[2]), radius, p.part >= 0 ? &design.parts[p.part] : nullptr);
    if (!body) continue;
    p.shape = body->shape;
    p.X_WS = body->X_WS;
    p.t_installed = r.t_installed;
    p.t_removed = r.removed_after < 0 ? -1 : r.t_removed;
    out.push_back(std::move(p));
  }
  return out;
}

/// The context of plan with its design (checked by the caller).
PlanContext contextOf(plan::Plan plan, const std::string& file, Design design_in,
                      const std::string& data_dir) {
  PlanContext c;
  c.file = file;
  c.complete = plan.status.complete;
  c.design = std::move(design_in);
  const Design& design = c.design;
  const int n = design.size();
  for (int k = 0; k < kNumRobots; ++k)
    loadRobot(file, plan.header.robots[k], k, data_dir, c.robots[k]);
  c.crane = c.robots[kCrane].model;
  c.mobile = c.robots[kMobile].model;

  // Site: part scale and stock poses.
  c.part_scale = plan.header.site.part_scale;
  c.part_shape.resize(n);
  c.part_radius.resize(n);
  for (int i = 0; i < n; ++i) {
    c.part_shape[i] = scaledPartShape(design.parts[i], c.part_scale);
    double radius = 0;
    for (const Vec3& v : std::get<Convex>(c.part_shape[i]).polytope->vertices)
      radius = std::max(radius, v.norm());
    c.part_radius[i] = radius;
  }
  c.X_WP_stock.assign(n, Pose::Identity());
  c.has_stock.assign(n, 0);
  const std::vector<plan::StockRecord>& stock = plan.header.site.stock;
  for (std::size_t k = 0; k < stock.size(); ++k) {
    const std::string where = fmt::format("/site/stock/{}/part", k);
    const int i = partIndex(file, design, stock[k].part, where);
    if (c.has_stock[i]) fail(file, where, "part listed twice");
    c.has_stock[i] = 1;
    c.X_WP_stock[i] = plan::toPose(stock[k].X_WP);
  }

  // Trajectory: times are checked for order by the verifier (a violation, not bad input);
  // sample times of the records are found by exact match (1e-9 s).
  c.t = plan.trajectory.t;
  for (int k = 0; k < kNumRobots; ++k) c.q[k] = plan.trajectory.q[k];
  const bool sorted = std::is_sorted(c.t.begin(), c.t.end());
  for (std::size_t k = 0; k < plan.subgoals.size(); ++k) {
    const plan::Subgoal& g = plan.subgoals[k];
    PlanSubgoal s;
    s.t_begin = g.t_begin;
    s.t_end = g.t_end;
    s.begin = sampleAt(c.t, s.t_begin, sorted);
    s.end = sampleAt(c.t, s.t_end, sorted);
    for (std::size_t m = 0; m < g.parts.size(); ++m)
      s.parts.push_back(
          partIndex(file, design, g.parts[m], fmt::format("/subgoals/{}/parts/{}", k, m)));
    c.subgoals.push_back(std::move(s));
  }
  for (std::size_t k = 0; k < plan.grasps.size(); ++k) {
    const plan::Grasp& g = plan.grasps[k];
    PlanGrasp out;
    out.part = partIndex(file, design, g.part, fmt::format("/grasps/{}/part", k));
    out.robot = g.robot;
    out.t_begin = g.t_begin;
    out.t_end = g.t_end;
    out.begin = sampleAt(c.t, out.t_begin, sorted);
    out.end = sampleAt(c.t, out.t_end, sorted);
    out.X_HP = g.X_HP();
    c.grasps.push_back(out);
  }
  for (std::size_t k = 0; k < plan.placements.size(); ++k) {
    const plan::Placement& p = plan.placements[k];
    PlanPlacement out;
    out.part = partIndex(file, design, p.part, fmt::format("/placements/{}/part", k));
    out.t = p.t;
    out.sample = sampleAt(c.t, out.t, sorted);
    out.subgoal = p.subgoal;
    c.placements.push_back(out);
  }
  for (std::size_t k = 0; k < plan.status.unplaced.size(); ++k)
    c.unplaced.push_back(
        partIndex(file, design, plan.status.unplaced[k].part, fmt::format("/unplaced/{}/part", k)));
  c.prop_radius = propRadius(file, plan.header.options);
  c.props = propsOf(plan, design, c.prop_radius);
  c.plan = std::move(plan);
  return c;
}

}  // namespace

PlanContext planContext(plan::Plan plan, const std::string& file,
                        const std::string& design_override, const std::string& data_dir) {
  Design design = plan::loadPlanDesign(plan.header, file, design_override);
  return contextOf(std::move(plan), file, std::move(design), data_dir);
}

PlanContext planContext(plan::Plan plan, const std::string& file, Design design,
                        const std::string& data_dir) {
  plan::checkPlanDesign(plan.header, file, design, design.source);
  return contextOf(std::move(plan), file, std::move(design), data_dir);
}

PlanContext planFromJson(const nlohmann::json& plan, const std::string& file,
                         const std::string& design_override, const std::string& data_dir) {
  return planContext(plan::fromJson(plan, file), file, design_override, data_dir);
}

PlanContext loadPlan(const std::string& plan_path, const std::string& design_override,
                     const std::string& data_dir) {
  return planContext(plan::readPlanFile(plan_path), plan_path, design_override, data_dir);
}

std::vector<int> PlanContext::placementOrder() const {
  std::vector<int> order(placements.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return placements[a].t < placements[b].t; });
  return order;
}

}  // namespace baustelle::verify
