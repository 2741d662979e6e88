#include "stability/equilibrium.hpp"

#include <glpk.h>
#include <gtest/gtest.h>

#include <cmath>

#include "stability/report.hpp"
#include "stability/test/design_builders.hpp"

namespace baustelle {
namespace {

using testing::firstParts;

// checkEquilibrium taking vectors, so the tests can write states as {0, 1}.
EquilibriumResult check(const StabilityModel& model, const std::vector<int>& parts,
                        const std::vector<int>& fixed = {}, const EquilibriumOptions& o = {}) {
  return checkEquilibrium(model, parts, fixed, o);
}

// ---- GLPK: a second solver on the same LP
struct GlpkAnswer {
  bool feasible = false;
  double objective = 0;  ///< normalised like EquilibriumResult::objective
};

// allow_slack = false fixes every prop and excess-tension column at 0: the state stands iff
// that LP is feasible (the classic feasibility formulation, no objective).
GlpkAnswer solveWithGlpk(const LinearProgram& lp, bool allow_slack) {
  glp_prob* p = glp_create_prob();
  glp_set_obj_dir(p, GLP_MIN);
  glp_add_rows(p, lp.numRows());
  glp_add_cols(p, lp.numCols());
  const auto bounded = [](double v) { return std::abs(v) < 1e30; };
  for (int r = 0; r < lp.numRows(); ++r) {
    const double lo = lp.row_lower[r], hi = lp.row_upper[r];
    const int type = lo == hi                     ? GLP_FX
                     : bounded(lo) && bounded(hi) ? GLP_DB
                     : bounded(lo)                ? GLP_LO
                     : bounded(hi)                ? GLP_UP
                                                  : GLP_FR;
    glp_set_row_bnds(p, r + 1, type, bounded(lo) ? lo : 0, bounded(hi) ? hi : 0);
  }
  std::vector<int> ia{0}, ja{0};
  std::vector<double> ar{0};
  for (int c = 0; c < lp.numCols(); ++c) {
    if (!allow_slack && lp.columns[c].isSlack()) {
      glp_set_col_bnds(p, c + 1, GLP_FX, 0, 0);
    } else {
      glp_set_col_bnds(p, c + 1, GLP_LO, lp.col_lower[c], 0);
    }
    glp_set_obj_coef(p, c + 1, allow_slack ? lp.cost[c] : 0.0);
    for (int e = lp.start[c]; e < lp.start[c + 1]; ++e) {
      ia.push_back(lp.index[e] + 1);
      ja.push_back(c + 1);
      ar.push_back(lp.value[e]);
    }
  }
  glp_load_matrix(p, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  const int ret = glp_simplex(p, &parm);
  GlpkAnswer a;
  a.feasible = ret == 0 && glp_get_status(p) == GLP_OPT;
  if (a.feasible) a.objective = glp_get_obj_val(p) * lp.force_scale / lp.load_weight;
  glp_delete_prob(p);
  return a;
}

// CLP's verdict, cross-checked with GLPK on the same LP (optimum and hard feasibility) and with
// the other imbalance measure (a different LP that must give the same verdict).
bool standsChecked(const StabilityModel& model, const std::vector<int>& parts,
                   const std::vector<int>& fixed, const EquilibriumOptions& options) {
  const EquilibriumResult r = check(model, parts, fixed, options);
  EXPECT_TRUE(r.solved);
  const LinearProgram lp = equilibriumLp(model, parts, fixed, options);
  const GlpkAnswer full = solveWithGlpk(lp, true);
  EXPECT_TRUE(full.feasible);
  EXPECT_NEAR(full.objective, r.objective, 1e-6 * std::max(1.0, r.objective));
  EXPECT_EQ(solveWithGlpk(lp, false).feasible, r.stands) << "GLPK feasibility disagrees";
  EquilibriumOptions interior = options;  // the barrier path of large cold solves
  interior.barrier_min_rows = 0;
  const EquilibriumResult rb = check(model, parts, fixed, interior);
  EXPECT_TRUE(rb.solved);
  EXPECT_EQ(rb.stands, r.stands) << "barrier and dual simplex disagree";
  EXPECT_NEAR(rb.objective, r.objective, 1e-6 * std::max(1.0, r.objective));
  EquilibriumOptions other = options;
  other.measure = options.measure == ImbalanceMeasure::kProps ? ImbalanceMeasure::kExcessTension
                                                              : ImbalanceMeasure::kProps;
  const EquilibriumResult r2 = check(model, parts, fixed, other);
  EXPECT_EQ(r2.stands, r.stands) << "the two imbalance measures disagree";
  const LinearProgram lp2 = equilibriumLp(model, parts, fixed, other);
  EXPECT_EQ(solveWithGlpk(lp2, false).feasible, r.stands);
  return r.stands;
}

std::vector<int> unbalancedParts(const EquilibriumResult& r) {
  std::vector<int> parts;
  for (const PartImbalance& p : r.unbalanced) parts.push_back(p.part);
  std::sort(parts.begin(), parts.end());
  return parts;
}

// ---- A block on a slope stands iff tan(theta) <= mu
TEST(Equilibrium, BlockOnSlopeStandsExactlyUpToTheFrictionAngle) {
  for (double mu : {0.3, 0.5, 0.8}) {
    for (int sides : {4, 8}) {
      EquilibriumOptions o;
      o.mu = mu;
      o.friction_sides = sides;
      for (double delta : {-0.01, 0.01}) {
        const double theta = std::atan(mu) + delta;
        const Design d = testing::blockOnSlope(theta);
        const StabilityModel model = makeStabilityModel(d);
        const bool stands = standsChecked(model, {0, 1}, {0}, o);
        EXPECT_EQ(stands, delta < 0) << "mu " << mu << " sides " << sides << " theta " << theta;
        const EquilibriumResult r = check(model, {0, 1}, {0}, o);
        if (!stands) {
          EXPECT_EQ(unbalancedParts(r), std::vector<int>{1});
          // Props are priced by their L1 norm in world axes, so the cheapest prop is horizontal,
          // pushing into the slope: (W - ...) balance on the cone's edge gives
          // p = W (sin - mu cos) / (cos + mu sin).
          const double w = model.parts[1].weight;
          const double c = std::cos(theta), s = std::sin(theta);
          const Vec3 prop = r.unbalanced[0].prop_force_W;
          EXPECT_NEAR(prop.x(), w * (s - mu * c) / (c + mu * s), 1e-6 * w);
          EXPECT_NEAR(prop.y(), 0.0, 1e-6 * w);
          EXPECT_NEAR(prop.z(), 0.0, 1e-6 * w);
        }
      }
    }
  }
}

// ---- Harmonic stack: the classic overhang limit
TEST(Equilibrium, HarmonicStackStandsBelowTheLimitAndFallsAbove) {
  EquilibriumOptions o;
  o.mu = 0.8;
  for (double f : {0.97, 1.03}) {
    const Design d = testing::harmonicStack({f, f, f, f, f});
    const StabilityModel model = makeStabilityModel(d);
    EXPECT_EQ(standsChecked(model, firstParts(5), {}, o), f < 1) << "factor " << f;
  }
  // Only the top block over the limit: the top block, and only it, is named.
  const Design d = testing::harmonicStack({1.1, 0.9, 0.9, 0.9});
  const StabilityModel model = makeStabilityModel(d);
  const EquilibriumResult r = check(model, firstParts(4), {}, o);
  EXPECT_FALSE(r.stands);
  EXPECT_EQ(unbalancedParts(r), std::vector<int>{3});
  EXPECT_GT(r.objective, 1e-3);
}

// ---- Semicircular voussoir arch: minimum thickness t/R ~ 0.1075 (Milankovitch)
TEST(Equilibrium, VoussoirArchStandsAboveTheMinimumThickness) {
  EquilibriumOptions o;
  o.mu = 1.0;  // friction not limiting
  const int n = 17;
  const double R = 5.0;
  for (double ratio : {0.15, 0.06}) {
    const Design d = testing::voussoirArch(n, R, ratio * R);
    const StabilityModel model = makeStabilityModel(d);
    EXPECT_EQ(standsChecked(model, firstParts(n), {}, o), ratio > 0.1075) << "t/R " << ratio;
  }
  // With 41 voussoirs hinges can form almost anywhere, so the discrete minimum (0.1073 by
  // bisection; 0.1055 for 17, 0.1015 for 9) lies just below the continuous 0.1075.
  for (double ratio : {0.1085, 0.1060}) {
    const Design d = testing::voussoirArch(41, R, ratio * R);
    const StabilityModel model = makeStabilityModel(d);
    EXPECT_EQ(standsChecked(model, firstParts(41), {}, o), ratio > 0.1075) << "t/R " << ratio;
  }
}

TEST(Equilibrium, ArchMissingItsKeystoneFallsAndNamesTheVoussoirs) {
  EquilibriumOptions o;
  o.mu = 1.0;
  const int n = 17;
  const Design d = testing::voussoirArch(n, 5.0, 0.75);
  const StabilityModel model = makeStabilityModel(d);
  std::vector<int> parts;
  for (int j = 0; j < n; ++j) {
    if (j != n / 2) parts.push_back(j);
  }
  EXPECT_FALSE(standsChecked(model, parts, {}, o));
  const EquilibriumResult r = check(model, parts, {}, o);
  ASSERT_FALSE(r.unbalanced.empty());
  // Both halves fall: a part on each side of the gap is named.
  const std::vector<int> named = unbalancedParts(r);
  EXPECT_LT(named.front(), n / 2);
  EXPECT_GT(named.back(), n / 2);
  // Held by robots next to the gap, the two halves lean on them and stand.
  EXPECT_TRUE(standsChecked(model, parts, {n / 2 - 1, n / 2 + 1}, o));
}

// ---- Lateral load: sliding at fraction mu, tipping at half-width / centre height
TEST(Equilibrium, LateralLoadSlidesAndTipsAtTheAnalyticFractions) {
  Design flat;
  testing::addPart(flat, "slab", testing::boxCorners({0, 0, 0}, {1, 1, 0.2}));
  testing::detectInterfaces(flat);
  const StabilityModel slab = makeStabilityModel(flat);
  EquilibriumOptions o;
  o.mu = 0.5;
  for (double frac : {0.49, 0.51}) {
    o.lateral_fraction = frac;
    EXPECT_EQ(standsChecked(slab, {0}, {}, o), frac < 0.5) << "slide " << frac;
  }
  Design tall;
  testing::addPart(tall, "post", testing::boxCorners({0, 0, 0}, {0.4, 0.4, 2.0}));
  testing::detectInterfaces(tall);
  const StabilityModel post = makeStabilityModel(tall);
  o.mu = 0.8;
  for (double frac : {0.19, 0.21}) {
    o.lateral_fraction = frac;
    o.lateral_direction = Vec3(0, -1, 0);
    EXPECT_EQ(standsChecked(post, {0}, {}, o), frac < 0.2) << "tip " << frac;
  }
}

// Tipping post (a = 0.2 m, centre 1 m up) under 0.3 of its weight sideways: moment about the toe
// needs heel tension T with 0.2 W + 0.4 T >= 0.3 W, i.e. T >= 0.25 W.
TEST(Equilibrium, BoltTensionCapacityHoldsATippingPost) {
  Design tall;
  testing::addPart(tall, "post", testing::boxCorners({0, 0, 0}, {0.4, 0.4, 2.0}));
  testing::detectInterfaces(tall);
  const StabilityModel post = makeStabilityModel(tall);
  const double w = post.parts[0].weight;
  EquilibriumOptions o;
  o.mu = 0.8;
  o.lateral_fraction = 0.3;
  for (double cap : {0.24, 0.26}) {
    o.ground_bolt_tension = cap * w;
    EXPECT_EQ(standsChecked(post, {0}, {}, o), cap > 0.25) << "capacity " << cap;
  }
  // A per-interface capacity overrides the uniform one.
  o.ground_bolt_tension = 0;
  o.interface_bolt_tension = {0.26 * w};
  EXPECT_TRUE(check(post, {0}, {}, o).stands);
  // Excess tension is what the kExcessTension measure reports: 0.25 W - 0.2 W beyond 0.2 W.
  o.interface_bolt_tension = {0.2 * w};
  o.measure = ImbalanceMeasure::kExcessTension;
  const EquilibriumResult r = check(post, {0}, {}, o);
  EXPECT_FALSE(r.stands);
  EXPECT_NEAR(r.objective, 0.05, 1e-6);
  ASSERT_EQ(r.unbalanced.size(), 1u);
  EXPECT_NEAR(r.unbalanced[0].excess_tension, 0.05 * w, 1e-6 * w);
}

// The design's connections (Design::connections) set friction and bolts of their joint, over the
// options: a block on a slope just steeper than atan 0.5 slides with mu 0.5 and holds with a
// connection of mu 0.6; a connection of mu 0.4 lets it slide under options of mu 0.8. The
// tipping post of the test above needs 0.25 W of heel tension: one anchor of 0.26 W holds it, one
// of 0.24 W does not; anchors by spacing count along the base's diagonal (0.566 m: two at 0.25 m).
TEST(Equilibrium, DesignConnectionsSetTheirJointsFrictionAndBolts) {
  Design slope = testing::blockOnSlope(std::atan(0.5) + 0.01);
  EquilibriumOptions o;
  o.mu = 0.5;
  EXPECT_FALSE(standsChecked(makeStabilityModel(slope), {0, 1}, {0}, o));
  slope.connections = {Connection{.a = 1, .b = 0, .mu = 0.6, .bolts = std::nullopt}};
  const StabilityModel grippy = makeStabilityModel(slope);
  for (const ContactInterface& c : grippy.interfaces) {  // the joint's, not the wedge's footing
    EXPECT_EQ(c.mu, c.body0 == 0 && c.body1 == 1 ? 0.6 : -1) << c.body0 << "-" << c.body1;
    EXPECT_LT(c.tension, 0);  // no bolts: the options' capacity
  }
  EXPECT_TRUE(standsChecked(grippy, {0, 1}, {0}, o));
  slope.connections[0].mu = 0.4;
  o.mu = 0.8;
  EXPECT_FALSE(standsChecked(makeStabilityModel(slope), {0, 1}, {0}, o));
  // A dry options' mu of 0 with a connection that has friction: the LP gets friction columns.
  slope.connections[0].mu = 0.6;
  o.mu = 0;
  EXPECT_TRUE(standsChecked(makeStabilityModel(slope), {0, 1}, {0}, o));

  Design tall;
  testing::addPart(tall, "post", testing::boxCorners({0, 0, 0}, {0.4, 0.4, 2.0}));
  testing::detectInterfaces(tall);
  const double w = makeStabilityModel(tall).parts[0].weight;
  EquilibriumOptions p;
  p.mu = 0.8;
  p.lateral_fraction = 0.3;
  p.ground_bolt_tension = 10 * w;  // the options' anchor: replaced by the connection's
  for (const double each : {0.24, 0.26}) {
    tall.connections = {
        Connection{.a = 0,
                   .b = Interface::kGround,
                   .mu = -1,
                   .bolts = Bolts{.count = 1, .spacing = 0, .tension = each * w, .shear = 0}}};
    EXPECT_EQ(standsChecked(makeStabilityModel(tall), {0}, {}, p), each > 0.25) << each;
    tall.connections[0].bolts =
        Bolts{.count = 0, .spacing = 0.25, .tension = each * w / 2, .shear = 0};
    const StabilityModel spaced = makeStabilityModel(tall);
    EXPECT_NEAR(spaced.interfaces[0].tension, each * w, 1e-9 * w);
    EXPECT_EQ(standsChecked(spaced, {0}, {}, p), each > 0.25) << each;
  }
}

// ---- Warm starts give the cold answers
class WarmStart : public ::testing::TestWithParam<int> {};

// Param: barrier_min_rows; with 0 every cold solve is an interior point, after which the next
// state is solved cold again (no basis).
TEST_P(WarmStart, AlongASequenceMatchColdSolves) {
  EquilibriumOptions o;
  o.mu = 0.7;
  const Design d = testing::courseDome(5.0, 0.5, 3, 0.7, 1.6);
  const StabilityModel model = makeStabilityModel(d);
  EquilibriumOptions ow = o;
  ow.barrier_min_rows = GetParam();
  EquilibriumSolver solver(model, ow);
  std::vector<int> state{0, 1, 2};  // a cold start with free parts
  EXPECT_FALSE(solver.solve(state).warm_started);
  int warm = 0;
  const int count = 24;  // the first course and a half: closed ring, then staggered blocks
  for (int p = 3; p < count; ++p) {
    // Place p held by a robot, then release it: both transitions warm-start.
    state.push_back(p);
    const std::vector<int> held{p};
    for (bool release : {false, true}) {
      const EquilibriumResult w = release ? solver.solve(state) : solver.solve(state, held);
      const EquilibriumResult c =
          release ? check(model, state, {}, o) : check(model, state, held, o);
      ASSERT_TRUE(w.solved);
      EXPECT_EQ(w.stands, c.stands) << "state " << p;
      EXPECT_NEAR(w.objective, c.objective, 1e-7) << "state " << p;
      EXPECT_EQ(w.rows, c.rows);
      EXPECT_EQ(w.columns, c.columns);
      warm += w.warm_started ? 1 : 0;
    }
  }
  EXPECT_EQ(warm, GetParam() > 0 ? 2 * (count - 3) : 0);
  // Removing a part is not an extension: a cold rebuild.
  state.pop_back();
  EXPECT_FALSE(solver.solve(state).warm_started);
}
INSTANTIATE_TEST_SUITE_P(ColdSolver, WarmStart, ::testing::Values(600, 0));

TEST(Equilibrium, PsiEquilibriumIsZeroIffEveryIntermediateStateStands) {
  EquilibriumOptions o;
  o.mu = 1.0;
  const int n = 9;
  const Design d = testing::voussoirArch(n, 5.0, 1.0);
  const StabilityModel model = makeStabilityModel(d);
  EquilibriumSolver solver(model, o);
  // The arch closes with its keystone: the last state stands, the one before does not.
  const std::vector<int> placed{0, 1, 2, 6, 7, 8};
  const std::vector<int> close_left{3, 5, 4};
  const double psi = psiEquilibrium(solver, placed, close_left);
  EXPECT_GT(psi, 0.0);
  std::vector<int> state = placed;
  double sum = 0;
  for (int w : close_left) {
    state.push_back(w);
    sum += check(model, state, {}, o).objective;
  }
  EXPECT_NEAR(psi, sum, 1e-7);
  EXPECT_TRUE(check(model, state, {}, o).stands);
  // Ranking a second candidate from the same U restores the checkpoint and agrees with cold.
  const std::vector<int> other{5, 3, 4};
  const double psi2 = psiEquilibrium(solver, placed, other);
  state = placed;
  sum = 0;
  for (int w : other) {
    state.push_back(w);
    sum += check(model, state, {}, o).objective;
  }
  EXPECT_NEAR(psi2, sum, 1e-7);
}

TEST(Equilibrium, RejectsBadStatesAndOptions) {
  const Design d = testing::trilithon();
  const StabilityModel model = makeStabilityModel(d);
  EXPECT_THROW(check(model, {0, 0}, {}), std::invalid_argument);
  EXPECT_THROW(check(model, {0, 5}, {}), std::invalid_argument);
  EXPECT_THROW(check(model, {0}, {1}), std::invalid_argument);
  EquilibriumOptions o;
  o.mu = -0.1;
  EXPECT_THROW(check(model, {0}, {}, o), std::invalid_argument);
  o = {};
  o.lateral_fraction = 0.1;
  o.lateral_direction = Vec3(0, 0, 1);
  EXPECT_THROW(check(model, {0}, {}, o), std::invalid_argument);
  o = {};
  o.interface_bolt_tension = {1.0};
  EXPECT_THROW(check(model, {0}, {}, o), std::invalid_argument);
  // Empty state and all-fixed state stand trivially.
  EXPECT_TRUE(check(model, {}, {}).stands);
  EXPECT_TRUE(check(model, {0, 1}, {0, 1}).stands);
}

// CLP returned a wrong "optimal" objective (0.056 instead of 0) on an LP with rounding-level
// entries such as cos(pi/2) = 6e-17; the builder drops them and sorts each column's rows.
TEST(Equilibrium, LpColumnsAreSortedWithoutNearZeroEntries) {
  const Design d = testing::courseDome(5.0, 0.5, 2, 0.5, 1.6);
  const StabilityModel model = makeStabilityModel(d);
  const LinearProgram lp = equilibriumLp(model, firstParts(d.size()), {}, {});
  ASSERT_GT(lp.numCols(), 0);
  for (int c = 0; c < lp.numCols(); ++c) {
    for (int e = lp.start[c]; e < lp.start[c + 1]; ++e) {
      EXPECT_GT(std::abs(lp.value[e]), 1e-9) << "column " << c;
      if (e > lp.start[c]) {
        EXPECT_LT(lp.index[e - 1], lp.index[e]) << "column " << c;
      }
    }
  }
}

// ---- Reports
TEST(StabilityReport, SequenceReportsNameTheFirstFailure) {
  const Design d = testing::harmonicStack({1.1, 0.9, 0.9, 0.9});
  const StabilityModel model = makeStabilityModel(d);
  EquilibriumOptions o;
  o.mu = 0.8;
  const std::vector<int> order = firstParts(4);
  const std::vector<StateReport> reports = reportSequence(model, order, o);
  ASSERT_EQ(reports.size(), 4u);
  for (int j = 0; j < 3; ++j) EXPECT_TRUE(reports[j].equilibrium.stands) << j;
  EXPECT_FALSE(reports[3].equilibrium.stands);
  EXPECT_FALSE(allStand(reports));
  EXPECT_DOUBLE_EQ(reports[0].psi_neighbors, -1.0);
  EXPECT_DOUBLE_EQ(reports[2].psi_neighbors, -1.0);
  const nlohmann::json j = toJson(model, reports, o);
  EXPECT_EQ(j["first_failure"], 3);
  EXPECT_EQ(j["all_stand"], false);
  EXPECT_EQ(j["states"][3]["unbalanced"][0]["part"], "s3");
  EXPECT_EQ(j["states"][3]["added"], "s3");
  EXPECT_EQ(j["states"][1]["parts"], nlohmann::json({"s0", "s1"}));
  const std::string text = toText(model, reports[3]);
  EXPECT_NE(text.find("does NOT stand"), std::string::npos) << text;
  EXPECT_NE(text.find("s3 falls"), std::string::npos) << text;
}

// The threaded prefix sequence: every prefix's verdict and objective as a cold solve of that
// state, whatever the number of runs the order is cut into. The dome's 37 prefixes all stand;
// the overhanging stack's last one falls.
TEST(StabilityReport, EquilibriumSequenceMatchesColdSolvesForAnyRuns) {
  EquilibriumOptions stack_options;
  stack_options.mu = 0.8;
  const std::vector<std::pair<Design, EquilibriumOptions>> cases = {
      {testing::courseDome(5.0, 0.5, 2, 0.5, 1.6), {}},
      {testing::harmonicStack({1.1, 0.9, 0.9, 0.9}), stack_options}};
  int standing = 0, falling = 0;
  for (const auto& [d, o] : cases) {
    const StabilityModel model = makeStabilityModel(d);
    const std::vector<int> order = firstParts(d.size());
    std::vector<EquilibriumResult> cold;
    for (std::size_t j = 0; j < order.size(); ++j) {
      cold.push_back(checkEquilibrium(model, std::span(order).first(j + 1), {}, o));
      (cold.back().stands ? standing : falling) += 1;
    }
    for (const int runs : {1, 2, 3}) {
      const std::vector<EquilibriumResult> seq = equilibriumSequence(model, order, o, runs);
      ASSERT_EQ(seq.size(), order.size());
      for (std::size_t j = 0; j < order.size(); ++j) {
        EXPECT_EQ(seq[j].stands, cold[j].stands) << runs << " runs, prefix " << j;
        EXPECT_NEAR(seq[j].objective, cold[j].objective, 1e-6) << runs << " runs, prefix " << j;
      }
    }
  }
  EXPECT_GT(standing, 0);
  EXPECT_GT(falling, 0);
}

}  // namespace
}  // namespace baustelle
