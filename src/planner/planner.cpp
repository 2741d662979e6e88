#include "planner/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "design/io.hpp"
#include "komo/bounds.hpp"
#include "komo/scene.hpp"
#include "komo/skeleton.hpp"
#include "logic/construction.hpp"
#include "logic/grounding.hpp"
#include "logic/search.hpp"
#include "motion/rrt.hpp"
#include "site/layout.hpp"
#include "stability/bound.hpp"
#include "stability/model.hpp"

namespace baustelle::planner {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

nlohmann::json poseJson(const Pose& X) {
  const Eigen::Quaterniond q(X.rotation());
  const Vec3 p = X.translation();
  return {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
}

std::vector<double> limitsJson(const Eigen::VectorXd& v) {
  std::vector<double> out(static_cast<std::size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out[static_cast<std::size_t>(i)] = std::isfinite(v[i]) ? v[i] : (v[i] > 0 ? 1e30 : -1e30);
  return out;
}

nlohmann::json robotJson(const RobotModel& model, const std::string& urdf,
                         const std::string& urdf_text, const Pose& X_WB, const std::string& tool,
                         const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  std::vector<std::string> joints;
  for (const int j : model.q_joint) joints.push_back(model.joints[j].name);
  return {{"urdf", urdf},
          {"urdf_hash", fnv1a64(urdf_text)},
          {"X_WB", poseJson(X_WB)},
          {"tool", tool},
          {"joints", joints},
          {"lower", limitsJson(lower)},
          {"upper", limitsJson(upper)}};
}

/// Per-bound counters of one subgoal (summed over its candidates and horizons).
struct BoundCounts {
  int calls = 0, solves = 0, restarts = 0, restarted = 0, feasible = 0;
  double seconds = 0;
  void add(const komo::BoundResult& r) {
    ++calls;
    solves += r.solves;
    restarts += r.restarts;
    restarted += r.restarts > 0 ? 1 : 0;
    feasible += r.feasible ? 1 : 0;
    seconds += r.seconds;
  }
  nlohmann::json json() const {
    return {{"calls", calls},
            {"solves", solves},
            {"restarts", restarts},
            {"restarted", restarted},
            {"feasible", feasible}};
  }
};

struct SubgoalCounts {
  BoundCounts pose, seq, full, rrt;
  double logic_stab = 0;
};

struct Candidate {
  komo::Skeleton skeleton;
  std::vector<int> parts;  ///< placed by the skeleton, in order
  double psi = 0;
  int order = 0;  ///< breadth-first position
  bool known_failing = false;
  /// A part of it failed before, alone or with others: P_RRT gets the retry budget.
  bool retried = false;
  bool in_prefix = false;  ///< in B' (the epsilon rule's set)
};

/// The outcome of one subgoal attempt at one horizon.
struct Attempt {
  bool success = false;
  Candidate chosen;
  komo::BoundResult result;
  std::string bound_used;
  std::size_t skeletons = 0, expansions = 0;
  bool exhausted = false;
  int evaluated = 0;
};

class Planner {
 public:
  Planner(const PlanInput& in, const PlannerOptions& options, std::uint64_t seed)
      : in_(in), design_(*in.design), options_(options), seed_(seed) {
    SiteOptions site;
    site.part_scale = options.part_scale;
    layout_ = computeSiteLayout(design_, *in.crane, *in.mobile, site);
    scene_options_.part_scale = options.part_scale;
    scene_options_.crane_tool = site.crane_tool;
    scene_options_.mobile_tool = site.mobile_tool;

    spec_.parts = logic::indexedPartNames(design_.size());
    spec_.ground = design_.groundParts();
    for (int i = 0; i < design_.size(); ++i)
      for (const int j : design_.neighbours[i])
        if (i < j) spec_.neighbours.emplace_back(i, j);
    task_ = logic::groundTask(*in.domain, logic::constructionProblem(spec_));
    index_ = logic::constructionIndex(task_, spec_);
    action_of_.assign(static_cast<std::size_t>(task_.numActions()), komo::Action{});
    auto file = [&](const std::vector<int>& ids, komo::ActionKind kind) {
      for (int p = 0; p < design_.size(); ++p)
        if (ids[p] >= 0) action_of_[ids[p]] = komo::Action{kind, p};
    };
    file(index_.pick, komo::ActionKind::kPick);
    file(index_.lift_up, komo::ActionKind::kLiftUp);
    file(index_.handover, komo::ActionKind::kHandover);
    file(index_.place, komo::ActionKind::kPlace);

    stability_model_ = makeStabilityModel(design_);
    stability_ = std::make_unique<StabilityBound>(stability_model_, options.psi);
    failing_.assign(design_.size(), 0);
    retry_at_.assign(design_.size(), 0);
    tenure_.assign(design_.size(), 0);
    for (const auto* list : {&layout_.reach.stock_unreachable, &layout_.reach.handover_unreachable,
                             &layout_.reach.target_unreachable})
      for (const std::string& id : *list) {
        const int p = design_.indexOf(id);
        if (p >= 0) {
          failing_[p] = 1;
          retry_at_[p] = kNever;
          last_failure_[p] = "outside the robots' reach (site reach check)";
        }
      }
    if (!layout_.reach.ok()) spdlog::warn("site: {}", layout_.reach.summary());
  }

  PlanHeader header() const {
    PlanHeader h;
    h.design = {{"name", design_.name},
                {"parts", design_.size()},
                {"hash", fnv1a64(designToJson(design_))},
                {"file", in_.design_file.empty() ? nlohmann::json(nullptr)
                                                 : nlohmann::json(in_.design_file)}};
    if (!design_.origin.generator.empty())
      h.design["origin"] = {{"generator", design_.origin.generator},
                            {"seed", design_.origin.seed},
                            {"params", design_.origin.params}};
    else
      h.design["origin"] = nullptr;
    h.robots = {{"crane", robotJson(*in_.crane, in_.crane_urdf, in_.crane_urdf_text,
                                    layout_.crane_X_WB, scene_options_.crane_tool,
                                    layout_.crane_q_lower, layout_.crane_q_upper)},
                {"mobile", robotJson(*in_.mobile, in_.mobile_urdf, in_.mobile_urdf_text,
                                     layout_.mobile_X_WB, scene_options_.mobile_tool,
                                     layout_.mobile_q_lower, layout_.mobile_q_upper)}};
    nlohmann::json stock = nlohmann::json::array();
    for (int p = 0; p < design_.size(); ++p)
      stock.push_back({{"part", design_.parts[p].id}, {"X_WP", poseJson(layout_.X_WP_stock[p])}});
    h.site = {{"part_scale", options_.part_scale}, {"stock", stock}};
    h.options = toJson(options_);
    h.seed = seed_;
    h.parts_total = design_.size();
    h.q_crane_start = layout_.crane_q_start;
    h.q_mobile_start = layout_.mobile_q_start;
    return h;
  }

  PlanResult run(PlanDocument& doc, const std::string& out_path, int n_h, int successes,
                 const ProgressCallback& progress) {
    const Clock::time_point t0 = Clock::now();
    placed_.assign(design_.size(), 0);
    for (const std::string& id : doc.placedIds()) placed_[design_.indexOf(id)] = 1;
    const int placed_at_start = static_cast<int>(doc.placedIds().size());
    PlanStatus status;
    auto report = [&](const std::string& message) {
      if (!progress) return;
      Progress p;
      p.total = design_.size();
      p.placed = placedCount();
      p.subgoal = doc.numSubgoals();
      p.n_h = n_h;
      p.elapsed = since(t0);
      const int done = p.placed - placed_at_start;
      p.eta = done > 0 ? p.elapsed / done * (p.total - p.placed) : 0;
      p.message = message;
      progress(p);
    };

    std::vector<int> failed_horizons;
    SubgoalCounts counts;
    Clock::time_point subgoal_t0 = Clock::now();
    while (placedCount() < design_.size()) {
      const int remaining = design_.size() - placedCount();
      const int h = std::min(n_h, remaining);
      const Attempt a = attempt(doc.numSubgoals(), h, counts);
      if (a.success) {
        commit(doc, a, h, failed_horizons, counts, since(subgoal_t0));
        ++successes;
        if (successes >= 2 && n_h < options_.n_max) {
          ++n_h;
          successes = 0;
        }
        status.planner_state = plannerState(n_h, successes);
        status.statistics = statistics(doc);
        doc.write(out_path, status);
        report(fmt::format("placed {} ({})", fmt::join(idsOf(a.chosen.parts), " "), a.bound_used));
        failed_horizons.clear();
        counts = {};
        subgoal_t0 = Clock::now();
        continue;
      }
      failed_horizons.push_back(h);
      successes = 0;
      if (h > 1) {
        n_h = h - 1;
        report(fmt::format("nothing found at n_h = {}; trying n_h = {}", h, n_h));
        continue;
      }
      // Stuck at n_h = 1: no supported part can be placed.
      for (int p = 0; p < design_.size(); ++p) {
        if (placed_[p]) continue;
        status.unplaced.push_back({{"part", design_.parts[p].id}, {"reason", whyNot(p)}});
      }
      report(fmt::format("stuck: {} parts cannot be placed", status.unplaced.size()));
      break;
    }
    status.complete = placedCount() == design_.size();
    status.planner_state = plannerState(n_h, successes);
    status.statistics = statistics(doc);
    doc.write(out_path, status);

    PlanResult result;
    result.complete = status.complete;
    result.placed = placedCount();
    result.total = design_.size();
    result.subgoals = doc.numSubgoals();
    for (const auto& u : status.unplaced)
      result.unplaced.push_back({u["part"].get<std::string>(), u["reason"].get<std::string>()});
    result.statistics = status.statistics;
    result.seconds = since(t0);
    return result;
  }

 private:
  int placedCount() const {
    return static_cast<int>(std::count(placed_.begin(), placed_.end(), 1));
  }

  std::vector<int> placedList() const {
    std::vector<int> out;
    for (int p = 0; p < design_.size(); ++p)
      if (placed_[p]) out.push_back(p);
    return out;
  }

  std::vector<std::string> idsOf(const std::vector<int>& parts) const {
    std::vector<std::string> out;
    for (const int p : parts) out.push_back(design_.parts[p].id);
    return out;
  }

  std::string whyNot(int p) const {
    const auto it = last_failure_.find(p);
    if (it != last_failure_.end()) return it->second;
    bool supported = design_.parts[p].ground;
    for (const int n : design_.neighbours[p]) supported = supported || placed_[n];
    if (!supported) return "not supported: no placed neighbour and not a ground part";
    return "not tried";
  }

  /// Skeletons for n_h new parts from the current state, ranked (file comment, steps 1-2).
  std::vector<Candidate> candidates(int n_h, Attempt& a) {
    const std::vector<int> placed = placedList();
    const logic::State root = logic::constructionState(task_, index_, placed);
    logic::SkeletonSearchOptions so;
    so.n_h = n_h;
    so.max_expansions = options_.max_expansions;
    so.max_open = 1;
    const logic::SkeletonSearchResult found =
        logic::enumerateSkeletons(task_, root, so, search_ws_);
    a.skeletons = found.skeletons.size();
    a.expansions = found.expansions;
    a.exhausted = found.exhausted;
    std::vector<Candidate> out;
    out.reserve(found.skeletons.size());
    for (std::size_t i = 0; i < found.skeletons.size(); ++i) {
      Candidate c;
      c.order = static_cast<int>(i);
      for (const int id : found.skeletons[i]) {
        const komo::Action act = action_of_[id];
        c.skeleton.push_back(act);
        if (act.kind == komo::ActionKind::kPlace) c.parts.push_back(act.part);
      }
      c.psi = stability_->evaluate(placed, c.parts);
      for (const int p : c.parts) {
        c.known_failing = c.known_failing || (failing_[p] && subgoal_ < retry_at_[p]);
        c.retried = c.retried || last_failure_.count(p) > 0;
      }
      out.push_back(std::move(c));
    }
    return out;
  }

  /// B' by the epsilon rule over the breadth-first order: the shortest prefix of at least
  /// min_candidates skeletons whose best two psi values are within the tolerated gap.
  std::size_t epsilonPrefix(const std::vector<Candidate>& all) const {
    const std::size_t n_min = static_cast<std::size_t>(options_.min_candidates);
    double best = INFINITY, second = INFINITY;
    for (std::size_t m = 0; m < all.size(); ++m) {
      const double v = all[m].psi;
      if (v < best) {
        second = best;
        best = v;
      } else if (v < second) {
        second = v;
      }
      const std::size_t size = m + 1;
      if (size >= n_min && second - best <= options_.epsilon * static_cast<double>(size) /
                                                static_cast<double>(n_min))
        return size;
    }
    return all.size();
  }

  Attempt attempt(int subgoal, int n_h, SubgoalCounts& counts) {
    Attempt a;
    subgoal_ = subgoal;
    const Clock::time_point t_logic = Clock::now();
    std::vector<Candidate> all = candidates(n_h, a);
    const std::size_t prefix = epsilonPrefix(all);
    // Rank B' by psi (then breadth-first order); at n_h = 1 the rest follows so that every
    // supported part is tried before the run gives up. Candidates with a part whose bounds
    // failed recently go after all others (see fail()).
    auto better = [](const Candidate& x, const Candidate& y) {
      if (x.psi != y.psi) return x.psi < y.psi;
      return x.order < y.order;
    };
    for (std::size_t i = 0; i < all.size(); ++i) all[i].in_prefix = i < prefix;
    if (n_h > 1) all.resize(prefix);
    std::stable_sort(all.begin(), all.end(), [&](const Candidate& x, const Candidate& y) {
      if (x.known_failing != y.known_failing) return !x.known_failing;
      if (x.in_prefix != y.in_prefix) return x.in_prefix;
      return better(x, y);
    });
    if (n_h > 1 && all.size() > static_cast<std::size_t>(options_.max_candidates))
      all.resize(static_cast<std::size_t>(options_.max_candidates));
    counts.logic_stab += since(t_logic);

    const std::vector<int> placed = placedList();
    komo::StartState start{last_crane_, last_mobile_};
    start.mobile_released = !placed.empty();
    for (std::size_t c = 0; c < all.size(); ++c) {
      Candidate& cand = all[c];
      ++a.evaluated;
      std::seed_seq seq_seed{static_cast<std::uint32_t>(seed_),
                             static_cast<std::uint32_t>(seed_ >> 32),
                             static_cast<std::uint32_t>(subgoal), static_cast<std::uint32_t>(n_h),
                             static_cast<std::uint32_t>(c)};
      std::mt19937_64 rng(seq_seed);
      const komo::Scene scene = komo::makeScene(design_, *in_.crane, *in_.mobile, layout_, placed,
                                                cand.parts, scene_options_);
      const std::string label = fmt::format("{}", fmt::join(idsOf(cand.parts), ","));

      komo::BoundOptions bound = options_.bound;
      if (cand.retried && options_.retry_restarts > bound.max_restarts) {
        const double more = (options_.retry_restarts + 1.0) / (bound.max_restarts + 1.0);
        bound.t_max_pose *= more;
        bound.t_max_seq *= more;
        bound.max_restarts = options_.retry_restarts;
      }
      const komo::BoundResult pose = komo::solvePose(scene, cand.skeleton, start, bound, rng);
      counts.pose.add(pose);
      if (!pose.feasible) {
        fail(cand, "P_pose: " + pose.reason);
        spdlog::info("{}: P_pose failed: {}", label, pose.reason);
        continue;
      }
      const komo::BoundResult seq = komo::solveSequence(scene, cand.skeleton, start, bound, rng);
      counts.seq.add(seq);
      if (!seq.feasible) {
        fail(cand, "P_seq: " + seq.reason);
        spdlog::info("{}: P_seq failed: {}", label, seq.reason);
        continue;
      }
      komo::BoundResult full =
          komo::solveFull(scene, cand.skeleton, start, options_.bound, rng, &seq);
      counts.full.add(full);
      if (full.feasible) {
        a.success = true;
        a.chosen = cand;
        a.result = std::move(full);
        a.bound_used = "full";
        return a;
      }
      spdlog::info("{}: P_full failed: {}", label, full.reason);
      if (options_.use_rrt) {
        motion::RrtOptions rrt_options = options_.rrt;
        if (cand.retried && options_.rrt_retry_iterations > rrt_options.max_iterations) {
          rrt_options.t_max *= static_cast<double>(options_.rrt_retry_iterations) /
                               static_cast<double>(rrt_options.max_iterations);
          rrt_options.max_iterations = options_.rrt_retry_iterations;
        }
        motion::RrtBoundResult rrt =
            motion::solveRrt(scene, cand.skeleton, start, options_.bound, rrt_options, rng, seq);
        counts.rrt.add(rrt.bound);
        if (rrt.bound.feasible) {
          a.success = true;
          a.chosen = cand;
          a.result = std::move(rrt.bound);
          a.bound_used = "rrt";
          return a;
        }
        spdlog::info("{}: P_RRT failed: {}", label, rrt.bound.reason);
        fail(cand, "P_full: " + full.reason + "; P_RRT: " + rrt.bound.reason);
        continue;
      }
      fail(cand, "P_full: " + full.reason);
    }
    return a;
  }

  void fail(const Candidate& cand, const std::string& reason) {
    // A single-part candidate's failure is that part's; a longer one's is only recorded for
    // parts with no reason yet (the horizon is shortened and they are tried alone). A failed
    // part goes after all others for a while (4 subgoals, doubling with every failure), then
    // ranks normally again: tried only at the very end, its neighbours would by then have closed
    // in on it, and many failures are a local minimum that a changed start avoids.
    for (const int p : cand.parts) {
      if (cand.parts.size() == 1) {
        failing_[p] = 1;
        tenure_[p] = tenure_[p] == 0 ? kFirstTenure : 2 * tenure_[p];
        if (retry_at_[p] != kNever) retry_at_[p] = subgoal_ + tenure_[p];
        last_failure_[p] = reason;
      } else if (!last_failure_.count(p)) {
        last_failure_[p] = reason;
      }
    }
  }

  void commit(PlanDocument& doc, const Attempt& a, int n_h, const std::vector<int>& failed_horizons,
              const SubgoalCounts& counts, double seconds) {
    const komo::Solution& sol = a.result.solution;
    const std::vector<std::vector<Eigen::VectorXd>> q = {sol.q[komo::kCrane], sol.q[komo::kMobile]};
    const std::vector<Eigen::VectorXd> v = {in_.crane->velocity_limit, in_.mobile->velocity_limit};
    const std::vector<double> times = retimeToVelocityLimits(sol.times, sol.slices_per_phase, q, v);
    const double t0 = doc.lastTime();
    auto at = [&](int slice) { return t0 + times[slice] - times[0]; };

    const int subgoal = doc.numSubgoals();
    SubgoalRecord r;
    for (int s = 1; s < sol.numSlices(); ++s) {
      r.t.push_back(at(s));
      r.q_crane.push_back(sol.q[komo::kCrane][s]);
      r.q_mobile.push_back(sol.q[komo::kMobile][s]);
    }
    for (const komo::Solution::Grasp& g : sol.grasps) {
      const Eigen::Quaterniond qr(g.X_HP.rotation());
      const Vec3 p = g.X_HP.translation();
      r.grasps.push_back({{"part", design_.parts[g.part].id},
                          {"robot", komo::robotName(g.robot)},
                          {"t_begin", at(g.begin)},
                          {"t_end", at(g.end)},
                          {"p_HP", {p.x(), p.y(), p.z()}},
                          {"q_HP", {qr.w(), qr.x(), qr.y(), qr.z()}},
                          {"subgoal", subgoal}});
    }
    for (std::size_t k = 0; k < sol.skeleton.size(); ++k) {
      if (sol.skeleton[k].kind != komo::ActionKind::kPlace) continue;
      const int p = sol.skeleton[k].part;
      r.placements.push_back(
          {{"part", design_.parts[p].id}, {"t", at(sol.action_slices[k])}, {"subgoal", subgoal}});
      placed_[p] = 1;
    }
    r.meta = {{"index", subgoal},
              {"n_h", n_h},
              {"parts", idsOf(a.chosen.parts)},
              {"skeleton", komo::formatSkeleton(sol.skeleton, design_)},
              {"t_begin", t0},
              {"t_end", at(sol.numSlices() - 1)},
              {"psi", a.chosen.psi},
              {"candidates",
               {{"skeletons", a.skeletons},
                {"expansions", a.expansions},
                {"evaluated", a.evaluated},
                {"exhausted", a.exhausted}}},
              {"bound_used", a.bound_used},
              {"attempts",
               {{"pose", counts.pose.json()},
                {"seq", counts.seq.json()},
                {"full", counts.full.json()},
                {"rrt", counts.rrt.json()}}},
              {"failed_horizons", failed_horizons},
              {"seconds",
               {{"logic_stab", counts.logic_stab},
                {"pose", counts.pose.seconds},
                {"seq", counts.seq.seconds},
                {"full", counts.full.seconds},
                {"rrt", counts.rrt.seconds},
                {"total", seconds}}}};
    doc.append(r);
    last_crane_ = doc.lastCrane();
    last_mobile_ = doc.lastMobile();
  }

 public:
  /// What --resume needs beyond the subgoals: the horizon state and the parts that failed
  /// (they are tried last), so a resumed run ranks exactly as the uninterrupted one.
  nlohmann::json plannerState(int n_h, int successes) const {
    nlohmann::json failing = nlohmann::json::array();
    for (const auto& [p, reason] : last_failure_)
      failing.push_back({{"part", design_.parts[p].id},
                         {"reason", reason},
                         {"failing", failing_[p] != 0},
                         {"retry_at", retry_at_[p] == kNever ? -1 : retry_at_[p]},
                         {"tenure", tenure_[p]}});
    return {{"n_h", n_h}, {"successes_in_row", successes}, {"failures", failing}};
  }

  void restoreState(const nlohmann::json& state) {
    for (const nlohmann::json& f : state.value("failures", nlohmann::json::array())) {
      const int p = design_.indexOf(f.value("part", ""));
      if (p < 0) continue;
      last_failure_[p] = f.value("reason", "");
      failing_[p] = f.value("failing", false) ? 1 : 0;
      const int retry_at = f.value("retry_at", -1);
      retry_at_[p] = retry_at < 0 ? kNever : retry_at;
      tenure_[p] = f.value("tenure", 0);
    }
  }

  void setStart(const Eigen::VectorXd& crane, const Eigen::VectorXd& mobile) {
    last_crane_ = crane;
    last_mobile_ = mobile;
  }

  nlohmann::json statistics(const PlanDocument& doc) const {
    int instances = 0, restarted = 0, motion = 0, rrt = 0;
    double logic = 0, pose = 0, seq = 0, full = 0, rrt_s = 0, total = 0;
    std::vector<int> horizons;
    for (const nlohmann::json& s : doc.subgoals()) {
      const nlohmann::json& at = s["attempts"];
      instances += at["pose"]["calls"].get<int>() + at["seq"]["calls"].get<int>();
      restarted += at["pose"]["restarted"].get<int>() + at["seq"]["restarted"].get<int>();
      motion += 1;
      rrt += s["bound_used"] == "rrt" ? 1 : 0;
      const nlohmann::json& sec = s["seconds"];
      logic += sec["logic_stab"].get<double>();
      pose += sec["pose"].get<double>();
      seq += sec["seq"].get<double>();
      full += sec["full"].get<double>();
      rrt_s += sec["rrt"].get<double>();
      total += sec["total"].get<double>();
      horizons.push_back(s["n_h"].get<int>());
    }
    auto percent = [](int a, int b) { return b > 0 ? 100.0 * a / b : 0.0; };
    return {{"parts_placed", doc.placedIds().size()},
            {"parts_total", design_.size()},
            {"subgoals", doc.numSubgoals()},
            {"nlp_instances", instances},
            {"nlp_restarted_percent", percent(restarted, instances)},
            {"motion_problems", motion},
            {"rrt_percent", percent(rrt, motion)},
            {"n_h", horizons},
            {"seconds",
             {{"logic_stab", logic},
              {"pose", pose},
              {"seq", seq},
              {"rrt_full", full + rrt_s},
              {"total", total}}}};
  }

 private:
  const PlanInput& in_;
  const Design& design_;
  PlannerOptions options_;
  std::uint64_t seed_;
  SiteLayout layout_;
  komo::SceneOptions scene_options_;
  logic::ConstructionSpec spec_;
  logic::GroundTask task_;
  logic::ConstructionIndex index_;
  logic::SkeletonSearchWorkspace search_ws_;
  std::vector<komo::Action> action_of_;
  StabilityModel stability_model_;
  std::unique_ptr<StabilityBound> stability_;
  std::vector<char> placed_;
  static constexpr int kNever = std::numeric_limits<int>::max();
  static constexpr int kFirstTenure = 4;
  std::vector<char> failing_;
  std::vector<int> retry_at_;  ///< subgoal from which a failed part ranks normally again
  std::vector<int> tenure_;    ///< subgoals it waited after its last failure
  int subgoal_ = 0;            ///< the subgoal being attempted
  std::map<int, std::string> last_failure_;
  Eigen::VectorXd last_crane_, last_mobile_;
};

void requireSame(const nlohmann::json& a, const nlohmann::json& b, const std::string& file,
                 const std::string& where, const char* what) {
  if (a != b) throw InputError(file, where, fmt::format("the plan was made for another {}", what));
}

}  // namespace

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

PlanResult runPlanner(const PlanInput& input, const PlannerOptions& options_in,
                      std::uint64_t seed_in, const std::string& out_path,
                      const nlohmann::json* resume, const std::string& resume_file,
                      const ProgressCallback& progress) {
  PlannerOptions options = options_in;
  std::uint64_t seed = seed_in;
  std::unique_ptr<PlanDocument> resumed;
  if (resume) {
    resumed = std::make_unique<PlanDocument>(PlanDocument::fromJson(*resume, resume_file));
    options = optionsFromJson(resumed->header().options, resume_file);
    seed = resumed->header().seed;
  }
  validate(options);
  Planner planner(input, options, seed);
  const PlanHeader header = planner.header();
  if (!resume) {
    PlanDocument doc(header);
    planner.setStart(header.q_crane_start, header.q_mobile_start);
    return planner.run(doc, out_path, options.n_max, 0, progress);
  }
  PlanDocument& doc = *resumed;
  requireSame(doc.header().design.at("hash"), header.design.at("hash"), resume_file, "design.hash",
              "design");
  requireSame(doc.header().robots, header.robots, resume_file, "robots", "robot team or site");
  requireSame(doc.header().site, header.site, resume_file, "site", "site layout");
  for (const std::string& id : doc.placedIds())
    if (input.design->indexOf(id) < 0)
      throw InputError(resume_file, "placements", fmt::format("unknown part '{}'", id));
  planner.setStart(doc.lastCrane(), doc.lastMobile());
  planner.restoreState(resume->value("planner_state", nlohmann::json::object()));
  const nlohmann::json state = resume->value("planner_state", nlohmann::json::object());
  const int n_h = std::clamp(state.value("n_h", options.n_max), 1, options.n_max);
  const int successes = state.value("successes_in_row", 0);
  return planner.run(doc, out_path, n_h, successes, progress);
}

std::string formatStatistics(const nlohmann::json& s) {
  const nlohmann::json& sec = s.at("seconds");
  std::string out;
  out += fmt::format("parts placed {}/{} in {} subgoals\n", s.at("parts_placed").get<int>(),
                     s.at("parts_total").get<int>(), s.at("subgoals").get<int>());
  out += fmt::format("{:>10} {:>8} {:>13} {:>9} {:>9} {:>14} {:>9}\n", "% restarts", "% RRT",
                     "Logic&P_stab", "P_pose", "P_seq", "P_RRT&P_full", "total");
  out += fmt::format("{:>10.1f} {:>8.1f} {:>12.2f}s {:>8.2f}s {:>8.2f}s {:>13.2f}s {:>8.2f}s\n",
                     s.at("nlp_restarted_percent").get<double>(), s.at("rrt_percent").get<double>(),
                     sec.at("logic_stab").get<double>(), sec.at("pose").get<double>(),
                     sec.at("seq").get<double>(), sec.at("rrt_full").get<double>(),
                     sec.at("total").get<double>());
  return out;
}

}  // namespace baustelle::planner
