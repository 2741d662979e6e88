#pragma once
// Test plans from real trajectories: komo's P_full (a test-only dependency; the verifier never
// uses komo) places pavilion parts one subgoal after another, each starting where the previous
// ended, and the solutions are assembled into a plan file as docs/plan-format.md describes.
// komo's slices are retimed so that no joint exceeds 90% of its URDF velocity limit (the path is
// unchanged). Solving takes a few seconds; the pavilion fixture is committed (pavilionPlanFile).
#include <gtest/gtest.h>

#include <algorithm>

#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/hash.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"
#include "komo/bounds.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"
#include "plan/plan_io.hpp"
#include "robot/urdf.hpp"
#include "site/layout.hpp"
#include "verify/plan.hpp"

namespace baustelle::verify::test {

inline std::string dataDir() { return BAUSTELLE_SOURCE_DIR "/data"; }

inline std::string fileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The default pavilion (generateDesign("buga", {}, 1)), built once per process.
inline const Design& pavilion() {
  static const Design design = generateDesign("buga", {}, 1);
  return design;
}

inline std::vector<double> limits(const Eigen::VectorXd& v) {
  std::vector<double> out;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out.push_back(std::clamp(v[i], -1e30, 1e30));  // continuous joints: +-1e30 stand for inf
  return out;
}

/// Plans `order` (part ids), one part per subgoal, with komo's P_full; the plan JSON of
/// docs/plan-format.md (complete = false: the other parts are listed as unplaced).
inline nlohmann::json makePlan(const Design& design, const std::vector<std::string>& order,
                               std::uint64_t seed = 1) {
  const std::string crane_path = dataDir() + "/robots/crane.urdf";
  const std::string mobile_path = dataDir() + "/robots/mobile.urdf";
  const RobotModel crane = loadUrdf(crane_path);
  const RobotModel mobile = loadUrdf(mobile_path);
  const SiteLayout layout = computeSiteLayout(design, crane, mobile);

  plan::Header h;
  h.design = {design.name, design.size(), fnv1a64(designToJson(design)), std::nullopt,
              design.origin};
  auto robot = [&](const RobotModel& m, const std::string& urdf, const std::string& path,
                   const Pose& X_WB, const std::string& tool, const Eigen::VectorXd& lower,
                   const Eigen::VectorXd& upper) {
    plan::RobotRecord r{urdf, fnv1a64(fileText(path)), plan::toRecord(X_WB), tool, {}, {}, {}};
    for (int i = 0; i < m.nq; ++i) r.joints.push_back(m.qName(i));
    r.lower = limits(lower);
    r.upper = limits(upper);
    return r;
  };
  h.robots[kCrane] = robot(crane, "robots/crane.urdf", crane_path, layout.crane_X_WB, "crane_hook",
                           layout.crane_q_lower, layout.crane_q_upper);
  h.robots[kMobile] = robot(mobile, "robots/mobile.urdf", mobile_path, layout.mobile_X_WB,
                            "mobile_gripper", layout.mobile_q_lower, layout.mobile_q_upper);
  h.site.part_scale = SiteOptions{}.part_scale;
  for (int p = 0; p < design.size(); ++p)
    h.site.stock.push_back({design.parts[p].id, plan::toRecord(layout.X_WP_stock[p])});
  h.options = {{"test", "verify fixture"}};
  h.seed = seed;

  komo::StartState start = komo::siteStartState(layout);
  plan::PlanWriter writer(plan::startPlan(h, start.q_crane, start.q_mobile));
  std::vector<int> placed;
  std::mt19937_64 rng(seed);
  komo::BoundOptions options;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int part = design.indexOf(order[k]);
    const std::vector<int> active = {part};
    const komo::Scene scene = komo::makeScene(design, crane, mobile, layout, placed, active);
    const komo::Skeleton skeleton = komo::sequentialSkeleton(active);
    const komo::BoundVerdict seq = komo::solveSequence(scene, skeleton, start, options, rng);
    const komo::BoundVerdict full = komo::solveFull(scene, skeleton, start, options, rng, &seq);
    EXPECT_TRUE(full.feasible) << order[k] << ": " << full.reason;
    const komo::Solution& s = full.solution;
    // Times of the slices; slice 0 is the previous subgoal's last sample.
    std::vector<double> t = {writer.plan().trajectory.t.back()};
    plan::SubgoalBlock b;
    for (int i = 1; i < s.numSlices(); ++i) {
      double dt = s.times[i] - s.times[i - 1];
      for (int r = 0; r < kNumRobots; ++r) {
        const RobotModel& m = r == kCrane ? crane : mobile;
        const Eigen::VectorXd dq = s.q[r][i] - (i == 1 ? start.q(r) : s.q[r][i - 1]);
        for (int j = 0; j < m.nq; ++j)
          dt = std::max(dt, std::abs(dq[j]) / (0.9 * m.velocity_limit[j]));
      }
      t.push_back(t.back() + dt);
      b.samples.t.push_back(t.back());
      b.samples.q[kCrane].push_back(s.q[kCrane][i]);
      b.samples.q[kMobile].push_back(s.q[kMobile][i]);
    }
    for (const komo::Solution::Grasp& g : s.grasps) {
      const Quat q(g.X_HP.rotation());
      const Vec3 p = g.X_HP.translation();
      b.grasps.push_back({design.parts[g.part].id,
                          static_cast<Robot>(g.robot),
                          t[g.begin],
                          t[g.end],
                          {p.x(), p.y(), p.z()},
                          {q.w(), q.x(), q.y(), q.z()},
                          static_cast<int>(k)});
    }
    b.placements.push_back(
        {order[k], t[s.action_slices.back()], static_cast<int>(k), std::nullopt});
    b.subgoal.index = static_cast<int>(k);
    b.subgoal.parts = {order[k]};
    b.subgoal.skeleton = komo::formatSkeleton(skeleton, design);
    b.subgoal.t_begin = t.front();
    b.subgoal.t_end = t.back();
    writer.append(std::move(b));
    start.q_crane = s.q[kCrane].back();
    start.q_mobile = s.q[kMobile].back();
    placed.push_back(part);
  }
  for (int p = 0; p < design.size(); ++p)
    if (std::find(placed.begin(), placed.end(), p) == placed.end())
      writer.status().unplaced.push_back({design.parts[p].id, "not planned by the test"});
  writer.status().complete = writer.status().unplaced.empty();
  return nlohmann::json::parse(writer.text());
}

/// The pavilion plan placing P364 (a ground part), then P347 (its neighbour above), as
/// makePlan wrote it: committed, so that every machine tests the same plan and
/// tests/cli/verify_cli.sh reads the same file. A changed generator or robot changes the design
/// or URDF hash the plan records and the tests that use it fail; Fixture.WritesThePlanWhenAsked
/// makes it again.
inline std::string pavilionPlanFile() {
  return BAUSTELLE_SOURCE_DIR "/tests/data/plans/pavilion-P364-P347.json";
}

inline nlohmann::json pavilionPlan() {
  static const nlohmann::json plan = nlohmann::json::parse(fileText(pavilionPlanFile()));
  return plan;
}

/// The verifier's context of the pavilion fixture or a test's change of it: with the design in
/// memory while the plan's design record is the fixture's (generating the 376 parts again for
/// every context was most of verify_test's time under ASan), else read as loadPlan reads it.
inline PlanContext pavilionContext(const nlohmann::json& plan,
                                   const std::string& file = "fixture.plan.json") {
  static const nlohmann::json fixture_design = pavilionPlan()["design"];  // not a copy a call
  if (plan.contains("design") && plan["design"] == fixture_design)
    return planContext(plan::fromJson(plan, file), file, pavilion(), dataDir());
  return planFromJson(plan, file, "", dataDir());
}

}  // namespace baustelle::verify::test
