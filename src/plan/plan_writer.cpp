// The writing half of plan_io.hpp: each record as JSON, the file's text, PlanWriter.
#include <algorithm>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "core/file.hpp"
#include "core/hash.hpp"
#include "plan/plan_io.hpp"
#include "plan/plan_journal.hpp"

namespace baustelle::plan {

namespace {

using nlohmann::json;

json poseJson(const PoseRecord& r) { return json(std::vector<double>(r.begin(), r.end())); }

json designJson(const DesignRef& d) {
  json j = {{"name", d.name},
            {"parts", d.parts},
            {"hash", d.hash},
            {"file", d.file ? json(*d.file) : json(nullptr)}};
  if (d.origin)
    j["origin"] = {
        {"generator", d.origin->generator}, {"seed", d.origin->seed}, {"params", d.origin->params}};
  else
    j["origin"] = nullptr;
  return j;
}

json robotJson(const RobotRecord& r) {
  return {{"urdf", r.urdf},  {"urdf_hash", r.urdf_hash}, {"X_WB", poseJson(r.X_WB)},
          {"tool", r.tool},  {"joints", r.joints},       {"lower", r.lower},
          {"upper", r.upper}};
}

json siteJson(const SiteRecord& s) {
  json stock = json::array();
  for (const StockRecord& r : s.stock)
    stock.push_back({{"part", r.part}, {"X_WP", poseJson(r.X_WP)}});
  return {{"part_scale", s.part_scale}, {"stock", stock}};
}

json attemptsJson(const BoundAttempts& a) {
  return {{"calls", a.calls},
          {"solves", a.solves},
          {"restarts", a.restarts},
          {"restarted", a.restarted},
          {"feasible", a.feasible}};
}

/// The key of a bound in a subgoal's "seconds" (P_stab's time includes the logic's).
const char* secondsKey(BoundKind k) { return k == BoundKind::kStab ? "logic_stab" : boundName(k); }

json subgoalJson(const Subgoal& s) {
  json attempts = json::object(), seconds = json::object();
  for (const BoundKind k : kGeometricBounds) attempts[boundName(k)] = attemptsJson(s.attemptsOf(k));
  for (const BoundKind k : kAllBoundKinds) seconds[secondsKey(k)] = s.secondsOf(k);
  seconds["total"] = s.total_seconds;
  return {{"index", s.index},
          {"n_h", s.n_h},
          {"parts", s.parts},
          {"skeleton", s.skeleton},
          {"t_begin", s.t_begin},
          {"t_end", s.t_end},
          {"psi", s.psi},
          {"candidates",
           {{"skeletons", s.candidates.skeletons},
            {"expansions", s.candidates.expansions},
            {"evaluated", s.candidates.evaluated},
            {"exhausted", s.candidates.exhausted}}},
          {"bound_used", boundName(s.bound_used)},
          {"attempts", attempts},
          {"failed_horizons", s.failed_horizons},
          {"seconds", seconds}};
}

json graspJson(const Grasp& g) {
  return {{"part", g.part},       {"robot", robotName(g.robot)},
          {"t_begin", g.t_begin}, {"t_end", g.t_end},
          {"p_HP", g.p_HP},       {"q_HP", g.q_HP},
          {"subgoal", g.subgoal}};
}

json placementJson(const Placement& p) {
  json j = {{"part", p.part}, {"t", p.t}, {"subgoal", p.subgoal}};
  if (p.insertion)
    j["insertion"] = {{"direction", p.insertion->direction},
                      {"distance", p.insertion->distance},
                      {"t_begin", p.insertion->t_begin}};
  return j;
}

json unplacedJson(const std::vector<Unplaced>& list) {
  json out = json::array();
  for (const Unplaced& u : list) out.push_back({{"part", u.part}, {"reason", u.reason}});
  return out;
}

json stateJson(const PlannerState& s) {
  json failures = json::array();
  for (const FailureRecord& f : s.failures)
    failures.push_back({{"part", f.part},
                        {"reason", f.reason},
                        {"failing", f.failing},
                        {"retry_at", f.retry_at},
                        {"tenure", f.tenure}});
  return {{"n_h", s.n_h}, {"successes_in_row", s.successes_in_row}, {"failures", failures}};
}

json statisticsJson(const Statistics& s) {
  return {{"parts_placed", s.parts_placed},
          {"parts_total", s.parts_total},
          {"subgoals", s.subgoals},
          {"nlp_instances", s.nlp_instances},
          {"nlp_restarted_percent", s.nlp_restarted_percent},
          {"motion_problems", s.motion_problems},
          {"rrt_percent", s.rrt_percent},
          {"n_h", s.n_h},
          {"seconds",
           {{"logic_stab", s.logic_stab_seconds},
            {"pose", s.pose_seconds},
            {"seq", s.seq_seconds},
            {"rrt_full", s.rrt_full_seconds},
            {"total", s.total_seconds}}}};
}

json propsJson(const std::vector<PropRecord>& props) {
  json out = json::array();
  for (const PropRecord& p : props) out.push_back(toJson(p));
  return out;
}

std::string vectorText(const Eigen::VectorXd& q) {
  return json(std::vector<double>(q.data(), q.data() + q.size())).dump();
}

void appendElement(std::string& chunk, const std::string& element) {
  if (!chunk.empty()) chunk += ',';
  chunk += element;
}

}  // namespace

Plan startPlan(Header header, const Eigen::VectorXd& q_crane, const Eigen::VectorXd& q_mobile) {
  Plan p;
  p.header = std::move(header);
  p.trajectory.t = {0.0};
  p.trajectory.q[kCrane] = {q_crane};
  p.trajectory.q[kMobile] = {q_mobile};
  return p;
}

PlanWriter::PlanWriter(Plan plan) : plan_(std::move(plan)) {
  const Header& h = plan_.header;
  if (plan_.trajectory.t.empty())
    throw std::invalid_argument("PlanWriter: the plan has no trajectory sample");
  header_ = ",\"design\":" + designJson(h.design).dump();
  header_ +=
      ",\"robots\":" +
      json{{"crane", robotJson(h.robots[kCrane])}, {"mobile", robotJson(h.robots[kMobile])}}.dump();
  header_ += ",\"site\":" + siteJson(h.site).dump();
  header_ += ",\"options\":" + h.options.dump();
  header_ += ",\"seed\":" + std::to_string(h.seed);
  if (h.domain)
    header_ +=
        ",\"domain\":" +
        json{{"file", h.domain->file}, {"hash", h.domain->hash}, {"text", h.domain->text}}.dump();
  for (const Subgoal& s : plan_.subgoals) appendElement(chunks_[kSubgoals], subgoalJson(s).dump());
  serialise(plan_.trajectory, plan_.grasps, plan_.placements);
}

void PlanWriter::serialise(const Trajectory& samples, const std::vector<Grasp>& grasps,
                           const std::vector<Placement>& placements) {
  for (int i = 0; i < samples.numSamples(); ++i) {
    appendElement(chunks_[kTimes], json(samples.t[i]).dump());
    appendElement(chunks_[kCraneQ], vectorText(samples.q[kCrane][i]));
    appendElement(chunks_[kMobileQ], vectorText(samples.q[kMobile][i]));
  }
  for (const Grasp& g : grasps) appendElement(chunks_[kGrasps], graspJson(g).dump());
  for (const Placement& p : placements)
    appendElement(chunks_[kPlacements], placementJson(p).dump());
}

void PlanWriter::append(SubgoalBlock b) {
  const Trajectory& s = b.samples;
  if (s.q[kCrane].size() != s.t.size() || s.q[kMobile].size() != s.t.size())
    throw std::invalid_argument("PlanWriter::append: samples of unequal length");
  double last = plan_.trajectory.t.back();
  for (const double t : s.t) {
    if (!(t > last)) throw std::invalid_argument("PlanWriter::append: time not increasing");
    last = t;
  }
  appendElement(chunks_[kSubgoals], subgoalJson(b.subgoal).dump());
  serialise(s, b.grasps, b.placements);
  plan_.trajectory.append(s);
  plan_.grasps.insert(plan_.grasps.end(), b.grasps.begin(), b.grasps.end());
  plan_.placements.insert(plan_.placements.end(), b.placements.begin(), b.placements.end());
  plan_.subgoals.push_back(std::move(b.subgoal));
}

PlanWriter::Ends PlanWriter::ends() const {
  Ends e{};
  for (int k = 0; k < kNumChunks; ++k) e[k] = chunks_[k].size();
  return e;
}

std::string PlanWriter::compose(const Ends& from, bool with_header) const {
  // A chunk's elements after from[k]: from[k] is 0 or the length at a checkpoint, where the
  // next element's comma begins.
  auto after = [&](Chunk k) {
    const std::string_view c = chunks_[k];
    return from[k] == 0 ? c : c.substr(std::min(c.size(), from[k] + 1));
  };
  const Status& s = plan_.status;
  std::string out;
  std::size_t size = 65536;
  for (int k = 0; k < kNumChunks; ++k) size += chunks_[k].size() - from[k];
  out.reserve(size + (with_header ? header_.size() : 0));
  if (with_header)
    out += fmt::format(R"({{"format":"{}","version":{},"complete":)", kFormat, kVersion);
  else
    out += R"({"complete":)";
  out += s.complete ? "true" : "false";
  if (with_header) out += header_;
  out += ",\"subgoals\":[";
  out += after(kSubgoals);
  out += "],\"trajectory\":{\"t\":[";
  out += after(kTimes);
  out += "],\"crane\":[";
  out += after(kCraneQ);
  out += "],\"mobile\":[";
  out += after(kMobileQ);
  out += "]},\"grasps\":[";
  out += after(kGrasps);
  out += "],\"placements\":[";
  out += after(kPlacements);
  out += "]";
  // Written whole every time: a prop's removal is known only subgoals after it stood.
  if (!plan_.props.empty()) out += ",\"props\":" + propsJson(plan_.props).dump();
  out += ",\"unplaced\":" + unplacedJson(s.unplaced).dump();
  out += ",\"planner_state\":" + stateJson(s.planner_state).dump();
  out += ",\"statistics\":" + statisticsJson(s.statistics).dump();
  out += "}";
  return out;
}

std::string PlanWriter::text() const { return compose({}, true) + "\n"; }

void PlanWriter::write(const std::string& path) const {
  writeFileAtomically(path, text());
  removeFile(journalPath(path));
}

void PlanWriter::writeSnapshot(const std::string& path) {
  const std::string snapshot = text();
  writeFileAtomically(path, snapshot);
  // The journal names the snapshot it continues: a reader ignores one left from an earlier
  // snapshot (a kill between these two writes).
  const json head = {{"format", kJournalFormat},
                     {"version", kVersion},
                     {"plan", fnv1a64(snapshot)},
                     {"subgoals", plan_.subgoals.size()}};
  writeFileAtomically(journalPath(path), journalLine(head.dump()));
  snapshot_subgoals_ = static_cast<int>(plan_.subgoals.size());
  checkpointed_ = ends();
}

void PlanWriter::checkpoint(const std::string& path) {
  const int journaled = static_cast<int>(plan_.subgoals.size()) - snapshot_subgoals_;
  if (snapshot_subgoals_ < 0 || journaled > std::min(snapshot_subgoals_, kMaxJournalSubgoals))
    return writeSnapshot(path);
  appendToFile(journalPath(path), journalLine(compose(checkpointed_, false)));
  checkpointed_ = ends();
}

std::string journalPath(const std::string& plan_path) { return plan_path + ".journal"; }

std::string toText(const Plan& plan) { return PlanWriter(plan).text(); }

json toJson(const Plan& plan) { return json::parse(toText(plan)); }

json toJson(const PropRecord& p) {
  return {{"id", p.id},
          {"part", p.part},
          {"site", p.site},
          {"top", p.top},
          {"installed_before", p.installed_before},
          {"removed_after", p.removed_after},
          {"t_installed", p.t_installed},
          {"t_removed", p.t_removed}};
}

void writePlanFile(const Plan& plan, const std::string& path) { PlanWriter(plan).write(path); }

}  // namespace baustelle::plan
