#pragma once
// Nonlinear programs in the least-squares form KOMO produces, and the interface every NLP solver
// (augmented Lagrangian, Ipopt) implements:
//
//   minimise_x   sum_i r_i(x)^2                      (cost residuals r: R^n -> R^nr)
//   subject to   h(x) = 0                            (equalities h: R^n -> R^nh)
//                g(x) <= 0                           (inequalities g: R^n -> R^ng)
//                lower <= x <= upper                 (box bounds, per variable, may be infinite)
//
// Every block comes with a sparse Jacobian whose sparsity pattern is declared once, up front
// (NlpStructure), as a triplet list; evaluate() fills the values in exactly that order. Solvers
// analyse the pattern once per problem (symbolic factorisation) and then only refill values, so
// the pattern must contain every entry that can ever be nonzero: write explicit zeros for
// entries that vanish at some x (an inactive collision pair, a constraint that is switched off).
//
// Multiplier convention (both solvers): the Lagrangian is
//   L(x, kappa, lambda, nu) = sum r^2 + kappa^T h + lambda^T g + nu^T x,
// so lambda >= 0 for inequalities, and nu_i > 0 at an active upper bound, nu_i < 0 at an active
// lower bound, 0 for a free variable. Note the cost has no factor 1/2.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace baustelle {

namespace detail {
[[noreturn]] void nlpAssertionFailed(const char* condition, const char* file, int line,
                                     const std::string& message);
}  // namespace detail

/// An invariant check that stays on in Release builds (a broken NLP contract silently corrupts
/// the factorisation otherwise): prints "NLP contract violated: <message>" and aborts.
#define BAUSTELLE_NLP_ASSERT(condition, message)                                        \
  do {                                                                                  \
    if (!(condition))                                                                   \
      ::baustelle::detail::nlpAssertionFailed(#condition, __FILE__, __LINE__, message); \
  } while (false)

/// Sparsity pattern of one Jacobian block as a triplet list: value k of the block sits at
/// (rows[k], cols[k]). NlpProblem::evaluate writes the block's values in exactly this order.
/// Duplicate (row, col) entries are allowed and summed.
struct JacobianPattern {
  std::vector<int> rows;
  std::vector<int> cols;

  /// Appends entry (row, col); its value is the next one evaluate() writes.
  void add(int row, int col) {
    rows.push_back(row);
    cols.push_back(col);
  }
  /// Appends the dense block [row0, row0 + numRows) x [col0, col0 + numCols) in row-major order
  /// (all columns of row0 first), the order Eigen::RowMajor maps write.
  void addBlock(int row0, int numRows, int col0, int numCols);
  /// Number of declared entries (the length of the block's value vector).
  int size() const { return static_cast<int>(rows.size()); }
  bool operator==(const JacobianPattern&) const = default;
};

/// Dimensions and Jacobian patterns of an NLP; fixed for the lifetime of a problem.
struct NlpStructure {
  int numVariables = 0;                ///< n
  int numResiduals = 0;                ///< nr, cost = sum of squares of these
  int numEqualities = 0;               ///< nh, h(x) = 0
  int numInequalities = 0;             ///< ng, g(x) <= 0
  JacobianPattern residualJacobian;    ///< dr/dx, rows in [0, nr), cols in [0, n)
  JacobianPattern equalityJacobian;    ///< dh/dx, rows in [0, nh)
  JacobianPattern inequalityJacobian;  ///< dg/dx, rows in [0, ng)
  bool operator==(const NlpStructure&) const = default;
};

/// Aborts with a clear message when a pattern entry is out of range or a count is negative.
void checkStructure(const NlpStructure& structure);

/// Box bounds on the variables. Empty vectors mean unbounded; otherwise both have size n and
/// lower(i) <= upper(i), with -/+infinity for a missing side. Both solvers keep every iterate
/// inside the box (the augmented Lagrangian by projection, Ipopt natively).
struct NlpBounds {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};

/// Values of all blocks at one x, filled by NlpProblem::evaluate. The solver sizes every vector
/// with resize() before the first call; evaluate() must write into them without resizing.
struct NlpEvaluation {
  Eigen::VectorXd residuals;           ///< r(x), size nr
  Eigen::VectorXd equalities;          ///< h(x), size nh
  Eigen::VectorXd inequalities;        ///< g(x), size ng
  Eigen::VectorXd residualJacobian;    ///< dr/dx values in residualJacobian pattern order
  Eigen::VectorXd equalityJacobian;    ///< dh/dx values in pattern order
  Eigen::VectorXd inequalityJacobian;  ///< dg/dx values in pattern order

  /// Sizes (and zeroes) every vector for the structure.
  void resize(const NlpStructure& structure);
  /// Exchanges the buffers with other (no allocation).
  void swap(NlpEvaluation& other);
};

/// Aborts with a message naming the block and both counts when evaluate() left a vector whose
/// size differs from the declared structure (e.g. it assigned a differently sized vector).
void checkEvaluation(const NlpStructure& structure, const NlpEvaluation& evaluation);

/// The problem an NLP solver sees. Build the structure once (in the constructor); evaluate() is
/// called many times and should not allocate.
class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  /// Dimensions and Jacobian patterns; the reference must stay valid and unchanged while a
  /// solver works on the problem.
  virtual const NlpStructure& structure() const = 0;
  /// Box bounds on x; the default is unbounded.
  virtual NlpBounds bounds() const { return {}; }
  /// Fills values and Jacobian values of all three blocks at x (size n). Non-const: problems
  /// usually own scratch (kinematics workspaces).
  virtual void evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) = 0;
  /// Number of variables n.
  int dimension() const { return structure().numVariables; }
};

/// Cost sum_i r_i^2 of an evaluation.
double costOf(const NlpEvaluation& evaluation);
/// max_j |h_j|, 0 without equalities.
double maxEqualityViolation(const NlpEvaluation& evaluation);
/// max_k max(0, g_k), 0 without inequalities.
double maxInequalityViolation(const NlpEvaluation& evaluation);

/// Largest absolute difference between the problem's Jacobians at x and central finite
/// differences with the given step, over all three blocks and all (row, col), so an entry
/// missing from the pattern counts too. For checking hand-written Jacobians in tests.
double maxJacobianError(NlpProblem& problem, const Eigen::VectorXd& x, double step = 1e-6);

/// A small dense problem built from functions (tests, prototypes). Each block function gets x
/// and writes the block's values (pre-sized, zeroed) and its dense Jacobian (rows x n, zeroed);
/// the declared pattern is the full dense block. Not for large problems.
class DenseNlpProblem final : public NlpProblem {
 public:
  using BlockFunction =
      std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& value, Eigen::MatrixXd& J)>;

  explicit DenseNlpProblem(int numVariables);
  DenseNlpProblem& setResiduals(int count, BlockFunction f);
  DenseNlpProblem& setEqualities(int count, BlockFunction f);
  DenseNlpProblem& setInequalities(int count, BlockFunction f);
  /// Box bounds (size n each, lower <= upper).
  DenseNlpProblem& setBounds(Eigen::VectorXd lower, Eigen::VectorXd upper);

  const NlpStructure& structure() const override { return structure_; }
  NlpBounds bounds() const override { return bounds_; }
  void evaluate(const Eigen::VectorXd& x, NlpEvaluation& out) override;

 private:
  struct Block {
    BlockFunction f;
    Eigen::VectorXd value;
    Eigen::MatrixXd jacobian;
  };
  void setBlock(Block& block, int& count, JacobianPattern& pattern, int newCount, BlockFunction f);
  static void evaluateBlock(Block& block, const Eigen::VectorXd& x, Eigen::VectorXd& value,
                            Eigen::VectorXd& jacobianValues);

  NlpStructure structure_;
  NlpBounds bounds_;
  Block residuals_, equalities_, inequalities_;
};

/// How a solve ended.
enum class NlpStatus {
  kConverged,       ///< constraint violation and step below tolerance
  kInfeasible,      ///< the solver stalled at a point violating the constraints
  kIterationLimit,  ///< maximum iterations reached
  kTimeLimit,       ///< time budget spent
  kFailed,          ///< numerical failure (non-finite values, factorisation failure)
};
/// "converged", "infeasible", ...
const char* toString(NlpStatus status);

/// Initial point and, for a warm start, multipliers (empty = zero) and the penalty.
struct NlpStart {
  Eigen::VectorXd x;                      ///< size n; projected onto the bounds by the solver
  Eigen::VectorXd equalityMultipliers;    ///< kappa, size nh or empty
  Eigen::VectorXd inequalityMultipliers;  ///< lambda >= 0, size ng or empty
  Eigen::VectorXd boundMultipliers;       ///< nu, size n or empty (used by Ipopt only)
  /// Augmented-Lagrangian penalty mu to resume with; <= 0 uses the solver's initial penalty.
  double penalty = 0.0;
};

/// What a solve returns, the same for every solver.
struct NlpResult {
  NlpStatus status = NlpStatus::kFailed;
  bool feasible = false;             ///< maxViolation <= the solver's constraint tolerance
  double cost = 0.0;                 ///< sum r_i^2 at x
  double maxViolation = 0.0;         ///< max of the two below
  double equalityViolation = 0.0;    ///< max |h_j(x)|
  double inequalityViolation = 0.0;  ///< max max(0, g_k(x))
  int outerIterations = 0;           ///< AL multiplier updates; Ipopt: 1
  int innerIterations = 0;           ///< linear solves (AL: Gauss-Newton steps; Ipopt: iterations)
  int evaluations = 0;               ///< calls of NlpProblem::evaluate
  double wallTime = 0.0;             ///< seconds, set-up included
  double penalty = 0.0;              ///< final AL penalty mu (0 for Ipopt)
  Eigen::VectorXd x;                 ///< the final iterate (inside the bounds)
  Eigen::VectorXd equalityMultipliers;    ///< kappa
  Eigen::VectorXd inequalityMultipliers;  ///< lambda >= 0
  Eigen::VectorXd boundMultipliers;       ///< nu (see the sign convention at the top)
};

/// A warm start from a previous result: its x and multipliers, and its penalty when
/// keepPenalty (to resume an interrupted solve exactly). Otherwise the penalty is left to the
/// solver's initial rule: once x has moved (a neighbouring problem, a perturbed start), the
/// final mu of the previous solve (often 1e7) can make the first steps needlessly stiff (a
/// roughly perturbed 1000-variable path problem took 143 Gauss-Newton steps with it, 13
/// without; for a smooth perturbation both took 10).
NlpStart warmStartFrom(const NlpResult& result, bool keepPenalty = false);

/// Common interface of the NLP solvers, so callers (KOMO, tests) can swap them.
class NlpSolver {
 public:
  virtual ~NlpSolver() = default;
  /// Solves the problem from start; deterministic for a given problem, start and options.
  virtual NlpResult solve(NlpProblem& problem, const NlpStart& start) = 0;
  /// Short name for logs ("augmented-lagrangian", "ipopt").
  virtual const char* name() const = 0;
};

}  // namespace baustelle
