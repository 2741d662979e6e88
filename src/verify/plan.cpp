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
#include "design/generate.hpp"
#include "design/io.hpp"
#include "robot/kinematics.hpp"
#include "robot/urdf.hpp"

namespace baustelle::verify {

const char* robotName(int robot) { return robot == kCrane ? "crane" : "mobile"; }

nlohmann::json poseToJson(const Pose& X) {
  const Quat q(X.rotation());
  const Vec3 p = X.translation();
  return {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
}

namespace {

// Typed access to the plan's JSON with errors naming the file and the JSON path.
struct Reader {
  const std::string& file;

  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw InputError(file, where, problem);
  }
  const nlohmann::json& at(const nlohmann::json& j, const std::string& key,
                           const std::string& where) const {
    if (!j.is_object()) fail(where, "expected an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(where, fmt::format("missing key \"{}\"", key));
    return *it;
  }
  double number(const nlohmann::json& j, const std::string& where) const {
    if (!j.is_number()) fail(where, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(where, "not finite");
    return v;
  }
  std::string string(const nlohmann::json& j, const std::string& where) const {
    if (!j.is_string()) fail(where, "expected a string");
    return j.get<std::string>();
  }
  const nlohmann::json& array(const nlohmann::json& j, const std::string& where) const {
    if (!j.is_array()) fail(where, "expected an array");
    return j;
  }
  Eigen::VectorXd vector(const nlohmann::json& j, const std::string& where,
                         std::size_t size) const {
    array(j, where);
    if (j.size() != size) fail(where, fmt::format("expected {} numbers, got {}", size, j.size()));
    Eigen::VectorXd v(static_cast<Eigen::Index>(size));
    for (std::size_t i = 0; i < size; ++i)
      v[static_cast<Eigen::Index>(i)] = number(j[i], fmt::format("{}/{}", where, i));
    return v;
  }
  Pose pose(const nlohmann::json& j, const std::string& where) const {
    const Eigen::VectorXd v = vector(j, where, 7);
    const Quat q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1) > 1e-6) fail(where, "quaternion is not of unit length");
    return makePose(v.head<3>(), q);
  }
  int part(const Design& design, const nlohmann::json& j, const std::string& where) const {
    const std::string id = string(j, where);
    const int i = design.indexOf(id);
    if (i < 0) fail(where, fmt::format("no part \"{}\" in design {}", id, design.name));
    return i;
  }
};

Design loadPlanDesign(const Reader& r, const nlohmann::json& plan,
                      const std::string& override_path) {
  const nlohmann::json& d = r.at(plan, "design", "");
  const std::string hash = r.string(r.at(d, "hash", "/design"), "/design/hash");
  Design design;
  std::string from;
  if (!override_path.empty()) {
    design = loadDesign(override_path);
    from = override_path;
  } else if (d.contains("file") && d["file"].is_string() &&
             (std::filesystem::exists(d["file"].get<std::string>()) ||
              std::filesystem::exists(std::filesystem::path(r.file).parent_path() /
                                      d["file"].get<std::string>()) ||
              !(d.contains("origin") && d["origin"].is_object()))) {
    // As given to the planner: relative to the working directory, else to the plan's folder;
    // when it is in neither place, the design is regenerated from its origin if it has one.
    std::string path = d["file"].get<std::string>();
    if (!std::filesystem::exists(path)) {
      const auto beside = std::filesystem::path(r.file).parent_path() / path;
      if (std::filesystem::exists(beside)) path = beside.string();
    }
    design = loadDesign(path);
    from = path;
  } else if (d.contains("origin") && d["origin"].is_object()) {
    const nlohmann::json& o = d["origin"];
    const std::string generator =
        r.string(r.at(o, "generator", "/design/origin"), "/design/origin/generator");
    const nlohmann::json& seed = r.at(o, "seed", "/design/origin");
    if (!seed.is_number_unsigned()) r.fail("/design/origin/seed", "expected an unsigned integer");
    GeneratorParams params;
    const nlohmann::json& p = r.at(o, "params", "/design/origin");
    if (!p.is_object()) r.fail("/design/origin/params", "expected an object");
    for (const auto& [name, value] : p.items())
      params[name] = r.number(value, "/design/origin/params/" + name);
    design = generateDesign(generator, params, seed.get<std::uint64_t>());
    from = "generator " + generator;
  } else {
    r.fail("/design", "neither \"file\" nor \"origin\" given (pass --design FILE)");
  }
  const std::string actual = fnv1a64(designToJson(design));
  if (actual != hash)
    r.fail("/design/hash", fmt::format("the design from {} has hash {}, the plan was made for {}",
                                       from, actual, hash));
  if (d.contains("parts") && d["parts"].is_number_integer() &&
      d["parts"].get<int>() != design.size())
    r.fail("/design/parts",
           fmt::format("{} parts, the design has {}", d["parts"].get<int>(), design.size()));
  return design;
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

void loadRobot(const Reader& r, const nlohmann::json& j, int robot, const std::string& data_dir,
               PlanRobot& out) {
  const std::string where = fmt::format("/robots/{}", robotName(robot));
  const std::string urdf = r.string(r.at(j, "urdf", where), where + "/urdf");
  const std::string path = (std::filesystem::path(data_dir) / urdf).string();
  const std::string text = readTextFile(path);
  if (j.contains("urdf_hash")) {
    const std::string hash = r.string(j["urdf_hash"], where + "/urdf_hash");
    if (fnv1a64(text) != hash)
      r.fail(where + "/urdf_hash",
             fmt::format("{} has hash {}, the plan was made for {}", path, fnv1a64(text), hash));
  }
  out.model = loadUrdfString(text, path, std::filesystem::path(path).parent_path().string());
  const RobotModel& m = out.model;
  out.X_WB = r.pose(r.at(j, "X_WB", where), where + "/X_WB");
  const std::string tool = r.string(r.at(j, "tool", where), where + "/tool");
  out.tool_frame = m.frameIndex(tool);
  if (out.tool_frame < 0) r.fail(where + "/tool", fmt::format("no frame \"{}\" in {}", tool, path));
  const nlohmann::json& joints = r.array(r.at(j, "joints", where), where + "/joints");
  if (static_cast<int>(joints.size()) != m.nq)
    r.fail(where + "/joints", fmt::format("{} joints, {} has {}", joints.size(), path, m.nq));
  for (int i = 0; i < m.nq; ++i)
    if (r.string(joints[i], fmt::format("{}/joints/{}", where, i)) != m.qName(i))
      r.fail(fmt::format("{}/joints/{}", where, i),
             fmt::format("\"{}\", the model's joint {} is \"{}\"", joints[i].get<std::string>(), i,
                         m.qName(i)));
  out.lower = r.vector(r.at(j, "lower", where), where + "/lower", m.nq);
  out.upper = r.vector(r.at(j, "upper", where), where + "/upper", m.nq);
  for (int i = 0; i < m.nq; ++i) {
    // The plan's limits must lie inside the URDF's (continuous joints: +-1e30 stand for inf).
    const double lo = std::max(m.q_lower[i], -1e30), hi = std::min(m.q_upper[i], 1e30);
    if (out.lower[i] > out.upper[i] || out.lower[i] < lo - 1e-9 || out.upper[i] > hi + 1e-9)
      r.fail(where + "/lower",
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

}  // namespace

PlanContext planFromJson(nlohmann::json plan, const std::string& file,
                         const std::string& design_override, const std::string& data_dir) {
  const Reader r{file};
  PlanContext c;
  c.file = file;
  if (!plan.is_object()) r.fail("", "not a JSON object");
  if (r.string(r.at(plan, "format", ""), "/format") != "baustelle-plan")
    r.fail("/format", "not \"baustelle-plan\"");
  const nlohmann::json& version = r.at(plan, "version", "");
  if (!version.is_number_integer() || version.get<int>() != 1)
    r.fail("/version", "unsupported version (this build reads version 1)");
  const nlohmann::json& complete = r.at(plan, "complete", "");
  if (!complete.is_boolean()) r.fail("/complete", "expected true or false");
  c.complete = complete.get<bool>();

  c.design = loadPlanDesign(r, plan, design_override);
  const Design& design = c.design;
  const int n = design.size();

  const nlohmann::json& robots = r.at(plan, "robots", "");
  for (int k = 0; k < kNumRobots; ++k)
    loadRobot(r, r.at(robots, robotName(k), "/robots"), k, data_dir, c.robots[k]);
  c.crane = c.robots[kCrane].model;
  c.mobile = c.robots[kMobile].model;

  // Site: part scale and stock poses.
  const nlohmann::json& site = r.at(plan, "site", "");
  c.part_scale = r.number(r.at(site, "part_scale", "/site"), "/site/part_scale");
  if (!(c.part_scale > 0 && c.part_scale <= 1)) r.fail("/site/part_scale", "not in (0, 1]");
  c.part_shape.resize(n);
  c.part_radius.resize(n);
  for (int i = 0; i < n; ++i) {
    const ConvexPolytope& g = design.parts[i].geometry;
    auto scaled = std::make_shared<ConvexPolytope>(scaledAbout(g, c.part_scale, volumeCentroid(g)));
    double radius = 0;
    for (const Vec3& v : scaled->vertices) radius = std::max(radius, v.norm());
    c.part_radius[i] = radius;
    c.part_shape[i] = Convex{std::move(scaled)};
  }
  c.X_WP_stock.assign(n, Pose::Identity());
  c.has_stock.assign(n, 0);
  const nlohmann::json& stock = r.array(r.at(site, "stock", "/site"), "/site/stock");
  for (std::size_t k = 0; k < stock.size(); ++k) {
    const std::string where = fmt::format("/site/stock/{}", k);
    const int i = r.part(design, r.at(stock[k], "part", where), where + "/part");
    if (c.has_stock[i]) r.fail(where + "/part", "part listed twice");
    c.has_stock[i] = 1;
    c.X_WP_stock[i] = r.pose(r.at(stock[k], "X_WP", where), where + "/X_WP");
  }

  // Trajectory.
  const nlohmann::json& traj = r.at(plan, "trajectory", "");
  const nlohmann::json& t = r.array(r.at(traj, "t", "/trajectory"), "/trajectory/t");
  if (t.empty()) r.fail("/trajectory/t", "no samples");
  c.t.resize(t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    c.t[i] = r.number(t[i], fmt::format("/trajectory/t/{}", i));
  for (int k = 0; k < kNumRobots; ++k) {
    const std::string where = fmt::format("/trajectory/{}", robotName(k));
    const nlohmann::json& qs = r.array(r.at(traj, robotName(k), "/trajectory"), where);
    if (qs.size() != t.size())
      r.fail(where, fmt::format("{} configurations for {} times", qs.size(), t.size()));
    c.q[k].resize(qs.size());
    const auto nq = static_cast<std::size_t>(c.robots[k].model.nq);
    for (std::size_t i = 0; i < qs.size(); ++i)
      c.q[k][i] = r.vector(qs[i], fmt::format("{}/{}", where, i), nq);
  }
  // Times are checked for order by the verifier (a violation, not bad input); sample times of
  // the records are found by exact match (1e-9 s).

  const bool sorted = std::is_sorted(c.t.begin(), c.t.end());
  const nlohmann::json& subgoals = r.array(r.at(plan, "subgoals", ""), "/subgoals");
  for (std::size_t k = 0; k < subgoals.size(); ++k) {
    const std::string where = fmt::format("/subgoals/{}", k);
    PlanSubgoal s;
    s.t_begin = r.number(r.at(subgoals[k], "t_begin", where), where + "/t_begin");
    s.t_end = r.number(r.at(subgoals[k], "t_end", where), where + "/t_end");
    s.begin = sampleAt(c.t, s.t_begin, sorted);
    s.end = sampleAt(c.t, s.t_end, sorted);
    if (subgoals[k].contains("parts")) {
      const nlohmann::json& ps = r.array(subgoals[k]["parts"], where + "/parts");
      for (std::size_t m = 0; m < ps.size(); ++m)
        s.parts.push_back(r.part(design, ps[m], fmt::format("{}/parts/{}", where, m)));
    }
    c.subgoals.push_back(std::move(s));
  }

  const nlohmann::json& grasps = r.array(r.at(plan, "grasps", ""), "/grasps");
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    const std::string where = fmt::format("/grasps/{}", k);
    const nlohmann::json& g = grasps[k];
    PlanGrasp out;
    out.part = r.part(design, r.at(g, "part", where), where + "/part");
    const std::string robot = r.string(r.at(g, "robot", where), where + "/robot");
    if (robot == "crane") {
      out.robot = kCrane;
    } else if (robot == "mobile") {
      out.robot = kMobile;
    } else {
      r.fail(where + "/robot", fmt::format("\"{}\" is neither \"crane\" nor \"mobile\"", robot));
    }
    out.t_begin = r.number(r.at(g, "t_begin", where), where + "/t_begin");
    out.t_end = r.number(r.at(g, "t_end", where), where + "/t_end");
    if (out.t_end < out.t_begin) r.fail(where + "/t_end", "before t_begin");
    out.begin = sampleAt(c.t, out.t_begin, sorted);
    out.end = sampleAt(c.t, out.t_end, sorted);
    const Eigen::VectorXd p = r.vector(r.at(g, "p_HP", where), where + "/p_HP", 3);
    const Eigen::VectorXd q = r.vector(r.at(g, "q_HP", where), where + "/q_HP", 4);
    const Quat quat(q[0], q[1], q[2], q[3]);
    if (std::abs(quat.norm() - 1) > 1e-6)
      r.fail(where + "/q_HP", "quaternion is not of unit length");
    out.X_HP = makePose(p, quat);
    c.grasps.push_back(out);
  }

  const nlohmann::json& placements = r.array(r.at(plan, "placements", ""), "/placements");
  for (std::size_t k = 0; k < placements.size(); ++k) {
    const std::string where = fmt::format("/placements/{}", k);
    PlanPlacement p;
    p.part = r.part(design, r.at(placements[k], "part", where), where + "/part");
    p.t = r.number(r.at(placements[k], "t", where), where + "/t");
    p.sample = sampleAt(c.t, p.t, sorted);
    if (placements[k].contains("subgoal") && placements[k]["subgoal"].is_number_integer())
      p.subgoal = placements[k]["subgoal"].get<int>();
    c.placements.push_back(p);
  }
  if (plan.contains("unplaced")) {
    const nlohmann::json& u = r.array(plan["unplaced"], "/unplaced");
    for (std::size_t k = 0; k < u.size(); ++k) {
      const std::string where = fmt::format("/unplaced/{}", k);
      c.unplaced.push_back(r.part(design, r.at(u[k], "part", where), where + "/part"));
    }
  }
  c.plan = std::move(plan);
  return c;
}

PlanContext loadPlan(const std::string& plan_path, const std::string& design_override,
                     const std::string& data_dir) {
  const std::string text = readTextFile(plan_path);
  nlohmann::json plan;
  try {
    plan = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(plan_path, fmt::format("byte {}", e.byte), "not valid JSON");
  }
  return planFromJson(std::move(plan), plan_path, design_override, data_dir);
}

}  // namespace baustelle::verify
