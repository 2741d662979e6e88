// Forward kinematics by hand-checkable configurations, and every Jacobian against central finite
// differences of forwardKinematics at seeded random configurations of both shipped robots and of
// a random branched tree.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "geometry/distance.hpp"
#include "robot/data.hpp"
#include "robot/jacobian.hpp"
#include "robot/kinematics.hpp"
#include "robot/test/robot_path.hpp"
#include "robot/urdf.hpp"

// Counts heap allocations through operator new (std containers) so the hot paths can be shown
// allocation-free. Eigen's dynamic matrices use malloc and are not counted; the code under test
// creates none.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// GCC cannot tell that these replace the operator new above.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace baustelle {
namespace {

using test::robotPath;

Eigen::VectorXd randomConfiguration(const RobotModel& model, std::mt19937_64& rng) {
  Eigen::VectorXd q(model.nq);
  for (int i = 0; i < model.nq; ++i) {
    const double lo = std::isfinite(model.q_lower[i]) ? model.q_lower[i] : -4.0;
    const double hi = std::isfinite(model.q_upper[i]) ? model.q_upper[i] : 4.0;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

Pose randomPose(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return makePose(Vec3(20 * u(rng), 20 * u(rng), u(rng)),
                  Quat(u(rng), u(rng), u(rng), u(rng)).normalized());
}

// Central finite differences of frame F's origin and orientation (angular part from
// log(R(q+h) R(q-h)^T) / 2h, in world), and of a point fixed in F.
struct FdJacobians {
  Eigen::MatrixXd frame;  // 6 x nq
  Eigen::MatrixXd point;  // 3 x nq
};
FdJacobians finiteDifferences(const RobotModel& model, const Pose& X_WB, const Eigen::VectorXd& q,
                              int frame, const Vec3& p_F, double h = 1e-6) {
  RobotData plus(model), minus(model);
  plus.X_WB = minus.X_WB = X_WB;
  FdJacobians fd{Eigen::MatrixXd(6, model.nq), Eigen::MatrixXd(3, model.nq)};
  for (int i = 0; i < model.nq; ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    forwardKinematics(model, plus, qp);
    forwardKinematics(model, minus, qm);
    const Pose& Xp = plus.X_WL[frame];
    const Pose& Xm = minus.X_WL[frame];
    fd.frame.block<3, 1>(0, i) = (Xp.translation() - Xm.translation()) / (2 * h);
    fd.frame.block<3, 1>(3, i) = logSO3(Xp.linear() * Xm.linear().transpose()) / (2 * h);
    fd.point.col(i) = (Xp * p_F - Xm * p_F) / (2 * h);
  }
  return fd;
}

void expectJacobiansMatchFiniteDifferences(const RobotModel& model, std::uint64_t seed,
                                           int configurations) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  RobotData data(model);
  Eigen::MatrixXd J(6, model.nq), Jp(3, model.nq), Jw(3, model.nq);
  for (int c = 0; c < configurations; ++c) {
    data.X_WB = randomPose(rng);
    const Eigen::VectorXd q = randomConfiguration(model, rng);
    forwardKinematics(model, data, q);
    for (int f = 0; f < model.numLinks(); ++f) {
      const Vec3 p_F(u(rng), u(rng), u(rng));
      const FdJacobians fd = finiteDifferences(model, data.X_WB, q, f, p_F);
      frameJacobian(model, data, f, J);
      pointJacobianInFrame(model, data, f, p_F, Jp);
      pointJacobian(model, data, f, data.X_WL[f] * p_F, Jw);
      const std::string what =
          fmt::format("{} frame {} configuration {}", model.name, model.links[f].name, c);
      // FD error ~ h^2 * third derivative + roundoff (lever arms up to ~70 m): 1e-6 is generous
      // against it and tiny against a wrong column (values of order 1..50).
      EXPECT_LT((J - fd.frame).cwiseAbs().maxCoeff(), 1e-6) << what << "\nJ=\n"
                                                            << J << "\nfd=\n"
                                                            << fd.frame;
      EXPECT_LT((Jp - fd.point).cwiseAbs().maxCoeff(), 1e-6) << what;
      EXPECT_LT((Jw - Jp).cwiseAbs().maxCoeff(), 1e-12) << what;
    }
  }
}

TEST(Kinematics, CraneJacobiansMatchFiniteDifferences) {
  expectJacobiansMatchFiniteDifferences(loadUrdf(robotPath("crane")), 11, 8);
}

TEST(Kinematics, MobileJacobiansMatchFiniteDifferences) {
  expectJacobiansMatchFiniteDifferences(loadUrdf(robotPath("mobile")), 12, 8);
}

// A branched tree with arbitrary origins (rpy), unnormalised axes and every joint type, so the
// support sets and origin handling are exercised beyond the two serial chains.
std::string randomTreeUrdf(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const char* types[] = {"revolute", "prismatic", "continuous", "fixed"};
  const int parents[] = {0, 1, 1, 2, 3, 3, 5, 0};  // link k+1's parent
  std::string xml = "<robot name=\"tree\"><link name=\"l0\"/>";
  for (int k = 0; k < 8; ++k) {
    const char* type = types[k % 4];
    xml += fmt::format("<link name=\"l{}\"/>", k + 1);
    xml += fmt::format(
        "<joint name=\"j{}\" type=\"{}\"><parent link=\"l{}\"/><child link=\"l{}\"/>"
        "<origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/><axis xyz=\"{} {} {}\"/>"
        "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
        k, type, parents[k], k + 1, u(rng), u(rng), u(rng), 3 * u(rng), 3 * u(rng), 3 * u(rng),
        u(rng), u(rng), 1.5 + u(rng));
  }
  return xml + "</robot>";
}

TEST(Kinematics, RandomTreeJacobiansMatchFiniteDifferences) {
  const RobotModel tree = loadUrdfString(randomTreeUrdf(5), "tree");
  ASSERT_EQ(tree.numLinks(), 9);
  ASSERT_EQ(tree.nq, 6);  // two of the eight joints are fixed
  expectJacobiansMatchFiniteDifferences(tree, 13, 10);
}

TEST(Kinematics, SupportIsThePathToTheRoot) {
  const RobotModel tree = loadUrdfString(randomTreeUrdf(5), "tree");
  for (int l = 0; l < tree.numLinks(); ++l) {
    std::vector<int> path;
    for (int k = l; tree.links[k].parent >= 0; k = tree.links[k].parent) {
      const int j = tree.links[k].joint;
      EXPECT_EQ(tree.joints[j].child_link, k);
      EXPECT_LT(tree.links[k].parent, k) << "a parent comes before its child";
      if (tree.joints[j].type != JointType::kFixed) path.insert(path.begin(), j);
    }
    EXPECT_EQ(tree.links[l].support, path) << tree.links[l].name;
  }
}

TEST(Kinematics, CraneForwardKinematicsByHand) {
  const RobotModel crane = loadUrdf(robotPath("crane"));
  ASSERT_EQ(crane.nq, 6);
  RobotData data(crane);
  const double yaw0 = 0.3;
  data.X_WB = Pose::Identity();
  data.X_WB.translate(Vec3(10, 20, 0)).rotate(Eigen::AngleAxisd(yaw0, Vec3::UnitZ()));
  Eigen::VectorXd q(6);
  q << M_PI / 2, 10.0, 5.0, 0.0, 0.0, 0.0;
  forwardKinematics(crane, data, q);
  const int hook = crane.frameIndex("crane_hook");
  const int trolley = crane.frameIndex("crane_trolley");
  ASSERT_GE(hook, 0);
  ASSERT_GE(trolley, 0);
  const Vec3 radial(std::cos(yaw0 + M_PI / 2), std::sin(yaw0 + M_PI / 2), 0);
  const Vec3 base(10, 20, 0);
  EXPECT_LT((data.X_WL[trolley].translation() - (base + 10 * radial + Vec3(0, 0, 15.7))).norm(),
            1e-12);
  EXPECT_LT((data.X_WL[hook].translation() - (base + 10 * radial + Vec3(0, 0, 5.0 - 0.3))).norm(),
            1e-12);
  EXPECT_LT((data.X_WL[hook].linear() -
             Eigen::AngleAxisd(yaw0 + M_PI / 2, Vec3::UnitZ()).toRotationMatrix())
                .norm(),
            1e-12);

  // Hook pitch 0.2 about the jib's y swings the hook point by R_y(0.2) (0, 0, -0.3).
  q << 0.0, 10.0, 5.0, 0.0, 0.2, 0.0;
  data.X_WB = Pose::Identity();
  forwardKinematics(crane, data, q);
  const Vec3 swung(-0.3 * std::sin(0.2), 0, -0.3 * std::cos(0.2));
  EXPECT_LT((data.X_WL[hook].translation() - (Vec3(10, 0, 5) + swung)).norm(), 1e-12);

  // Cable capsule: from the block top (hoist + 0.7) upward by its length.
  computeCollisionPoses(crane, data);
  bool found = false;
  for (std::size_t b = 0; b < crane.bodies.size(); ++b) {
    if (crane.bodies[b].name != "crane_cable/cable") continue;
    found = true;
    const auto& capsule = std::get<Capsule>(crane.bodies[b].shape);
    const Vec3 centre = data.X_WS[b].translation();
    EXPECT_NEAR(centre.z() - 0.5 * capsule.length, 5.0 + 0.7, 1e-12);
    EXPECT_LT((centre.head<2>() - Vec3(10, 0, 0).head<2>()).norm(), 1e-12);
  }
  EXPECT_TRUE(found);
}

TEST(Kinematics, MobileForwardKinematicsByHand) {
  const RobotModel mobile = loadUrdf(robotPath("mobile"));
  ASSERT_EQ(mobile.nq, 6);
  const int gripper = mobile.frameIndex("mobile_gripper");
  ASSERT_GE(gripper, 0);
  RobotData data(mobile);
  Eigen::VectorXd q(6);
  // Base at (1, 2) facing +y, pivot 1 m high, arm level: tip 0.45 + 3.8 m along +y.
  q << 1.0, 2.0, M_PI / 2, 1.0, 0.0, 0.0;
  forwardKinematics(mobile, data, q);
  EXPECT_LT((data.X_WL[gripper].translation() - Vec3(1, 2 + 0.45 + 3.8, 1.0)).norm(), 1e-12);
  EXPECT_LT((data.X_WL[gripper].linear().col(0) - Vec3::UnitY()).norm(), 1e-12);
  // Arm straight up: the tip is 3.8 m above the pivot; a positive pitch raises the arm.
  q << 1.0, 2.0, M_PI / 2, 1.0, M_PI / 2, 0.0;
  forwardKinematics(mobile, data, q);
  EXPECT_LT((data.X_WL[gripper].translation() - Vec3(1, 2.45, 1.0 + 3.8)).norm(), 1e-12);
  // A base pose moves everything rigidly.
  data.X_WB = Pose(Eigen::Translation3d(100, -50, 0));
  forwardKinematics(mobile, data, q);
  EXPECT_LT((data.X_WL[gripper].translation() - Vec3(101, -47.55, 4.8)).norm(), 1e-12);
  // Continuous yaw is not wrapped: q and q + 2 pi give the same poses.
  Eigen::VectorXd q2 = q;
  q2[2] += 2 * M_PI;
  RobotData data2(mobile);
  data2.X_WB = data.X_WB;
  forwardKinematics(mobile, data2, q2);
  EXPECT_LT((data2.X_WL[gripper].matrix() - data.X_WL[gripper].matrix()).norm(), 1e-12);
  EXPECT_EQ(data2.q[2], q2[2]);
}

TEST(Kinematics, JacobianIntoABlockOfAStackedMatrix) {
  const RobotModel mobile = loadUrdf(robotPath("mobile"));
  RobotData data(mobile);
  forwardKinematics(mobile, data, mobile.neutralConfiguration());
  const int gripper = mobile.frameIndex("mobile_gripper");
  Eigen::MatrixXd alone(6, 6), stacked = Eigen::MatrixXd::Constant(8, 12, 7.0);
  frameJacobian(mobile, data, gripper, alone);
  frameJacobian(mobile, data, gripper, stacked.block(1, 6, 6, 6));
  EXPECT_EQ(stacked.block(1, 6, 6, 6), alone);
  EXPECT_EQ(stacked.leftCols(6), Eigen::MatrixXd::Constant(8, 6, 7.0));
  EXPECT_EQ(stacked.row(0).rightCols(6), Eigen::RowVectorXd::Constant(6, 7.0));
}

// Smallest signed distance over the self-collision pairs at q (geometry's GJK/EPA).
double minSelfDistance(const RobotModel& model, RobotData& data, const Eigen::VectorXd& q,
                       const std::vector<std::pair<int, int>>& pairs, std::string* worst) {
  forwardKinematics(model, data, q);
  computeCollisionPoses(model, data);
  double least = std::numeric_limits<double>::infinity();
  for (const auto& [i, j] : pairs) {
    const double d =
        signedDistance(model.bodies[i].shape, data.X_WS[i], model.bodies[j].shape, data.X_WS[j])
            .distance;
    if (d < least) {
      least = d;
      *worst = model.bodies[i].name + " vs " + model.bodies[j].name;
    }
  }
  return least;
}

// The shipped geometry does not collide with itself anywhere in the crane's range, nor for the
// mobile robot with the arm pivot above 0.5 m (lower, a steep arm may touch the base: that is a
// real self-collision for the planner to avoid).
TEST(Kinematics, ShippedRobotsFreeOfSelfCollision) {
  std::mt19937_64 rng(21);
  for (const char* name : {"crane", "mobile"}) {
    const RobotModel model = loadUrdf(robotPath(name));
    RobotData data(model);
    const auto pairs = selfCollisionPairs(model);
    ASSERT_FALSE(pairs.empty());
    for (int k = 0; k < 200; ++k) {
      Eigen::VectorXd q = randomConfiguration(model, rng);
      if (model.name == "mobile") q[3] = std::max(q[3], 0.5);
      std::string worst;
      EXPECT_GT(minSelfDistance(model, data, q, pairs, &worst), 0.01) << name << ": " << worst;
    }
  }
}

TEST(Kinematics, HotPathDoesNotAllocate) {
  for (const char* name : {"crane", "mobile"}) {
    const RobotModel model = loadUrdf(robotPath(name));
    RobotData data(model);
    Eigen::MatrixXd J(6, model.nq), Jp(3, model.nq);
    const Eigen::VectorXd q = model.neutralConfiguration();
    const long before = g_allocations.load();
    for (int rep = 0; rep < 10; ++rep) {
      forwardKinematics(model, data, q);
      computeCollisionPoses(model, data);
      for (int f = 0; f < model.numLinks(); ++f) {
        frameJacobian(model, data, f, J);
        pointJacobianInFrame(model, data, f, Vec3(0.1, 0.2, 0.3), Jp);
      }
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << name;
  }
}

}  // namespace
}  // namespace baustelle
