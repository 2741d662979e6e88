#pragma once
// What a temporary prop is as a solid (docs/plan-format.md, "props"): the one definition the
// planner's collision scene and the verifier both build their bodies from, the planner from its
// prop sites, the verifier from the plan file's records.
//
// A vertical cylinder of the plan's prop radius, its axis through the head (x, y), from the
// ground up to kPropHeadClearance below the lowest point of the supported part's underside over
// the cylinder's cross-section: the shaft never touches the part it carries (on an inclined
// underside the head is shaped to the face, stability/props.hpp, and is not modelled), so the
// part coming down onto its prop is not a collision, while anything else passing through the
// shaft is.

#include <optional>

#include "design/design.hpp"
#include "geometry/pose.hpp"
#include "geometry/shape.hpp"

namespace baustelle::plan {

/// m: the shaft stops this far below the part it carries.
inline constexpr double kPropHeadClearance = 0.01;

/// A prop's solid: shape in its own frame (along z, centred) at X_WS.
struct PropBody {
  Cylinder shape;
  Pose X_WS = Pose::Identity();
};

/// The body of a prop of `radius` whose head is at top_W under `supported` (its convex hull at
/// its target; nullptr: the head's height is used as is; lowered by at most radius tan 60
/// degrees, the steepest underside a prop stands under); nullopt when nothing of it is left
/// above the ground (a head at most kPropHeadClearance high).
std::optional<PropBody> propBody(const Vec3& top_W, double radius, const Part* supported);

}  // namespace baustelle::plan
