// NLP solver benchmarks: the banded path problem at about 1000 variables (330 slices x 3 dof
// plus a 3-D shared "grasp" offset: 993 variables, 2964 residuals, 6 equalities, 220 sphere
// inequalities), solved by the augmented Lagrangian and by Ipopt (Gauss-Newton Hessian), cold
// and warm; and the factorisation of its normal equations by our LDL^T, Eigen's
// SimplicialLDLT and (when linked) CHOLMOD.
//
// The PFull* benchmarks use a synthetic Jacobian shaped like KOMO's P_full trajectory NLP (81
// slices x 12 joints, banded; grasps:1 adds the 2 x 6 grasp variables last, coupled to the joints
// of slices 20..60 and 60..80: a band with a dense border): the per-structure pattern work of the
// solver's Workspace (Gram pattern, fill-reducing ordering, analysis: 5.5 ms, against 44 ms for
// the sort-every-pair construction it replaced) and the numeric factorisation of its normal
// matrix.
//
// Run: bin/optim_bench   (PathSpeedup reports ipopt_s / ours_s as "ratio")
//      bin/optim_bench --benchmark_filter=PFull
//      (kernel: 1 sparse, 2 banded (bordered when that stores less), 0 automatic)
#include <benchmark/benchmark.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <numeric>
#include <random>

#include "optim/augmented_lagrangian.hpp"
#include "optim/ipopt_solver.hpp"
#include "optim/sparse_linear_algebra.hpp"
#include "optim/test/path_problem.hpp"

#if defined(BAUSTELLE_HAVE_CHOLMOD)
#include <Eigen/CholmodSupport>
#endif

namespace baustelle {
namespace {

test::PathProblemOptions benchPath() {
  test::PathProblemOptions o;
  o.numPoints = 330;
  o.numObstacles = 2;
  o.constraintStride = 3;
  o.withGrasp = true;
  return o;
}

NlpStart coldStart(const test::PathProblem& p) {
  NlpStart s;
  s.x = p.initialGuess();
  return s;
}

IpoptOptions ipoptOptions() {
  IpoptOptions o;
  o.hessian = IpoptHessian::kGaussNewton;  // L-BFGS needs thousands of iterations here
  o.tolerance = 1e-6;
  o.constraintTolerance = 1e-6;
  return o;
}

void report(benchmark::State& state, const NlpResult& r) {
  state.counters["cost"] = r.cost;
  state.counters["violation"] = r.maxViolation;
  state.counters["feasible"] = r.feasible;
  state.counters["outer"] = r.outerIterations;
  state.counters["inner"] = r.innerIterations;
  state.counters["evals"] = r.evaluations;
}

void BM_PathAugmentedLagrangian(benchmark::State& state) {
  test::PathProblem p(benchPath());
  const NlpStart start = coldStart(p);
  AugmentedLagrangianSolver solver;
  NlpResult r = solver.solve(p, start);  // analyse the pattern outside the timing
  for (auto _ : state) {
    r = solver.solve(p, start);
  }
  report(state, r);
  state.counters["fill"] = solver.factorNonZeros();
}
BENCHMARK(BM_PathAugmentedLagrangian)->Unit(benchmark::kMillisecond);

void BM_PathIpopt(benchmark::State& state) {
  test::PathProblem p(benchPath());
  const NlpStart start = coldStart(p);
  IpoptSolver solver(ipoptOptions());
  NlpResult r;
  for (auto _ : state) {
    r = solver.solve(p, start);
  }
  report(state, r);
}
BENCHMARK(BM_PathIpopt)->Unit(benchmark::kMillisecond);

// KOMO re-solves nearby problems: start from the solution with its multipliers, the path bent
// sideways by up to 5 cm (smoothly, endpoints fixed).
NlpStart perturbedWarmStart(const NlpResult& solution, int numPoints) {
  NlpStart s = warmStartFrom(solution);
  for (int i = 0; i < numPoints; ++i) s.x[3 * i + 1] += 0.05 * std::sin(M_PI * i / (numPoints - 1));
  return s;
}

void BM_PathAugmentedLagrangianWarm(benchmark::State& state) {
  test::PathProblem p(benchPath());
  AugmentedLagrangianSolver solver;
  const NlpStart start = perturbedWarmStart(solver.solve(p, coldStart(p)), benchPath().numPoints);
  NlpResult r;
  for (auto _ : state) {
    r = solver.solve(p, start);
  }
  report(state, r);
}
BENCHMARK(BM_PathAugmentedLagrangianWarm)->Unit(benchmark::kMillisecond);

void BM_PathIpoptWarm(benchmark::State& state) {
  test::PathProblem p(benchPath());
  IpoptSolver solver(ipoptOptions());
  const NlpStart start = perturbedWarmStart(solver.solve(p, coldStart(p)), benchPath().numPoints);
  NlpResult r;
  for (auto _ : state) {
    r = solver.solve(p, start);
  }
  report(state, r);
}
BENCHMARK(BM_PathIpoptWarm)->Unit(benchmark::kMillisecond);

// Both solvers per iteration; "ratio" = Ipopt time / our time, "cost_gap" relative.
void BM_PathSpeedup(benchmark::State& state) {
  test::PathProblem p(benchPath());
  const NlpStart start = coldStart(p);
  AugmentedLagrangianSolver ours;
  IpoptSolver ipopt(ipoptOptions());
  double oursTime = 0.0, ipoptTime = 0.0, gap = 0.0;
  for (auto _ : state) {
    const NlpResult a = ours.solve(p, start);
    const NlpResult b = ipopt.solve(p, start);
    oursTime += a.wallTime;
    ipoptTime += b.wallTime;
    gap = std::abs(a.cost - b.cost) / b.cost;
  }
  state.counters["ours_s"] = oursTime / state.iterations();
  state.counters["ipopt_s"] = ipoptTime / state.iterations();
  state.counters["ratio"] = ipoptTime / oursTime;
  state.counters["cost_gap"] = gap;
}
BENCHMARK(BM_PathSpeedup)->Unit(benchmark::kMillisecond)->Iterations(3);

/// H = J^T J + I of the bench problem at its initial point (all inequality rows active), in the
/// fill-reducing order the solver uses.
struct NormalMatrix {
  SparseGram gram;
  std::vector<double> values;
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> upper;
};
NormalMatrix benchNormalMatrix() {
  test::PathProblem p(benchPath());
  const NlpStructure& s = p.structure();
  NlpEvaluation e;
  e.resize(s);
  p.evaluate(p.initialGuess(), e);
  const std::array<StackedJacobian::Block, 3> blocks = {
      StackedJacobian::Block{&s.residualJacobian, s.numResiduals},
      StackedJacobian::Block{&s.equalityJacobian, s.numEqualities},
      StackedJacobian::Block{&s.inequalityJacobian, s.numInequalities}};
  StackedJacobian J(blocks, s.numVariables);
  const std::array<const Eigen::VectorXd*, 3> values = {&e.residualJacobian, &e.equalityJacobian,
                                                        &e.inequalityJacobian};
  J.load(values);
  NormalMatrix h{SparseGram(J, fillReducingOrdering(J)), {}, {}};
  h.values.resize(h.gram.nonZeros());
  h.gram.assemble(J, Eigen::VectorXd::Ones(J.rows()), h.values);
  for (int i = 0; i < h.gram.size(); ++i) h.values[h.gram.diagonalIndex(i)] += 1.0;
  h.upper = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>>(
      h.gram.size(), h.gram.size(), h.gram.nonZeros(), h.gram.colStart().data(),
      h.gram.rowIndex().data(), h.values.data());
  return h;
}

void BM_FactorizeOurLdlt(benchmark::State& state) {
  const NormalMatrix h = benchNormalMatrix();
  SparseLdlt ldlt;
  ldlt.analyze(h.gram.size(), h.gram.colStart(), h.gram.rowIndex(),
               static_cast<LdltKernel>(state.range(0)));
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(h.gram.size());
  Eigen::VectorXd x(h.gram.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(ldlt.factorize(h.values));
    x = b;
    ldlt.solveInPlace(x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["fill"] = ldlt.factorNonZeros();
  state.counters["banded"] = ldlt.isBanded();
  state.counters["border"] = ldlt.borderSize();
}
/// kernel: 1 sparse, 0 automatic (an LdltKernel).
BENCHMARK(BM_FactorizeOurLdlt)
    ->ArgNames({"kernel"})
    ->Arg(static_cast<int>(LdltKernel::kSparse))
    ->Arg(static_cast<int>(LdltKernel::kAutomatic))
    ->Unit(benchmark::kMicrosecond);

void BM_FactorizeEigenSimplicialLdlt(benchmark::State& state) {
  const NormalMatrix h = benchNormalMatrix();
  // Already in fill-reducing order, as the solver would hand it over.
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>
      ldlt;
  ldlt.analyzePattern(h.upper);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(h.gram.size()), x(h.gram.size());
  for (auto _ : state) {
    ldlt.factorize(h.upper);
    x = ldlt.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_FactorizeEigenSimplicialLdlt)->Unit(benchmark::kMicrosecond);

#if defined(BAUSTELLE_HAVE_CHOLMOD)
void BM_FactorizeCholmodSupernodal(benchmark::State& state) {
  const NormalMatrix h = benchNormalMatrix();
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Upper> llt;
  llt.analyzePattern(h.upper);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(h.gram.size()), x(h.gram.size());
  for (auto _ : state) {
    llt.factorize(h.upper);
    x = llt.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_FactorizeCholmodSupernodal)->Unit(benchmark::kMicrosecond);

void BM_FactorizeCholmodSimplicial(benchmark::State& state) {
  const NormalMatrix h = benchNormalMatrix();
  Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper> ldlt;
  ldlt.analyzePattern(h.upper);
  Eigen::VectorXd b = Eigen::VectorXd::Ones(h.gram.size()), x(h.gram.size());
  for (auto _ : state) {
    ldlt.factorize(h.upper);
    x = ldlt.solve(b);
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_FactorizeCholmodSimplicial)->Unit(benchmark::kMicrosecond);
#endif

/// A synthetic P_full structure: 81 slices x 12 joints (4 crane joints then 8 mobile joints per
/// slice, slice-major), acceleration residuals over slices t-2, t-1, t per joint; equalities for
/// the crane's pose (its 4 joints) and the handover (all 12 joints) at four slices; per slice
/// collision inequalities over each robot and over both (the crane's joints declared twice, as
/// two bodies' Jacobians would); substep collision rows interpolating slices t and t+1 (24
/// joints). Half-bandwidth of J^T J in natural order: 24. With grasps, 2 grasps x 6 variables
/// after the joints, held over slices 20..60 and 60..80: 6 pose-equality rows at the first and
/// last held slice and 3 collision inequality rows at every held slice, each over the slice's 12
/// joints and the grasp's 6 variables (J^T J: the band plus a 12-row border dense against the
/// joints of slices 20..80). Random values, fixed seed.
struct PFullProblem {
  NlpStructure s;
  Eigen::VectorXd residualValues, equalityValues, inequalityValues;
};
PFullProblem pFullProblem(bool withGrasps) {
  constexpr int kSlices = 81, kCrane = 4, kJoints = 12, kGraspDof = 6;
  const auto var = [](int t, int j) { return kJoints * t + j; };
  constexpr std::array<std::array<int, 2>, 2> kHeld = {{{20, 60}, {60, 80}}};
  PFullProblem p;
  NlpStructure& s = p.s;
  s.numVariables = kSlices * kJoints + (withGrasps ? 2 * kGraspDof : 0);
  int row = 0;
  for (int t = 2; t < kSlices; ++t)
    for (int j = 0; j < kJoints; ++j, ++row)
      for (int dt = 2; dt >= 0; --dt) s.residualJacobian.add(row, var(t - dt, j));
  s.numResiduals = row;
  row = 0;
  for (int t = 20; t < kSlices; t += 20) {
    for (int k = 0; k < 6; ++k, ++row) s.equalityJacobian.addBlock(row, 1, var(t, 0), kCrane);
    for (int k = 0; k < 6; ++k, ++row) s.equalityJacobian.addBlock(row, 1, var(t, 0), kJoints);
  }
  for (int g = 0; withGrasps && g < 2; ++g)
    for (const int t : kHeld[g])
      for (int k = 0; k < 6; ++k, ++row) {
        s.equalityJacobian.addBlock(row, 1, var(t, 0), kJoints);
        s.equalityJacobian.addBlock(row, 1, kSlices * kJoints + g * kGraspDof, kGraspDof);
      }
  s.numEqualities = row;
  row = 0;
  for (int t = 0; t < kSlices; ++t) {
    for (int k = 0; k < 3; ++k, ++row) s.inequalityJacobian.addBlock(row, 1, var(t, 0), kCrane);
    for (int k = 0; k < 3; ++k, ++row)
      s.inequalityJacobian.addBlock(row, 1, var(t, kCrane), kJoints - kCrane);
    for (int k = 0; k < 4; ++k, ++row) {
      s.inequalityJacobian.addBlock(row, 1, var(t, 0), kJoints);
      s.inequalityJacobian.addBlock(row, 1, var(t, 0), kCrane);
    }
    if (t + 1 < kSlices)
      for (int k = 0; k < 4; ++k, ++row) s.inequalityJacobian.addBlock(row, 1, var(t, 0), 24);
  }
  for (int g = 0; withGrasps && g < 2; ++g)
    for (int t = kHeld[g][0]; t <= kHeld[g][1]; ++t)
      for (int k = 0; k < 3; ++k, ++row) {
        s.inequalityJacobian.addBlock(row, 1, var(t, 0), kJoints);
        s.inequalityJacobian.addBlock(row, 1, kSlices * kJoints + g * kGraspDof, kGraspDof);
      }
  s.numInequalities = row;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  const auto random = [&](const JacobianPattern& pattern) {
    return Eigen::VectorXd(
        Eigen::VectorXd::NullaryExpr(pattern.size(), [&] { return normal(rng); }));
  };
  p.residualValues = random(s.residualJacobian);
  p.equalityValues = random(s.equalityJacobian);
  p.inequalityValues = random(s.inequalityJacobian);
  return p;
}

StackedJacobian stackedJacobianOf(const NlpStructure& s) {
  const std::array<StackedJacobian::Block, 3> blocks = {
      StackedJacobian::Block{&s.residualJacobian, s.numResiduals},
      StackedJacobian::Block{&s.equalityJacobian, s.numEqualities},
      StackedJacobian::Block{&s.inequalityJacobian, s.numInequalities}};
  return StackedJacobian(blocks, s.numVariables);
}

bool isIdentity(const std::vector<int>& newIndex) {
  for (std::size_t i = 0; i < newIndex.size(); ++i)
    if (newIndex[i] != static_cast<int>(i)) return false;
  return true;
}

/// What the solver's Workspace does once per structure: ordering, Gram, symbolic analysis.
void BM_PFullWorkspacePattern(benchmark::State& state) {
  const PFullProblem p = pFullProblem(state.range(0) == 1);
  const StackedJacobian J = stackedJacobianOf(p.s);
  std::vector<int> newIndex;
  SparseGram gram;
  SparseLdlt ldlt;
  for (auto _ : state) {
    newIndex = fillReducingOrdering(J);
    gram = SparseGram(J, newIndex);
    ldlt.analyze(gram.size(), gram.colStart(), gram.rowIndex());
    benchmark::DoNotOptimize(ldlt.factorNonZeros());
  }
  state.counters["rows"] = J.rows();
  state.counters["gram_nnz"] = gram.nonZeros();
  state.counters["fill"] = ldlt.factorNonZeros();
  state.counters["natural_order"] = isIdentity(newIndex);
  state.counters["banded"] = ldlt.isBanded();
  state.counters["border"] = ldlt.borderSize();
}
BENCHMARK(BM_PFullWorkspacePattern)
    ->ArgNames({"grasps"})
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

/// H = J^T J + 1e-3 I of the P_full-like structure in the order the solver chooses.
struct PFullNormalMatrix {
  SparseGram gram;
  std::vector<double> values;
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> upper;
  bool naturalOrder = false;
};
PFullNormalMatrix pFullNormalMatrix(bool withGrasps) {
  const PFullProblem p = pFullProblem(withGrasps);
  StackedJacobian J = stackedJacobianOf(p.s);
  const std::array<const Eigen::VectorXd*, 3> values = {&p.residualValues, &p.equalityValues,
                                                        &p.inequalityValues};
  J.load(values);
  const std::vector<int> newIndex = fillReducingOrdering(J);
  PFullNormalMatrix h{SparseGram(J, newIndex), {}, {}, isIdentity(newIndex)};
  h.values.resize(h.gram.nonZeros());
  h.gram.assemble(J, Eigen::VectorXd::Ones(J.rows()), h.values);
  for (int i = 0; i < h.gram.size(); ++i) h.values[h.gram.diagonalIndex(i)] += 1e-3;
  h.upper = Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>>(
      h.gram.size(), h.gram.size(), h.gram.nonZeros(), h.gram.colStart().data(),
      h.gram.rowIndex().data(), h.values.data());
  return h;
}

/// Our LDL^T with the kernel given by state.range(0) (an LdltKernel); range(1) = 1 adds a solve;
/// range(2) = 1 adds the grasp variables.
void BM_PFullFactorizeOurLdlt(benchmark::State& state) {
  const PFullNormalMatrix h = pFullNormalMatrix(state.range(2) == 1);
  SparseLdlt ldlt;
  ldlt.analyze(h.gram.size(), h.gram.colStart(), h.gram.rowIndex(),
               static_cast<LdltKernel>(state.range(0)));
  const bool withSolve = state.range(1) == 1;
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(h.gram.size());
  Eigen::VectorXd x(h.gram.size());
  for (auto _ : state) {
    benchmark::DoNotOptimize(ldlt.factorize(h.values));
    if (withSolve) {
      x = b;
      ldlt.solveInPlace(x);
      benchmark::DoNotOptimize(x.data());
    }
  }
  state.counters["fill"] = ldlt.factorNonZeros();
  state.counters["bandwidth"] = ldlt.bandwidth();
  state.counters["banded"] = ldlt.isBanded();
  state.counters["border"] = ldlt.borderSize();
  state.counters["inner_bandwidth"] = ldlt.innerBandwidth();
  state.counters["natural_order"] = h.naturalOrder;
}
BENCHMARK(BM_PFullFactorizeOurLdlt)
    ->ArgNames({"kernel", "solve", "grasps"})
    ->ArgsProduct({{static_cast<int>(LdltKernel::kSparse), static_cast<int>(LdltKernel::kBanded),
                    static_cast<int>(LdltKernel::kAutomatic)},
                   {0, 1},
                   {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_PFullFactorizeEigenSimplicialLdlt(benchmark::State& state) {
  const PFullNormalMatrix h = pFullNormalMatrix(state.range(0) == 1);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper, Eigen::NaturalOrdering<int>>
      ldlt;
  ldlt.analyzePattern(h.upper);
  for (auto _ : state) {
    ldlt.factorize(h.upper);
    benchmark::DoNotOptimize(ldlt.info());
  }
}
BENCHMARK(BM_PFullFactorizeEigenSimplicialLdlt)
    ->ArgNames({"grasps"})
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace baustelle
