#pragma once
// Test plans from real trajectories: komo's P_full (a test-only dependency; the verifier never
// uses komo) places pavilion parts one subgoal after another, each starting where the previous
// ended, and the solutions are assembled into a plan file as docs/plan-format.md describes.
// komo's slices are retimed so that no joint exceeds 90% of its URDF velocity limit (the path is
// unchanged). Solving takes a few seconds, so the plan is cached in the temporary directory,
// keyed by the design's and the URDFs' hashes (a stale cache cannot match them).
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>

#include <filesystem>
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

inline nlohmann::json vectorJson(const Eigen::VectorXd& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    j.push_back(std::clamp(v[i], -1e30, 1e30));  // continuous joints: +-1e30 stand for inf
  return j;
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
  const double part_scale = SiteOptions{}.part_scale;

  nlohmann::json plan;
  plan["format"] = "baustelle-plan";
  plan["version"] = 1;
  plan["design"] = {{"name", design.name},
                    {"parts", design.size()},
                    {"hash", fnv1a64(designToJson(design))},
                    {"file", nullptr},
                    {"origin",
                     {{"generator", design.origin.generator},
                      {"seed", design.origin.seed},
                      {"params", design.origin.params}}}};
  auto robot = [&](const RobotModel& m, const std::string& urdf, const std::string& path,
                   const Pose& X_WB, const std::string& tool, const Eigen::VectorXd& lower,
                   const Eigen::VectorXd& upper) {
    nlohmann::json joints = nlohmann::json::array();
    for (int i = 0; i < m.nq; ++i) joints.push_back(m.qName(i));
    return nlohmann::json{{"urdf", urdf},
                          {"urdf_hash", fnv1a64(fileText(path))},
                          {"X_WB", poseToJson(X_WB)},
                          {"tool", tool},
                          {"joints", joints},
                          {"lower", vectorJson(lower)},
                          {"upper", vectorJson(upper)}};
  };
  plan["robots"] = {
      {"crane", robot(crane, "robots/crane.urdf", crane_path, layout.crane_X_WB, "crane_hook",
                      layout.crane_q_lower, layout.crane_q_upper)},
      {"mobile", robot(mobile, "robots/mobile.urdf", mobile_path, layout.mobile_X_WB,
                       "mobile_gripper", layout.mobile_q_lower, layout.mobile_q_upper)}};
  nlohmann::json stock = nlohmann::json::array();
  for (int p = 0; p < design.size(); ++p)
    stock.push_back({{"part", design.parts[p].id}, {"X_WP", poseToJson(layout.X_WP_stock[p])}});
  plan["site"] = {{"part_scale", part_scale}, {"stock", stock}};
  plan["options"] = {{"test", "verify fixture"}};
  plan["seed"] = seed;

  komo::StartState start = komo::siteStartState(layout);
  std::vector<double> t = {0.0};
  nlohmann::json q_crane = nlohmann::json::array({vectorJson(start.q_crane)});
  nlohmann::json q_mobile = nlohmann::json::array({vectorJson(start.q_mobile)});
  nlohmann::json subgoals = nlohmann::json::array(), grasps = nlohmann::json::array(),
                 placements = nlohmann::json::array();
  std::vector<int> placed;
  std::mt19937_64 rng(seed);
  komo::BoundOptions options;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int part = design.indexOf(order[k]);
    const std::vector<int> active = {part};
    const komo::Scene scene = komo::makeScene(design, crane, mobile, layout, placed, active);
    const komo::Skeleton skeleton = komo::sequentialSkeleton(active);
    const komo::BoundResult seq = komo::solveSequence(scene, skeleton, start, options, rng);
    const komo::BoundResult full = komo::solveFull(scene, skeleton, start, options, rng, &seq);
    EXPECT_TRUE(full.feasible) << order[k] << ": " << full.reason;
    const komo::Solution& s = full.solution;
    // Global sample index of each slice; slice 0 is the previous subgoal's last sample.
    const int base = static_cast<int>(t.size()) - 1;
    const double t_begin = t.back();
    for (int i = 1; i < s.numSlices(); ++i) {
      double dt = s.times[i] - s.times[i - 1];
      for (int r = 0; r < komo::kNumRobots; ++r) {
        const RobotModel& m = r == komo::kCrane ? crane : mobile;
        const Eigen::VectorXd dq = s.q[r][i] - (i == 1 ? start.q(r) : s.q[r][i - 1]);
        for (int j = 0; j < m.nq; ++j)
          dt = std::max(dt, std::abs(dq[j]) / (0.9 * m.velocity_limit[j]));
      }
      t.push_back(t.back() + dt);
      q_crane.push_back(vectorJson(s.q[komo::kCrane][i]));
      q_mobile.push_back(vectorJson(s.q[komo::kMobile][i]));
    }
    for (const komo::Solution::Grasp& g : s.grasps) {
      const Quat q(g.X_HP.rotation());
      const Vec3 p = g.X_HP.translation();
      grasps.push_back({{"part", design.parts[g.part].id},
                        {"robot", g.robot == komo::kCrane ? "crane" : "mobile"},
                        {"t_begin", t[base + g.begin]},
                        {"t_end", t[base + g.end]},
                        {"p_HP", {p.x(), p.y(), p.z()}},
                        {"q_HP", {q.w(), q.x(), q.y(), q.z()}},
                        {"subgoal", k}});
    }
    const double t_place = t[base + s.action_slices.back()];
    placements.push_back({{"part", order[k]}, {"t", t_place}, {"subgoal", k}});
    subgoals.push_back({{"index", k},
                        {"n_h", 1},
                        {"parts", {order[k]}},
                        {"skeleton", komo::formatSkeleton(skeleton, design)},
                        {"t_begin", t_begin},
                        {"t_end", t.back()},
                        {"bound_used", "full"}});
    start.q_crane = s.q[komo::kCrane].back();
    start.q_mobile = s.q[komo::kMobile].back();
    placed.push_back(part);
  }
  nlohmann::json unplaced = nlohmann::json::array();
  for (int p = 0; p < design.size(); ++p)
    if (std::find(placed.begin(), placed.end(), p) == placed.end())
      unplaced.push_back({{"part", design.parts[p].id}, {"reason", "not planned by the test"}});
  plan["complete"] = unplaced.empty();
  plan["subgoals"] = subgoals;
  plan["trajectory"] = {{"t", t}, {"crane", q_crane}, {"mobile", q_mobile}};
  plan["grasps"] = grasps;
  plan["placements"] = placements;
  plan["unplaced"] = unplaced;
  plan["planner_state"] = nlohmann::json::object();
  plan["statistics"] = nlohmann::json::object();
  return plan;
}

/// The pavilion plan placing P364 (a ground part), then P347 (its neighbour above), cached on
/// disk (see the file comment). Returns the path of the cached file.
inline std::string pavilionPlanFile() {
  const Design& design = pavilion();
  const std::string key =
      fnv1a64(designToJson(design) + fileText(dataDir() + "/robots/crane.urdf") +
              fileText(dataDir() + "/robots/mobile.urdf"))
          .substr(8);
  const auto path =
      std::filesystem::temp_directory_path() / ("baustelle_verify_fixture_v1_" + key + ".json");
  if (!std::filesystem::exists(path)) {
    const nlohmann::json plan = makePlan(design, {"P364", "P347"});
    const auto tmp = path.string() + ".tmp" + std::to_string(::getpid());
    {
      std::ofstream out(tmp);
      out << plan.dump(1);
    }
    std::filesystem::rename(tmp, path);
  }
  return path.string();
}

inline nlohmann::json pavilionPlan() {
  static const nlohmann::json plan = nlohmann::json::parse(fileText(pavilionPlanFile()));
  return plan;
}

}  // namespace baustelle::verify::test
