// P_RRT on pavilion parts: a narrow passage (a slotted wall across the crane's handover sweep)
// where P_full from its interpolated initialisation fails and P_RRT with smoothing succeeds and
// passes the re-check at 5x finer resolution; both robots moving in one phase without touching
// each other; a walled-in place reported as not found within the budget; reproducibility.

#include "motion/rrt.hpp"

#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "geometry/distance.hpp"
#include "komo/initialisation.hpp"
#include "komo/test/fixture.hpp"
#include "motion/validity.hpp"
#include "robot/kinematics.hpp"
#include "testing/safety_nets.hpp"

namespace baustelle::motion {
namespace {

using namespace komo;

// A box of the static world from lo to hi (world frame, axis-aligned unless X_WB rotates it).
void addWall(Scene& scene, const Pose& X_WB, const Vec3& size, const std::string& name) {
  StaticObject o;
  o.shape = Box{size};
  o.X_WS = X_WB;
  o.box = boundingBox(o.shape, o.X_WS);
  o.name = name;
  scene.statics.push_back(o);
  const int id = static_cast<int>(scene.statics.size()) - 1;
  scene.collision.add(CollisionObject{o.shape, o.X_WS, -1000 - id, id});
}

Pose toolPoseAt(const Scene& scene, int robot, const Eigen::VectorXd& q) {
  RobotData data(scene.model(robot));
  data.X_WB = scene.robots[robot].X_WB;
  forwardKinematics(scene.model(robot), data, q);
  return data.X_WL[scene.robots[robot].tool_frame];
}

Eigen::VectorXd lerp(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double u) {
  return (1 - u) * a + u * b;
}

struct Case {
  Scene scene;
  Skeleton skeleton;
  StartState start;
  BoundVerdict seq;
};

Case makeFootCase(const char* id, std::uint64_t seed) {
  const auto& w = test::pavilion();
  const int part = w.design.indexOf(id);
  Case c{test::sceneFor(w, {part}, test::neighboursBelow(w.design, part)),
         sequentialSkeleton({part}),
         siteStartState(w.layout),
         {}};
  std::mt19937_64 rng(seed);
  c.seq = solveSequence(c.scene, c.skeleton, c.start, BoundOptions{}, rng);
  return c;
}

// P371 with its P_seq solution, computed once per test binary (copies are cheap enough).
const Case& footCase() {
  static const Case c = makeFootCase("P371", 1);
  return c;
}

// Smallest distance between the two robots (bodies and held parts) along a P_full-grid solution,
// sampled `sub` times per slice interval, by plain FK and signed distances.
double minCrossDistance(const Scene& scene, const Solution& sol, int sub) {
  double dmin = std::numeric_limits<double>::infinity();
  std::array<RobotData, kNumRobots> data{RobotData(scene.model(kCrane)),
                                         RobotData(scene.model(kMobile))};
  for (int r = 0; r < kNumRobots; ++r) data[r].X_WB = scene.robots[r].X_WB;
  for (int t = 0; t + 1 < sol.numSlices(); ++t)
    for (int j = 0; j < sub; ++j) {
      const double u = static_cast<double>(j) / sub;
      std::array<std::vector<std::pair<const Shape*, Pose>>, kNumRobots> things;
      for (int r = 0; r < kNumRobots; ++r) {
        forwardKinematics(scene.model(r), data[r], lerp(sol.q[r][t], sol.q[r][t + 1], u));
        computeCollisionPoses(scene.model(r), data[r]);
        for (const int b : scene.robots[r].moving_bodies)
          things[r].push_back({&scene.model(r).bodies[b].shape, data[r].X_WS[b]});
      }
      for (const Solution::Grasp& g : sol.grasps)
        if (g.begin <= t && t < g.end)
          things[g.robot].push_back(
              {&scene.part_shape[g.part],
               data[g.robot].X_WL[scene.robots[g.robot].tool_frame] * g.X_HP});
      for (const auto& a : things[kCrane])
        for (const auto& b : things[kMobile]) {
          // A part handed over touches the other robot's tool by design; count only bodies.
          dmin = std::min(dmin, signedDistance(*a.first, a.second, *b.first, b.second).distance);
        }
    }
  return dmin;
}

// The foot part P371: its handover phase (3, slices 2 -> 3) sweeps the held part about 14 m
// low over the ground. A slotted wall (two boxes of 15 m height leaving a 3 m slot, which the
// straight sweep misses) stands across the middle of that sweep; the switch configurations stay
// clear of it (checked). 15 m is above the hook's highest point (14 m, the hoist's limit) and
// below the trolley, so the crane cannot lift the part over the wall: only the slot is a way.
Case makeSlottedWallCase() {
  Case c = footCase();
  const Solution& s = c.seq.solution;
  Pose X_HP;
  for (const auto& g : s.grasps)
    if (g.robot == kCrane) X_HP = g.X_HP;
  const auto partAt = [&](double u) -> Vec3 {
    return (toolPoseAt(c.scene, kCrane, lerp(s.q[kCrane][2], s.q[kCrane][3], u)) * X_HP)
        .translation();
  };
  const Vec3 p = partAt(0.5);
  Vec3 t = partAt(0.55) - partAt(0.45);
  t.z() = 0;
  t.normalize();
  const Vec3 n(-t.y(), t.x(), 0);
  const double height = 15.0;
  const auto wall = [&](double n0, double n1, const std::string& name) {
    Pose X = Pose::Identity();
    X.linear().col(0) = t;
    X.linear().col(1) = n;
    X.linear().col(2) = Vec3::UnitZ();
    X.translation() = Vec3(p.x(), p.y(), 0) + 0.5 * (n0 + n1) * n + Vec3(0, 0, height / 2);
    addWall(c.scene, X, Vec3(0.4, n1 - n0, height), name);
  };
  wall(-3.0, 9.0, "wall A");
  wall(-10.0, -6.0, "wall B");
  return c;
}

RecheckOptions fineRecheck(const BoundOptions& options) {
  RecheckOptions fine;
  fine.substeps = 25;  // 5x the re-check's default resolution
  fine.lift_margin = options.komo.lift_margin;
  fine.handover_margin = options.komo.handover_margin;
  return fine;
}

// Options small enough for the test binary under ASan; counted, not timed.
RrtOptions testRrtOptions() {
  RrtOptions rrt;
  rrt.max_iterations = 300;
  rrt.shortcut_attempts = 30;
  rrt.t_max = testing::kSafetyNet;  // the iteration count decides, also under ASan
  return rrt;
}

const Case& slottedWallCase() {
  static const Case c = makeSlottedWallCase();
  return c;
}

TEST(Rrt, NarrowPassageFullFailsRrtWithSmoothingSucceeds) {
  const Case& c = slottedWallCase();
  ASSERT_TRUE(c.seq.feasible) << c.seq.reason;
  // The P_seq switch configurations are valid in the walled scene ...
  const RecheckReport seq_check = recheckSolution(c.scene, c.seq.solution);
  ASSERT_TRUE(seq_check.ok) << seq_check.summary();
  const BoundOptions options = testing::wideSafetyNets();
  // ... but P_full's interpolated initialisation runs the held part into wall A ...
  {
    KomoProblem problem(c.scene, c.skeleton, c.start, ProblemKind::kFull, options.komo);
    const Solution init = extractSolution(problem, initialiseFull(problem, c.seq.solution));
    const RecheckReport r = recheckSolution(c.scene, init);
    ASSERT_FALSE(r.ok);
    EXPECT_NE(r.violations.front().find("wall A"), std::string::npos) << r.violations.front();
  }
  // ... and P_full does not get out of it.
  std::mt19937_64 rng(2);
  const BoundVerdict full = solveFull(c.scene, c.skeleton, c.start, options, rng, &c.seq);
  ASSERT_FALSE(full.feasible);

  const RrtRun r = runRrt(c.scene, c.skeleton, c.start, options, testRrtOptions(), rng, c.seq);
  ASSERT_TRUE(r.bound.feasible) << r.bound.reason;
  EXPECT_TRUE(r.stats.used);
  EXPECT_TRUE(r.stats.smoothed) << r.stats.smoothing_reason;
  EXPECT_EQ(r.stats.phases, 4);
  EXPECT_EQ(r.stats.tree_sizes.size(), 4u);
  for (const int size : r.stats.tree_sizes) EXPECT_GE(size, 2);  // start and goal at least
  // Shortcutting and smoothing only shorten the tool's and part's travel.
  EXPECT_LT(r.stats.path_length_shortcut, r.stats.path_length_before);
  EXPECT_GT(r.stats.path_length_after, 0.0);
  EXPECT_EQ(r.bound.kind, BoundKind::kRrt);
  EXPECT_EQ(r.bound.solution.kind, ProblemKind::kFull);
  EXPECT_EQ(r.bound.solution.numSlices(), 4 * options.komo.slices_per_phase + 1);
  EXPECT_TRUE(r.bound.rechecked && r.bound.recheck.ok) << r.bound.recheck.summary();
  const RecheckReport fine = recheckSolution(c.scene, r.bound.solution, fineRecheck(options));
  EXPECT_TRUE(fine.ok) << fine.summary();
  EXPECT_GE(fine.samples, (r.bound.solution.numSlices() - 1) * 25);
}

// Without smoothing the result is the shortcut RRT path on the P_full grid: still collision-free
// at 5x the re-check's resolution, with zero velocity at the switches, and in the handover phase
// both robots move (compound space) without ever touching each other beyond the tolerance.
TEST(Rrt, CompoundSpaceBothRobotsNeverCollide) {
  const Case& c = slottedWallCase();
  ASSERT_TRUE(c.seq.feasible) << c.seq.reason;
  BoundOptions options;
  RrtOptions rrt = testRrtOptions();
  rrt.smooth = false;
  std::mt19937_64 rng(3);
  const RrtRun r = runRrt(c.scene, c.skeleton, c.start, options, rrt, rng, c.seq);
  ASSERT_TRUE(r.bound.feasible) << r.bound.reason;
  EXPECT_FALSE(r.stats.smoothed);
  ASSERT_EQ(r.stats.robots.size(), 4u);
  EXPECT_EQ(r.stats.robots[2], 3) << "handover phase: crane and mobile robot both move";
  const int n = options.komo.slices_per_phase;
  // Both robots really move in the handover phase of the path.
  for (int robot = 0; robot < kNumRobots; ++robot)
    EXPECT_GT((r.bound.solution.q[robot][3 * n] - r.bound.solution.q[robot][2 * n]).norm(), 0.1);
  const RecheckReport fine = recheckSolution(c.scene, r.bound.solution, fineRecheck(options));
  EXPECT_TRUE(fine.ok) << fine.summary();
  EXPECT_GE(minCrossDistance(c.scene, r.bound.solution, 25), -1e-3);
}

// The mobile robot's handover and place configurations inside a ring of 9 m walls, its start
// outside: P_seq's switch configurations are valid (it jumps), no motion connects them.
TEST(Rrt, EnclosedTargetNotFoundWithinTheBudget) {
  Case c = footCase();
  ASSERT_TRUE(c.seq.feasible) << c.seq.reason;
  const Solution& s = c.seq.solution;
  const int part = c.skeleton[0].part;
  Aabb box = boundingBox(c.scene.part_shape[part], c.scene.X_WP_target[part]);
  for (const int t : {3, 4}) {
    RobotData data(c.scene.model(kMobile));
    data.X_WB = c.scene.robots[kMobile].X_WB;
    forwardKinematics(c.scene.model(kMobile), data, s.q[kMobile][t]);
    computeCollisionPoses(c.scene.model(kMobile), data);
    for (const int b : c.scene.robots[kMobile].moving_bodies) {
      const Aabb bb = boundingBox(c.scene.model(kMobile).bodies[b].shape, data.X_WS[b]);
      box.extend(bb.lo);
      box.extend(bb.hi);
    }
  }
  for (const auto& g : s.grasps)
    if (g.robot == kCrane) {
      const Aabb bb = boundingBox(c.scene.part_shape[part],
                                  toolPoseAt(c.scene, kCrane, s.q[kCrane][3]) * g.X_HP);
      box.extend(bb.lo);
      box.extend(bb.hi);
    }
  const Vec3 lo = box.lo - Vec3(0.6, 0.6, 0), hi = box.hi + Vec3(0.6, 0.6, 0);
  const double h = 9.0, th = 0.3;
  const auto wall = [&](const Vec3& a, const Vec3& b, const std::string& name) {
    Pose X = Pose::Identity();
    X.translation() = 0.5 * (a + b);
    addWall(c.scene, X, (b - a).cwiseAbs(), name);
  };
  wall(Vec3(lo.x() - th, lo.y() - th, 0), Vec3(hi.x() + th, lo.y(), h), "ring south");
  wall(Vec3(lo.x() - th, hi.y(), 0), Vec3(hi.x() + th, hi.y() + th, h), "ring north");
  wall(Vec3(lo.x() - th, lo.y(), 0), Vec3(lo.x(), hi.y(), h), "ring west");
  wall(Vec3(hi.x(), lo.y(), 0), Vec3(hi.x() + th, hi.y(), h), "ring east");
  const RecheckReport seq_check = recheckSolution(c.scene, s);
  ASSERT_TRUE(seq_check.ok) << seq_check.summary();
  BoundOptions options;
  RrtOptions rrt = testRrtOptions();
  rrt.max_iterations = 150;
  std::mt19937_64 rng(4);
  const RrtRun r = runRrt(c.scene, c.skeleton, c.start, options, rrt, rng, c.seq);
  EXPECT_FALSE(r.bound.feasible);
  EXPECT_TRUE(r.stats.used);
  EXPECT_EQ(r.stats.failed_phase, 2) << "the mobile robot cannot enter the ring for the handover";
  EXPECT_NE(r.bound.reason.find("no path found for phase 3"), std::string::npos) << r.bound.reason;
  ASSERT_FALSE(r.stats.iterations.empty());
  EXPECT_EQ(r.stats.iterations.back(), rrt.max_iterations);
  EXPECT_TRUE(r.bound.solution.times.empty()) << "no path is returned";
}

// The same seed gives the same path (no draw from OMPL's global RNG); another seed another path.
TEST(Rrt, ReproducibleForTheSameSeed) {
  const Case& c = slottedWallCase();
  ASSERT_TRUE(c.seq.feasible) << c.seq.reason;
  BoundOptions options;
  RrtOptions rrt = testRrtOptions();
  rrt.smooth = false;
  rrt.resolution = 0.05;  // determinism does not need the fine check (keeps ASan runs short)
  std::mt19937_64 rng_a(7), rng_b(7), rng_c(8);
  const RrtRun a = runRrt(c.scene, c.skeleton, c.start, options, rrt, rng_a, c.seq);
  const RrtRun b = runRrt(c.scene, c.skeleton, c.start, options, rrt, rng_b, c.seq);
  const RrtRun d = runRrt(c.scene, c.skeleton, c.start, options, rrt, rng_c, c.seq);
  ASSERT_TRUE(a.bound.feasible && b.bound.feasible && d.bound.feasible);
  EXPECT_EQ(a.stats.tree_sizes, b.stats.tree_sizes);
  EXPECT_EQ(a.stats.iterations, b.stats.iterations);
  double diff_ab = 0, diff_ad = 0;
  for (int r = 0; r < kNumRobots; ++r)
    for (int t = 0; t < a.bound.solution.numSlices(); ++t) {
      diff_ab = std::max(diff_ab, (a.bound.solution.q[r][t] - b.bound.solution.q[r][t]).norm());
      diff_ad = std::max(diff_ad, (a.bound.solution.q[r][t] - d.bound.solution.q[r][t]).norm());
    }
  EXPECT_EQ(diff_ab, 0.0);
  EXPECT_GT(diff_ad, 0.0);
}

// The validity checker along P_full's initialisation of the handover phase in the walled scene
// (which the re-check flags for wall A): some slices invalid because of wall A, the switch
// configurations valid.
TEST(Validity, AgreesWithTheRecheckAlongAPath) {
  const Case& c = slottedWallCase();
  ASSERT_TRUE(c.seq.feasible) << c.seq.reason;
  BoundOptions options;
  KomoProblem problem(c.scene, c.skeleton, c.start, ProblemKind::kFull, options.komo);
  const Solution init = extractSolution(problem, initialiseFull(problem, c.seq.solution));
  const int n = options.komo.slices_per_phase;
  PhaseValidity validity(c.scene, c.seq.solution, 2, 1e-3);
  EXPECT_TRUE(validity.moving(kCrane) && validity.moving(kMobile));
  int invalid = 0;
  for (int t = 2 * n; t <= 3 * n; ++t) {
    // The re-check of the one slice: a P_seq-kind copy holding only slices t-1, t (modes shift).
    validity.setConfiguration({init.q[kCrane][t], init.q[kMobile][t]});
    if (!validity.valid()) {
      ++invalid;
      EXPECT_NE(validity.lastFailure().find("wall A"), std::string::npos) << validity.lastFailure();
    }
  }
  EXPECT_GT(invalid, 0);
  EXPECT_LT(invalid, n);
  validity.setConfiguration({c.seq.solution.q[kCrane][2], c.seq.solution.q[kMobile][2]});
  EXPECT_TRUE(validity.valid()) << validity.lastFailure();
  validity.setConfiguration({c.seq.solution.q[kCrane][3], c.seq.solution.q[kMobile][3]});
  EXPECT_TRUE(validity.valid()) << validity.lastFailure();
}

}  // namespace
}  // namespace baustelle::motion
