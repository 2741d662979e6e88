#include "planner/solve_parts.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "design/generate.hpp"
#include "robot/urdf.hpp"

namespace baustelle::planner {
namespace {

struct World {
  Design design = generateDesign("buga", {}, 1);
  RobotModel crane = loadUrdf(BAUSTELLE_SOURCE_DIR "/data/robots/crane.urdf");
  RobotModel mobile = loadUrdf(BAUSTELLE_SOURCE_DIR "/data/robots/mobile.urdf");
};

const World& pavilion() {
  static const World w;
  return w;
}

TEST(SolveParts, SolvesAndReportsAsJson) {
  const World& w = pavilion();
  SolvePartsOptions options;
  const SolveReport r = solveParts(w.design, w.crane, w.mobile, {"P301"}, {"P313", "P312"},
                                   BoundKind::kSeq, options, 7);
  ASSERT_TRUE(r.verdict.feasible) << r.verdict.reason;
  EXPECT_TRUE(r.verdict.recheck.ok) << r.verdict.recheck.summary();
  EXPECT_EQ(r.verdict.kind, BoundKind::kSeq);
  const nlohmann::json j = toJson(r, w.design);
  EXPECT_EQ(j["bound"], "seq");
  EXPECT_EQ(j["solution"]["skeleton"].size(), 4u);
  EXPECT_EQ(j["solution"]["robots"]["crane"]["q"].size(), 5u);  // slices 0..4
  EXPECT_EQ(j["solution"]["grasps"].size(), 2u);
  EXPECT_EQ(j["solution"]["grasps"][0]["part"], "P301");
  EXPECT_FALSE(j.contains("rrt"));
  // The same seed gives the same answer.
  const SolveReport again = solveParts(w.design, w.crane, w.mobile, {"P301"}, {"P313", "P312"},
                                       BoundKind::kSeq, options, 7);
  EXPECT_EQ(toJson(again, w.design)["solution"], j["solution"]);
}

TEST(SolveParts, RejectsBadInput) {
  const World& w = pavilion();
  const SolvePartsOptions options;
  EXPECT_THROW(solveParts(w.design, w.crane, w.mobile, {"NOPE"}, {}, BoundKind::kPose, options, 1),
               InputError);
  EXPECT_THROW(
      solveParts(w.design, w.crane, w.mobile, {"P001"}, {"P001"}, BoundKind::kPose, options, 1),
      InputError);
  EXPECT_THROW(solveParts(w.design, w.crane, w.mobile, {}, {}, BoundKind::kPose, options, 1),
               InputError);
  EXPECT_THROW(parseSolveBound("stab"), InputError);
  EXPECT_THROW(parseSolveBound("sideways"), InputError);
  EXPECT_EQ(parseSolveBound("full"), BoundKind::kFull);
  EXPECT_EQ(parseSolveBound("rrt"), BoundKind::kRrt);
}

}  // namespace
}  // namespace baustelle::planner
