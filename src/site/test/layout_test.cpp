// The site layout on hand-built designs: a few boxes (one tilted, one standing on edge), a
// 32 x 25 m shell of 300+ tilted cassettes, and designs some of whose parts no robot can reach.
// Stock poses are checked geometrically (flat, on the ground, apart, outside the footprint) and
// reach by witness configurations whose forward kinematics must hit the point.
#include <cmath>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "design/generate.hpp"
#include "robot/data.hpp"
#include "robot/kinematics.hpp"
#include "robot/urdf.hpp"
#include "site/layout.hpp"

namespace baustelle {
namespace {

std::string robotPath(const std::string& name) {
  return fmt::format("{}/data/robots/{}.urdf", BAUSTELLE_SOURCE_DIR, name);
}

ConvexPolytope boxPolytope(const Vec3& size) {
  std::vector<Vec3> corners;
  for (int k = 0; k < 8; ++k) {
    corners.emplace_back((k & 1 ? 0.5 : -0.5) * size.x(), (k & 2 ? 0.5 : -0.5) * size.y(),
                         (k & 4 ? 0.5 : -0.5) * size.z());
  }
  return convexHull(corners);
}

Part boxPart(const std::string& id, const Vec3& size, const Pose& X_WP) {
  Part part;
  part.id = id;
  part.geometry = boxPolytope(size);
  part.X_WP = X_WP;
  part.mass = 10;
  return part;
}

Pose poseAt(const Vec3& p, const Mat3& R = Mat3::Identity()) {
  Pose X = Pose::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

// Four parts: a brick (the wall generator's size) on the ground, a slab tilted 30 degrees, a plate
// standing on its edge (its largest face vertical in the design) and a block on top.
Design smallDesign() {
  Design d;
  d.name = "small";
  d.parts.push_back(boxPart("brick", Vec3(0.5, 0.25, 0.2), poseAt(Vec3(0, 0, 0.1))));
  d.parts.push_back(boxPart(
      "slab", Vec3(1.2, 0.6, 0.1),
      poseAt(Vec3(0.8, 0.2, 0.6), Eigen::AngleAxisd(0.5, Vec3::UnitX()).toRotationMatrix())));
  d.parts.push_back(boxPart(
      "plate", Vec3(1.0, 0.05, 0.8),
      poseAt(Vec3(-0.8, 0.1, 0.4), Eigen::AngleAxisd(0.3, Vec3::UnitZ()).toRotationMatrix())));
  d.parts.push_back(boxPart("top", Vec3(0.3, 0.3, 0.3), poseAt(Vec3(0.1, 0.1, 1.6))));
  return d;
}

// A synclastic shell 32 x 25 m, apex 7 m (the pavilion's envelope): cassettes 1.3 x 1.1 x 0.35 m
// on a grid, tilted to the surface normal and turned about it by a seeded random angle.
Design shellDesign() {
  Design d;
  d.name = "shell";
  const double a = 16.0, b = 12.5, H = 7.0, beta = 0.6;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> turn(-M_PI, M_PI);
  int n = 0;
  for (double x = -15.0; x <= 15.01; x += 1.5) {
    for (double y = -11.5; y <= 11.51; y += 1.3) {
      const double q = (x / a) * (x / a) + (y / b) * (y / b);
      if (q > 1) continue;
      const double z = H * (1 - beta * q - (1 - beta) * q * q);
      const double dq_dx = 2 * x / (a * a), dq_dy = 2 * y / (b * b);
      const double dfdq = -H * (beta + 2 * (1 - beta) * q);
      const Vec3 normal = Vec3(-dfdq * dq_dx, -dfdq * dq_dy, 1).normalized();
      const Mat3 R = rotationBetween(Vec3::UnitZ(), normal) *
                     Eigen::AngleAxisd(turn(rng), Vec3::UnitZ()).toRotationMatrix();
      d.parts.push_back(boxPart(fmt::format("C{:03d}", n++), Vec3(1.3, 1.1, 0.35),
                                poseAt(Vec3(x, y, std::max(z, 0.6)), R)));
    }
  }
  return d;
}

struct Robots {
  RobotModel crane = loadUrdf(robotPath("crane"));
  RobotModel mobile = loadUrdf(robotPath("mobile"));
};

const Robots& robots() {
  static const Robots r;
  return r;
}

std::vector<Vec3> stockVertices(const Design& d, const SiteLayout& layout, int i, double scale) {
  const ConvexPolytope scaled =
      scaledAbout(d.parts[i].geometry, scale, volumeCentroid(d.parts[i].geometry));
  std::vector<Vec3> out;
  for (const Vec3& v : scaled.vertices) out.push_back(layout.X_WP_stock[i] * v);
  return out;
}

bool overlapXY(const Aabb& a, const Aabb& b, double gap) {
  return a.lo.x() - gap < b.hi.x() && b.lo.x() - gap < a.hi.x() && a.lo.y() - gap < b.hi.y() &&
         b.lo.y() - gap < a.hi.y();
}

// Every property the layout promises, checked from the geometry and by forward kinematics.
void expectValidLayout(const Design& d, const SiteOptions& options) {
  const Robots& r = robots();
  const SiteLayout layout = computeSiteLayout(d, r.crane, r.mobile, options);
  ASSERT_EQ(layout.X_WP_stock.size(), d.parts.size());
  EXPECT_TRUE(layout.reach.ok()) << layout.reach.summary();

  const Aabb footprint = d.bounds();
  for (int i = 0; i < d.size(); ++i) {
    const std::string id = d.parts[i].id;
    // Flat: a proper rotation, lowest vertex on z = 0, the resting face's vertices all on it
    // (right side up: of the faces at least half the largest, the one facing down at the target).
    const Mat3 R = layout.X_WP_stock[i].linear();
    EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-12) << id;
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12) << id;
    const std::vector<Vec3> v = stockVertices(d, layout, i, options.part_scale);
    double min_z = 1e9;
    for (const Vec3& p : v) min_z = std::min(min_z, p.z());
    EXPECT_NEAR(min_z, 0.0, 1e-9) << id;
    const ConvexPolytope& g = d.parts[i].geometry;
    const int f = restingFace(g, d.parts[i].X_WP.linear());
    double face_area = 0;
    for (int k = 0; k < static_cast<int>(g.faces.size()); ++k) {
      face_area = std::max(face_area, faceArea(g, k));
    }
    EXPECT_GE(faceArea(g, f), 0.5 * face_area - 1e-12) << id;
    const auto down = [&](int k) { return (d.parts[i].X_WP.linear() * faceNormal(g, k)).z(); };
    EXPECT_LE(topFaceTilt(g, f), 0.15 + 1e-12) << id;
    for (int k = 0; k < static_cast<int>(g.faces.size()); ++k) {
      if (faceArea(g, k) >= 0.5 * face_area && topFaceTilt(g, k) <= 0.15) {
        EXPECT_LE(down(f), down(k) + 1e-9) << id << " face " << k;
      }
    }
    for (const int k : g.faces[f]) EXPECT_NEAR(v[k].z(), 0.0, 1e-9) << id << " vertex " << k;
    EXPECT_LT((R * faceNormal(g, f) + Vec3::UnitZ()).norm(), 1e-9) << id;
    // Outside the footprint, apart from every other stocked part, inside the yard box.
    const Aabb box = layout.stock_boxes[i];
    EXPECT_FALSE(overlapXY(box, footprint, 0.0)) << id;
    for (int j = 0; j < i; ++j) {
      EXPECT_FALSE(overlapXY(box, layout.stock_boxes[j], options.stock_spacing - 1e-9))
          << id << " and " << d.parts[j].id;
    }
    // The mobile robot's base area keeps off the yard.
    EXPECT_FALSE(overlapXY(box, layout.mobile_area, 0.0)) << id;
  }

  // The crane picks each part: a witness configuration within limits puts the hook inside the
  // part's inscribed ball about its stock centroid.
  RobotData crane_data(r.crane), mobile_data(r.mobile);
  crane_data.X_WB = layout.crane_X_WB;
  mobile_data.X_WB = layout.mobile_X_WB;
  const int hook = r.crane.frameIndex("crane_hook");
  const int gripper = r.mobile.frameIndex("mobile_gripper");
  const RobotModel mobile_site =
      withJointLimits(r.mobile, layout.mobile_q_lower, layout.mobile_q_upper);
  for (int i = 0; i < d.size(); ++i) {
    const Part& part = d.parts[i];
    const Vec3 c = volumeCentroid(part.geometry);
    const Vec3 stock_W = layout.X_WP_stock[i] * c;
    // Half the smallest box side, scaled: the inscribed ball of a box about its centre.
    const double r_in = 0.5 * options.part_scale * boundingBox(part.geometry).size().minCoeff();
    const Eigen::VectorXd q_crane =
        craneReachConfiguration(layout.crane_reach, layout.crane_X_WB.inverse() * stock_W);
    EXPECT_TRUE(r.crane.withinLimits(q_crane, 1e-12)) << part.id;
    forwardKinematics(r.crane, crane_data, q_crane);
    EXPECT_LE((crane_data.X_WL[hook].translation() - stock_W).norm(), r_in + 1e-9) << part.id;

    // The mobile robot reaches the target centroid's inscribed ball, within the site's limits.
    const Vec3 target_W = part.X_WP * c;
    Eigen::VectorXd q_mobile(r.mobile.nq);
    ASSERT_TRUE(mobileReachConfiguration(layout.mobile_reach,
                                         layout.mobile_X_WB.inverse() * target_W, q_mobile))
        << part.id;
    EXPECT_TRUE(mobile_site.withinLimits(q_mobile, 1e-9)) << part.id;
    forwardKinematics(r.mobile, mobile_data, q_mobile);
    EXPECT_LE((mobile_data.X_WL[gripper].translation() - target_W).norm(), r_in + 1e-9) << part.id;
  }

  // Start configurations within limits, the mast clear of the footprint, the mobile robot's
  // shapes outside the footprint.
  EXPECT_TRUE(r.crane.withinLimits(layout.crane_q_start));
  EXPECT_TRUE(mobile_site.withinLimits(layout.mobile_q_start, 1e-12));
  const Vec3 mast = layout.crane_X_WB.translation();
  const Vec3 nearest = mast.cwiseMax(footprint.lo).cwiseMin(footprint.hi);
  EXPECT_GE((mast - nearest).head<2>().norm(), options.crane_clearance);
  forwardKinematics(r.mobile, mobile_data, layout.mobile_q_start);
  computeCollisionPoses(r.mobile, mobile_data);
  for (std::size_t b = 0; b < r.mobile.bodies.size(); ++b) {
    EXPECT_FALSE(
        overlapXY(boundingBox(r.mobile.bodies[b].shape, mobile_data.X_WS[b]), footprint, 0.0))
        << r.mobile.bodies[b].name;
  }
}

TEST(SiteLayout, SmallDesign) {
  const Design d = smallDesign();
  expectValidLayout(d, SiteOptions{});
  SiteOptions full;
  full.part_scale = 1.0;
  full.stock_spacing = 0.3;
  expectValidLayout(d, full);
}

TEST(SiteLayout, StandingPlateLiesOnItsLargestFace) {
  const Design d = smallDesign();
  const SiteLayout layout = computeSiteLayout(d, robots().crane, robots().mobile);
  const Aabb plate = layout.stock_boxes[2];  // 1.0 x 0.8 face down, 0.05 * 0.8 high
  EXPECT_NEAR(plate.size().z(), 0.05 * 0.8, 1e-9);
  EXPECT_NEAR(std::max(plate.size().x(), plate.size().y()), 1.0 * 0.8, 1e-9);
  EXPECT_NEAR(std::min(plate.size().x(), plate.size().y()), 0.8 * 0.8, 1e-9);
}

TEST(SiteLayout, LargeShell) {
  const Design d = shellDesign();
  ASSERT_GT(d.size(), 250);
  const Aabb fp = d.bounds();
  EXPECT_GT(fp.size().x(), 30.0);
  EXPECT_GT(fp.size().y(), 23.0);
  expectValidLayout(d, SiteOptions{});
}

// The generators' designs with default options: the 2 m-scale arch and the 376-part pavilion.
TEST(SiteLayout, GeneratedArch) { expectValidLayout(generateDesignUnfinalized("arch"), {}); }

TEST(SiteLayout, GeneratedPavilion) {
#if defined(__SANITIZE_ADDRESS__)
  // Generating the shell takes ~20 s under ASan; LargeShell covers the same code at that size.
  GTEST_SKIP() << "slow under AddressSanitizer";
#endif
  const Design buga = generateDesignUnfinalized("buga");  // no neighbour graph needed
  ASSERT_EQ(buga.size(), 376);
  expectValidLayout(buga, SiteOptions{});
}

TEST(SiteLayout, FootprintAwayFromTheOriginAndTurned) {
  // Longer along y: the crane goes beside the west side; the site follows the footprint.
  Design d;
  for (int k = 0; k < 12; ++k) {
    d.parts.push_back(boxPart(fmt::format("B{}", k), Vec3(0.5, 0.5, 0.5),
                              poseAt(Vec3(500.0, -300.0 + 1.0 * k, 0.25))));
  }
  const SiteLayout layout = computeSiteLayout(d, robots().crane, robots().mobile);
  EXPECT_LT(layout.crane_X_WB.translation().x(), 500.0 - 3.0);
  EXPECT_NEAR(layout.crane_X_WB.translation().y(), -300.0 + 5.5, 1e-9);
  expectValidLayout(d, SiteOptions{});
}

TEST(SiteLayout, UnreachablePartsAreReportedById) {
  Design d = smallDesign();
  // 14 m up: above the mobile robot's 10.3 m and the crane's handover height.
  d.parts.push_back(boxPart("sky", Vec3(0.4, 0.4, 0.4), poseAt(Vec3(0, 0, 14.0))));
  const SiteLayout layout = computeSiteLayout(d, robots().crane, robots().mobile);
  EXPECT_EQ(layout.reach.target_unreachable, std::vector<std::string>{"sky"});
  EXPECT_EQ(layout.reach.handover_unreachable, std::vector<std::string>{"sky"});
  EXPECT_TRUE(layout.reach.stock_unreachable.empty());
  EXPECT_NE(layout.reach.summary().find("sky"), std::string::npos);

  // A 4 cm tile on the ground: the gripper's tool point stops at 0.1 m, beyond the tile's inner
  // radius (a known limit of the conservative tool-point test).
  Design tile;
  tile.parts.push_back(boxPart("tile", Vec3(0.3, 0.3, 0.04), poseAt(Vec3(0, 0, 0.02))));
  EXPECT_EQ(computeSiteLayout(tile, robots().crane, robots().mobile).reach.target_unreachable,
            std::vector<std::string>{"tile"});

  // 120 m long: the crane beside the middle cannot cover the ends.
  Design wide;
  wide.parts.push_back(boxPart("west", Vec3(0.5, 0.5, 0.5), poseAt(Vec3(-60, 0, 0.25))));
  wide.parts.push_back(boxPart("middle", Vec3(0.5, 0.5, 0.5), poseAt(Vec3(0, 0, 0.25))));
  wide.parts.push_back(boxPart("east", Vec3(0.5, 0.5, 0.5), poseAt(Vec3(60, 0, 0.25))));
  const SiteLayout far = computeSiteLayout(wide, robots().crane, robots().mobile);
  EXPECT_EQ(far.reach.handover_unreachable, (std::vector<std::string>{"west", "east"}));
  EXPECT_TRUE(far.reach.target_unreachable.empty());  // base x limits cover +-60 m + margin
}

TEST(SiteReach, CraneWorkspaceFromTheUrdf) {
  const RobotModel& crane = robots().crane;
  const CraneReach reach =
      computeCraneReach(crane, crane.frameIndex("crane_hook"), crane.q_lower, crane.q_upper);
  EXPECT_NEAR(reach.r_min, 3.0, 1e-12);
  EXPECT_NEAR(reach.r_max, 50.0, 1e-12);
  EXPECT_NEAR(reach.z_min, 0.0, 1e-12);   // hoist 0.3 minus the 0.3 m hook
  EXPECT_NEAR(reach.z_max, 13.7, 1e-12);  // hoist 14.0 minus the hook
  EXPECT_NEAR(craneReachGap(reach, Vec3(0, 2, 5)), 1.0, 1e-12);
  EXPECT_NEAR(craneReachGap(reach, Vec3(53, 0, 17.7)), 5.0, 1e-12);
  EXPECT_EQ(craneReachGap(reach, Vec3(-20, 20, 5)), 0.0);
}

TEST(SiteReach, MobileWorkspaceFromTheUrdf) {
  const RobotModel& mobile = robots().mobile;
  const MobileReach reach = computeMobileReach(mobile, mobile.frameIndex("mobile_gripper"),
                                               mobile.q_lower, mobile.q_upper);
  EXPECT_NEAR(reach.profile.front().rho, 0.45 + 3.8, 1e-12);
  EXPECT_NEAR(reach.profile.front().z_low, 0.1, 1e-12);
  EXPECT_NEAR(reach.profile.back().z_high, 6.5 + 3.8 * std::sin(1.45), 1e-12);
  EXPECT_NEAR(reach.rho_max, 4.25, 1e-12);
  EXPECT_EQ(mobileReachGap(reach, Vec3(3, 4, 7.0)), 0.0);  // the crown height
  EXPECT_NEAR(mobileReachGap(reach, Vec3(3, 4, 11.27)), 11.27 - 6.5 - 3.8 * std::sin(1.45), 1e-9);
  EXPECT_NEAR(mobileReachGap(reach, Vec3(3, 4, 0.04)), 0.06, 1e-9);
  // Beyond the base's x limits and the arm's reach.
  EXPECT_TRUE(std::isinf(mobileReachGap(reach, Vec3(70, 0, 1))));
}

TEST(SiteReach, RobotsOfAnotherKindAreRejected) {
  const RobotModel& mobile = robots().mobile;
  // The mobile robot is not a crane: its first joint is prismatic.
  EXPECT_THROW(computeCraneReach(mobile, mobile.frameIndex("mobile_gripper"), mobile.q_lower,
                                 mobile.q_upper),
               InputError);
  const RobotModel& crane = robots().crane;
  EXPECT_THROW(
      computeMobileReach(crane, crane.frameIndex("crane_hook"), crane.q_lower, crane.q_upper),
      InputError);
  SiteOptions bad;
  bad.crane_tool = "no_such_frame";
  EXPECT_THROW(computeSiteLayout(smallDesign(), crane, mobile, bad), InputError);
}

}  // namespace
}  // namespace baustelle
