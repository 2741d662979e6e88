#include "komo/skeleton.hpp"

#include <gtest/gtest.h>

#include "fixture.hpp"

namespace baustelle::komo {
namespace {

TEST(Skeleton, SequentialSkeletonSchedulesModes) {
  const Skeleton s = sequentialSkeleton({7, 3});
  ASSERT_EQ(s.size(), 8u);
  const std::vector<PartSchedule> modes = analyseSkeleton(s);
  ASSERT_EQ(modes.size(), 2u);
  EXPECT_EQ(modes[0].part, 7);
  EXPECT_EQ(modes[0].pick, 0);
  EXPECT_EQ(modes[0].lift, 1);
  EXPECT_EQ(modes[0].handover, 2);
  EXPECT_EQ(modes[0].place, 3);
  EXPECT_EQ(modes[1].pick, 4);
  EXPECT_EQ(modes[1].place, 7);
  EXPECT_EQ(modes[1].crane_grasp, 2);
  EXPECT_EQ(modes[1].mobile_grasp, 3);
}

TEST(Skeleton, InterleavedSkeletonIsAccepted) {
  // The crane picks the second part while the mobile robot still carries the first.
  const Skeleton s = {{ActionKind::kPick, 1},     {ActionKind::kLiftUp, 1},
                      {ActionKind::kHandover, 1}, {ActionKind::kPick, 2},
                      {ActionKind::kLiftUp, 2},   {ActionKind::kPlace, 1},
                      {ActionKind::kHandover, 2}, {ActionKind::kPlace, 2}};
  const std::vector<PartSchedule> modes = analyseSkeleton(s);
  EXPECT_EQ(modes[1].pick, 3);
  EXPECT_EQ(modes[0].place, 5);
}

TEST(Skeleton, MalformedSkeletonsAreRejected) {
  EXPECT_THROW(analyseSkeleton({{ActionKind::kPlace, 1}}), std::invalid_argument);
  EXPECT_THROW(analyseSkeleton({{ActionKind::kPick, 1}, {ActionKind::kPick, 2}}),
               std::invalid_argument);
  EXPECT_THROW(analyseSkeleton({{ActionKind::kPick, 1}, {ActionKind::kHandover, 1}}),
               std::invalid_argument);  // never placed
  EXPECT_THROW(analyseSkeleton({{ActionKind::kPick, 1}, {ActionKind::kHandover, 2}}),
               std::invalid_argument);
}

TEST(Skeleton, FormatAndParseRoundTrip) {
  const auto& w = test::pavilion();
  const Skeleton s = sequentialSkeleton({0, 42});
  const std::string text = formatSkeleton(s, w.design);
  EXPECT_EQ(text.substr(0, 42), "(pick crane P000) (liftUp crane P000) (han");
  EXPECT_EQ(parseSkeleton(text, w.design), s);
  EXPECT_THROW(parseSkeleton("(fly crane P000)", w.design), std::invalid_argument);
  EXPECT_THROW(parseSkeleton("(pick crane NOPE)", w.design), std::invalid_argument);
  EXPECT_THROW(parseSkeleton("(pick crane", w.design), std::invalid_argument);
}

}  // namespace
}  // namespace baustelle::komo
