#include "stability/bound.hpp"

namespace baustelle {

std::optional<PsiKind> parsePsiKind(std::string_view name) {
  if (name == "none") return PsiKind::kNone;
  if (name == "neighbors" || name == "neighbours") return PsiKind::kNeighbors;
  if (name == "statics") return PsiKind::kStatics;
  if (name == "equilibrium") return PsiKind::kEquilibrium;
  return std::nullopt;
}

std::string_view toString(PsiKind kind) {
  switch (kind) {
    case PsiKind::kNone:
      return "none";
    case PsiKind::kNeighbors:
      return "neighbors";
    case PsiKind::kStatics:
      return "statics";
    case PsiKind::kEquilibrium:
      return "equilibrium";
  }
  return "none";
}

StabilityBound::StabilityBound(const StabilityModel& model, PsiKind kind,
                               NeighborsOptions neighbors, EquilibriumOptions equilibrium)
    : model_(model),
      kind_(kind),
      neighbors_(neighbors),
      ws_(model),
      solver_(model, std::move(equilibrium)) {}

double StabilityBound::evaluate(std::span<const int> placed, std::span<const int> new_parts) {
  switch (kind_) {
    case PsiKind::kNone:
      return 0.0;
    case PsiKind::kNeighbors:
      return psiNeighbors(model_, ws_, placed, new_parts, neighbors_);
    case PsiKind::kStatics:
      return psiStatics(model_, ws_, placed, new_parts);
    case PsiKind::kEquilibrium:
      return psiEquilibrium(solver_, placed, new_parts);
  }
  return 0.0;
}

}  // namespace baustelle
