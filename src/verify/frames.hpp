#pragma once
// The frames export (`baustelle export PLAN --frames OUT.json`, docs/plan-format.md "Frames
// export"): every shape of the plan (robot collision bodies, scaled parts, temporary props) with
// its world pose at the plan's samples, so programs without our kinematics can replay a plan.
#include <ostream>

#include <nlohmann/json.hpp>

#include "verify/plan.hpp"

namespace baustelle::verify {

struct FramesOptions {
  int stride = 1;  ///< keep every stride-th sample (switch samples and the last are always kept)
  /// A shape's pose is null in a sample when it equals the pose in the previous exported sample.
  bool only_moving = false;
};

/// {"format": "baustelle-frames", "version": 1, "design": NAME, "shapes": [...], "samples":
/// [{"t", "poses"}]}: robot bodies first (owner "crane", then "mobile"), then the parts in design
/// order (owner "part:ID", type "convex", vertices scaled, in the part's design frame P), then
/// the temporary props (owner "prop:ID", type "cylinder", standing from "t_installed" to
/// "t_removed", -1: to the end; their pose is fixed). A part is at its stock pose before its
/// first grasp, at X_WH(q(t)) X_HP while held, at its target from its placement on. Throws
/// std::invalid_argument for stride < 1.
nlohmann::json exportFrames(const PlanContext& plan, const FramesOptions& options = {});

/// The same document written to out as compact JSON, one sample per line, without holding it in
/// memory (the full pavilion's export is hundreds of MB as a JSON tree).
void writeFrames(const PlanContext& plan, const FramesOptions& options, std::ostream& out);

}  // namespace baustelle::verify
