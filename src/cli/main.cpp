// baustelle: the command-line front end. Thin: parses options, calls the modules, maps errors
// to exit codes (see command.hpp and docs/cli.md).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <cstdio>
#include <exception>

#include <fmt/format.h>
#include "cli/command.hpp"
#include "core/error.hpp"
#include "core/file.hpp"

namespace baustelle::cli {

int runGuarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kBadInput;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return kInternal;
  }
}

nlohmann::json readJsonFile(const std::string& path) {
  const std::string text = readTextFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, fmt::format("byte {}", e.byte), "not valid JSON");
  }
}

}  // namespace baustelle::cli

int main(int argc, char** argv) {
  using namespace baustelle::cli;
  CLI::App app{
      "Baustelle: plans how robots build a building.\n"
      "Exit codes: 0 ok, 1 a check answered no, 2 bad input or usage, 3 internal error."};
  app.set_version_flag("--version", "baustelle 0.1.0");
  int verbosity = 0;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbosity, "more output (repeat for debug)");
  app.add_flag("-q,--quiet", quiet, "only errors");
  app.require_subcommand(1);

  int exit_code = kOk;
  addDesignCommands(app, &exit_code);
  addStabilityCommand(app, &exit_code);
  addSolveCommand(app, &exit_code);
  addPlanCommand(app, &exit_code);
  addVerifyCommands(app, &exit_code);
  addReportCommand(app, &exit_code);

  app.parse_complete_callback([&] {
    auto logger = spdlog::stderr_color_mt("baustelle");
    logger->set_pattern("%^%l%$: %v");
    spdlog::set_default_logger(logger);
    spdlog::set_level(quiet            ? spdlog::level::err
                      : verbosity >= 2 ? spdlog::level::debug
                      : verbosity == 1 ? spdlog::level::info
                                       : spdlog::level::warn);
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kBadInput;
  }
  return exit_code;
}
