#pragma once
// The five bounds of DESIGN.md 4, named once for every module: the planner's hierarchy, the
// bounds' verdicts, the plan file's "bound_used" and "attempts", the report's figures.

#include <array>
#include <optional>
#include <string_view>

namespace baustelle {

/// Which bound: P_stab ≺ P_pose ≺ P_seq ≺ P_RRT ≺ P_full (each a lower bound in cost and a
/// necessary condition for the next; P_full is evaluated before P_RRT because it is fast to
/// succeed or fail).
enum class BoundKind : int { kStab = 0, kPose, kSeq, kRrt, kFull };
inline constexpr int kNumBoundKinds = 5;
inline constexpr std::array<BoundKind, kNumBoundKinds> kAllBoundKinds = {
    BoundKind::kStab, BoundKind::kPose, BoundKind::kSeq, BoundKind::kRrt, BoundKind::kFull};

/// "stab", "pose", "seq", "rrt", "full": the plan file's and the CLI's names.
constexpr const char* boundName(BoundKind kind) {
  constexpr std::array<const char*, kNumBoundKinds> names = {"stab", "pose", "seq", "rrt", "full"};
  return names[static_cast<int>(kind)];
}

/// "P_stab", "P_pose", "P_seq", "P_RRT", "P_full": the names in messages.
constexpr const char* boundTitle(BoundKind kind) {
  constexpr std::array<const char*, kNumBoundKinds> titles = {"P_stab", "P_pose", "P_seq", "P_RRT",
                                                              "P_full"};
  return titles[static_cast<int>(kind)];
}

/// The bound named by boundName, or nullopt.
constexpr std::optional<BoundKind> parseBoundName(std::string_view name) {
  for (const BoundKind k : kAllBoundKinds)
    if (name == boundName(k)) return k;
  return std::nullopt;
}

}  // namespace baustelle
