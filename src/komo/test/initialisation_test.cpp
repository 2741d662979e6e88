#include "komo/initialisation.hpp"

#include <random>

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "komo/bounds.hpp"
#include "komo/skeleton.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"

namespace baustelle::komo {
namespace {

Pose toolPose(const Scene& scene, int robot, const Eigen::VectorXd& q) {
  RobotData d(scene.model(robot));
  d.X_WB = scene.robots[robot].X_WB;
  forwardKinematics(scene.model(robot), d, q);
  return d.X_WL[scene.robots[robot].tool_frame];
}

TEST(Initialisation, MobileInverseKinematicsReproducesReachablePoses) {
  const auto& w = test::pavilion();
  const Scene scene = test::sceneFor(w, {0}, {});
  const RobotModel& m = scene.model(kMobile);
  std::mt19937_64 rng(17);
  int exact = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::VectorXd q(m.nq);
    for (int i = 0; i < m.nq; ++i) {
      const double lo = std::isfinite(m.q_lower[i]) ? m.q_lower[i] : -6.0;
      const double hi = std::isfinite(m.q_upper[i]) ? m.q_upper[i] : 6.0;
      q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    const Pose X = toolPose(scene, kMobile, q);
    Eigen::VectorXd q_ik;
    const bool ok = mobileConfigurationFor(scene, X, q, q_ik);
    if (!ok) continue;  // roll at +-pi can wrap outside the limits
    ++exact;
    const Pose X_ik = toolPose(scene, kMobile, q_ik);
    EXPECT_LT((X_ik.translation() - X.translation()).norm(), 1e-9);
    EXPECT_LT((X_ik.linear() - X.linear()).norm(), 1e-9);
    EXPECT_NEAR(q_ik[2], q[2], 1e-9);  // yaw unwrapped to the reference
  }
  EXPECT_GT(exact, 190);
}

TEST(Initialisation, CraneInverseKinematicsPutsTheHookThere) {
  const auto& w = test::pavilion();
  const Scene scene = test::sceneFor(w, {0}, {});
  const Eigen::VectorXd q_ref = w.layout.crane_q_start;
  for (const int part : {0, 100, 375}) {
    const Vec3 p = w.layout.X_WP_stock[part].translation() + Vec3(0, 0, 0.5);
    const Eigen::VectorXd q = craneConfigurationAt(scene, p, 0.7, q_ref);
    const Pose X = toolPose(scene, kCrane, q);
    EXPECT_LT((X.translation() - p).norm(), 1e-9);
    EXPECT_NEAR(std::remainder(std::atan2(X.linear()(1, 0), X.linear()(0, 0)) - 0.7, 2 * M_PI), 0.0,
                1e-9);
    EXPECT_TRUE(scene.model(kCrane).withinLimits(q));
  }
}

TEST(Initialisation, GraspChoiceTouchesThePartAtItsTarget) {
  const auto& w = test::pavilion();
  // Low and mid-height parts: a flush face grasp is reachable (near the crown the heuristic may
  // need a tilt the NLP adds; see P_seq).
  for (const int part : {200, 300, 370}) {
    const Scene scene = test::sceneFor(w, {part}, test::neighboursBelow(w.design, part));
    const MobileGraspChoice c = chooseMobileGrasp(scene, part, w.layout.mobile_q_start, {}, 0.1);
    ASSERT_GE(c.face, 0);
    EXPECT_TRUE(c.reachable) << part << " face " << c.face << " score " << c.score;
    // FK(gripper) X_HP is the target, and the gripper's shape touches the part there.
    const Pose X_WG = toolPose(scene, kMobile, c.q);
    const Pose X_WP = X_WG * c.X_HP;
    EXPECT_LT((X_WP.translation() - w.design.parts[part].X_WP.translation()).norm(), 1e-9);
    const RobotInstance& r = scene.robots[kMobile];
    const double d = signedDistance(scene.model(kMobile).bodies[r.tool_body].shape,
                                    X_WG * r.X_HS_tool, scene.part_shape[part], X_WP)
                         .distance;
    EXPECT_NEAR(d, 0.0, 1e-6) << part;
  }
}

// P_full's initialisation carries the part over the placed structure rather than through it: with
// the lower half of the shell built, no crane body and no held part penetrates a static object
// anywhere in the initial path, and somewhere the hook does pass above a placed part.
TEST(Initialisation, FullCraneTravelsAboveThePlacedParts) {
  const auto& w = test::pavilion();
  for (const int part : {150, 200}) {
    const double z = w.design.parts[part].X_WP.translation().z();
    std::vector<int> placed;
    for (int p = 0; p < static_cast<int>(w.design.parts.size()); ++p)
      if (p != part && w.design.parts[p].X_WP.translation().z() < z - 0.5) placed.push_back(p);
    const Scene scene = test::sceneFor(w, {part}, placed);
    const Skeleton skeleton = sequentialSkeleton({part});
    const StartState start = siteStartState(w.layout);
    BoundOptions options;
    std::mt19937_64 rng(1);
    const BoundVerdict seq = solveSequence(scene, skeleton, start, options, rng);
    ASSERT_TRUE(seq.feasible) << part << ": " << seq.reason;
    KomoProblem full(scene, skeleton, start, ProblemKind::kFull, options.komo);
    const Eigen::VectorXd x = initialiseFull(full, seq.solution);
    for (const KomoProblem::Violation& v : full.violations(x, 0.0)) {
      const bool crane = v.name.find("collision crane") != std::string::npos ||
                         v.name.find("(held)") != std::string::npos;
      EXPECT_FALSE(crane && v.name.find("(placed)") != std::string::npos) << part << ": " << v.name;
    }
    bool above = false;
    for (int t = 1; t < full.numSlices() && !above; ++t) {
      const Vec3 h = toolPose(scene, kCrane, full.configuration(x, t, kCrane)).translation();
      for (const int p : placed) {
        const Aabb box = boundingBox(scene.part_shape[p], scene.X_WP_target[p]);
        if ((h.head<2>().array() >= box.lo.head<2>().array()).all() &&
            (h.head<2>().array() <= box.hi.head<2>().array()).all() && h.z() > box.hi.z())
          above = true;
      }
    }
    EXPECT_TRUE(above) << part;
  }
}

}  // namespace
}  // namespace baustelle::komo
