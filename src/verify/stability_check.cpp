#include "verify/stability_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "stability/connections.hpp"
#include "stability/model.hpp"
#include "stability/props.hpp"
#include "stability/report.hpp"

namespace baustelle::verify {

namespace {

constexpr double kHeadTolerance = 1e-3;  // m: a prop's head within this of its part's underside

/// The plan's claim of a non-negative option, or the fallback (negative: "the design's").
double claim(const nlohmann::json& options, const char* key, double fallback) {
  const auto it = options.find(key);
  return it != options.end() && it->is_number() && it->get<double>() >= 0 ? it->get<double>()
                                                                          : fallback;
}

/// Why the prop cannot stand where the file says, or "" when it can.
std::string propProblem(const Design& design, const plan::PropRecord& r, int part,
                        double max_length) {
  const Vec3 top(r.top[0], r.top[1], r.top[2]);
  if (top.z() > max_length)
    return fmt::format("{:.3f} m long, longer than the plan's prop_max_length {:g} m", top.z(),
                       max_length);
  // The head on the part's surface, on a face that faces down: per convex piece the plane it
  // is farthest outside of (the signed distance for a point near a convex polytope's face),
  // the piece it is nearest to (a non-convex part is the union of its pieces).
  const Part& p = design.parts[part];
  double worst = std::numeric_limits<double>::infinity();
  Vec3 normal = Vec3::UnitZ();
  const auto nearest = [&](const ConvexPolytope& poly) {
    double d_max = -std::numeric_limits<double>::infinity();
    Vec3 n_max = Vec3::UnitZ();
    for (int f = 0; f < static_cast<int>(poly.faces.size()); ++f) {
      const Vec3 n = p.X_WP.linear() * faceNormal(poly, f);
      const double d = n.dot(top - p.X_WP * poly.vertices[poly.faces[f][0]]);
      if (d > d_max) {
        d_max = d;
        n_max = n;
      }
    }
    if (std::abs(d_max) < std::abs(worst)) {
      worst = d_max;
      normal = n_max;
    }
  };
  if (p.pieces) {
    for (const ConvexPolytope& piece : p.pieces->pieces) nearest(piece);
  } else {
    nearest(p.geometry);
  }
  if (std::abs(worst) > kHeadTolerance)
    return fmt::format("its head is {:.1f} mm from {}'s surface", worst * 1e3, p.id);
  if (normal.z() > -0.5)
    return fmt::format("its head is not under {} (on a face that does not face down)", p.id);
  for (int q = 0; q < design.size(); ++q)
    if (verticalLineHits(design.parts[q], top.x(), top.y(), top.z()))
      return fmt::format("it passes through {}", design.parts[q].id);
  return "";
}

/// The crew's schedule the plan claims (docs/plan-format.md, `props`): at the start of subgoal i
/// the removals after subgoal i - 1, then the installations before i, one after another, each
/// `event` seconds, in the order of the props list; a prop stands from its installation's start
/// to its removal's end.
struct CrewSchedule {
  std::vector<int> events;            ///< per subgoal, the crew's events at its start
  std::vector<std::string> problems;  ///< per record, why its times are not the schedule, or ""
};

CrewSchedule crewSchedule(const PlanContext& c, double event) {
  const int n = static_cast<int>(c.subgoals.size());
  const std::vector<plan::PropRecord>& props = c.plan.props;
  CrewSchedule out{std::vector<int>(n, 0), std::vector<std::string>(props.size())};
  std::vector<int> removals(n, 0), installations(n, 0), installed(n, 0), removed(n, 0);
  for (std::size_t k = 0; k < props.size(); ++k) {
    const plan::PropRecord& r = props[k];
    if (r.installed_before < 0 || r.installed_before >= n) {
      out.problems[k] = fmt::format("installed before subgoal {}, which the plan does not have",
                                    r.installed_before);
    } else if (r.removed_after >= 0 &&
               (r.removed_after < r.installed_before || r.removed_after >= n)) {
      out.problems[k] =
          fmt::format("removed after subgoal {}, not one from its installation's {} to {}",
                      r.removed_after, r.installed_before, n - 1);
    } else {
      ++installations[r.installed_before];
      if (r.removed_after >= 0) ++removals[r.removed_after];
    }
  }
  for (int i = 0; i < n; ++i) out.events[i] = (i > 0 ? removals[i - 1] : 0) + installations[i];
  for (std::size_t k = 0; k < props.size(); ++k) {
    const plan::PropRecord& r = props[k];
    if (!out.problems[k].empty()) continue;
    const int i = r.installed_before;
    const int before = (i > 0 ? removals[i - 1] : 0) + installed[i]++;
    const double t_installed = c.subgoals[i].t_begin + before * event;
    if (std::abs(r.t_installed - t_installed) > 1e-6) {
      out.problems[k] = fmt::format(
          "t_installed {} s is not the start of its installation ({} s: subgoal {} begins at {} s, "
          "after {} crew event(s) of {} s)",
          r.t_installed, t_installed, i, c.subgoals[i].t_begin, before, event);
      continue;
    }
    if (r.removed_after < 0) continue;
    const int a = r.removed_after;
    const double t_removed = c.subgoals[a].t_end + ++removed[a] * event;
    if (std::abs(r.t_removed - t_removed) > 1e-6)
      out.problems[k] = fmt::format(
          "t_removed {} s is not the end of its removal ({} s: subgoal {} ends at {} s, then {} "
          "crew event(s) of {} s)",
          r.t_removed, t_removed, a, c.subgoals[a].t_end, removed[a], event);
  }
  return out;
}

/// The robots rest while the crew works at the start of subgoal i, for `window` seconds: the
/// time of the first sample of the subgoal at which a robot has moved before the window's end
/// (or the subgoal's end, when it ends first), nullopt when they rest.
std::optional<double> movesDuringCrewWindow(const PlanContext& c, int i, double window) {
  const PlanSubgoal& s = c.subgoals[i];
  if (window <= 0 || s.begin < 0 || s.end < 0) return std::nullopt;
  for (int m = s.begin + 1; m <= s.end && c.t[m - 1] < s.t_begin + window - 1e-6; ++m)
    for (int r = 0; r < kNumRobots; ++r)
      if ((c.q[r][m] - c.q[r][s.begin]).cwiseAbs().maxCoeff() > 1e-9) return c.t[m];
  if (c.t[s.end] < s.t_begin + window - 1e-6) return s.t_end;  // the subgoal ends first
  return std::nullopt;
}

}  // namespace

StabilityCheck checkStability(const PlanContext& c, const VerifyOptions& o) {
  StabilityCheck out;
  const nlohmann::json& claims = c.plan.header.options;
  const auto mode = claims.find("stability");
  out.props.certified = mode != claims.end() && *mode == "certify";
  EquilibriumOptions eq = connectionDefaults(c.design);
  eq.mu = o.mu >= 0 ? o.mu : claim(claims, "mu", eq.mu);
  eq.bolt_tension =
      o.bolt_tension >= 0 ? o.bolt_tension : claim(claims, "bolt_tension", eq.bolt_tension);
  eq.ground_bolt_tension = o.ground_bolt_tension >= 0
                               ? o.ground_bolt_tension
                               : claim(claims, "ground_bolt_tension", eq.ground_bolt_tension);
  const double capacity = claim(claims, "prop_capacity", PropOptions{}.capacity);
  const double max_length = claim(claims, "prop_max_length", PropOptions{}.max_length);
  const bool require = o.require_stable || out.props.certified;
  const auto add = [&](double t, const char* kind, const std::string& parts,
                       const std::string& message) {
    out.violations.push_back({t, kind, parts, message});
  };

  // The props: where they stand, when, and as supports of the LP.
  const double event = claim(claims, "prop_event_seconds", PropOptions{}.event_seconds);
  const CrewSchedule crew = crewSchedule(c, event);
  for (std::size_t i = 0; i < crew.events.size(); ++i)
    if (const auto t = movesDuringCrewWindow(c, static_cast<int>(i), crew.events[i] * event))
      add(*t, "prop", fmt::format("subgoal {}", i),
          fmt::format("the robots move at {} s, while the crew works at the start of subgoal {} "
                      "({} prop event(s) of {} s from {} s)",
                      *t, i, crew.events[i], event, c.subgoals[i].t_begin));
  std::vector<PointSupport> supports;
  for (std::size_t k = 0; k < c.plan.props.size(); ++k) {
    const plan::PropRecord& r = c.plan.props[k];
    const int part = c.design.indexOf(r.part);
    if (part < 0) {
      add(r.t_installed, "prop", r.id, fmt::format("under unknown part '{}'", r.part));
      continue;
    }
    if (const std::string why = propProblem(c.design, r, part, max_length); !why.empty())
      add(r.t_installed, "prop", fmt::format("{}, {}", r.id, r.part),
          fmt::format("prop {} cannot stand there: {}", r.id, why));
    // The collision check takes its times, this check its subgoals: they must agree.
    if (!crew.problems[k].empty())
      add(r.t_installed, "prop", r.id, fmt::format("prop {}: {}", r.id, crew.problems[k]));
    supports.push_back({static_cast<int>(k), part, Vec3(r.top[0], r.top[1], r.top[2]), capacity});
    ++out.props.installed;
    if (r.removed_after < 0) ++out.props.left_standing;
    const double end = r.removed_after < 0 ? c.t.back() : r.t_removed;
    out.props.prop_hours += std::max(0.0, end - r.t_installed) / 3600;
  }
  const auto standing = [&](int subgoal, bool after) {
    std::vector<PointSupport> s;
    for (std::size_t k = 0; k < supports.size(); ++k) {
      // During the subgoal, or after it once the crew has taken out the props it frees.
      const plan::PropRecord& r = c.plan.props[supports[k].id];
      if (r.standsDuring(subgoal) && !(after && r.removed_after == subgoal))
        s.push_back(supports[k]);
    }
    return s;
  };

  // The states in placement order (a part placed twice counts once), and after the last
  // placement of each subgoal the state the crew leaves when it has removed its props.
  const std::vector<int> order = c.placementOrder();
  const StabilityModel model = makeStabilityModel(c.design);
  // Without props, the whole order in two warm-started runs on two threads.
  std::vector<EquilibriumResult> sequence;
  if (supports.empty()) {
    std::vector<char> in(c.numParts(), 0);
    std::vector<int> unique;
    for (const int k : order)
      if (!in[c.placements[k].part]) {
        in[c.placements[k].part] = 1;
        unique.push_back(c.placements[k].part);
      }
    sequence = equilibriumSequence(model, unique, eq, 2);
  }
  EquilibriumSolver solver(model, eq);
  std::vector<char> seen(c.numParts(), 0);
  std::vector<int> parts;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const PlanPlacement& pl = c.placements[order[i]];
    if (seen[pl.part]) continue;
    seen[pl.part] = 1;
    parts.push_back(pl.part);
    const std::vector<PointSupport> during = standing(pl.subgoal, false);
    out.props.most_at_once = std::max(out.props.most_at_once, static_cast<int>(during.size()));
    const EquilibriumResult e =
        supports.empty() ? sequence[parts.size() - 1] : solver.solve(parts, {}, during);
    const std::string& id = c.design.parts[pl.part].id;
    if (!e.stands) {
      UnstableStep u;
      u.step = static_cast<int>(parts.size()) - 1;
      u.t = pl.t;
      u.part = id;
      u.objective = e.objective;
      for (const PartImbalance& b : e.unbalanced) u.unbalanced.push_back(c.design.parts[b.part].id);
      if (require) {
        std::string names;
        for (std::size_t k = 0; k < u.unbalanced.size() && k < 8; ++k)
          names += (k ? ", " : "") + u.unbalanced[k];
        if (u.unbalanced.size() > 8) names += ", ...";
        add(u.t, "unstable", id,
            fmt::format("after placing {} (step {}) the structure does not stand with the {} "
                        "prop(s) then standing (imbalance {:.3g} of the weight; falling: {})",
                        id, u.step, during.size(), u.objective, names));
      }
      out.unstable_steps.push_back(std::move(u));
    }
    // The last placement of its subgoal: the props removed after it must not be needed.
    const bool last = i + 1 == order.size() || c.placements[order[i + 1]].subgoal != pl.subgoal;
    const std::vector<PointSupport> after = standing(pl.subgoal, true);
    if (last && after.size() < during.size() && e.stands) {
      const EquilibriumResult a = solver.solve(parts, {}, after);
      if (!a.stands && require) {
        std::string removed;
        for (const plan::PropRecord& r : c.plan.props)
          if (r.removed_after == pl.subgoal) removed += (removed.empty() ? "" : ", ") + r.id;
        add(pl.t, "unstable", removed,
            fmt::format("the props {} come out after subgoal {} too early: without them the "
                        "structure does not stand (imbalance {:.3g} of the weight)",
                        removed, pl.subgoal, a.objective));
      }
    }
  }
  return out;
}

}  // namespace baustelle::verify
