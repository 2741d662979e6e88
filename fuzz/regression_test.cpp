// Replays every kept input of each fuzz harness through its target, in the unit tests: the seeds
// (fuzz/seeds.txt and fuzz/corpus/NAME/) and the inputs that once crashed a harness
// (fuzz/regressions/NAME/, kept after their fix), so that a fixed crash stays fixed without
// clang or libFuzzer.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/file.hpp"
#include "fuzz/targets.hpp"

namespace baustelle::fuzz {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = BAUSTELLE_SOURCE_DIR;

/// The kept inputs of harness name.
std::vector<fs::path> inputsOf(const std::string& name) {
  std::vector<fs::path> out;
  std::ifstream seeds(kSource / "fuzz" / "seeds.txt");
  for (std::string line; std::getline(seeds, line);) {
    std::istringstream in(line);
    std::string harness, path;
    if (line.empty() || line[0] == '#' || !(in >> harness >> path)) continue;
    if (harness == name) out.push_back(kSource / path);
  }
  for (const char* kind : {"corpus", "regressions"}) {
    const fs::path dir = kSource / "fuzz" / kind / name;
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) out.push_back(e.path());
  }
  return out;
}

TEST(FuzzRegressions, EveryKeptInputIsAcceptedOrRefusedCleanly) {
  for (const Target& t : targets()) {
    const std::vector<fs::path> inputs = inputsOf(t.name);
    EXPECT_FALSE(inputs.empty()) << t.name << " has no seeds";
    for (const fs::path& input : inputs) {
      SCOPED_TRACE(input.string());
      EXPECT_NO_THROW(t.run(readTextFile(input.string(), limits::kPlanBytes)));
    }
  }
}

}  // namespace
}  // namespace baustelle::fuzz
