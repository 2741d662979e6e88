#include "stability/psi.hpp"

#include "stability/bound.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "stability/test/design_builders.hpp"

namespace baustelle {
namespace {

using testing::firstParts;

// Trilithon parts: 0 left post, 1 right post, 2 lintel.
TEST(PsiNeighbors, TrilithonByHand) {
  const Design d = testing::trilithon();
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace ws(model);
  const std::vector<int> none, posts{0, 1}, left{0};
  // A post on the ground: the ground is its one placed neighbour.
  EXPECT_DOUBLE_EQ(psiNeighbors(d, none, std::vector<int>{0}), -1.0);
  // The lintel on both posts: 2 placed neighbours.
  EXPECT_DOUBLE_EQ(psiNeighbors(d, posts, std::vector<int>{2}), -2.0);
  EXPECT_DOUBLE_EQ(psiNeighbors(d, left, std::vector<int>{2}), -1.0);
  // W = (left post, lintel) on empty U: sequential counts the post for the lintel:
  // -(1 + 1)/2; literal: -(1 + 0)/2.
  const std::vector<int> post_lintel{0, 2};
  EXPECT_DOUBLE_EQ(psiNeighbors(d, none, post_lintel), -1.0);
  EXPECT_DOUBLE_EQ(psiNeighbors(d, none, post_lintel, {.count_earlier_new_parts = false}), -0.5);
  // W = (lintel, right post) on U = {left post}: lintel 1, right post ground + lintel = 2.
  const std::vector<int> lintel_post{2, 1};
  EXPECT_DOUBLE_EQ(psiNeighbors(d, left, lintel_post), -1.5);
  EXPECT_DOUBLE_EQ(psiNeighbors(d, left, lintel_post, {.count_earlier_new_parts = false}), -1.0);
  // The model overload agrees.
  EXPECT_DOUBLE_EQ(psiNeighbors(model, ws, left, lintel_post), -1.5);
  EXPECT_DOUBLE_EQ(psiNeighbors(model, ws, none, post_lintel, {.count_earlier_new_parts = false}),
                   -0.5);
  EXPECT_DOUBLE_EQ(psiNeighbors(model, ws, posts, none), 0.0);
}

TEST(PsiNeighbors, RejectsBadIndices) {
  const Design d = testing::trilithon();
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace ws(model);
  const std::vector<int> u{0}, w_dup{0}, w_rep{2, 2}, w_bad{7};
  EXPECT_THROW(psiNeighbors(d, u, w_dup), std::invalid_argument);
  EXPECT_THROW(psiNeighbors(model, ws, u, w_dup), std::invalid_argument);
  EXPECT_THROW(psiNeighbors(model, ws, u, w_rep), std::invalid_argument);
  EXPECT_THROW(psiNeighbors(d, u, w_bad), std::invalid_argument);
  EXPECT_THROW(psiStatics(model, ws, u, w_bad), std::invalid_argument);
}

TEST(PsiNeighbors, ModelAndDesignOverloadsAgreeOnADome) {
  const Design d = testing::courseDome(6.0, 0.4, 4, 1.0, 1.5);
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace ws(model);
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<int> perm = firstParts(d.size());
    std::shuffle(perm.begin(), perm.end(), rng);
    const int nu = static_cast<int>(rng() % 30), nw = 1 + static_cast<int>(rng() % 3);
    const std::span<const int> u(perm.data(), nu), w(perm.data() + nu, nw);
    for (bool seq : {true, false}) {
      EXPECT_DOUBLE_EQ(psiNeighbors(d, u, w, {seq}), psiNeighbors(model, ws, u, w, {seq}));
    }
  }
}

// Lintel x in [-1, 1] rests on the posts' tops over x in [-1, -0.5] and [0.5, 1] (midpoints
// +-0.75); each post's centre is at x = -+1. Least-squares forces are vertical: ground-post
// (m_p + m_l/2) g, post-lintel m_l g / 2. The lintel's reaction acts 0.25 m inside each post's
// centre line, leaving the posts with free moments +-c, c = 0.25 * m_l g / 2 = 0.125 m_l g; the
// lintel has none. With the grounded Laplacian L = [[2,-1,0],[-1,2,-1],[0,-1,2]] (left post,
// lintel, right post), L z = (-c, 0, c) gives z = (-c/2, 0, c/2), so every one of the four
// interfaces carries a couple c/2: Torques = 2c = 0.25 m_l g, psi_statics = Torques / 3.
TEST(PsiStatics, TrilithonByHand) {
  const Design d = testing::trilithon();
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace ws(model);
  const double mp = d.parts[0].mass, ml = d.parts[2].mass, g = kGravity;
  const std::vector<int> all{0, 1, 2};
  const StaticsSolution s = solveStatics(model, ws, all);
  ASSERT_EQ(s.interfaces.size(), 4u);
  EXPECT_TRUE(s.unsupported.empty());
  for (size_t a = 0; a < s.interfaces.size(); ++a) {
    const ContactInterface& c = model.interfaces[s.interfaces[a]];
    const double expected = c.body0 == Interface::kGround ? (mp + ml / 2) * g : ml * g / 2;
    EXPECT_NEAR(s.force_W[a].z(), expected, 1e-9 * expected);
    EXPECT_NEAR(s.force_W[a].head<2>().norm(), 0.0, 1e-9 * expected);
    EXPECT_NEAR(s.couple_W[a].norm(), 0.125 * ml * g / 2, 1e-9 * ml * g);
  }
  EXPECT_NEAR(s.torques, 0.25 * ml * g, 1e-9 * ml * g);
  EXPECT_NEAR(psiStatics(model, ws, std::vector<int>{0, 1}, std::vector<int>{2}), 0.25 * ml * g / 3,
              1e-9 * ml * g);
  EXPECT_NEAR(psiStatics(d, std::vector<int>{0, 1}, std::vector<int>{2}), 0.25 * ml * g / 3,
              1e-9 * ml * g);
  // One post: its reaction is on its centre line, no couple.
  EXPECT_NEAR(psiStatics(model, ws, std::vector<int>{}, std::vector<int>{0}), 0.0, 1e-9 * mp * g);
  // Lintel cantilevered off the left post (a chain): the post-lintel couple is the lintel's
  // weight times 0.75 m; the ground couple is the lintel's weight times 1 m about (-1, 0, 0)
  // (the post's own weight acts on that point): Torques = 1.75 m_l g over 2 parts.
  EXPECT_NEAR(psiStatics(model, ws, std::vector<int>{0}, std::vector<int>{2}), 1.75 * ml * g / 2,
              1e-9 * ml * g);
}

// Four identical blocks (width 1, height 0.5), block i shifted by i*d. Interface midpoints: ground
// under block 0 at x = 0, between blocks i and i+1 at (i + 1/2) d. In a chain each couple is
// the moment of the weight above about the midpoint: 6d, 4.5d, 2d, 0.5d (times m g), so
// Torques = 13 m g d and psi_statics = 13 m g d / 4.
TEST(PsiStatics, OffsetTowerByHand) {
  const double shift = 0.1;
  const Design d = testing::offsetTower(4, shift);
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace ws(model);
  const double mg = d.parts[0].mass * kGravity;
  const std::vector<int> all = firstParts(4);
  const StaticsSolution s = solveStatics(model, ws, all);
  EXPECT_NEAR(s.torques, 13 * mg * shift, 1e-9 * mg);
  EXPECT_NEAR(s.psi, 13 * mg * shift / 4, 1e-9 * mg);
  EXPECT_NEAR(psiStatics(model, ws, firstParts(2), std::vector<int>{2}),
              (3 + 2 + 0.5) * mg * shift / 3, 1e-9 * mg);
  // A straight tower carries no couples.
  const Design straight = testing::offsetTower(4, 0.0);
  const StabilityModel ms = makeStabilityModel(straight);
  PsiWorkspace wss(ms);
  EXPECT_NEAR(psiStatics(ms, wss, firstParts(3), std::vector<int>{3}), 0.0, 1e-9 * mg);
}

// Reference: dense minimum-norm least squares (complete orthogonal decomposition) of the same
// force and couple systems.
double denseTorques(const StabilityModel& model, const std::vector<int>& parts) {
  std::vector<int> row(model.size(), -1);
  for (size_t i = 0; i < parts.size(); ++i) row[parts[i]] = static_cast<int>(i);
  std::vector<int> ifaces;
  for (int k = 0; k < static_cast<int>(model.interfaces.size()); ++k) {
    const ContactInterface& c = model.interfaces[k];
    if (row[c.body1] >= 0 && (c.body0 < 0 || row[c.body0] >= 0)) ifaces.push_back(k);
  }
  const int n = static_cast<int>(parts.size()), m = static_cast<int>(ifaces.size());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * n, 3 * m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * n);
  for (int a = 0; a < m; ++a) {
    const ContactInterface& c = model.interfaces[ifaces[a]];
    A.block<3, 3>(3 * row[c.body1], 3 * a) = Eigen::Matrix3d::Identity();
    if (c.body0 >= 0) A.block<3, 3>(3 * row[c.body0], 3 * a) = -Eigen::Matrix3d::Identity();
  }
  for (int i = 0; i < n; ++i) b(3 * i + 2) = model.parts[parts[i]].weight;
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(A);
  const Eigen::VectorXd f = cod.solve(b);
  Eigen::VectorXd minus_m = Eigen::VectorXd::Zero(3 * n);
  for (int a = 0; a < m; ++a) {
    const ContactInterface& c = model.interfaces[ifaces[a]];
    const Vec3 fa = f.segment<3>(3 * a);
    minus_m.segment<3>(3 * row[c.body1]) -= (c.centroid_W - model.parts[c.body1].com_W).cross(fa);
    if (c.body0 >= 0) {
      minus_m.segment<3>(3 * row[c.body0]) += (c.centroid_W - model.parts[c.body0].com_W).cross(fa);
    }
  }
  const Eigen::VectorXd tau = cod.solve(minus_m);
  double torques = 0;
  for (int a = 0; a < m; ++a) torques += tau.segment<3>(3 * a).norm();
  return torques;
}

TEST(PsiStatics, MatchesDenseMinimumNormLeastSquaresOnArchAndDome) {
  const Design arch = testing::voussoirArch(9, 4.0, 0.6);
  const Design dome = testing::courseDome(6.0, 0.4, 3, 0.8, 1.5);
  for (const Design* d : {&arch, &dome}) {
    const StabilityModel model = makeStabilityModel(*d);
    PsiWorkspace ws(model);
    for (int count : {d->size() / 3, d->size() - 1, d->size()}) {
      const std::vector<int> parts = firstParts(count);
      const double expected = denseTorques(model, parts);
      const StaticsSolution s = solveStatics(model, ws, parts);
      EXPECT_GT(expected, 0.0);
      EXPECT_NEAR(s.torques, expected, 1e-8 * expected) << d->name << " " << count;
    }
  }
}

TEST(PsiStatics, UnsupportedPartsAreListedAndLeftOut) {
  const Design d = testing::offsetTower(4, 0.1);
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace ws(model);
  // Blocks 2 and 3 without 0 and 1 float: nothing to solve for them.
  const StaticsSolution s = solveStatics(model, ws, std::vector<int>{2, 3});
  EXPECT_EQ(s.unsupported, (std::vector<int>{2, 3}));
  EXPECT_TRUE(s.interfaces.empty());
  EXPECT_DOUBLE_EQ(s.torques, 0.0);
  // Block 0 with floating block 3: only block 0 is solved.
  const StaticsSolution t = solveStatics(model, ws, std::vector<int>{0, 3});
  EXPECT_EQ(t.unsupported, (std::vector<int>{3}));
  EXPECT_EQ(t.interfaces.size(), 1u);
}

TEST(PsiStatics, CacheReturnsTheSameValueForAnyOrderOfW) {
  const Design d = testing::voussoirArch(9, 4.0, 0.6);
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace cached(model), plain(model);
  plain.setCacheEnabled(false);
  const std::vector<int> u{0, 1, 2, 8}, w1{3, 4, 7}, w2{7, 3, 4}, w3{4, 5, 7};
  const double a = psiStatics(model, cached, u, w1);
  EXPECT_EQ(cached.cacheHits(), 0);
  EXPECT_DOUBLE_EQ(psiStatics(model, cached, u, w2), a);
  EXPECT_EQ(cached.cacheHits(), 1);
  EXPECT_DOUBLE_EQ(psiStatics(model, plain, u, w2), a);
  EXPECT_DOUBLE_EQ(psiStatics(model, cached, u, w3), psiStatics(model, plain, u, w3));
  // A different U invalidates the cache.
  const std::vector<int> u2{0, 1, 2};
  EXPECT_DOUBLE_EQ(psiStatics(model, cached, u2, w1), psiStatics(model, plain, u2, w1));
  EXPECT_EQ(plain.cacheHits(), 0);
}

TEST(StabilityBound, DispatchesToTheConfiguredPsi) {
  const Design d = testing::trilithon();
  const StabilityModel model = makeStabilityModel(d);
  PsiWorkspace ws(model);
  const std::vector<int> u{0, 1}, w{2};
  for (const char* name : {"none", "neighbors", "statics", "equilibrium"}) {
    const std::optional<PsiKind> kind = parsePsiKind(name);
    ASSERT_TRUE(kind.has_value()) << name;
    EXPECT_EQ(toString(*kind), name);
    StabilityBound bound(model, *kind);
    const double psi = bound.evaluate(u, w);
    switch (*kind) {
      case PsiKind::kNone:
        EXPECT_EQ(psi, 0.0);
        break;
      case PsiKind::kNeighbors:
        EXPECT_DOUBLE_EQ(psi, -2.0);
        break;
      case PsiKind::kStatics:
        EXPECT_DOUBLE_EQ(psi, psiStatics(model, ws, u, w));
        break;
      case PsiKind::kEquilibrium:
        EXPECT_EQ(psi, 0.0);  // the trilithon stands
        break;
    }
  }
  EXPECT_EQ(parsePsiKind("neighbours"), PsiKind::kNeighbors);
  EXPECT_FALSE(parsePsiKind("torques").has_value());
}

TEST(StabilityModel, OrientsInterfacesAndComputesMassProperties) {
  const Design d = testing::blockOnSlope(0.3);
  const StabilityModel model = makeStabilityModel(d);
  ASSERT_EQ(model.size(), 2);
  // Block's centre: 0.1 m above the incline midpoint along the incline normal.
  const Vec3 n(-std::sin(0.3), 0, std::cos(0.3));
  EXPECT_TRUE((model.parts[1].com_W - (Vec3(1, 0, std::tan(0.3)) + 0.1 * n)).norm() < 1e-12);
  int contact = -1;
  for (int k = 0; k < static_cast<int>(model.interfaces.size()); ++k) {
    if (model.interfaces[k].body0 == 0) contact = k;
  }
  ASSERT_GE(contact, 0);
  const ContactInterface& c = model.interfaces[contact];
  EXPECT_EQ(c.body1, 1);
  EXPECT_TRUE((c.normal_W - n).norm() < 1e-12);
  // Downhill tangent.
  EXPECT_TRUE((c.t1_W - Vec3(-std::cos(0.3), 0, -std::sin(0.3))).norm() < 1e-12);
  EXPECT_NEAR(c.area, 0.8, 1e-12);
  EXPECT_TRUE(model.parts[0].on_ground);
  EXPECT_FALSE(model.parts[1].on_ground);
}

}  // namespace
}  // namespace baustelle
