#pragma once
// The verifier's collision sweep: every moving body (robot bodies on moving links, held parts)
// against the static world (parts in the stock until picked and at their targets from their
// placement on, the robots' fixed bodies, the ground) and against each other, along the linearly
// interpolated trajectories, at a resolution where no point of a moving body moves more than
// max_step and no joint turns more than max_angle_step between checked states. A pair's
// distance bounds how many states it can be skipped: it cannot shrink faster than the two objects
// move. The same sweep replays a stretch of the plan with the robots perturbed (the robustness
// check). Only src/robot's kinematics and src/geometry's distances: never komo's.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "verify/plan.hpp"

namespace baustelle::verify {

struct SweepOptions {
  double max_step = 0.01;                      ///< m: displacement of any point between checks
  double max_angle_step = 0.0087266462599716;  ///< rad (0.5 degree): joint rotation between checks
  double penetration_tolerance = 1e-3;         ///< m: deeper overlaps are collisions
  /// m: a held part may penetrate the parts it has interfaces with (at their targets) and the
  /// ground, for a ground part, this deep: they are built flush against each other.
  double contact_tolerance = 1e-3;
  bool distance_skipping = true;  ///< false: every candidate pair at every state (cross-checks)
  /// Pairs whose swept boxes come this close are measured too (at an interval's first state,
  /// then as often as the collision check needs): for clearance reports. 0: only the pairs the
  /// collision check needs.
  double clearance_window = 0;
  /// Robustness replays: the contacts a plan makes on purpose are not checked: a held part with
  /// its interface partners, the ground and either robot's tool, and the tools with the parts
  /// the replayed stretch handles.
  bool skip_design_contacts = false;
};

/// How the sweep moves the robots: their base poses and an offset added to every configuration.
struct SweepRobots {
  std::array<Pose, kNumRobots> X_WB;
  std::array<Eigen::VectorXd, kNumRobots> q_offset;
};
/// As the plan has them (no offset).
SweepRobots planRobots(const PlanContext& plan);

/// One checked pair at one state: moving object a against a moving object, a static object or
/// the ground.
struct SweepPair {
  long long state = 0;  ///< counts states over the sweep (consecutive within an interval)
  int interval = 0;     ///< samples interval .. interval + 1
  double t = 0;
  double distance = 0;    ///< signed, m
  double tolerance = 0;   ///< penetration allowed for this pair
  std::uint64_t key = 0;  ///< identifies the pair
  /// a: a robot body (a_body >= 0) or a held part (a_part >= 0, a_robot its holder).
  int a_robot = -1, a_body = -1, a_part = -1;
  bool a_tool = false;  ///< a is a tool body
  /// b: a robot body, a part (moving or at rest), or the ground (all -1).
  int b_robot = -1, b_body = -1, b_part = -1;
  bool b_tool = false;
  bool b_static = false;  ///< b is in the static world (a part at rest, a fixed body, the ground)
};

/// Totals of a sweep.
struct SweepResult {
  long long states_checked = 0;
  long long distance_queries = 0;
  double min_distance = 0;  ///< smallest signed distance of a checked pair (inf: none)
};

/// Sweeps the intervals first .. last - 1 of the plan's trajectory (samples first to last),
/// calling visit for every pair distance it evaluates. The static world at sample `first` is
/// the plan's (parts picked before it are gone from the stock, parts placed before it are at
/// their targets).
class CollisionSweep {
 public:
  CollisionSweep(const PlanContext& plan, const SweepOptions& options, const SweepRobots& robots);
  ~CollisionSweep();

  SweepResult run(int first, int last, const std::function<void(const SweepPair&)>& visit);

  /// "P012, crane/crane_hook_body/hook" (a, then b; the ground as "ground").
  std::string names(const SweepPair& pair) const;
  /// Whether parts a and b touch at their targets by the design's interfaces (b = -1: a rests on
  /// the ground).
  bool partners(int a, int b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace baustelle::verify
