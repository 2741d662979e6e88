#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "planner/options.hpp"
#include "planner/plan_document.hpp"
#include "planner/planner.hpp"

namespace baustelle::planner {
namespace {

// One robot, one joint, two phases of 4 slices of 0.5 s: the first phase turns the joint by
// 2 rad (4 rad/s at the nominal timing), the second by 0.1 rad.
TEST(Retime, StretchesOnlyTheFastPhaseToTheLimit) {
  std::vector<double> times;
  std::vector<Eigen::VectorXd> q;
  for (int s = 0; s <= 8; ++s) {
    times.push_back(0.5 * s);
    const double v = s <= 4 ? 0.5 * s : 2.0 + 0.025 * (s - 4);
    q.push_back(Eigen::VectorXd::Constant(1, v));
  }
  const double limit = 1.0, margin = 0.05;
  const std::vector<double> out =
      retimeToVelocityLimits(times, 4, {q}, {Eigen::VectorXd::Constant(1, limit)}, margin);
  ASSERT_EQ(out.size(), times.size());
  EXPECT_DOUBLE_EQ(out[0], 0.0);
  double fastest = 0;
  for (int s = 0; s < 8; ++s) {
    ASSERT_GT(out[s + 1], out[s]);
    fastest = std::max(fastest, std::abs(q[s + 1][0] - q[s][0]) / (out[s + 1] - out[s]));
  }
  // Phase 1 at exactly (1 - margin) of the limit: 2 rad / 0.95 rad/s.
  EXPECT_NEAR(out[4], 2.0 / (limit * (1 - margin)), 1e-12);
  EXPECT_NEAR(fastest, limit * (1 - margin), 1e-12);
  // Phase 2 was slow enough: its 2 s are kept.
  EXPECT_NEAR(out[8] - out[4], 2.0, 1e-12);
}

TEST(Retime, InfiniteLimitsKeepTheTiming) {
  const std::vector<double> times = {0, 1, 2};
  const std::vector<Eigen::VectorXd> q = {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1) * 50,
                                          Eigen::VectorXd::Ones(1) * 100};
  const Eigen::VectorXd inf = Eigen::VectorXd::Constant(1, INFINITY);
  EXPECT_EQ(retimeToVelocityLimits(times, 2, {q}, {inf}), times);
}

PlanHeader smallHeader() {
  PlanHeader h;
  h.design = {{"name", "d"}, {"parts", 2}, {"hash", fnv1a64("x")}, {"file", nullptr}};
  h.robots = {{"crane", {{"joints", {"a"}}}}, {"mobile", {{"joints", {"b", "c"}}}}};
  h.site = {{"part_scale", 0.8}, {"stock", nlohmann::json::array()}};
  h.options = toJson(PlannerOptions{});
  h.seed = 42;
  h.parts_total = 2;
  h.q_crane_start = Eigen::VectorXd::Constant(1, 0.1);
  h.q_mobile_start = Eigen::VectorXd::Constant(2, 0.2);
  return h;
}

SubgoalRecord record(int index, double t0, const std::string& part) {
  SubgoalRecord r;
  r.meta = {{"index", index}, {"parts", {part}}, {"t_begin", t0}, {"t_end", t0 + 2}};
  for (int s = 1; s <= 2; ++s) {
    r.t.push_back(t0 + s);
    r.q_crane.push_back(Eigen::VectorXd::Constant(1, t0 + s + 1.0 / 3.0));
    r.q_mobile.push_back(Eigen::VectorXd::Constant(2, -(t0 + s) / 7.0));
  }
  r.grasps.push_back({{"part", part},
                      {"robot", "mobile"},
                      {"t_begin", t0 + 1},
                      {"t_end", t0 + 2},
                      {"subgoal", index}});
  r.placements.push_back({{"part", part}, {"t", t0 + 2}, {"subgoal", index}});
  return r;
}

// The file a resumed run rewrites must be byte for byte the file it read (plus what follows).
TEST(PlanDocument, RoundTripsThroughItsOwnFile) {
  PlanDocument doc(smallHeader());
  doc.append(record(0, 0.0, "A"));
  doc.append(record(1, 2.0, "B"));
  PlanStatus status;
  status.complete = true;
  const std::string text = doc.text(status);
  const nlohmann::json parsed = nlohmann::json::parse(text);
  EXPECT_EQ(parsed["trajectory"]["t"].size(), 5u);
  EXPECT_EQ(parsed["placements"].size(), 2u);
  const PlanDocument back = PlanDocument::fromJson(parsed, "plan.json");
  EXPECT_EQ(back.text(status), text);
  EXPECT_EQ(back.placedIds(), (std::vector<std::string>{"A", "B"}));
  EXPECT_DOUBLE_EQ(back.lastTime(), 4.0);
  EXPECT_EQ(back.lastMobile(), doc.lastMobile());
}

TEST(PlanDocument, RejectsForeignFilesWithTheirPlace) {
  EXPECT_THROW(PlanDocument::fromJson({{"format", "x"}}, "f.json"), InputError);
  nlohmann::json j = nlohmann::json::parse(PlanDocument(smallHeader()).text({}));
  j["version"] = 2;
  try {
    PlanDocument::fromJson(j, "f.json");
    FAIL() << "version 2 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos);
  }
}

TEST(PlanDocument, AppendRejectsTimeGoingBackwards) {
  PlanDocument doc(smallHeader());
  doc.append(record(0, 0.0, "A"));
  EXPECT_THROW(doc.append(record(1, 0.5, "B")), std::invalid_argument);
}

TEST(Options, JsonRoundTripAndValidation) {
  PlannerOptions o;
  o.psi = PsiKind::kStatics;
  o.n_max = 3;
  o.epsilon = 0.5;
  o.bound.komo.slices_per_phase = 10;
  const PlannerOptions back = optionsFromJson(toJson(o), "p.json");
  EXPECT_EQ(toJson(back), toJson(o));
  nlohmann::json bad = toJson(o);
  bad["n_max"] = 0;
  EXPECT_THROW(optionsFromJson(bad, "p.json"), InputError);
  bad = toJson(o);
  bad["psi"] = 3;
  EXPECT_THROW(optionsFromJson(bad, "p.json"), InputError);
}

}  // namespace
}  // namespace baustelle::planner
