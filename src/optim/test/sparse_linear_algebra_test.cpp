// The fixed-pattern sparse kernels against dense Eigen references.
#include "optim/sparse_linear_algebra.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <random>
#include <string>

namespace baustelle {
namespace {

Eigen::MatrixXd denseOf(const StackedJacobian& J) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(J.rows(), J.cols());
  for (int r = 0; r < J.rows(); ++r)
    for (int p = J.rowStart()[r]; p < J.rowStart()[r + 1]; ++p)
      D(r, J.colIndex()[p]) += J.values()[p];
  return D;
}

Eigen::MatrixXd denseOf(const SparseGram& G, const std::vector<double>& values) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(G.size(), G.size());
  for (int k = 0; k < G.nonZeros(); ++k) {
    const int a = G.entryVariableA(k), b = G.entryVariableB(k);
    D(a, b) += values[k];
    if (a != b) D(b, a) += values[k];
  }
  return D;
}

/// A random sparse pattern (about `perRow` entries a row, some duplicated) with random values.
struct RandomBlocks {
  JacobianPattern p1, p2;
  Eigen::VectorXd v1, v2;
};
RandomBlocks randomBlocks(int rows1, int rows2, int n, int perRow, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> col(0, n - 1);
  std::normal_distribution<double> normal;
  RandomBlocks b;
  for (int r = 0; r < rows1; ++r)
    for (int k = 0; k < perRow; ++k) b.p1.add(r, col(rng));
  for (int r = 0; r < rows2; ++r)
    for (int k = 0; k < perRow; ++k) b.p2.add(r, col(rng));
  if (rows2 > 0) b.p2.add(0, b.p2.cols[0]);  // an explicit duplicate: values are summed
  b.v1 = Eigen::VectorXd::NullaryExpr(b.p1.size(), [&] { return normal(rng); });
  b.v2 = Eigen::VectorXd::NullaryExpr(b.p2.size(), [&] { return normal(rng); });
  return b;
}

TEST(StackedJacobian, MatchesDenseStackWithDuplicatesSummed) {
  const int n = 12;
  RandomBlocks b = randomBlocks(7, 5, n, 3, 1);
  const std::array<StackedJacobian::Block, 2> blocks = {StackedJacobian::Block{&b.p1, 7},
                                                        StackedJacobian::Block{&b.p2, 5}};
  StackedJacobian J(blocks, n);
  const std::array<const Eigen::VectorXd*, 2> values = {&b.v1, &b.v2};
  J.load(values);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(12, n);
  for (int k = 0; k < b.p1.size(); ++k) expected(b.p1.rows[k], b.p1.cols[k]) += b.v1[k];
  for (int k = 0; k < b.p2.size(); ++k) expected(7 + b.p2.rows[k], b.p2.cols[k]) += b.v2[k];
  EXPECT_LT((denseOf(J) - expected).cwiseAbs().maxCoeff(), 1e-15);

  const Eigen::VectorXd v = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(12, 0.5, -3.0);
  Eigen::VectorXd Jv(12), Jtu(n);
  J.multiply(v, Jv);
  J.multiplyTransposed(u, Jtu);
  EXPECT_LT((Jv - expected * v).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((Jtu - expected.transpose() * u).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(SparseGram, AssemblesJtWJInNaturalAndFillReducingOrder) {
  const int n = 30;
  RandomBlocks b = randomBlocks(40, 10, n, 4, 2);
  const std::array<StackedJacobian::Block, 2> blocks = {StackedJacobian::Block{&b.p1, 40},
                                                        StackedJacobian::Block{&b.p2, 10}};
  StackedJacobian J(blocks, n);
  const std::array<const Eigen::VectorXd*, 2> values = {&b.v1, &b.v2};
  J.load(values);
  Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(50, 0.5, 3.0);
  w.segment(40, 4).setZero();  // inactive inequality rows
  const Eigen::MatrixXd Jd = denseOf(J);
  const Eigen::MatrixXd expected = Jd.transpose() * w.asDiagonal() * Jd;
  for (const bool permuted : {false, true}) {
    const std::vector<int> order = permuted ? fillReducingOrdering(J) : std::vector<int>{};
    const SparseGram G(J, order);
    std::vector<double> g(G.nonZeros());
    G.assemble(J, w, g);
    EXPECT_LT((denseOf(G, g) - expected).cwiseAbs().maxCoeff(), 1e-12) << permuted;
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(G.entryVariableA(G.diagonalIndex(i)), i);
      EXPECT_EQ(G.entryVariableB(G.diagonalIndex(i)), i);
    }
  }
}

TEST(SparseLdlt, SolvesSpdSystemsAndRejectsIndefiniteOnes) {
  const int n = 40;
  RandomBlocks b = randomBlocks(60, 0, n, 3, 3);
  const std::array<StackedJacobian::Block, 1> blocks = {StackedJacobian::Block{&b.p1, 60}};
  StackedJacobian J(blocks, n);
  const std::array<const Eigen::VectorXd*, 1> values = {&b.v1};
  J.load(values);
  const std::vector<int> order = fillReducingOrdering(J);
  const SparseGram G(J, order);
  std::vector<double> g(G.nonZeros());
  G.assemble(J, Eigen::VectorXd::Ones(60), g);
  for (int i = 0; i < n; ++i) g[G.diagonalIndex(i)] += 0.1;
  SparseLdlt ldlt;
  ldlt.analyze(n, G.colStart(), G.rowIndex());
  ASSERT_TRUE(ldlt.factorize(g));
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(n, -2.0, 5.0);
  Eigen::VectorXd y(n);  // rhs in permuted order
  for (int i = 0; i < n; ++i) y[order[i]] = rhs[i];
  ldlt.solveInPlace(y);
  Eigen::VectorXd x(n);
  for (int i = 0; i < n; ++i) x[i] = y[order[i]];
  const Eigen::MatrixXd H = denseOf(G, g);
  EXPECT_LT((H * x - rhs).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LT((x - H.ldlt().solve(rhs)).cwiseAbs().maxCoeff(), 1e-10);

  for (int i = 0; i < n; ++i) g[G.diagonalIndex(i)] -= 0.1;
  g[G.diagonalIndex(0)] = -1.0;  // indefinite
  EXPECT_FALSE(ldlt.factorize(g));
}

// Rows i - 1 = 0 .. n - 2 couple variable i with the shared variable 0 (an arrow).
JacobianPattern arrowPattern(int n) {
  JacobianPattern p;
  for (int i = 1; i < n; ++i) {
    p.add(i - 1, 0);
    p.add(i - 1, i);
  }
  return p;
}

// Arrow structure (KOMO's grasp variables): every row couples one slice variable with the
// shared variable 0. In natural order eliminating variable 0 first fills L completely.
TEST(FillReducingOrdering, KeepsArrowStructureSparse) {
  const int n = 200;
  const JacobianPattern p = arrowPattern(n);
  const std::array<StackedJacobian::Block, 1> blocks = {StackedJacobian::Block{&p, n - 1}};
  const StackedJacobian J(blocks, n);
  SparseLdlt natural, ordered;
  const SparseGram G0(J, {});
  natural.analyze(n, G0.colStart(), G0.rowIndex());
  const SparseGram G1(J, fillReducingOrdering(J));
  ordered.analyze(n, G1.colStart(), G1.rowIndex());
  EXPECT_EQ(natural.factorNonZeros(), n * (n - 1) / 2);
  EXPECT_LE(ordered.factorNonZeros(), n);
}

/// The Gram pattern by brute force: a dense boolean J^T J + I in the permuted order, its upper
/// triangle read column by column.
struct ReferencePattern {
  std::vector<int> colStart, rowIndex;
};
ReferencePattern referencePattern(const StackedJacobian& J, const std::vector<int>& newIndex) {
  const int n = J.cols();
  const auto position = [&](int i) { return newIndex.empty() ? i : newIndex[i]; };
  std::vector<std::vector<bool>> coupled(n, std::vector<bool>(n, false));
  for (int i = 0; i < n; ++i) coupled[i][i] = true;
  for (int r = 0; r < J.rows(); ++r)
    for (int a = J.rowStart()[r]; a < J.rowStart()[r + 1]; ++a)
      for (int b = J.rowStart()[r]; b < J.rowStart()[r + 1]; ++b)
        coupled[position(J.colIndex()[a])][position(J.colIndex()[b])] = true;
  ReferencePattern p;
  p.colStart.push_back(0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i <= j; ++i)
      if (coupled[i][j]) p.rowIndex.push_back(i);
    p.colStart.push_back(static_cast<int>(p.rowIndex.size()));
  }
  return p;
}

/// J^T diag(w) J accumulated densely in assemble()'s order (rows ascending, pairs a <= b of a
/// row's entries in order), so every entry sees the same floating-point sums as the scatter map.
Eigen::MatrixXd referenceGramInAssemblyOrder(const StackedJacobian& J, const Eigen::VectorXd& w) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(J.cols(), J.cols());
  const auto& rs = J.rowStart();
  const auto& ci = J.colIndex();
  const auto& v = J.values();
  for (int r = 0; r < J.rows(); ++r) {
    if (w[r] == 0.0) continue;
    for (int a = rs[r]; a < rs[r + 1]; ++a) {
      const double wa = w[r] * v[a];
      for (int b = a; b < rs[r + 1]; ++b) {
        const int i = std::min(ci[a], ci[b]), j = std::max(ci[a], ci[b]);
        G(i, j) += wa * v[b];
      }
    }
  }
  return G;
}

/// fillReducingOrdering's rule on the brute-force pattern: Eigen's AMD on its full symmetric
/// matrix; the natural order when the banded kernel takes it with band storage at most twice
/// AMD's factor, else natural unless AMD's factor is strictly smaller.
std::vector<int> referenceOrdering(const StackedJacobian& J) {
  const int n = J.cols();
  const ReferencePattern natural = referencePattern(J, {});
  SparseLdlt ldlt;
  ldlt.analyze(n, natural.colStart, natural.rowIndex);
  const int naturalFill = ldlt.factorNonZeros();
  const long band = ldlt.isBanded()
                        ? static_cast<long>(n - ldlt.borderSize()) * (ldlt.innerBandwidth() + 1) +
                              static_cast<long>(ldlt.borderSize()) * n
                        : 0;
  using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  const int nnz = static_cast<int>(natural.rowIndex.size());
  std::vector<double> ones(nnz, 1.0);
  const Eigen::Map<const SpMat> upper(n, n, nnz, natural.colStart.data(), natural.rowIndex.data(),
                                      ones.data());
  const SpMat full = SpMat(upper.selfadjointView<Eigen::Upper>());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> pinv;
  Eigen::AMDOrdering<int> amd;
  amd(full, pinv);
  std::vector<int> newIndex(n);
  for (int k = 0; k < n; ++k) newIndex[pinv.indices()[k]] = k;
  const ReferencePattern permuted = referencePattern(J, newIndex);
  ldlt.analyze(n, permuted.colStart, permuted.rowIndex, LdltKernel::kSparse);
  if (band > 0 && band <= 2 * (static_cast<long>(ldlt.factorNonZeros()) + n)) {
    std::iota(newIndex.begin(), newIndex.end(), 0);
    return newIndex;
  }
  if (ldlt.factorNonZeros() < naturalFill) return newIndex;
  std::iota(newIndex.begin(), newIndex.end(), 0);
  return newIndex;
}

TEST(SparseGram, PatternAndValuesEqualBruteForceOnRandomPatterns) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  int permutedTrials = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 5 + trial * 3;
    const int perRow = 1 + trial % 9;
    // Trial parity alternates a random pattern with a banded one (rows inside a window).
    const bool banded = trial % 2 == 1;
    JacobianPattern p1, p2;
    const int rows1 = 2 * n, rows2 = n / 2 + 1;
    for (JacobianPattern* p : {&p1, &p2})
      for (int r = 0; r < (p == &p1 ? rows1 : rows2); ++r) {
        if (r % 7 == 3) continue;  // empty rows
        const int first = std::uniform_int_distribution<int>(0, n - 1)(rng);
        for (int k = 0; k < perRow; ++k) {
          const int col = banded ? std::min(n - 1, first + k % 4)
                                 : std::uniform_int_distribution<int>(0, n - 1)(rng);
          p->add(r, col);  // repeats within a row are duplicates, summed
        }
      }
    const Eigen::VectorXd v1 = Eigen::VectorXd::NullaryExpr(p1.size(), [&] { return normal(rng); });
    const Eigen::VectorXd v2 = Eigen::VectorXd::NullaryExpr(p2.size(), [&] { return normal(rng); });
    const std::array<StackedJacobian::Block, 2> blocks = {StackedJacobian::Block{&p1, rows1},
                                                          StackedJacobian::Block{&p2, rows2}};
    StackedJacobian J(blocks, n);
    const std::array<const Eigen::VectorXd*, 2> values = {&v1, &v2};
    J.load(values);
    Eigen::VectorXd w = Eigen::VectorXd::NullaryExpr(J.rows(), [&] { return 0.5 + normal(rng); });
    w.tail(rows2 / 2).setZero();

    const std::vector<int> order = fillReducingOrdering(J);
    EXPECT_EQ(order, referenceOrdering(J)) << "trial " << trial;
    permutedTrials += !std::is_sorted(order.begin(), order.end());
    std::vector<int> shuffled = order;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    const Eigen::MatrixXd expected = referenceGramInAssemblyOrder(J, w);
    for (const std::vector<int>& newIndex : {std::vector<int>{}, order, shuffled}) {
      const SparseGram G(J, newIndex);
      const ReferencePattern reference = referencePattern(J, newIndex);
      ASSERT_EQ(G.colStart(), reference.colStart) << "trial " << trial;
      ASSERT_EQ(G.rowIndex(), reference.rowIndex) << "trial " << trial;
      std::vector<double> g(G.nonZeros());
      G.assemble(J, w, g);
      for (int k = 0; k < G.nonZeros(); ++k) {
        const int a = G.entryVariableA(k), b = G.entryVariableB(k);
        EXPECT_EQ(g[k], expected(std::min(a, b), std::max(a, b))) << "trial " << trial;
      }
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(G.entryVariableA(G.diagonalIndex(i)), i);
        EXPECT_EQ(G.entryVariableB(G.diagonalIndex(i)), i);
      }
    }
  }
  // Both outcomes of the ordering's choice occur.
  EXPECT_GT(permutedTrials, 0);
  EXPECT_LT(permutedTrials, 40);
}

/// H = J^T J + delta I for a random banded J (rows couple `width` consecutive variables), in
/// natural order.
struct BandedSystem {
  SparseGram gram;
  std::vector<double> values;
};
/// J of pattern p (rows x n) with standard normal values.
StackedJacobian randomJacobian(const JacobianPattern& p, int rows, int n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const Eigen::VectorXd v = Eigen::VectorXd::NullaryExpr(p.size(), [&] { return normal(rng); });
  const std::array<StackedJacobian::Block, 1> blocks = {StackedJacobian::Block{&p, rows}};
  StackedJacobian J(blocks, n);
  const std::array<const Eigen::VectorXd*, 1> values = {&v};
  J.load(values);
  return J;
}

/// H = J^T J + delta I for pattern p (rows x n) with standard normal values, natural order.
BandedSystem systemOf(const JacobianPattern& p, int rows, int n, double delta,
                      std::mt19937_64& rng) {
  const StackedJacobian J = randomJacobian(p, rows, n, rng);
  BandedSystem s{SparseGram(J, {}), {}};
  s.values.resize(s.gram.nonZeros());
  s.gram.assemble(J, Eigen::VectorXd::Ones(rows), s.values);
  for (int i = 0; i < n; ++i) s.values[s.gram.diagonalIndex(i)] += delta;
  return s;
}

BandedSystem randomBandedSystem(int n, int width, double delta, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  JacobianPattern p;
  const int rows = 2 * n;
  for (int r = 0; r < rows; ++r) {
    const int first = std::uniform_int_distribution<int>(0, std::max(0, n - width))(rng);
    for (int k = 0; k < width && first + k < n; ++k)
      if (k == 0 || rng() % 3 != 0) p.add(r, first + k);
  }
  return systemOf(p, rows, n, delta, rng);
}

Eigen::VectorXd solveWith(const BandedSystem& s, LdltKernel kernel, const Eigen::VectorXd& rhs) {
  SparseLdlt ldlt;
  ldlt.analyze(s.gram.size(), s.gram.colStart(), s.gram.rowIndex(), kernel);
  EXPECT_EQ(ldlt.isBanded(), kernel == LdltKernel::kBanded);
  EXPECT_TRUE(ldlt.factorize(s.values));
  Eigen::VectorXd x = rhs;
  ldlt.solveInPlace(x);
  return x;
}

TEST(SparseLdlt, BandedKernelMatchesSparseKernelAndDenseLdlt) {
  for (const auto& [n, width] : {std::pair{1, 1}, {2, 2}, {17, 1}, {60, 5}, {200, 9}, {300, 30}}) {
    const BandedSystem s = randomBandedSystem(n, width, 1e-3, 100 + n);
    const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(n, -2.0, 5.0);
    const Eigen::VectorXd sparse = solveWith(s, LdltKernel::kSparse, rhs);
    const Eigen::VectorXd banded = solveWith(s, LdltKernel::kBanded, rhs);
    const Eigen::VectorXd dense = denseOf(s.gram, s.values).ldlt().solve(rhs);
    EXPECT_LE((banded - sparse).norm(), 1e-10 * sparse.norm()) << n << " " << width;
    EXPECT_LE((banded - dense).norm(), 1e-10 * dense.norm()) << n << " " << width;
    EXPECT_LE((sparse - dense).norm(), 1e-10 * dense.norm()) << n << " " << width;

    SparseLdlt automatic;
    automatic.analyze(n, s.gram.colStart(), s.gram.rowIndex());
    EXPECT_LE(automatic.bandwidth(), width - 1);
    EXPECT_TRUE(automatic.isBanded()) << "a banded pattern fills its band: " << n << " " << width;
  }
}

TEST(SparseLdlt, BandedKernelRejectsIndefiniteAndNonFiniteMatrices) {
  const int n = 80;
  const BandedSystem s = randomBandedSystem(n, 6, 1e-3, 5);
  for (const LdltKernel kernel : {LdltKernel::kSparse, LdltKernel::kBanded}) {
    SparseLdlt ldlt;
    ldlt.analyze(n, s.gram.colStart(), s.gram.rowIndex(), kernel);
    std::vector<double> g = s.values;
    ASSERT_TRUE(ldlt.factorize(g));
    g[s.gram.diagonalIndex(40)] = -1.0;
    EXPECT_FALSE(ldlt.factorize(g));
    g = s.values;
    // Subtracting its exact pivot (the Schur complement of the leading block) from H(40, 40)
    // makes the leading 41 x 41 block singular: the pivot cancels to rounding level, far below
    // 1e-13 of the diagonal.
    const Eigen::MatrixXd H = denseOf(s.gram, s.values);
    const Eigen::VectorXd h = H.col(40).head(40);
    g[s.gram.diagonalIndex(40)] -= H(40, 40) - h.dot(H.topLeftCorner(40, 40).ldlt().solve(h));
    EXPECT_FALSE(ldlt.factorize(g));
    g = s.values;
    g[s.gram.diagonalIndex(7)] = std::nan("");
    EXPECT_FALSE(ldlt.factorize(g));
    g = s.values;
    ASSERT_TRUE(ldlt.factorize(g));  // recovers after a failure
  }
}

// The arrow structure in AMD order (the grasp variables last) has a small fill but a large band:
// the automatic choice stays sparse.
TEST(SparseLdlt, ArrowPatternKeepsSparseKernel) {
  const int n = 200;
  const JacobianPattern p = arrowPattern(n);
  const std::array<StackedJacobian::Block, 1> blocks = {StackedJacobian::Block{&p, n - 1}};
  const StackedJacobian J(blocks, n);
  const SparseGram G(J, fillReducingOrdering(J));
  SparseLdlt ldlt;
  ldlt.analyze(n, G.colStart(), G.rowIndex());
  EXPECT_FALSE(ldlt.isBanded());
  EXPECT_EQ(ldlt.bandwidth(), n - 1);
}

/// H = J^T J + delta I in natural order for a random bordered band: the first m = n - k
/// variables coupled by rows over `width` consecutive ones, the last k (border) variables coupled
/// to each other and, by rows that also take a window of band variables, to band variables
/// anywhere from `coupledFrom` on (every border variable at least once at coupledFrom).
BandedSystem randomBorderedSystem(int m, int width, int k, int coupledFrom, double delta,
                                  std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int n = m + k;
  JacobianPattern p;
  int row = 0;
  for (; row < 2 * m; ++row) {
    const int first = std::uniform_int_distribution<int>(0, std::max(0, m - width))(rng);
    for (int c = 0; c < width && first + c < m; ++c)
      if (c == 0 || rng() % 3 != 0) p.add(row, first + c);
  }
  for (int g = 0; g < k; ++g) {
    for (int c = 0; c < 3; ++c, ++row) {
      const int first = c == 0 ? coupledFrom
                               : std::uniform_int_distribution<int>(
                                     coupledFrom, std::max(coupledFrom, m - 1))(rng);
      for (int q = 0; q < width && first + q < m; ++q) p.add(row, first + q);
      p.add(row, m + g);
      p.add(row, m + static_cast<int>(rng() % k));  // border-border coupling
    }
  }
  for (int g = 0; g < k; ++g, ++row) p.add(row, m + g);
  return systemOf(p, row, n, delta, rng);
}

TEST(SparseLdlt, BorderedBandKernelMatchesSparseKernelAndDenseLdlt) {
  // automatic: the border the automatic choice picks, -1 for the sparse kernel (the border's
  // storage k n exceeds the band's m (b + 1)), -2 not checked.
  struct Case {
    int m, width, k, coupledFrom, automatic;
  };
  for (const Case& c : {Case{60, 5, 0, 0, 0}, Case{60, 5, 1, 0, -2}, Case{60, 5, 3, 10, -2},
                        Case{17, 1, 2, 0, -2}, Case{200, 9, 12, 40, -1}, Case{300, 30, 12, 100, 12},
                        Case{400, 30, 12, 0, 12}, Case{300, 25, 64, 0, -1},
                        Case{600, 80, 64, 0, 64}, Case{0, 1, 5, 0, -2}, Case{3, 2, 4, 0, -2}}) {
    const BandedSystem s = randomBorderedSystem(c.m, c.width, c.k, c.coupledFrom, 1e-3, 7 + c.m);
    const int n = c.m + c.k;
    const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(n, -2.0, 5.0);
    const Eigen::VectorXd sparse = solveWith(s, LdltKernel::kSparse, rhs);
    const Eigen::VectorXd banded = solveWith(s, LdltKernel::kBanded, rhs);
    const Eigen::VectorXd dense = denseOf(s.gram, s.values).ldlt().solve(rhs);
    const std::string label = fmt::format("m {} width {} k {}", c.m, c.width, c.k);
    EXPECT_LE((banded - sparse).norm(), 1e-10 * sparse.norm()) << label;
    EXPECT_LE((banded - dense).norm(), 1e-10 * dense.norm()) << label;
    EXPECT_LE((sparse - dense).norm(), 1e-10 * dense.norm()) << label;

    SparseLdlt forced;
    forced.analyze(n, s.gram.colStart(), s.gram.rowIndex(), LdltKernel::kBanded);
    if (c.m > 2 * c.width) {  // a real band: the border found is the one built
      EXPECT_EQ(forced.borderSize(), c.k) << label;
      EXPECT_LE(forced.innerBandwidth(), c.width - 1) << label;
    }
    if (c.automatic != -2) {
      SparseLdlt automatic;
      automatic.analyze(n, s.gram.colStart(), s.gram.rowIndex());
      EXPECT_EQ(automatic.isBanded(), c.automatic >= 0) << label;
      if (c.automatic >= 0) {
        EXPECT_EQ(automatic.borderSize(), c.automatic) << label;
      }
      EXPECT_EQ(automatic.factorNonZeros(), forced.factorNonZeros()) << label;
    }
  }
}

TEST(SparseLdlt, BorderedBandKernelRejectsIndefiniteAndNonFiniteMatrices) {
  const int m = 80, k = 6, n = m + k;
  const BandedSystem s = randomBorderedSystem(m, 6, k, 10, 1e-3, 9);
  SparseLdlt bordered;
  bordered.analyze(n, s.gram.colStart(), s.gram.rowIndex(), LdltKernel::kBanded);
  ASSERT_TRUE(bordered.isBanded());
  ASSERT_EQ(bordered.borderSize(), k);
  for (const LdltKernel kernel : {LdltKernel::kSparse, LdltKernel::kBanded}) {
    SparseLdlt ldlt;
    ldlt.analyze(n, s.gram.colStart(), s.gram.rowIndex(), kernel);
    const Eigen::MatrixXd H = denseOf(s.gram, s.values);
    for (const int i : {40, m, n - 1}) {  // a band variable, the first and last border ones
      std::vector<double> g = s.values;
      ASSERT_TRUE(ldlt.factorize(g));
      g[s.gram.diagonalIndex(i)] = -1.0;
      EXPECT_FALSE(ldlt.factorize(g)) << i;
      g = s.values;
      // The leading (i + 1) x (i + 1) block made singular: its last pivot cancels.
      const Eigen::VectorXd h = H.col(i).head(i);
      g[s.gram.diagonalIndex(i)] -= H(i, i) - h.dot(H.topLeftCorner(i, i).ldlt().solve(h));
      EXPECT_FALSE(ldlt.factorize(g)) << i;
      g = s.values;
      g[s.gram.diagonalIndex(i)] = std::nan("");
      EXPECT_FALSE(ldlt.factorize(g)) << i;
    }
    ASSERT_TRUE(ldlt.factorize(s.values));  // recovers after a failure
    const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(n, 1.0, -1.0);
    Eigen::VectorXd x = rhs;
    ldlt.solveInPlace(x);
    EXPECT_LE((H * x - rhs).norm(), 1e-8 * rhs.norm());
  }
}

// Arrows whose band is not small stay on the sparse kernel: k shared variables coupled to every
// other variable one at a time (in AMD order, the shared ones last: the leading block is
// diagonal and the border is all the storage), and the same border on a random sparse pattern.
TEST(SparseLdlt, PureArrowsWithABorderKeepSparseKernel) {
  for (const int k : {1, 12}) {
    const int n = 300;
    JacobianPattern p;
    int row = 0;
    for (int i = 0; i < n - k; ++i)
      for (int g = 0; g < k; ++g, ++row) {
        p.add(row, i);
        p.add(row, n - k + g);
      }
    const std::array<StackedJacobian::Block, 1> blocks = {StackedJacobian::Block{&p, row}};
    const StackedJacobian J(blocks, n);
    for (const bool amd : {false, true}) {
      const SparseGram G(J, amd ? fillReducingOrdering(J) : std::vector<int>{});
      SparseLdlt ldlt;
      ldlt.analyze(n, G.colStart(), G.rowIndex());
      EXPECT_FALSE(ldlt.isBanded()) << k << " " << amd;
    }
  }
  RandomBlocks b = randomBlocks(400, 0, 288, 3, 4);
  for (int r = 0; r < 40; ++r) b.p1.add(r, 288 + r % 12);
  const std::array<StackedJacobian::Block, 1> blocks = {StackedJacobian::Block{&b.p1, 400}};
  const StackedJacobian J(blocks, 300);
  for (const bool amd : {false, true}) {
    const SparseGram G(J, amd ? fillReducingOrdering(J) : std::vector<int>{});
    SparseLdlt ldlt;
    ldlt.analyze(300, G.colStart(), G.rowIndex());
    EXPECT_FALSE(ldlt.isBanded()) << amd;
  }
}

// The P_full shape: 80 slices x 12 joints (acceleration rows over three slices, per-slice
// collision rows, substep rows over two slices) and 2 grasps x 6 variables last, coupled to the
// joints of slices 20..60 and 60..79 by pose equalities at both ends and collision rows at every
// held slice. Natural order is kept and the automatic choice is the bordered band, k = 12.
TEST(SparseLdlt, AutomaticChoicePicksBorderedBandForPFullLikePattern) {
  constexpr int kSlices = 80, kJoints = 12, kGrasps = 2, kGraspDof = 6;
  const int m = kSlices * kJoints, n = m + kGrasps * kGraspDof;
  const auto var = [](int t, int j) { return kJoints * t + j; };
  JacobianPattern p;
  int row = 0;
  for (int t = 2; t < kSlices; ++t)
    for (int j = 0; j < kJoints; ++j, ++row)
      for (int dt = 0; dt < 3; ++dt) p.add(row, var(t - dt, j));
  for (int t = 0; t < kSlices; ++t) {
    for (int c = 0; c < 4; ++c, ++row) p.addBlock(row, 1, var(t, 0), kJoints);
    if (t + 1 < kSlices)
      for (int c = 0; c < 2; ++c, ++row) p.addBlock(row, 1, var(t, 0), 2 * kJoints);
  }
  const std::array<std::pair<int, int>, kGrasps> held = {std::pair{20, 60}, std::pair{60, 79}};
  for (int g = 0; g < kGrasps; ++g) {
    const int grasp = m + g * kGraspDof;
    for (int t = held[g].first; t <= held[g].second; ++t) {
      const bool end = t == held[g].first || t == held[g].second;
      for (int c = 0; c < (end ? 6 : 2); ++c, ++row) {
        p.addBlock(row, 1, var(t, 0), kJoints);
        p.addBlock(row, 1, grasp, kGraspDof);
      }
    }
  }
  std::mt19937_64 rng(21);
  const StackedJacobian J = randomJacobian(p, row, n, rng);
  const std::vector<int> order = fillReducingOrdering(J);
  EXPECT_TRUE(std::is_sorted(order.begin(), order.end()));
  BandedSystem s{SparseGram(J, order), {}};
  s.values.resize(s.gram.nonZeros());
  s.gram.assemble(J, Eigen::VectorXd::Ones(row), s.values);
  for (int i = 0; i < n; ++i) s.values[s.gram.diagonalIndex(i)] += 1e-3;

  SparseLdlt automatic;
  automatic.analyze(n, s.gram.colStart(), s.gram.rowIndex());
  EXPECT_EQ(automatic.bandwidth(), m + kGraspDof - 1 - var(20, 0));
  EXPECT_TRUE(automatic.isBanded());
  EXPECT_EQ(automatic.borderSize(), kGrasps * kGraspDof);
  EXPECT_EQ(automatic.innerBandwidth(), 2 * kJoints);
  const Eigen::VectorXd rhs = Eigen::VectorXd::LinSpaced(n, -1.0, 3.0);
  const Eigen::VectorXd sparse = solveWith(s, LdltKernel::kSparse, rhs);
  const Eigen::VectorXd banded = solveWith(s, LdltKernel::kBanded, rhs);
  const Eigen::VectorXd dense = denseOf(s.gram, s.values).ldlt().solve(rhs);
  EXPECT_LE((banded - dense).norm(), 1e-10 * dense.norm());
  EXPECT_LE((sparse - dense).norm(), 1e-10 * dense.norm());
}

}  // namespace
}  // namespace baustelle
