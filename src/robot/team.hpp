#pragma once
// The robot team of DESIGN.md 1: a crane and a mobile manipulator. The indices are how every
// module (komo's scene, the plan file, the verifier) names them.

#include <optional>
#include <string_view>

namespace baustelle {

/// The two robots of the team.
enum Robot : int { kCrane = 0, kMobile = 1 };
inline constexpr int kNumRobots = 2;

/// "crane" or "mobile" (the plan file's names).
constexpr const char* robotName(int robot) { return robot == kCrane ? "crane" : "mobile"; }

/// The robot of a name given by robotName, or nullopt.
constexpr std::optional<Robot> parseRobotName(std::string_view name) {
  if (name == "crane") return kCrane;
  if (name == "mobile") return kMobile;
  return std::nullopt;
}

}  // namespace baustelle
