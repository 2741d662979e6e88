#pragma once
// Errors in user input (design files, URDF, domains, options). The message is one line naming the
// file, the place in it and the problem, so the CLI can print it as is and exit with code 2.

#include <stdexcept>
#include <string>

namespace baustelle {

class InputError : public std::runtime_error {
 public:
  /// file: path or "<generator:NAME>"; where: JSON path ("/parts/3/pose"), "line 12", or "".
  InputError(std::string file, std::string where, const std::string& problem)
      : std::runtime_error(format(file, where, problem)),
        file_(std::move(file)),
        where_(std::move(where)) {}
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  static std::string format(const std::string& file, const std::string& where,
                            const std::string& problem) {
    std::string s = file;
    if (!where.empty()) s += ": " + where;
    return s + ": " + problem;
  }
  std::string file_;
  std::string where_;
};

/// A design-level error (bad geometry, overlaps, no ground part).
using DesignError = InputError;

}  // namespace baustelle
