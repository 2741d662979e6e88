#pragma once
// What each fuzz harness feeds its input to (fuzz/README.md). A target returns normally for any
// input the reader accepts or refuses with InputError (the CLI's exit code 2) or
// std::invalid_argument (also 2); any other exception, a crash, a hang or an ASan report is a
// bug: the CLI would exit 3 or die. The same functions replay fuzz/regressions/ in the unit tests.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace baustelle::fuzz {

/// A harness: its name (fuzz_NAME, fuzz/corpus/NAME) and its target.
struct Target {
  const char* name;
  void (*run)(std::string_view input);
};

/// baustelle-design JSON, OBJ, COMPAS assembly JSON (parseDesign), a URDF (loadUrdfString), a PDDL
/// domain (parseDomain, then grounded against a three-part construction problem), a plan file
/// (parseJsonDocument, plan::fromJson, and the writer: what was read is written back to the same
/// text).
void designJson(std::string_view input);
void obj(std::string_view input);
void compas(std::string_view input);
void urdf(std::string_view input);
void pddl(std::string_view input);
void plan(std::string_view input);

/// Silences the loaders' warnings (a fuzzer makes millions of them).
void quietLogs();

/// Every harness, in the order `make fuzz` runs them.
const std::vector<Target>& targets();

}  // namespace baustelle::fuzz
