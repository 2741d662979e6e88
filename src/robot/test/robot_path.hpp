#pragma once
// The path of a shipped robot model (data/robots/NAME.urdf), for the robot tests (one definition,
// so that a unity build of robot_test sees it once).

#include <fmt/format.h>

#include <string>

namespace baustelle::test {

inline std::string robotPath(const std::string& name) {
  return fmt::format("{}/data/robots/{}.urdf", BAUSTELLE_SOURCE_DIR, name);
}

}  // namespace baustelle::test
