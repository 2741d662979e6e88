#pragma once
// The verifier's collision sweep: every moving body (robot bodies on moving links, held parts)
// against the static world (parts in the stock until picked and at their targets from their
// placement on, the robots' fixed bodies, the temporary props from their installation to their
// removal, the ground) and against each other, along the linearly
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

/// States checked between two samples at most: a legitimate interval of the pavilion's plan
/// needs a few thousand at the finest resolution; more means a point moving kilometres between
/// two samples, which no velocity limit allows.
inline constexpr double kMaxStatesPerInterval = 1e6;
/// States of a verification's sweep, and of all its robustness replays together: the pavilion's
/// plan needs about 10^6 at the defaults; 10^9 bounds a verification to about an hour whatever
/// the plan.
inline constexpr double kMaxSweepStates = 1e9;

struct SweepOptions {
  double max_step = 0.01;                      ///< m: displacement of any point between checks
  double max_angle_step = 0.0087266462599716;  ///< rad (0.5 degree): joint rotation between checks
  double penetration_tolerance = 1e-3;         ///< m: deeper overlaps are collisions
  /// m: a held part may penetrate the parts it has interfaces with (at their targets) and the
  /// ground, for a ground part, this deep: they are built flush against each other.
  double contact_tolerance = 1e-3;
  /// m: ... but only while the held part is this close to its target (at either end of the
  /// interval) and the partner is at its own: the insertion's last stretch, not a brush against
  /// a partner on the way or in the stock.
  double contact_distance = 0.25;
  bool distance_skipping = true;  ///< false: every candidate pair at every state (cross-checks)
  /// Pairs whose swept boxes come this close are measured too (at an interval's first state,
  /// then as often as the collision check needs): for clearance reports. 0: only the pairs the
  /// collision check needs.
  double clearance_window = 0;
  /// Robustness replays: the contacts a plan makes on purpose are not checked: a held part with
  /// its interface partners, the ground and either robot's tool, and the tools with the parts
  /// the replayed stretch handles.
  bool skip_design_contacts = false;
  /// States a run may check in all (kMaxSweepStates); the intervals after the one that would
  /// exceed it are not checked (SweepResult::stopped_at).
  double max_states = kMaxSweepStates;
};

/// An interval the sweep did not check: its motion needs more than kMaxStatesPerInterval states.
struct SweepGap {
  int interval = 0;  ///< samples interval .. interval + 1
  double t0 = 0, t1 = 0;
  double displacement = 0;  ///< m: bound on any point's motion
  double angle = 0;         ///< rad: largest joint rotation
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
  /// b: a robot body, a part (moving or at rest), a prop (b_prop, index in PlanContext::props),
  /// or the ground (all -1).
  int b_robot = -1, b_body = -1, b_part = -1, b_prop = -1;
  bool b_tool = false;
  bool b_static = false;  ///< b is in the static world (a part at rest, a fixed body, the ground)
};

/// Totals of a sweep.
struct SweepResult {
  long long states_checked = 0;
  long long distance_queries = 0;
  double min_distance = 0;          ///< smallest signed distance of a checked pair (inf: none)
  std::vector<SweepGap> unchecked;  ///< intervals too large to check (skipped)
  /// The first interval not checked because max_states would be exceeded (-1: none); the sweep
  /// stops there.
  int stopped_at = -1;
  double stopped_t = 0;  ///< its start time
  bool complete() const { return unchecked.empty() && stopped_at < 0; }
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

  /// "P012, crane/crane_hook_body/hook" (a, then b; the ground as "ground", a prop as "prop S3").
  std::string names(const SweepPair& pair) const;
  /// Whether parts a and b touch at their targets by the design's interfaces (b = -1: a rests on
  /// the ground).
  bool partners(int a, int b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace baustelle::verify
