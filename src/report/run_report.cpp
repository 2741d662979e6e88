#include "report/run_report.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.hpp"
#include "core/file.hpp"
#include "geometry/convex.hpp"
#include "plan/plan_io.hpp"
#include "report/design_picture.hpp"
#include "report/svg_chart.hpp"
#include "stability/props.hpp"

namespace baustelle {

namespace {

using nlohmann::json;

// Typed access to a frames document, errors naming the file and the JSON pointer.
const json& need(const json& j, const char* key, const std::string& file, const std::string& path) {
  if (!j.is_object() || !j.contains(key))
    throw InputError(file, path, fmt::format("missing key \"{}\"", key));
  return j[key];
}

double number(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_number()) throw InputError(file, path, "expected a number");
  return j.get<double>();
}

std::array<double, 7> poseArray(const json& j, const std::string& file, const std::string& path) {
  if (!j.is_array() || j.size() != 7)
    throw InputError(file, path, "expected a pose [x, y, z, qw, qx, qy, qz]");
  std::array<double, 7> p{};
  for (int i = 0; i < 7; ++i) p[i] = number(j[i], file, fmt::format("{}/{}", path, i));
  const double n = std::sqrt(p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6]);
  if (!(std::abs(n - 1) < 1e-3))
    throw InputError(file, path, "quaternion is not a unit quaternion");
  return p;
}

std::array<float, 7> toFloat(const std::array<double, 7>& p) {
  std::array<float, 7> f{};
  for (int i = 0; i < 7; ++i) f[i] = static_cast<float>(p[i]);
  return f;
}

std::string formatSeconds(double s) {
  return s < 10 ? fmt::format("{:.2f}", s) : fmt::format("{:.1f}", s);
}

std::string replaceAll(std::string text, const std::string& marker, const std::string& with) {
  for (size_t at = text.find(marker); at != std::string::npos;
       at = text.find(marker, at + with.size()))
    text.replace(at, marker.size(), with);
  return text;
}

/// The stacked bars of time per bound, bottom to top.
const std::array<BoundKind, 5> kChartBounds = {BoundKind::kStab, BoundKind::kPose, BoundKind::kSeq,
                                               BoundKind::kFull, BoundKind::kRrt};
const std::array<const char*, 5> kBoundNames = {"Logic & P_stab", "P_pose", "P_seq", "P_full",
                                                "P_RRT"};
const std::array<const char*, 5> kBoundColours = {"#8c8c8c", "#0072b2", "#56b4e9", "#e69f00",
                                                  "#d55e00"};

/// The plan's options.prop_radius (planner --prop-radius), else the planner's default.
double propRadius(const plan::Plan& plan) {
  const json& o = plan.header.options;
  const auto it = o.find("prop_radius");
  return it != o.end() && it->is_number() && it->get<double>() > 0 ? it->get<double>()
                                                                   : PropOptions{}.radius;
}

json propsJson(const plan::Plan& plan) {
  json props = json::array();
  for (const plan::PropRecord& r : plan.props) props.push_back(plan::toJson(r));
  return props;
}

}  // namespace

RunData runData(plan::Plan plan, const std::string& file) {
  RunData run;
  run.file = file;
  const json& o = plan.header.options;
  if (o.contains("psi") && o["psi"].is_string()) run.psi = o["psi"].get<std::string>();
  for (const char* key : {"n-max", "n_max", "nmax"}) {
    if (o.contains(key) && o[key].is_number_integer()) run.n_max = o[key].get<int>();
  }
  run.label = !run.psi.empty() || run.n_max >= 0
                  ? fmt::format("\u03c8={}, n_max={}", run.psi.empty() ? "?" : run.psi,
                                run.n_max >= 0 ? std::to_string(run.n_max) : "?")
                  : std::filesystem::path(file).stem().string();
  run.plan = std::move(plan);
  return run;
}

PropTimeline propTimeline(const plan::Plan& plan) {
  PropTimeline out;
  out.installed = static_cast<int>(plan.props.size());
  for (const plan::Subgoal& s : plan.subgoals) {
    const int n = static_cast<int>(
        std::count_if(plan.props.begin(), plan.props.end(),
                      [&](const plan::PropRecord& r) { return r.standsDuring(s.index); }));
    out.subgoal.push_back(s.index);
    out.standing.push_back(n);
    out.most_at_once = std::max(out.most_at_once, n);
  }
  const double t_end = !plan.trajectory.t.empty() ? plan.trajectory.t.back()
                       : !plan.subgoals.empty()   ? plan.subgoals.back().t_end
                                                  : 0.0;
  for (const plan::PropRecord& r : plan.props)
    out.prop_hours +=
        std::max(0.0, (r.removed_after < 0 ? t_end : r.t_removed) - r.t_installed) / 3600;
  return out;
}

std::string propSummary(const PropTimeline& props) {
  if (props.installed == 0) return "";
  return fmt::format("{} installed, at most {} at once, {:.2f} prop-hours", props.installed,
                     props.most_at_once, props.prop_hours);
}

const std::vector<ReferenceRow>& referenceTable() {
  // Hartmann, Oguz, Driess, Toussaint, Menges, IROS 2020, Table I.
  static const std::vector<ReferenceRow> rows = {
      {"statics", 1, 10.0, 33.4, 3.81, 0.09, 0.79, 0.83, 5.5},
      {"statics", 2, 22.3, 64.3, 2.87, 0.07, 2.54, 1.40, 6.9},
      {"statics", 3, 25.9, 77.4, 2.70, 0.07, 3.88, 1.53, 8.2},
      {"neighbors", 1, 17.9, 42.3, 0.02, 0.12, 1.03, 1.21, 2.4},
      {"neighbors", 2, 28.7, 65.1, 0.01, 0.09, 3.42, 1.71, 5.2},
      {"neighbors", 3, 29.2, 75.1, 0.01, 0.07, 3.95, 1.70, 5.7},
      {"neighbors", 4, 30.7, 80.8, 0.27, 0.07, 4.22, 1.63, 6.2},
  };
  return rows;
}

void comparisonTable(const std::vector<RunData>& runs, std::vector<std::string>& header,
                     std::vector<std::vector<std::string>>& rows) {
  // The part scale of each row: true size (1) is ours by default, the paper shrank its parts to
  // 0.8 "to avoid difficulties for the motion planning algorithm" at the final position.
  header = {"run",    "\u03c8", "n_max",          "scale", "% restarts", "% RRT", "Logic & P_stab",
            "P_pose", "P_seq",  "P_RRT & P_full", "total", "unit"};
  rows.clear();
  std::vector<const RunData*> sorted;
  for (const RunData& r : runs) sorted.push_back(&r);
  std::stable_sort(sorted.begin(), sorted.end(), [](const RunData* a, const RunData* b) {
    return std::tie(a->psi, a->n_max) < std::tie(b->psi, b->n_max);
  });
  for (const RunData* r : sorted) {
    const plan::Statistics& st = r->plan.status.statistics;
    std::vector<std::string> row = {std::filesystem::path(r->file).stem().string(),
                                    r->psi.empty() ? "\u2013" : r->psi,
                                    r->n_max >= 0 ? std::to_string(r->n_max) : "\u2013",
                                    fmt::format("{:g}", r->plan.header.site.part_scale),
                                    fmt::format("{:.1f}", st.nlp_restarted_percent),
                                    fmt::format("{:.1f}", st.rrt_percent)};
    for (double s : {st.logic_stab_seconds, st.pose_seconds, st.seq_seconds, st.rrt_full_seconds,
                     st.total_seconds})
      row.push_back(formatSeconds(s));
    row.push_back("s");
    rows.push_back(std::move(row));
  }
  for (const ReferenceRow& ref : referenceTable()) {
    rows.push_back({"ref:paper", ref.psi, std::to_string(ref.n_max), "0.8",
                    fmt::format("{:.1f}", ref.restarts_pct), fmt::format("{:.1f}", ref.rrt_pct),
                    fmt::format("{:.2f}", ref.logic_and_stab_h), fmt::format("{:.2f}", ref.pose_h),
                    fmt::format("{:.2f}", ref.seq_h), fmt::format("{:.2f}", ref.rrt_and_full_h),
                    fmt::format("{:.1f}", ref.total_h), "h"});
  }
}

namespace {

/// The props standing per subgoal, a line per run with props (none: no figure).
std::optional<Figure> propsFigure(const std::vector<RunData>& runs) {
  std::vector<ChartSeries> props;
  for (size_t k = 0; k < runs.size(); ++k) {
    if (runs[k].plan.props.empty()) continue;
    const PropTimeline t = propTimeline(runs[k].plan);
    ChartSeries s{runs[k].label,
                  {t.subgoal.begin(), t.subgoal.end()},
                  {t.standing.begin(), t.standing.end()},
                  paletteColour(static_cast<int>(k)),
                  true};
    s.markers = true;
    props.push_back(std::move(s));
  }
  if (props.empty()) return std::nullopt;
  ChartFrame frame{"Temporary props standing", "subgoal", "props"};
  frame.integer_y = true;
  return Figure{"props.svg",
                "Temporary props standing while each subgoal is executed (installed before it, "
                "not yet removed), over the subgoal index.",
                lineChartSvg(frame, props)};
}

}  // namespace

std::vector<Figure> runFigures(const std::vector<RunData>& runs,
                               const std::vector<const Design*>& designs) {
  if (designs.size() != runs.size())
    throw std::invalid_argument("runFigures: one design per run expected");
  std::vector<Figure> figures;
  const bool several = runs.size() > 1;
  auto suffix = [&](size_t k) { return several ? fmt::format("_{}", k + 1) : std::string(); };

  for (size_t k = 0; k < runs.size(); ++k) {
    const RunData& run = runs[k];
    const Design& design = *designs[k];
    std::vector<double> values(design.size(), 1.0);
    const std::vector<plan::Placement>& placements = run.plan.placements;
    const int placed = static_cast<int>(placements.size());
    for (int s = 0; s < placed; ++s) {
      const int i = design.indexOf(placements[s].part);
      if (i < 0)
        throw InputError(
            run.file, fmt::format("/placements/{}/part", s),
            fmt::format("no part \"{}\" in design {}", placements[s].part, design.name));
      values[i] = placed > 1 ? static_cast<double>(s) / (placed - 1) : 0.0;
    }
    DesignPictureOptions options;
    options.part_values = values;
    options.width = several ? 1000 : 1400;
    options.title =
        fmt::format("{}: placement order ({} of {} parts)", run.label, placed, design.size());
    figures.push_back(
        {"sequence" + suffix(k) + ".svg",
         fmt::format("{}: placement order, dark (first) to light (last), in plan "
                     "and oblique view{}.",
                     run.label, placed < design.size() ? "; unplaced parts are lightest" : ""),
         designSvg(design, options)});
  }

  // n_h over the run, and cumulative time over parts placed.
  std::vector<ChartSeries> horizon, cumulative;
  for (size_t k = 0; k < runs.size(); ++k) {
    const RunData& run = runs[k];
    ChartSeries h{run.label, {}, {}, paletteColour(static_cast<int>(k)), true};
    ChartSeries c{run.label, {0}, {0}, paletteColour(static_cast<int>(k)), false};
    double placed = 0, seconds = 0;
    for (const plan::Subgoal& s : run.plan.subgoals) {
      h.x.push_back(placed);
      h.y.push_back(s.n_h);
      placed += static_cast<double>(s.parts.size());
      seconds += s.total_seconds;
      c.x.push_back(placed);
      c.y.push_back(seconds);
    }
    if (!run.plan.subgoals.empty()) {
      h.x.push_back(placed);
      h.y.push_back(run.plan.subgoals.back().n_h);
    }
    horizon.push_back(std::move(h));
    cumulative.push_back(std::move(c));
  }
  ChartFrame horizon_frame{"Horizon n_h over the run", "parts placed", "n_h"};
  horizon_frame.integer_y = true;
  figures.push_back({"horizon.svg",
                     "Horizon n_h of each committed subgoal over the run (parts placed before it).",
                     lineChartSvg(horizon_frame, horizon)});
  if (std::optional<Figure> props = propsFigure(runs)) figures.push_back(std::move(*props));
  figures.push_back({"cumulative_time.svg",
                     "Cumulative planning time (wall clock) over parts placed.",
                     lineChartSvg({"Cumulative planning time", "parts placed", "s"}, cumulative)});

  for (size_t k = 0; k < runs.size(); ++k) {
    std::vector<std::vector<double>> bars;
    for (const plan::Subgoal& s : runs[k].plan.subgoals) {
      std::vector<double>& bar = bars.emplace_back();
      for (const BoundKind b : kChartBounds) bar.push_back(s.secondsOf(b));
    }
    figures.push_back(
        {"bound_time" + suffix(k) + ".svg",
         fmt::format("{}: time per bound for each subgoal, stacked (wall clock).", runs[k].label),
         stackedBarChartSvg({fmt::format("{}: time per bound", runs[k].label), "subgoal", "s"},
                            {kBoundNames.begin(), kBoundNames.end()},
                            {kBoundColours.begin(), kBoundColours.end()}, bars)});
  }

  std::vector<std::string> groups;
  std::vector<std::vector<double>> shares;
  for (const RunData& r : runs) {
    groups.push_back(r.label);
    shares.push_back(
        {r.plan.status.statistics.nlp_restarted_percent, r.plan.status.statistics.rrt_percent});
  }
  ChartFrame share_frame{"Restarts and RRT use", "", "%"};
  share_frame.width = std::max(640, 160 * static_cast<int>(runs.size()) + 120);
  figures.push_back({"shares.svg",
                     "Share of P_pose/P_seq instances that needed a restart, and of committed "
                     "subgoals whose path came from P_RRT.",
                     groupedBarChartSvg(share_frame, groups,
                                        {"% restarts (P_pose, P_seq)", "% RRT (motion problems)"},
                                        {"#0072b2", "#d55e00"}, shares)});

  figures.push_back({"table.svg",
                     "Time usage: these runs (s) and the reference paper's Table I (grey, hours, "
                     "376-part BUGA pavilion on one Xeon core).",
                     comparisonTableSvg(runs)});
  return figures;
}

std::string comparisonTableSvg(const std::vector<RunData>& runs) {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  comparisonTable(runs, header, rows);
  return tableSvg("Time usage per run and reference", header, rows);
}

Replay replayFromFrames(const json& frames, const std::string& file) {
  if (!frames.is_object() || frames.value("format", "") != "baustelle-frames")
    throw InputError(file, "/format", "not a frames export (format is not \"baustelle-frames\")");
  Replay r;
  const json& shapes = need(frames, "shapes", file, "");
  if (!shapes.is_array()) throw InputError(file, "/shapes", "expected an array");
  // The props are left out: the viewer draws them from the plan's records, while they stand
  // (viewer/src/props.ts). slot[i]: shape i's index in the replay, -1 for a prop.
  std::vector<int> slot(shapes.size(), -1);
  r.shapes = json::array();
  for (size_t i = 0; i < shapes.size(); ++i) {
    const json& s = shapes[i];
    const std::string path = fmt::format("/shapes/{}", i);
    if (!need(s, "owner", file, path).is_string() || !need(s, "type", file, path).is_string())
      throw InputError(file, path, "owner and type must be strings");
    if (s["owner"].get<std::string>().rfind("prop:", 0) == 0) continue;
    slot[i] = static_cast<int>(r.shapes.size());
    r.shapes.push_back(s);
  }
  const size_t n = r.shapes.size();
  const json& samples = need(frames, "samples", file, "");
  if (!samples.is_array() || samples.empty())
    throw InputError(file, "/samples", "expected a non-empty array");
  r.keys.assign(n, {});
  std::vector<std::array<float, 7>> current(n);
  std::vector<char> seen(n, 0);
  for (size_t k = 0; k < samples.size(); ++k) {
    const std::string path = fmt::format("/samples/{}", k);
    const double t = number(need(samples[k], "t", file, path), file, path + "/t");
    if (!r.times.empty() && !(t > r.times.back()))
      throw InputError(file, path + "/t", "sample times must increase strictly");
    r.times.push_back(t);
    const json& poses = need(samples[k], "poses", file, path);
    if (!poses.is_array() || poses.size() != shapes.size())
      throw InputError(file, path + "/poses",
                       fmt::format("expected {} poses (one per shape)", shapes.size()));
    const int ki = static_cast<int>(k);
    for (size_t f = 0; f < shapes.size(); ++f) {
      if (poses[f].is_null() || slot[f] < 0) continue;
      const size_t i = static_cast<size_t>(slot[f]);
      const std::array<float, 7> p =
          toFloat(poseArray(poses[f], file, fmt::format("{}/poses/{}", path, f)));
      auto& keys = r.keys[i];
      if (!seen[i]) {
        seen[i] = 1;
        keys.emplace_back(ki, p);
      } else if (p != current[i]) {
        // Close the constant stretch so that interpolation does not start moving early.
        if (keys.back().first != ki - 1) keys.emplace_back(ki - 1, current[i]);
        keys.emplace_back(ki, p);
      }
      current[i] = p;
    }
  }
  for (size_t f = 0; f < shapes.size(); ++f) {
    if (slot[f] >= 0 && !seen[slot[f]])
      throw InputError(file, fmt::format("/shapes/{}", f), "shape has no pose in any sample");
  }
  return r;
}

Replay replayFromPlan(const plan::Plan& plan, const std::string& file, const Design& design) {
  const int n = design.size();
  const double scale = plan.header.site.part_scale;
  auto partOf = [&](const std::string& id, const std::string& where) {
    const int i = design.indexOf(id);
    if (i < 0) throw InputError(file, where, "no such part in the design");
    return i;
  };
  std::vector<std::array<double, 7>> stock(n);
  for (int i = 0; i < n; ++i) stock[i] = plan::toRecord(design.parts[i].X_WP);
  const std::vector<plan::StockRecord>& st = plan.header.site.stock;
  for (size_t k = 0; k < st.size(); ++k)
    stock[partOf(st[k].part, fmt::format("/site/stock/{}/part", k))] = st[k].X_WP;
  std::vector<double> pick(n, -1), place(n, -1);
  for (size_t k = 0; k < plan.grasps.size(); ++k) {
    const int i = partOf(plan.grasps[k].part, fmt::format("/grasps/{}/part", k));
    const double t = plan.grasps[k].t_begin;
    if (pick[i] < 0 || t < pick[i]) pick[i] = t;
  }
  for (size_t k = 0; k < plan.placements.size(); ++k)
    place[partOf(plan.placements[k].part, fmt::format("/placements/{}/part", k))] =
        plan.placements[k].t;
  // Key times per part, then one shared grid.
  constexpr int kSlices = 12;
  std::vector<std::vector<std::pair<double, std::array<double, 7>>>> timed(n);
  std::vector<double> grid = {0};
  for (int i = 0; i < n; ++i) {
    const std::array<double, 7> target = plan::toRecord(design.parts[i].X_WP);
    timed[i].push_back({0, stock[i]});
    if (place[i] < 0) continue;
    const double t0 = pick[i] >= 0 && pick[i] < place[i] ? pick[i] : std::max(0.0, place[i] - 1);
    const Vec3 a(stock[i][0], stock[i][1], stock[i][2]), b(target[0], target[1], target[2]);
    const Quat qa(stock[i][3], stock[i][4], stock[i][5], stock[i][6]);
    const Quat qb(target[3], target[4], target[5], target[6]);
    const double lift = 0.3 * (b - a).norm() + 1.0;
    for (int s = 0; s <= kSlices; ++s) {
      const double f = static_cast<double>(s) / kSlices;
      const Vec3 p = a + f * (b - a) + Vec3(0, 0, 4 * lift * f * (1 - f));
      const Quat q = qa.slerp(f, qb);
      timed[i].push_back(
          {t0 + f * (place[i] - t0), {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()}});
    }
  }
  for (const auto& keys : timed)
    for (const auto& [t, p] : keys) grid.push_back(t);
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
  Replay r;
  r.times = grid;
  r.shapes = json::array();
  r.keys.resize(n);
  for (int i = 0; i < n; ++i) {
    const Part& part = design.parts[i];
    const Vec3 c = volumeCentroid(part.geometry);
    json vertices = json::array();
    for (const Vec3& v : part.geometry.vertices) {
      const Vec3 w = c + scale * (v - c);
      vertices.push_back({w.x(), w.y(), w.z()});
    }
    json shape = {{"name", part.id},
                  {"owner", "part:" + part.id},
                  {"type", part.pieces ? "mesh" : "convex"},
                  {"vertices", vertices}};
    if (part.pieces) shape["faces"] = part.geometry.faces;  // drawn as it is, not as its hull
    r.shapes.push_back(std::move(shape));
    for (const auto& [t, p] : timed[i]) {
      const int k = static_cast<int>(std::lower_bound(grid.begin(), grid.end(), t) - grid.begin());
      if (!r.keys[i].empty() && r.keys[i].back().first == k) continue;
      r.keys[i].emplace_back(k, toFloat(p));
    }
  }
  return r;
}

json viewerData(const RunData& run, const Design& design, const Replay& replay,
                const std::vector<std::optional<bool>>& stable) {
  std::vector<int32_t> key_sample;
  std::vector<float> key_pose;
  std::vector<int> begin = {0};
  for (const auto& keys : replay.keys) {
    for (const auto& [k, p] : keys) {
      key_sample.push_back(k);
      key_pose.insert(key_pose.end(), p.begin(), p.end());
    }
    begin.push_back(static_cast<int>(key_sample.size()));
  }
  std::map<std::string, int> shape_of_part;
  for (size_t s = 0; s < replay.shapes.size(); ++s) {
    const std::string owner = replay.shapes[s].value("owner", "");
    if (owner.rfind("part:", 0) == 0) shape_of_part[owner.substr(5)] = static_cast<int>(s);
  }
  std::map<int, const plan::Subgoal*> subgoal;
  for (const plan::Subgoal& s : run.plan.subgoals) subgoal[s.index] = &s;
  const std::vector<plan::Placement>& placements = run.plan.placements;
  std::map<std::string, int> step_of;
  for (size_t s = 0; s < placements.size(); ++s) step_of[placements[s].part] = static_cast<int>(s);

  json parts = json::array();
  for (const Part& part : design.parts) {
    json p = {{"id", part.id},      {"step", -1},       {"t", nullptr},
              {"subgoal", nullptr}, {"n_h", nullptr},   {"psi", nullptr},
              {"stable", nullptr},  {"bound", nullptr}, {"ground", part.ground}};
    const auto shape = shape_of_part.find(part.id);
    p["shape"] = shape == shape_of_part.end() ? -1 : shape->second;
    p["target"] = plan::toRecord(part.X_WP);
    const auto step = step_of.find(part.id);
    if (step != step_of.end()) {
      const int s = step->second;
      p["step"] = s;
      p["t"] = placements[s].t;
      const auto g = subgoal.find(placements[s].subgoal);
      if (g != subgoal.end()) {
        p["subgoal"] = g->first;
        p["n_h"] = g->second->n_h;
        p["psi"] = g->second->psi;
        p["bound"] = boundName(g->second->bound_used);
      }
      if (s < static_cast<int>(stable.size()) && stable[s]) p["stable"] = *stable[s];
      json standing = json::array();
      for (const plan::PropRecord& r : run.plan.props)
        if (r.standsDuring(placements[s].subgoal)) standing.push_back(r.id);
      p["props"] = std::move(standing);
    }
    parts.push_back(std::move(p));
  }
  json subgoals = json::array();
  for (const plan::Subgoal& s : run.plan.subgoals) {
    subgoals.push_back({{"index", s.index},
                        {"n_h", s.n_h},
                        {"parts", s.parts},
                        {"t_begin", s.t_begin},
                        {"t_end", s.t_end},
                        {"bound_used", boundName(s.bound_used)},
                        {"psi", s.psi}});
  }
  return {{"format", "baustelle-viewer-data"},
          {"version", 1},
          {"title", run.label},
          {"design", design.name},
          {"psi", run.psi},
          {"shapes", replay.shapes},
          {"times", base64(replay.times.data(), replay.times.size() * sizeof(double))},
          {"track_begin", begin},
          {"key_sample", base64(key_sample.data(), key_sample.size() * sizeof(int32_t))},
          {"key_pose", base64(key_pose.data(), key_pose.size() * sizeof(float))},
          {"parts", parts},
          {"subgoals", subgoals},
          {"props", propsJson(run.plan)},
          {"prop_radius", propRadius(run.plan)}};
}

void writeReport(const std::string& out_dir, const std::string& template_html,
                 const ReportPage& page, const json& viewer_data) {
  for (const char* marker : {"<!--BAUSTELLE_TITLE-->", "<!--BAUSTELLE_FIGURES-->"}) {
    if (template_html.find(marker) == std::string::npos)
      throw InputError("viewer template", "", fmt::format("lacks the marker {}", marker));
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw InputError(out_dir, "", fmt::format("cannot create the folder: {}", ec.message()));
  const std::filesystem::path dir(out_dir);

  std::string body;
  auto figureHtml = [](const Figure& f) {
    return fmt::format(
        "<figure id=\"fig-{}\">\n{}<figcaption>{} <a href=\"{}\">{}</a></figcaption>\n</figure>\n",
        std::filesystem::path(f.file).stem().string(), f.svg, escapeXmlText(f.caption), f.file,
        f.file);
  };
  auto section = [&](const std::string& title, const std::string& prefix, bool side) {
    std::string inner;
    for (const Figure& f : page.figures) {
      if (f.file.rfind(prefix, 0) == 0) inner += figureHtml(f);
    }
    if (inner.empty()) return;
    body += fmt::format("<section>\n<h2>{}</h2>\n{}{}{}</section>\n", title,
                        side ? "<div class=\"side\">\n" : "", inner, side ? "</div>\n" : "");
  };
  section("Placement order", "sequence", true);
  section("Horizon over the run", "horizon", false);
  section("Temporary props", "props", false);
  section("Time per bound", "bound_time", false);
  section("Cumulative time", "cumulative_time", false);
  section("Restarts and RRT", "shares", false);
  std::string table = "<table class=\"stats\" id=\"comparison\">\n<tr>";
  for (const std::string& h : page.table_header) table += "<th>" + escapeXmlText(h) + "</th>";
  table += "</tr>\n";
  for (const auto& row : page.table_rows) {
    const bool ref = !row.empty() && row[0].rfind("ref:", 0) == 0;
    table += ref ? "<tr class=\"ref\">" : "<tr>";
    for (const std::string& c : row)
      table += "<td>" + escapeXmlText(c.rfind("ref:", 0) == 0 ? c.substr(4) : c) + "</td>";
    table += "</tr>\n";
  }
  table += "</table>\n";
  body += fmt::format(
      "<section>\n<h2>Time usage, compared with the reference paper</h2>\n{}<p class=\"sub\">Rows "
      "\u03c8 \u00d7 n_max. Ours: wall-clock seconds on this machine; paper (grey): hours on one "
      "Xeon Gold 6148 core, 376-part BUGA pavilion, mean over seeds (Hartmann et al., IROS 2020, "
      "Table I). Also as <a href=\"table.svg\">table.svg</a>.</p>\n</section>\n",
      table);

  std::string html = template_html;
  html = replaceAll(html, "<!--BAUSTELLE_TITLE-->", escapeXmlText(page.title));
  std::string subtitle = escapeXmlText(page.subtitle);
  if (!page.note.empty()) subtitle += " <b>" + escapeXmlText(page.note) + "</b>";
  html = replaceAll(html, "<!--BAUSTELLE_SUBTITLE-->", subtitle);
  html = replaceAll(html, "<!--BAUSTELLE_FIGURES-->", body);

  for (const Figure& f : page.figures) writeFileAtomically((dir / f.file).string(), f.svg);
  writeFileAtomically((dir / "data.js").string(),
                      "window.BAUSTELLE_REPORT = " + viewer_data.dump() + ";\n");
  writeFileAtomically((dir / "index.html").string(), html);
}

std::string findViewerTemplate() {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("BAUSTELLE_VIEWER"); env && *env) {
    const std::filesystem::path p(env);
    candidates.push_back(std::filesystem::is_directory(p) ? p / "index.html" : p);
  } else {
#ifdef BAUSTELLE_VIEWER_FILE
    candidates.emplace_back(BAUSTELLE_VIEWER_FILE);
#endif
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back(exe.parent_path().parent_path() / "viewer" / "index.html");
  }
  std::string looked;
  for (const auto& c : candidates) {
    if (std::filesystem::is_regular_file(c)) return c.string();
    looked += (looked.empty() ? "" : ", ") + c.string();
  }
  throw InputError("viewer", "",
                   fmt::format("no viewer bundle (looked at {}); build it with "
                               "scripts/build-viewer.sh or set BAUSTELLE_VIEWER",
                               looked.empty() ? "$BAUSTELLE_VIEWER" : looked));
}

std::string base64(const void* data, size_t n) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (b[i] << 16) | (b[i + 1] << 8) | b[i + 2];
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < n) {
    const unsigned v = (b[i] << 16) | (i + 1 < n ? b[i + 1] << 8 : 0);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < n ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace baustelle
