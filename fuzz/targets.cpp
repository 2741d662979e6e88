#include "fuzz/targets.hpp"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "core/error.hpp"
#include "core/json.hpp"
#include "design/io.hpp"
#include "logic/construction.hpp"
#include "logic/grounding.hpp"
#include "logic/pddl_parser.hpp"
#include "plan/plan_io.hpp"
#include "robot/urdf.hpp"

namespace baustelle::fuzz {

namespace {

/// Runs f; the refusals the CLI maps to exit code 2 are fine, anything else propagates (and
/// libFuzzer reports the uncaught exception as a crash).
template <typename F>
void refusalsAreFine(F f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const std::invalid_argument&) {
  }
}

void loadDesign(std::string_view input, const char* file, DesignFormat format) {
  refusalsAreFine([&] {
    LoadOptions options;
    options.format = format;
    parseDesign(input, file, options);
  });
}

}  // namespace

void designJson(std::string_view input) { loadDesign(input, "fuzz.json", DesignFormat::kJson); }
void obj(std::string_view input) { loadDesign(input, "fuzz.obj", DesignFormat::kObj); }
void compas(std::string_view input) { loadDesign(input, "fuzz.json", DesignFormat::kAuto); }

void urdf(std::string_view input) {
  // No mesh folder: a mesh filename is read as given (absolute or relative to the working
  // directory; readTextFile refuses anything but a regular file).
  refusalsAreFine([&] { loadUrdfString(std::string(input), "fuzz.urdf", "/nonexistent"); });
}

void pddl(std::string_view input) {
  refusalsAreFine([&] {
    const logic::Domain domain = logic::parseDomain(input, "fuzz.pddl");
    // Grounded as the planner grounds it: three parts, one on the ground, in a row.
    logic::ConstructionSpec spec;
    spec.parts = logic::indexedPartNames(3);
    spec.ground = {0};
    spec.neighbours = {{0, 1}, {1, 2}};
    logic::GroundingOptions options;
    options.max_bindings = 1'000'000;  // the fuzzer's inputs are small; so is its time per input
    logic::groundTask(domain, logic::constructionProblem(spec), options);
  });
}

void plan(std::string_view input) {
  std::string text;
  refusalsAreFine([&] {
    text = plan::toText(plan::fromJson(parseJsonDocument(input, "fuzz.plan"), "fuzz.plan"));
  });
  if (text.empty()) return;
  // The writer's text of an accepted plan is a plan, and the same text again (plan_io.hpp).
  const std::string again = plan::toText(plan::fromJson(parseJsonDocument(text, "again"), "again"));
  if (again != text) {
    std::fprintf(stderr, "plan round trip differs:\n%s\n%s\n", text.c_str(), again.c_str());
    std::abort();
  }
}

void quietLogs() { spdlog::set_level(spdlog::level::off); }

const std::vector<Target>& targets() {
  static const std::vector<Target> all = {{"design_json", designJson},
                                          {"obj", obj},
                                          {"compas", compas},
                                          {"urdf", urdf},
                                          {"pddl", pddl},
                                          {"plan", plan}};
  return all;
}

}  // namespace baustelle::fuzz
