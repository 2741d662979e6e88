#pragma once
// The stability costs psi of the stability bound P_stab (DESIGN.md 6; Hartmann et al., "Robust
// Task and Motion Planning for Long-Horizon Architectural Construction Planning", IROS 2020,
// section "Stability bound"). U: parts already placed; W: the parts a candidate skeleton places,
// in skeleton order. Lower psi ranks a candidate better. Both are ranking costs, not proofs.

#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "stability/model.hpp"

namespace baustelle {

/// Options of psi_neighbors.
struct NeighborsOptions {
  /// true (default): W is a placement order, so a part of W placed earlier in the skeleton
  /// counts as placed (a member of U) for the parts of W after it; the order inside a skeleton
  /// then matters, as it does on site. false: only U counts, the paper's formula read literally
  /// (order-independent).
  bool count_earlier_new_parts = true;
};

/// psi_neighbors(W | U) = -(1/|W|) sum_{w in W} |N(w) ∩ U|: minus the mean number of placed
/// neighbours of the new parts. N(w) is the design's neighbour set of w plus its interface
/// partners; the ground counts as one placed neighbour of a ground part. 0 for empty W. Throws
/// std::invalid_argument for an index out of range, a repeated part, or a part in both U and W.
double psiNeighbors(const Design& design, std::span<const int> placed,
                    std::span<const int> new_parts, const NeighborsOptions& options = {});

class PsiWorkspace;

/// The same on a statics model with a reusable workspace (allocation-free).
double psiNeighbors(const StabilityModel& model, PsiWorkspace& ws, std::span<const int> placed,
                    std::span<const int> new_parts, const NeighborsOptions& options = {});

/// The least-squares statics of a set of parts S (what psi_statics sums).
///
/// One unknown 3-D force f_k per interface k whose bodies are both in S (or the ground), acting
/// at the interface's area centroid c_k ("midpoint"): +f_k on body1, -f_k on body0. The forces
/// are the minimum-norm solution of force balance on every part, A f = b (3 rows per part:
/// sum_k A_ik f_k = m_i g e_z, A_ik = +1 / -1 / 0 as i is body1 / body0 / not on k). It is
/// computed exactly through the dual normal equations f = A^T y, (A A^T) y = b, where A A^T is the
/// grounded graph Laplacian of S (the ground as a fixed node) times I_3: SPD when every part is
/// connected to the ground, so no Tikhonov term is needed (it would equal (A^T A + λI)^-1 A^T b).
/// Balanced in force, each part is left with a free moment
///   M_i = sum_k A_ik (c_k - com_i) x f_k,
/// the same about every point (in particular about every interface midpoint). The interfaces
/// must carry couples tau_k with A tau = -M; their minimum-norm solution (the same Laplacian,
/// same factorisation) is the moment each interface has to transmit about its midpoint, and
///   Torques(S) = sum_k |tau_k|   (N m).
/// For a chain (tower) tau_k is exactly the moment of the weight above interface k about c_k.
/// Parts with no interface path to the ground cannot be balanced: they are left out of the solve
/// and listed in `unsupported`.
struct StaticsSolution {
  std::vector<int> interfaces;   ///< model interfaces carrying a force (both bodies supported)
  std::vector<Vec3> force_W;     ///< N: f_k, force on body1 at centroid_W (world frame)
  std::vector<Vec3> couple_W;    ///< N m: tau_k, couple on body1 (world frame)
  std::vector<int> unsupported;  ///< parts of S with no interface path to the ground
  double torques = 0;            ///< N m: sum_k |tau_k|
  double psi = 0;                ///< torques / |S|
};

/// Scratch buffers for psiNeighbors/psiStatics on one model (Pinocchio-style Data): the sparse
/// pattern of the whole design's Laplacian is analysed once (AMD ordering) and only refactorised
/// numerically per query; psi_statics results are cached per W while U stays the same (the
/// planner ranks many orders of the same parts against one U).
class PsiWorkspace {
 public:
  explicit PsiWorkspace(const StabilityModel& model);
  /// Enables or disables the psi_statics cache (default on).
  void setCacheEnabled(bool enabled);
  /// psi_statics queries answered from the cache since construction.
  int cacheHits() const { return cache_hits_; }

 private:
  friend double psiNeighbors(const StabilityModel&, PsiWorkspace&, std::span<const int>,
                             std::span<const int>, const NeighborsOptions&);
  friend double psiStatics(const StabilityModel&, PsiWorkspace&, std::span<const int>,
                           std::span<const int>);
  friend StaticsSolution solveStatics(const StabilityModel&, PsiWorkspace&, std::span<const int>);

  /// Marks parts as members with a fresh epoch; throws for out-of-range or repeated indices.
  void beginSet();
  void addMember(int part, const char* what);
  bool member(int part) const { return part >= 0 && member_[part] == epoch_; }
  /// Solves the statics of the current member set; fills the per-interface buffers.
  double solveMembers(const StabilityModel& model);

  int n_ = 0;
  std::vector<std::uint32_t> member_;
  std::uint32_t epoch_ = 0;
  std::vector<int> members_;

  // Laplacian of the whole design: lower triangle, fixed pattern.
  Eigen::SparseMatrix<double> laplacian_;
  std::vector<int> diag_entry_;   ///< value index of (i, i)
  std::vector<int> iface_entry_;  ///< value index of (max, min) for part-part interfaces, else -1
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;

  std::vector<char> supported_;
  std::vector<int> queue_;
  std::vector<int> active_interfaces_;
  Eigen::MatrixXd rhs_, sol_;         ///< n x 3
  std::vector<Vec3> force_, couple_;  ///< by position in active_interfaces_

  bool cache_enabled_ = true;
  std::vector<int> cached_placed_;
  std::map<std::vector<int>, double> cache_;
  std::vector<int> key_;
  int cache_hits_ = 0;
};

/// psi_statics(U ∪ W) = Torques(U ∪ W) / |U ∪ W| (see StaticsSolution). The order of W does not
/// matter. 0 for an empty set. Throws std::invalid_argument like psiNeighbors.
double psiStatics(const StabilityModel& model, PsiWorkspace& ws, std::span<const int> placed,
                  std::span<const int> new_parts);

/// Convenience: builds the model and a workspace for one query (slow; use the overload above
/// in loops).
double psiStatics(const Design& design, std::span<const int> placed,
                  std::span<const int> new_parts);

/// The full least-squares statics of the set `parts` (forces, couples, unsupported parts).
StaticsSolution solveStatics(const StabilityModel& model, PsiWorkspace& ws,
                             std::span<const int> parts);

}  // namespace baustelle
