// `baustelle report PLAN [PLAN ...] --out DIR`: the HTML report of one or several runs (the 3-D
// construction of the first plan, the run figures of all, the comparison table; docs/report.md).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "cli/command.hpp"
#include "cli/number_option.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "core/limits.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"
#include "plan/plan_design.hpp"
#include "plan/plan_io.hpp"
#include "report/run_report.hpp"
#include "verify/frames.hpp"
#include "verify/plan.hpp"
#include "verify/stability_check.hpp"

namespace baustelle::cli {

namespace {

// Per placement step of the plan file: does the structure stand after it, with the props then
// standing? The verifier's stability check (verify/stability_check.hpp), so the report and
// `baustelle verify` give one verdict: a step stands unless the check lists it as unstable.
// Also counts the check's violations (unstable states of a plan that claims certification,
// props that cannot stand, props removed too early) for the page's note.
std::vector<std::optional<bool>> stabilityOf(const verify::PlanContext& context, const RunData& run,
                                             int* violations) {
  verify::VerifyOptions options;
  options.allow_incomplete = true;
  const verify::StabilityCheck check = verify::checkStability(context, options);
  std::set<std::string> falls;
  for (const verify::UnstableStep& u : check.unstable_steps) falls.insert(u.part);
  std::vector<std::optional<bool>> stands;
  for (const plan::Placement& p : run.plan.placements) stands.emplace_back(!falls.count(p.part));
  *violations = static_cast<int>(check.violations.size());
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
  addInteger(cmd, "--stride", *stride, "keep every k-th trajectory sample in the 3-D view", 1,
             1'000'000'000);
  cmd->add_option("--title", *title, "page title (default: from the design and the runs)");
  cmd->add_flag("--stability", *stability,
                "check after every placement of the first plan whether the structure stands "
                "with the temporary props then standing, as baustelle verify does (shown when a "
                "part is clicked; one LP per part)");
  cmd->callback([=] {
    *exit_code = runGuarded([&] {
      std::vector<RunData> runs;
      std::vector<std::unique_ptr<Design>> designs;
      Replay replay;
      std::optional<verify::PlanContext> context;  // the first plan, as the verifier reads it
      std::string note;
      for (size_t k = 0; k < plans->size(); ++k) {
        const std::string& path = (*plans)[k];
        runs.push_back(runData(plan::readPlanFile(path), path));
        const plan::Plan& plan = runs.back().plan;
        // The verifier's reading of the plan (design hash and URDFs checked): for its frames,
        // and for its stability check.
        if (k == 0 && (frames->empty() || *stability))
          context = verify::loadPlan(path, *design, dataPath(""));
        if (k == 0 && frames->empty()) {
          designs.push_back(std::make_unique<Design>(context->design));
          replay = replayFromFrames(
              verify::exportFrames(*context, {.stride = *stride, .only_moving = true}), path);
        } else {
          // Without the verifier: the robots are not needed, nor is the design's hash checked.
          designs.push_back(
              std::make_unique<Design>(plan::loadPlanDesign(plan.header, path, *design, false)));
          if (k == 0) {
            nlohmann::json doc = readJsonFile(*frames, limits::kFramesBytes);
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
      int stability_violations = 0;
      const std::vector<std::optional<bool>> stands =
          *stability ? stabilityOf(*context, runs[0], &stability_violations)
                     : std::vector<std::optional<bool>>{};
      if (stability_violations > 0)
        note = fmt::format("The stability check found {} violation{}: see baustelle verify.",
                           stability_violations, stability_violations == 1 ? "" : "s");

      ReportPage page;
      const RunData& first = runs[0];
      page.title = !title->empty() ? *title
                                   : fmt::format("{}: {} run{}", designs[0]->name, runs.size(),
                                                 runs.size() == 1 ? "" : "s");
      page.subtitle = fmt::format("3-D view: {} ({}), {} of {} parts placed{}.", first.file,
                                  first.label, first.plan.placements.size(), designs[0]->size(),
                                  first.plan.status.complete ? "" : " (incomplete plan)");
      if (const std::string props = propSummary(propTimeline(first.plan)); !props.empty())
        page.subtitle += fmt::format(" Temporary props: {}.", props);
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
