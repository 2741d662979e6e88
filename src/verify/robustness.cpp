#include "verify/robustness.hpp"

#include <algorithm>
#include <random>

#include <fmt/format.h>

namespace baustelle::verify {

namespace {

/// A uniform random point in the unit ball.
Vec3 inBall(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  while (true) {
    // z, y, x in that order, in statements of their own: the order of a constructor's
    // arguments is unspecified (GCC right to left, clang left to right).
    const double z = u(rng);
    const double y = u(rng);
    const double x = u(rng);
    const Vec3 v(x, y, z);
    if (v.squaredNorm() <= 1) return v;
  }
}

/// The plan's robots off by the errors (RobustnessOptions).
SweepRobots perturbed(const PlanContext& plan, const RobustnessOptions& o, std::mt19937_64& rng) {
  SweepRobots r = planRobots(plan);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < kNumRobots; ++k) {
    const Vec3 axis = inBall(rng);
    const double angle = u(rng) * o.angle_error;
    Pose dX = Pose::Identity();
    if (axis.norm() > 1e-12)
      dX.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    dX.translation() = o.position_error * inBall(rng);
    r.X_WB[k] = r.X_WB[k] * dX;
    const RobotModel& m = plan.robots[k].model;
    for (int j = 0; j < m.nq; ++j) {
      const bool prismatic = m.joints[m.q_joint[j]].type == JointType::kPrismatic;
      r.q_offset[k][j] = u(rng) * (prismatic ? o.position_error : o.angle_error);
    }
  }
  return r;
}

}  // namespace

RobustnessReport checkRobustness(const PlanContext& plan, const SweepOptions& sweep,
                                 const RobustnessOptions& o) {
  RobustnessReport report;
  if (o.samples <= 0) return report;
  report.checked = true;
  SweepOptions so = sweep;
  so.skip_design_contacts = true;
  so.clearance_window = 0;
  // All replays together check at most sweep.max_states states; a replay the budget (or an
  // interval too large to check) leaves unchecked counts as not collision-free.
  double states = 0;
  for (std::size_t k = 0; k < plan.subgoals.size(); ++k) {
    const PlanSubgoal& s = plan.subgoals[k];
    if (s.begin < 0 || s.end <= s.begin) continue;
    PlacementRobustness pr;
    pr.subgoal = static_cast<int>(k);
    for (const int p : s.parts)
      pr.parts += (pr.parts.empty() ? "" : ", ") + plan.design.parts[p].id;
    // One generator per placement, so a placement's replays do not depend on the others'.
    std::seed_seq seq{static_cast<std::uint32_t>(o.seed), static_cast<std::uint32_t>(o.seed >> 32),
                      static_cast<std::uint32_t>(k)};
    std::mt19937_64 rng(seq);
    for (int n = 0; n < o.samples; ++n) {
      so.max_states = std::max(0.0, sweep.max_states - states);
      CollisionSweep replay(plan, so, perturbed(plan, o, rng));
      bool hit = false;
      const SweepResult r = replay.run(s.begin, s.end, [&](const SweepPair& p) {
        if (hit || p.distance + p.tolerance >= 0) return;
        hit = true;
        if (pr.collision.empty())
          pr.collision = fmt::format("{} overlap by {:.1f} mm at t={:.3f} s", replay.names(p),
                                     -p.distance * 1e3, p.t);
      });
      states += static_cast<double>(r.states_checked);
      if (!hit && !r.complete()) {
        hit = true;
        if (pr.collision.empty())
          pr.collision = r.stopped_at >= 0
                             ? fmt::format(
                                   "not checked from t={:.3f} s: the replays need more than {:g} "
                                   "checked states",
                                   r.stopped_t, sweep.max_states)
                             : fmt::format("not checked: a motion too large to check at t={:.3f} s",
                                           r.unchecked.front().t0);
      }
      ++pr.samples;
      pr.free += hit ? 0 : 1;
    }
    ++report.placements;
    report.robust_placements += pr.free == pr.samples ? 1 : 0;
    report.samples += pr.samples;
    report.free_samples += pr.free;
    report.per_placement.push_back(std::move(pr));
  }
  return report;
}

}  // namespace baustelle::verify
