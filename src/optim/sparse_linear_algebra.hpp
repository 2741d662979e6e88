#pragma once
// Fixed-pattern sparse linear algebra behind the NLP solvers: the stacked Jacobian in CSR form, the
// Gram matrix J^T W J with a pattern and scatter map computed once, and an up-looking sparse LDL^T
// (the algorithm of T. A. Davis, "Algorithm 849: A concise sparse Cholesky factorization package",
// ACM TOMS 31(4), 2005), with a dense bordered-band kernel for patterns whose band (plus a few
// trailing dense "border" variables) is about as small as the sparse fill (KOMO's time-banded
// problems, with their grasp variables last). Everything is analysed once in the constructor /
// analyze(); the numeric functions never allocate, which Eigen::SimplicialLDLT::factorize does not
// promise (it builds a temporary matrix on every call).

#include <Eigen/Core>
#include <span>
#include <vector>

#include "optim/nlp.hpp"

namespace baustelle {

/// A vertical stack of Jacobian blocks (each a triplet pattern over the same n columns) as one
/// CSR matrix with sorted, merged (duplicate-summed) entries per row.
class StackedJacobian {
 public:
  struct Block {
    const JacobianPattern* pattern;
    int numRows;
  };
  StackedJacobian() = default;
  StackedJacobian(std::span<const Block> blocks, int numCols);

  int rows() const { return numRows_; }
  int cols() const { return numCols_; }
  int nonZeros() const { return static_cast<int>(colIndex_.size()); }
  const std::vector<int>& rowStart() const { return rowStart_; }
  const std::vector<int>& colIndex() const { return colIndex_; }
  /// CSR values, filled by load().
  const std::vector<double>& values() const { return values_; }

  /// Copies block values (one vector per block, pattern order) into the CSR values.
  void load(std::span<const Eigen::VectorXd* const> blockValues);
  /// out = J v (size rows()).
  void multiply(const Eigen::VectorXd& v, Eigen::VectorXd& out) const;
  /// out = J^T v (size cols()).
  void multiplyTransposed(const Eigen::VectorXd& v, Eigen::VectorXd& out) const;

 private:
  int numRows_ = 0, numCols_ = 0;
  std::vector<int> rowStart_, colIndex_;
  std::vector<int> blockOffset_;  ///< first source entry of each block in destination_
  std::vector<int> destination_;  ///< CSR slot of every source entry
  std::vector<double> values_;
};

/// The pattern of G = J^T diag(w) J + diagonal (upper triangle, CSC, every diagonal present)
/// after a symmetric permutation of the variables, and the scatter map that assembles its values
/// from J's CSR values in O(sum over rows of k^2/2) without searching.
class SparseGram {
 public:
  SparseGram() = default;
  /// newIndex[i] is the position of variable i in the permuted matrix (empty: identity).
  SparseGram(const StackedJacobian& J, std::span<const int> newIndex);

  int size() const { return n_; }
  int nonZeros() const { return static_cast<int>(rowIndex_.size()); }
  const std::vector<int>& colStart() const { return colStart_; }
  const std::vector<int>& rowIndex() const { return rowIndex_; }
  /// Index into the value array of the diagonal entry of (unpermuted) variable i.
  int diagonalIndex(int i) const { return diagonal_[i]; }
  /// Unpermuted variables (a, b) of value entry k.
  int entryVariableA(int k) const { return entryA_[k]; }
  int entryVariableB(int k) const { return entryB_[k]; }

  /// values = J^T diag(w) J (diagonal entries included, no damping). Rows with w = 0 are skipped.
  void assemble(const StackedJacobian& J, const Eigen::VectorXd& w, std::span<double> values) const;

 private:
  int n_ = 0;
  std::vector<int> colStart_, rowIndex_;
  std::vector<int> pairStart_;   ///< per J row: first entry in pairTarget_
  std::vector<int> pairTarget_;  ///< value index of each (a <= b) entry pair of each row
  std::vector<int> diagonal_, entryA_, entryB_;
};

/// A fill-reducing permutation for the Gram pattern of J: the natural order when SparseLdlt's
/// (bordered) banded kernel takes it and its band storage is at most twice the fill of AMD
/// (Eigen::AMDOrdering) in L, else AMD or natural, whichever gives fewer nonzeros in L.
/// Returns newIndex (see SparseGram).
std::vector<int> fillReducingOrdering(const StackedJacobian& J);

/// Which numeric kernel SparseLdlt uses.
enum class LdltKernel {
  /// The dense bordered-band kernel when its storage (see kBanded) is at most 1.5 x the nonzeros
  /// of L (diagonal included) and, with a border (k > 0), the border's k n doubles are at most the
  /// band's (n - k)(b + 1) (a pure arrow has no band worth a dense kernel); sparse otherwise.
  kAutomatic,
  /// Always the up-looking sparse LDL^T.
  kSparse,
  /// Always the dense bordered-band LDL^T: the leading n - k variables as a band of half-bandwidth
  /// b (that of the leading (n - k) x (n - k) block), the last k <= 64 variables dense against
  /// everything; k chosen to minimise the storage (n - k)(b + 1) + k n (k = 0: a pure band).
  /// About (n - k) (b^2 / 2 + k b + k^2 / 2) + k^3 / 6 multiply-adds.
  kBanded,
};

/// Sparse LDL^T of a symmetric positive definite matrix given by its upper triangle (CSC).
class SparseLdlt {
 public:
  /// Symbolic analysis of the pattern (elimination tree, column counts of L, bandwidth) and the
  /// choice of the numeric kernel.
  void analyze(int n, std::span<const int> colStart, std::span<const int> rowIndex,
               LdltKernel kernel = LdltKernel::kAutomatic);
  /// Numeric factorisation of values in the analysed pattern. False when a pivot is not greater
  /// than 1e-13 times the diagonal entry of A or not finite, i.e. the matrix is not numerically
  /// positive definite (the same test in both kernels).
  bool factorize(std::span<const double> values);
  /// b <- A^{-1} b.
  void solveInPlace(Eigen::VectorXd& b) const;
  /// Nonzeros of L below the diagonal (of the sparse factor, whichever kernel runs).
  int factorNonZeros() const { return lp_.empty() ? 0 : lp_.back(); }
  /// True when factorize() uses the dense (bordered-)banded kernel.
  bool isBanded() const { return banded_; }
  /// Half-bandwidth of the whole analysed pattern: max over entries (i, k) of k - i.
  int bandwidth() const { return bandwidth_; }
  /// Banded kernel only: the number k of trailing dense border variables (0: a pure band) and the
  /// half-bandwidth of the leading (n - k) x (n - k) block it stores as a band.
  int borderSize() const { return border_; }
  int innerBandwidth() const { return innerBandwidth_; }
  /// The largest border the banded kernel considers.
  static constexpr int kMaxBorder = 64;

 private:
  bool factorizeSparse(std::span<const double> values);
  bool factorizeBanded(std::span<const double> values);
  void solveSparse(Eigen::VectorXd& b) const;
  void solveBanded(Eigen::VectorXd& rhs) const;

  int n_ = 0;
  std::vector<int> colStart_, rowIndex_;
  std::vector<int> parent_, lnz_, lp_, li_, flag_, pattern_;
  std::vector<double> lx_, d_, y_;
  // Banded kernel, m = n - k band variables, w = b + 1, all in band_: column j < m of L (unit
  // diagonal slot, then rows j+1..j+b) at [j w]; border row r (variable m + r) against the band
  // columns at [m w + r m] (dense, zero before borderFirst_[r]); the k x k border block, row-major
  // lower triangle, at [m w + k m + r k].
  bool banded_ = false;
  int bandwidth_ = 0, innerBandwidth_ = 0, border_ = 0;
  std::vector<int> bandSlot_;     ///< band_ slot of every value entry
  std::vector<int> borderFirst_;  ///< first band column row m + r of A (and of L) touches, or m
  std::vector<int> borderOrder_;  ///< border rows by ascending borderFirst_
  std::vector<double> band_, column_;
};

}  // namespace baustelle
