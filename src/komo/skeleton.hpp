#pragma once
// Skeletons: the action sequence a KOMO problem is built from (DESIGN.md 2-3), and the modes it
// implies. Action k (0-based) ends phase k + 1; in a problem with n slices per phase it ends at
// slice (k + 1) n (P_seq: n = 1, P_full: n = n_t). Modes of a part p:
//   in stock            before pick(p)
//   held by the crane   from pick(p) to handover(p)    (grasp variable of mode "crane holds p")
//   held by the mobile  from handover(p) to place(p)   (grasp variable of mode "mobile holds p")
//   placed              from place(p) on
// A mode starts at the switch slice itself (the part's pose there is given by the new mode and
// equals the old one: KOMO's stable switch).

#include <string>
#include <vector>

#include "design/design.hpp"

namespace baustelle::komo {

enum class ActionKind { kPick, kLiftUp, kHandover, kPlace };
/// "pick", "liftUp", "handover", "place" (the PDDL action names).
const char* actionName(ActionKind kind);

/// One symbolic action on a part (design index); the robots are implied by the kind.
struct Action {
  ActionKind kind = ActionKind::kPick;
  int part = -1;
  bool operator==(const Action&) const = default;
};

using Skeleton = std::vector<Action>;

/// When each mode of one part starts, as action indices (0-based; -1 when absent).
struct PartSchedule {
  int part = -1;
  int pick = -1, lift = -1, handover = -1, place = -1;
  int crane_grasp = -1;   ///< index of the crane's grasp variable of this part (seq/full)
  int mobile_grasp = -1;  ///< index of the mobile robot's grasp variable
};

/// The per-part schedules of a skeleton, in order of first appearance. Throws
/// std::invalid_argument naming the action when the skeleton is not well formed: every part must
/// go pick, (liftUp), handover, place in this order, each once; a robot holds at most one part at
/// a time (the crane from pick to handover, the mobile robot from handover to place).
std::vector<PartSchedule> analyseSkeleton(const Skeleton& skeleton);

/// The canonical skeleton placing parts one after another: pick, liftUp, handover, place each.
Skeleton sequentialSkeleton(const std::vector<int>& parts);

/// "(pick crane P001) (liftUp crane P001) ..." with the design's part ids.
std::string formatSkeleton(const Skeleton& skeleton, const Design& design);

/// Parses the format of formatSkeleton (robot names are ignored, part ids resolved in design).
/// Throws std::invalid_argument naming the token on error.
Skeleton parseSkeleton(const std::string& text, const Design& design);

}  // namespace baustelle::komo
