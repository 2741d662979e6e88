#include "planner/statistics.hpp"

#include <fmt/format.h>

namespace baustelle::planner {

plan::Statistics statisticsOf(const plan::Plan& p) {
  int instances = 0, restarted = 0, motion = 0, rrt = 0;
  double logic = 0, pose = 0, seq = 0, full = 0, rrt_s = 0, total = 0;
  plan::Statistics s;
  for (const plan::Subgoal& g : p.subgoals) {
    const plan::BoundAttempts& a_pose = g.attemptsOf(BoundKind::kPose);
    const plan::BoundAttempts& a_seq = g.attemptsOf(BoundKind::kSeq);
    instances += a_pose.calls + a_seq.calls;
    restarted += a_pose.restarted + a_seq.restarted;
    motion += 1;
    rrt += g.bound_used == BoundKind::kRrt ? 1 : 0;
    logic += g.secondsOf(BoundKind::kStab);
    pose += g.secondsOf(BoundKind::kPose);
    seq += g.secondsOf(BoundKind::kSeq);
    full += g.secondsOf(BoundKind::kFull);
    rrt_s += g.secondsOf(BoundKind::kRrt);
    total += g.total_seconds;
    s.n_h.push_back(g.n_h);
  }
  auto percent = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
  s.parts_placed = static_cast<int>(p.placements.size());
  s.parts_total = p.header.design.parts;
  s.subgoals = static_cast<int>(p.subgoals.size());
  s.nlp_instances = instances;
  s.nlp_restarted_percent = percent(restarted, instances);
  s.motion_problems = motion;
  s.rrt_percent = percent(rrt, motion);
  s.logic_stab_seconds = logic;
  s.pose_seconds = pose;
  s.seq_seconds = seq;
  s.rrt_full_seconds = full + rrt_s;
  s.total_seconds = total;
  return s;
}

std::string formatStatistics(const plan::Statistics& s) {
  std::string out;
  out +=
      fmt::format("parts placed {}/{} in {} subgoals\n", s.parts_placed, s.parts_total, s.subgoals);
  out += fmt::format("{:>10} {:>8} {:>13} {:>9} {:>9} {:>14} {:>9}\n", "% restarts", "% RRT",
                     "Logic&P_stab", "P_pose", "P_seq", "P_RRT&P_full", "total");
  out += fmt::format("{:>10.1f} {:>8.1f} {:>12.2f}s {:>8.2f}s {:>8.2f}s {:>13.2f}s {:>8.2f}s\n",
                     s.nlp_restarted_percent, s.rrt_percent, s.logic_stab_seconds, s.pose_seconds,
                     s.seq_seconds, s.rrt_full_seconds, s.total_seconds);
  return out;
}

}  // namespace baustelle::planner
