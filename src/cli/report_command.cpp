// `baustelle report PLAN [PLAN ...] --out DIR`: the HTML report of one or several runs (the 3-D
// construction of the first plan, the run figures of all, the comparison table; docs/report.md).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"
#include "plan/plan_design.hpp"
#include "plan/plan_io.hpp"
#include "report/run_report.hpp"
#include "stability/report.hpp"
#include "verify/frames.hpp"
#include "verify/plan.hpp"

namespace baustelle::cli {

namespace {

// Per placement step: does the structure of the first k+1 placed parts stand (rigid-block LP)?
std::vector<std::optional<bool>> stabilityOf(const Design& design, const RunData& run) {
  std::vector<int> order;
  for (const plan::Placement& p : run.plan.placements) order.push_back(design.indexOf(p.part));
  const StabilityModel model = makeStabilityModel(design);
  std::vector<std::optional<bool>> stands;
  for (const StateReport& r : reportSequence(model, order))
    stands.emplace_back(r.equilibrium.solved ? std::optional<bool>(r.equilibrium.stands)
                                             : std::nullopt);
  return stands;
}

}  // namespace

void addReportCommand(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "report",
      "HTML report of planner runs: the construction in 3-D (first plan), placement order, n_h, "
      "time per bound, restart and RRT shares, and the comparison with the reference paper. "
      "Writes DIR/index.html, DIR/data.js and every figure as DIR/*.svg; open index.html in a "
      "browser (works offline).\nExit code 0: written; 2: bad input");
  auto plans = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto frames = std::make_shared<std::string>();
  auto design = std::make_shared<std::string>();
  auto title = std::make_shared<std::string>();
  auto stride = std::make_shared<int>(1);
  auto stability = std::make_shared<bool>(false);
  cmd->add_option("plans", *plans, "plan files (baustelle plan); the first is shown in 3-D")
      ->required();
  cmd->add_option("--out", *out, "output folder (created if missing)")->required();
  cmd->add_option("--frames", *frames,
                  "frames export of the first plan (baustelle export --frames) to show instead "
                  "of replaying the plan with the robot models");
  cmd->add_option("--design", *design, "design file of the plans (default: from each plan)");
  cmd->add_option("--stride", *stride, "keep every k-th trajectory sample in the 3-D view")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--title", *title, "page title (default: from the design and the runs)");
  cmd->add_flag("--stability", *stability,
                "check rigid-block equilibrium after every placement of the first plan (shown "
                "when a part is clicked; one LP per part)");
  cmd->callback([=] {
    *exit_code = runGuarded([&] {
      std::vector<RunData> runs;
      std::vector<std::unique_ptr<Design>> designs;
      Replay replay;
      std::string note;
      for (size_t k = 0; k < plans->size(); ++k) {
        const std::string& path = (*plans)[k];
        runs.push_back(runData(plan::readPlanFile(path), path));
        const plan::Plan& plan = runs.back().plan;
        if (k == 0 && frames->empty()) {
          // The verifier's reading of the plan (design hash and URDFs checked) and its frames.
          const verify::PlanContext context = verify::loadPlan(path, *design, dataPath(""));
          designs.push_back(std::make_unique<Design>(context.design));
          replay = replayFromFrames(
              verify::exportFrames(context, {.stride = *stride, .only_moving = true}), path);
        } else {
          // Without the verifier: the robots are not needed, nor is the design's hash checked.
          designs.push_back(
              std::make_unique<Design>(plan::loadPlanDesign(plan.header, path, *design, false)));
          if (k == 0) {
            nlohmann::json doc = readJsonFile(*frames);
            // Frames name their design; refuse another design's frames (parts would not match).
            if (doc.is_object() && doc.contains("design") && doc["design"].is_string() &&
                doc["design"].get<std::string>() != designs[0]->name)
              throw InputError(*frames, "/design",
                               fmt::format("frames of design \"{}\", the plan's is \"{}\"",
                                           doc["design"].get<std::string>(), designs[0]->name));
            replay = replayFromFrames(doc, *frames);
          }
        }
      }
      std::vector<const Design*> design_ptrs;
      for (const auto& d : designs) design_ptrs.push_back(d.get());
      const std::vector<std::optional<bool>> stands =
          *stability ? stabilityOf(*designs[0], runs[0]) : std::vector<std::optional<bool>>{};

      ReportPage page;
      const RunData& first = runs[0];
      page.title = !title->empty() ? *title
                                   : fmt::format("{}: {} run{}", designs[0]->name, runs.size(),
                                                 runs.size() == 1 ? "" : "s");
      page.subtitle = fmt::format("3-D view: {} ({}), {} of {} parts placed{}.", first.file,
                                  first.label, first.plan.placements.size(), designs[0]->size(),
                                  first.plan.status.complete ? "" : " (incomplete plan)");
      page.note = note;
      page.figures = runFigures(runs, design_ptrs);
      comparisonTable(runs, page.table_header, page.table_rows);
      const nlohmann::json data = viewerData(first, *designs[0], replay, stands);
      writeReport(*out, readTextFile(findViewerTemplate()), page, data);
      std::printf("report: %s/index.html (%zu figures)\n", out->c_str(), page.figures.size());
      return kOk;
    });
  });
}

}  // namespace baustelle::cli
