#include "verify/compas_export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>

#include "core/error.hpp"
#include "design/io_compas.hpp"
#include "plan/plan_io.hpp"

namespace baustelle::verify {

namespace {

using nlohmann::json;

// The actions of a skeleton "(pick crane P000) (liftUp crane P000) ...", without parentheses.
std::vector<std::string> skeletonActions(const std::string& skeleton) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while ((i = skeleton.find('(', i)) != std::string::npos) {
    const std::size_t j = skeleton.find(')', i);
    if (j == std::string::npos) break;
    out.push_back(skeleton.substr(i + 1, j - i - 1));
    i = j + 1;
  }
  return out;
}

// The design index of the first argument of an action that is a part id, or -1.
int actionPart(const Design& design, const std::string& action) {
  std::size_t i = 0;
  while (i < action.size()) {
    const std::size_t j = std::min(action.find(' ', i), action.size());
    if (j > i && i > 0)
      if (const int p = design.indexOf(action.substr(i, j - i)); p >= 0) return p;
    i = j + 1;
  }
  return -1;
}

int slicesPerPhase(const PlanContext& c) {
  const json& options = c.plan.header.options;
  const auto it = options.find("n_t");
  if (it == options.end() || !it->is_number_integer()) return 0;
  return std::max(0, it->get<int>());
}

// compas Joint types (compas.robots.Joint / compas_robots.Joint): REVOLUTE 0, CONTINUOUS 1,
// PRISMATIC 2.
int compasJointType(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return 0;
    case JointType::kContinuous:
      return 1;
    case JointType::kPrismatic:
      return 2;
    case JointType::kFixed:
      break;
  }
  return 3;  // FIXED; a movable joint is never fixed
}

std::vector<double> qValues(const Eigen::VectorXd& q) { return {q.data(), q.data() + q.size()}; }

// compas_fab Duration data: whole seconds and nanoseconds in [0, 1e9).
json durationJson(double seconds) {
  const std::int64_t ns = std::llround(seconds * 1e9);
  return {{"secs", ns / 1'000'000'000}, {"nsecs", ns % 1'000'000'000}};
}

// compas_fab JointTrajectory data of robot r over phase: its start configuration, and a point a
// sample from the phase's first (time_from_start 0) to its last, time_from_start measured from
// the phase's start.
json jointTrajectory(const PlanContext& c, const PlanPhase& phase, int r,
                     const std::vector<std::string>& keys) {
  const RobotModel& model = c.robots[r].model;
  std::vector<std::string> names;
  std::vector<int> types;
  for (int i = 0; i < model.nq; ++i) {
    names.push_back(model.qName(i));
    types.push_back(compasJointType(model.joints[model.q_joint[i]].type));
  }
  json points = json::array();
  for (int s = phase.begin; s <= phase.end; ++s)
    points.push_back({{"joint_values", qValues(c.q[r][s])},
                      {"joint_types", types},
                      {"time_from_start", durationJson(c.t[s] - c.t[phase.begin])}});
  const json start = {{"joint_values", qValues(c.q[r][phase.begin])},
                      {"joint_types", types},
                      {"joint_names", names}};
  const json attributes = {{"robot", robotName(r)},
                           {"subgoal", phase.subgoal},
                           {"phase", phase.index},
                           {"action", phase.action.empty() ? json(nullptr) : json(phase.action)},
                           {"part", phase.part >= 0 ? json(keys[phase.part]) : json(nullptr)},
                           {"t_begin", c.t[phase.begin]},
                           {"t_end", c.t[phase.end]}};
  return {{"points", std::move(points)},
          {"joint_names", names},
          {"start_configuration", start},
          {"fraction", 1.0},
          {"attached_collision_meshes", json::array()},
          {"planning_time", -1},
          {"attributes", attributes}};
}

// The placements in time order, each part's first only (a part placed twice is the verifier's
// business).
std::vector<const PlanPlacement*> placementsInOrder(const PlanContext& c) {
  std::vector<const PlanPlacement*> out;
  std::vector<char> seen(c.numParts(), 0);
  for (const int k : c.placementOrder()) {
    const PlanPlacement& pl = c.placements[k];
    if (!seen[pl.part]) out.push_back(&pl);
    seen[pl.part] = 1;
  }
  return out;
}

// Per part: "order" (its place in the placement order), "step" (the subgoal that placed it),
// "t_placed", null for a part not placed; "props", the props under it.
std::vector<json> nodeAttributes(const PlanContext& c) {
  const int n = c.numParts();
  std::vector<json> nodes(
      n, {{"order", nullptr}, {"step", nullptr}, {"t_placed", nullptr}, {"props", json::array()}});
  const std::vector<const PlanPlacement*> order = placementsInOrder(c);
  for (std::size_t k = 0; k < order.size(); ++k) {
    json& node = nodes[order[k]->part];
    node["order"] = k;
    node["step"] = order[k]->subgoal;
    node["t_placed"] = order[k]->t;
  }
  for (std::size_t k = 0; k < c.plan.props.size(); ++k) {
    const plan::PropRecord& prop = c.plan.props[k];
    const int p = c.design.indexOf(prop.part);
    if (p < 0)
      throw InputError(c.file, fmt::format("/props/{}/part", k),
                       fmt::format("no part \"{}\" in design {}", prop.part, c.design.name));
    json record = plan::toJson(prop);  // the plan file's, less what the node says already
    record.erase("part");
    record.erase("site");
    nodes[p]["props"].push_back(std::move(record));
  }
  return nodes;
}

// What the assembly's attributes say about the plan beside the trajectories.
json planAttributes(const PlanContext& c, const std::vector<std::string>& keys) {
  json order = json::array();
  for (const PlanPlacement* pl : placementsInOrder(c)) order.push_back(keys[pl->part]);
  json robots = json::object();
  for (int r = 0; r < kNumRobots; ++r) {
    const plan::RobotRecord& record = c.plan.header.robots[r];
    robots[robotName(r)] = {{"urdf", record.urdf},
                            {"X_WB", record.X_WB},
                            {"tool", record.tool},
                            {"joints", record.joints}};
  }
  return {{"format", "baustelle-compas"},
          {"version", 1},
          {"plan", c.file},
          {"design",
           {{"name", c.design.name}, {"hash", c.plan.header.design.hash}, {"parts", c.numParts()}}},
          {"complete", c.complete},
          {"part_scale", c.part_scale},
          {"seed", c.plan.header.seed},
          {"order", std::move(order)},
          {"robots", std::move(robots)}};
}

}  // namespace

std::vector<PlanPhase> planPhases(const PlanContext& c) {
  const int n_t = slicesPerPhase(c);
  std::vector<PlanPhase> out;
  for (std::size_t i = 0; i < c.subgoals.size(); ++i) {
    const PlanSubgoal& s = c.subgoals[i];
    if (s.begin < 0 || s.end < s.begin)
      throw InputError(c.file, fmt::format("/subgoals/{}/{}", i, s.begin < 0 ? "t_begin" : "t_end"),
                       "is not a sample time of the trajectory after the subgoal's start");
    // A Duration from the phase's start is not negative: the times may not go back.
    for (int k = s.begin + 1; k <= s.end; ++k)
      if (c.t[k] < c.t[k - 1])
        throw InputError(c.file, fmt::format("/trajectory/t/{}", k),
                         fmt::format("{} s is before the sample before it ({} s): a trajectory's "
                                     "times increase",
                                     c.t[k], c.t[k - 1]));
    // Where a robot takes or leaves a part: every action ends at one of these but liftUp.
    std::set<int> cuts = {s.begin, s.end};
    for (const PlanGrasp& g : c.grasps)
      for (const int sample : {g.begin, g.end})
        if (sample > s.begin && sample < s.end) cuts.insert(sample);
    for (const PlanPlacement& pl : c.placements)
      if (pl.sample > s.begin && pl.sample < s.end) cuts.insert(pl.sample);
    // P_full's grid: the same number of samples an action (options.n_t; plans without it,
    // such as the test fixtures, by division), with every cut on it.
    const std::vector<std::string> actions = skeletonActions(c.plan.subgoals[i].skeleton);
    const int count = static_cast<int>(actions.size());
    const int span = s.end - s.begin;
    const int per = n_t > 0 ? n_t : (count > 0 && span % count == 0 ? span / count : 0);
    const bool on_grid =
        per > 0 && span == count * per &&
        std::all_of(cuts.begin(), cuts.end(), [&](int cut) { return (cut - s.begin) % per == 0; });
    if (on_grid) {
      for (int k = 0; k < count; ++k)
        out.push_back({static_cast<int>(i), k, "(" + actions[k] + ")",
                       actionPart(c.design, actions[k]), s.begin + k * per,
                       s.begin + (k + 1) * per});
      continue;
    }
    int k = 0;
    for (auto it = cuts.begin(); std::next(it) != cuts.end(); ++it)
      out.push_back({static_cast<int>(i), k++, "", -1, *it, *std::next(it)});
  }
  return out;
}

json exportCompas(const PlanContext& c) {
  const std::vector<std::string> keys = compasNodeKeys(c.design);
  const std::string seed = c.plan.header.design.hash + "/" + std::to_string(c.plan.header.seed);
  json trajectories = json::array();
  for (const PlanPhase& phase : planPhases(c))
    for (int r = 0; r < kNumRobots; ++r)
      trajectories.push_back(compasEnvelope(
          "compas_fab.robots/JointTrajectory", jointTrajectory(c, phase, r, keys),
          fmt::format("{}/trajectory/{}/{}/{}", seed, phase.subgoal, phase.index, robotName(r))));
  CompasAssemblyExtras extras;
  extras.attributes = {{"baustelle", planAttributes(c, keys)},
                       {"trajectories", std::move(trajectories)}};
  extras.node_defaults = {
      {"order", nullptr}, {"step", nullptr}, {"t_placed", nullptr}, {"props", json::array()}};
  extras.node_attributes = nodeAttributes(c);
  extras.guid_seed = seed;
  return compasAssemblyJson(c.design, extras);
}

}  // namespace baustelle::verify
