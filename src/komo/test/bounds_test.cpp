// The bounds on the default pavilion: AL vs Ipopt cross-check, P_seq and P_full over parts spread
// over the shell (each with its neighbours below placed) with the independent re-check, an
// unreachable placement declared infeasible with its reason, and restarts.

#include "komo/bounds.hpp"

#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "komo/initialisation.hpp"
#include "robot/kinematics.hpp"
#include "testing/safety_nets.hpp"

namespace baustelle::komo {
namespace {

// Parts for the pavilion test, from the feet to the crown (target heights 0.5 m .. 6.65 m; the
// apex is at 7.19 m). Closer to the apex, with most neighbours placed, P_seq finds no handover
// the mobile robot can reach (see the report), so those are not in the list.
const std::vector<std::string> kSpread = {
    "P371", "P361", "P351", "P341", "P331", "P321", "P301", "P281", "P261", "P241", "P221",
    "P201", "P171", "P151", "P131", "P121", "P101", "P081", "P071", "P061", "P051", "P041"};

// All of them in optimised builds; a few under sanitizers or without NDEBUG (slow), unless
// BAUSTELLE_KOMO_PARTS says how many.
int partsToRun() {
  if (const char* env = std::getenv("BAUSTELLE_KOMO_PARTS")) return std::atoi(env);
#if defined(__SANITIZE_ADDRESS__) || !defined(NDEBUG)
  return 3;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return 3;
#endif
#endif
  return static_cast<int>(kSpread.size());
}

TEST(Bounds, PavilionPartsSequenceAndFullPassTheRecheck) {
  const auto& w = test::pavilion();
  const int count = std::min<int>(partsToRun(), kSpread.size());
  // Spread the subset over the list (feet, middle, crown first).
  std::vector<int> order;
  for (int i = 0; i < count; ++i)
    order.push_back(count == 1 ? 0 : i * (static_cast<int>(kSpread.size()) - 1) / (count - 1));
  for (const int k : order) {
    const int part = w.design.indexOf(kSpread[k]);
    ASSERT_GE(part, 0);
    const Scene scene = test::sceneFor(w, {part}, test::neighboursBelow(w.design, part));
    const Skeleton skeleton = sequentialSkeleton({part});
    const StartState start = siteStartState(w.layout);
    const BoundOptions options = testing::wideSafetyNets();
    std::mt19937_64 rng(1);
    const BoundVerdict pose = solvePose(scene, skeleton, start, options, rng);
    EXPECT_TRUE(pose.feasible) << kSpread[k] << ": " << pose.reason;
    const BoundVerdict seq = solveSequence(scene, skeleton, start, options, rng);
    ASSERT_TRUE(seq.feasible) << kSpread[k] << ": " << seq.reason;
    EXPECT_TRUE(seq.rechecked && seq.recheck.ok) << seq.recheck.summary();
    EXPECT_LE(seq.violation, options.accept_violation);
    const BoundVerdict full = solveFull(scene, skeleton, start, options, rng, &seq);
    ASSERT_TRUE(full.feasible) << kSpread[k] << ": " << full.reason;
    EXPECT_TRUE(full.rechecked && full.recheck.ok) << full.recheck.summary();
    // The re-check sampled the whole path at least 5x finer than the slices (finer where a
    // point travels more than RecheckOptions::max_step between samples).
    EXPECT_GE(full.recheck.samples, (full.solution.numSlices() - 1) * 5);
    // P_seq is a lower bound: its switch configurations are those of a relaxation of P_full.
    EXPECT_EQ(full.solution.numSlices(), 4 * options.komo.slices_per_phase + 1);
  }
}

// Cross-check on KOMO NLPs with the grasps fixed at their initialisation (touch is then constant;
// with free grasps Ipopt's quasi-Newton iteration stalls at the kink of the touch distance at
// flush contact, see problem.hpp): P_pose has one optimum both solvers must find; P_seq either
// reaches feasibility with both (same cost up to the local optimum each stops at) or with neither.
TEST(Bounds, AugmentedLagrangianAndIpoptAgree) {
  const auto& w = test::pavilion();
  int feasible_seq = 0, infeasible_seq = 0;
  for (const int part : {330, 150, 60}) {
    const Scene scene = test::sceneFor(w, {part}, test::neighboursBelow(w.design, part));
    const Skeleton skeleton = sequentialSkeleton({part});
    const StartState start = siteStartState(w.layout);
    for (const ProblemKind kind : {ProblemKind::kPose, ProblemKind::kSequence}) {
      SCOPED_TRACE(std::string(problemName(kind)) + " part " + w.design.parts[part].id);
      KomoProblem problem(scene, skeleton, start, kind, KomoOptions{});
      const Eigen::VectorXd x0 =
          kind == ProblemKind::kPose ? initialisePose(problem) : initialiseSequence(problem);
      problem.fixGrasps(x0);
      NlpStart s;
      s.x = x0;
      // Tight tolerances on both sides (the bounds' defaults stop earlier, trading the last
      // percent of cost for speed).
      AugmentedLagrangianOptions ao;
      ao.constraintTolerance = 1e-6;
      ao.stepTolerance = 1e-9;
      ao.outerStepTolerance = 1e-7;
      ao.maxInnerIterations = 200;
      ao.maxOuterIterations = 100;
      AugmentedLagrangianSolver al(ao);
      const NlpResult a = al.solve(problem, s);
      IpoptOptions io = defaultBoundIpoptOptions();
      io.constraintTolerance = 1e-6;
      io.tolerance = 1e-8;
      io.timeBudget = 20.0;
      IpoptSolver ipopt(io);
      const NlpResult b = ipopt.solve(problem, s);
      EXPECT_EQ(a.feasible, b.feasible) << toString(a.status) << " " << a.maxViolation << " vs "
                                        << toString(b.status) << " " << b.maxViolation;
      if (kind == ProblemKind::kPose) {
        ASSERT_TRUE(a.feasible && b.feasible);
        EXPECT_NEAR(a.cost, b.cost, 1e-6 * a.cost);
        EXPECT_LT((a.x - b.x).lpNorm<Eigen::Infinity>(), 1e-4);
      } else if (a.feasible && b.feasible) {
        ++feasible_seq;
        EXPECT_NEAR(a.cost, b.cost, 0.01 * a.cost);
      } else {
        ++infeasible_seq;
      }
      for (const NlpResult* r : {&a, &b}) {
        if (!r->feasible) continue;
        RecheckOptions ro;
        ro.lift_margin = problem.options().lift_margin;
        ro.handover_margin = problem.options().handover_margin;
        const RecheckReport rc = recheckSolution(scene, extractSolution(problem, r->x), ro);
        EXPECT_TRUE(rc.ok) << rc.summary();
      }
    }
  }
  EXPECT_GE(feasible_seq, 1);  // the comparison is not vacuous
  EXPECT_GE(infeasible_seq + feasible_seq, 3);
}

TEST(Bounds, UnreachablePlacementIsInfeasibleWithItsReason) {
  const auto& w = test::pavilion();
  // Part P300's target moved 30 m beyond the site (both robots' reach): the site layout (the
  // mobile robot's base bounds, the stock) stays that of the pavilion.
  Design moved = w.design;
  const int part = moved.indexOf("P300");
  moved.parts[part].X_WP.translation() += Vec3(30.0, 30.0, 0.0);
  const std::vector<int> active = {part};
  const Scene scene = makeScene(moved, w.crane, w.mobile, w.layout, {}, active);
  const Skeleton skeleton = sequentialSkeleton({part});
  BoundOptions options;
  options.t_max_pose = 0.3;
  options.t_max_seq = 0.3;
  std::mt19937_64 rng(5);
  const BoundVerdict pose = solvePose(scene, skeleton, siteStartState(w.layout), options, rng);
  EXPECT_FALSE(pose.feasible);
  EXPECT_GE(pose.restarts, 1);
  EXPECT_NE(pose.reason.find("P_pose infeasible"), std::string::npos) << pose.reason;
  EXPECT_NE(pose.reason.find("fitPose P300"), std::string::npos) << pose.reason;
  const BoundVerdict full = solveFull(scene, skeleton, siteStartState(w.layout), options, rng);
  EXPECT_FALSE(full.feasible);
  EXPECT_NE(full.reason.find("P_seq infeasible"), std::string::npos) << full.reason;
}

// Two subgoals in a row, as the planner runs them: the second P_full starts where the first
// ended, with the gripper still touching the part it placed. Its slice 1 is the straight
// retreat (the tool approach_distance back along its approach axis, same orientation), and
// the whole path, the way out included, passes the re-check.
TEST(Bounds, FullAfterAPlacementStartsWithTheRetreat) {
  const auto& w = test::pavilion();
  // The first ground part with a ground neighbour whose own P_full succeeds from the site start.
  const BoundOptions options = testing::wideSafetyNets();
  std::mt19937_64 rng(3);
  int first = -1, second = -1;
  BoundVerdict a;
  for (const int g : w.design.groundParts()) {
    for (const int n : w.design.neighbours[g])
      if (w.design.parts[n].ground) second = n;
    if (second < 0) continue;
    a = solveFull(test::sceneFor(w, {g}, {}), sequentialSkeleton({g}), siteStartState(w.layout),
                  options, rng);
    if (a.feasible) {
      first = g;
      break;
    }
  }
  ASSERT_GE(first, 0);
  StartState start{a.solution.q[kCrane].back(), a.solution.q[kMobile].back()};
  start.mobile_released = true;
  const Scene scene = test::sceneFor(w, {second}, {first});
  const BoundVerdict b = solveFull(scene, sequentialSkeleton({second}), start, options, rng);
  ASSERT_TRUE(b.feasible) << b.reason;
  EXPECT_TRUE(b.rechecked && b.recheck.ok) << b.recheck.summary();

  const RobotInstance& mobile = scene.robots[kMobile];
  RobotData data(scene.model(kMobile));
  data.X_WB = mobile.X_WB;
  const auto tool = [&](const Eigen::VectorXd& q) {
    forwardKinematics(scene.model(kMobile), data, q);
    return data.X_WL[mobile.tool_frame];
  };
  const Pose X0 = tool(start.q_mobile), X1 = tool(b.solution.q[kMobile][1]);
  const Vec3 back = -options.komo.approach_distance * (X0.linear() * mobile.approach_H);
  EXPECT_LT((X1.translation() - (X0.translation() + back)).norm(), 1e-3);
  EXPECT_LT(Eigen::AngleAxisd(X0.linear().transpose() * X1.linear()).angle(), 1e-3);
}

TEST(Bounds, RestartsRandomiseOnlyTheMobileBase) {
  const auto& w = test::pavilion();
  const int part = 150;
  const Scene scene = test::sceneFor(w, {part}, {});
  KomoProblem problem(scene, sequentialSkeleton({part}), siteStartState(w.layout),
                      ProblemKind::kSequence);
  const Eigen::VectorXd x0 = initialiseSequence(problem);
  std::mt19937_64 a(9), b(9), c(10);
  Eigen::VectorXd xa = x0, xb = x0, xc = x0;
  randomiseMobileBase(problem, xa, a);
  randomiseMobileBase(problem, xb, b);
  randomiseMobileBase(problem, xc, c);
  EXPECT_EQ(xa, xb);  // seeded: reproducible
  EXPECT_NE(xa, xc);
  for (int i = 0; i < x0.size(); ++i) {
    bool base = false;
    for (int t = 1; t < problem.numSlices(); ++t) {
      const int off = problem.qOffset(t, kMobile);
      if (i == off || i == off + 1) base = true;
    }
    if (!base) {
      EXPECT_EQ(xa[i], x0[i]) << i;
    }
  }
  // The drawn base is within reach of the target (annulus up to the arm's reach).
  const int t = problem.actionSlice(3);
  const Eigen::VectorXd q = problem.configuration(xa, t, kMobile);
  const Vec3 base_W = scene.robots[kMobile].X_WB * Vec3(q[0], q[1], 0.0);
  const Vec3 target = w.design.parts[part].X_WP.translation();
  EXPECT_LT((base_W - target).head<2>().norm(), 5.0);
}

}  // namespace
}  // namespace baustelle::komo
