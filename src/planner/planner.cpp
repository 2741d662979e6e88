#include "planner/planner.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <thread>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "assembly/insertion.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/stop_flag.hpp"
#include "core/stopwatch.hpp"
#include "geometry/distance.hpp"
#include "komo/scene.hpp"
#include "plan/prop_body.hpp"
#include "planner/candidates.hpp"
#include "planner/failure_memory.hpp"
#include "planner/hierarchy.hpp"
#include "planner/horizon.hpp"
#include "planner/insertion_order.hpp"
#include "planner/plan_records.hpp"
#include "planner/statistics.hpp"
#include "site/layout.hpp"
#include "stability/model.hpp"
#include "stability/props.hpp"

namespace baustelle::planner {

namespace {

/// The direction the gripper backs out along after the plan's last placement: that part's
/// insertion line, zero when it approached freely (or nothing was placed).
Vec3 releaseDirection(const plan::Plan& plan) {
  if (plan.placements.empty() || !plan.placements.back().insertion) return Vec3::Zero();
  const std::array<double, 3>& d = plan.placements.back().insertion->direction;
  return Vec3(d[0], d[1], d[2]);
}

/// Candidates evaluated speculatively beside the first: with 2 threads the second goes to the
/// first candidate's P_RRT (beside its P_full), each further one to a candidate ahead. One
/// candidate in almost every subgoal of the pavilion is accepted, while P_full fails in one in
/// six (issue 16), so a second thread does more for P_RRT than for the next candidate.
int candidatesAhead(const PlannerOptions& options) { return std::max(0, options.threads - 2); }

/// The prop sites whose solid (plan/prop_body.hpp) stays clear of every part at its target,
/// at the plan's part scale: a shore next to a neighbour's edge would stand through it. Their
/// order is propSites', so a resumed run finds the same list.
std::vector<PropSite> sitesClearOfParts(const Design& design, std::vector<PropSite> sites,
                                        double radius, double part_scale) {
  std::vector<Shape> shapes;
  std::vector<Aabb> boxes;
  for (const Part& part : design.parts) {
    shapes.push_back(scaledPartShape(part, part_scale));
    boxes.push_back(boundingBox(shapes.back(), part.X_WP));
  }
  std::erase_if(sites, [&](const PropSite& site) {
    const std::optional<plan::PropBody> body =
        plan::propBody(site.top_W, radius, &design.parts[site.part]);
    if (!body) return false;  // nothing of it above the ground
    const Aabb box = boundingBox(Shape(body->shape), body->X_WS);
    for (int p = 0; p < design.size(); ++p)
      if (box.overlaps(boxes[p]) &&
          signedDistance(Shape(body->shape), body->X_WS, shapes[p], design.parts[p].X_WP).distance <
              0)
        return true;
    return false;
  });
  return sites;
}

/// The outcome of one subgoal attempt at one horizon.
struct Attempt {
  bool success = false;
  bool cancelled = false;
  Candidate chosen;
  komo::BoundVerdict verdict;
  plan::CandidateCounts candidates;
};

class Planner {
 public:
  Planner(const PlanInput& in, const PlannerOptions& options, std::uint64_t seed)
      : in_(in),
        design_(*in.design),
        options_(options),
        seed_(seed),
        source_(design_, *in.domain),
        stability_model_(makeStabilityModel(design_)),
        failures_(design_.size()) {
    // One hierarchy per candidate evaluated at once (its bounds may keep workspaces).
    for (int k = 0; k < 1 + candidatesAhead(options); ++k)
      hierarchies_.push_back(defaultHierarchy(options, stability_model_));
    SiteOptions site;
    site.part_scale = options.part_scale;
    layout_ = computeSiteLayout(design_, *in.crane, *in.mobile, site);
    scene_options_.part_scale = options.part_scale;
    scene_options_.crane_tool = site.crane_tool;
    scene_options_.mobile_tool = site.mobile_tool;
    scene_options_.prop_radius = options.props.radius;
    team_ = {in.crane,           in.mobile,           in.crane_urdf,   in.mobile_urdf,
             in.crane_urdf_text, in.mobile_urdf_text, site.crane_tool, site.mobile_tool};
    for (const auto* list : {&layout_.reach.stock_unreachable, &layout_.reach.handover_unreachable,
                             &layout_.reach.target_unreachable})
      for (const std::string& id : *list)
        if (const int p = design_.indexOf(id); p >= 0)
          failures_.markUnreachable(p, "outside the robots' reach (site reach check)");
    if (!layout_.reach.ok()) spdlog::warn("site: {}", layout_.reach.summary());
    // The plan records the connections it assumes, the design's defaults resolved.
    const EquilibriumOptions eq = connectionOptions(options_, design_);
    options_.mu = eq.mu;
    options_.bolt_tension = eq.bolt_tension;
    options_.ground_bolt_tension = eq.ground_bolt_tension;
    if (options_.stability == StabilityMode::kCertify) {
      shoring_.emplace(stability_model_,
                       sitesClearOfParts(design_, propSites(design_, options_.props),
                                         options_.props.radius, options_.part_scale),
                       eq, options_.props);
      std::vector<int> all(design_.size());
      for (int p = 0; p < design_.size(); ++p) all[p] = p;
      if (!shoring_->check(all, {}).stands)
        spdlog::warn(
            "stability: the finished design does not stand on its own supports (mu {:g}, bolts "
            "{:g} N, ground anchors {:g} N): the props it needs at the end stay in the plan",
            eq.mu, eq.bolt_tension, eq.ground_bolt_tension);
    }
  }

  plan::Header header() const {
    plan::Header h = planHeader(design_, in_.design_file, team_, layout_, options_, seed_);
    if (!in_.domain_text.empty())
      h.domain = plan::DomainRecord{in_.domain_file, fnv1a64(in_.domain_text), in_.domain_text};
    return h;
  }
  const SiteLayout& layout() const { return layout_; }

  /// Continue after the plan so far: its failure memory and where it left the robots.
  void restore(const plan::Plan& plan) {
    failures_.restore(plan.status.planner_state.failures, design_);
    last_crane_ = plan.trajectory.q[kCrane].back();
    last_mobile_ = plan.trajectory.q[kMobile].back();
    last_release_ = releaseDirection(plan);
    props_.clear();
    for (const plan::PropRecord& r : plan.props)
      if (r.removed_after < 0) props_.push_back(r.site);
  }

  /// The receding horizon (planner.hpp): subgoals until every part is placed or none can be.
  PlanResult run(plan::PlanWriter& writer, const std::string& out_path, Horizon horizon,
                 const ProgressCallback& progress, const CancelCallback& cancelled) {
    const Stopwatch clock;
    placed_.assign(design_.size(), 0);
    for (const plan::Placement& p : writer.plan().placements) placed_[design_.indexOf(p.part)] = 1;
    const int placed_at_start = placedCount();
    auto report = [&](const std::string& message) {
      if (!progress) return;
      Progress p;
      p.total = design_.size();
      p.placed = placedCount();
      p.subgoal = static_cast<int>(writer.plan().subgoals.size());
      p.n_h = horizon.n_h();
      p.elapsed = clock.seconds();
      const int done = p.placed - placed_at_start;
      p.eta = done > 0 ? p.elapsed / done * (p.total - p.placed) : 0;
      p.message = message;
      progress(p);
    };

    PlanResult result;
    cancelled_ = &cancelled;
    SubgoalSearch search;
    SubgoalCounts counts;
    Stopwatch subgoal_clock;
    while (placedCount() < design_.size()) {
      if (isCancelled()) {
        result.cancelled = true;
        break;
      }
      const int h = horizon.next(design_.size() - placedCount());
      const int index = static_cast<int>(writer.plan().subgoals.size());
      Attempt a = attempt(index, h, counts, writer.props());
      if (a.cancelled) {
        result.cancelled = true;
        break;
      }
      if (a.success) {
        search.candidates = a.candidates;
        search.n_h = h;
        commit(writer, a, search, counts, subgoal_clock.seconds());
        horizon.succeeded();
        writeStatus(writer, horizon);
        writer.checkpoint(out_path);
        report(fmt::format("placed {} ({})", fmt::join(idsOf(a.chosen.parts), " "),
                           boundName(a.verdict.kind)));
        search = {};
        counts = {};
        subgoal_clock.restart();
        continue;
      }
      search.failed_horizons.push_back(h);
      if (horizon.failed(h)) {
        report(fmt::format("nothing found at n_h = {}; trying n_h = {}", h, horizon.n_h()));
        continue;
      }
      // Stuck at n_h = 1: no supported part can be placed.
      for (int p = 0; p < design_.size(); ++p)
        if (!placed_[p]) writer.status().unplaced.push_back({design_.parts[p].id, whyNot(p)});
      report(fmt::format("stuck: {} parts cannot be placed", writer.status().unplaced.size()));
      break;
    }
    if (shoring_) {
      const ShoringCounts& k = shoring_->counts();
      spdlog::info(
          "stability: {} equilibrium LPs ({:.1f} s), {} integer programs ({:.1f} s), {} props "
          "({} removal tries without an LP: the prop carried nothing)",
          k.checks, k.check_seconds, k.programs, k.program_seconds, writer.props().size(),
          k.skipped);
    }
    // Cancelled: the file keeps the last committed subgoal (the state a kill leaves).
    if (!result.cancelled) {
      writer.status().complete = placedCount() == design_.size();
      if (writer.status().complete && !props_.empty())
        spdlog::warn("stability: {} prop(s) cannot come out: the finished structure needs them",
                     props_.size());
      writeStatus(writer, horizon);
      writer.write(out_path);
    }

    result.complete = writer.status().complete;
    result.placed = placedCount();
    result.total = design_.size();
    result.subgoals = static_cast<int>(writer.plan().subgoals.size());
    result.unplaced = writer.status().unplaced;
    result.statistics = writer.status().statistics;
    result.seconds = clock.seconds();
    return result;
  }

 private:
  bool isCancelled() const { return cancelled_ != nullptr && *cancelled_ && (*cancelled_)(); }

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
    if (const auto it = blocked_by_.find(p); it != blocked_by_.end()) return it->second;
    if (const auto it = unstable_.find(p); it != unstable_.end()) return it->second;
    if (const std::string* reason = failures_.reason(p)) return *reason;
    if (const auto it = deferred_by_.find(p); it != deferred_by_.end()) return it->second;
    bool supported = design_.parts[p].ground;
    for (const int n : design_.neighbours[p]) supported = supported || placed_[n];
    if (!supported) return "not supported: no placed neighbour and not a ground part";
    return "not tried";
  }

  /// Steps 1-2 of planner.hpp: the candidates of n_h new parts, psi-ranked by P_stab.
  std::vector<Candidate> rankedCandidates(int subgoal, int n_h, plan::CandidateCounts& counts) {
    const std::vector<int> placed = placedList();
    Enumeration found = source_.enumerate(placed, n_h, options_.max_expansions);
    counts.skeletons = found.skeletons;
    counts.expansions = found.expansions;
    counts.exhausted = found.exhausted;
    // A candidate that places a part after neighbours that close its insertion cone cannot be
    // built as rigid motions: dropped before any bound runs (assembly/insertion.hpp).
    std::erase_if(found.candidates, [&](const Candidate& c) { return blocked(c); });
    // One that would leave a neighbour to be slid in sideways under it goes after the others:
    // the neighbour first, when it can be built.
    for (Candidate& c : found.candidates) c.deferred = closesNeighbour(c);
    // Certified: attempt() takes only candidates whose every state stands with props, the
    // fewest new ones first (CertifiedOrder), from this base.
    if (shoring_) shoring_->setBase(placed, props_);
    komo::Bound* stab = rankBound(hierarchies_[0]);
    for (Candidate& c : found.candidates) {
      if (stab != nullptr) {
        komo::BoundQuery q;
        q.placed = placed;
        q.new_parts = c.parts;
        c.psi = stab->solve(q, stab->defaultBudget(), unused_rng_).cost;
      }
      for (const int p : c.parts) {
        c.known_failing = c.known_failing || failures_.waiting(p, subgoal);
        c.retried = c.retried || failures_.failedBefore(p);
      }
    }
    rankCandidates(found.candidates, n_h, options_.min_candidates, options_.epsilon,
                   options_.max_candidates);
    return std::move(found.candidates);
  }

  /// Whether a part of c cannot be inserted after the placed parts and c's parts before it; the
  /// blockers are remembered for the report of unplaced parts.
  bool blocked(const Candidate& c) {
    std::vector<char> built = placed_;
    for (const int p : c.parts) {
      const Insertion ins = insertionOf(design_, p, built);
      if (ins.cone.blocked) {
        if (c.parts.size() == 1)
          blocked_by_[p] = fmt::format(
              "cannot be inserted: blocked by {} (no direction leaves its target without "
              "penetrating them)",
              namesOf(design_, ins.blockers));
        return true;
      }
      built[p] = 1;
    }
    return false;
  }

  /// Whether every state c leaves stands with the props standing plus the fewest new ones
  /// (c.new_props); a part that cannot is remembered for the report.
  bool certify(Candidate& c, const std::vector<int>& placed) {
    std::vector<int> state = placed, props = props_;
    for (const int p : c.parts) {
      state.push_back(p);
      const std::optional<NewProps> add = shoring_->fewestNew(state, props);
      if (!add) {
        if (c.parts.size() == 1)
          unstable_[p] = fmt::format(
              "does not stand: no temporary props under the parts then present make the state "
              "after it stand (mu {:g}, bolts {:g} N, prop capacity {:g} N)",
              options_.mu, options_.bolt_tension, options_.props.capacity);
        return false;
      }
      props.insert(props.end(), add->sites.begin(), add->sites.end());
      c.new_props.insert(c.new_props.end(), add->sites.begin(), add->sites.end());
    }
    if (c.parts.size() == 1) unstable_.erase(c.parts[0]);
    return true;
  }

  /// Whether c waits for an unplaced neighbour (planner/insertion_order.hpp); the neighbour is
  /// remembered for the report.
  bool closesNeighbour(const Candidate& c) {
    const OpenInsertion rule{options_.min_insertion_up,
                             std::sin(options_.min_insertion_angle * std::numbers::pi / 180)};
    const std::optional<int> q = closedNeighbour(design_, placed_, c.parts, rule);
    if (c.parts.size() == 1) {
      // Only the latest verdict explains the part: a deferral it has outgrown is forgotten.
      if (q) {
        std::vector<char> built = placed_;
        built[c.parts[0]] = 1;
        const ConeDirection after = insertionOf(design_, *q, built).cone;
        const std::string how = after.blocked ? std::string("not at all")
                                : !comesFromAbove(after, rule)
                                    ? std::string("sideways under it")
                                    : fmt::format(
                                          "boxed in, within {:g} degrees of a "
                                          "neighbour's face",
                                          options_.min_insertion_angle);
        deferred_by_[c.parts[0]] = fmt::format(
            "deferred: placing it would leave {} to be inserted {}", design_.parts[*q].id, how);
      } else {
        deferred_by_.erase(c.parts[0]);
      }
    }
    return q.has_value();
  }

  /// The props that stand through the subgoal if candidate c is chosen: those standing now (the
  /// plan's records not yet removed) and c's new ones, named as updateProps will name them.
  std::vector<komo::SceneProp> sceneProps(const Candidate& c,
                                          const std::vector<plan::PropRecord>& records) const {
    std::vector<komo::SceneProp> out;
    for (const plan::PropRecord& r : records)
      if (r.removed_after < 0)
        out.push_back({r.id, design_.indexOf(r.part), Vec3(r.top[0], r.top[1], r.top[2])});
    for (std::size_t k = 0; k < c.new_props.size(); ++k) {
      const PropSite& site = shoring_->sites()[c.new_props[k]];
      out.push_back({fmt::format("S{}", records.size() + k + 1), site.part, site.top_W});
    }
    return out;
  }

  /// Steps 1-3 of planner.hpp for one subgoal at horizon n_h (props: the plan's so far).
  Attempt attempt(int subgoal, int n_h, SubgoalCounts& counts,
                  const std::vector<plan::PropRecord>& props) {
    Attempt a;
    const Stopwatch logic;
    std::vector<Candidate> all = rankedCandidates(subgoal, n_h, a.candidates);
    counts.seconds[static_cast<int>(BoundKind::kStab)] += logic.seconds();

    const std::vector<int> placed = placedList();
    // Uncertified (--stability rank) every candidate is admitted without props: the rank order.
    CertifiedOrder order(all, [&](Candidate& c) {
      if (!shoring_) return true;
      const Stopwatch clock;
      const bool ok = certify(c, placed);
      counts.seconds[static_cast<int>(BoundKind::kStab)] += clock.seconds();
      return ok;
    });
    komo::StartState start{last_crane_, last_mobile_};
    start.mobile_released = !placed.empty();
    start.release_direction = last_release_;
    const std::size_t width = 1 + static_cast<std::size_t>(candidatesAhead(options_));
    for (std::size_t c = 0;;) {
      if (isCancelled()) {
        a.cancelled = true;
        return a;
      }
      // The next candidates, handed out as a run in order hands them out; under certify only
      // those that need no certification of their own after the first (CertifiedOrder::ready).
      std::vector<const Candidate*> batch;
      while (batch.size() < width && (batch.empty() || !shoring_ || order.ready())) {
        const Candidate* next = order.next();
        if (next == nullptr) break;
        batch.push_back(next);
      }
      if (batch.empty()) break;
      std::vector<Trial> trials = evaluateInOrder(batch, subgoal, n_h, c, placed, start, props);
      // What a run in order records: the trials up to the first accepted one, in order.
      for (std::size_t k = 0; k < trials.size(); ++k) {
        const Candidate& cand = *batch[k];
        ++a.candidates.evaluated;
        counts.add(trials[k].counts);
        if (trials[k].evaluation.accepted) {
          a.success = true;
          a.chosen = cand;
          a.verdict = std::move(trials[k].evaluation.verdict);
          return a;
        }
        failures_.recordFailure(cand.parts, trials[k].evaluation.reason, subgoal);
      }
      c += batch.size();
    }
    return a;
  }

  /// A candidate's evaluation and its bounds' work, not yet recorded.
  struct Trial {
    Evaluation evaluation;
    SubgoalCounts counts;
    std::exception_ptr error;
  };

  /// Candidate cand, the c-th of the attempt (its random numbers: seed, subgoal, n_h, c), through
  /// hierarchy h, clear of the props standing then (props: the plan's so far). Reads only what
  /// no thread changes during an attempt.
  Trial trial(const Hierarchy& h, const Candidate& cand, int subgoal, int n_h, std::size_t c,
              const std::vector<int>& placed, const komo::StartState& start,
              const std::vector<plan::PropRecord>& props, const EvaluationOptions& how) const {
    Trial t;
    try {
      std::seed_seq seq_seed{static_cast<std::uint32_t>(seed_),
                             static_cast<std::uint32_t>(seed_ >> 32),
                             static_cast<std::uint32_t>(subgoal), static_cast<std::uint32_t>(n_h),
                             static_cast<std::uint32_t>(c)};
      std::mt19937_64 rng(seq_seed);
      // Both robots and the parts they carry keep clear of the props standing through it.
      const komo::Scene scene =
          komo::makeScene(design_, *in_.crane, *in_.mobile, layout_, placed, cand.parts,
                          scene_options_, sceneProps(cand, props));
      komo::BoundQuery query;
      query.scene = &scene;
      query.skeleton = &cand.skeleton;
      query.start = &start;
      query.placed = placed;
      query.new_parts = cand.parts;
      t.evaluation = evaluateCandidate(
          h, query, [&](const komo::Bound& b) { return retryBudget(b, cand.retried, options_); },
          rng, [&](const komo::BoundVerdict& v) { t.counts.add(v); },
          fmt::format("{}", fmt::join(idsOf(cand.parts), ",")), how);
    } catch (...) {
      t.error = std::current_exception();
    }
    return t;
  }

  /// The trials of batch (the c-th candidate of the attempt and those after it), the first on
  /// this thread and the others speculatively beside it, up to the first accepted one: the
  /// later ones are stopped and dropped, so the result is that of evaluating them one by one.
  std::vector<Trial> evaluateInOrder(const std::vector<const Candidate*>& batch, int subgoal,
                                     int n_h, std::size_t c, const std::vector<int>& placed,
                                     const komo::StartState& start,
                                     const std::vector<plan::PropRecord>& props) const {
    std::vector<Trial> trials(batch.size());
    std::size_t used = batch.size();
    {
      StopFlag ahead;
      std::vector<std::jthread> workers;
      for (std::size_t k = 1; k < batch.size(); ++k)
        workers.emplace_back([&, k] {
          trials[k] = trial(hierarchies_[k], *batch[k], subgoal, n_h, c + k, placed, start, props,
                            {.threads = 1, .stop = &ahead});
        });
      trials[0] = trial(hierarchies_[0], *batch[0], subgoal, n_h, c, placed, start, props,
                        {.threads = options_.threads});
      for (std::size_t k = 0; k < batch.size(); ++k) {
        if (k > 0) workers[k - 1].join();
        if (trials[k].error || trials[k].evaluation.accepted) {
          used = k + 1;
          break;
        }
      }
      ahead.request();
    }  // the workers after the first accepted one are joined here
    trials.resize(used);
    if (trials.back().error) std::rethrow_exception(trials.back().error);
    return trials;
  }

  /// Step 4 of planner.hpp.
  void commit(plan::PlanWriter& writer, const Attempt& a, const SubgoalSearch& search,
              const SubgoalCounts& counts, double seconds) {
    const int index = static_cast<int>(writer.plan().subgoals.size());
    const int removals = shoring_ ? removalsAfter(writer, index - 1) : 0;
    const int crew_events = shoring_ ? removals + static_cast<int>(a.chosen.new_props.size()) : 0;
    writer.append(subgoalBlock(design_, team_, index, writer.plan().trajectory.t.back(),
                               crew_events * options_.props.event_seconds, a.chosen, a.verdict,
                               search, counts, seconds));
    for (const int p : a.chosen.parts) placed_[p] = 1;
    if (shoring_) updateProps(writer, a.chosen, index, removals);
    last_crane_ = writer.plan().trajectory.q[kCrane].back();
    last_mobile_ = writer.plan().trajectory.q[kMobile].back();
    last_release_ = releaseDirection(writer.plan());
  }

  /// The props the crew takes out after subgoal `index`.
  static int removalsAfter(plan::PlanWriter& writer, int index) {
    return static_cast<int>(std::ranges::count_if(
        writer.props(), [&](const plan::PropRecord& r) { return r.removed_after == index; }));
  }

  /// The crew installs the chosen candidate's new props before subgoal `index` and, after it,
  /// removes every prop the structure now stands without (oldest first). Each event takes
  /// options.prop_event_seconds, one after another while the robots rest: at the start of the
  /// subgoal the `removals` after the previous one, then the installations; a prop stands from
  /// its installation's start to its removal's end.
  void updateProps(plan::PlanWriter& writer, const Candidate& chosen, int index, int removals) {
    const plan::Subgoal& s = writer.plan().subgoals.back();
    std::vector<plan::PropRecord>& records = writer.props();
    const double event = options_.props.event_seconds;
    double t_event = s.t_begin + removals * event;
    for (const int j : chosen.new_props) {
      const PropSite& site = shoring_->sites()[j];
      plan::PropRecord r;
      r.id = fmt::format("S{}", records.size() + 1);
      r.part = design_.parts[site.part].id;
      r.site = j;
      r.top = {site.top_W.x(), site.top_W.y(), site.top_W.z()};
      r.installed_before = index;
      r.t_installed = t_event;
      t_event += event;
      records.push_back(std::move(r));
      props_.push_back(j);
    }
    for (const int j : shoring_->removable(placedList(), props_)) {
      std::erase(props_, j);
      for (plan::PropRecord& r : records)
        if (r.site == j && r.removed_after < 0) r.removed_after = index;
    }
    t_event = s.t_end;  // in the order of installation, as the verifier expects
    for (plan::PropRecord& r : records)
      if (r.removed_after == index) r.t_removed = t_event += event;
  }

  /// The horizon state, the failure memory and the statistics, for the next write.
  void writeStatus(plan::PlanWriter& writer, const Horizon& horizon) const {
    plan::PlannerState& s = writer.status().planner_state;
    s.n_h = horizon.n_h();
    s.successes_in_row = horizon.successesInRow();
    s.failures = failures_.records(design_);
    writer.status().statistics = statisticsOf(writer.plan());
  }

  const PlanInput& in_;
  const Design& design_;
  PlannerOptions options_;
  std::uint64_t seed_;
  SiteLayout layout_;
  komo::SceneOptions scene_options_;
  TeamRecord team_;
  SkeletonSource source_;
  StabilityModel stability_model_;
  std::vector<Hierarchy> hierarchies_;  ///< [0]: the main thread's; one per candidate ahead
  FailureMemory failures_;
  std::vector<char> placed_;
  std::map<int, std::string> blocked_by_;   ///< parts whose insertion is blocked, and by which
  std::map<int, std::string> deferred_by_;  ///< parts last deferred for a neighbour, and which
  std::map<int, std::string> unstable_;     ///< parts that cannot stand even with props, why
  std::optional<Shoring> shoring_;          ///< --stability certify
  std::vector<int> props_;                  ///< prop sites standing, in order of installation
  Eigen::VectorXd last_crane_, last_mobile_;
  Vec3 last_release_ = Vec3::Zero();  ///< StartState::release_direction of the next subgoal
  std::mt19937_64 unused_rng_;        ///< P_stab draws nothing
  const CancelCallback* cancelled_ = nullptr;  ///< of the current run
};

void requireSame(bool same, const std::string& file, const std::string& where, const char* what) {
  if (!same) throw InputError(file, where, fmt::format("the plan was made for another {}", what));
}

}  // namespace

PlanResult runPlanner(const PlanInput& input, const PlannerOptions& options_in,
                      std::uint64_t seed_in, const std::string& out_path, const plan::Plan* resume,
                      const std::string& resume_file, const ProgressCallback& progress,
                      const CancelCallback& cancelled) {
  PlannerOptions options =
      resume ? optionsFromJson(resume->header.options, resume_file) : options_in;
  options.threads = options_in.threads;  // not recorded: the plan is the same for any number
  const std::uint64_t seed = resume ? resume->header.seed : seed_in;
  validate(options);
  Planner planner(input, options, seed);
  plan::Header header = planner.header();
  if (!resume) {
    const SiteLayout& l = planner.layout();
    plan::PlanWriter writer(plan::startPlan(std::move(header), l.crane_q_start, l.mobile_q_start));
    planner.restore(writer.plan());
    return planner.run(writer, out_path, Horizon(options.n_max), progress, cancelled);
  }
  const plan::Header& h = resume->header;
  requireSame(h.design.hash == header.design.hash, resume_file, "design.hash", "design");
  requireSame(h.robots == header.robots, resume_file, "robots", "robot team or site");
  requireSame(h.site == header.site, resume_file, "site", "site layout");
  if (h.domain && header.domain)
    requireSame(h.domain->hash == header.domain->hash, resume_file, "/domain/hash", "domain");
  for (const plan::Placement& p : resume->placements)
    if (input.design->indexOf(p.part) < 0)
      throw InputError(resume_file, "placements", fmt::format("unknown part '{}'", p.part));
  planner.restore(*resume);
  plan::Plan continued = *resume;
  // A plan written before domains were recorded records the one it is continued with.
  if (!continued.header.domain) continued.header.domain = header.domain;
  plan::PlanWriter writer(std::move(continued));
  writer.status() = {};
  const plan::PlannerState& state = resume->status.planner_state;
  return planner.run(writer, out_path, Horizon(options.n_max, state.n_h, state.successes_in_row),
                     progress, cancelled);
}

}  // namespace baustelle::planner
