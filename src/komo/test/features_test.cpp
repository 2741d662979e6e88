// Every feature's Jacobian against central finite differences at random points, for both robots,
// with and without held parts, per feature and on the assembled NLP (optim's maxJacobianError).
// Large margins make many collision pairs active, so the collision Jacobians are exercised.

#include <algorithm>
#include <cctype>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "fixture.hpp"
#include "komo/initialisation.hpp"
#include "komo/problem.hpp"

namespace baustelle::komo {
namespace {

// Feature name of an objective: its name without part ids, slice tags and details in
// parentheses ("collision held P001 @3+1/4 (...)" -> "collision held"). No std::regex: GCC 12
// warns inside it under the sanitizers.
std::string featureOf(const std::string& objective) {
  std::string name = objective.substr(0, objective.find(" ("));
  std::istringstream words(name);
  std::string word, out;
  while (words >> word) {
    const bool part_id =
        word.size() > 1 && word[0] == 'P' && std::all_of(word.begin() + 1, word.end(), ::isdigit);
    if (part_id || word[0] == '@') continue;
    if (!out.empty()) out += ' ';
    out += word;
  }
  return out;
}

Eigen::MatrixXd dense(const JacobianPattern& pattern, const Eigen::VectorXd& values, int rows,
                      int cols) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, cols);
  for (int k = 0; k < pattern.size(); ++k) J(pattern.rows[k], pattern.cols[k]) += values[k];
  return J;
}

struct FeatureErrors {
  std::map<std::string, double> error;     // max |J - J_fd| per feature
  std::map<std::string, double> activity;  // max |J| per feature (0 = never active)
};

FeatureErrors checkFeatures(KomoProblem& problem, const Eigen::VectorXd& x, double h) {
  const NlpStructure& s = problem.structure();
  const int n = s.numVariables;
  NlpEvaluation e, ep, em;
  e.resize(s);
  ep.resize(s);
  em.resize(s);
  problem.evaluate(x, e);
  const Eigen::MatrixXd J[3] = {
      dense(s.residualJacobian, e.residualJacobian, s.numResiduals, n),
      dense(s.equalityJacobian, e.equalityJacobian, s.numEqualities, n),
      dense(s.inequalityJacobian, e.inequalityJacobian, s.numInequalities, n)};
  Eigen::MatrixXd F[3] = {Eigen::MatrixXd::Zero(s.numResiduals, n),
                          Eigen::MatrixXd::Zero(s.numEqualities, n),
                          Eigen::MatrixXd::Zero(s.numInequalities, n)};
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    problem.evaluate(xp, ep);
    problem.evaluate(xm, em);
    F[0].col(i) = (ep.residuals - em.residuals) / (2 * h);
    F[1].col(i) = (ep.equalities - em.equalities) / (2 * h);
    F[2].col(i) = (ep.inequalities - em.inequalities) / (2 * h);
  }
  FeatureErrors out;
  for (const KomoProblem::ObjectiveRows& o : problem.objectiveRows()) {
    const std::string f = featureOf(o.name);
    const double err =
        (J[o.block].middleRows(o.row0, o.rows) - F[o.block].middleRows(o.row0, o.rows))
            .cwiseAbs()
            .maxCoeff();
    const double act = J[o.block].middleRows(o.row0, o.rows).cwiseAbs().maxCoeff();
    out.error[f] = std::max(out.error[f], err);
    out.activity[f] = std::max(out.activity[f], act);
  }
  return out;
}

// A random point near the initialisation: joints and grasps perturbed.
Eigen::VectorXd perturbed(const KomoProblem& problem, Eigen::VectorXd x, std::mt19937_64& rng,
                          double sigma) {
  std::normal_distribution<double> noise(0.0, sigma);
  const NlpBounds b = problem.bounds();
  for (int i = 0; i < x.size(); ++i) {
    x[i] += noise(rng);
    if (b.lower.size()) x[i] = std::clamp(x[i], b.lower[i] + 1e-4, b.upper[i] - 1e-4);
  }
  return x;
}

KomoOptions wideMargins() {
  KomoOptions o;
  o.robot_margin = 1.5;  // many robot pairs within the margin
  o.placing_margin = 1.5;
  o.part_margin = 1.0;
  o.slices_per_phase = 4;  // keeps P_full small for finite differences
  o.velocity_limits = true;
  return o;
}

void expectAccurate(const FeatureErrors& f, const std::set<std::string>& expected,
                    const std::string& what) {
  for (const std::string& name : expected) {
    ASSERT_TRUE(f.error.count(name)) << what << ": no feature '" << name << "'";
    EXPECT_GT(f.activity.at(name), 0.0) << what << ": feature '" << name << "' never active";
  }
  for (const auto& [name, err] : f.error) {
    // Distances come from GJK/EPA (exact to ~1e-9 m of the shapes' size): the finite-difference
    // noise is ~1e-9 / h on collision and touch rows.
    EXPECT_LT(err, 2e-4 * std::max(1.0, f.activity.at(name))) << what << ": " << name;
  }
}

TEST(Features, PoseProblemJacobians) {
  const auto& w = test::pavilion();
  for (const int part : {60, 330}) {
    const Scene scene = test::sceneFor(w, {part}, test::neighboursBelow(w.design, part));
    KomoProblem problem(scene, sequentialSkeleton({part}), siteStartState(w.layout),
                        ProblemKind::kPose, wideMargins());
    const Eigen::VectorXd x0 = initialisePose(problem);
    std::mt19937_64 rng(part);
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd x = perturbed(problem, x0, rng, 0.05);
      expectAccurate(checkFeatures(problem, x, 1e-5),
                     {"touch mobile", "fitPose", "pose cost", "collision mobile"}, "P_pose");
      EXPECT_LT(maxJacobianError(problem, x, 1e-5), 2e-3);
    }
  }
}

TEST(Features, SequenceProblemJacobiansWithHeldParts) {
  const auto& w = test::pavilion();
  const Scene scene = test::sceneFor(w, {200, 201}, {});
  KomoProblem problem(scene, sequentialSkeleton({200, 201}), siteStartState(w.layout),
                      ProblemKind::kSequence, wideMargins());
  const Eigen::VectorXd x0 = initialiseSequence(problem);
  std::mt19937_64 rng(23);
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd x = perturbed(problem, x0, rng, 0.05);
    expectAccurate(
        checkFeatures(problem, x, 1e-5),
        {"touch crane", "touch crane inside", "touch mobile", "pick", "handover", "fitPose",
         "postLift", "preHandover height", "preHandover footprint", "step crane", "step mobile",
         "collision crane", "collision mobile", "collision held", "collision cross"},
        "P_seq");
    EXPECT_LT(maxJacobianError(problem, x, 1e-5), 2e-3);
  }
}

TEST(Features, FullProblemJacobians) {
  const auto& w = test::pavilion();
  const int part = 300;
  const Scene scene = test::sceneFor(w, {part}, test::neighboursBelow(w.design, part));
  const Skeleton skeleton = sequentialSkeleton({part});
  // As after a placement: P_full begins with the gripper's retreat.
  StartState start = siteStartState(w.layout);
  start.mobile_released = true;
  KomoProblem seq(scene, skeleton, start, ProblemKind::kSequence, wideMargins());
  const Eigen::VectorXd xs = initialiseSequence(seq);
  KomoProblem full(scene, skeleton, start, ProblemKind::kFull, wideMargins());
  const Eigen::VectorXd x0 = initialiseFull(full, extractSolution(seq, xs));
  std::mt19937_64 rng(29);
  const Eigen::VectorXd x = perturbed(full, x0, rng, 0.03);
  expectAccurate(
      checkFeatures(full, x, 1e-5),
      {"touch crane", "touch mobile", "pick", "handover", "fitPose", "postLift",
       "preHandover height", "retreat mobile start", "acceleration crane", "acceleration mobile",
       "zero velocity crane pick", "zero velocity mobile handover", "velocity limit crane",
       "collision crane", "collision mobile", "collision held", "collision cross"},
      "P_full");
}

}  // namespace
}  // namespace baustelle::komo
