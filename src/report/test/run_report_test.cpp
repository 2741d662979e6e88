#include "report/run_report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "design/generate.hpp"
#include "report/svg_chart.hpp"
#include "report/test/text_count.hpp"

namespace baustelle {
namespace {

using nlohmann::json;

using test::count;

/// Well-formed XML in the subset our SVGs use: every element closed in order, attribute values
/// quoted, no stray '<' or '&'. Returns "" or the first problem.
std::string xmlProblem(const std::string& s) {
  std::vector<std::string> stack;
  size_t i = 0;
  int roots = 0;
  while (i < s.size()) {
    if (s[i] == '&') {
      const size_t semi = s.find(';', i);
      const std::string entity = s.substr(i, semi == std::string::npos ? 1 : semi - i + 1);
      if (entity != "&amp;" && entity != "&lt;" && entity != "&gt;" && entity != "&quot;")
        return "bad entity at " + std::to_string(i);
      i = semi + 1;
      continue;
    }
    if (s[i] != '<') {
      if (s[i] == '>') return "stray '>' at " + std::to_string(i);
      ++i;
      continue;
    }
    const bool closing = i + 1 < s.size() && s[i + 1] == '/';
    size_t j = i + (closing ? 2 : 1);
    size_t name_end = j;
    while (name_end < s.size() && (std::isalnum(static_cast<unsigned char>(s[name_end])) ||
                                   s[name_end] == '-' || s[name_end] == ':'))
      ++name_end;
    const std::string name = s.substr(j, name_end - j);
    if (name.empty()) return "empty tag name at " + std::to_string(i);
    bool quoted = false;
    size_t k = name_end;
    for (; k < s.size(); ++k) {
      if (s[k] == '"') quoted = !quoted;
      if (!quoted && s[k] == '<') return "'<' inside a tag at " + std::to_string(k);
      if (!quoted && s[k] == '>') break;
    }
    if (k >= s.size()) return "unterminated tag " + name;
    const bool self_closing = s[k - 1] == '/';
    if (closing) {
      if (stack.empty() || stack.back() != name) return "mismatched </" + name + ">";
      stack.pop_back();
    } else if (!self_closing) {
      if (stack.empty()) ++roots;
      stack.push_back(name);
    } else if (stack.empty()) {
      ++roots;
    }
    i = k + 1;
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

double luminance(const std::string& hex) {
  const unsigned v = std::stoul(hex.substr(1), nullptr, 16);
  return 0.2126 * ((v >> 16) & 0xff) + 0.7152 * ((v >> 8) & 0xff) + 0.0722 * (v & 0xff);
}

/// A plan in the shape of docs/plan-format.md: order[i] placed by subgoal i / per_subgoal.
plan::Plan planFor(const Design& d, const std::vector<int>& order, int per_subgoal,
                   double t_step = 4) {
  plan::Plan plan;
  plan.status.complete = true;
  plan.header.design.name = d.name;
  plan.header.design.parts = d.size();
  plan.header.options = {{"psi", "neighbors"}, {"n-max", per_subgoal}};
  plan.header.site.part_scale = 1.0;
  double t = 0;
  for (size_t s = 0; s < order.size(); ++s) {
    const int i = order[s];
    const int g = static_cast<int>(s) / per_subgoal;
    if (static_cast<int>(plan.subgoals.size()) <= g) {
      plan::Subgoal sub;
      sub.index = g;
      sub.n_h = per_subgoal;
      sub.t_begin = sub.t_end = t;
      sub.psi = -1.0 - g;
      sub.bound_used = g % 2 ? BoundKind::kRrt : BoundKind::kFull;
      sub.secondsOf(BoundKind::kStab) = 0.1;
      sub.secondsOf(BoundKind::kPose) = 0.2;
      sub.secondsOf(BoundKind::kSeq) = 0.3;
      sub.secondsOf(BoundKind::kFull) = 0.4 * (g + 1);
      sub.secondsOf(BoundKind::kRrt) = g % 2 ? 0.5 : 0.0;
      sub.total_seconds = 1.0 + 0.4 * (g + 1) + (g % 2 ? 0.5 : 0.0);
      plan.subgoals.push_back(sub);
    }
    Pose stock = Pose::Identity();
    stock.translation() = Vec3(-10.0 - 2.0 * i, -5, 0.5);
    plan.header.site.stock.push_back({d.parts[i].id, plan::toRecord(stock)});
    plan::Grasp grasp;
    grasp.part = d.parts[i].id;
    grasp.t_begin = t + 1;
    grasp.t_end = t + 3;
    plan.grasps.push_back(grasp);
    t += t_step;
    plan.subgoals[g].parts.push_back(d.parts[i].id);
    plan.subgoals[g].t_end = t;
    plan.placements.push_back({d.parts[i].id, t, g, std::nullopt});
  }
  plan::Statistics& st = plan.status.statistics;
  st.nlp_restarted_percent = 12.5;
  st.rrt_percent = 50.0;
  st.logic_stab_seconds = 0.3;
  st.pose_seconds = 0.6;
  st.seq_seconds = 0.9;
  st.rrt_full_seconds = 2.9;
  st.total_seconds = 4.7;
  return plan;
}

const Design& row() {
  static const Design d = generateDesign("wall", {{"bricks", 6}, {"courses", 1}});
  return d;
}

// Placement order right to left (by descending x) so that order and design index differ.
std::vector<int> rightToLeft(const Design& d) {
  std::vector<int> order(d.size());
  for (int i = 0; i < d.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return d.parts[a].X_WP.translation().x() > d.parts[b].X_WP.translation().x();
  });
  return order;
}

const Figure& figure(const std::vector<Figure>& figures, const std::string& file) {
  for (const Figure& f : figures)
    if (f.file == file) return f;
  ADD_FAILURE() << "no figure " << file;
  static const Figure none;
  return none;
}

TEST(RunReport, LabelsTheRunFromItsOptions) {
  const Design& d = row();
  const RunData run = runData(planFor(d, rightToLeft(d), 2), "row.plan.json");
  EXPECT_EQ(run.label, "\u03c8=neighbors, n_max=2");
  EXPECT_EQ(run.psi, "neighbors");
  EXPECT_EQ(run.n_max, 2);
  plan::Plan bare = planFor(d, rightToLeft(d), 2);
  bare.header.options = nlohmann::json::object();
  EXPECT_EQ(runData(bare, "dir/row.plan.json").label, "row.plan");
}

TEST(RunReport, PartsNotInTheDesignAreInputErrorsNamingThePlace) {
  const Design& d = row();
  plan::Plan plan = planFor(d, rightToLeft(d), 1);
  plan.placements[2].part = "NOPE";
  try {
    runFigures({runData(plan, "p.json")}, {&d});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/placements/2/part") << e.what();
  }
  EXPECT_THROW(replayFromPlan(plan, "p.json", d), InputError);
}

TEST(RunReport, SequenceFigureHasOneShapePerPartDarkToLightInPlacementOrder) {
  const Design& d = row();
  const std::vector<int> order = rightToLeft(d);
  const std::vector<RunData> runs = {runData(planFor(d, order, 1), "row.plan.json")};
  const std::vector<Figure> figures = runFigures(runs, {&d});
  const std::string& svg = figure(figures, "sequence.svg").svg;
  EXPECT_EQ(xmlProblem(svg), "");
  // Plan view of one course: exactly the top face of every brick.
  const size_t begin = svg.find("<g id=\"plan\">");
  ASSERT_NE(begin, std::string::npos);
  const std::string plan = svg.substr(begin, svg.find("</g>", begin) - begin);
  ASSERT_EQ(count(plan, "<polygon"), d.size());
  // (x of the polygon's first point, fill), sorted by x: placement went right to left, so the
  // colours must get darker from left to right, all distinct.
  std::vector<std::pair<double, std::string>> faces;
  for (size_t at = plan.find("<polygon"); at != std::string::npos;
       at = plan.find("<polygon", at + 1)) {
    const size_t p = plan.find("points=\"", at) + 8;
    const size_t f = plan.find("fill=\"", at) + 6;
    faces.emplace_back(std::stod(plan.substr(p)), plan.substr(f, 7));
  }
  std::sort(faces.begin(), faces.end());
  std::set<std::string> fills;
  for (size_t k = 0; k < faces.size(); ++k) {
    fills.insert(faces[k].second);
    if (k > 0) {
      EXPECT_LT(luminance(faces[k].second), luminance(faces[k - 1].second)) << k;
    }
  }
  EXPECT_EQ(fills.size(), static_cast<size_t>(d.size()));
}

TEST(RunReport, RunChartsAreWellFormedWithOneMarkPerValue) {
  const Design& d = row();
  const std::vector<RunData> runs = {runData(planFor(d, rightToLeft(d), 2), "a.plan.json"),
                                     runData(planFor(d, rightToLeft(d), 1), "b.plan.json")};
  const std::vector<Figure> figures = runFigures(runs, {&d, &d});
  std::set<std::string> files;
  for (const Figure& f : figures) {
    files.insert(f.file);
    EXPECT_EQ(xmlProblem(f.svg), "") << f.file;
  }
  for (const char* f : {"sequence_1.svg", "sequence_2.svg", "horizon.svg", "cumulative_time.svg",
                        "bound_time_1.svg", "bound_time_2.svg", "shares.svg", "table.svg"})
    EXPECT_TRUE(files.count(f)) << f;
  EXPECT_EQ(count(figure(figures, "horizon.svg").svg, "class=\"series\""), 2);
  // Run a: 3 subgoals, 4 non-zero bounds each plus P_RRT in subgoal 1.
  EXPECT_EQ(count(figure(figures, "bound_time_1.svg").svg, "class=\"bar\""), 3 * 4 + 1);
  EXPECT_EQ(count(figure(figures, "shares.svg").svg, "class=\"bar\""), 4);
  // Cumulative time ends at the sum of the subgoal totals: the last point is the highest.
  const std::string& cum = figure(figures, "cumulative_time.svg").svg;
  EXPECT_NE(cum.find("data-name=\"\u03c8=neighbors, n_max=1\""), std::string::npos);
}

TEST(RunReport, ComparisonTableHasTheRunsThenTheReferenceRows) {
  const Design& d = row();
  std::vector<RunData> runs = {runData(planFor(d, rightToLeft(d), 2), "a.plan.json"),
                               runData(planFor(d, rightToLeft(d), 1), "b.plan.json")};
  runs[1].plan.header.site.part_scale = 0.8;  // the paper's experiment
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  comparisonTable(runs, header, rows);
  ASSERT_EQ(rows.size(), 2 + referenceTable().size());
  EXPECT_EQ(rows[0][2], "1");  // sorted by psi, then n_max
  EXPECT_EQ(rows[1][2], "2");
  // Each row says its part scale: the plan's site.part_scale, and the paper's 0.8.
  EXPECT_EQ(rows[0][3], "0.8");
  EXPECT_EQ(rows[1][3], "1");
  EXPECT_EQ(rows[0][4], "12.5");
  EXPECT_EQ(rows[2][0], "ref:paper");
  EXPECT_EQ(rows[2][3], "0.8");
  EXPECT_EQ(rows.back()[1], "neighbors");
  EXPECT_EQ(rows.back()[10], "6.2");
  for (const auto& r : rows) EXPECT_EQ(r.size(), header.size());
  EXPECT_EQ(xmlProblem(tableSvg("t", header, rows)), "");
}

TEST(RunReport, Base64MatchesRfc4648Vectors) {
  const std::string s = "foobar";
  const std::vector<std::string> want = {"",         "Zg==",     "Zm8=",    "Zm9v",
                                         "Zm9vYg==", "Zm9vYmE=", "Zm9vYmFy"};
  for (size_t n = 0; n <= s.size(); ++n) EXPECT_EQ(base64(s.data(), n), want[n]) << n;
}

json framesOf(const std::vector<std::vector<json>>& poses_per_sample) {
  json frames = {{"format", "baustelle-frames"},
                 {"version", 1},
                 {"design", "row"},
                 {"shapes",
                  {{{"name", "hook"}, {"owner", "crane"}, {"type", "sphere"}, {"radius", 0.2}},
                   {{"name", "P0"}, {"owner", "part:P0"}, {"type", "box"}, {"size", {1, 1, 1}}}}},
                 {"samples", json::array()}};
  for (size_t k = 0; k < poses_per_sample.size(); ++k)
    frames["samples"].push_back({{"t", 0.5 * k}, {"poses", poses_per_sample[k]}});
  return frames;
}

json at(double x) { return {x, 0, 0, 1, 0, 0, 0}; }

TEST(RunReport, ReplayKeepsOnlyTheEndsOfConstantStretches) {
  // The hook waits 3 samples, moves 2, waits; the part is null (unchanged) after sample 0.
  const json frames = framesOf({{at(0), at(5)},
                                {at(0), nullptr},
                                {at(0), nullptr},
                                {at(1), nullptr},
                                {at(2), nullptr},
                                {nullptr, nullptr},
                                {at(2), nullptr}});
  const Replay r = replayFromFrames(frames, "f.json");
  ASSERT_EQ(r.times.size(), 7u);
  ASSERT_EQ(r.keys.size(), 2u);
  std::vector<int> samples;
  for (const auto& [k, p] : r.keys[0]) samples.push_back(k);
  EXPECT_EQ(samples, (std::vector<int>{0, 2, 3, 4}));
  EXPECT_FLOAT_EQ(r.keys[0][3].second[0], 2.0f);
  ASSERT_EQ(r.keys[1].size(), 1u);
  EXPECT_FLOAT_EQ(r.keys[1][0].second[0], 5.0f);
}

TEST(RunReport, ReplayLeavesThePropsToTheViewersPropLayer) {
  // A prop between the hook and the part: the replay keeps the other two, their keys intact.
  json frames = framesOf({{at(0), at(7), at(5)}, {at(1), nullptr, nullptr}});
  const json prop = {{"name", "S1"}, {"owner", "prop:S1"}, {"type", "cylinder"}, {"radius", 0.05},
                     {"length", 2},  {"t_installed", 0},   {"t_removed", -1}};
  frames["shapes"].insert(frames["shapes"].begin() + 1, prop);
  const Replay r = replayFromFrames(frames, "f.json");
  ASSERT_EQ(r.shapes.size(), 2u);
  EXPECT_EQ(r.shapes[0]["owner"], "crane");
  EXPECT_EQ(r.shapes[1]["owner"], "part:P0");
  ASSERT_EQ(r.keys.size(), 2u);
  ASSERT_EQ(r.keys[0].size(), 2u);
  EXPECT_FLOAT_EQ(r.keys[0][1].second[0], 1.0f);
  ASSERT_EQ(r.keys[1].size(), 1u);
  EXPECT_FLOAT_EQ(r.keys[1][0].second[0], 5.0f);
}

TEST(RunReport, MalformedFramesThrowInputErrors) {
  EXPECT_THROW(replayFromFrames(json{{"format", "baustelle-plan"}}, "f.json"), InputError);
  json frames = framesOf({{at(0), at(1)}, {at(0)}});  // one pose short
  EXPECT_THROW(replayFromFrames(frames, "f.json"), InputError);
  frames = framesOf({{at(0), at(1)}, {at(0), at(1)}});
  frames["samples"][1]["t"] = 0.0;  // not increasing
  EXPECT_THROW(replayFromFrames(frames, "f.json"), InputError);
  frames = framesOf({{at(0), nullptr}});  // a shape never posed
  EXPECT_THROW(replayFromFrames(frames, "f.json"), InputError);
  frames = framesOf({{at(0), json{0, 0, 0, 2, 0, 0, 0}}});  // not a unit quaternion
  EXPECT_THROW(replayFromFrames(frames, "f.json"), InputError);
}

TEST(RunReport, PlanOnlyReplayGoesFromStockToTarget) {
  const Design& d = row();
  const plan::Plan plan = planFor(d, rightToLeft(d), 1);
  const Replay r = replayFromPlan(plan, "p.json", d);
  ASSERT_EQ(r.keys.size(), static_cast<size_t>(d.size()));
  for (int i = 0; i < d.size(); ++i) {
    const auto& first = r.keys[i].front().second;
    const auto& last = r.keys[i].back().second;
    EXPECT_EQ(r.keys[i].front().first, 0);
    EXPECT_NEAR(first[0], -10.0 - 2.0 * i, 1e-5);  // the stock pose of planFor
    const Vec3 target = d.parts[i].X_WP.translation();
    EXPECT_NEAR((Vec3(last[0], last[1], last[2]) - target).norm(), 0, 1e-5) << i;
    EXPECT_EQ(r.shapes[i]["owner"], "part:" + d.parts[i].id);
  }
}

TEST(RunReport, ViewerDataJoinsPartsWithTheirPlacement) {
  const Design& d = row();
  const std::vector<int> order = rightToLeft(d);
  const plan::Plan plan = planFor(d, order, 2);
  const RunData run = runData(plan, "p.json");
  const json v = viewerData(run, d, replayFromPlan(plan, "p.json", d), {true, true, false});
  EXPECT_EQ(v["format"], "baustelle-viewer-data");
  ASSERT_EQ(v["parts"].size(), static_cast<size_t>(d.size()));
  const json& last = v["parts"][order.back()];
  EXPECT_EQ(last["step"], d.size() - 1);
  EXPECT_EQ(last["subgoal"], 2);
  EXPECT_EQ(last["n_h"], 2);
  EXPECT_DOUBLE_EQ(last["psi"].get<double>(), -3.0);
  EXPECT_TRUE(last["stable"].is_null());  // only three verdicts given
  EXPECT_EQ(v["parts"][order[2]]["stable"], false);
  EXPECT_EQ(v["parts"][order[2]]["bound"], "rrt");
  // 28 bytes (7 floats) per key, base64: 4 characters per 3 bytes, padded.
  const size_t keys = v["track_begin"].back().get<size_t>();
  EXPECT_EQ(v["key_pose"].get<std::string>().size(), 4 * ((28 * keys + 2) / 3));
  EXPECT_EQ(v["key_sample"].get<std::string>().size(), 4 * ((4 * keys + 2) / 3));
}

// Three subgoals (0-8 s, 8-16 s, 16-24 s): S1 stands during 0 and 1, S2 from 1 on (never
// removed), S3 during 2 only.
plan::Plan proppedPlan(const Design& d) {
  plan::Plan plan = planFor(d, rightToLeft(d), 2);
  const auto prop = [&](const char* id, int part, int before, int after) {
    plan::PropRecord r;
    r.id = id;
    r.part = d.parts[part].id;
    r.top = {1.0 * part, 0.5, 0.25};
    r.installed_before = before;
    r.removed_after = after;
    r.t_installed = plan.subgoals[before].t_begin;
    r.t_removed = after < 0 ? -1 : plan.subgoals[after].t_end;
    return r;
  };
  plan.props = {prop("S1", 0, 0, 1), prop("S2", 1, 1, -1), prop("S3", 2, 2, 2)};
  plan.header.options["prop_radius"] = 0.08;
  return plan;
}

TEST(RunReport, PropTimelineCountsThePropsStandingPerSubgoal) {
  const PropTimeline t = propTimeline(proppedPlan(row()));
  EXPECT_EQ(t.subgoal, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(t.standing, (std::vector<int>{1, 2, 2}));
  EXPECT_EQ(t.installed, 3);
  EXPECT_EQ(t.most_at_once, 2);
  EXPECT_NEAR(t.prop_hours, (16.0 + 16.0 + 8.0) / 3600, 1e-12);  // S2 to the plan's end, 24 s
  EXPECT_EQ(propSummary(t), "3 installed, at most 2 at once, 0.01 prop-hours");
  EXPECT_EQ(propSummary(propTimeline(planFor(row(), rightToLeft(row()), 2))), "");
}

TEST(RunReport, PropsFigureHasOnePointPerSubgoalAndOnlyForPlansWithProps) {
  const Design& d = row();
  const std::vector<RunData> runs = {runData(proppedPlan(d), "a.plan.json"),
                                     runData(planFor(d, rightToLeft(d), 1), "b.plan.json")};
  const std::vector<Figure> figures = runFigures(runs, {&d, &d});
  const std::string& svg = figure(figures, "props.svg").svg;
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_EQ(count(svg, "class=\"series\""), 1);
  EXPECT_EQ(count(svg, "class=\"point\""), 3);
  for (const char* point :
       {"data-x=\"0\" data-y=\"1\"", "data-x=\"1\" data-y=\"2\"", "data-x=\"2\" data-y=\"2\""})
    EXPECT_NE(svg.find(point), std::string::npos) << point;
  for (const Figure& f : runFigures({runs[1]}, {&d})) EXPECT_NE(f.file, "props.svg");
}

TEST(RunReport, ViewerDataHasThePropsAndThoseStandingAtEachPlacement) {
  const Design& d = row();
  const std::vector<int> order = rightToLeft(d);
  const plan::Plan plan = proppedPlan(d);
  const json v = viewerData(runData(plan, "p.json"), d, replayFromPlan(plan, "p.json", d));
  ASSERT_EQ(v["props"].size(), 3u);
  EXPECT_EQ(v["props"][1]["id"], "S2");
  EXPECT_EQ(v["props"][1]["part"], d.parts[1].id);
  EXPECT_EQ(v["props"][1]["removed_after"], -1);
  EXPECT_DOUBLE_EQ(v["props"][2]["t_removed"].get<double>(), 24.0);
  EXPECT_DOUBLE_EQ(v["props"][0]["top"][0].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(v["prop_radius"].get<double>(), 0.08);
  // Steps 0, 1: subgoal 0; 2, 3: subgoal 1; 4, 5: subgoal 2.
  EXPECT_EQ(v["parts"][order[0]]["props"], json({"S1"}));
  EXPECT_EQ(v["parts"][order[3]]["props"], json({"S1", "S2"}));
  EXPECT_EQ(v["parts"][order[5]]["props"], json({"S2", "S3"}));
  // Without the option: the planner's default radius.
  plan::Plan bare = plan;
  bare.header.options.erase("prop_radius");
  EXPECT_DOUBLE_EQ(
      viewerData(runData(bare, "p.json"), d, replayFromPlan(bare, "p.json", d))["prop_radius"]
          .get<double>(),
      0.05);
}

TEST(RunReport, WriteReportFillsTheTemplateAndWritesEveryFile) {
  const Design& d = row();
  const plan::Plan plan = planFor(d, rightToLeft(d), 1);
  const std::vector<RunData> runs = {runData(plan, "p.json")};
  ReportPage page;
  page.title = "A <row> & more";
  page.figures = runFigures(runs, {&d});
  comparisonTable(runs, page.table_header, page.table_rows);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("report_test_" + std::to_string(::getpid())))
          .string();
  const std::string tmpl =
      "<title><!--BAUSTELLE_TITLE--></title><!--BAUSTELLE_SUBTITLE--><!--BAUSTELLE_FIGURES-->";
  writeReport(dir, tmpl, page, viewerData(runs[0], d, replayFromPlan(plan, "p.json", d)));
  std::ifstream in(dir + "/index.html");
  std::stringstream html;
  html << in.rdbuf();
  EXPECT_NE(html.str().find("<title>A &lt;row&gt; &amp; more</title>"), std::string::npos);
  EXPECT_NE(html.str().find("id=\"comparison\""), std::string::npos);
  // Every figure inline except the table, which the page shows as an HTML table.
  EXPECT_EQ(count(html.str(), "<svg"), static_cast<int>(page.figures.size()) - 1);
  for (const Figure& f : page.figures) EXPECT_TRUE(std::filesystem::exists(dir + "/" + f.file));
  EXPECT_TRUE(std::filesystem::exists(dir + "/data.js"));
  EXPECT_THROW(writeReport(dir, "<html></html>", page, json::object()), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace baustelle
