// `baustelle plan`'s flags and run, shared by the CLI and the Python module (plan_run.hpp).
#include "cli/plan_run.hpp"

#include <fmt/format.h>

#include <array>
#include <filesystem>
#include <memory>
#include <optional>

#include "cli/command.hpp"
#include "cli/number_option.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"
#include "logic/construction.hpp"
#include "logic/pddl_parser.hpp"
#include "plan/plan_design.hpp"
#include "plan/plan_io.hpp"
#include "robot/team.hpp"
#include "robot/urdf.hpp"
#include "verify/plan.hpp"
#include "verify/verify.hpp"

namespace baustelle::cli {

namespace {

/// The design of a fresh run: --design FILE, --generate NAME, or the default pavilion.
Design chooseDesign(const std::string& file, const std::string& generator,
                    const std::vector<std::string>& params, std::uint64_t design_seed) {
  if (!file.empty()) return loadDesign(file);
  if (!generator.empty())
    return generateDesign(generator, parseParams(generator, params), design_seed);
  return generateDesign("buga", {}, 1);
}

/// A robot given as --crane/--mobile: its path relative to the data directory (what the plan
/// records, and the verifier and --resume read) and the path to read now. An absolute path must
/// lie in the data directory; a relative one may not lead out of it.
struct RobotFile {
  std::string relative, path;
};
RobotFile robotFile(const std::string& flag, const std::string& value) {
  const std::filesystem::path data = dataDir();
  std::string relative = value;
  if (std::filesystem::path(value).is_absolute()) {
    if (!isInsideFolder(value, data.string()))
      throw InputError(flag, value,
                       fmt::format("not inside the data directory {} (plans name robots relative "
                                   "to it: put the URDF there, or set BAUSTELLE_DATA)",
                                   data.string()));
    relative = std::filesystem::path(value)
                   .lexically_normal()
                   .lexically_relative((std::filesystem::current_path() / data).lexically_normal())
                   .string();
  }
  const std::optional<std::string> below = pathBelow(relative);
  if (!below)
    throw InputError(flag, value,
                     fmt::format("not a path inside the data directory {}", data.string()));
  return {*below, (data / *below).string()};
}

/// The flags of the options a plan records (planner/options.hpp toJson keys; --no-rrt is "rrt").
constexpr std::array<std::pair<const char*, const char*>, 33> kRecordedOptions = {{
    {"--psi", "psi"},
    {"--n-max", "n_max"},
    {"--expansions", "expansions"},
    {"--min-candidates", "min_candidates"},
    {"--epsilon", "epsilon"},
    {"--max-candidates", "max_candidates"},
    {"--no-rrt", "rrt"},
    {"--rrt-iterations", "rrt_iterations"},
    {"--rrt-retry-iterations", "rrt_retry_iterations"},
    {"--retry-restarts", "retry_restarts"},
    {"--rrt-resolution", "rrt_resolution"},
    {"--part-scale", "part_scale"},
    {"--n-t", "n_t"},
    {"--phase-duration", "phase_duration"},
    {"--max-restarts", "max_restarts"},
    {"--robot-margin", "robot_margin"},
    {"--placing-margin", "placing_margin"},
    {"--gripper-margin", "gripper_margin"},
    {"--part-margin", "part_margin"},
    {"--contact-tolerance", "contact_tolerance"},
    {"--insertion-distance", "insertion_distance"},
    {"--max-insertion-distance", "max_insertion_distance"},
    {"--insertion-slices", "insertion_slices"},
    {"--min-insertion-up", "min_insertion_up"},
    {"--min-insertion-angle", "min_insertion_angle"},
    {"--stability", "stability"},
    {"--mu", "mu"},
    {"--bolt-tension", "bolt_tension"},
    {"--ground-bolt-tension", "ground_bolt_tension"},
    {"--prop-capacity", "prop_capacity"},
    {"--prop-max-length", "prop_max_length"},
    {"--prop-radius", "prop_radius"},
    {"--prop-event-seconds", "prop_event_seconds"},
}};

[[noreturn]] void conflict(const std::string& flag, const std::string& given,
                           const std::string& recorded, const std::string& plan_file) {
  throw InputError(flag, abbreviated(given),
                   fmt::format("conflicts with {} recorded in {} (--resume continues with what the "
                               "plan records: leave the option out)",
                               abbreviated(recorded), plan_file));
}

/// The planner's and the bounds' options as flags of cmd. Ranges: planner::validate (the same
/// for options read from a plan).
void addPlannerOptions(CLI::App* cmd, planner::PlannerOptions& o) {
  const Interval any = Interval::finite();
  addInteger(cmd, "--n-max", o.n_max, "longest horizon (parts per subgoal)");
  addInteger(cmd, "--expansions", o.max_expansions, "logic expansions per subgoal");
  addInteger(cmd, "--min-candidates", o.min_candidates, "minimum |B'| of the epsilon rule");
  addNumber(cmd, "--epsilon", o.epsilon, "psi gap of the epsilon rule", any);
  addInteger(cmd, "--max-candidates", o.max_candidates, "candidates tried per subgoal at n_h > 1");
  addInteger(cmd, "--rrt-iterations", o.rrt.max_iterations,
             "RRT-Connect iterations per phase (P_RRT's budget)");
  addInteger(cmd, "--rrt-retry-iterations", o.rrt_retry_iterations,
             "RRT-Connect iterations per phase when a part that failed before is retried");
  addInteger(cmd, "--retry-restarts", o.retry_restarts,
             "P_pose and P_seq restarts when a part that failed before is retried");
  addNumber(cmd, "--rrt-resolution", o.rrt.resolution,
            "m of tool travel between checked states in P_RRT", any);
  addNumber(cmd, "--part-scale", o.part_scale, "scale of the parts about their centroid", any);
  addNumber(cmd, "--min-insertion-up", o.min_insertion_up,
            "defer a part while it would leave a neighbour's insertion less upward than this", any);
  addNumber(cmd, "--min-insertion-angle", o.min_insertion_angle,
            "defer a part while it would leave a neighbour's insertion within this many degrees "
            "of a contact plane",
            any);
  addNumber(cmd, "--mu", o.mu,
            "friction coefficient of every interface (default: the design's, "
            "docs/design-format.md)",
            any);
  addNumber(cmd, "--bolt-tension", o.bolt_tension,
            "N of tension every part-part interface carries (default: the design's)", any);
  addNumber(cmd, "--ground-bolt-tension", o.ground_bolt_tension,
            "N of tension every ground interface carries (default: the design's)", any);
  addNumber(cmd, "--prop-capacity", o.props.capacity, "N a temporary prop carries", any);
  addNumber(cmd, "--prop-max-length", o.props.max_length, "m: the longest temporary prop", any);
  addNumber(cmd, "--prop-radius", o.props.radius, "m: a temporary prop's radius", any);
  addNumber(cmd, "--prop-event-seconds", o.props.event_seconds,
            "s the crew takes to install or remove one prop (the robots rest)", any);
  komo::KomoOptions& k = o.bound.komo;
  addNumber(cmd, "--robot-margin", k.robot_margin, "m robot bodies in transit keep from everything",
            any);
  addNumber(cmd, "--placing-margin", k.placing_margin,
            "m the mobile robot's bodies keep from the structure where it places a part", any);
  addNumber(cmd, "--gripper-margin", k.gripper_margin,
            "m the mobile robot's gripper keeps from the other parts where it places one", any);
  addNumber(cmd, "--part-margin", k.part_margin, "m held parts in transit keep from everything",
            any);
  addNumber(cmd, "--contact-tolerance", k.contact_tolerance,
            "m of penetration allowed between a part and its interface partners", any);
  addNumber(cmd, "--insertion-distance", k.insertion_distance,
            "m of straight insertion along the part's insertion direction (0: none)", any);
  addNumber(cmd, "--max-insertion-distance", k.max_insertion_distance,
            "m the insertion may grow to while its start is within --placing-margin of a partner",
            any);
  addInteger(cmd, "--insertion-slices", k.insertion_slices,
             "P_full slices of the place phase on the insertion line");
  addInteger(cmd, "--n-t", o.bound.komo.slices_per_phase, "P_full slices per phase");
  addNumber(cmd, "--phase-duration", o.bound.komo.phase_duration,
            "nominal duration of a phase, s (stretched to respect velocity limits)", any);
  addInteger(cmd, "--max-restarts", o.bound.max_restarts, "stochastic restarts per P_pose/P_seq");
}

}  // namespace

void addPlanArgs(CLI::App* cmd, PlanArgs& a) {
  a.domain = dataPath("domains/construction.pddl");
  cmd->add_option("--design", a.design, "design file (baustelle JSON, OBJ or COMPAS JSON)");
  cmd->add_option("--generate", a.generate,
                  "plan a generated design: buga, wall, arch, dome, tower");
  cmd->add_option("--param", a.params, "generator parameter NAME=VALUE (repeatable)");
  addInteger(cmd, "--design-seed", a.design_seed, "seed of the generated design");
  cmd->add_option("--out", a.out, "plan file to write (default: the --resume file)");
  cmd->add_option("--resume", a.resume,
                  "continue the plan in this file from its last committed subgoal (it must verify; "
                  "its options, seed, robots and domain are used)");
  addInteger(cmd, "--seed", a.seed, "random seed of the planner");
  addInteger(cmd, "--threads", a.options.threads,
             "threads to plan with (default: the machine's cores); the plan is the same for any "
             "number");
  cmd->add_option("--psi", a.psi, "stability ranking: neighbors, statics, equilibrium, none")
      ->capture_default_str();
  cmd->add_option("--stability", a.stability,
                  "certify: every state stands, on the fewest temporary props; rank: psi only "
                  "ranks (the reference paper)")
      ->capture_default_str();
  addPlannerOptions(cmd, a.options);
  cmd->add_flag("--no-rrt", a.no_rrt, "never fall back to P_RRT when P_full fails");
  cmd->add_option("--crane", a.crane_urdf, "crane URDF, relative to the data directory")
      ->capture_default_str();
  cmd->add_option("--mobile", a.mobile_urdf, "mobile robot URDF, relative to the data directory")
      ->capture_default_str();
  cmd->add_option("--domain", a.domain, "PDDL domain file")->capture_default_str();
  cmd->add_flag("--no-progress", a.quiet_progress, "no progress output");
}

planner::PlannerOptions plannerOptions(const PlanArgs& a) {
  const std::optional<PsiKind> psi = parsePsiKind(a.psi);
  if (!psi)
    throw InputError("--psi", a.psi, "unknown (use neighbors, statics, equilibrium or none)");
  const std::optional<planner::StabilityMode> stability = planner::parseStabilityMode(a.stability);
  if (!stability) throw InputError("--stability", a.stability, "unknown (use certify or rank)");
  planner::PlannerOptions options = a.options;
  options.psi = *psi;
  options.stability = *stability;
  options.use_rrt = !a.no_rrt;
  return options;
}

PlanRun runPlan(const PlanArgs& a, const std::function<bool(const char*)>& given,
                const PlanHooks& hooks) {
  if (!a.design.empty() && !a.generate.empty())
    throw InputError("--design", a.design, "give either --design or --generate, not both");
  if (hooks.design && a.resume.empty() && (!a.design.empty() || !a.generate.empty()))
    throw InputError(a.design.empty() ? "--generate" : "--design",
                     a.design.empty() ? a.generate : a.design,
                     "give either a design or --design/--generate, not both");
  if (a.out.empty() && a.resume.empty())
    throw InputError("--out", "", "required (or --resume PLAN to continue that file)");
  const std::string out = a.out.empty() ? a.resume : a.out;
  requireWritable(out);  // before planning, not after the first subgoal
  const planner::PlannerOptions options = plannerOptions(a);

  // What the run plans with: from the options, or (--resume) from the plan, which must
  // verify, and whose records the options given with it may not contradict.
  std::unique_ptr<verify::PlanContext> resumed;
  Design design;
  std::string design_file, domain_file, domain_text;
  RobotFile crane_file, mobile_file;
  if (a.resume.empty()) {
    planner::validate(options);
    if (hooks.design) {
      design = *hooks.design;
      design_file = hooks.design_file;
    } else {
      design = chooseDesign(a.design, a.generate, a.params, a.design_seed);
      if (!a.design.empty()) design_file = a.design;
    }
    crane_file = robotFile("--crane", a.crane_urdf);
    mobile_file = robotFile("--mobile", a.mobile_urdf);
    domain_file = a.domain;
    domain_text = readTextFile(a.domain, limits::kPddlBytes);
  } else {
    // The plan's own problems first (it may not be a plan at all), then its consistency.
    plan::Plan read = plan::readPlanFile(a.resume);
    for (const char* flag : {"--generate", "--param", "--design-seed"})
      if (given(flag))
        throw InputError(flag, "",
                         "not with --resume: the plan records its design (--design FILE "
                         "stands in for a design file that has moved)");
    resumed = std::make_unique<verify::PlanContext>(
        hooks.design ? verify::planContext(std::move(read), a.resume, *hooks.design, dataDir())
                     : verify::planContext(std::move(read), a.resume, a.design, dataDir()));
    verify::VerifyOptions check;
    check.allow_incomplete = true;
    check.stability = false;
    const verify::VerifyReport report = verify::verifyPlan(*resumed, check);
    if (!report.ok) {
      const verify::Violation& v = report.violations.front();
      throw InputError(a.resume, "",
                       fmt::format("does not verify, so it cannot be resumed: {} violation{}, "
                                   "the first at t = {:.3f} s: {} {}: {} (see baustelle verify "
                                   "--partial {})",
                                   report.num_violations, report.num_violations == 1 ? "" : "s",
                                   v.t, v.kind, v.parts, v.message, a.resume));
    }
    const plan::Header& h = resumed->plan.header;
    if (given("--seed") && a.seed != h.seed)
      conflict("--seed", std::to_string(a.seed), std::to_string(h.seed), a.resume);
    const nlohmann::json stored = planner::toJson(planner::optionsFromJson(h.options, a.resume));
    const nlohmann::json asked = planner::toJson(options);
    for (const auto& [flag, key] : kRecordedOptions)
      if (given(flag) && asked.at(key) != stored.at(key))
        conflict(flag, asked.at(key).dump(), stored.at(key).dump(), a.resume);
    const plan::RobotRecord* records[] = {&h.robots[kCrane], &h.robots[kMobile]};
    RobotFile* files[] = {&crane_file, &mobile_file};
    const char* flags[] = {"--crane", "--mobile"};
    const std::string* values[] = {&a.crane_urdf, &a.mobile_urdf};
    for (int r = 0; r < kNumRobots; ++r) {
      *files[r] = robotFile(std::string("plan's ") + robotName(r), records[r]->urdf);
      if (given(flags[r]) && robotFile(flags[r], *values[r]).relative != files[r]->relative)
        conflict(flags[r], *values[r], records[r]->urdf, a.resume);
    }
    if (h.domain) {
      domain_file = h.domain->file;
      domain_text = h.domain->text;
      if (given("--domain") &&
          fnv1a64(readTextFile(a.domain, limits::kPddlBytes)) != h.domain->hash)
        conflict("--domain", a.domain, fmt::format("the domain of {}", h.domain->file), a.resume);
    } else if (given("--domain")) {
      domain_file = a.domain;
      domain_text = readTextFile(a.domain, limits::kPddlBytes);
    } else {
      throw InputError(a.resume, "/domain",
                       "missing: the plan was written before plans recorded their domain; "
                       "pass --domain FILE, the domain it was made with");
    }
    design = resumed->design;
    if (h.design.file) design_file = *h.design.file;
  }
  const RobotModel crane = resumed ? resumed->crane : loadUrdf(crane_file.path);
  const RobotModel mobile = resumed ? resumed->mobile : loadUrdf(mobile_file.path);
  const std::string domain_source =
      resumed && resumed->plan.header.domain ? a.resume + " /domain/text" : domain_file;
  const logic::Domain domain = logic::parseDomain(domain_text, domain_source);

  planner::PlanInput in;
  in.design = &design;
  in.design_file = design_file;
  in.crane = &crane;
  in.mobile = &mobile;
  in.crane_urdf = crane_file.relative;
  in.mobile_urdf = mobile_file.relative;
  in.crane_urdf_text = readTextFile(crane_file.path, limits::kUrdfBytes);
  in.mobile_urdf_text = readTextFile(mobile_file.path, limits::kUrdfBytes);
  in.domain = &domain;
  in.domain_file = domain_file;
  in.domain_text = domain_text;

  PlanRun run;
  run.out = out;
  run.result = planner::runPlanner(in, options, a.seed, out, resumed ? &resumed->plan : nullptr,
                                   a.resume, hooks.progress, hooks.cancelled);
  run.design = std::move(design);
  return run;
}

}  // namespace baustelle::cli
