// The re-check must catch what it claims to: a moved grasp, a robot inside a part, a joint out of
// its limits, a touch that does not touch.

#include "komo/recheck.hpp"

#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "fixture.hpp"
#include "komo/bounds.hpp"
#include "plan/prop_body.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::komo {
namespace {

class RecheckTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto& w = test::pavilion();
    part_ = w.design.indexOf("P301");
    scene_ =
        std::make_unique<Scene>(test::sceneFor(w, {part_}, test::neighboursBelow(w.design, part_)));
    BoundOptions options;
    std::mt19937_64 rng(1);
    seq_ = std::make_unique<BoundVerdict>(solveSequence(*scene_, sequentialSkeleton({part_}),
                                                        siteStartState(w.layout), options, rng));
  }
  static void TearDownTestSuite() {
    seq_.reset();
    scene_.reset();
  }
  static int part_;
  static std::unique_ptr<Scene> scene_;
  static std::unique_ptr<BoundVerdict> seq_;
};
int RecheckTest::part_ = -1;
std::unique_ptr<Scene> RecheckTest::scene_;
std::unique_ptr<BoundVerdict> RecheckTest::seq_;

TEST_F(RecheckTest, AcceptsTheSolution) {
  ASSERT_TRUE(seq_->feasible) << seq_->reason;
  const RecheckReport r = recheckSolution(*scene_, seq_->solution);
  EXPECT_TRUE(r.ok) << r.summary();
  EXPECT_EQ(r.samples, 4);
  EXPECT_GT(r.distance_queries, 0);
}

TEST_F(RecheckTest, CatchesAMovedGrasp) {
  ASSERT_TRUE(seq_->feasible);
  Solution bad = seq_->solution;
  bad.grasps[1].X_HP.translation() += Vec3(0.004, 0, 0);  // the mobile grasp, 4 mm off
  const RecheckReport r = recheckSolution(*scene_, bad);
  EXPECT_FALSE(r.ok);
  bool handover = false, place = false;
  for (const std::string& v : r.violations) {
    handover |= v.rfind("handover P301", 0) == 0;
    place |= v.rfind("place P301", 0) == 0;
  }
  EXPECT_TRUE(handover && place) << r.summary();
}

TEST_F(RecheckTest, CatchesAPenetrationAndALimit) {
  ASSERT_TRUE(seq_->feasible);
  Solution bad = seq_->solution;
  // The mobile robot's base driven onto a stocked part at slice 1.
  const Scene& s = *scene_;
  const Vec3 stock = s.X_WP_stock[0].translation();
  const Vec3 base_B = s.robots[kMobile].X_WB.inverse() * stock;
  bad.q[kMobile][1][0] = base_B.x();
  bad.q[kMobile][1][1] = base_B.y();
  bad.q[kMobile][2][3] = s.model(kMobile).q_upper[3] + 0.1;  // lift beyond its limit
  const RecheckReport r = recheckSolution(s, bad);
  EXPECT_FALSE(r.ok);
  bool penetrate = false, limit = false;
  for (const std::string& v : r.violations) {
    penetrate |= v.find("penetrate") != std::string::npos;
    limit |= v.find("outside") != std::string::npos;
  }
  EXPECT_TRUE(penetrate && limit) << r.summary();
  EXPECT_LT(r.min_distance, -0.01);
}

TEST_F(RecheckTest, CatchesATouchThatDoesNotTouch) {
  ASSERT_TRUE(seq_->feasible);
  Solution bad = seq_->solution;
  // Hook 5 cm above the part at the pick, grasp adjusted so the pick pose still matches.
  bad.q[kCrane][1][2] += 0.05;
  bad.grasps[0].X_HP.translation() += Vec3(0, 0, -0.05);
  const RecheckReport r = recheckSolution(*scene_, bad);
  bool touch = false;
  for (const std::string& v : r.violations) touch |= v.rfind("touch crane", 0) == 0;
  EXPECT_TRUE(touch) << r.summary();
}

// A prop standing through the subgoal (issue 14) is an obstacle like a placed part: the mobile
// robot's base driven through it fails the re-check, naming the prop; the same prop elsewhere,
// or not standing (not in the scene), leaves the solution as it was.
TEST_F(RecheckTest, CatchesARobotDrivenThroughAStandingProp) {
  ASSERT_TRUE(seq_->feasible);
  const auto& w = test::pavilion();
  const Solution& sol = seq_->solution;
  const Scene& s = *scene_;
  // Where the mobile robot's base stands at slice 1 (its x, y joints move it in its root frame).
  const Vec3 base_W = s.robots[kMobile].X_WB * Vec3(sol.q[kMobile][1][0], sol.q[kMobile][1][1], 0);
  const std::vector<int> placed = test::neighboursBelow(w.design, part_);
  const std::vector<int> active = {part_};
  const auto withProp = [&](const Vec3& top) {
    const std::vector<SceneProp> props = {{"S1", part_, top}};
    return makeScene(w.design, w.crane, w.mobile, w.layout, placed, active, SceneOptions{}, props);
  };
  const Scene in_the_way = withProp(Vec3(base_W.x(), base_W.y(), 2.5));
  ASSERT_EQ(in_the_way.statics.size(), s.statics.size() + 1);
  EXPECT_TRUE(in_the_way.statics.back().prop);
  const RecheckReport hit = recheckSolution(in_the_way, sol);
  EXPECT_FALSE(hit.ok);
  bool named = false;
  for (const std::string& v : hit.violations)
    named |= v.find("prop S1") != std::string::npos && v.find("mobile") != std::string::npos;
  EXPECT_TRUE(named) << hit.summary();
  // 40 m off the site: nothing comes near it.
  const RecheckReport away = recheckSolution(withProp(Vec3(base_W.x() + 40, base_W.y(), 2.5)), sol);
  EXPECT_TRUE(away.ok) << away.summary();
}

// P_full starts where the previous subgoal ended, which its re-check checked then; a prop the
// crew installed since where the mobile robot stands is new to that state and must be caught.
// The P_seq solution read as a path with only the mobile base moving, and a low prop just
// behind the base at the start (3 mm into it, the base driving away from it): the samples after
// the start are clear of it (the bisection stops at 1 cm of travel), so only the start shows
// the overlap (without the start's check this test fails).
TEST_F(RecheckTest, CatchesAPropInstalledWhereARobotStartsItsPath) {
  ASSERT_TRUE(seq_->feasible);
  const auto& w = test::pavilion();
  Solution path = seq_->solution;
  path.kind = ProblemKind::kFull;
  // Only the mobile base moves (x, y): then a sample's travel from the start is the base's.
  for (std::size_t k = 1; k < path.times.size(); ++k) {
    path.q[kCrane][k] = path.q[kCrane][0];
    const Eigen::Vector2d xy = path.q[kMobile][k].head<2>();
    path.q[kMobile][k] = path.q[kMobile][0];
    path.q[kMobile][k].head<2>() = xy;
  }
  const Scene& s = *scene_;
  const RobotModel& mobile = s.model(kMobile);
  RobotData d(mobile);
  d.X_WB = s.robots[kMobile].X_WB;
  forwardKinematics(mobile, d, path.q[kMobile][0]);
  computeCollisionPoses(mobile, d);
  int base = -1;
  for (int b = 0; b < static_cast<int>(mobile.bodies.size()); ++b)
    if (mobile.bodies[b].name == "mobile_base/base") base = b;
  ASSERT_GE(base, 0);
  const auto baseAt = [&](int slice) {
    return Vec3(s.robots[kMobile].X_WB *
                Vec3(path.q[kMobile][slice][0], path.q[kMobile][slice][1], 0));
  };
  Vec3 away = baseAt(1) - baseAt(0);
  away.z() = 0;
  ASSERT_GT(away.norm(), 0.1);
  away.normalize();
  // The distance behind the base at which the prop's solid is 3 mm into the base, by bisection.
  const auto propAt = [&](double behind) {
    const Vec3 p = baseAt(0) - behind * away;
    return Vec3(p.x(), p.y(), 0.25);
  };
  const auto depth = [&](double behind) {
    const std::optional<plan::PropBody> body =
        plan::propBody(propAt(behind), SceneOptions{}.prop_radius, &w.design.parts[part_]);
    return signedDistance(body->shape, body->X_WS, mobile.bodies[base].shape, d.X_WS[base])
        .distance;
  };
  double lo = 0, hi = 3;
  for (int k = 0; k < 60; ++k) (depth(0.5 * (lo + hi)) < -0.003 ? lo : hi) = 0.5 * (lo + hi);
  ASSERT_NEAR(depth(hi), -0.003, 1e-6);

  const std::vector<int> active = {part_};
  const std::vector<SceneProp> props = {{"S1", part_, propAt(hi)}};
  const Scene scene =
      makeScene(w.design, w.crane, w.mobile, w.layout, test::neighboursBelow(w.design, part_),
                active, SceneOptions{}, props);
  RecheckOptions options;
  options.max_messages = 100000;  // the frozen robots leave the held part in the ground too
  const RecheckReport r = recheckSolution(scene, path, options);
  const std::string at_start = fmt::format("t = {:.3f} s:", path.times[0]);
  bool named = false;
  for (const std::string& v : r.violations)
    named |= v.rfind(at_start, 0) == 0 && v.find("prop S1") != std::string::npos;
  EXPECT_TRUE(named) << r.summary();
}

}  // namespace
}  // namespace baustelle::komo
