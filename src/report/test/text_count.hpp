#pragma once
// How often a string occurs in a text, for the report tests (one definition, so that a unity
// build of report_test sees it once).

#include <string>

namespace baustelle::test {

inline int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace baustelle::test
