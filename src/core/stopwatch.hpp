#pragma once
// Wall-clock time for statistics and safety nets. Nothing a plan contains may depend on it
// (options.hpp: every budget that decides the result is a count).

#include <chrono>

namespace baustelle {

/// Seconds since construction (or the last restart()), on the steady clock.
class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void restart() { start_ = std::chrono::steady_clock::now(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace baustelle
