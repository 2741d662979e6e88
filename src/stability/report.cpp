#include "stability/report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include <fmt/format.h>

namespace baustelle {
namespace {

nlohmann::json idList(const StabilityModel& model, std::span<const int> parts) {
  nlohmann::json ids = nlohmann::json::array();
  for (int p : parts) ids.push_back(model.ids[p]);
  return ids;
}

nlohmann::json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

StateReport reportState(const StabilityModel& model, EquilibriumSolver& solver, PsiWorkspace& ws,
                        std::span<const int> parts, std::span<const int> fixed) {
  StateReport r;
  r.parts.assign(parts.begin(), parts.end());
  r.fixed.assign(fixed.begin(), fixed.end());
  r.equilibrium = solver.solve(parts, fixed);
  const StaticsSolution statics = solveStatics(model, ws, parts);
  r.psi_statics = statics.psi;
  r.unsupported = statics.unsupported;
  return r;
}

std::vector<StateReport> reportSequence(const StabilityModel& model, std::span<const int> order,
                                        const EquilibriumOptions& options) {
  EquilibriumSolver solver(model, options);
  PsiWorkspace ws(model);
  std::vector<StateReport> reports;
  reports.reserve(order.size());
  for (size_t j = 0; j < order.size(); ++j) {
    const std::span<const int> state = order.first(j + 1);
    StateReport r = reportState(model, solver, ws, state);
    r.step = static_cast<int>(j);
    r.added = order[j];
    r.psi_neighbors = psiNeighbors(model, ws, order.first(j), order.subspan(j, 1));
    reports.push_back(std::move(r));
  }
  return reports;
}

std::vector<EquilibriumResult> equilibriumSequence(const StabilityModel& model,
                                                   std::span<const int> order,
                                                   const EquilibriumOptions& options, int runs) {
  // Refused here, not inside the runs' threads (an exception there would end the process).
  validate(options, static_cast<int>(model.interfaces.size()));
  const int n = static_cast<int>(order.size());
  runs = std::clamp(runs, 1, std::max(n, 1));
  std::vector<int> cut(runs + 1, n);
  for (int k = 0; k < runs; ++k)
    cut[k] = static_cast<int>(std::lround(n * std::cbrt(static_cast<double>(k) / runs)));
  std::vector<EquilibriumResult> out(n);
  // Every run stays on the warm simplex: its first state (cold) by the dual simplex, as a
  // barrier solve leaves no basis and every state after it would be solved cold too.
  EquilibriumOptions chain = options;
  chain.barrier_min_rows = std::numeric_limits<int>::max();
  const auto run = [&](int k) {
    EquilibriumSolver solver(model, chain);
    for (int j = cut[k]; j < cut[k + 1]; ++j) out[j] = solver.solve(order.first(j + 1));
  };
  std::vector<std::thread> threads;
  for (int k = 1; k < runs; ++k) threads.emplace_back(run, k);
  run(0);
  for (std::thread& t : threads) t.join();
  return out;
}

bool allStand(std::span<const StateReport> reports) {
  for (const StateReport& r : reports) {
    if (!r.equilibrium.stands) return false;
  }
  return true;
}

nlohmann::json toJson(const StabilityModel& model, const StateReport& r) {
  const EquilibriumResult& e = r.equilibrium;
  nlohmann::json j;
  j["step"] = r.step;
  j["added"] = r.added >= 0 ? nlohmann::json(model.ids[r.added]) : nlohmann::json(nullptr);
  j["parts"] = idList(model, r.parts);
  j["fixed"] = idList(model, r.fixed);
  j["stands"] = e.stands;
  j["objective"] = e.objective;
  nlohmann::json unbalanced = nlohmann::json::array();
  for (const PartImbalance& p : e.unbalanced) {
    unbalanced.push_back({{"part", model.ids[p.part]},
                          {"fraction", p.fraction},
                          {"prop_force_N", vec(p.prop_force_W)},
                          {"prop_moment_Nm", vec(p.prop_moment_W)},
                          {"excess_tension_N", p.excess_tension}});
  }
  j["unbalanced"] = std::move(unbalanced);
  j["psi_neighbors"] = r.psi_neighbors;
  j["psi_statics"] = r.psi_statics;
  j["unsupported"] = idList(model, r.unsupported);
  j["lp"] = {{"rows", e.rows},
             {"columns", e.columns},
             {"free_parts", e.free_parts},
             {"iterations", e.iterations},
             {"seconds", e.seconds},
             {"warm_started", e.warm_started},
             {"solved", e.solved}};
  return j;
}

nlohmann::json toJson(const StabilityModel& model, std::span<const StateReport> reports,
                      const EquilibriumOptions& o) {
  nlohmann::json j;
  j["options"] = {{"mu", o.mu},
                  {"friction_sides", o.friction_sides},
                  {"bolt_tension_N", o.bolt_tension},
                  {"ground_bolt_tension_N", o.ground_bolt_tension},
                  {"lateral_fraction", o.lateral_fraction},
                  {"lateral_direction", vec(o.lateral_direction)},
                  {"measure", o.measure == ImbalanceMeasure::kProps ? "props" : "excess_tension"},
                  {"tolerance", o.tolerance}};
  // Interfaces whose friction or bolts the design's connections set instead (design.hpp).
  j["options"]["design_connection_interfaces"] =
      std::count_if(model.interfaces.begin(), model.interfaces.end(),
                    [](const ContactInterface& c) { return c.mu >= 0 || c.tension >= 0; });
  j["all_stand"] = allStand(reports);
  j["first_failure"] = nullptr;
  for (const StateReport& r : reports) {
    if (!r.equilibrium.stands) {
      j["first_failure"] = r.step;
      break;
    }
  }
  nlohmann::json states = nlohmann::json::array();
  for (const StateReport& r : reports) states.push_back(toJson(model, r));
  j["states"] = std::move(states);
  return j;
}

std::string toText(const StabilityModel& model, const StateReport& r) {
  const EquilibriumResult& e = r.equilibrium;
  std::string s = r.step >= 0 ? fmt::format("step {} (+{}): ", r.step, model.ids[r.added])
                              : std::string("state: ");
  if (!e.solved) {
    s += "LP FAILED (numerical trouble)";
  } else if (e.stands) {
    s += "stands";
  } else {
    s += fmt::format("does NOT stand: {:.3g} of the load needs props", e.objective);
  }
  s += fmt::format(" [{} parts, {} free, {} fixed; psi_statics {:.4g} N m", r.parts.size(),
                   e.free_parts, r.fixed.size(), r.psi_statics);
  if (r.step >= 0) s += fmt::format(", psi_neighbors {:g}", r.psi_neighbors);
  s += fmt::format("; LP {}x{}, {} it, {:.1f} ms{}]\n", e.rows, e.columns, e.iterations,
                   1e3 * e.seconds, e.warm_started ? " warm" : "");
  for (const PartImbalance& p : e.unbalanced) {
    s += fmt::format("    {} falls: {:.3g} x its weight (prop {:.4g} N, {:.4g} N m",
                     model.ids[p.part], p.fraction, p.prop_force_W.norm(), p.prop_moment_W.norm());
    if (p.excess_tension > 0) s += fmt::format(", excess tension {:.4g} N", p.excess_tension);
    s += ")\n";
  }
  if (!r.unsupported.empty()) {
    s += "    unsupported (no contact path to the ground):";
    for (int p : r.unsupported) s += " " + model.ids[p];
    s += "\n";
  }
  return s;
}

}  // namespace baustelle
