// `baustelle plan`: the LGP planner over a whole design, writing the plan file
// (docs/plan-format.md) after every committed subgoal; `--resume` continues a killed run.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"
#include "logic/construction.hpp"
#include "logic/pddl_parser.hpp"
#include "plan/plan_design.hpp"
#include "plan/plan_io.hpp"
#include "planner/planner.hpp"
#include "planner/statistics.hpp"
#include "robot/urdf.hpp"

namespace baustelle::cli {

namespace {

/// The design to plan: --design FILE, --generate NAME, the resumed plan's own record, or the
/// default pavilion.
Design chooseDesign(const std::string& file, const std::string& generator,
                    const std::vector<std::string>& params, std::uint64_t design_seed,
                    const plan::Plan* resume, const std::string& resume_file,
                    std::string& design_file) {
  if (!file.empty()) {
    design_file = file;
    return loadDesign(file);
  }
  if (!generator.empty())
    return generateDesign(generator, parseParams(generator, params), design_seed);
  if (resume) {
    if (resume->header.design.file) design_file = *resume->header.design.file;
    return plan::loadPlanDesign(resume->header, resume_file, "", false);
  }
  return generateDesign("buga", {}, 1);
}

/// "[######......] 120/376 parts  n_h 1  12.3 s  ETA 25 s" on a terminal, plain lines otherwise.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(bool enabled) : enabled_(enabled), tty_(::isatty(2) != 0) {}
  ~ProgressPrinter() { finish(); }

  void operator()(const planner::Progress& p) {
    if (!enabled_) return;
    const int width = 30;
    const int filled = p.total > 0 ? width * p.placed / p.total : 0;
    const std::string eta =
        p.placed > 0 && p.placed < p.total ? fmt::format("  ETA {:.0f} s", p.eta) : "";
    if (tty_) {
      std::fprintf(stderr, "\r[%s%s] %d/%d parts  n_h %d  %.1f s%s   ",
                   std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(),
                   p.placed, p.total, p.n_h, p.elapsed, eta.c_str());
      dirty_ = true;
    } else {
      std::fprintf(stderr, "plan: %d/%d parts, n_h %d, %.1f s%s: %s\n", p.placed, p.total, p.n_h,
                   p.elapsed, eta.c_str(), p.message.c_str());
    }
    std::fflush(stderr);
  }
  void finish() {
    if (dirty_) std::fprintf(stderr, "\n");
    dirty_ = false;
  }

 private:
  bool enabled_, tty_;
  bool dirty_ = false;
};

}  // namespace

void addPlanCommand(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "plan",
      "plan the construction of a whole design (LGP: logic, stability ranking, geometric bounds)\n"
      "and write the plan file (docs/plan-format.md) after every committed subgoal.\n"
      "Without --design/--generate: the default pavilion (buga, seed 1).\n"
      "Exit code 0: every part placed; 1: some parts could not be placed (listed, with the\n"
      "reason; the plan of the rest is kept); 2: bad input");
  struct Args {
    std::string design, generate, out, resume;
    std::vector<std::string> params;
    std::uint64_t design_seed = 1, seed = 1;
    std::string psi = "neighbors";
    planner::PlannerOptions options;
    bool no_rrt = false;
    std::string crane_urdf = "robots/crane.urdf", mobile_urdf = "robots/mobile.urdf";
    std::string domain = logic::kConstructionDomainPath;
    bool quiet_progress = false;
  };
  auto a = std::make_shared<Args>();
  a->domain = dataPath("domains/construction.pddl");
  cmd->add_option("--design", a->design, "design file (baustelle JSON, OBJ or COMPAS JSON)");
  cmd->add_option("--generate", a->generate,
                  "plan a generated design: buga, wall, arch, dome, tower");
  cmd->add_option("--param", a->params, "generator parameter NAME=VALUE (repeatable)");
  cmd->add_option("--design-seed", a->design_seed, "seed of the generated design")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "plan file to write (default: the --resume file)");
  cmd->add_option("--resume", a->resume,
                  "continue the plan in this file from its last committed subgoal (its options and "
                  "seed are used)");
  cmd->add_option("--seed", a->seed, "random seed of the planner")->capture_default_str();
  cmd->add_option("--psi", a->psi, "stability ranking: neighbors, statics, equilibrium, none")
      ->capture_default_str();
  cmd->add_option("--n-max", a->options.n_max, "longest horizon (parts per subgoal)")
      ->capture_default_str();
  cmd->add_option("--expansions", a->options.max_expansions, "logic expansions per subgoal")
      ->capture_default_str();
  cmd->add_option("--min-candidates", a->options.min_candidates, "minimum |B'| of the epsilon rule")
      ->capture_default_str();
  cmd->add_option("--epsilon", a->options.epsilon, "psi gap of the epsilon rule")
      ->capture_default_str();
  cmd->add_option("--max-candidates", a->options.max_candidates,
                  "candidates tried per subgoal at n_h > 1")
      ->capture_default_str();
  cmd->add_flag("--no-rrt", a->no_rrt, "never fall back to P_RRT when P_full fails");
  cmd->add_option("--rrt-iterations", a->options.rrt.max_iterations,
                  "RRT-Connect iterations per phase (P_RRT's budget)")
      ->capture_default_str();
  cmd->add_option("--rrt-retry-iterations", a->options.rrt_retry_iterations,
                  "RRT-Connect iterations per phase when a part that failed before is retried")
      ->capture_default_str();
  cmd->add_option("--retry-restarts", a->options.retry_restarts,
                  "P_pose and P_seq restarts when a part that failed before is retried")
      ->capture_default_str();
  cmd->add_option("--rrt-resolution", a->options.rrt.resolution,
                  "m of tool travel between checked states in P_RRT")
      ->capture_default_str();
  cmd->add_option("--part-scale", a->options.part_scale, "scale of the parts about their centroid")
      ->capture_default_str();
  komo::KomoOptions& k = a->options.bound.komo;
  cmd->add_option("--robot-margin", k.robot_margin,
                  "m robot bodies in transit keep from everything")
      ->capture_default_str();
  cmd->add_option("--placing-margin", k.placing_margin,
                  "m the mobile robot's bodies keep from the structure where it places a part")
      ->capture_default_str();
  cmd->add_option("--gripper-margin", k.gripper_margin,
                  "m the mobile robot's gripper keeps from the other parts where it places one")
      ->capture_default_str();
  cmd->add_option("--part-margin", k.part_margin, "m held parts in transit keep from everything")
      ->capture_default_str();
  cmd->add_option("--contact-tolerance", k.contact_tolerance,
                  "m of penetration allowed between a part and its interface partners")
      ->capture_default_str();
  cmd->add_option("--insertion-distance", k.insertion_distance,
                  "m of straight insertion along the part's insertion direction (0: none)")
      ->capture_default_str();
  cmd->add_option("--insertion-slices", k.insertion_slices,
                  "P_full slices of the place phase on the insertion line")
      ->capture_default_str();
  cmd->add_option("--n-t", a->options.bound.komo.slices_per_phase, "P_full slices per phase")
      ->capture_default_str();
  cmd->add_option("--phase-duration", a->options.bound.komo.phase_duration,
                  "nominal duration of a phase, s (stretched to respect velocity limits)")
      ->capture_default_str();
  cmd->add_option("--max-restarts", a->options.bound.max_restarts,
                  "stochastic restarts per P_pose/P_seq")
      ->capture_default_str();
  cmd->add_option("--crane", a->crane_urdf, "crane URDF, relative to the data directory")
      ->capture_default_str();
  cmd->add_option("--mobile", a->mobile_urdf, "mobile robot URDF, relative to the data directory")
      ->capture_default_str();
  cmd->add_option("--domain", a->domain, "PDDL domain file")->capture_default_str();
  cmd->add_flag("--no-progress", a->quiet_progress, "no progress output");

  cmd->callback([a, exit_code, &app] {
    *exit_code = runGuarded([&]() -> int {
      if (!a->design.empty() && !a->generate.empty())
        throw InputError("--design", a->design, "give either --design or --generate, not both");
      if (a->out.empty() && a->resume.empty())
        throw InputError("--out", "", "required (or --resume PLAN to continue that file)");
      const std::string out = a->out.empty() ? a->resume : a->out;
      std::unique_ptr<plan::Plan> resume;
      if (!a->resume.empty()) resume = std::make_unique<plan::Plan>(plan::readPlanFile(a->resume));

      const std::optional<PsiKind> psi = parsePsiKind(a->psi);
      if (!psi)
        throw InputError("--psi", a->psi, "unknown (use neighbors, statics, equilibrium or none)");
      a->options.psi = *psi;
      a->options.use_rrt = !a->no_rrt;
      if (!resume) planner::validate(a->options);

      std::string design_file;
      const Design design = chooseDesign(a->design, a->generate, a->params, a->design_seed,
                                         resume.get(), a->resume, design_file);
      const std::string crane_path = dataPath(a->crane_urdf),
                        mobile_path = dataPath(a->mobile_urdf);
      const RobotModel crane = loadUrdf(crane_path);
      const RobotModel mobile = loadUrdf(mobile_path);
      const logic::Domain domain = logic::parseDomainFile(a->domain);

      planner::PlanInput in;
      in.design = &design;
      in.design_file = design_file;
      in.crane = &crane;
      in.mobile = &mobile;
      in.crane_urdf = a->crane_urdf;
      in.mobile_urdf = a->mobile_urdf;
      in.crane_urdf_text = readTextFile(crane_path);
      in.mobile_urdf_text = readTextFile(mobile_path);
      in.domain = &domain;

      const bool quiet = app.get_option("--quiet")->count() > 0;
      ProgressPrinter printer(!quiet && !a->quiet_progress);
      const planner::PlanResult r =
          planner::runPlanner(in, a->options, a->seed, out, resume.get(), a->resume,
                              [&](const planner::Progress& p) { printer(p); });
      printer.finish();
      if (!quiet) {
        std::printf("%s", planner::formatStatistics(r.statistics).c_str());
        std::printf("plan: %s (%s, %d/%d parts, %.1f s)\n", out.c_str(),
                    r.complete ? "complete" : "incomplete", r.placed, r.total, r.seconds);
      }
      if (!r.complete) {
        std::fprintf(stderr, "error: %zu parts could not be placed:\n", r.unplaced.size());
        for (const plan::Unplaced& u : r.unplaced)
          std::fprintf(stderr, "  %s: %s\n", u.part.c_str(), u.reason.c_str());
        return kNo;
      }
      return kOk;
    });
  });
}

}  // namespace baustelle::cli
