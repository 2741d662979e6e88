#pragma once
// Per-state stability reports for the CLI (`baustelle stability`) and the plan verifier: does a
// state stand (equilibrium LP), which parts would fall and by how much, and the two psi costs.

#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "stability/equilibrium.hpp"
#include "stability/psi.hpp"

namespace baustelle {

/// The stability of one construction state.
struct StateReport {
  int step = -1;           ///< position in the placement order (0-based); -1 for a single state
  int added = -1;          ///< part placed at this step (-1 for a single state)
  std::vector<int> parts;  ///< present parts
  std::vector<int> fixed;  ///< held parts
  EquilibriumResult equilibrium;
  /// psi_neighbors of the added part against the parts before it (0 for a single state).
  double psi_neighbors = 0;
  double psi_statics = 0;        ///< psi_statics of the state (N m per part)
  std::vector<int> unsupported;  ///< parts with no interface path to the ground
};

/// The report of one state (parts present, fixed subset).
StateReport reportState(const StabilityModel& model, EquilibriumSolver& solver, PsiWorkspace& ws,
                        std::span<const int> parts, std::span<const int> fixed = {});

/// The report of every prefix of a placement order: state j holds order[0..j], each part
/// released once placed (nothing fixed). Warm-starts the LP along the order.
std::vector<StateReport> reportSequence(const StabilityModel& model, std::span<const int> order,
                                        const EquilibriumOptions& options = {});

/// The equilibrium of every prefix of a placement order (state j holds order[0..j], nothing
/// fixed), the order cut into `runs` consecutive runs solved on their own threads, each warm-
/// started along its run from a cold first state. A prefix's cost grows with its size, so the
/// cuts fall where the runs' summed squared sizes are about equal. The result depends on `runs`
/// (a warm start may end at another optimal vertex: same objective, other props), never on the
/// machine.
std::vector<EquilibriumResult> equilibriumSequence(const StabilityModel& model,
                                                   std::span<const int> order,
                                                   const EquilibriumOptions& options = {},
                                                   int runs = 2);

/// True when every state stands.
bool allStand(std::span<const StateReport> reports);

/// JSON of one state: {"step", "added", "parts": [ids], "fixed": [ids], "stands", "objective",
/// "unbalanced": [{"part", "fraction", "prop_force_N": [x,y,z], "prop_moment_Nm": [..],
/// "excess_tension_N"}], "psi_neighbors", "psi_statics", "unsupported": [ids],
/// "lp": {"rows", "columns", "iterations", "seconds", "warm_started", "solved"}}.
nlohmann::json toJson(const StabilityModel& model, const StateReport& report);

/// JSON of a run: {"options": {...}, "all_stand", "first_failure" (step or null), "states": [...]}.
nlohmann::json toJson(const StabilityModel& model, std::span<const StateReport> reports,
                      const EquilibriumOptions& options);

/// One human-readable line per state, plus one indented line per unbalanced part.
std::string toText(const StabilityModel& model, const StateReport& report);

}  // namespace baustelle
