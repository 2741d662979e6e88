#pragma once
// Test support: bound options whose wall-clock safety nets never decide a test. Under ASan, or
// on a loaded machine, the NLPs run several times slower than in a release build, and a test
// that passes by count (restarts, solver iterations, RRT iterations) must not fail by time.

#include "komo/bounds.hpp"

namespace baustelle::testing {

inline constexpr double kSafetyNet = 600.0;  ///< s: far beyond any counted budget of the tests

/// komo's defaults with the t_max safety nets at kSafetyNet (max_restarts stays the count).
inline komo::BoundOptions wideSafetyNets(komo::BoundOptions o = {}) {
  o.t_max_pose = o.t_max_seq = o.t_max_full = kSafetyNet;
  return o;
}

}  // namespace baustelle::testing
