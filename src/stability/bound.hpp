#pragma once
// The stability bound P_stab behind one interface (DESIGN.md 4-6): the planner asks for psi of
// a candidate skeleton without knowing which cost is configured.

#include <optional>
#include <span>
#include <string_view>

#include "stability/equilibrium.hpp"
#include "stability/psi.hpp"

namespace baustelle {

/// Which stability cost ranks the candidates.
enum class PsiKind {
  kNone,         ///< 0 for every candidate (the baseline "one connection" ordering)
  kNeighbors,    ///< psiNeighbors
  kStatics,      ///< psiStatics
  kEquilibrium,  ///< psiEquilibrium (the LP; slowest, exact "stands" verdicts)
};

/// "none", "neighbors", "statics", "equilibrium" (also "neighbours"); nullopt otherwise.
std::optional<PsiKind> parsePsiKind(std::string_view name);
std::string_view toString(PsiKind kind);

/// psi of candidate skeletons for one design: owns the psi workspace and the LP solver (with
/// its checkpoint of U), so repeated queries are allocation-light and warm-started.
class StabilityBound {
 public:
  StabilityBound(const StabilityModel& model, PsiKind kind, NeighborsOptions neighbors = {},
                 EquilibriumOptions equilibrium = {});
  /// psi(W | U) of the configured kind; lower is better. U: placed parts; W: the skeleton's new
  /// parts in placement order.
  double evaluate(std::span<const int> placed, std::span<const int> new_parts);
  PsiKind kind() const { return kind_; }

 private:
  const StabilityModel& model_;
  PsiKind kind_;
  NeighborsOptions neighbors_;
  PsiWorkspace ws_;
  EquilibriumSolver solver_;
};

}  // namespace baustelle
