#pragma once
// Reading a whole input file, and the content hash the plan file records for its inputs. Header
// only: every module that reads user files (design, logic, robot, verify, the CLI) shares it.

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "design/error.hpp"

namespace baustelle {

/// The bytes of the file at path. Throws InputError(path, "", "cannot read: <reason>").
inline std::string readTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot read: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "read error");
  return text.str();
}

/// 64-bit FNV-1a of text as "fnv1a64:<16 hex digits>" (docs/plan-format.md: the design and URDF
/// hashes of a plan).
inline std::string fnv1a64(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char out[32];
  std::snprintf(out, sizeof out, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace baustelle
