#include "planner/plan_records.hpp"

#include <algorithm>
#include <cmath>

#include "core/hash.hpp"
#include "design/io.hpp"
#include "komo/skeleton.hpp"

namespace baustelle::planner {

namespace {

/// Limits as the plan holds them: continuous joints' infinities as -+1e30 (JSON has no inf).
std::vector<double> limitsRecord(const Eigen::VectorXd& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out[static_cast<std::size_t>(i)] = std::isfinite(v[i]) ? v[i] : (v[i] > 0 ? 1e30 : -1e30);
  return out;
}

plan::RobotRecord robotRecord(const RobotModel& model, const std::string& urdf,
                              const std::string& urdf_text, const Pose& X_WB,
                              const std::string& tool, const Eigen::VectorXd& lower,
                              const Eigen::VectorXd& upper) {
  plan::RobotRecord r;
  r.urdf = urdf;
  r.urdf_hash = fnv1a64(urdf_text);
  r.X_WB = plan::toRecord(X_WB);
  r.tool = tool;
  for (const int j : model.q_joint) r.joints.push_back(model.joints[j].name);
  r.lower = limitsRecord(lower);
  r.upper = limitsRecord(upper);
  return r;
}

}  // namespace

plan::Header planHeader(const Design& design, const std::string& design_file,
                        const TeamRecord& team, const SiteLayout& layout,
                        const PlannerOptions& options, std::uint64_t seed) {
  plan::Header h;
  h.design.name = design.name;
  h.design.parts = design.size();
  h.design.hash = fnv1a64(designToJson(design));
  if (!design_file.empty()) h.design.file = design_file;
  if (!design.origin.generator.empty()) h.design.origin = design.origin;
  h.robots[kCrane] =
      robotRecord(*team.crane, team.crane_urdf, team.crane_urdf_text, layout.crane_X_WB,
                  team.crane_tool, layout.crane_q_lower, layout.crane_q_upper);
  h.robots[kMobile] =
      robotRecord(*team.mobile, team.mobile_urdf, team.mobile_urdf_text, layout.mobile_X_WB,
                  team.mobile_tool, layout.mobile_q_lower, layout.mobile_q_upper);
  h.site.part_scale = options.part_scale;
  for (int p = 0; p < design.size(); ++p)
    h.site.stock.push_back({design.parts[p].id, plan::toRecord(layout.X_WP_stock[p])});
  h.options = toJson(options);
  h.seed = seed;
  return h;
}

void SubgoalCounts::add(const komo::BoundVerdict& v) {
  plan::BoundAttempts& a = attempts[static_cast<int>(v.kind)];
  ++a.calls;
  a.solves += v.solves;
  a.restarts += v.restarts;
  a.restarted += v.restarts > 0 ? 1 : 0;
  a.feasible += v.feasible ? 1 : 0;
  seconds[static_cast<int>(v.kind)] += v.seconds;
}

void SubgoalCounts::add(const SubgoalCounts& other) {
  for (int k = 0; k < kNumBoundKinds; ++k) {
    plan::BoundAttempts& a = attempts[k];
    const plan::BoundAttempts& b = other.attempts[k];
    a.calls += b.calls;
    a.solves += b.solves;
    a.restarts += b.restarts;
    a.restarted += b.restarted;
    a.feasible += b.feasible;
    seconds[k] += other.seconds[k];
  }
}

plan::SubgoalBlock subgoalBlock(const Design& design, const TeamRecord& team, int index, double t0,
                                double crew_seconds, const Candidate& chosen,
                                const komo::BoundVerdict& verdict, const SubgoalSearch& search,
                                const SubgoalCounts& counts, double seconds) {
  const komo::Solution& sol = verdict.solution;
  const std::vector<std::vector<Eigen::VectorXd>> q = {sol.q[kCrane], sol.q[kMobile]};
  const std::vector<Eigen::VectorXd> v = {team.crane->velocity_limit, team.mobile->velocity_limit};
  const std::vector<double> times = retimeToVelocityLimits(sol.times, sol.slices_per_phase, q, v);
  const double t_motion = t0 + crew_seconds;
  auto at = [&](int slice) { return t_motion + times[slice] - times[0]; };

  plan::SubgoalBlock b;
  if (crew_seconds > 0) {  // the robots rest where the solution starts while the crew works
    b.samples.t.push_back(t_motion);
    b.samples.q[kCrane].push_back(sol.q[kCrane][0]);
    b.samples.q[kMobile].push_back(sol.q[kMobile][0]);
  }
  for (int s = 1; s < sol.numSlices(); ++s) {
    b.samples.t.push_back(at(s));
    b.samples.q[kCrane].push_back(sol.q[kCrane][s]);
    b.samples.q[kMobile].push_back(sol.q[kMobile][s]);
  }
  for (const komo::Solution::Grasp& g : sol.grasps) {
    plan::Grasp r;
    r.part = design.parts[g.part].id;
    r.robot = static_cast<Robot>(g.robot);
    r.t_begin = at(g.begin);
    r.t_end = at(g.end);
    const Eigen::Quaterniond qr(g.X_HP.rotation());
    const Vec3 p = g.X_HP.translation();
    r.p_HP = {p.x(), p.y(), p.z()};
    r.q_HP = {qr.w(), qr.x(), qr.y(), qr.z()};
    r.subgoal = index;
    b.grasps.push_back(r);
  }
  for (std::size_t k = 0; k < sol.skeleton.size(); ++k) {
    if (sol.skeleton[k].kind != komo::ActionKind::kPlace) continue;
    const int part = sol.skeleton[k].part;
    plan::Placement& pl = b.placements.emplace_back();
    pl.part = design.parts[part].id;
    pl.t = at(sol.action_slices[k]);
    pl.subgoal = index;
    for (const komo::Solution::Insertion& i : sol.insertions)
      if (i.part == part)
        pl.insertion =
            plan::InsertionRecord{{i.d_W.x(), i.d_W.y(), i.d_W.z()}, i.distance, at(i.begin)};
  }

  plan::Subgoal& s = b.subgoal;
  s.index = index;
  s.n_h = search.n_h;
  for (const int p : chosen.parts) s.parts.push_back(design.parts[p].id);
  s.skeleton = komo::formatSkeleton(sol.skeleton, design);
  s.t_begin = t0;
  s.t_end = at(sol.numSlices() - 1);
  s.psi = chosen.psi;
  s.candidates = search.candidates;
  s.bound_used = verdict.kind;
  s.attempts = counts.attempts;
  s.failed_horizons = search.failed_horizons;
  s.seconds = counts.seconds;
  s.total_seconds = seconds;
  return b;
}

std::vector<double> retimeToVelocityLimits(const std::vector<double>& times, int slices_per_phase,
                                           const std::vector<std::vector<Eigen::VectorXd>>& q,
                                           const std::vector<Eigen::VectorXd>& velocity,
                                           double margin) {
  const int n = static_cast<int>(times.size());
  std::vector<double> out(times.size());
  if (n == 0) return out;
  out[0] = times[0];
  const int per = std::max(1, slices_per_phase);
  for (int begin = 0; begin + 1 < n; begin += per) {
    const int end = std::min(n - 1, begin + per);
    // The phase's slowest admissible uniform scale: every interval's required duration.
    double scale = 1.0;
    for (int s = begin; s < end; ++s) {
      const double dt = times[s + 1] - times[s];
      for (std::size_t r = 0; r < q.size(); ++r) {
        if (q[r].empty()) continue;
        const Eigen::VectorXd dq = (q[r][s + 1] - q[r][s]).cwiseAbs();
        for (Eigen::Index j = 0; j < dq.size(); ++j) {
          const double vmax = velocity[r][j] * (1.0 - margin);
          if (std::isfinite(vmax) && vmax > 0 && dt > 0)
            scale = std::max(scale, dq[j] / (vmax * dt));
        }
      }
    }
    for (int s = begin; s < end; ++s) out[s + 1] = out[s] + (times[s + 1] - times[s]) * scale;
  }
  return out;
}

}  // namespace baustelle::planner
