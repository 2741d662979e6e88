// `baustelle verify` (the independent plan verifier) and `baustelle export` (frames and COMPAS
// data for other programs), both reading a plan file without the planner (src/verify).
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/command.hpp"
#include "cli/number_option.hpp"
#include "cli/verify_run.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "core/limits.hpp"
#include "verify/compas_export.hpp"
#include "verify/frames.hpp"
#include "verify/verify.hpp"

namespace baustelle::cli {

void addVerifyArgs(CLI::App* cmd, VerifyArgs& a) {
  cmd->add_option("--design", a.design,
                  "design file (default: the plan's design.file, else regenerated from its "
                  "design.origin); its hash must match the plan's");
  cmd->add_option("--json", a.json, "write the report as JSON (baustelle-verify) to this file");
  cmd->add_flag("--partial", a.partial,
                "accept a plan that does not place every part: parts never picked are not a "
                "violation (a plan being written, or a run that left parts unplaced)");
  cmd->add_flag("--require-stable", a.options.require_stable,
                "a placement after which the structure would not stand is a violation (always for "
                "a plan made with --stability certify)");
  cmd->add_flag("--no-stability", a.no_stability, "skip the equilibrium report");
  // Bounds: the checks' tolerances are meaningful between them, and the collision checks'
  // resolution (--max-step, --max-angle-step) keeps their time finite (the pavilion's plan
  // takes seconds at the defaults, about 10x longer at the finest).
  addNumber(cmd, "--mu", a.options.mu,
            "friction coefficient of the equilibrium LP (default -1: the plan's claim)",
            Interval::closed(0, 10));
  addNumber(cmd, "--bolt-tension", a.options.bolt_tension,
            "N: tension capacity of every part-part interface in the equilibrium LP (default: "
            "the plan's claim)",
            Interval::closed(0, 1e9));
  addNumber(cmd, "--ground-bolt-tension", a.options.ground_bolt_tension,
            "N: tension capacity of every ground interface in the equilibrium LP (default: the "
            "plan's claim)",
            Interval::closed(0, 1e9));
  addNumber(cmd, "--position-tolerance", a.options.position_tolerance,
            "m: part poses at pick, handover and target", Interval::aboveUpTo(0, 1));
  addNumber(cmd, "--angle-tolerance", a.angle_deg, "degree: part poses, rotation",
            Interval::aboveUpTo(0, 180));
  addNumber(cmd, "--touch-tolerance", a.options.touch_tolerance,
            "m: tool-to-part distance at a grasp's ends", Interval::aboveUpTo(0, 1));
  addNumber(cmd, "--penetration-tolerance", a.options.penetration_tolerance,
            "m: deeper overlaps are collisions", Interval::closed(0, 1));
  // The plan's own claim unless given (-1); a held part may not pass through its partners.
  addNumber(cmd, "--contact-tolerance", a.options.contact_tolerance,
            "m: penetration allowed between a part and its interface partners (default: the "
            "plan's contact_tolerance option)",
            Interval::closed(0, limits::kMaxContactTolerance))
      ->default_str("");
  // Replays cost a sweep of their subgoal each (and all replays together at most the sweep's
  // state budget, verify/sweep.hpp); errors beyond 10 cm or 10 degrees are no longer the
  // robots' positioning errors.
  addInteger(cmd, "--robustness", a.options.robustness.samples,
             "replay every placement this many times with the robots' bases and joints off by "
             "--robustness-error (0: no robustness check)",
             0, 1000);
  addNumberPair(cmd, "--robustness-error", a.robustness_error,
                "mm and degree: the errors of the robustness replays", Interval::closed(0, 100),
                Interval::closed(0, 10));
  addInteger(cmd, "--robustness-seed", a.options.robustness.seed, "seed of the robustness replays");
  addNumber(cmd, "--max-step", a.options.max_step,
            "m: largest motion of any point between two checked states", Interval::closed(1e-3, 1));
  addNumber(cmd, "--max-angle-step", a.max_angle_step_deg,
            "degree: largest joint rotation between two checked states",
            Interval::closed(0.05, 10));
  addInteger(cmd, "--max-messages", a.options.max_messages, "violations listed (all are counted)",
             0, 1'000'000);
  cmd->add_flag("-q,--quiet", a.quiet, "print only the summary line");
}

verify::VerifyOptions verifyOptions(const VerifyArgs& a) {
  verify::VerifyOptions options = a.options;
  options.allow_incomplete = a.partial;
  options.stability = !a.no_stability;
  options.angle_tolerance = a.angle_deg * verify::kDegree;
  options.max_angle_step = a.max_angle_step_deg * verify::kDegree;
  options.robustness.position_error = a.robustness_error[0] * 1e-3;
  options.robustness.angle_error = a.robustness_error[1] * verify::kDegree;
  return options;
}

void addExportArgs(CLI::App* cmd, ExportArgs& a) {
  cmd->add_option("--design", a.design,
                  "design file (default: the plan's design.file, else its design.origin)");
  addInteger(cmd, "--stride", a.stride,
             "keep every K-th sample (switch samples are always kept; 1: every sample)", 1,
             1'000'000'000);
  auto* only_moving = cmd->add_flag("--only-moving", a.only_moving,
                                    "null for a shape whose pose equals the previous sample's "
                                    "(the default)");
  cmd->add_flag("--all-poses", a.all_poses,
                "every shape's pose in every sample (with --stride 1: the full form)")
      ->excludes(only_moving);
}

namespace {

void addVerify(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "verify",
      "check a plan independently of the planner: parts placed once at their targets, joint\n"
      "limits and speeds, continuity, no collision at 1 cm / 0.5 degree resolution, grasps,\n"
      "handovers, support; and report the placement steps that would not stand without support.\n"
      "Exit code 0: the plan verifies; 1: violations (listed); 2: bad input");
  struct Args : VerifyArgs {
    std::string plan;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("plan", a->plan, "plan file (baustelle-plan JSON)")->required();
  addVerifyArgs(cmd, *a);
  cmd->callback([=] {
    *exit_code = runGuarded([&] {
      const verify::VerifyOptions options = verifyOptions(*a);
      const verify::PlanContext plan = verify::loadPlan(a->plan, a->design, dataDir());
      const verify::VerifyReport report = verify::verifyPlan(plan, options);
      if (!a->json.empty()) {
        nlohmann::json doc = verify::toJson(report);
        doc["plan"] = a->plan;
        doc["design"] = plan.design.name;
        writeJsonAtomically(doc, a->json);
      }
      std::string text = verify::toText(report);
      if (a->quiet) text = text.substr(0, text.find('\n') + 1);
      std::fputs(text.c_str(), stdout);
      return report.ok ? kOk : kNo;
    });
  });
}

void addExport(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "export",
      "write a plan for other programs: its shapes and their world poses per sample\n"
      "(--frames, baustelle-frames JSON), or the assembly with its placement order, steps and\n"
      "props and the robots' joint trajectories (--compas, COMPAS JSON for compas.json_load;\n"
      "compas_assembly Assembly, compas_fab JointTrajectory). Exit code 0: written; 2: bad input");
  struct Args : ExportArgs {
    std::string plan, compas;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("plan", a->plan, "plan file (baustelle-plan JSON)")->required();
  cmd->add_option("--frames", a->frames, "output file (baustelle-frames JSON)");
  cmd->add_option("--compas", a->compas,
                  "output file (COMPAS JSON: the design's blocks with the plan as node "
                  "attributes, a JointTrajectory per robot and phase; docs/plan-format.md)");
  addExportArgs(cmd, *a);
  cmd->callback([=] {
    *exit_code = runGuarded([&] {
      if (a->frames.empty() && a->compas.empty())
        throw std::invalid_argument(
            "export: give --frames FILE, --compas FILE or both (see --help)");
      if (a->frames.empty() && (cmd->count("--stride") > 0 || cmd->count("--only-moving") > 0 ||
                                cmd->count("--all-poses") > 0))
        throw std::invalid_argument(
            "export: --stride, --only-moving and --all-poses shape the frames: give --frames "
            "FILE (see --help)");
      for (const std::string* out : {&a->frames, &a->compas})
        if (!out->empty()) requireWritable(*out);
      const verify::PlanContext plan = verify::loadPlan(a->plan, a->design, dataDir());
      // Made first: a plan it refuses leaves no output at all.
      std::optional<nlohmann::json> compas;
      if (!a->compas.empty()) compas = verify::exportCompas(plan);
      if (!a->frames.empty()) {
        // Streamed: the pavilion's full export is too big for a JSON tree.
        const verify::FramesOptions options = a->framesOptions();
        writeFileAtomically(a->frames,
                            [&](std::ostream& out) { verify::writeFrames(plan, options, out); });
        std::printf("%s: frames of %d samples (stride %d, %s) written\n", a->frames.c_str(),
                    plan.numSamples(), options.stride,
                    options.only_moving ? "only moving" : "all poses");
      }
      if (compas) {
        writeFileAtomically(a->compas, compas->dump() + "\n");
        std::printf("%s: COMPAS assembly of %d blocks, %zu joint trajectories written\n",
                    a->compas.c_str(), plan.numParts(),
                    (*compas)["data"]["attributes"]["trajectories"].size());
      }
      return kOk;
    });
  });
}

}  // namespace

void addVerifyCommands(CLI::App& app, int* exit_code) {
  addVerify(app, exit_code);
  addExport(app, exit_code);
}

}  // namespace baustelle::cli
