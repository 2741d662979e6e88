// A libFuzzer harness (clang -fsanitize=fuzzer,address): BAUSTELLE_FUZZ_NAME names the target
// of fuzz/targets.hpp that this executable feeds.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "fuzz/targets.hpp"

namespace {

const baustelle::fuzz::Target& target() {
  static const baustelle::fuzz::Target* found = [] {
    for (const baustelle::fuzz::Target& t : baustelle::fuzz::targets())
      if (std::strcmp(t.name, BAUSTELLE_FUZZ_NAME) == 0) return &t;
    std::fprintf(stderr, "no fuzz target %s\n", BAUSTELLE_FUZZ_NAME);
    std::abort();
  }();
  return *found;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  baustelle::fuzz::quietLogs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  target().run(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
