// Subcommands on designs: generate, inspect, picture.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include <fstream>
#include "cli/command.hpp"
#include "core/error.hpp"
#include "plan/plan_io.hpp"

#include "design/generate.hpp"
#include "design/io.hpp"
#include "design/statistics.hpp"
#include "report/design_picture.hpp"

namespace baustelle::cli {

GeneratorParams parseParams(const std::string& generator, const std::vector<std::string>& items) {
  GeneratorParams params;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw InputError("<generator:" + generator + ">", "--param " + item,
                       "expected NAME=VALUE, e.g. --param span=4");
    }
    const std::string name = item.substr(0, eq);
    const std::string text = item.substr(eq + 1);
    try {
      size_t used = 0;
      const double value = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
      params[name] = value;
    } catch (const std::exception&) {
      throw InputError("<generator:" + generator + ">", "--param " + item,
                       fmt::format("'{}' is not a number", text));
    }
  }
  return params;
}

namespace {

/// Per part: placement step / (placed - 1) from a plan file's "placements"; 1 for the rest.
std::vector<double> placementOrderValues(const Design& design, const std::string& plan_path) {
  const std::vector<plan::Placement> placements = plan::readPlanFile(plan_path).placements;
  std::vector<double> values(design.parts.size(), 1.0);
  const double last = std::max<double>(1.0, static_cast<double>(placements.size()) - 1.0);
  for (std::size_t k = 0; k < placements.size(); ++k) {
    const int i = design.indexOf(placements[k].part);
    if (i < 0)
      throw InputError(plan_path, fmt::format("/placements/{}/part", k),
                       fmt::format("part '{}' is not in the design", placements[k].part));
    values[i] = static_cast<double>(k) / last;
  }
  return values;
}

nlohmann::json statisticsJson(const Design& design, const DesignStatistics& s) {
  nlohmann::json histogram = nlohmann::json::object();
  for (const auto& [sides, count] : s.sides_histogram) histogram[std::to_string(sides)] = count;
  return {
      {"format", "baustelle-design-statistics"},
      {"version", 1},
      {"design", design.name},
      {"source", design.source},
      {"parts", s.parts},
      {"extent_m", {s.extent_W.x(), s.extent_W.y(), s.extent_W.z()}},
      {"apex_m", s.apex},
      {"shell_area_m2", s.shell_area},
      {"face_area_m2",
       {{"mean", s.face_area_mean}, {"min", s.face_area_min}, {"max", s.face_area_max}}},
      {"sides_histogram", histogram},
      {"mean_degree", s.mean_degree},
      {"ground_parts", s.ground_parts},
      {"ground_groups", s.ground_groups},
      {"neighbour_graph_connected", s.neighbour_graph_connected},
      {"total_mass_kg", s.total_mass},
      {"interfaces", s.interfaces},
      {"ground_interfaces", s.ground_interfaces},
  };
}

void printStatistics(const Design& design, bool json) {
  const DesignStatistics stats = designStatistics(design);
  if (json) {
    std::printf("%s\n", statisticsJson(design, stats).dump(2).c_str());
  } else {
    std::printf("%s: %s\n%s", design.name.c_str(), design.source.c_str(),
                formatDesignStatistics(stats).c_str());
  }
}

std::string generatorHelp() {
  std::string text = "Generators and their parameters (--param NAME=VALUE):\n";
  for (const std::string& name : generatorNames()) {
    text += fmt::format("\n  {}: {}\n", name, generatorDescription(name));
    for (const ParamInfo& p : generatorParams(name)) {
      text += fmt::format("    {:<14} {:>8g} {:<7} {} [{:g}, {:g}]\n", p.name, p.default_value,
                          p.unit, p.meaning, p.min, p.max);
    }
  }
  return text;
}

}  // namespace

void addDesignCommands(CLI::App& app, int* exit_code) {
  {
    auto* cmd =
        app.add_subcommand("generate", "generate a parametric design and print its statistics");
    auto name = std::make_shared<std::string>();
    auto params = std::make_shared<std::vector<std::string>>();
    auto seed = std::make_shared<uint64_t>(1);
    auto out = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    cmd->add_option("name", *name, "generator: buga, wall, arch, dome, tower")->required();
    cmd->add_option("--param", *params, "generator parameter NAME=VALUE (repeatable)");
    cmd->add_option("--seed", *seed, "random seed (written into the design's name)")
        ->capture_default_str();
    cmd->add_option("--out", *out, "write the design as baustelle-design JSON to this file");
    cmd->add_flag("--json", *json, "print the statistics as JSON");
    cmd->footer([] { return generatorHelp(); });
    cmd->callback([=] {
      *exit_code = runGuarded([&] {
        Design design = generateDesign(*name, parseParams(*name, *params), *seed);
        if (!out->empty()) writeDesign(design, *out);
        printStatistics(design, *json);
        if (!out->empty()) spdlog::info("wrote {}", *out);
        return kOk;
      });
    });
  }
  {
    auto* cmd = app.add_subcommand(
        "inspect", "load a design file (JSON, OBJ, COMPAS), validate it, print its statistics");
    auto file = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto hull = std::make_shared<bool>(false);
    cmd->add_option("file", *file, "design file")->required();
    cmd->add_flag("--json", *json, "print the statistics as JSON");
    cmd->add_flag(
        "--hull", *hull,
        "replace non-convex parts by their convex hull (with a warning) instead of refusing them");
    cmd->callback([=] {
      *exit_code = runGuarded([&] {
        LoadOptions options;
        options.hull_nonconvex = *hull;
        printStatistics(loadDesign(*file, options), *json);
        return kOk;
      });
    });
  }
  {
    auto* cmd = app.add_subcommand(
        "picture", "write an SVG of a design: plan and oblique view, ground parts marked");
    auto file = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    cmd->add_option("file", *file, "design file")->required();
    cmd->add_option("--out", *out, "SVG file to write")->required();
    auto plan = std::make_shared<std::string>();
    cmd->add_option("--plan", *plan,
                    "colour the parts by their placement order in this plan file (dark = first, "
                    "light = last; parts it does not place are drawn lightest)");
    cmd->callback([=] {
      *exit_code = runGuarded([&] {
        const Design design = loadDesign(*file);
        DesignPictureOptions options;
        if (!plan->empty()) options.part_values = placementOrderValues(design, *plan);
        writeDesignSvg(design, *out, options);
        spdlog::info("wrote {}", *out);
        return kOk;
      });
    });
  }
}

}  // namespace baustelle::cli
