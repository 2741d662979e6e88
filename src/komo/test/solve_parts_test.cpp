#include "komo/solve_parts.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "fixture.hpp"

namespace baustelle::komo {
namespace {

TEST(SolveParts, SolvesAndReportsAsJson) {
  const auto& w = test::pavilion();
  SolvePartsOptions options;
  const SolveReport r = solveParts(w.design, w.crane, w.mobile, {"P301"}, {"P313", "P312"},
                                   ProblemKind::kSequence, options, 7);
  ASSERT_TRUE(r.feasible) << r.reason;
  EXPECT_TRUE(r.recheck.ok) << r.recheck.summary();
  const nlohmann::json j = toJson(r);
  EXPECT_EQ(j["bound"], "seq");
  EXPECT_EQ(j["solution"]["skeleton"].size(), 4u);
  EXPECT_EQ(j["solution"]["robots"]["crane"]["q"].size(), 5u);  // slices 0..4
  EXPECT_EQ(j["solution"]["grasps"].size(), 2u);
  EXPECT_EQ(j["solution"]["grasps"][0]["part"], "P301");
  // The same seed gives the same answer.
  const SolveReport again = solveParts(w.design, w.crane, w.mobile, {"P301"}, {"P313", "P312"},
                                       ProblemKind::kSequence, options, 7);
  EXPECT_EQ(toJson(again)["solution"], j["solution"]);
}

TEST(SolveParts, RejectsBadInput) {
  const auto& w = test::pavilion();
  const SolvePartsOptions options;
  EXPECT_THROW(
      solveParts(w.design, w.crane, w.mobile, {"NOPE"}, {}, ProblemKind::kPose, options, 1),
      InputError);
  EXPECT_THROW(
      solveParts(w.design, w.crane, w.mobile, {"P001"}, {"P001"}, ProblemKind::kPose, options, 1),
      InputError);
  EXPECT_THROW(solveParts(w.design, w.crane, w.mobile, {}, {}, ProblemKind::kPose, options, 1),
               InputError);
  EXPECT_THROW(parseBoundKind("rrt"), InputError);
  EXPECT_EQ(parseBoundKind("full"), ProblemKind::kFull);
}

}  // namespace
}  // namespace baustelle::komo
