#pragma once
// The independent re-check of a bound's solution: a separate code path from the NLP features
// (plain forward kinematics and geometry::signedDistance, no Jacobians, no margins, no relaxed
// pairs), so a wrong feature or Jacobian cannot hide a bad solution. It checks
//   - collisions at every sample: P_full at substeps x finer time resolution, and bisected where
//     the clearance does not prove the gap between two samples free (joints linearly
//     interpolated between slices), P_seq/P_pose at the slices; every moving robot body and every
//     held part against the placed and stocked parts, the crane's mast, the temporary props, the
//     ground (as a large box), the other robot and the other held parts; a pair fails when it
//     penetrates by more than penetration_tolerance (robot self-pairs and the bodies that touch
//     the ground by design are not checked); P_full's start (the previous subgoal's end) against
//     the props only: the crew may have installed one where a robot stands;
//   - joint limits at every sample;
//   - each part's pose at its mode switches: in the stock at pick, the same from both holders at
//     the handover, at its target at place (within position and angle tolerances): the one grasp
//     of each mode agrees with both of its ends, i.e. the grasp is constant over the mode;
//   - touch: |signed distance| between the holder's tool shape and the part <= touch_tolerance;
//   - postLift / preHandover heights and (P_full) zero velocity at the switches.

#include <limits>
#include <string>
#include <vector>

#include "komo/scene.hpp"
#include "komo/solution.hpp"

namespace baustelle::komo {

struct RecheckOptions {
  int substeps = 5;  ///< P_full samples per slice interval, at least
  /// P_full: between two samples whose clearances (least distance of the pairs that can
  /// change) do not prove that nothing can meet in between (d0 + d1 <= 2 x the travel of any
  /// point), bisect until no point travels more than this (m; the verifier's resolution; 0:
  /// substeps only) ...
  double max_step = 0.01;
  int max_refinements = 200000;         ///< ... with at most this many extra samples in all
  double penetration_tolerance = 1e-3;  ///< m
  double position_tolerance = 1e-3;     ///< m, part poses at the switches
  double angle_tolerance = 0.1 * 3.14159265358979323846 / 180.0;  ///< rad (0.1 degree)
  double touch_tolerance = 1e-3;                                  ///< m
  double limit_tolerance = 1e-6;                                  ///< rad or m
  double velocity_tolerance = 1e-3;  ///< rad or m per slice, zero velocity at switches
  double lift_margin = 0.0;          ///< m, postLift height required (minus the tolerance)
  double handover_margin = 0.0;      ///< m, preHandover height above the target's top
  int max_messages = 20;             ///< violations listed (all are counted)
};

struct RecheckReport {
  bool ok = true;
  std::vector<std::string> violations;  ///< the first max_messages, readable
  int num_violations = 0;
  int samples = 0;                                                ///< time samples checked
  int distance_queries = 0;                                       ///< signed-distance evaluations
  double min_distance = std::numeric_limits<double>::infinity();  ///< over the checked pairs, m
  /// "ok (N samples, min distance D m)" or the count and the first violation.
  std::string summary() const;
};

/// Re-checks solution in scene (see the file comment).
RecheckReport recheckSolution(const Scene& scene, const Solution& solution,
                              const RecheckOptions& options = {});

}  // namespace baustelle::komo
