#pragma once
// The framing of a plan's journal (plan_io.hpp, docs/plan-format.md "The journal"), shared by
// the writer and the reader: one record a line, "<fnv1a64 of the JSON> <JSON>\n". A record is
// complete when its newline is there and the hash is the JSON's; a kill while one is appended
// leaves the last line without either.

#include <optional>
#include <string>
#include <string_view>

#include "core/hash.hpp"

namespace baustelle::plan {

inline constexpr const char* kJournalFormat = "baustelle-plan-journal";

/// The line of a record whose compact JSON is json (which has no newline: JSON escapes it).
inline std::string journalLine(std::string_view json) {
  std::string line = fnv1a64(json);
  line.reserve(line.size() + json.size() + 2);
  line += ' ';
  line += json;
  line += '\n';
  return line;
}

/// The JSON of a line (without its newline) when its hash matches; nullopt when it does not.
inline std::optional<std::string_view> journalRecord(std::string_view line) {
  const std::size_t space = line.find(' ');
  if (space == std::string_view::npos) return std::nullopt;
  const std::string_view json = line.substr(space + 1);
  if (line.substr(0, space) != fnv1a64(json)) return std::nullopt;
  return json;
}

}  // namespace baustelle::plan
