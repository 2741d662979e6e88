// baustelle._core's plans: the planner run (the CLI's runPlan with a progress callback, Ctrl-C
// and the GIL released), the typed plan with numpy trajectories, the verifier and the frames
// export.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "cli/command.hpp"
#include "cli/plan_run.hpp"
#include "cli/verify_run.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "plan/plan_design.hpp"
#include "plan/plan_io.hpp"
#include "planner/statistics.hpp"
#include "python/common.hpp"
#include "verify/compas_export.hpp"
#include "verify/frames.hpp"
#include "verify/verify.hpp"

namespace baustelle::python {

namespace {

/// One robot's joint trajectory: the plan's time grid and a row of joint values per sample.
struct RobotTrajectory {
  std::string name, urdf, tool;
  std::vector<std::string> joints;
  std::vector<double> lower, upper;
  py::array_t<double> times, q;
};

py::array_t<double> vectorOf(const std::vector<double>& v) {
  return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
}

RobotTrajectory trajectoryOf(const PyPlan& p, int robot) {
  const plan::RobotRecord& r = p.plan.header.robots[robot];
  const plan::Trajectory& t = p.plan.trajectory;
  RobotTrajectory out{robotName(robot), r.urdf,  r.tool,        r.joints,
                      r.lower,          r.upper, vectorOf(t.t), {}};
  const auto n = static_cast<py::ssize_t>(t.t.size());
  const auto dof = static_cast<py::ssize_t>(r.joints.size());
  out.q = py::array_t<double>({n, dof});
  auto view = out.q.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i)
    for (py::ssize_t k = 0; k < dof; ++k) view(i, k) = t.q[robot][i][k];
  return out;
}

std::string planFile(const PyPlan& p) { return p.file.empty() ? "<plan>" : p.file; }

/// --design of verify and export: the Plan holds its design.
void refuseDesignFlag(const std::string& design) {
  if (!design.empty())
    throw InputError("--design", design,
                     "not here: the Plan holds its design (baustelle.read_plan(path, design) reads "
                     "a plan with another)");
}

verify::PlanContext contextOf(const PyPlan& p) {
  return verify::planContext(p.plan, planFile(p), *p.design.design, dataDirectory());
}

/// A plan file read, with its design: the given one (its hash checked), else the plan's own
/// (design.file or design.origin, as `baustelle verify PLAN` finds it).
PyPlan readPlan(const std::string& path, const std::optional<PyDesign>& design) {
  PyPlan p{plan::readPlanFile(path), {}, path};
  if (design) {
    plan::checkPlanDesign(p.plan.header, path, *design->design, design->design->source);
    p.design = *design;
  } else {
    Design found = plan::loadPlanDesign(p.plan.header, path, "");
    p.design = {std::make_shared<const Design>(std::move(found)),
                p.plan.header.design.file.value_or("")};
  }
  return p;
}

struct PlanOutcome {
  std::optional<PyPlan> plan;  ///< none when nothing was written (cancelled before a commit)
  bool cancelled = false;
  py::object error = py::none();  ///< what stopped the run (KeyboardInterrupt, the callback's)
  std::string out;
};

/// `baustelle plan` with argv as its flags, design (optional) instead of --design/--generate.
/// The GIL is released while planning; the progress callback and the signal check take it back
/// (between subgoals and candidates), and an exception in either stops the run where a kill
/// would, its plan file resumable.
PlanOutcome runPlan(const std::optional<PyDesign>& design, const std::vector<std::string>& argv,
                    const py::object& progress) {
  CLI::App cmd;
  cli::PlanArgs args;
  cli::addPlanArgs(&cmd, args);
  parseFlags(cmd, argv);
  const auto given = [&](const char* flag) { return cmd.get_option(flag)->count() > 0; };
  cli::PlanHooks hooks;
  if (design) {
    hooks.design = design->design.get();
    hooks.design_file = design->file;
  }
  std::optional<py::error_already_set> error;
  hooks.progress = [&](const planner::Progress& p) {
    py::gil_scoped_acquire gil;
    if (error || progress.is_none()) return;
    try {
      progress(p);
    } catch (py::error_already_set& e) {
      error = std::move(e);
    }
  };
  hooks.cancelled = [&] {
    py::gil_scoped_acquire gil;
    if (!error && PyErr_CheckSignals() != 0) error = py::error_already_set();
    return error.has_value();
  };
  cli::PlanRun run;
  {
    py::gil_scoped_release release;
    run = cli::runPlan(args, given, hooks);
  }
  PlanOutcome outcome;
  outcome.cancelled = run.result.cancelled;
  outcome.out = run.out;
  if (error) outcome.error = error->value();
  if (std::filesystem::is_regular_file(run.out)) {
    PyPlan p{plan::readPlanFile(run.out), {}, run.out};
    const std::string file = p.plan.header.design.file.value_or("");
    p.design = {std::make_shared<const Design>(std::move(run.design)), file};
    outcome.plan = std::move(p);
  }
  return outcome;
}

template <typename Args>
std::vector<std::pair<std::string, bool>> flagsWith(void (*add)(CLI::App*, Args&)) {
  CLI::App cmd;
  Args args;
  add(&cmd, args);
  return cli::flagsOf(cmd);
}

}  // namespace

void bindPlans(py::module_& m) {
  py::class_<planner::Progress>(m, "Progress")
      .def_readonly("placed", &planner::Progress::placed)
      .def_readonly("total", &planner::Progress::total)
      .def_readonly("subgoal", &planner::Progress::subgoal)
      .def_readonly("n_h", &planner::Progress::n_h)
      .def_readonly("elapsed", &planner::Progress::elapsed)
      .def_readonly("eta", &planner::Progress::eta)
      .def_readonly("message", &planner::Progress::message)
      .def("__repr__", [](const planner::Progress& p) {
        return fmt::format("<baustelle.Progress {}/{} parts, n_h {}, {:.1f} s: {}>", p.placed,
                           p.total, p.n_h, p.elapsed, p.message);
      });

  py::class_<RobotTrajectory>(m, "RobotTrajectory")
      .def_readonly("name", &RobotTrajectory::name)
      .def_readonly("urdf", &RobotTrajectory::urdf)
      .def_readonly("tool", &RobotTrajectory::tool)
      .def_readonly("joints", &RobotTrajectory::joints)
      .def_readonly("lower", &RobotTrajectory::lower)
      .def_readonly("upper", &RobotTrajectory::upper)
      .def_readonly("times", &RobotTrajectory::times)
      .def_readonly("q", &RobotTrajectory::q)
      .def("__repr__", [](const RobotTrajectory& r) {
        return fmt::format("<baustelle.RobotTrajectory {}: {} samples x {} joints>", r.name,
                           r.times.size(), r.joints.size());
      });

  py::class_<plan::Grasp>(m, "Grasp")
      .def_readonly("part", &plan::Grasp::part)
      .def_property_readonly("robot", [](const plan::Grasp& g) { return robotName(g.robot); })
      .def_readonly("t_begin", &plan::Grasp::t_begin)
      .def_readonly("t_end", &plan::Grasp::t_end)
      .def_readonly("p_HP", &plan::Grasp::p_HP)
      .def_readonly("q_HP", &plan::Grasp::q_HP)
      .def_readonly("subgoal", &plan::Grasp::subgoal)
      .def("__repr__", [](const plan::Grasp& g) {
        return fmt::format("<baustelle.Grasp {} by {}, t {:g}..{:g} s>", g.part, robotName(g.robot),
                           g.t_begin, g.t_end);
      });
  py::class_<plan::InsertionRecord>(m, "Insertion")
      .def_readonly("direction", &plan::InsertionRecord::direction)
      .def_readonly("distance", &plan::InsertionRecord::distance)
      .def_readonly("t_begin", &plan::InsertionRecord::t_begin);
  py::class_<plan::Placement>(m, "Placement")
      .def_readonly("part", &plan::Placement::part)
      .def_readonly("t", &plan::Placement::t)
      .def_readonly("subgoal", &plan::Placement::subgoal)
      .def_readonly("insertion", &plan::Placement::insertion)
      .def("__repr__", [](const plan::Placement& p) {
        return fmt::format("<baustelle.Placement {} at t {:g} s>", p.part, p.t);
      });
  py::class_<plan::Subgoal>(m, "Subgoal")
      .def_readonly("index", &plan::Subgoal::index)
      .def_readonly("n_h", &plan::Subgoal::n_h)
      .def_readonly("parts", &plan::Subgoal::parts)
      .def_readonly("skeleton", &plan::Subgoal::skeleton)
      .def_readonly("t_begin", &plan::Subgoal::t_begin)
      .def_readonly("t_end", &plan::Subgoal::t_end)
      .def_readonly("psi", &plan::Subgoal::psi)
      .def_property_readonly("bound_used",
                             [](const plan::Subgoal& s) { return boundName(s.bound_used); })
      .def_readonly("failed_horizons", &plan::Subgoal::failed_horizons)
      .def_readonly("seconds", &plan::Subgoal::total_seconds);
  py::class_<plan::Unplaced>(m, "Unplaced")
      .def_readonly("part", &plan::Unplaced::part)
      .def_readonly("reason", &plan::Unplaced::reason)
      .def("__repr__", [](const plan::Unplaced& u) {
        return fmt::format("<baustelle.Unplaced {}: {}>", u.part, u.reason);
      });
  py::class_<plan::Statistics>(m, "Statistics")
      .def_readonly("parts_placed", &plan::Statistics::parts_placed)
      .def_readonly("parts_total", &plan::Statistics::parts_total)
      .def_readonly("subgoals", &plan::Statistics::subgoals)
      .def_readonly("nlp_instances", &plan::Statistics::nlp_instances)
      .def_readonly("nlp_restarted_percent", &plan::Statistics::nlp_restarted_percent)
      .def_readonly("motion_problems", &plan::Statistics::motion_problems)
      .def_readonly("rrt_percent", &plan::Statistics::rrt_percent)
      .def_readonly("n_h", &plan::Statistics::n_h)
      .def_readonly("logic_stab_seconds", &plan::Statistics::logic_stab_seconds)
      .def_readonly("pose_seconds", &plan::Statistics::pose_seconds)
      .def_readonly("seq_seconds", &plan::Statistics::seq_seconds)
      .def_readonly("rrt_full_seconds", &plan::Statistics::rrt_full_seconds)
      .def_readonly("total_seconds", &plan::Statistics::total_seconds)
      .def("__str__", &planner::formatStatistics);

  py::class_<verify::Violation>(m, "Violation")
      .def_readonly("t", &verify::Violation::t)
      .def_readonly("kind", &verify::Violation::kind)
      .def_readonly("parts", &verify::Violation::parts)
      .def_readonly("message", &verify::Violation::message)
      .def("__repr__", [](const verify::Violation& v) {
        return fmt::format("<baustelle.Violation t={:.3f} s {} {}: {}>", v.t, v.kind, v.parts,
                           v.message);
      });
  py::class_<verify::VerifyReport>(m, "VerifyReport")
      .def_readonly("ok", &verify::VerifyReport::ok)
      .def_readonly("violations", &verify::VerifyReport::violations)
      .def_readonly("num_violations", &verify::VerifyReport::num_violations)
      .def_readonly("parts_placed", &verify::VerifyReport::parts_placed)
      .def_readonly("parts_total", &verify::VerifyReport::parts_total)
      .def_readonly("complete", &verify::VerifyReport::complete)
      .def_readonly("min_distance", &verify::VerifyReport::min_distance)
      .def_readonly("seconds", &verify::VerifyReport::seconds)
      .def("to_dict", [](const verify::VerifyReport& r) { return toPython(verify::toJson(r)); })
      .def("__str__", [](const verify::VerifyReport& r) { return verify::toText(r); })
      .def("__bool__", [](const verify::VerifyReport& r) { return r.ok; });

  py::class_<PyPlan>(m, "Plan")
      .def_property_readonly("complete", [](const PyPlan& p) { return p.plan.status.complete; })
      .def_property_readonly("seed", [](const PyPlan& p) { return p.plan.header.seed; })
      .def_property_readonly("options",
                             [](const PyPlan& p) { return toPython(p.plan.header.options); })
      .def_property_readonly("design", [](const PyPlan& p) { return p.design; })
      .def_property_readonly("file",
                             [](const PyPlan& p) -> std::optional<std::string> {
                               if (p.file.empty()) return std::nullopt;
                               return p.file;
                             })
      .def_readwrite("_file", &PyPlan::file)
      .def_property_readonly("order",
                             [](const PyPlan& p) {
                               std::vector<std::string> ids;
                               for (const plan::Placement& x : p.plan.placements)
                                 ids.push_back(x.part);
                               return ids;
                             })
      .def_property_readonly("times", [](const PyPlan& p) { return vectorOf(p.plan.trajectory.t); })
      .def_property_readonly("robots",
                             [](const PyPlan& p) {
                               py::dict out;
                               for (int r = 0; r < kNumRobots; ++r)
                                 out[robotName(r)] = trajectoryOf(p, r);
                               return out;
                             })
      .def_property_readonly("grasps", [](const PyPlan& p) { return p.plan.grasps; })
      .def_property_readonly("placements", [](const PyPlan& p) { return p.plan.placements; })
      .def_property_readonly("subgoals", [](const PyPlan& p) { return p.plan.subgoals; })
      .def_property_readonly("unplaced", [](const PyPlan& p) { return p.plan.status.unplaced; })
      .def_property_readonly("statistics", [](const PyPlan& p) { return p.plan.status.statistics; })
      .def("to_json", [](const PyPlan& p) { return plan::toText(p.plan); })
      .def(
          "save",
          [](const PyPlan& p, const std::string& path) { plan::writePlanFile(p.plan, path); },
          py::arg("path"))
      .def(
          "_verify",
          [](const PyPlan& p, const std::vector<std::string>& argv) {
            CLI::App cmd;
            cli::VerifyArgs args;
            cli::addVerifyArgs(&cmd, args);
            parseFlags(cmd, argv);
            refuseDesignFlag(args.design);
            const verify::VerifyOptions options = cli::verifyOptions(args);
            py::gil_scoped_release release;
            const verify::PlanContext context = contextOf(p);
            verify::VerifyReport report = verify::verifyPlan(context, options);
            if (!args.json.empty()) {
              nlohmann::json doc = verify::toJson(report);
              doc["plan"] = planFile(p);
              doc["design"] = context.design.name;
              cli::writeJsonAtomically(doc, args.json);
            }
            return report;
          },
          py::arg("argv"))
      .def(
          "_export_frames",
          [](const PyPlan& p, const std::string& path, const std::vector<std::string>& argv) {
            CLI::App cmd;
            cli::ExportArgs args;
            cli::addExportArgs(&cmd, args);
            parseFlags(cmd, argv);
            refuseDesignFlag(args.design);
            py::gil_scoped_release release;
            const verify::PlanContext context = contextOf(p);
            writeFileAtomically(path, [&](std::ostream& out) {
              verify::writeFrames(context, args.framesOptions(), out);
            });
          },
          py::arg("path"), py::arg("argv"))
      .def(
          "_export_compas",
          [](const PyPlan& p, const std::string& path) {
            requireWritable(path);
            py::gil_scoped_release release;
            const verify::PlanContext context = contextOf(p);
            writeFileAtomically(path, verify::exportCompas(context).dump() + "\n");
          },
          py::arg("path"))
      .def("__repr__", [](const PyPlan& p) {
        return fmt::format(
            "<baustelle.Plan of {} ({}, {}/{} parts, {} samples)>", p.design.design->name,
            p.plan.status.complete ? "complete" : "incomplete", p.plan.placements.size(),
            p.design.design->size(), p.plan.trajectory.t.size());
      });

  py::class_<PlanOutcome>(m, "_PlanOutcome")
      .def_readonly("plan", &PlanOutcome::plan)
      .def_readonly("cancelled", &PlanOutcome::cancelled)
      .def_readonly("error", &PlanOutcome::error)
      .def_readonly("out", &PlanOutcome::out);

  m.def("_plan", &runPlan, py::arg("design"), py::arg("argv"), py::arg("progress"));
  m.def("_read_plan", &readPlan, py::arg("path"), py::arg("design"));
  m.def("_plan_flags", [] { return flagsWith<cli::PlanArgs>(&cli::addPlanArgs); });
  m.def("_verify_flags", [] { return flagsWith<cli::VerifyArgs>(&cli::addVerifyArgs); });
  m.def("_export_flags", [] { return flagsWith<cli::ExportArgs>(&cli::addExportArgs); });
}

}  // namespace baustelle::python
