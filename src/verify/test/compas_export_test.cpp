// The COMPAS export of a real plan (a three-brick wall made by `baustelle plan`, committed in
// src/plan/test/data): read back by our COMPAS importer it has the design's blocks and vertices,
// its node attributes are the plan's placement order and steps, and its JointTrajectories are the
// plan's samples, phase by phase, with the robot models' joint names.
#include "verify/compas_export.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "core/error.hpp"
#include "design/io.hpp"
#include "design/io_compas.hpp"
#include "plan_fixture.hpp"

namespace baustelle::verify {
namespace {

using nlohmann::json;

const PlanContext& wallPlan() {
  static const PlanContext c =
      loadPlan(BAUSTELLE_SOURCE_DIR "/src/plan/test/data/wall-b2ff14f.plan.json", "",
               BAUSTELLE_SOURCE_DIR "/data");
  return c;
}

// The document as a reader sees it: written and parsed again.
json written(const PlanContext& c) { return json::parse(exportCompas(c).dump()); }

double nearestVertex(const Vec3& p, const std::vector<Vec3>& to) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec3& q : to) best = std::min(best, (p - q).norm());
  return best;
}

TEST(ExportCompas, ReadsBackAsTheDesignWithThePlansOrderAndSteps) {
  const PlanContext& c = wallPlan();
  const json doc = written(c);
  const Design back = parseDesign(doc.dump(), "wall.compas.json");
  ASSERT_EQ(back.size(), c.numParts());
  for (int i = 0; i < c.numParts(); ++i) {
    const std::vector<Vec3> original = c.design.worldVertices(i);
    const std::vector<Vec3> read = back.worldVertices(i);
    ASSERT_EQ(read.size(), original.size());
    for (const Vec3& v : original) EXPECT_LE(nearestVertex(v, read), 1e-9) << i;
    EXPECT_EQ(back.parts[i].ground, c.design.parts[i].ground);
  }
  // The wall's ids (P000, ...) are no Python literals: the nodes are keyed by index, the ids
  // are attributes; the importer names its parts by the keys.
  const std::vector<std::string> keys = compasNodeKeys(c.design);
  const json& node = doc["data"]["graph"]["data"]["node"];
  ASSERT_EQ(c.placements.size(), 3u);
  for (std::size_t k = 0; k < c.placements.size(); ++k) {
    const PlanPlacement& pl = c.placements[k];
    const json& attributes = node[keys[pl.part]];
    EXPECT_EQ(back.parts[pl.part].id, keys[pl.part]);
    EXPECT_EQ(attributes["part"], c.design.parts[pl.part].id);
    EXPECT_EQ(attributes["order"], k);
    EXPECT_EQ(attributes["step"], pl.subgoal);
    EXPECT_EQ(attributes["t_placed"], pl.t);
    EXPECT_EQ(attributes["props"], json::array());
    EXPECT_EQ(doc["data"]["attributes"]["baustelle"]["order"][k], keys[pl.part]);
  }
  EXPECT_EQ(doc["dtype"], "compas_assembly.datastructures/Assembly");
  EXPECT_EQ(doc["data"]["attributes"]["baustelle"]["design"]["hash"], c.plan.header.design.hash);
}

// The whole pavilion (376 cassettes, two of them placed by the fixture's plan): every block
// reads back with its vertices and ground flag; the two placed ones have their order.
TEST(ExportCompas, ThePavilionFixtureReadsBackBlockForBlock) {
  const PlanContext c = test::pavilionContext(test::pavilionPlan());
  const json doc = written(c);
  const Design back = parseDesign(doc.dump(), "pavilion.compas.json");
  ASSERT_EQ(back.size(), 376);
  for (int i = 0; i < c.numParts(); ++i) {
    const std::vector<Vec3> read = back.worldVertices(i);
    for (const Vec3& v : c.design.worldVertices(i)) EXPECT_LE(nearestVertex(v, read), 1e-9) << i;
    EXPECT_EQ(back.parts[i].ground, c.design.parts[i].ground) << i;
  }
  const json& node = doc["data"]["graph"]["data"]["node"];
  const std::vector<std::string> keys = compasNodeKeys(c.design);
  EXPECT_EQ(node[keys[c.design.indexOf("P364")]]["order"], 0);
  EXPECT_EQ(node[keys[c.design.indexOf("P347")]]["order"], 1);
  EXPECT_TRUE(node[keys[c.design.indexOf("P000")]]["order"].is_null());
  // Its plan has no options.n_t: the 80 samples of a subgoal are its four actions still.
  EXPECT_EQ(doc["data"]["attributes"]["trajectories"].size(), 16u);
}

TEST(ExportCompas, OneJointTrajectoryPerRobotAndPhaseWithThePlansSamples) {
  const PlanContext& c = wallPlan();
  const std::vector<PlanPhase> phases = planPhases(c);
  // Three subgoals of pick, liftUp, handover, place, 20 samples each, covering the trajectory.
  ASSERT_EQ(phases.size(), 12u);
  EXPECT_EQ(phases.front().begin, 0);
  EXPECT_EQ(phases.back().end, c.numSamples() - 1);
  for (std::size_t k = 1; k < phases.size(); ++k) EXPECT_EQ(phases[k].begin, phases[k - 1].end);
  EXPECT_EQ(phases[0].action, "(pick crane P000)");
  EXPECT_EQ(phases[0].part, c.design.indexOf("P000"));
  EXPECT_EQ(phases[7].action, "(place mobile P001)");

  const json doc = written(c);
  const json& trajectories = doc["data"]["attributes"]["trajectories"];
  ASSERT_EQ(trajectories.size(), 2 * phases.size());
  for (std::size_t k = 0; k < trajectories.size(); ++k) {
    const json& envelope = trajectories[k];
    EXPECT_EQ(envelope["dtype"], "compas_fab.robots/JointTrajectory");
    const json& data = envelope["data"];
    const PlanPhase& phase = phases[k / 2];
    const int r = static_cast<int>(k % 2);
    const RobotModel& model = c.robots[r].model;
    EXPECT_EQ(data["attributes"]["robot"], robotName(r));
    EXPECT_EQ(data["attributes"]["subgoal"], phase.subgoal);
    EXPECT_EQ(data["attributes"]["action"], phase.action);
    std::vector<std::string> names;
    for (int i = 0; i < model.nq; ++i) names.push_back(model.qName(i));
    EXPECT_EQ(data["joint_names"], names);
    EXPECT_EQ(data["start_configuration"]["joint_names"], names);
    const json& points = data["points"];
    ASSERT_EQ(static_cast<int>(points.size()), phase.end - phase.begin + 1);
    const double t0 = data["attributes"]["t_begin"];
    EXPECT_EQ(t0, c.t[phase.begin]);
    double previous = -1;
    for (std::size_t j = 0; j < points.size(); ++j) {
      const int s = phase.begin + static_cast<int>(j);
      const json& point = points[j];
      const json& time = point["time_from_start"];
      ASSERT_TRUE(time["secs"].is_number_integer() && time["nsecs"].is_number_integer());
      EXPECT_GE(time["nsecs"].get<long>(), 0);
      EXPECT_LT(time["nsecs"].get<long>(), 1'000'000'000);
      const double t = time["secs"].get<double>() + 1e-9 * time["nsecs"].get<double>();
      EXPECT_GE(t, previous);
      previous = t;
      EXPECT_NEAR(t0 + t, c.t[s], 1e-9);
      ASSERT_EQ(static_cast<int>(point["joint_values"].size()), model.nq);
      for (int i = 0; i < model.nq; ++i) EXPECT_EQ(point["joint_values"][i], c.q[r][s][i]);
      ASSERT_EQ(point["joint_types"].size(), point["joint_values"].size());
    }
    EXPECT_EQ(points[0]["joint_values"], data["start_configuration"]["joint_values"]);
  }
  // compas's joint types (revolute 0, continuous 1, prismatic 2): the crane's slew is
  // continuous, its trolley prismatic, its hook's pitch revolute.
  const json& crane_types = trajectories[0]["data"]["start_configuration"]["joint_types"];
  EXPECT_EQ(crane_types, json::array({1, 2, 2, 1, 0, 0}));
  const json& mobile_types = trajectories[1]["data"]["start_configuration"]["joint_types"];
  EXPECT_EQ(mobile_types, json::array({2, 2, 1, 2, 0, 0}));
}

TEST(ExportCompas, PropsBecomeTheirPartsNodeAttributes) {
  PlanContext c = wallPlan();
  plan::PropRecord prop;
  prop.id = "S1";
  prop.part = "P001";
  prop.top = {1.0, 0.5, 0.2};
  prop.installed_before = 1;
  prop.removed_after = 2;
  prop.t_installed = c.t[c.subgoals[1].begin];
  prop.t_removed = c.t[c.subgoals[2].end];
  c.plan.props.push_back(prop);
  const json doc = written(c);
  const std::string key = compasNodeKeys(c.design)[c.design.indexOf("P001")];
  const json& props = doc["data"]["graph"]["data"]["node"][key]["props"];
  ASSERT_EQ(props.size(), 1u);
  EXPECT_EQ(props[0]["id"], "S1");
  EXPECT_EQ(props[0]["top"], json::array({1.0, 0.5, 0.2}));
  EXPECT_EQ(props[0]["installed_before"], 1);
  EXPECT_EQ(props[0]["removed_after"], 2);
  EXPECT_EQ(props[0]["t_removed"], prop.t_removed);

  c.plan.props[0].part = "NOPE";
  try {
    exportCompas(c);
    ADD_FAILURE() << "no error for a prop under a part the design does not have";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/props/0/part");
  }
}

TEST(ExportCompas, SubgoalsOffTheSliceGridSplitAtTheirSwitchSamples) {
  PlanContext c = wallPlan();
  c.plan.header.options["n_t"] = 7;  // 80 samples a subgoal are not 4 actions x 7 slices
  std::vector<PlanPhase> phases = planPhases(c);
  // Each subgoal: pick (crane takes the brick), handover, place: three unnamed phases.
  ASSERT_EQ(phases.size(), 9u);
  EXPECT_EQ(phases[0].action, "");
  EXPECT_EQ(phases[0].part, -1);
  EXPECT_EQ(phases[0].begin, 0);
  EXPECT_EQ(phases[0].end, 20);
  EXPECT_EQ(phases[1].end, 60);
  EXPECT_EQ(phases[2].end, 80);
  EXPECT_EQ(phases.back().end, c.numSamples() - 1);

  // Without the option (the test fixtures' plans) the grid is the span by the actions.
  c.plan.header.options.erase("n_t");
  phases = planPhases(c);
  ASSERT_EQ(phases.size(), 12u);
  EXPECT_EQ(phases[2].action, "(handover mobile P000 crane)");
  EXPECT_EQ(phases[2].end, 60);
  // A grasp that ends off the grid: that subgoal splits at its switches, the others by action.
  c.grasps[0].end = 41;
  c.grasps[1].begin = 41;
  phases = planPhases(c);
  ASSERT_EQ(phases.size(), 11u);
  EXPECT_EQ(phases[1].action, "");
  EXPECT_EQ(phases[1].end, 41);
  EXPECT_EQ(phases[3].action, "(pick crane P001)");
}

}  // namespace
}  // namespace baustelle::verify
