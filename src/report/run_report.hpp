#pragma once
// The report of one or several planner runs (DESIGN.md 7, docs/report.md): figures computed
// from plan files (placement order, horizon n_h over the run, time per bound, cumulative time,
// restart and RRT shares, the reference paper's table) as SVG, the 3-D viewer's data, and the
// HTML page that holds them all.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "plan/plan.hpp"

namespace baustelle {

/// One run, read from its plan file.
struct RunData {
  std::string file;   ///< plan path as given
  std::string label;  ///< "psi=<psi>, n_max=<n>" from its options, else the file's stem
  std::string psi;    ///< options.psi, or ""
  int n_max = -1;     ///< options n-max / n_max, or -1
  plan::Plan plan;
};

/// What the report needs of a plan (docs/plan-format.md).
RunData runData(plan::Plan plan, const std::string& file);

/// One row of the reference paper's Table I (Hartmann et al., IROS 2020), times in hours.
struct ReferenceRow {
  const char* psi;
  int n_max;
  double restarts_pct, rrt_pct, logic_and_stab_h, pose_h, seq_h, rrt_and_full_h, total_h;
};
/// Table I of the reference paper (376-part BUGA pavilion, one Xeon core, mean over seeds).
const std::vector<ReferenceRow>& referenceTable();

/// The figures of a report: file name in the output folder (e.g. "horizon.svg"), caption, SVG.
struct Figure {
  std::string file;
  std::string caption;
  std::string svg;
};

/// Every figure for the runs. designs[i] is run i's design (placement-order pictures).
/// Several runs: sequence pictures side by side, lines overlaid, the comparison table.
std::vector<Figure> runFigures(const std::vector<RunData>& runs,
                               const std::vector<const Design*>& designs);

/// The comparison table (rows psi x n_max, one per run, then the reference rows marked "ref:"):
/// header and cells as text; times of runs in s, of the reference in h.
void comparisonTable(const std::vector<RunData>& runs, std::vector<std::string>& header,
                     std::vector<std::vector<std::string>>& rows);

/// The comparison table as one SVG figure (tableSvg of comparisonTable): the report's table.svg
/// and `baustelle sweep collect`'s table1.svg.
std::string comparisonTableSvg(const std::vector<RunData>& runs);

/// The temporary props of a plan (docs/plan-format.md, "props") over its subgoals.
struct PropTimeline {
  std::vector<int> subgoal;   ///< subgoals[i].index
  std::vector<int> standing;  ///< props standing while subgoals[i] is executed
  int installed = 0;          ///< props in the plan
  int most_at_once = 0;       ///< the largest of standing
  /// Sum over props of the plan time they stand (a prop never removed: to the plan's end), h.
  double prop_hours = 0;
};
PropTimeline propTimeline(const plan::Plan& plan);

/// "12 installed, at most 5 at once, 3.40 prop-hours"; "" for a plan without props.
std::string propSummary(const PropTimeline& props);

/// Pose keys of every shape: what the viewer interpolates. A shape's keys are its poses at the
/// samples where it starts or stops moving (and sample 0), so constant stretches cost nothing.
struct Replay {
  nlohmann::json shapes;      ///< the frames export's "shapes" array
  std::vector<double> times;  ///< s, strictly increasing
  /// keys[shape]: (sample index, pose [x, y, z, qw, qx, qy, qz]), samples ascending.
  std::vector<std::vector<std::pair<int, std::array<float, 7>>>> keys;
};

/// Keys from a frames document (plan-format.md, "baustelle-frames"; null poses = unchanged),
/// without its props (owner "prop:ID": the viewer draws them from the plan's records). Throws
/// InputError(frames_file, JSON path, problem) for malformed frames.
Replay replayFromFrames(const nlohmann::json& frames, const std::string& frames_file);

/// Keys without robots, from the plan alone: each part in its stock pose (site.stock) until its
/// first grasp begins, then on an arc (position) and slerp (rotation) to its target at its
/// placement, then at its target. For reports when no frames export is available. Throws
/// InputError(plan_file, JSON path, problem) for parts that are not in the design.
Replay replayFromPlan(const plan::Plan& plan, const std::string& plan_file, const Design& design);

/// The viewer's data ("baustelle-viewer-data" v1, viewer/src/data.ts): shapes and their pose
/// keys, parts with their placement, subgoals, and the plan's temporary props (drawn as
/// cylinders of the plan's options.prop_radius while they stand). stable: empty, or per
/// placement step (index into run.plan.placements) whether the structure stands after it.
nlohmann::json viewerData(const RunData& run, const Design& design, const Replay& replay,
                          const std::vector<std::optional<bool>>& stable = {});

/// What goes into the page.
struct ReportPage {
  std::string title;
  std::string subtitle;
  std::vector<Figure> figures;
  std::vector<std::string> table_header;
  std::vector<std::vector<std::string>> table_rows;
  std::string note;  ///< shown under the 3-D view (e.g. "no frames: robots not shown")
};

/// Writes out_dir/index.html (template_html with the page filled in), out_dir/data.js
/// (`window.BAUSTELLE_REPORT = viewer_data;`) and every figure as out_dir/<figure.file>, each
/// atomically. template_html: the viewer build's index.html (scripts/build-viewer.sh). Throws
/// InputError for a template without the markers or files that cannot be written.
void writeReport(const std::string& out_dir, const std::string& template_html,
                 const ReportPage& page, const nlohmann::json& viewer_data);

/// The viewer template (index.html of scripts/build-viewer.sh): $BAUSTELLE_VIEWER (the file or
/// its folder) when set, else the build tree's <build>/viewer/index.html, else viewer/index.html
/// beside the running binary's folder (<prefix>/bin/../viewer). Throws InputError naming the
/// places looked at when none exists.
std::string findViewerTemplate();

/// base64 (RFC 4648, with padding) of n bytes.
std::string base64(const void* data, size_t n);

}  // namespace baustelle
