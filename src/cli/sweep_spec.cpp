#include "cli/sweep_spec.hpp"

#include <fmt/format.h>

#include <set>
#include <sstream>

#include "cli/command.hpp"
#include "cli/plan_run.hpp"
#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"
#include "core/limits.hpp"
#include "core/text.hpp"
#include "planner/options.hpp"

namespace baustelle::cli {

namespace {

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

/// The plan flags (no dashes) and whether each takes no value.
std::vector<std::pair<std::string, bool>> planFlags() {
  CLI::App cmd;
  PlanArgs args;
  addPlanArgs(&cmd, args);
  return flagsOf(cmd);
}

/// Parses argv as `baustelle plan` flags; the CLI's usage or input message, or "".
std::string planFlagsProblem(const std::vector<std::string>& argv) {
  CLI::App cmd;
  PlanArgs args;
  addPlanArgs(&cmd, args);
  if (std::string problem = parseFlags(cmd, argv); !problem.empty()) return problem;
  try {
    planner::validate(plannerOptions(args));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// The design's flags: --generate NAME --param P=V ..., or --design FILE.
std::vector<std::string> designFlags(const std::string& design) {
  const std::vector<std::string> w = words(design);
  if (w[0] == "design") return {"--design", w[1]};
  std::vector<std::string> out = {"--generate", w[1]};
  for (std::size_t k = 2; k < w.size(); ++k) {
    out.push_back("--param");
    out.push_back(w[k]);
  }
  return out;
}

}  // namespace

SweepSpec parseSweepSpec(const std::string& text, const std::string& file) {
  SweepSpec spec;
  const std::vector<std::pair<std::string, bool>> flags = planFlags();
  std::set<std::string> seen;
  std::istringstream in(text);
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    const std::string where = fmt::format("line {}", number);
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> w = words(line);
    if (w.empty()) continue;
    if (w[0] == "generate" || w[0] == "design") {
      if (w.size() < 2 || (w[0] == "design" && w.size() != 2))
        throw InputError(file, where,
                         w[0] == "design" ? "expected `design FILE`"
                                          : "expected `generate NAME [PARAM=VALUE ...]`");
      std::string design = w[0];
      for (std::size_t k = 1; k < w.size(); ++k) design += " " + w[k];
      if (const std::string problem = planFlagsProblem(designFlags(design)); !problem.empty())
        throw InputError(file, where, problem);
      spec.designs.push_back(design);
      continue;
    }
    const auto colon = line.find(':');
    if (colon == std::string::npos)
      throw InputError(file, where,
                       fmt::format("expected `generate NAME ...`, `design FILE` or `FLAG: VALUE "
                                   "...`, got '{}'",
                                   abbreviated(w[0])));
    const std::vector<std::string> key = words(line.substr(0, colon));
    std::vector<std::string> values = words(line.substr(colon + 1));
    std::string flag = key.size() == 1 ? key[0] : "";
    if (flag.starts_with("--")) flag = flag.substr(2);
    const auto known =
        std::find_if(flags.begin(), flags.end(), [&](const auto& f) { return f.first == flag; });
    if (known == flags.end())
      throw InputError(file, where,
                       fmt::format("'{}' is not a flag of baustelle plan (see baustelle plan "
                                   "--help)",
                                   abbreviated(line.substr(0, colon))));
    for (const char* own : {"out", "resume", "design", "generate", "param", "design-seed"})
      if (flag == own)
        throw InputError(file, where,
                         fmt::format("--{} is the sweep's to set: designs are `generate` and "
                                     "`design` lines",
                                     flag));
    if (!seen.insert(flag).second)
      throw InputError(file, where, fmt::format("{} is given twice (one line per flag)", flag));
    if (values.empty()) throw InputError(file, where, fmt::format("{}: no values", flag));
    for (const std::string& v : values) {
      std::vector<std::string> argv;
      if (known->second) {
        if (v != "true" && v != "false")
          throw InputError(file, where,
                           fmt::format("--{} takes no value: give true or false, not '{}'", flag,
                                       abbreviated(v)));
        if (v == "true") argv = {"--" + flag};
      } else {
        argv = {"--" + flag, v};
      }
      if (const std::string problem = planFlagsProblem(argv); !problem.empty())
        throw InputError(file, where, problem);
    }
    spec.axes.emplace_back(flag, std::move(values));
  }
  if (spec.designs.empty())
    throw InputError(file, "", "no design: add a `generate NAME ...` or `design FILE` line");

  // The grid: designs x axes, the last axis fastest.
  for (const std::string& design : spec.designs) {
    std::vector<std::size_t> index(spec.axes.size(), 0);
    while (true) {
      SweepRun run;
      run.design = design;
      run.argv = designFlags(design);
      std::string inputs;
      for (std::size_t a = 0; a < spec.axes.size(); ++a) {
        // Not a structured binding: clang 14 cannot capture one in the lambda below.
        const std::string& flag = spec.axes[a].first;
        const auto& values = spec.axes[a].second;
        const std::string& v = values[index[a]];
        run.values.emplace_back(flag, v);
        const bool no_value = std::find_if(flags.begin(), flags.end(), [&](const auto& f) {
                                return f.first == flag;
                              })->second;
        if (!no_value) {
          run.argv.push_back("--" + flag);
          run.argv.push_back(v);
        } else if (v == "true") {
          run.argv.push_back("--" + flag);
        }
      }
      for (const std::string& a : run.argv) inputs += a + '\n';
      if (design.starts_with("design ")) inputs += readTextFile(run.argv[1], limits::kDesignBytes);
      run.id = fnv1a64(inputs).substr(std::string("fnv1a64:").size());
      spec.runs.push_back(std::move(run));
      std::size_t a = spec.axes.size();
      while (a > 0 && ++index[a - 1] == spec.axes[a - 1].second.size()) index[--a] = 0;
      if (a == 0) break;
    }
  }
  return spec;
}

}  // namespace baustelle::cli
