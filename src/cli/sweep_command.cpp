// `baustelle sweep SPEC --out DIR`: a grid of plan runs (cli/sweep_spec.hpp). Every run is one
// `baustelle sweep run-one DIR ID` (a hidden subcommand): `baustelle plan` then `baustelle verify
// --partial`, each in its own process, then run.json. The three runners only decide where and
// how many at a time run-one runs: on this machine (local), through GNU parallel (parallel), as
// the tasks of a Slurm job array (slurm). A run's folder is named by the hash of its inputs; a
// run whose run.json exists is skipped, so a killed sweep run again does only the missing runs.
// `sweep status DIR` tells each run's state, `sweep collect DIR` gathers the runs into one table
// (CSV, JSON) and the reference paper's Table I figure (SVG).
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "cli/command.hpp"
#include "cli/number_option.hpp"
#include "cli/sweep_spec.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"
#include "core/limits.hpp"
#include "plan/plan_io.hpp"
#include "planner/options.hpp"
#include "report/run_report.hpp"

extern char** environ;

namespace baustelle::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// This program (the runners start it again for every run, run-one for every plan and verify).
std::string selfPath() { return fs::read_symlink("/proc/self/exe").string(); }

std::string hostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "unknown";
  return name;
}

/// Starts argv (argv[0] a path, or with search_path a name looked up in PATH) with its stdout and
/// stderr to log (empty: this process's); the process id.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log,
            bool search_path = false) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (!log.empty()) {
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
  }
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = search_path
                     ? posix_spawnp(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ)
                     : posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    throw InputError(argv[0], "",
                     fmt::format("cannot start it: {}{}", std::strerror(rc),
                                 search_path && rc == ENOENT
                                     ? " (not installed? scripts/install-deps.sh installs it)"
                                     : ""));
  return pid;
}

int exitCode(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Waits for the process pid; its exit code (128 + the signal that killed it).
int waitFor(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error("sweep: waitpid failed");
  return exitCode(status);
}

fs::path runDir(const std::string& out, const std::string& id) {
  return fs::path(out) / "runs" / id;
}

/// What run-one needs of a run, written by the sweep into its folder before any runner starts:
/// its id, design, axes' values, plan flags, and the working directory its paths are relative to.
json runArgs(const SweepRun& run) {
  json values = json::object();
  for (const auto& [flag, v] : run.values) values[flag] = v;
  return {{"format", "baustelle-sweep-args"},
          {"version", 1},
          {"id", run.id},
          {"design", run.design},
          {"values", values},
          {"argv", run.argv},
          {"cwd", fs::current_path().string()}};
}

/// What a key of a sweep's file holds.
enum class Kind { kString, kInteger, kObject, kStrings };

/// The sweep's file at path: a JSON object of the given "format" with every key of keys of its
/// kind. Throws InputError(path, "/KEY", problem) otherwise (a file edited or cut short by hand).
json readSweepFile(const fs::path& path, const std::string& format,
                   const std::vector<std::pair<const char*, Kind>>& keys) {
  const std::string file = path.string();
  json doc = readJsonFile(file, limits::kDefaultBytes);
  if (!doc.is_object() || doc.value("format", json()) != format)
    throw InputError(file, "/format",
                     fmt::format("expected \"{}\" (written by baustelle sweep)", format));
  for (const auto& [key, kind] : keys) {
    const json* v = doc.contains(key) ? &doc[key] : nullptr;
    const bool ok =
        v && (kind == Kind::kString    ? v->is_string()
              : kind == Kind::kInteger ? v->is_number_integer()
              : kind == Kind::kObject
                  ? v->is_object()
                  : v->is_array() && std::all_of(v->begin(), v->end(),
                                                 [](const json& a) { return a.is_string(); }));
    if (!ok)
      throw InputError(file, std::string("/") + key,
                       kind == Kind::kString    ? "expected a string"
                       : kind == Kind::kInteger ? "expected a whole number"
                       : kind == Kind::kObject  ? "expected an object"
                                                : "expected an array of strings");
  }
  return doc;
}

/// run.json: what run-one writes last.
json readRunFile(const fs::path& dir) {
  return readSweepFile(dir / "run.json", "baustelle-sweep-run",
                       {{"id", Kind::kString},
                        {"design", Kind::kString},
                        {"values", Kind::kObject},
                        {"plan_exit", Kind::kInteger},
                        {"verify_exit", Kind::kInteger},
                        {"machine", Kind::kString},
                        {"concurrent_runs", Kind::kInteger}});
}

/// args.json: what the sweep writes before a runner starts.
json readArgsFile(const fs::path& dir) {
  return readSweepFile(dir / "args.json", "baustelle-sweep-args",
                       {{"id", Kind::kString},
                        {"design", Kind::kString},
                        {"values", Kind::kObject},
                        {"argv", Kind::kStrings},
                        {"cwd", Kind::kString}});
}

/// A run's state as `sweep status` tells it.
struct RunState {
  std::string id, design;
  std::string state;  ///< "done", "failed", "running", "pending"
  int plan_exit = -1, verify_exit = -1;
  std::string host;          ///< where it ran or runs ("" pending)
  bool interrupted = false;  ///< pending: started on this machine by a process that is gone
};

/// Done: run.json with plan and verify exit 0; failed: run.json otherwise; running: the started
/// marker run-one writes first, from a process that still exists (known only on this machine:
/// another host's marker counts as running); pending: neither.
RunState runState(const fs::path& dir) {
  RunState s;
  s.id = dir.filename().string();
  if (fs::exists(dir / "run.json")) {
    const json run = readRunFile(dir);
    s.design = run.at("design").get<std::string>();
    s.plan_exit = run.at("plan_exit").get<int>();
    s.verify_exit = run.at("verify_exit").get<int>();
    s.host = run.at("machine").get<std::string>();
    s.state = s.plan_exit == 0 && s.verify_exit == 0 ? "done" : "failed";
    return s;
  }
  if (fs::exists(dir / "args.json")) s.design = readArgsFile(dir).at("design").get<std::string>();
  s.state = "pending";
  if (fs::exists(dir / "started")) {
    const json started = readSweepFile(dir / "started", "baustelle-sweep-started",
                                       {{"machine", Kind::kString}, {"pid", Kind::kInteger}});
    const std::string host = started.at("machine").get<std::string>();
    const auto pid = started.at("pid").get<std::int64_t>();
    if (pid <= 0 || pid > std::numeric_limits<pid_t>::max())
      throw InputError((dir / "started").string(), "/pid", "expected a process id");
    const bool gone =
        host == hostName() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
    if (gone) {
      s.interrupted = true;
    } else {
      s.state = "running";
      s.host = host;
    }
  }
  return s;
}

/// The runs of the sweep's folder out (those with args.json or run.json), in the order of their
/// ids.
std::vector<fs::path> runDirs(const std::string& out) {
  const fs::path runs = fs::path(out) / "runs";
  if (!fs::is_directory(runs)) throw InputError(out, "", "no runs/ folder: not a sweep's output");
  std::vector<fs::path> dirs;
  for (const auto& entry : fs::directory_iterator(runs))
    if (fs::exists(entry.path() / "run.json") || fs::exists(entry.path() / "args.json"))
      dirs.push_back(entry.path());
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

/// One run (`sweep run-one`): writes the started marker, runs `baustelle plan` (plan.log) and, when
/// it wrote a plan, `baustelle verify --partial` (verify.log), then run.json with both exit codes
/// and concurrent (the runs at a time of its runner). kOk when the plan is complete and verifies.
/// A run already done is left as it is.
int runOne(const std::string& out, const std::string& id, int concurrent) {
  if (id.empty() || id.find_first_not_of("0123456789abcdef") != std::string::npos)
    throw InputError("id", id, "expected a run's id (hex digits: its folder's name under runs/)");
  // Absolute: the run changes to the spec's working directory before it plans.
  const fs::path dir = fs::absolute(runDir(out, id));
  const std::string args_file = (dir / "args.json").string();
  if (!fs::exists(args_file))
    throw InputError(args_file, "",
                     "missing: not a run of this sweep (baustelle sweep SPEC --out DIR writes it)");
  if (fs::exists(dir / "run.json")) {
    const RunState s = runState(dir);
    std::printf("sweep: %s %s: done before (%s)\n", id.c_str(), s.design.c_str(), s.state.c_str());
    return s.state == "done" ? kOk : kNo;
  }
  const json args = readArgsFile(dir);
  writeJsonAtomically({{"format", "baustelle-sweep-started"},
                       {"version", 1},
                       {"machine", hostName()},
                       {"pid", ::getpid()},
                       {"time", static_cast<std::int64_t>(std::time(nullptr))}},
                      (dir / "started").string());
  // A killed run's outputs would pass for this run's: it starts from nothing.
  fs::remove(dir / "plan.json");
  fs::remove(plan::journalPath((dir / "plan.json").string()));
  fs::remove(dir / "verify.json");
  const std::string self = selfPath();
  const std::string plan = (dir / "plan.json").string();
  std::error_code error;
  fs::current_path(args.at("cwd").get<std::string>(), error);  // the spec's relative paths
  if (error)
    throw InputError(args_file, "/cwd", fmt::format("cannot change to it: {}", error.message()));
  std::vector<std::string> argv = {self, "-q", "plan"};
  for (const auto& a : args.at("argv")) argv.push_back(a.get<std::string>());
  argv.insert(argv.end(), {"--out", plan});
  // The runs at a time share the machine's cores (unless the spec gives --threads).
  if (std::none_of(argv.begin(), argv.end(),
                   [](const std::string& a) { return a.starts_with("--threads"); }))
    argv.insert(argv.end(),
                {"--threads", std::to_string(std::max(1, planner::PlannerOptions::defaultThreads() /
                                                             std::max(1, concurrent)))});
  const int plan_exit = waitFor(spawn(argv, (dir / "plan.log").string()));
  int verify_exit = -1;
  if (plan_exit <= 1 && fs::exists(plan))
    verify_exit = waitFor(
        spawn({self, "-q", "verify", plan, "--partial", "--json", (dir / "verify.json").string()},
              (dir / "verify.log").string()));
  json run = args;
  run.erase("cwd");
  run["format"] = "baustelle-sweep-run";
  run["plan_exit"] = plan_exit;
  run["verify_exit"] = verify_exit;
  run["machine"] = hostName();
  run["concurrent_runs"] = concurrent;
  writeJsonAtomically(run, (dir / "run.json").string());
  std::printf("sweep: %s %s: plan exit %d, verify exit %d\n", id.c_str(),
              args.at("design").get<std::string>().c_str(), plan_exit, verify_exit);
  std::fflush(stdout);
  return plan_exit == 0 && verify_exit == 0 ? kOk : kNo;
}

/// `sweep run-one OUT ID --concurrent jobs`, as the runners start it.
std::vector<std::string> runOneArgv(const std::string& self, const std::string& out,
                                    const std::string& id, int jobs) {
  return {self, "-q", "sweep", "run-one", out, id, "--concurrent", std::to_string(jobs)};
}

/// The local runner: run-one for every run of todo, jobs at a time, on this machine.
void runLocal(const std::vector<const SweepRun*>& todo, const std::string& out, int jobs) {
  const std::string self = selfPath();
  std::size_t next = 0;
  int running = 0;
  while (next < todo.size() || running > 0) {
    for (; next < todo.size() && running < jobs; ++next, ++running)
      spawn(runOneArgv(self, out, todo[next]->id, jobs), "");
    int status = 0;
    if (::waitpid(-1, &status, 0) > 0)
      --running;
    else if (errno != EINTR)
      throw std::runtime_error("sweep: waitpid failed");
  }
}

/// The GNU parallel runner: run-one for every run of todo (listed in OUT/parallel/runs.txt), jobs
/// at a time, parallel's job log in OUT/parallel/joblog.
void runParallel(const std::vector<const SweepRun*>& todo, const std::string& out, int jobs) {
  const fs::path dir = fs::path(out) / "parallel";
  fs::create_directories(dir);
  std::string ids;
  for (const SweepRun* run : todo) ids += run->id + "\n";
  writeFileAtomically((dir / "runs.txt").string(), ids);
  // -q: parallel quotes the command's words for its shell (paths with spaces).
  std::vector<std::string> argv = {"parallel",   "--will-cite",
                                   "--jobs",     std::to_string(jobs),
                                   "--joblog",   (dir / "joblog").string(),
                                   "--arg-file", (dir / "runs.txt").string(),
                                   "-q"};
  const std::vector<std::string> one = runOneArgv(selfPath(), out, "{}", jobs);
  argv.insert(argv.end(), one.begin(), one.end());
  // parallel's exit code: the number of failed jobs (a run that did not verify), up to 100; 101
  // more than that; 255 parallel's own error.
  if (const int rc = waitFor(spawn(argv, "", true)); rc > 101)
    throw InputError((dir / "joblog").string(), "",
                     fmt::format("GNU parallel failed (exit {}): see its messages above", rc));
}

/// s as one word for bash.
std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct SlurmOptions {
  bool submit = true;
  std::vector<std::string> sbatch_args;  ///< more #SBATCH lines, each "--name=value"
};

/// The Slurm runner: OUT/slurm/sweep.sbatch, a job array of one task per run of todo (task i runs
/// line i + 1 of OUT/slurm/tasks-HASH.txt; the list is named by its content, so a later
/// submission never changes an earlier array's list), jobs tasks at a time, each task's output in
/// OUT/slurm/logs/JOB_TASK.out. Submits it with sbatch unless told not to; prints the job id.
void runSlurm(const std::vector<const SweepRun*>& todo, const std::string& out, int jobs,
              const SlurmOptions& options) {
  // #SBATCH lines are not shell words, and --output expands '%': such paths are refused.
  if (out.find_first_of(" \t\n'\"\\%$`") != std::string::npos)
    throw InputError("--out", out,
                     "the Slurm runner needs a folder path without spaces, quotes, '%' or '$' "
                     "(#SBATCH lines)");
  const fs::path dir = fs::path(out) / "slurm";
  fs::create_directories(dir / "logs");
  std::string ids;
  for (const SweepRun* run : todo) ids += run->id + "\n";
  const std::string hash = fnv1a64(ids).substr(std::string("fnv1a64:").size());
  const std::string tasks = (dir / fmt::format("tasks-{}.txt", hash)).string();
  writeFileAtomically(tasks, ids);
  std::string script = fmt::format(
      "#!/bin/bash\n"
      "# baustelle sweep --runner slurm: {} runs, one array task each (baustelle sweep run-one);\n"
      "# task i runs the run on line i + 1 of {}.\n"
      "#SBATCH --job-name=baustelle-sweep\n"
      "#SBATCH --array=0-{}%{}\n"
      "#SBATCH --output={}/logs/%A_%a.out\n"
      "#SBATCH --cpus-per-task=1\n",
      todo.size(), tasks, todo.size() - 1, jobs, dir.string());
  for (const std::string& a : options.sbatch_args) script += "#SBATCH " + a + "\n";
  script += fmt::format(
      "set -euo pipefail\n"
      "mapfile -t ids <{}\n"
      "exec {} -q sweep run-one {} \"${{ids[$SLURM_ARRAY_TASK_ID]}}\" --concurrent {}\n",
      shellQuote(tasks), shellQuote(selfPath()), shellQuote(out), jobs);
  const std::string file = (dir / "sweep.sbatch").string();
  writeFileAtomically(file, script);
  if (!options.submit) {
    std::printf("sweep: wrote %s (%zu tasks, %d at a time): submit it with sbatch %s\n",
                file.c_str(), todo.size(), jobs, file.c_str());
    return;
  }
  const std::string log = (dir / "sbatch.out").string();
  const int rc = waitFor(spawn({"sbatch", "--parsable", file}, log, true));
  std::string answer = readTextFile(log, limits::kDefaultBytes);
  while (!answer.empty() && (answer.back() == '\n' || answer.back() == '\r')) answer.pop_back();
  if (rc != 0)
    throw InputError(
        file, "",
        fmt::format("sbatch refused it (exit {}): {}", rc, answer.substr(answer.rfind('\n') + 1)));
  const std::string job = answer.substr(answer.rfind('\n') + 1);
  std::printf("sweep: submitted job %s: %zu tasks, %d at a time (baustelle sweep status %s)\n",
              job.substr(0, job.find(';')).c_str(), todo.size(), jobs, out.c_str());
}

/// The finished runs of out: one table row each, and the plans of the complete ones for the
/// comparison figure.
struct Collected {
  json rows = json::array();
  std::vector<RunData> complete;
};

/// One row of the table per finished run of out (in the order of their ids).
Collected collect(const std::string& out) {
  Collected c;
  for (const fs::path& dir : runDirs(out)) {
    if (!fs::exists(dir / "run.json")) continue;
    const json run = readRunFile(dir);
    json row = {{"id", run.at("id")},
                {"design", run.at("design")},
                {"values", run.at("values")},
                {"plan_exit", run.at("plan_exit")},
                {"verified", false},
                {"machine", run.at("machine")},
                {"concurrent_runs", run.at("concurrent_runs")}};
    if (fs::exists(dir / "plan.json")) {
      plan::Plan p = plan::readPlanFile((dir / "plan.json").string());
      const plan::Statistics& s = p.status.statistics;
      row["complete"] = p.status.complete;
      row["parts_placed"] = s.parts_placed;
      row["parts_total"] = s.parts_total;
      row["subgoals"] = s.subgoals;
      row["nlp_restarted_percent"] = s.nlp_restarted_percent;
      row["rrt_percent"] = s.rrt_percent;
      row["logic_stab_seconds"] = s.logic_stab_seconds;
      row["pose_seconds"] = s.pose_seconds;
      row["seq_seconds"] = s.seq_seconds;
      row["rrt_full_seconds"] = s.rrt_full_seconds;
      row["total_seconds"] = s.total_seconds;
      // The run folder as the "file": the figure's run column is its stem, the run's id.
      if (p.status.complete) c.complete.push_back(runData(std::move(p), dir.string()));
    }
    if (fs::exists(dir / "verify.json")) {
      const json v = readJsonFile((dir / "verify.json").string(), limits::kDefaultBytes);
      row["verified"] = v.is_object() && v.contains("ok") && v["ok"] == true;
    }
    c.rows.push_back(std::move(row));
  }
  return c;
}

std::string csvField(const json& v) {
  std::string text = v.is_string() ? v.get<std::string>() : v.is_null() ? "" : v.dump();
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

/// The rows as CSV: id, design, the axes' values (one column per flag), then the results.
std::string toCsv(const json& rows) {
  std::vector<std::string> axes;
  for (const auto& row : rows)
    for (const auto& [flag, v] : row.at("values").items())
      if (std::find(axes.begin(), axes.end(), flag) == axes.end()) axes.push_back(flag);
  const std::vector<std::string> results = {"plan_exit",
                                            "complete",
                                            "verified",
                                            "parts_placed",
                                            "parts_total",
                                            "subgoals",
                                            "nlp_restarted_percent",
                                            "rrt_percent",
                                            "logic_stab_seconds",
                                            "pose_seconds",
                                            "seq_seconds",
                                            "rrt_full_seconds",
                                            "total_seconds",
                                            "machine",
                                            "concurrent_runs"};
  // Field by field (GCC 12 at -O3 warns falsely about "," + temporary strings here).
  std::string text = "id,design";
  const auto field = [&text](const std::string& f) {
    text += ',';
    text += f;
  };
  for (const std::string& a : axes) field(csvField(a));
  for (const std::string& r : results) field(r);
  text += '\n';
  for (const auto& row : rows) {
    text += csvField(row.at("id"));
    field(csvField(row.at("design")));
    for (const std::string& a : axes) field(csvField(row.at("values").value(a, "")));
    for (const std::string& r : results) field(csvField(row.value(r, json())));
    text += '\n';
  }
  return text;
}

/// `sweep status DIR`: each run's state and the counts, as text or ("baustelle-sweep-status" v1)
/// JSON.
int printStatus(const std::string& out, bool as_json) {
  std::vector<RunState> states;
  for (const fs::path& dir : runDirs(out)) states.push_back(runState(dir));
  std::map<std::string, int> counts = {{"done", 0}, {"failed", 0}, {"running", 0}, {"pending", 0}};
  for (const RunState& s : states) ++counts[s.state];
  if (as_json) {
    json runs = json::array();
    for (const RunState& s : states)
      runs.push_back({{"id", s.id},
                      {"design", s.design},
                      {"state", s.state},
                      {"plan_exit", s.plan_exit},
                      {"verify_exit", s.verify_exit},
                      {"machine", s.host},
                      {"interrupted", s.interrupted}});
    json doc = {{"format", "baustelle-sweep-status"},
                {"version", 1},
                {"runs", runs},
                {"counts", counts},
                {"total", states.size()}};
    std::printf("%s\n", doc.dump(2).c_str());
    return kOk;
  }
  for (const RunState& s : states) {
    std::string detail;
    if (s.state == "done" || s.state == "failed")
      detail =
          fmt::format("plan exit {}, verify exit {}, on {}", s.plan_exit, s.verify_exit, s.host);
    else if (s.state == "running")
      detail = "on " + s.host;
    else if (s.interrupted)
      detail = "interrupted (its process is gone): runs again when the sweep is run again";
    std::printf("%s  %-7s  %s%s%s\n", s.id.c_str(), s.state.c_str(), s.design.c_str(),
                detail.empty() ? "" : ": ", detail.c_str());
  }
  std::printf("%zu runs: %d done, %d running, %d failed, %d pending\n", states.size(),
              counts["done"], counts["running"], counts["failed"], counts["pending"]);
  return kOk;
}

}  // namespace

void addSweepCommand(CLI::App& app, int* exit_code) {
  auto* cmd = app.add_subcommand(
      "sweep",
      "run a grid of plans from a spec file (docs/sweeps.md): one `baustelle plan` and\n"
      "`baustelle verify --partial` per run, on this machine (--runner local), through GNU\n"
      "parallel (--runner parallel) or as a Slurm job array (--runner slurm); a finished run is\n"
      "skipped when run again. `sweep status DIR` tells each run's state, `sweep collect DIR`\n"
      "gathers the table. Exit code 0: every run planned completely and verified (slurm: the\n"
      "job was submitted); 1: some did not; 2: bad input");
  struct Args {
    std::string spec, out, runner = "local", sbatch_args;
    int jobs = 1;
    bool no_submit = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("spec", a->spec, "the spec file (docs/sweeps.md)");
  cmd->add_option("--out", a->out, "the sweep's folder (runs/ID/ per run)");
  cmd->add_option("--runner", a->runner,
                  "local: processes on this machine; parallel: GNU parallel (its job log in\n"
                  "DIR/parallel/joblog); slurm: a job array (DIR/slurm/sweep.sbatch), submitted\n"
                  "with sbatch")
      ->capture_default_str();
  addInteger(cmd, "--jobs", a->jobs,
             "runs at a time (timing: at most one per core); slurm: array tasks at a time (%K)", 1,
             1024);
  cmd->add_flag("--no-submit", a->no_submit, "slurm: write DIR/slurm/sweep.sbatch, do not submit");
  cmd->add_option("--sbatch-args", a->sbatch_args,
                  "slurm: more sbatch options, each --name=value, as one argument:\n"
                  "--sbatch-args=\"--partition=short --time=02:00:00\" (#SBATCH lines)");

  auto* collect_cmd = cmd->add_subcommand(
      "collect",
      "gather a sweep's finished runs into one table, and write the reference paper's Table I\n"
      "beside the complete runs as an SVG figure (DIR/table1.svg unless --figure)");
  struct CollectArgs {
    std::string dir, csv, json, figure;
  };
  auto c = std::make_shared<CollectArgs>();
  collect_cmd->add_option("dir", c->dir, "the sweep's folder (--out of baustelle sweep)")
      ->required();
  collect_cmd->add_option("--csv", c->csv, "write the table as CSV to this file");
  collect_cmd->add_option("--json", c->json, "write the table as JSON to this file");
  collect_cmd->add_option("--figure", c->figure,
                          "write the Table I figure (SVG) here instead of DIR/table1.svg");
  collect_cmd->callback([c, exit_code] {
    *exit_code = runGuarded([&] {
      const Collected collected = collect(c->dir);
      const std::string csv = toCsv(collected.rows);
      if (!c->csv.empty()) writeFileAtomically(c->csv, csv);
      if (!c->json.empty())
        writeJsonAtomically(
            {{"format", "baustelle-sweep-table"}, {"version", 1}, {"runs", collected.rows}},
            c->json);
      writeFileAtomically(
          c->figure.empty() ? (fs::path(c->dir) / "table1.svg").string() : c->figure,
          comparisonTableSvg(collected.complete));
      if (c->csv.empty() && c->json.empty()) std::fputs(csv.c_str(), stdout);
      return kOk;
    });
  });

  auto* status_cmd = cmd->add_subcommand(
      "status",
      "each run of a sweep's folder: done (planned completely and verified), failed (run.json\n"
      "with another exit code), running (started, no run.json yet), pending; and the counts");
  struct StatusArgs {
    std::string dir;
    bool json = false;
  };
  auto st = std::make_shared<StatusArgs>();
  status_cmd->add_option("dir", st->dir, "the sweep's folder (--out of baustelle sweep)")
      ->required();
  status_cmd->add_flag("--json", st->json,
                       "print it as JSON (\"format\": \"baustelle-sweep-status\", version 1)");
  status_cmd->callback([st, exit_code] {
    *exit_code = runGuarded([&] { return printStatus(st->dir, st->json); }, st->json);
  });

  // What every runner runs once per run (and a user may, for one run by hand).
  auto* one_cmd = cmd->add_subcommand(
      "run-one",
      "run one run of a sweep's folder, as every runner does: plan, verify, run.json (a run\n"
      "with run.json is left as it is). Exit code 0: planned completely and verified");
  struct OneArgs {
    std::string dir, id;
    int concurrent = 1;
  };
  auto o = std::make_shared<OneArgs>();
  one_cmd->add_option("dir", o->dir, "the sweep's folder")->required();
  one_cmd->add_option("id", o->id, "the run's id (its folder DIR/runs/ID)")->required();
  addInteger(one_cmd, "--concurrent", o->concurrent, "runs at a time of the runner (run.json)", 1,
             1024);
  one_cmd->callback([o, exit_code] {
    *exit_code = runGuarded([&] { return runOne(o->dir, o->id, o->concurrent); });
  });

  cmd->callback([a, cmd, exit_code] {
    if (!cmd->get_subcommands().empty()) return;  // collect, status, run-one
    *exit_code = runGuarded([&]() -> int {
      if (a->spec.empty()) throw InputError("spec", "", "required (or: sweep collect DIR)");
      if (a->out.empty()) throw InputError("--out", "", "required: the sweep's folder");
      if (a->runner != "local" && a->runner != "parallel" && a->runner != "slurm")
        throw InputError("--runner", a->runner, "unknown (use local, parallel or slurm)");
      SlurmOptions slurm;
      slurm.submit = !a->no_submit;
      std::istringstream words(a->sbatch_args);
      for (std::string w; words >> w;) {
        if (!w.starts_with("--") || w.find('=') == std::string::npos)
          throw InputError("--sbatch-args", w, "expected sbatch options as --name=value");
        slurm.sbatch_args.push_back(w);
      }
      if (a->runner != "slurm" && (a->no_submit || !slurm.sbatch_args.empty()))
        throw InputError(a->no_submit ? "--no-submit" : "--sbatch-args", "",
                         "only for --runner slurm");
      const SweepSpec spec = parseSweepSpec(readTextFile(a->spec, limits::kDefaultBytes), a->spec);
      // The runners run `run-one` elsewhere (other folders, other machines): an absolute folder.
      const std::string out = fs::absolute(a->out).lexically_normal().string();
      std::vector<const SweepRun*> todo;
      for (const SweepRun& run : spec.runs) {
        const fs::path dir = runDir(out, run.id);
        if (fs::exists(dir / "run.json")) continue;
        fs::create_directories(dir);
        writeJsonAtomically(runArgs(run), (dir / "args.json").string());
        todo.push_back(&run);
      }
      std::printf("sweep: %zu runs, %zu done before, %zu to run (%d at a time, %s runner)\n",
                  spec.runs.size(), spec.runs.size() - todo.size(), todo.size(), a->jobs,
                  a->runner.c_str());
      std::fflush(stdout);
      if (a->runner == "slurm") {
        if (!todo.empty()) runSlurm(todo, out, a->jobs, slurm);
        return kOk;
      }
      if (a->runner == "parallel" && !todo.empty())
        runParallel(todo, out, a->jobs);
      else
        runLocal(todo, out, a->jobs);
      bool all = true;
      for (const auto& row : collect(out).rows)
        all = all && row.value("complete", false) && row.value("verified", false);
      return all ? kOk : kNo;
    });
  });
}

}  // namespace baustelle::cli
