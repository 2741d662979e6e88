#include "verify/frames.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "geometry/distance.hpp"
#include "plan_fixture.hpp"
#include "robot/kinematics.hpp"
#include "stability/props.hpp"

namespace baustelle::verify {
namespace {

Pose pose(const nlohmann::json& j) {
  return makePose(Vec3(j[0], j[1], j[2]), Quat(j[3].get<double>(), j[4], j[5], j[6]));
}

double distance(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm() + rotationAngle(a.rotation(), b.rotation());
}

int shapeIndex(const nlohmann::json& frames, const std::string& name) {
  const auto& shapes = frames["shapes"];
  for (std::size_t k = 0; k < shapes.size(); ++k)
    if (shapes[k]["name"] == name) return static_cast<int>(k);
  ADD_FAILURE() << "no shape " << name;
  return 0;
}

TEST(ExportFrames, PosesFollowTheGraspsAndStock) {
  const PlanContext c = test::pavilionContext(test::pavilionPlan());
  const nlohmann::json f = exportFrames(c);
  EXPECT_EQ(f["format"], "baustelle-frames");
  EXPECT_EQ(f["version"], 1);
  const std::size_t bodies = c.crane.bodies.size() + c.mobile.bodies.size();
  ASSERT_EQ(f["shapes"].size(), bodies + 376);
  ASSERT_EQ(f["samples"].size(), static_cast<std::size_t>(c.numSamples()));
  EXPECT_EQ(f["shapes"][0]["owner"], "crane");
  EXPECT_EQ(f["shapes"][bodies]["owner"], "part:" + c.design.parts[0].id);
  EXPECT_EQ(f["shapes"][bodies]["type"], "convex");

  const int p364 = c.design.indexOf("P364");
  const int k = shapeIndex(f, "P364");
  const auto& first = f["samples"].front()["poses"][k];
  const auto& last = f["samples"].back()["poses"][k];
  EXPECT_LT(distance(pose(first), c.X_WP_stock[p364]), 1e-12);
  // At the end it is at its target (to the planner's tolerance, placed from the grasp before).
  EXPECT_LT(distance(pose(last), c.design.parts[p364].X_WP), 2e-3);
  // The exported vertices are the scaled geometry: the extent of the shape is s times the
  // design's.
  const auto& vertices = f["shapes"][k]["vertices"];
  ASSERT_EQ(vertices.size(), c.design.parts[p364].geometry.vertices.size());
  const Vec3 v0(vertices[0][0], vertices[0][1], vertices[0][2]);
  const Vec3 v1(vertices[1][0], vertices[1][1], vertices[1][2]);
  const auto& g = c.design.parts[p364].geometry.vertices;
  EXPECT_NEAR((v1 - v0).norm(), c.part_scale * (g[1] - g[0]).norm(), 1e-12);

  // While the crane holds P364 its pose moves with the hook: the part's pose in the hook frame
  // from the export's poses is the grasp's X_HP at every held sample.
  const PlanGrasp* crane_grasp = nullptr;
  for (const PlanGrasp& gr : c.grasps)
    if (gr.part == p364 && gr.robot == kCrane) crane_grasp = &gr;
  ASSERT_NE(crane_grasp, nullptr);
  RobotData data(c.crane);
  data.X_WB = c.robots[kCrane].X_WB;
  for (int i = crane_grasp->begin; i < crane_grasp->end; i += 5) {  // at the end: the mobile's
    forwardKinematics(c.crane, data, c.q[kCrane][i]);
    const Pose X_WH = framePose(data, c.robots[kCrane].tool_frame);
    const Pose X_WP = pose(f["samples"][i]["poses"][k]);
    EXPECT_LT(distance(X_WH.inverse() * X_WP, crane_grasp->X_HP), 1e-7) << i;
  }
}

TEST(ExportFrames, StrideKeepsSwitchesAndOnlyMovingNullsStillShapes) {
  const PlanContext c = test::pavilionContext(test::pavilionPlan());
  const nlohmann::json f = exportFrames(c, {.stride = 10, .only_moving = true});
  const auto& samples = f["samples"];
  EXPECT_LT(samples.size(), static_cast<std::size_t>(c.numSamples()) / 5);
  std::vector<double> times;
  for (const auto& s : samples) times.push_back(s["t"]);
  auto kept = [&](double t) { return std::find(times.begin(), times.end(), t) != times.end(); };
  for (const PlanGrasp& g : c.grasps) {
    EXPECT_TRUE(kept(g.t_begin));
    EXPECT_TRUE(kept(g.t_end));
  }
  for (const PlanPlacement& p : c.placements) EXPECT_TRUE(kept(p.t));
  EXPECT_TRUE(kept(c.t.back()));
  // A part that stays in the stock has a pose in the first sample and null afterwards.
  const int k = shapeIndex(f, c.design.parts[0].id);
  EXPECT_TRUE(samples[0]["poses"][k].is_array());
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_TRUE(samples[i]["poses"][k].is_null());
  // The crane's slewing jib moves: some later samples list it.
  int listed = 0;
  const int jib = shapeIndex(f, "crane_jib/jib");
  for (std::size_t i = 1; i < samples.size(); ++i) listed += samples[i]["poses"][jib].is_array();
  EXPECT_GT(listed, 0);
  EXPECT_THROW(exportFrames(c, {.stride = 0}), std::invalid_argument);
}

TEST(ExportFrames, StreamedTextEqualsTheDocument) {
  const PlanContext c = test::pavilionContext(test::pavilionPlan());
  const FramesOptions options{.stride = 3, .only_moving = true};
  std::ostringstream out;
  writeFrames(c, options, out);
  EXPECT_EQ(nlohmann::json::parse(out.str()), exportFrames(c, options));
}

// The props are shapes of the export (issue 14): a cylinder of the plan's radius from the ground
// to just under the part it carries, present from its installation to its removal. One under
// P347 (a site of stability/props.hpp) standing through subgoal 0 only: the samples of subgoal 0
// lie in its span, those after it do not.
TEST(ExportFrames, APropIsAShapeWhileItStands) {
  nlohmann::json plan = test::pavilionPlan();
  const Design& d = test::pavilion();
  const int p347 = d.indexOf("P347");
  const std::vector<PropSite> sites = propSites(d);
  const auto site =
      std::find_if(sites.begin(), sites.end(), [&](const PropSite& s) { return s.part == p347; });
  ASSERT_NE(site, sites.end());
  const Vec3 top = site->top_W;
  const nlohmann::json& s0 = plan["subgoals"][0];
  plan["props"] = {{{"id", "S1"},
                    {"part", "P347"},
                    {"site", site - sites.begin()},
                    {"top", {top.x(), top.y(), top.z()}},
                    {"installed_before", 0},
                    {"removed_after", 0},
                    {"t_installed", s0["t_begin"]},
                    {"t_removed", s0["t_end"]}}};
  const PlanContext c = planFromJson(plan, "fixture.plan.json", "", test::dataDir());
  const nlohmann::json f = exportFrames(c, {.stride = 1, .only_moving = true});
  const int k = shapeIndex(f, "S1");
  const nlohmann::json& shape = f["shapes"][k];
  EXPECT_EQ(shape["owner"], "prop:S1");
  EXPECT_EQ(shape["type"], "cylinder");
  EXPECT_DOUBLE_EQ(shape["radius"].get<double>(), c.prop_radius);

  // The axis through the head, the foot on the ground, the top clear of P347 but close under it.
  const Pose X = pose(f["samples"][0]["poses"][k]);
  const double length = shape["length"].get<double>();
  EXPECT_NEAR(X.translation().x(), top.x(), 1e-12);
  EXPECT_NEAR(X.translation().y(), top.y(), 1e-12);
  EXPECT_NEAR(X.translation().z() - 0.5 * length, 0, 1e-12);
  const Shape cylinder = Cylinder{c.prop_radius, length};
  const double gap =
      signedDistance(cylinder, X, partShape(d.parts[p347]), d.parts[p347].X_WP).distance;
  EXPECT_GT(gap, 0);
  EXPECT_LT(gap, 0.05);
  // Its pose never changes: listed once, null after (the compact form).
  EXPECT_TRUE(f["samples"][1]["poses"][k].is_null());

  const double t_end0 = s0["t_end"].get<double>();
  EXPECT_EQ(shape["t_installed"].get<double>(), s0["t_begin"].get<double>());
  EXPECT_EQ(shape["t_removed"].get<double>(), t_end0);
  int during = 0, after = 0;
  for (const nlohmann::json& sample : f["samples"]) {
    const double t = sample["t"].get<double>();
    const bool present = t >= shape["t_installed"].get<double>() &&
                         (shape["t_removed"].get<double>() < 0 || t <= shape["t_removed"]);
    EXPECT_EQ(present, t <= t_end0) << t;
    (present ? during : after) += 1;
  }
  EXPECT_GT(during, 10);
  EXPECT_GT(after, 10);
}

}  // namespace
}  // namespace baustelle::verify
