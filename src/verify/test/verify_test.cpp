#include "verify/verify.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include "core/error.hpp"
#include "plan_fixture.hpp"
#include "robot/kinematics.hpp"
#include "stability/props.hpp"
#include "violations.hpp"

namespace baustelle::verify {
namespace {

using test::dataDir;
using test::pavilionPlan;

PlanContext context(const nlohmann::json& plan) { return test::pavilionContext(plan); }

VerifyOptions partialOptions() {
  VerifyOptions o;
  o.allow_incomplete = true;  // the fixture places 2 of the pavilion's 376 parts
  o.stability = false;
  return o;
}

using test::ofKind;

bool mentions(const std::vector<Violation>& vs, const std::string& text) {
  return std::any_of(vs.begin(), vs.end(), [&](const Violation& v) {
    return v.parts.find(text) != std::string::npos || v.message.find(text) != std::string::npos;
  });
}

// Index of the first sample at or after time t.
int sampleIndex(const nlohmann::json& plan, double t) {
  const auto& ts = plan["trajectory"]["t"];
  for (std::size_t i = 0; i < ts.size(); ++i)
    if (ts[i].get<double>() >= t - 1e-12) return static_cast<int>(i);
  return -1;
}

// A sample of subgoal 1 before its first grasp (the mobile robot waits, P364 is placed).
int idleSample(const nlohmann::json& plan) {
  const double t0 = plan["subgoals"][1]["t_begin"].get<double>();
  double pick = 1e30;
  for (const auto& g : plan["grasps"])
    if (g["part"] == "P347") pick = std::min(pick, g["t_begin"].get<double>());
  const int a = sampleIndex(plan, t0), b = sampleIndex(plan, pick);
  EXPECT_GT(b - a, 4);
  return (a + b) / 2;
}

// The mobile robot's base x, y (its first two joints, in the root frame) that put the yaw axis
// at world point p.
Eigen::Vector2d mobileBaseAt(const PlanContext& c, const Vec3& p_W) {
  const Vec3 p_B = c.robots[kMobile].X_WB.inverse() * p_W;
  EXPECT_EQ(c.mobile.qName(0), "mobile_x");
  EXPECT_EQ(c.mobile.qName(1), "mobile_y");
  return p_B.head<2>();
}

TEST(VerifyPlan, RealPlanVerifies) {
  const nlohmann::json plan = pavilionPlan();
  const PlanContext c = context(plan);
  EXPECT_EQ(c.numParts(), 376);
  EXPECT_EQ(c.placements.size(), 2u);
  EXPECT_EQ(c.grasps.size(), 4u);
  const VerifyReport r = verifyPlan(c, partialOptions());
  EXPECT_TRUE(r.ok) << toText(r);
  EXPECT_EQ(r.parts_placed, 2);
  EXPECT_EQ(r.samples, c.numSamples());
  // The fine resolution checks more states than there are samples wherever anything is near.
  EXPECT_GT(r.states_checked, r.samples);
  EXPECT_GT(r.distance_queries, 0);
  // Things touch at the picks and placements, so the smallest distance is about zero.
  EXPECT_LT(r.min_distance, 0.01);
  EXPECT_GT(r.min_distance, -1e-3);

  // Without allow_incomplete the 374 parts left are violations.
  VerifyOptions strict = partialOptions();
  strict.allow_incomplete = false;
  const VerifyReport s = verifyPlan(c, strict);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.num_violations, 374);
  EXPECT_EQ(ofKind(s, "placement").size(), s.violations.size());
  const nlohmann::json j = toJson(s);
  EXPECT_EQ(j["num_violations"], 374);
  EXPECT_EQ(j["violations"].size(), 50u);  // max_messages
}

TEST(VerifyPlan, CollisionOfATeleportedBaseWithAPlacedPart) {
  nlohmann::json plan = pavilionPlan();
  const PlanContext c0 = context(plan);
  const int j = idleSample(plan);
  const Vec3 target = c0.design.parts[c0.design.indexOf("P364")].X_WP.translation();
  const Eigen::Vector2d xy = mobileBaseAt(c0, Vec3(target.x(), target.y(), 0));
  plan["trajectory"]["mobile"][j][0] = xy.x();
  plan["trajectory"]["mobile"][j][1] = xy.y();
  const VerifyReport r = verifyPlan(context(plan), partialOptions());
  EXPECT_FALSE(r.ok);
  const auto collisions = ofKind(r, "collision");
  EXPECT_TRUE(mentions(collisions, "P364")) << toText(r);
  EXPECT_TRUE(mentions(collisions, "mobile/")) << toText(r);
  EXPECT_FALSE(ofKind(r, "velocity").empty()) << toText(r);  // the jump is also too fast
}

// A prop record standing under P347 with its head at top_W from subgoal `from` to `to`
// (-1: to the end), with the subgoals' times.
nlohmann::json propRecord(const PlanContext& c, const Vec3& top_W, int from, int to) {
  return {{"id", "S1"},
          {"part", "P347"},
          {"site", 0},
          {"top", {top_W.x(), top_W.y(), top_W.z()}},
          {"installed_before", from},
          {"removed_after", to},
          {"t_installed", c.subgoals[from].t_begin},
          {"t_removed", to < 0 ? -1.0 : c.subgoals[to].t_end}};
}

// A prop (issue 14) is an obstacle from its installation to its removal. Put where the mobile
// robot's base drives in subgoal 1 and out of its reach in subgoal 0: standing through subgoal 1
// it is a collision at a time in subgoal 1 naming the prop and a body of the mobile robot;
// removed after subgoal 0, it is none.
TEST(VerifyPlan, ARobotThroughAStandingPropCollidesWithIt) {
  nlohmann::json plan = pavilionPlan();
  const PlanContext c0 = context(plan);
  ASSERT_EQ(c0.subgoals.size(), 2u);
  const PlanSubgoal& s0 = c0.subgoals[0];
  const PlanSubgoal& s1 = c0.subgoals[1];
  const auto baseAt = [&](int i) {
    return Vec3(c0.robots[kMobile].X_WB *
                Vec3(c0.q[kMobile][i][0], c0.q[kMobile][i][1], 0));  // x, y joints in B
  };
  // The sample of subgoal 1 whose base position is farthest from every one of subgoal 0.
  int best = -1;
  double farthest = 0;
  for (int i = s1.begin; i <= s1.end; ++i) {
    double nearest = 1e30;
    for (int j = s0.begin; j <= s0.end; ++j)
      nearest = std::min(nearest, (baseAt(i) - baseAt(j)).head<2>().norm());
    if (nearest > farthest) farthest = nearest, best = i;
  }
  // Farther than the base box reaches (its half diagonal) plus the prop's radius.
  const auto base =
      std::find_if(c0.mobile.bodies.begin(), c0.mobile.bodies.end(),
                   [](const CollisionBody& b) { return b.name == "mobile_base/base"; });
  ASSERT_NE(base, c0.mobile.bodies.end());
  const Vec3 size = std::get<Box>(base->shape).size;
  ASSERT_GT(farthest, 0.5 * size.head<2>().norm() + PropOptions{}.radius);
  // A low prop, below what the arm reaches (its pitch never bends below its joint on the lift):
  // only the base can meet it.
  const Vec3 top(baseAt(best).x(), baseAt(best).y(), 0.25);

  plan["props"] = {propRecord(c0, top, 1, -1)};
  const PlanContext c = context(plan);
  ASSERT_EQ(c.props.size(), 1u);
  EXPECT_DOUBLE_EQ(c.prop_radius, PropOptions{}.radius);  // the fixture claims none
  const VerifyReport r = verifyPlan(c, partialOptions());
  EXPECT_FALSE(r.ok);
  bool found = false;
  for (const Violation& v : ofKind(r, "collision"))
    if (v.parts.find("prop S1") != std::string::npos) {
      EXPECT_NE(v.parts.find("mobile/"), std::string::npos) << v.parts;
      EXPECT_GE(v.t, s1.t_begin);
      EXPECT_LE(v.t, s1.t_end);
      found = true;
    }
  EXPECT_TRUE(found) << toText(r);

  plan["props"] = {propRecord(c0, top, 0, 0)};
  const VerifyReport removed = verifyPlan(context(plan), partialOptions());
  EXPECT_FALSE(mentions(removed.violations, "prop S1")) << toText(removed);
  EXPECT_TRUE(removed.ok) << toText(removed);
}

// The plan's prop radius is its claim: a prop of 2 m radius standing in subgoal 0 reaches the
// crane's or the mobile robot's bodies there (it fills the site around the base position), one
// of 5 cm well off the site does not; a radius out of bounds is refused.
TEST(VerifyPlan, ThePropRadiusIsThePlans) {
  nlohmann::json plan = pavilionPlan();
  const PlanContext c0 = context(plan);
  const Vec3 base = c0.robots[kMobile].X_WB * Vec3(c0.q[kMobile][c0.subgoals[0].begin][0],
                                                   c0.q[kMobile][c0.subgoals[0].begin][1], 0);
  plan["props"] = {propRecord(c0, Vec3(base.x() + 1.5, base.y(), 3), 0, -1)};
  plan["options"]["prop_radius"] = 2.0;
  EXPECT_TRUE(mentions(verifyPlan(context(plan), partialOptions()).violations, "prop S1"));
  plan["options"]["prop_radius"] = 0.05;
  plan["props"] = {propRecord(c0, Vec3(base.x() + 60, base.y(), 3), 0, -1)};
  EXPECT_TRUE(verifyPlan(context(plan), partialOptions()).ok);
  plan["options"]["prop_radius"] = -1;
  try {
    context(plan);
    ADD_FAILURE() << "a negative prop radius was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/options/prop_radius");
  }
}

// A prop stands still among parts that stand still: through a part placed before its removal
// it is a collision naming both, through a part still in the stock yard too; far from both, none.
TEST(VerifyPlan, APropThroughAPartAtRestCollidesWithIt) {
  nlohmann::json plan = pavilionPlan();
  const PlanContext c0 = context(plan);
  ASSERT_FALSE(c0.placements.empty());
  const int placed = c0.placements[0].part;
  const Vec3 centre = c0.design.parts[placed].X_WP.translation();
  plan["props"] = {propRecord(c0, centre + Vec3(0, 0, 0.5), 1, -1)};
  const VerifyReport r = verifyPlan(context(plan), partialOptions());
  EXPECT_TRUE(mentions(ofKind(r, "collision"),
                       "stands through " + c0.design.parts[placed].id + " at its target"))
      << toText(r);

  int stocked = -1;  // a part never picked, in the stock yard
  for (int p = 0; p < c0.numParts() && stocked < 0; ++p)
    if (c0.has_stock[p] && std::none_of(c0.grasps.begin(), c0.grasps.end(),
                                        [&](const PlanGrasp& g) { return g.part == p; }))
      stocked = p;
  ASSERT_GE(stocked, 0);
  const Vec3 yard = c0.X_WP_stock[stocked].translation();
  plan["props"] = {propRecord(c0, yard + Vec3(0, 0, 1.0), 0, -1)};
  const VerifyReport s = verifyPlan(context(plan), partialOptions());
  EXPECT_TRUE(mentions(ofKind(s, "collision"),
                       "stands through " + c0.design.parts[stocked].id + " in the stock yard"))
      << toText(s);

  plan["props"] = {propRecord(c0, centre + Vec3(80, 80, 0.5), 1, -1)};
  EXPECT_FALSE(mentions(verifyPlan(context(plan), partialOptions()).violations, "stands through"));
}

// The plan with the robots resting for `seconds` at the start of subgoal i, as they do while
// the crew works: a copy of the subgoal's first sample `seconds` later, every time after it
// shifted by as much.
nlohmann::json withCrewWindow(nlohmann::json plan, int i, double seconds) {
  const double T = plan["subgoals"][i]["t_begin"].get<double>();
  const auto shift = [&](nlohmann::json& x) {
    if (x.get<double>() > T + 1e-9) x = x.get<double>() + seconds;
  };
  nlohmann::json& t = plan["trajectory"]["t"];
  std::size_t b = 0;
  while (t[b].get<double>() < T - 1e-9) ++b;
  for (nlohmann::json& x : t) shift(x);
  t.insert(t.begin() + static_cast<std::ptrdiff_t>(b) + 1, T + seconds);
  for (const char* robot : {"crane", "mobile"}) {
    nlohmann::json& q = plan["trajectory"][robot];
    const nlohmann::json rest = q[b];
    q.insert(q.begin() + static_cast<std::ptrdiff_t>(b) + 1, rest);
  }
  for (nlohmann::json& s : plan["subgoals"]) shift(s["t_begin"]), shift(s["t_end"]);
  for (nlohmann::json& g : plan["grasps"]) shift(g["t_begin"]), shift(g["t_end"]);
  for (nlohmann::json& p : plan["placements"]) {
    shift(p["t"]);
    if (p.contains("insertion")) shift(p["insertion"]["t_begin"]);
  }
  return plan;
}

// The collision check takes a prop's times, the stability check its subgoals: a prop whose
// times are not the crew's schedule (docs/plan-format.md, "The crew's window") is a `prop`
// violation, and so is a robot that moves while the crew works.
TEST(VerifyPlan, APropsTimesAreTheCrewsSchedule) {
  nlohmann::json plan = pavilionPlan();
  const PlanContext c0 = context(plan);
  VerifyOptions o = partialOptions();
  o.stability = true;
  const auto problems = [&](const nlohmann::json& p, const char* what) {
    std::vector<Violation> out;
    for (const Violation& v : ofKind(verifyPlan(context(p), o), "prop"))
      if (v.message.find(what) != std::string::npos) out.push_back(v);
    return out;
  };
  const Vec3 top(0, 0, 1);

  // Events that take no time: the prop stands from its subgoal's start to its last one's end.
  plan["options"]["prop_event_seconds"] = 0;
  plan["props"] = {propRecord(c0, top, 0, 0)};
  EXPECT_TRUE(problems(plan, "is not the").empty());
  plan["props"][0]["t_installed"] = c0.subgoals[0].t_begin + 1;
  EXPECT_TRUE(mentions(problems(plan, "is not the"), "t_installed"));
  plan["props"][0]["t_installed"] = c0.subgoals[0].t_begin;
  plan["props"][0]["t_removed"] = c0.subgoals[1].t_end;  // subgoal 1's end, not 0's
  EXPECT_TRUE(mentions(problems(plan, "is not the"), "t_removed"));

  // 600 s an event. S1 goes in before subgoal 0 and out after it, S2 and S3 go in before
  // subgoal 1: subgoal 0 opens with a window of 600 s, subgoal 1 with one of 3 x 600 s (S1's
  // removal, then S2's and S3's installations).
  plan["options"]["prop_event_seconds"] = 600;
  nlohmann::json crewed = withCrewWindow(withCrewWindow(plan, 1, 1800), 0, 600);
  const PlanContext c = context(crewed);
  ASSERT_EQ(c.numSamples(), c0.numSamples() + 2);
  const double T0 = c.subgoals[0].t_begin, T1 = c.subgoals[1].t_begin;
  EXPECT_DOUBLE_EQ(T1, c0.subgoals[1].t_begin + 600);
  nlohmann::json s1 = propRecord(c, top, 0, 0), s2 = propRecord(c, top, 1, 1),
                 s3 = propRecord(c, top, 1, -1);
  s1["t_removed"] = T1 + 600;
  s2["id"] = "S2", s2["t_installed"] = T1 + 600, s2["t_removed"] = c.subgoals[1].t_end + 600;
  s3["id"] = "S3", s3["t_installed"] = T1 + 1200;
  crewed["props"] = {s1, s2, s3};
  EXPECT_TRUE(problems(crewed, "is not the").empty()) << toText(verifyPlan(context(crewed), o));
  EXPECT_TRUE(problems(crewed, "while the crew works").empty());
  EXPECT_DOUBLE_EQ(T0, 0.0);

  // The same times without the windows in the trajectory: the robots move while the crew works.
  nlohmann::json hurried = plan;
  hurried["props"] = crewed["props"];
  const std::vector<Violation> moves = problems(hurried, "while the crew works");
  ASSERT_EQ(moves.size(), 2u) << toText(verifyPlan(context(hurried), o));
  EXPECT_EQ(moves[0].parts, "subgoal 0");
  EXPECT_EQ(moves[1].parts, "subgoal 1");

  // Each prop's times against the schedule: S3 installed first, S2 removed at S1's time.
  crewed["props"][2]["t_installed"] = T1 + 600;
  EXPECT_TRUE(mentions(problems(crewed, "is not the start"), "S3"));
  crewed["props"][2]["t_installed"] = T1 + 1200;
  crewed["props"][1]["t_removed"] = c.subgoals[1].t_end;
  EXPECT_TRUE(mentions(problems(crewed, "is not the end"), "S2"));
  // S1 left standing: subgoal 1's 1800 s are three installations, S2, S3 and S4; a fourth
  // would not fit (the robots move at the window's end).
  crewed["props"][1]["t_removed"] = c.subgoals[1].t_end + 600;
  crewed["props"][0]["removed_after"] = -1, crewed["props"][0]["t_removed"] = -1;
  nlohmann::json s4 = propRecord(c, top, 1, -1);
  s4["id"] = "S4", s4["t_installed"] = T1 + 1200;  // S2 at T1, S3 at T1 + 600, S4 at T1 + 1200
  crewed["props"][1]["t_installed"] = T1, crewed["props"][2]["t_installed"] = T1 + 600;
  crewed["props"].push_back(s4);
  EXPECT_TRUE(problems(crewed, "is not the").empty()) << toText(verifyPlan(context(crewed), o));
  EXPECT_TRUE(problems(crewed, "while the crew works").empty());
  nlohmann::json s5 = propRecord(c, top, 1, -1);
  s5["id"] = "S5", s5["t_installed"] = T1 + 1800;
  crewed["props"].push_back(s5);
  EXPECT_TRUE(problems(crewed, "is not the").empty());
  EXPECT_TRUE(mentions(problems(crewed, "while the crew works"), "subgoal 1"));
}

TEST(VerifyPlan, CollisionBetweenSamplesIsFoundByInterpolation) {
  // The base passes through the placed part between two samples that are both clear of it.
  nlohmann::json plan = pavilionPlan();
  const PlanContext c0 = context(plan);
  const int j = idleSample(plan);
  const Vec3 target = c0.design.parts[c0.design.indexOf("P364")].X_WP.translation();
  for (const int k : {0, 1}) {
    const double dx = k == 0 ? -4.0 : 4.0;
    const Eigen::Vector2d xy = mobileBaseAt(c0, Vec3(target.x() + dx, target.y(), 0));
    plan["trajectory"]["mobile"][j + k][0] = xy.x();
    plan["trajectory"]["mobile"][j + k][1] = xy.y();
  }
  const PlanContext c = context(plan);
  const VerifyReport r = verifyPlan(c, partialOptions());
  const auto collisions = ofKind(r, "collision");
  ASSERT_TRUE(mentions(collisions, "P364")) << toText(r);
  // Found strictly between the two moved samples (the way back to sample j + 2 may cross the
  // part too, depending on where the fixture's trajectory goes next).
  bool between = false;
  for (const Violation& v : collisions)
    if (v.parts.find("P364") != std::string::npos) between |= v.t > c.t[j] && v.t < c.t[j + 1];
  EXPECT_TRUE(between) << toText(r);
}

TEST(VerifyPlan, SkippingByDistanceFindsWhatCheckingEveryStateFinds) {
  // A base driven through the placed part and back, and the arm swung: collisions of several
  // bodies over many states. Checking every pair at every state is the reference.
  nlohmann::json plan = pavilionPlan();
  const PlanContext c0 = context(plan);
  const int j = idleSample(plan);
  const Vec3 target = c0.design.parts[c0.design.indexOf("P364")].X_WP.translation();
  for (const int k : {0, 1, 2}) {
    const double dx = k == 1 ? 4.0 : -4.0;
    const Eigen::Vector2d xy = mobileBaseAt(c0, Vec3(target.x() + dx, target.y() + 0.3 * k, 0));
    plan["trajectory"]["mobile"][j + k][0] = xy.x();
    plan["trajectory"]["mobile"][j + k][1] = xy.y();
  }
  const PlanContext c = context(plan);
  VerifyOptions coarse = partialOptions();  // 5 cm, 2.5 degree: fewer states for the reference
  coarse.max_step = 0.05;
  coarse.max_angle_step = 2.5 * kDegree;
  VerifyOptions every = coarse;
  every.distance_skipping = false;
  const VerifyReport fast = verifyPlan(c, coarse);
  const VerifyReport slow = verifyPlan(c, every);
  const auto a = ofKind(fast, "collision"), b = ofKind(slow, "collision");
  ASSERT_EQ(a.size(), b.size()) << toText(fast) << toText(slow);
  ASSERT_GE(a.size(), 2u) << toText(fast);
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].parts, b[k].parts);
    EXPECT_EQ(a[k].message, b[k].message);
    EXPECT_EQ(a[k].t, b[k].t);
  }
  EXPECT_EQ(fast.states_checked <= slow.states_checked, true);
  EXPECT_LT(fast.distance_queries, slow.distance_queries);
  EXPECT_DOUBLE_EQ(fast.min_distance, slow.min_distance);
}

TEST(VerifyPlan, JointLimitAndTimeViolations) {
  const nlohmann::json good = pavilionPlan();
  const int j = idleSample(good);
  {
    nlohmann::json plan = good;
    const double upper = plan["robots"]["crane"]["upper"][1].get<double>();  // the trolley
    plan["trajectory"]["crane"][j][1] = upper + 0.5;
    const VerifyReport r = verifyPlan(context(plan), partialOptions());
    const auto limits = ofKind(r, "joint_limit");
    ASSERT_EQ(limits.size(), 1u) << toText(r);
    EXPECT_EQ(limits[0].parts, "crane/crane_trolley");
    EXPECT_DOUBLE_EQ(limits[0].t, plan["trajectory"]["t"][j].get<double>());
  }
  {
    nlohmann::json plan = good;  // a sample at the time of the one before
    plan["trajectory"]["t"][j] = plan["trajectory"]["t"][j - 1];
    const VerifyReport r = verifyPlan(context(plan), partialOptions());
    EXPECT_FALSE(ofKind(r, "time").empty()) << toText(r);
  }
  {
    nlohmann::json plan = good;  // the whole subgoal 1 squeezed into a tenth of its time
    auto& t = plan["trajectory"]["t"];
    const double t0 = plan["subgoals"][1]["t_begin"].get<double>();
    for (auto& ti : t)
      if (ti.get<double>() > t0) ti = t0 + 0.1 * (ti.get<double>() - t0);
    // Keep the grasp, placement and subgoal times on the grid.
    auto squeeze = [&](nlohmann::json& v) {
      if (v.get<double>() > t0) v = t0 + 0.1 * (v.get<double>() - t0);
    };
    for (auto& g : plan["grasps"]) {
      squeeze(g["t_begin"]);
      squeeze(g["t_end"]);
    }
    for (auto& p : plan["placements"]) squeeze(p["t"]);
    squeeze(plan["subgoals"][1]["t_end"]);
    const VerifyReport r = verifyPlan(context(plan), partialOptions());
    EXPECT_FALSE(ofKind(r, "velocity").empty()) << toText(r);
    EXPECT_TRUE(ofKind(r, "time").empty()) << toText(r);
    EXPECT_TRUE(ofKind(r, "grasp").empty()) << toText(r);
  }
}

TEST(VerifyPlan, PlacementAndSupportViolations) {
  const nlohmann::json good = pavilionPlan();
  {
    nlohmann::json plan = good;  // placed twice
    nlohmann::json again = plan["placements"][1];
    again["t"] = plan["trajectory"]["t"].back();
    plan["placements"].push_back(again);
    const VerifyReport r = verifyPlan(context(plan), partialOptions());
    const auto v = ofKind(r, "placement");
    ASSERT_EQ(v.size(), 1u) << toText(r);
    EXPECT_EQ(v[0].parts, "P347");
    EXPECT_NE(v[0].message.find("placed 2 times"), std::string::npos);
  }
  {
    nlohmann::json plan = good;  // P364 never placed: P347 then has no support
    plan["placements"].erase(0);
    const PlanContext c = context(plan);
    const int p364 = c.design.indexOf("P364"), p347 = c.design.indexOf("P347");
    ASSERT_TRUE(c.design.parts[p364].ground);
    ASSERT_FALSE(c.design.parts[p347].ground);
    const auto& nb = c.design.neighbours[p347];
    ASSERT_TRUE(std::find(nb.begin(), nb.end(), p364) != nb.end());
    const VerifyReport r = verifyPlan(c, partialOptions());
    const auto placement = ofKind(r, "placement");
    ASSERT_EQ(placement.size(), 1u) << toText(r);
    EXPECT_EQ(placement[0].parts, "P364");
    const auto support = ofKind(r, "support");
    ASSERT_EQ(support.size(), 1u) << toText(r);
    EXPECT_EQ(support[0].parts, "P347");
  }
}

TEST(VerifyPlan, GraspViolations) {
  const nlohmann::json good = pavilionPlan();
  auto graspOf = [](nlohmann::json& plan, const std::string& part, const std::string& robot) {
    for (auto& g : plan["grasps"])
      if (g["part"] == part && g["robot"] == robot) return &g;
    ADD_FAILURE() << "no grasp of " << part << " by " << robot;
    return &plan["grasps"][0];
  };
  {
    nlohmann::json plan = good;  // the mobile robot grasps P364 5 cm off where the crane has it
    auto& p = (*graspOf(plan, "P364", "mobile"))["p_HP"];
    p[0] = p[0].get<double>() + 0.05;
    const VerifyReport r = verifyPlan(context(plan), partialOptions());
    const auto v = ofKind(r, "handover");
    EXPECT_TRUE(mentions(v, "off by 50.0")) << toText(r);
    EXPECT_TRUE(mentions(v, "mobile's tool is 49.")) << toText(r);
    EXPECT_TRUE(mentions(ofKind(r, "target"), "P364")) << toText(r);
  }
  {
    nlohmann::json plan = good;  // the stock pose 2 cm away from where the crane picks it
    auto& stock = plan["site"]["stock"];
    for (auto& s : stock)
      if (s["part"] == "P347") s["X_WP"][2] = s["X_WP"][2].get<double>() + 0.02;
    const VerifyReport r = verifyPlan(context(plan), partialOptions());
    const auto v = ofKind(r, "pick");
    ASSERT_EQ(v.size(), 1u) << toText(r);
    EXPECT_EQ(v[0].parts, "P347, crane");
  }
  {
    nlohmann::json plan = good;  // a gap between the crane's and the mobile robot's grasp
    auto& g = *graspOf(plan, "P347", "crane");
    const int k = sampleIndex(plan, g["t_end"].get<double>());
    g["t_end"] = plan["trajectory"]["t"][k - 1];
    const VerifyReport r = verifyPlan(context(plan), partialOptions());
    EXPECT_TRUE(mentions(ofKind(r, "grasp"), "gap")) << toText(r);
  }
}

TEST(VerifyPlan, StabilityReport) {
  const PlanContext c = context(pavilionPlan());
  VerifyOptions o = partialOptions();
  o.stability = true;
  const VerifyReport r = verifyPlan(c, o);
  EXPECT_TRUE(r.stability_checked);
  EXPECT_TRUE(r.ok) << toText(r);  // information only
  o.require_stable = true;
  const VerifyReport s = verifyPlan(c, o);
  EXPECT_EQ(ofKind(s, "unstable").size(), s.unstable_steps.size());
  EXPECT_EQ(s.ok, s.unstable_steps.empty());
  for (const UnstableStep& u : s.unstable_steps) EXPECT_FALSE(u.unbalanced.empty());
}

TEST(LoadPlan, RejectsBadInputNamingThePath) {
  const nlohmann::json good = pavilionPlan();
  auto expectError = [&](nlohmann::json plan, const std::string& where) {
    try {
      context(plan);
      ADD_FAILURE() << "no error for " << where;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), where) << e.what();
      EXPECT_EQ(e.file(), "fixture.plan.json");
    }
  };
  {
    nlohmann::json p = good;
    p["version"] = 2;
    expectError(p, "/version");
  }
  {
    nlohmann::json p = good;
    p.erase("grasps");
    expectError(p, "");
  }
  {
    nlohmann::json p = good;
    p["design"]["hash"] = "fnv1a64:0000000000000000";
    expectError(p, "/design/hash");
  }
  {
    nlohmann::json p = good;
    p["trajectory"]["crane"][3].erase(0);
    expectError(p, "/trajectory/crane/3");
  }
  {
    nlohmann::json p = good;
    p["placements"][0]["part"] = "NOPE";
    expectError(p, "/placements/0/part");
  }
  {
    nlohmann::json p = good;
    p["robots"]["mobile"]["joints"][2] = "wheel";
    expectError(p, "/robots/mobile/joints/2");
  }
}

// Issue 18: a plan may not declare its parts' overlaps allowed (options.contact_tolerance is its
// claim, read as the planner reads it: a number in [0, 0.01] m).
TEST(VerifyPlan, RefusesAContactToleranceClaimOutOfBounds) {
  auto whereOf = [](const nlohmann::json& value) {
    nlohmann::json plan = pavilionPlan();
    plan["options"]["contact_tolerance"] = value;
    try {
      verifyPlan(context(plan), partialOptions());
    } catch (const InputError& e) {
      return e.where() + ": " + e.what();
    }
    return std::string("accepted");
  };
  EXPECT_NE(whereOf(1.0).find("fixture.plan.json: /options/contact_tolerance: 1.0 is not in [0, "
                              "0.01] m"),
            std::string::npos)
      << whereOf(1.0);
  EXPECT_NE(whereOf("0.001").find("expected a number, got string"), std::string::npos);
  EXPECT_NE(whereOf(-1e-3).find("/options/contact_tolerance"), std::string::npos);
  EXPECT_EQ(whereOf(0.002), "accepted");
  // Given explicitly, the option replaces the claim (which is then not read).
  nlohmann::json plan = pavilionPlan();
  plan["options"]["contact_tolerance"] = 1.0;
  VerifyOptions o = partialOptions();
  o.contact_tolerance = 1e-3;
  EXPECT_TRUE(verifyPlan(context(plan), o).ok);
}

// Issue 18: a motion too large to check is a violation, not a hang, and the states of a sweep
// and of the robustness replays are bounded.
TEST(VerifyPlan, MotionTooLargeToCheckAndStateBudgets) {
  nlohmann::json plan = pavilionPlan();
  const int j = idleSample(plan);
  plan["trajectory"]["mobile"][j][0] = 1e29;
  const VerifyReport r = verifyPlan(context(plan), partialOptions());
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(mentions(ofKind(r, "collision"), "not checked: between t =")) << toText(r);

  const PlanContext c = context(pavilionPlan());
  SweepOptions so = sweepOptions(partialOptions(), c);
  so.max_states = 10;
  const SweepResult stopped =
      CollisionSweep(c, so, planRobots(c)).run(0, c.numSamples() - 1, [](const SweepPair&) {});
  EXPECT_GE(stopped.stopped_at, 0);
  EXPECT_LE(stopped.states_checked, 10);
  EXPECT_FALSE(stopped.complete());

  RobustnessOptions ro;
  ro.samples = 2;
  const RobustnessReport unchecked = checkRobustness(c, so, ro);
  ASSERT_TRUE(unchecked.checked);
  EXPECT_GT(unchecked.samples, 0);
  EXPECT_EQ(unchecked.free_samples, 0);  // not checked is not collision-free
  bool says = false;
  for (const PlacementRobustness& p : unchecked.per_placement)
    says |= p.collision.find("not checked") != std::string::npos;
  EXPECT_TRUE(says);
}

// Makes the committed fixture plan (pavilionPlanFile) again, into $BAUSTELLE_VERIFY_WRITE_PLAN.
TEST(Fixture, WritesThePlanWhenAsked) {
  const char* path = std::getenv("BAUSTELLE_VERIFY_WRITE_PLAN");
  if (path == nullptr) GTEST_SKIP() << "BAUSTELLE_VERIFY_WRITE_PLAN not set";
  std::ofstream out(path);
  out << test::makePlan(test::pavilion(), {"P364", "P347"}).dump(1);
  ASSERT_TRUE(out.good()) << path;
}

}  // namespace
}  // namespace baustelle::verify
