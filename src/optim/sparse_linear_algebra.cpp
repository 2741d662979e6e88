#include "optim/sparse_linear_algebra.hpp"

#include <fmt/format.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <tuple>

namespace baustelle {

StackedJacobian::StackedJacobian(std::span<const Block> blocks, int numCols) : numCols_(numCols) {
  struct Entry {
    int row, col, source;
  };
  std::vector<Entry> entries;
  int rowOffset = 0, sourceOffset = 0;
  for (const Block& block : blocks) {
    blockOffset_.push_back(sourceOffset);
    const JacobianPattern& p = *block.pattern;
    for (int k = 0; k < p.size(); ++k)
      entries.push_back({rowOffset + p.rows[k], p.cols[k], sourceOffset + k});
    rowOffset += block.numRows;
    sourceOffset += p.size();
  }
  blockOffset_.push_back(sourceOffset);
  numRows_ = rowOffset;
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::tie(a.row, a.col, a.source) < std::tie(b.row, b.col, b.source);
  });
  destination_.assign(sourceOffset, -1);
  rowStart_.assign(numRows_ + 1, 0);
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const bool duplicate =
        e > 0 && entries[e].row == entries[e - 1].row && entries[e].col == entries[e - 1].col;
    if (!duplicate) {
      colIndex_.push_back(entries[e].col);
      ++rowStart_[entries[e].row + 1];
    }
    destination_[entries[e].source] = static_cast<int>(colIndex_.size()) - 1;
  }
  std::partial_sum(rowStart_.begin(), rowStart_.end(), rowStart_.begin());
  values_.assign(colIndex_.size(), 0.0);
}

void StackedJacobian::load(std::span<const Eigen::VectorXd* const> blockValues) {
  BAUSTELLE_NLP_ASSERT(blockValues.size() + 1 == blockOffset_.size(),
                       "StackedJacobian::load needs one value vector per block");
  std::fill(values_.begin(), values_.end(), 0.0);
  for (std::size_t b = 0; b < blockValues.size(); ++b) {
    const Eigen::VectorXd& v = *blockValues[b];
    const int offset = blockOffset_[b];
    BAUSTELLE_NLP_ASSERT(v.size() == blockOffset_[b + 1] - offset,
                         fmt::format("Jacobian block {} has {} values, its pattern {}", b, v.size(),
                                     blockOffset_[b + 1] - offset));
    for (Eigen::Index k = 0; k < v.size(); ++k) values_[destination_[offset + k]] += v[k];
  }
}

void StackedJacobian::multiply(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  for (int r = 0; r < numRows_; ++r) {
    double sum = 0.0;
    for (int p = rowStart_[r]; p < rowStart_[r + 1]; ++p) sum += values_[p] * v[colIndex_[p]];
    out[r] = sum;
  }
}

void StackedJacobian::multiplyTransposed(const Eigen::VectorXd& v, Eigen::VectorXd& out) const {
  out.setZero();
  for (int r = 0; r < numRows_; ++r) {
    const double vr = v[r];
    if (vr == 0.0) continue;
    for (int p = rowStart_[r]; p < rowStart_[r + 1]; ++p) out[colIndex_[p]] += values_[p] * vr;
  }
}

namespace {

/// J's entries by column: for variable v, the J rows holding it (ascending) and their CSR slots in
/// [start[v], start[v + 1]).
struct ColumnEntries {
  std::vector<int> start, row, slot;
};
ColumnEntries columnEntriesOf(const StackedJacobian& J) {
  const auto& rs = J.rowStart();
  const auto& ci = J.colIndex();
  ColumnEntries c;
  c.start.assign(J.cols() + 1, 0);
  for (const int col : ci) ++c.start[col + 1];
  std::partial_sum(c.start.begin(), c.start.end(), c.start.begin());
  c.row.resize(ci.size());
  c.slot.resize(ci.size());
  std::vector<int> next(c.start.begin(), c.start.end() - 1);
  for (int r = 0; r < J.rows(); ++r)
    for (int a = rs[r]; a < rs[r + 1]; ++a) {
      const int k = next[ci[a]]++;
      c.row[k] = r;
      c.slot[k] = a;
    }
  return c;
}

/// Upper triangle (CSC, rows ascending, every diagonal present) of a symmetric pattern.
struct UpperPattern {
  std::vector<int> colStart, rowIndex;
};

/// The upper pattern of P (J^T J + I) P^T with perm[i] the position of variable i, oldIndex its
/// inverse: column j collects the variables sharing a row of J with variable oldIndex[j] (a marker
/// array drops repeats), then sorts that short list. O(sum over rows of k^2) without sorting the
/// k^2 pairs.
UpperPattern gramPatternOf(const StackedJacobian& J, const ColumnEntries& byColumn,
                           std::span<const int> perm, std::span<const int> oldIndex) {
  const int n = J.cols();
  const auto& rs = J.rowStart();
  const auto& ci = J.colIndex();
  UpperPattern g;
  g.colStart.assign(n + 1, 0);
  std::vector<int> marker(n, -1);
  for (int j = 0; j < n; ++j) {
    const int v = oldIndex[j];
    marker[j] = j;
    g.rowIndex.push_back(j);
    for (int e = byColumn.start[v]; e < byColumn.start[v + 1]; ++e) {
      const int r = byColumn.row[e];
      for (int q = rs[r]; q < rs[r + 1]; ++q) {
        const int i = perm[ci[q]];
        if (i < j && marker[i] != j) {
          marker[i] = j;
          g.rowIndex.push_back(i);
        }
      }
    }
    std::sort(g.rowIndex.begin() + g.colStart[j], g.rowIndex.end());
    g.colStart[j + 1] = static_cast<int>(g.rowIndex.size());
  }
  return g;
}

/// The upper pattern of P A P^T from the upper pattern of A, newIndex[i] the position of i: entries
/// bucketed by their new row, then appended to their new columns row by row, so every column comes
/// out sorted without a sort.
UpperPattern permutedPattern(const UpperPattern& a, std::span<const int> newIndex) {
  const int n = static_cast<int>(a.colStart.size()) - 1;
  const int nnz = static_cast<int>(a.rowIndex.size());
  std::vector<int> rowStart(n + 1, 0);
  UpperPattern g;
  g.colStart.assign(n + 1, 0);
  for (int j = 0; j < n; ++j)
    for (int p = a.colStart[j]; p < a.colStart[j + 1]; ++p) {
      const int r = newIndex[a.rowIndex[p]], c = newIndex[j];
      ++rowStart[std::min(r, c) + 1];
      ++g.colStart[std::max(r, c) + 1];
    }
  std::partial_sum(rowStart.begin(), rowStart.end(), rowStart.begin());
  std::partial_sum(g.colStart.begin(), g.colStart.end(), g.colStart.begin());
  std::vector<int> columnOfRowEntry(nnz);
  std::vector<int> next(rowStart.begin(), rowStart.end() - 1);
  for (int j = 0; j < n; ++j)
    for (int p = a.colStart[j]; p < a.colStart[j + 1]; ++p) {
      const int r = newIndex[a.rowIndex[p]], c = newIndex[j];
      columnOfRowEntry[next[std::min(r, c)]++] = std::max(r, c);
    }
  g.rowIndex.resize(nnz);
  next.assign(g.colStart.begin(), g.colStart.end() - 1);
  for (int r = 0; r < n; ++r)
    for (int e = rowStart[r]; e < rowStart[r + 1]; ++e) g.rowIndex[next[columnOfRowEntry[e]]++] = r;
  return g;
}

std::vector<int> identityOrder(int n) {
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  return order;
}

}  // namespace

SparseGram::SparseGram(const StackedJacobian& J, std::span<const int> newIndex) : n_(J.cols()) {
  std::vector<int> perm =
      newIndex.empty() ? identityOrder(n_) : std::vector<int>(newIndex.begin(), newIndex.end());
  BAUSTELLE_NLP_ASSERT(static_cast<int>(perm.size()) == n_, "SparseGram: permutation size != n");
  std::vector<int> oldIndex(n_);
  for (int i = 0; i < n_; ++i) oldIndex[perm[i]] = i;

  const ColumnEntries byColumn = columnEntriesOf(J);
  UpperPattern pattern = gramPatternOf(J, byColumn, perm, oldIndex);
  colStart_ = std::move(pattern.colStart);
  rowIndex_ = std::move(pattern.rowIndex);

  // The scatter map, in assemble()'s order: row r of J (k entries) owns k (k + 1) / 2 slots from
  // pairStart_[r], pair (a <= b) of its entries at a k - a (a - 1) / 2 + (b - a). Filled column by
  // column: the pair is found from the column of its later (permuted) variable, whose entries'
  // positions sit in a scatter array.
  const auto& rs = J.rowStart();
  const auto& ci = J.colIndex();
  pairStart_.assign(J.rows() + 1, 0);
  for (int r = 0; r < J.rows(); ++r) {
    const int k = rs[r + 1] - rs[r];
    pairStart_[r + 1] = pairStart_[r] + k * (k + 1) / 2;
  }
  pairTarget_.assign(pairStart_.back(), -1);
  std::vector<int> position(n_, -1);
  for (int j = 0; j < n_; ++j) {
    for (int p = colStart_[j]; p < colStart_[j + 1]; ++p) position[rowIndex_[p]] = p;
    const int v = oldIndex[j];
    for (int e = byColumn.start[v]; e < byColumn.start[v + 1]; ++e) {
      const int r = byColumn.row[e];
      const int k = rs[r + 1] - rs[r];
      const int a = byColumn.slot[e] - rs[r];
      for (int q = rs[r]; q < rs[r + 1]; ++q) {
        const int i = perm[ci[q]];
        if (i > j) continue;
        const int b = q - rs[r];
        const int lo = std::min(a, b), hi = std::max(a, b);
        pairTarget_[pairStart_[r] + lo * k - lo * (lo - 1) / 2 + (hi - lo)] = position[i];
      }
    }
  }
  diagonal_.resize(n_);
  // Rows of column j are <= j and j is present: the diagonal closes its column.
  for (int i = 0; i < n_; ++i) diagonal_[i] = colStart_[perm[i] + 1] - 1;
  entryA_.resize(rowIndex_.size());
  entryB_.resize(rowIndex_.size());
  for (int col = 0; col < n_; ++col)
    for (int k = colStart_[col]; k < colStart_[col + 1]; ++k) {
      entryA_[k] = oldIndex[rowIndex_[k]];
      entryB_[k] = oldIndex[col];
    }
}

void SparseGram::assemble(const StackedJacobian& J, const Eigen::VectorXd& w,
                          std::span<double> values) const {
  std::fill(values.begin(), values.end(), 0.0);
  const auto& rs = J.rowStart();
  const auto& v = J.values();
  for (int r = 0; r < J.rows(); ++r) {
    const double wr = w[r];
    if (wr == 0.0) continue;
    int p = pairStart_[r];
    const int end = rs[r + 1];
    for (int a = rs[r]; a < end; ++a) {
      const double wa = wr * v[a];
      for (int b = a; b < end; ++b) values[pairTarget_[p++]] += wa * v[b];
    }
  }
}

std::vector<int> fillReducingOrdering(const StackedJacobian& J) {
  const int n = J.cols();
  const std::vector<int> identity = identityOrder(n);
  const UpperPattern natural = gramPatternOf(J, columnEntriesOf(J), identity, identity);
  SparseLdlt ldlt;
  ldlt.analyze(n, natural.colStart, natural.rowIndex, LdltKernel::kAutomatic);
  const int naturalFill = ldlt.factorNonZeros();
  // Band storage of the natural order when the (bordered) banded kernel takes it, else 0.
  const std::int64_t bandStorage =
      ldlt.isBanded()
          ? static_cast<std::int64_t>(n - ldlt.borderSize()) * (ldlt.innerBandwidth() + 1) +
                static_cast<std::int64_t>(ldlt.borderSize()) * n
          : 0;

  using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  const int nnz = static_cast<int>(natural.rowIndex.size());
  std::vector<double> ones(nnz, 1.0);
  const Eigen::Map<const SpMat> upper(n, n, nnz, natural.colStart.data(), natural.rowIndex.data(),
                                      ones.data());
  // The self-adjoint overload expands the upper triangle once; AMD of a plain matrix would
  // expand it and then add its transpose again (A^T + A). Both hand AMD the same sorted full
  // pattern, so the ordering is the one of the plain overload.
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> pinv;
  Eigen::AMDOrdering<int> amd;
  amd(upper.selfadjointView<Eigen::Upper>(), pinv);
  // Eigen's orderings return the inverse permutation: pinv maps new positions to old indices.
  std::vector<int> newIndex(n);
  for (int k = 0; k < n; ++k) newIndex[pinv.indices()[k]] = k;

  const UpperPattern permuted = permutedPattern(natural, newIndex);
  ldlt.analyze(n, permuted.colStart, permuted.rowIndex, LdltKernel::kSparse);
  // The banded kernel does about 3x the sparse kernel's work per unit time (bench/optim_bench
  // PFull: 35.8k band entries in 153 us, 23k sparse fill in 384 us), so a banded natural order
  // wins unless AMD's sparse factor is less than half its band storage (P_full: 46k band
  // entries against an AMD fill of 29k; before this rule AMD won by fill and P_full ran sparse).
  const std::int64_t amdSize = static_cast<std::int64_t>(ldlt.factorNonZeros()) + n;
  if (bandStorage > 0 && bandStorage <= 2 * amdSize) return identity;
  if (ldlt.factorNonZeros() < naturalFill) return newIndex;
  return identity;
}

void SparseLdlt::analyze(int n, std::span<const int> colStart, std::span<const int> rowIndex,
                         LdltKernel kernel) {
  n_ = n;
  colStart_.assign(colStart.begin(), colStart.end());
  rowIndex_.assign(rowIndex.begin(), rowIndex.end());
  parent_.assign(n, -1);
  lnz_.assign(n, 0);
  flag_.assign(n, 0);
  pattern_.assign(n, 0);
  y_.assign(n, 0.0);
  d_.assign(n, 0.0);
  bool upperOnly = true;
  bandwidth_ = 0;
  for (int k = 0; k < n; ++k) {
    flag_[k] = k;
    for (int p = colStart_[k]; p < colStart_[k + 1]; ++p) {
      upperOnly = upperOnly && rowIndex_[p] <= k;
      bandwidth_ = std::max(bandwidth_, k - rowIndex_[p]);
      // Walk from i up the elimination tree until a node already visited for row k.
      for (int i = rowIndex_[p]; i < k && flag_[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        ++lnz_[i];
        flag_[i] = k;
      }
    }
  }
  lp_.assign(n + 1, 0);
  for (int k = 0; k < n; ++k) lp_[k + 1] = lp_[k] + lnz_[k];

  // Bordered band: for every border size k, the half-bandwidth of the leading (n - k) block is
  // reach[n - k], reach[m] = max over columns j < m of j - (first row of column j).
  std::vector<int> reach(n + 1, 0);
  for (int j = 0; j < n; ++j) {
    int first = j;
    for (int p = colStart_[j]; p < colStart_[j + 1]; ++p) first = std::min(first, rowIndex_[p]);
    reach[j + 1] = std::max(reach[j], j - first);
  }
  const auto storage = [&](int k) {
    const std::int64_t m = n - k;
    return m * (reach[m] + 1) + static_cast<std::int64_t>(k) * n;
  };
  // The smallest storage; automatic: only borders whose k n doubles do not exceed the band's.
  int bestBorder = 0;
  for (int k = 1; k <= std::min(kMaxBorder, n); ++k) {
    const std::int64_t m = n - k;
    const bool borderDominates = static_cast<std::int64_t>(k) * n > m * (reach[m] + 1);
    if (kernel == LdltKernel::kAutomatic && borderDominates) continue;
    if (storage(k) < storage(bestBorder)) bestBorder = k;
  }
  const std::int64_t sparseSize = static_cast<std::int64_t>(lp_[n]) + n;
  banded_ = upperOnly &&
            (kernel == LdltKernel::kBanded ||
             (kernel == LdltKernel::kAutomatic && 2 * storage(bestBorder) <= 3 * sparseSize));
  if (banded_) {
    const int k = bestBorder, m = n - k;
    border_ = k;
    innerBandwidth_ = reach[m];
    const int w = innerBandwidth_ + 1;
    const std::size_t borderOffset = static_cast<std::size_t>(m) * w;
    const std::size_t blockOffset = borderOffset + static_cast<std::size_t>(k) * m;
    bandSlot_.resize(rowIndex_.size());
    borderFirst_.assign(k, m);
    // Entry (i, j), i <= j, is L's position (j, i).
    for (int j = 0; j < n; ++j)
      for (int p = colStart_[j]; p < colStart_[j + 1]; ++p) {
        const int i = rowIndex_[p];
        if (j < m) {
          bandSlot_[p] = i * w + (j - i);
        } else if (i < m) {
          bandSlot_[p] = static_cast<int>(borderOffset) + (j - m) * m + i;
          borderFirst_[j - m] = std::min(borderFirst_[j - m], i);
        } else {
          bandSlot_[p] = static_cast<int>(blockOffset) + (j - m) * k + (i - m);
        }
      }
    borderOrder_.resize(k);
    std::iota(borderOrder_.begin(), borderOrder_.end(), 0);
    std::stable_sort(borderOrder_.begin(), borderOrder_.end(),
                     [&](int r, int s) { return borderFirst_[r] < borderFirst_[s]; });
    band_.assign(blockOffset + static_cast<std::size_t>(k) * k, 0.0);
    column_.assign(std::max(w, k), 0.0);
    li_.clear();
    lx_.clear();
  } else {
    border_ = 0;
    innerBandwidth_ = 0;
    bandSlot_.clear();
    borderFirst_.clear();
    borderOrder_.clear();
    band_.clear();
    column_.clear();
    li_.assign(lp_[n], 0);
    lx_.assign(lp_[n], 0.0);
  }
}

bool SparseLdlt::factorize(std::span<const double> values) {
  return banded_ ? factorizeBanded(values) : factorizeSparse(values);
}

void SparseLdlt::solveInPlace(Eigen::VectorXd& b) const {
  if (banded_)
    solveBanded(b);
  else
    solveSparse(b);
}

namespace {
// Relative pivot test: cancellation below 1e-13 of the diagonal means "not positive definite".
bool acceptablePivot(double dk, double diagonalOfA) {
  return dk > 1e-13 * std::abs(diagonalOfA) && std::isfinite(dk);
}
}  // namespace

bool SparseLdlt::factorizeSparse(std::span<const double> values) {
  const int n = n_;
  for (int k = 0; k < n; ++k) {
    // Row k of L: scatter column k of A into y, find the pattern via the elimination tree.
    y_[k] = 0.0;
    int top = n;
    flag_[k] = k;
    lnz_[k] = 0;
    double diagonalOfA = 0.0;
    for (int p = colStart_[k]; p < colStart_[k + 1]; ++p) {
      int i = rowIndex_[p];
      y_[i] += values[p];
      if (i == k) diagonalOfA = values[p];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    double dk = y_[k];
    y_[k] = 0.0;
    for (; top < n; ++top) {
      const int i = pattern_[top];
      const double yi = y_[i];
      y_[i] = 0.0;
      const int p2 = lp_[i] + lnz_[i];
      for (int p = lp_[i]; p < p2; ++p) y_[li_[p]] -= lx_[p] * yi;
      const double lki = yi / d_[i];
      dk -= lki * yi;
      li_[p2] = k;
      lx_[p2] = lki;
      ++lnz_[i];
    }
    if (!acceptablePivot(dk, diagonalOfA)) return false;
    d_[k] = dk;
  }
  return true;
}

// Right-looking over the band: column j's pivot and multipliers are final when step j starts;
// step j subtracts d_j l_j l_j^T from the (at most b x b) triangle below and right of it, one
// contiguous axpy per column, and from the border rows' next b columns (the border rows hold
// their unscaled values W = L_B D until the band is done). Then the k x k border block gets the
// Schur complement C - W D^{-1} W^T (dot products along the border rows) and a dense LDL^T.
bool SparseLdlt::factorizeBanded(std::span<const double> values) {
  const int n = n_, k = border_, m = n - k, b = innerBandwidth_, w = b + 1;
  std::fill(band_.begin(), band_.end(), 0.0);
  for (std::size_t p = 0; p < bandSlot_.size(); ++p) band_[bandSlot_[p]] += values[p];
  double* band = band_.data();
  double* border = band + static_cast<std::size_t>(m) * w;
  double* block = border + static_cast<std::size_t>(k) * m;
  const auto borderRow = [&](int r) { return border + static_cast<std::size_t>(r) * m; };
  // Diagonal of A, for the pivot test; y_[j] becomes 1 / d_j once band column j is done.
  for (int j = 0; j < m; ++j) y_[j] = band[static_cast<std::size_t>(j) * w];
  for (int r = 0; r < k; ++r) y_[m + r] = block[r * k + r];
  double* u = column_.data();
  int active = 0;  // border rows borderOrder_[0..active) touch columns <= j
  for (int j = 0; j < m; ++j) {
    double* lj = band + static_cast<std::size_t>(j) * w;
    const double dj = lj[0];
    if (!acceptablePivot(dj, y_[j])) return false;
    d_[j] = dj;
    y_[j] = 1.0 / dj;
    const int mb = std::min(b, m - 1 - j);
    for (int i = 1; i <= mb; ++i) {
      u[i] = lj[i];
      lj[i] = u[i] / dj;
    }
    // Column j + c, rows j + c..j + mb, sits at offsets 0..mb - c. Two columns a pass share the
    // loads of l_j.
    int c = 1;
    for (; c + 1 <= mb; c += 2) {
      double* c0 = band + static_cast<std::size_t>(j + c) * w - c;
      double* c1 = band + static_cast<std::size_t>(j + c + 1) * w - (c + 1);
      const double t0 = u[c], t1 = u[c + 1];
      c0[c] -= t0 * lj[c];
      for (int i = c + 1; i <= mb; ++i) {
        c0[i] -= t0 * lj[i];
        c1[i] -= t1 * lj[i];
      }
    }
    if (c <= mb) band[static_cast<std::size_t>(j + c) * w] -= u[c] * lj[c];
    // Border rows: W_r[j + 1..j + mb] -= W_r[j] l_j, four rows a pass sharing the loads of l_j.
    while (active < k && borderFirst_[borderOrder_[active]] <= j) ++active;
    int a = 0;
    for (; a + 3 < active; a += 4) {
      double* w0 = borderRow(borderOrder_[a]) + j;
      double* w1 = borderRow(borderOrder_[a + 1]) + j;
      double* w2 = borderRow(borderOrder_[a + 2]) + j;
      double* w3 = borderRow(borderOrder_[a + 3]) + j;
      const double t0 = w0[0], t1 = w1[0], t2 = w2[0], t3 = w3[0];
      for (int i = 1; i <= mb; ++i) {
        const double l = lj[i];
        w0[i] -= t0 * l;
        w1[i] -= t1 * l;
        w2[i] -= t2 * l;
        w3[i] -= t3 * l;
      }
    }
    for (; a < active; ++a) {
      double* w0 = borderRow(borderOrder_[a]) + j;
      const double t0 = w0[0];
      for (int i = 1; i <= mb; ++i) w0[i] -= t0 * lj[i];
    }
  }
  // Schur complement, row by row: rows before r already hold L_B = W D^{-1}.
  for (int r = 0; r < k; ++r) {
    double* wr = borderRow(r);
    const int fr = borderFirst_[r];
    for (int s = 0; s < r; ++s) {
      const double* ls = borderRow(s);
      double dot = 0.0;
      for (int j = std::max(fr, borderFirst_[s]); j < m; ++j) dot += wr[j] * ls[j];
      block[r * k + s] -= dot;
    }
    double dot = 0.0;
    for (int j = fr; j < m; ++j) {
      const double l = wr[j] * y_[j];
      dot += wr[j] * l;
      wr[j] = l;
    }
    block[r * k + r] -= dot;
  }
  // Dense right-looking LDL^T of the border block.
  for (int c = 0; c < k; ++c) {
    const double dc = block[c * k + c];
    if (!acceptablePivot(dc, y_[m + c])) return false;
    d_[m + c] = dc;
    for (int r = c + 1; r < k; ++r) {
      u[r] = block[r * k + c];
      block[r * k + c] = u[r] / dc;
    }
    for (int r = c + 1; r < k; ++r)
      for (int s = c + 1; s <= r; ++s) block[r * k + s] -= u[r] * block[s * k + c];
  }
  return true;
}

void SparseLdlt::solveSparse(Eigen::VectorXd& b) const {
  const int n = n_;
  for (int j = 0; j < n; ++j) {
    const double bj = b[j];
    for (int p = lp_[j]; p < lp_[j + 1]; ++p) b[li_[p]] -= lx_[p] * bj;
  }
  for (int j = 0; j < n; ++j) b[j] /= d_[j];
  for (int j = n - 1; j >= 0; --j) {
    double bj = b[j];
    for (int p = lp_[j]; p < lp_[j + 1]; ++p) bj -= lx_[p] * b[li_[p]];
    b[j] = bj;
  }
}

void SparseLdlt::solveBanded(Eigen::VectorXd& rhs) const {
  const int n = n_, k = border_, m = n - k, b = innerBandwidth_, w = b + 1;
  const double* band = band_.data();
  const double* border = band + static_cast<std::size_t>(m) * w;
  const double* block = border + static_cast<std::size_t>(k) * m;
  double* x = rhs.data();
  for (int j = 0; j < m; ++j) {
    const double* lj = band + static_cast<std::size_t>(j) * w;
    const int mb = std::min(b, m - 1 - j);
    const double xj = x[j];
    for (int i = 1; i <= mb; ++i) x[j + i] -= lj[i] * xj;
  }
  for (int r = 0; r < k; ++r) {
    const double* lr = border + static_cast<std::size_t>(r) * m;
    double dot = 0.0;
    for (int j = borderFirst_[r]; j < m; ++j) dot += lr[j] * x[j];
    x[m + r] -= dot;
  }
  for (int c = 0; c < k; ++c)
    for (int r = c + 1; r < k; ++r) x[m + r] -= block[r * k + c] * x[m + c];
  for (int j = 0; j < n; ++j) x[j] /= d_[j];
  for (int c = k - 1; c >= 0; --c) {
    double xc = x[m + c];
    for (int r = c + 1; r < k; ++r) xc -= block[r * k + c] * x[m + r];
    x[m + c] = xc;
  }
  for (int r = 0; r < k; ++r) {
    const double* lr = border + static_cast<std::size_t>(r) * m;
    const double xr = x[m + r];
    for (int j = borderFirst_[r]; j < m; ++j) x[j] -= lr[j] * xr;
  }
  for (int j = m - 1; j >= 0; --j) {
    const double* lj = band + static_cast<std::size_t>(j) * w;
    const int mb = std::min(b, m - 1 - j);
    double xj = x[j];
    for (int i = 1; i <= mb; ++i) xj -= lj[i] * x[j + i];
    x[j] = xj;
  }
}

}  // namespace baustelle
