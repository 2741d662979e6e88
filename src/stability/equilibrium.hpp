#pragma once
// Rigid-block equilibrium of a construction state as a linear program (DESIGN.md 6, "beyond the
// reference"; the formulation of Livesley 1978 and Whiting, Ochsendorf & Durand, "Procedural
// Modeling of Structurally-Sound Masonry Buildings", SIGGRAPH Asia 2009), solved with COIN-OR CLP.
//
// A state is a set of parts present in the structure; some of them may be fixed (held by a
// robot); the ground is always fixed. Every other present part is free.
//
// Variables (all >= 0; forces in units of StabilityModel::force_scale F0):
//   - compression: at every corner v of every active interface k, P generators
//       g_p = n_k + mu (cos a_p t1_k + sin a_p t2_k), a_p = 2 pi p / P   (P = friction_sides)
//     whose non-negative combinations form the friction pyramid inscribed in the Coulomb cone
//     (edges on the cone; one edge along the interface's downhill direction t1, so sliding
//     straight down a slope is resisted exactly and other directions conservatively, by up to
//     cos(pi / P)). With mu = 0 a single generator n_k.
//   - tension: one pull t_kv along -n_k at every corner of an interface that may carry tension
//     (bolt capacity T_k > 0, or every interface with ImbalanceMeasure::kExcessTension);
//     capacity row  sum_v t_kv - e_k <= T_k / F0.
//   - e_k: tension beyond capacity of interface k (kExcessTension only; cost 1).
//   - props: r+ and r- for each of the 6 equilibrium rows of each free part: the external force
//     and moment a prop would have to apply at the part's centre of mass. Cost per unit: 1 for a
//     force, L0 / L_i for a moment (L0 = length_scale, L_i = part length) so that both are
//     "newtons of prop"; multiplied by kPropPenalty with kExcessTension (props only as a last
//     resort, e.g. for a part touching nothing).
//   - supports: one upward force 0 <= s_j <= capacity_j / F0 at point q_j of a free part for
//     every PointSupport of the state (a temporary prop, stability/props.hpp), at no cost.
// Rows: 6 per free part i (moments about its centre of mass com_i, moment rows in F0 * L0):
//     sum_{k, v} s_ik F_kv + r_i^F = -(w_i + lateral_i),
//     sum_{k, v} s_ik ((v - com_i) / L0) x F_kv + r_i^M = 0,
// with s_ik = +1 if i is body1 of k, -1 if body0; w_i = -weight_i e_z and lateral_i =
// lateral_fraction * weight_i * lateral_direction, both at com_i. An interface is active when
// both its bodies are present (or the ground) and at least one of them is free.
// Objective: minimise the total cost (props and excess tension); it is always feasible (props
// can hold anything) and bounded (costs >= 0). EquilibriumResult::objective = optimum * F0 / W,
// W = total weight of the free parts: 0 iff the state stands without props or excess tension,
// otherwise the fraction of the load that must be propped (or bolted beyond capacity).

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "stability/model.hpp"

class ClpSimplex;

namespace baustelle {

/// What the LP's slack measures (see the file comment).
enum class ImbalanceMeasure {
  kProps,          ///< props on the free parts (default): names the parts that fall directly
  kExcessTension,  ///< tension beyond bolt capacity at interfaces (DESIGN.md's objective)
};

/// Prop cost multiplier under ImbalanceMeasure::kExcessTension.
inline constexpr double kPropPenalty = 100.0;

/// Options of the equilibrium LP. Defaults: dry contact, mu = 0.5, square friction pyramid.
struct EquilibriumOptions {
  double mu = 0.5;          ///< Coulomb friction coefficient (>= 0)
  int friction_sides = 4;   ///< sides of the inscribed friction pyramid (>= 3; 4 or 8 typical)
  double bolt_tension = 0;  ///< N: tension capacity of every part-part interface
  double ground_bolt_tension = 0;  ///< N: tension capacity of every ground interface
  /// N by model interface index; when non-empty it replaces the two uniform capacities.
  std::vector<double> interface_bolt_tension;
  /// A lateral load of lateral_fraction * weight on every free part, at its centre of mass,
  /// along lateral_direction (horizontal, normalised internally): a safety margin.
  double lateral_fraction = 0;
  Vec3 lateral_direction = Vec3::UnitX();
  ImbalanceMeasure measure = ImbalanceMeasure::kProps;
  /// The state stands iff objective <= tolerance (fraction of the free parts' weight).
  double tolerance = 1e-6;
  /// EquilibriumSolver only: reuse the previous LP and basis when parts are added/released.
  bool warm_start = true;
  /// Cold solves of LPs with at least this many rows use CLP's barrier (interior point without
  /// crossover), smaller ones the dual simplex from the slack basis. The barrier scales far
  /// better (376-part dome: 0.5 s vs 3.7 s CPU) but leaves no vertex basis, so the state after
  /// it is solved cold again (crossover would cost 1.5 s); and its optimal props are the centre
  /// of the optimal face: when several parts could equally be propped, all are named. Chains
  /// that start small (a plan's states, the planner's growing U) stay on the warm simplex.
  int barrier_min_rows = 600;
};

/// A temporary prop (a vertical shore from the ground, stability/props.hpp) as the LP sees it:
/// an upward force of 0 to capacity N at point_W on a free part, at no cost. Its column is a
/// support the state has, not a slack: a state that stands on its supports stands.
struct PointSupport {
  int id = 0;    ///< the caller's stable name for it: a warm start keeps its column by id
  int part = 0;  ///< the part it pushes up
  Vec3 point_W = Vec3::Zero();
  double capacity = 0;  ///< N
};

/// Throws std::invalid_argument naming the bad option (mu < 0, sides < 3, negative capacity,
/// non-horizontal lateral direction, ...). num_interfaces: the model's interface count.
void validate(const EquilibriumOptions& options, int num_interfaces);

/// One LP column's meaning.
struct LpColumn {
  enum class Kind : std::uint8_t {
    kCompression,
    kTension,
    kExcessTension,
    kPropForce,
    kPropMoment,
    kSupport,
  };
  Kind kind = Kind::kCompression;
  int index = 0;  ///< interface (compression, tension, excess) or part (props, supports)
  /// polygon corner (compression, tension); axis 0..2 (props); PointSupport::id (supports)
  int vertex = 0;
  int sub = 0;  ///< generator p (compression); 0 = +, 1 = - (props)
  bool isSlack() const { return kind >= Kind::kExcessTension && kind != Kind::kSupport; }
};

/// One LP row's meaning.
struct LpRow {
  enum class Kind : std::uint8_t { kForce, kMoment, kCapacity };
  Kind kind = Kind::kForce;
  int index = 0;  ///< part (force, moment) or interface (capacity)
  int axis = 0;   ///< 0..2 (force, moment)
};

/// The LP in solver-neutral form: min cost^T x, row_lower <= A x <= row_upper,
/// col_lower <= x <= col_upper, A column-major (start, index, value).
struct LinearProgram {
  std::vector<LpColumn> columns;
  std::vector<double> col_lower, col_upper, cost;
  std::vector<LpRow> rows;
  std::vector<double> row_lower, row_upper;
  std::vector<int> start, index;
  std::vector<double> value;
  double force_scale = 1;   ///< N per unit of a force column / force row
  double length_scale = 1;  ///< m: moment rows are in force_scale * length_scale N m
  double load_weight = 0;   ///< N: weight of the free parts (normaliser of the objective)
  int numRows() const { return static_cast<int>(rows.size()); }
  int numCols() const { return static_cast<int>(columns.size()); }
};

/// Builds the LP of the state (parts present, fixed subset, supports under free parts; supports
/// under other parts are ignored). Throws std::invalid_argument for an index out of range, a
/// repeated part, a fixed part that is not present, or a support with a repeated id or a
/// negative capacity.
LinearProgram equilibriumLp(const StabilityModel& model, std::span<const int> parts,
                            std::span<const int> fixed, const EquilibriumOptions& options,
                            std::span<const PointSupport> supports = {});

/// A part that needs help to stand: the prop wrench at its centre of mass, plus the excess
/// tension of the interfaces it rests on (kExcessTension: attributed to the interface's body1,
/// the part resting on it, or to body0 when body1 is fixed).
struct PartImbalance {
  int part = 0;
  Vec3 prop_force_W = Vec3::Zero();   ///< N, world frame
  Vec3 prop_moment_W = Vec3::Zero();  ///< N m, about com_W, world frame
  double excess_tension = 0;          ///< N
  /// (|prop force|_1 + |prop moment|_1 / length + excess tension) / weight.
  double fraction = 0;
};

/// The resultant an active interface transmits.
struct InterfaceLoad {
  int interface = 0;
  Vec3 force_W = Vec3::Zero();  ///< N: resultant on body1 (compression, friction, tension)
  double normal = 0;            ///< N: compression minus tension along normal_W
  double tension = 0;           ///< N: total pull at its corners
  double excess_tension = 0;    ///< N: beyond its capacity
};

struct EquilibriumResult {
  bool solved = false;   ///< the LP reached optimality (false only on numerical failure)
  bool stands = false;   ///< objective <= tolerance
  double objective = 0;  ///< fraction of the free parts' weight (see file comment)
  /// Parts needing a prop or excess tension, largest fraction first (empty when it stands).
  std::vector<PartImbalance> unbalanced;
  std::vector<InterfaceLoad> loads;  ///< every active interface
  /// Supports carrying a load: (PointSupport::id, N), by id.
  std::vector<std::pair<int, double>> support_forces;
  int free_parts = 0, rows = 0, columns = 0;
  int iterations = 0;
  double seconds = 0;  ///< build + solve wall time
  bool warm_started = false;
};

/// Solves a sequence of states, reusing the CLP model and basis when the next state only adds
/// parts or releases fixed parts (a part placed while held, then let go): the new rows and
/// columns are appended, the new parts' props made basic (a primal feasible basis) and the
/// primal simplex continues from there. Any other change, or a previous solve by the barrier,
/// rebuilds the LP (see EquilibriumOptions::barrier_min_rows). Not thread-safe; one per thread.
class EquilibriumSolver {
 public:
  EquilibriumSolver(const StabilityModel& model, EquilibriumOptions options = {});
  ~EquilibriumSolver();
  EquilibriumSolver(const EquilibriumSolver&) = delete;
  EquilibriumSolver& operator=(const EquilibriumSolver&) = delete;

  /// Equilibrium of the state: `parts` present, `fixed` (a subset) held, standing on
  /// `supports` as well (those under free parts). A support's column is kept by id when the
  /// state changes: one that is no longer asked for is bounded to 0, one that comes back is
  /// released again, so adding and removing props warm-starts too. Throws
  /// std::invalid_argument like equilibriumLp.
  EquilibriumResult solve(std::span<const int> parts, std::span<const int> fixed = {},
                          std::span<const PointSupport> supports = {});
  /// solve()'s result when the state stands, nullopt when it does not. Where solve() would
  /// repair the basis with the dual simplex (supports taken away, nothing added), this gives
  /// their bounds back, prices their force as a prop's and goes on with the primal simplex from
  /// the feasible basis; after a "no" the solver has no state to go on from: the next solve is
  /// cold unless it restores a checkpoint.
  std::optional<EquilibriumResult> standing(std::span<const int> parts,
                                            std::span<const int> fixed = {},
                                            std::span<const PointSupport> supports = {});
  /// Forgets the previous state (the next solve is cold).
  void reset();
  /// Remembers the current (solved) state, its LP and basis.
  void saveCheckpoint();
  /// Returns to the saved state (false, and nothing changes, if there is none). The next solve
  /// of a superset warm-starts from it: how candidates sharing one placed set U are ranked.
  bool restoreCheckpoint();
  /// The present parts of the saved checkpoint, sorted (empty if there is none).
  std::vector<int> checkpointParts() const;
  const EquilibriumOptions& options() const { return options_; }
  const StabilityModel& model() const { return model_; }

 private:
  struct Impl;
  /// solve() and standing(): nullopt when verdict_only stopped before the optimum (it does
  /// not stand).
  std::optional<EquilibriumResult> run(std::span<const int> parts, std::span<const int> fixed,
                                       std::span<const PointSupport> supports, bool verdict_only);
  friend LinearProgram equilibriumLp(const StabilityModel&, std::span<const int>,
                                     std::span<const int>, const EquilibriumOptions&,
                                     std::span<const PointSupport>);
  const StabilityModel& model_;
  EquilibriumOptions options_;
  std::unique_ptr<Impl> impl_;
  std::unique_ptr<Impl> checkpoint_;
};

/// One-shot convenience (cold solve).
EquilibriumResult checkEquilibrium(const StabilityModel& model, std::span<const int> parts,
                                   std::span<const int> fixed = {},
                                   const EquilibriumOptions& options = {},
                                   std::span<const PointSupport> supports = {});

/// psi_equilibrium, the third ranking cost: the sum of EquilibriumResult::objective over the
/// states U + W[0..j], j = 0..|W|-1 (each part released after it is placed), so 0 iff every
/// intermediate state stands. Keeps a checkpoint of the state U, so candidates sharing U
/// warm-start from it and along the skeleton.
double psiEquilibrium(EquilibriumSolver& solver, std::span<const int> placed,
                      std::span<const int> new_parts);

}  // namespace baustelle
