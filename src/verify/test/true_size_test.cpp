// True size (issue 13, "Tests that must exist" for the verifier): plans made by hand on a wall
// of three touching bricks at 100% (part_scale 1.0), P000 | P001 | P002 along x, with the design's
// interfaces P000-P001 and P001-P002 (P000 and P002 share none) and every brick on the ground.
// The crane carries each brick from its stock to its target through part poses the test chooses
// (exact inverse kinematics of the crane), the mobile robot waits at its start. Each test changes
// one thing (how deep a part goes into which other part, how far it leaves its insertion line,
// how close it passes a placed part) and checks the verifier's verdict, the violations' kinds and
// the parts they name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/hash.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"
#include "plan/plan_io.hpp"
#include "plan_fixture.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"
#include "robot/urdf.hpp"
#include "site/layout.hpp"
#include "verify/verify.hpp"
#include "violations.hpp"

namespace baustelle::verify {
namespace {

using test::dataDir;
using test::fileText;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTransit = 1.5;  // m: height of a carried part's centroid between stock and wall

struct Site {
  Design design;
  RobotModel crane, mobile;
  SiteLayout layout;
  int hook = -1;  // the crane's tool frame
};

// The 3-brick wall and its site at true size, built once per process.
const Site& site() {
  static const Site s = [] {
    Site out;
    out.design = generateDesign("wall", {{"bricks", 3}, {"courses", 1}}, 1);
    out.crane = loadUrdf(dataDir() + "/robots/crane.urdf");
    out.mobile = loadUrdf(dataDir() + "/robots/mobile.urdf");
    SiteOptions options;
    options.part_scale = 1.0;
    out.layout = computeSiteLayout(out.design, out.crane, out.mobile, options);
    out.hook = out.crane.frameIndex("crane_hook");
    return out;
  }();
  return s;
}

const Pose& target(const std::string& id) {
  const Site& s = site();
  return s.design.parts[s.design.indexOf(id)].X_WP;
}

// X moved by (dx, dy, dz) in the world.
Pose shifted(const Pose& X, double dx, double dy, double dz) {
  Pose out = X;
  out.translation() += Vec3(dx, dy, dz);
  return out;
}

// X turned about the world z axis through its origin.
Pose yawed(const Pose& X, double angle) {
  Pose out = X;
  out.linear() = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix() * X.linear();
  return out;
}

// X with its origin at height z.
Pose atHeight(const Pose& X, double z) { return shifted(X, 0, 0, z - X.translation().z()); }

double wrapNear(double angle, double reference) {
  return angle + 2 * kPi * std::round((reference - angle) / (2 * kPi));
}

// The crane configuration that puts its hook at X_WH (a rotation about z), the slew and hook yaw
// taken nearest to `near`'s. Checked against forward kinematics.
Eigen::VectorXd craneAt(const Pose& X_WH, const Eigen::VectorXd& near) {
  const Site& s = site();
  const Pose X_BH = s.layout.crane_X_WB.inverse() * X_WH;
  const Vec3 p = X_BH.translation();
  const Mat3 R = X_BH.linear();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(s.crane.nq);
  q[0] = wrapNear(std::atan2(p.y(), p.x()), near[0]);  // crane_slew
  q[1] = std::hypot(p.x(), p.y());                     // crane_trolley
  q[2] = p.z() + 0.3;                                  // crane_hoist: the hook is 0.3 m below
  q[3] = wrapNear(std::atan2(R(1, 0), R(0, 0)) - q[0], near[3]);  // crane_hook_yaw
  RobotData d(s.crane);
  d.X_WB = s.layout.crane_X_WB;
  forwardKinematics(s.crane, d, q);
  const Pose X = framePose(d, s.hook);
  EXPECT_LT((X.translation() - X_WH.translation()).norm(), 1e-9);
  EXPECT_LT(rotationAngle(X.linear(), X_WH.linear()), 1e-9);
  return q;
}

// A plan written subgoal by subgoal: the crane carries one brick per subgoal.
class PlanBuilder {
 public:
  PlanBuilder() : writer_(startPlan()) {
    q_crane_ = site().layout.crane_q_start;
    q_mobile_ = site().layout.mobile_q_start;
  }

  // Carries part `id` from its stock (lifted to kTransit) through the part poses `via` to its
  // target, places it there and lifts the hook 1 m. With line_from >= 0 the placement records an
  // insertion along +z from via[line_from] (whose height above the target is the distance).
  // The hook reaches via[spin_at] turning its yaw a full extra turn (the same pose).
  void carry(const std::string& id, const std::vector<Pose>& via, int line_from = -1,
             int spin_at = -1) {
    const Site& s = site();
    const int part = s.design.indexOf(id);
    const Pose& X_stock = s.layout.X_WP_stock[part];
    double top = -1e30;  // the stocked part's top face
    for (const Vec3& v : s.design.parts[part].geometry.vertices)
      top = std::max(top, (X_stock * v).z());
    Pose X_WH_pick = Pose::Identity();
    X_WH_pick.linear() = X_stock.linear();
    X_WH_pick.translation() = Vec3(X_stock.translation().x(), X_stock.translation().y(), top);
    const Pose X_HP = X_WH_pick.inverse() * X_stock;
    const Pose X_PH = X_HP.inverse();
    const Pose X_WH_lift = atHeight(X_stock, kTransit) * X_PH;

    plan::SubgoalBlock b;
    const int k = static_cast<int>(writer_.plan().subgoals.size());
    const double t0 = writer_.plan().trajectory.t.back();
    double t = t0;
    auto sample = [&](const Pose& X_WH, double turn = 0) {
      Eigen::VectorXd near = q_crane_;
      near[3] += turn;
      const Eigen::VectorXd q = craneAt(X_WH, near);
      double dt = 0.5;
      for (int j = 0; j < s.crane.nq; ++j)
        dt = std::max(dt, std::abs(q[j] - q_crane_[j]) / (0.5 * s.crane.velocity_limit[j]));
      t += dt;
      b.samples.t.push_back(t);
      b.samples.q[kCrane].push_back(q);
      b.samples.q[kMobile].push_back(q_mobile_);
      q_crane_ = q;
      return t;
    };
    sample(X_WH_lift);  // the hook over the stock
    const double t_pick = sample(X_WH_pick);
    sample(X_WH_lift);
    double t_line = -1;
    for (std::size_t i = 0; i < via.size(); ++i) {
      const double ti = sample(via[i] * X_PH, static_cast<int>(i) == spin_at ? 2 * kPi : 0.0);
      if (static_cast<int>(i) == line_from) t_line = ti;
    }
    const Pose& X_target = s.design.parts[part].X_WP;
    const double t_place = sample(X_target * X_PH);
    sample(shifted(X_target * X_PH, 0, 0, 1.0));

    const Quat qr(X_HP.linear());
    const Vec3 p = X_HP.translation();
    b.grasps.push_back(
        {id, kCrane, t_pick, t_place, {p.x(), p.y(), p.z()}, {qr.w(), qr.x(), qr.y(), qr.z()}, k});
    std::optional<plan::InsertionRecord> insertion;
    if (line_from >= 0)
      insertion = plan::InsertionRecord{
          {0, 0, 1}, via[line_from].translation().z() - X_target.translation().z(), t_line};
    b.placements.push_back({id, t_place, k, insertion});
    b.subgoal.index = k;
    b.subgoal.parts = {id};
    b.subgoal.skeleton = "(hand-made)";
    b.subgoal.t_begin = t0;
    b.subgoal.t_end = t;
    writer_.append(std::move(b));
    placed_.push_back(id);
  }

  // The plan's context as the verifier reads it.
  PlanContext context(const nlohmann::json& options = nlohmann::json::object()) {
    plan::Plan plan = writer_.plan();
    plan.header.options.update(options);
    plan.status.unplaced.clear();
    for (const Part& part : site().design.parts)
      if (std::find(placed_.begin(), placed_.end(), part.id) == placed_.end())
        plan.status.unplaced.push_back({part.id, "not planned by the test"});
    plan.status.complete = plan.status.unplaced.empty();
    return planContext(std::move(plan), "true_size.plan.json", "", dataDir());
  }

 private:
  static plan::Plan startPlan() {
    const Site& s = site();
    const std::string crane_path = dataDir() + "/robots/crane.urdf";
    const std::string mobile_path = dataDir() + "/robots/mobile.urdf";
    plan::Header h;
    h.design = {s.design.name, s.design.size(), fnv1a64(designToJson(s.design)), std::nullopt,
                s.design.origin};
    auto robot = [](const RobotModel& m, const std::string& urdf, const std::string& path,
                    const Pose& X_WB, const std::string& tool, const Eigen::VectorXd& lower,
                    const Eigen::VectorXd& upper) {
      plan::RobotRecord r{urdf, fnv1a64(fileText(path)), plan::toRecord(X_WB), tool, {}, {}, {}};
      for (int i = 0; i < m.nq; ++i) r.joints.push_back(m.qName(i));
      r.lower = test::limits(lower);
      r.upper = test::limits(upper);
      return r;
    };
    const SiteLayout& l = s.layout;
    h.robots[kCrane] = robot(s.crane, "robots/crane.urdf", crane_path, l.crane_X_WB, "crane_hook",
                             l.crane_q_lower, l.crane_q_upper);
    h.robots[kMobile] = robot(s.mobile, "robots/mobile.urdf", mobile_path, l.mobile_X_WB,
                              "mobile_gripper", l.mobile_q_lower, l.mobile_q_upper);
    h.site.part_scale = 1.0;  // true size: the bricks touch at their targets
    for (int p = 0; p < s.design.size(); ++p)
      h.site.stock.push_back({s.design.parts[p].id, plan::toRecord(l.X_WP_stock[p])});
    h.options = {{"test", "true size"}};
    h.seed = 1;
    return plan::startPlan(h, l.crane_q_start, l.mobile_q_start);
  }

  plan::PlanWriter writer_;
  Eigen::VectorXd q_crane_, q_mobile_;
  std::vector<std::string> placed_;
};

VerifyOptions options() {
  VerifyOptions o;
  o.allow_incomplete = true;  // most plans place two of the three bricks
  o.stability = false;
  return o;
}

using test::ofKind;

// P000 straight down onto its target.
void placeP000(PlanBuilder& b) { b.carry("P000", {atHeight(target("P000"), kTransit)}); }

// P000, then `part` lowered to the ground at `slot` (a part pose), lifted again and placed.
PlanContext slotPlan(const std::string& part, const Pose& slot,
                     const nlohmann::json& plan_options = nlohmann::json::object()) {
  PlanBuilder b;
  placeP000(b);
  b.carry(part, {atHeight(slot, kTransit), slot, atHeight(slot, kTransit),
                 atHeight(target(part), kTransit)});
  return b.context(plan_options);
}

// P000, then P001 lowered at its target moved `depth` into P000 (along -x), sliding down its
// face, and moved sideways onto its target at the ground.
PlanContext neighbourPlan(double depth,
                          const nlohmann::json& plan_options = nlohmann::json::object()) {
  PlanBuilder b;
  placeP000(b);
  const Pose into = shifted(target("P001"), -depth, 0, 0);
  b.carry("P001", {atHeight(into, kTransit), into});
  return b.context(plan_options);
}

// P000, then P002 lowered into P001's slot moved `depth` into P000: P002 and P000 share no
// interface.
PlanContext nonNeighbourPlan(double depth,
                             const nlohmann::json& plan_options = nlohmann::json::object()) {
  return slotPlan("P002", shifted(target("P001"), -depth, 0, 0), plan_options);
}

TEST(TrueSize, TheWallTouchesWithInterfacesOnlyBetweenNeighbours) {
  // The premise of the contact tests: the bricks touch at true size, P000-P001 and P001-P002 are
  // interfaces, P000-P002 is none, every brick is a ground part.
  const Design& d = site().design;
  ASSERT_EQ(d.size(), 3);
  auto interface = [&](const std::string& a, const std::string& b) {
    const int i = d.indexOf(a), j = d.indexOf(b);
    return std::any_of(d.interfaces.begin(), d.interfaces.end(), [&](const Interface& f) {
      return (f.a == i && f.b == j) || (f.a == j && f.b == i);
    });
  };
  EXPECT_TRUE(interface("P000", "P001"));
  EXPECT_TRUE(interface("P001", "P002"));
  EXPECT_FALSE(interface("P000", "P002"));
  for (const Part& p : d.parts) EXPECT_TRUE(p.ground) << p.id;
  EXPECT_NEAR(target("P001").translation().x() - target("P000").translation().x(), 0.5, 1e-12);
  EXPECT_TRUE(site().layout.reach.ok()) << site().layout.reach.summary();
}

TEST(TrueSize, PlanWithoutPenetrationVerifies) {
  // The reference for the tests below: P000 and P001 placed flush, P002 not planned. A verifier
  // that counted the flush faces (distance 0) or the bricks on the ground as collisions, or
  // missed the plan's own records, fails here.
  PlanBuilder b;
  placeP000(b);
  b.carry("P001", {atHeight(target("P001"), kTransit)});
  const PlanContext c = b.context();
  const VerifyReport r = verifyPlan(c, options());
  EXPECT_TRUE(r.ok) << toText(r);
  EXPECT_EQ(r.parts_placed, 2);
  // The flush faces were measured: P001 ends at distance 0 from P000.
  EXPECT_NEAR(r.min_distance, 0, 1e-6) << toText(r);
}

TEST(TrueSize, RejectsTwoMillimetresIntoANonNeighbour) {
  // P002 slides down P000's face 2 mm deep; they share no interface, so the 1 mm penetration
  // tolerance applies. A verifier that missed the overlap, or allowed contact with any part,
  // fails the first assertions; one that named the wrong parts or kind fails the others.
  const VerifyReport r = verifyPlan(nonNeighbourPlan(2e-3), options());
  EXPECT_FALSE(r.ok);
  const auto collisions = ofKind(r, "collision");
  ASSERT_EQ(collisions.size(), r.violations.size()) << toText(r);  // only collisions
  ASSERT_FALSE(collisions.empty());
  for (const Violation& v : collisions) {
    EXPECT_EQ(v.parts, "P002, P000") << toText(r);
    EXPECT_NE(v.message.find("overlap by 2 mm"), std::string::npos) << v.message;
  }
  EXPECT_NEAR(r.min_distance, -2e-3, 1e-6);
}

TEST(TrueSize, RejectsThreeMillimetresIntoAnInterfaceNeighbour) {
  // P001 slides down P000's face 3 mm deep, beyond the 1 mm contact tolerance of interface
  // partners. A verifier that let partners penetrate without bound fails here.
  const VerifyReport r = verifyPlan(neighbourPlan(3e-3), options());
  EXPECT_FALSE(r.ok);
  const auto collisions = ofKind(r, "collision");
  ASSERT_EQ(collisions.size(), r.violations.size()) << toText(r);
  ASSERT_FALSE(collisions.empty());
  for (const Violation& v : collisions) {
    EXPECT_EQ(v.parts, "P001, P000") << toText(r);
    EXPECT_NE(v.message.find("overlap by 3 mm"), std::string::npos) << v.message;
  }
}

TEST(TrueSize, AcceptsHalfAMillimetreOnADeclaredInterface) {
  // The same slide 0.5 mm deep: within the contact tolerance, the plan verifies. A verifier with
  // no contact tolerance (or one that measured the partner pair wrongly) fails; min_distance
  // shows the overlap was measured rather than skipped.
  const VerifyReport r = verifyPlan(neighbourPlan(0.5e-3), options());
  EXPECT_TRUE(r.ok) << toText(r);
  EXPECT_NEAR(r.min_distance, -0.5e-3, 1e-6) << toText(r);
}

TEST(TrueSize, ContactToleranceAppliesOnlyToInterfacePartners) {
  // With the contact tolerance raised to 2.5 mm (as an option, and as the plan's claim), 2 mm
  // into the partner P000 verifies, 2 mm into the non-partner P000 (moving P002) still does
  // not. A verifier that gave every pair the contact tolerance, or gave it to none, fails one of
  // the two.
  VerifyOptions o = options();
  o.contact_tolerance = 2.5e-3;
  const VerifyReport partner = verifyPlan(neighbourPlan(2e-3), o);
  EXPECT_TRUE(partner.ok) << toText(partner);
  const VerifyReport other = verifyPlan(nonNeighbourPlan(2e-3), o);
  EXPECT_FALSE(other.ok);
  ASSERT_FALSE(ofKind(other, "collision").empty()) << toText(other);
  EXPECT_EQ(ofKind(other, "collision")[0].parts, "P002, P000");

  // The plan's own claim (options.contact_tolerance) when the verifier is not given one; with
  // the default claim 2 mm into the partner is a collision.
  const nlohmann::json claim = {{"contact_tolerance", 2.5e-3}};
  EXPECT_TRUE(verifyPlan(neighbourPlan(2e-3, claim), options()).ok);
  EXPECT_FALSE(verifyPlan(nonNeighbourPlan(2e-3, claim), options()).ok);
  EXPECT_FALSE(verifyPlan(neighbourPlan(2e-3), options()).ok);
}

// P000, then P001 inserted along +z over the last `line` m, with the sample `offset` (a part
// pose change) applied at mid-line.
PlanContext insertionPlan(double line, double mid, const Vec3& offset, double yaw = 0) {
  PlanBuilder b;
  placeP000(b);
  const Pose& X = target("P001");
  std::vector<Pose> via = {atHeight(X, kTransit), shifted(X, 0, 0, line),
                           yawed(shifted(X, offset.x(), offset.y(), mid + offset.z()), yaw)};
  if (yaw != 0) via.push_back(shifted(X, 0, 0, 0.21));  // turned back above the wall
  b.carry("P001", via, 1);
  return b.context();
}

TEST(TrueSize, FinalApproachAlongTheRecordedInsertionLine) {
  // Straight down the recorded line: verifies, and the line's direction (+z) leaves P001's
  // target without entering P000 or the ground. A verifier that rejected a correct insertion
  // (wrong line origin, direction or distance handling) fails here.
  {
    const PlanContext c = insertionPlan(0.1, 0.05, Vec3::Zero());
    ASSERT_TRUE(c.plan.placements[1].insertion.has_value());
    EXPECT_DOUBLE_EQ(c.plan.placements[1].insertion->distance, 0.1);
    const VerifyReport r = verifyPlan(c, options());
    EXPECT_TRUE(r.ok) << toText(r);
  }
  // 5 mm sideways (along y: no collision) halfway down: the insertion check alone rejects it,
  // naming P001 and the offset. A verifier without the insertion check, or one measuring the
  // offset along the line instead of across it, fails here.
  {
    const VerifyReport r = verifyPlan(insertionPlan(0.1, 0.05, Vec3(0, 5e-3, 0)), options());
    EXPECT_FALSE(r.ok);
    const auto v = ofKind(r, "insertion");
    ASSERT_EQ(v.size(), 1u) << toText(r);
    ASSERT_EQ(r.violations.size(), 1u) << toText(r);
    EXPECT_EQ(v[0].parts, "P001");
    EXPECT_NE(v[0].message.find("off its insertion line by 5.00 mm"), std::string::npos)
        << v[0].message;
  }
  // The same motion recorded with a line only 3 cm long: the sample 5 cm up is beyond the
  // line's start, off it. A verifier that did not bound the line by its distance fails here.
  {
    PlanBuilder b;
    placeP000(b);
    const Pose& X = target("P001");
    b.carry("P001", {atHeight(X, kTransit), shifted(X, 0, 0, 0.1), shifted(X, 0, 0, 0.05)}, 2);
    const PlanContext c0 = b.context();
    plan::Plan p = c0.plan;
    p.placements[1].insertion->distance = 0.03;
    p.placements[1].insertion->t_begin = c0.t[c0.placements[1].sample - 2];  // at 10 cm
    const VerifyReport r =
        verifyPlan(planContext(p, "true_size.plan.json", "", dataDir()), options());
    const auto v = ofKind(r, "insertion");
    ASSERT_EQ(v.size(), 1u) << toText(r);
    EXPECT_NE(v[0].message.find("by 70.00 mm"), std::string::npos) << v[0].message;
  }
  // Turned by 1 degree about z on the line (40 cm long, turned back 1 cm above the wall, so it
  // touches nothing): the part's orientation must stay its target's. A verifier that checked
  // only the position fails here.
  {
    const VerifyReport r =
        verifyPlan(insertionPlan(0.4, 0.25, Vec3::Zero(), 1.0 * kDegree), options());
    const auto v = ofKind(r, "insertion");
    ASSERT_EQ(v.size(), 1u) << toText(r);
    EXPECT_EQ(r.violations.size(), 1u) << toText(r);
    EXPECT_EQ(v[0].parts, "P001");
  }
}

// P000, then P002 lowered to the ground beside P000's outer face (-x) and then beside its inner
// face (+x, in P001's empty slot), `gap` away from it each time, and placed.
PlanContext passingPlan(double gap) {
  PlanBuilder b;
  placeP000(b);
  const Pose outside = shifted(target("P000"), -0.5 - gap, 0, 0);
  const Pose inside = shifted(target("P001"), gap, 0, 0);
  b.carry("P002", {atHeight(outside, kTransit), outside, atHeight(outside, kTransit),
                   atHeight(inside, kTransit), inside, atHeight(inside, kTransit),
                   atHeight(target("P002"), kTransit)});
  return b.context();
}

VerifyOptions robustnessOptions(int samples, std::uint64_t seed) {
  VerifyOptions o = options();
  o.clearance_window = 0.5;
  o.robustness.samples = samples;  // defaults: 5 mm and 0.2 degree
  o.robustness.seed = seed;
  EXPECT_DOUBLE_EQ(o.robustness.position_error, 5e-3);
  EXPECT_NEAR(o.robustness.angle_error, 0.2 * kDegree, 1e-15);
  return o;
}

TEST(TrueSize, RobustnessFailsA1mmPassAndPassesA10cmPass) {
  constexpr int kSamples = 20;
  // 1 mm from P000 on both sides: nominally collision-free (the plan verifies, its clearance
  // report says 1 mm, between P002 and P000), but with the bases and joints off by 5 mm and 0.2
  // degree most replays of P002's placement hit P000; P000's own placement, near nothing, stays
  // free in every replay. A robustness check that did not perturb, perturbed too little, or
  // replayed without the placed part fails here.
  const PlanContext tight = passingPlan(1e-3);
  const VerifyReport a = verifyPlan(tight, robustnessOptions(kSamples, 7));
  EXPECT_TRUE(a.ok) << toText(a);
  ASSERT_EQ(a.clearance.size(), 2u);
  EXPECT_NEAR(a.clearance[1].min_distance, 1e-3, 1e-6) << toText(a);
  EXPECT_EQ(a.clearance[1].between, "P002, P000");
  const RobustnessReport& ra = a.robustness;
  ASSERT_TRUE(ra.checked);
  ASSERT_EQ(ra.per_placement.size(), 2u);
  EXPECT_EQ(ra.per_placement[0].parts, "P000");
  EXPECT_EQ(ra.per_placement[0].free, kSamples) << ra.per_placement[0].collision;
  EXPECT_EQ(ra.per_placement[1].parts, "P002");
  EXPECT_EQ(ra.per_placement[1].samples, kSamples);
  EXPECT_LT(ra.per_placement[1].free, kSamples / 2) << toText(a);
  EXPECT_NE(ra.per_placement[1].collision.find("P002, P000"), std::string::npos)
      << ra.per_placement[1].collision;
  EXPECT_EQ(ra.robust_placements, 1);
  EXPECT_DOUBLE_EQ(ra.share(), 0.5);
  EXPECT_EQ(ra.samples, 2 * kSamples);
  EXPECT_EQ(ra.free_samples, kSamples + ra.per_placement[1].free);

  // 10 cm from P000: every replay is free. A check that counted the design's own contacts
  // (P002 on the ground, the hook on the bricks) or perturbed far beyond the errors fails here.
  const VerifyReport b = verifyPlan(passingPlan(0.1), robustnessOptions(kSamples, 7));
  EXPECT_TRUE(b.ok) << toText(b);
  EXPECT_NEAR(b.clearance[1].min_distance, 0.1, 1e-6) << toText(b);
  EXPECT_EQ(b.robustness.robust_placements, 2) << toText(b);
  EXPECT_EQ(b.robustness.free_samples, 2 * kSamples) << toText(b);
  EXPECT_DOUBLE_EQ(b.robustness.share(), 1.0);

  // Seeded: the same seed gives the same replays, another seed other ones. A check drawing from
  // an unseeded or shared generator fails the first.
  const RobustnessReport again = verifyPlan(tight, robustnessOptions(kSamples, 7)).robustness;
  ASSERT_EQ(again.per_placement.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(again.per_placement[k].free, ra.per_placement[k].free);
    EXPECT_EQ(again.per_placement[k].collision, ra.per_placement[k].collision);
  }
  const RobustnessReport other = verifyPlan(tight, robustnessOptions(kSamples, 8)).robustness;
  ASSERT_EQ(other.per_placement.size(), 2u);
  EXPECT_NE(other.per_placement[1].collision, ra.per_placement[1].collision);
  EXPECT_LT(other.per_placement[1].free, kSamples / 2);
}

TEST(TrueSize, InsertionLineIsCheckedBetweenSamples) {
  // Every sample on the 50 cm line with the target's orientation, but between the samples 50 and
  // 30 cm up the hook yaw makes a full turn (above the wall: nothing is hit): the part turns
  // about its axis on the line. A verifier that checked the line only at the samples accepts
  // this plan (it did, before the insertion check looked at the interpolated states).
  PlanBuilder b;
  placeP000(b);
  const Pose& X = target("P001");
  b.carry("P001", {atHeight(X, kTransit), shifted(X, 0, 0, 0.5), shifted(X, 0, 0, 0.3)}, 1, 2);
  const PlanContext c = b.context();
  const int k = c.placements[1].sample;
  ASSERT_NEAR(c.q[kCrane][k - 1][3] - c.q[kCrane][k - 2][3], 2 * kPi, 1e-9);  // the turn
  const VerifyReport r = verifyPlan(c, options());
  EXPECT_FALSE(r.ok);
  const auto v = ofKind(r, "insertion");
  ASSERT_EQ(v.size(), 1u) << toText(r);
  EXPECT_EQ(r.violations.size(), 1u) << toText(r);  // no collision: only the insertion check
  EXPECT_EQ(v[0].parts, "P001");
  EXPECT_GT(v[0].t, c.t[k - 2]);
  EXPECT_LT(v[0].t, c.t[k - 1]);
  // The same plan without the turn verifies.
  PlanBuilder straight;
  placeP000(straight);
  straight.carry("P001", {atHeight(X, kTransit), shifted(X, 0, 0, 0.5), shifted(X, 0, 0, 0.3)}, 1);
  const VerifyReport s = verifyPlan(straight.context(), options());
  EXPECT_TRUE(s.ok) << toText(s);
}

// P001's pose `gap` beside P000's outer face (-x: about 1 m from P001's own target; a
// negative gap goes into P000).
Pose outerSlot(double gap) { return shifted(target("P000"), -0.5 - gap, 0, 0); }

TEST(TrueSize, ContactToleranceAppliesOnlyNearTheTarget) {
  // The contact tolerance raised to 5 mm (as an option, and as the plan's claim). P001 4 mm into
  // P000's outer face, 1 m from its own target, is a brush against its partner on the way, not
  // its insertion: a collision naming both parts. A verifier that gave interface partners the
  // contact tolerance anywhere accepts it (it did, before SweepOptions::contact_distance).
  VerifyOptions o = options();
  o.contact_tolerance = 5e-3;
  const nlohmann::json claim = {{"contact_tolerance", 5e-3}};
  for (const VerifyReport& r : {verifyPlan(slotPlan("P001", outerSlot(-4e-3)), o),
                                verifyPlan(slotPlan("P001", outerSlot(-4e-3), claim), options())}) {
    EXPECT_FALSE(r.ok);
    const auto collisions = ofKind(r, "collision");
    ASSERT_EQ(collisions.size(), r.violations.size()) << toText(r);  // only collisions
    ASSERT_FALSE(collisions.empty());
    for (const Violation& v : collisions) {
      EXPECT_EQ(v.parts, "P001, P000") << toText(r);
      EXPECT_NE(v.message.find("overlap by 4 mm"), std::string::npos) << v.message;
    }
    EXPECT_NEAR(r.min_distance, -4e-3, 1e-6) << toText(r);
  }
  // The same depth into P000's inner face, sliding down onto P001's target: the insertion's last
  // stretch, within the 5 mm tolerance, verifies. A verifier that dropped the contact tolerance
  // altogether (or measured the distance to the target wrongly) fails here.
  for (const VerifyReport& r :
       {verifyPlan(neighbourPlan(4e-3), o), verifyPlan(neighbourPlan(4e-3, claim), options())}) {
    EXPECT_TRUE(r.ok) << toText(r);
    EXPECT_NEAR(r.min_distance, -4e-3, 1e-6) << toText(r);
  }
  // With the default 1 mm tolerance the target side is a collision again.
  EXPECT_FALSE(verifyPlan(neighbourPlan(4e-3), options()).ok);
}

TEST(TrueSize, NoContactToleranceAgainstAPartnerInTheStock) {
  // P000 stocked at its own target pose and never planned: the same geometry as a placed P000,
  // but P000 is in the stock. P001 sliding 2 mm into it onto its target, with the contact
  // tolerance at 2.5 mm, verifies against the placed P000 and is a collision against the stocked
  // one: the tolerance is for a partner at its target. A verifier that gave the tolerance to a
  // partner wherever it was accepts both (it did, before SweepOptions::contact_distance).
  VerifyOptions o = options();
  o.contact_tolerance = 2.5e-3;
  EXPECT_TRUE(verifyPlan(neighbourPlan(2e-3), o).ok);

  PlanBuilder b;
  const Pose into = shifted(target("P001"), -2e-3, 0, 0);
  b.carry("P001", {atHeight(into, kTransit), into});
  plan::Plan p = b.context().plan;
  bool moved = false;
  for (plan::StockRecord& s : p.header.site.stock)
    if (s.part == "P000") {
      s.X_WP = plan::toRecord(target("P000"));
      moved = true;
    }
  ASSERT_TRUE(moved);
  const PlanContext c = planContext(p, "true_size.plan.json", "", dataDir());
  ASSERT_LT(
      (c.X_WP_stock[c.design.indexOf("P000")].translation() - target("P000").translation()).norm(),
      1e-12);
  const VerifyReport r = verifyPlan(c, o);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.parts_placed, 1);
  const auto collisions = ofKind(r, "collision");
  ASSERT_EQ(collisions.size(), r.violations.size()) << toText(r);
  ASSERT_FALSE(collisions.empty());
  for (const Violation& v : collisions) {
    EXPECT_EQ(v.parts, "P001, P000") << toText(r);
    EXPECT_NE(v.message.find("overlap by 2 mm"), std::string::npos) << v.message;
  }
}

TEST(TrueSize, RobustnessChecksAPartnerAwayFromTheTarget) {
  constexpr int kSamples = 20;
  constexpr int kSeeds = 5;
  // P001 lowered 1 mm beside P000's outer face, 1 m from its own target, then placed flush
  // against P000's inner face. The pass is no design contact: the plan verifies with 1 mm
  // clearance there, and the replays whose errors push P001 towards P000 hit it (one face only,
  // so fewer than P002's pass on both sides: about 40%). A robustness check that skipped a held
  // part's partners wherever it was finds every replay free (it did, 100 of 100, before
  // SweepOptions::contact_distance).
  const PlanContext tight = slotPlan("P001", outerSlot(1e-3));
  int free_replays = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const VerifyReport a = verifyPlan(tight, robustnessOptions(kSamples, seed));
    EXPECT_TRUE(a.ok) << toText(a);
    ASSERT_EQ(a.clearance.size(), 2u);
    EXPECT_NEAR(a.clearance[1].min_distance, 1e-3, 1e-6) << toText(a);
    EXPECT_EQ(a.clearance[1].between, "P001, P000");
    const RobustnessReport& ra = a.robustness;
    ASSERT_TRUE(ra.checked);
    ASSERT_EQ(ra.per_placement.size(), 2u);
    EXPECT_EQ(ra.per_placement[0].free, kSamples) << ra.per_placement[0].collision;
    EXPECT_EQ(ra.per_placement[1].parts, "P001");
    EXPECT_EQ(ra.per_placement[1].samples, kSamples);
    EXPECT_LT(ra.per_placement[1].free, kSamples) << "seed " << seed << "\n" << toText(a);
    EXPECT_NE(ra.per_placement[1].collision.find("P001, P000"), std::string::npos)
        << ra.per_placement[1].collision;
    EXPECT_EQ(ra.robust_placements, 1);
    free_replays += ra.per_placement[1].free;
  }
  EXPECT_LE(free_replays, kSeeds * kSamples * 3 / 4);  // at least a quarter of the replays hit P000

  // 10 cm beside it: every replay is free, the flush placement at the target included (a design
  // contact, still skipped). A check that counted the contact at the target fails here.
  const VerifyReport b =
      verifyPlan(slotPlan("P001", outerSlot(0.1)), robustnessOptions(kSamples, 7));
  EXPECT_TRUE(b.ok) << toText(b);
  EXPECT_NEAR(b.clearance[1].min_distance, 0.1, 1e-6) << toText(b);
  EXPECT_EQ(b.robustness.robust_placements, 2) << toText(b);
  EXPECT_EQ(b.robustness.free_samples, 2 * kSamples) << toText(b);
}

}  // namespace
}  // namespace baustelle::verify
