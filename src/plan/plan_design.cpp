#include "plan/plan_design.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"

namespace baustelle::plan {

namespace {

namespace fs = std::filesystem;

/// design.file where it can be found (as given, else beside the plan), or "".
std::string findDesignFile(const DesignRef& d, const std::string& plan_file) {
  if (!d.file) return "";
  const fs::path file = *d.file;
  if (fs::exists(file)) return file.string();
  const fs::path beside = fs::path(plan_file).parent_path() / file;
  if (file.is_relative() && fs::exists(beside)) return beside.string();
  return "";
}

}  // namespace

Design loadPlanDesign(const Header& header, const std::string& plan_file,
                      const std::string& design_override, bool check_hash) {
  const DesignRef& d = header.design;
  Design design;
  std::string from;
  if (!design_override.empty()) {
    design = loadDesign(design_override);
    from = design_override;
  } else if (const std::string file = findDesignFile(d, plan_file); !file.empty()) {
    design = loadDesign(file);
    from = file;
  } else if (d.origin) {
    design = generateDesign(d.origin->generator, d.origin->params, d.origin->seed);
    from = "generator " + d.origin->generator;
  } else if (d.file) {
    design = loadDesign(*d.file);  // names the missing file
  } else {
    throw InputError(plan_file, "/design",
                     "neither \"file\" nor \"origin\" given (pass --design FILE)");
  }
  if (!check_hash) return design;
  const std::string actual = fnv1a64(designToJson(design));
  if (actual != d.hash)
    throw InputError(plan_file, "/design/hash",
                     fmt::format("the design from {} has hash {}, the plan was made for {}", from,
                                 actual, d.hash));
  if (d.parts != design.size())
    throw InputError(plan_file, "/design/parts",
                     fmt::format("{} parts, the design has {}", d.parts, design.size()));
  return design;
}

}  // namespace baustelle::plan
