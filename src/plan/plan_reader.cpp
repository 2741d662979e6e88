// The reading half of plan_io.hpp: a plan document validated key by key into a Plan.
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <string_view>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"
#include "core/json.hpp"
#include "core/limits.hpp"
#include "plan/plan_io.hpp"
#include "plan/plan_journal.hpp"

namespace baustelle::plan {

namespace {

using nlohmann::json;

/// Typed access to the document with errors naming the file and the JSON pointer.
struct Reader {
  const std::string& file;

  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw InputError(file, where, problem);
  }
  const json& at(const json& j, const char* key, const std::string& where) const {
    if (!j.is_object()) fail(where, "expected an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(where, fmt::format("missing key \"{}\"", key));
    return *it;
  }
  static std::string path(const std::string& where, const char* key) {
    return fmt::format("{}/{}", where, key);
  }
  double number(const json& j, const std::string& where) const {
    if (!j.is_number()) fail(where, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) fail(where, "not finite");
    return v;
  }
  double number(const json& j, const char* key, const std::string& where) const {
    return number(at(j, key, where), path(where, key));
  }
  long long integer(const json& j, const std::string& where, long long lo, long long hi) const {
    if (!j.is_number_integer()) fail(where, "expected an integer");
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
      fail(where, fmt::format("not in [{}, {}]", lo, hi));
    const long long v = j.get<long long>();
    if (v < lo || v > hi) fail(where, fmt::format("not in [{}, {}]", lo, hi));
    return v;
  }
  int count(const json& j, const char* key, const std::string& where, int lo = 0) const {
    return static_cast<int>(
        integer(at(j, key, where), path(where, key), lo, std::numeric_limits<int>::max()));
  }
  std::uint64_t unsignedInteger(const json& j, const std::string& where) const {
    if (!j.is_number_unsigned()) fail(where, "expected a non-negative integer");
    return j.get<std::uint64_t>();
  }
  std::string string(const json& j, const std::string& where) const {
    if (!j.is_string()) fail(where, "expected a string");
    return j.get<std::string>();
  }
  std::string string(const json& j, const char* key, const std::string& where) const {
    return string(at(j, key, where), path(where, key));
  }
  bool boolean(const json& j, const char* key, const std::string& where) const {
    const json& v = at(j, key, where);
    if (!v.is_boolean()) fail(path(where, key), "expected true or false");
    return v.get<bool>();
  }
  const json& array(const json& j, const std::string& where) const {
    if (!j.is_array()) fail(where, "expected an array");
    return j;
  }
  const json& array(const json& j, const char* key, const std::string& where) const {
    return array(at(j, key, where), path(where, key));
  }
  /// An array of numbers; of exactly size entries unless size < 0.
  std::vector<double> numbers(const json& j, const std::string& where, long size = -1) const {
    array(j, where);
    if (size >= 0 && j.size() != static_cast<std::size_t>(size))
      fail(where, fmt::format("expected {} numbers, got {}", size, j.size()));
    std::vector<double> v(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) v[i] = number(j[i], fmt::format("{}/{}", where, i));
    return v;
  }
  std::vector<std::string> strings(const json& j, const std::string& where) const {
    array(j, where);
    std::vector<std::string> v(j.size());
    for (std::size_t i = 0; i < j.size(); ++i) v[i] = string(j[i], fmt::format("{}/{}", where, i));
    return v;
  }
  template <std::size_t N>
  std::array<double, N> fixed(const json& j, const std::string& where) const {
    const std::vector<double> v = numbers(j, where, N);
    std::array<double, N> out{};
    std::copy(v.begin(), v.end(), out.begin());
    return out;
  }
  /// Checks that the quaternion (w, x, y, z) at v[first..first+3] has unit length.
  void unitQuaternion(const double* q, const std::string& where) const {
    if (std::abs(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) - 1) > 1e-6)
      fail(where, "quaternion is not of unit length");
  }
  PoseRecord pose(const json& j, const std::string& where) const {
    const PoseRecord r = fixed<7>(j, where);
    unitQuaternion(r.data() + 3, where);
    return r;
  }
  Eigen::VectorXd vector(const json& j, const std::string& where, std::size_t size) const {
    const std::vector<double> v = numbers(j, where, static_cast<long>(size));
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  }
};

DesignRef readDesign(const Reader& r, const json& j) {
  const std::string w = "/design";
  DesignRef d;
  d.name = r.string(j, "name", w);
  d.parts = r.count(j, "parts", w);
  d.hash = r.string(j, "hash", w);
  const json& file = r.at(j, "file", w);
  if (!file.is_null()) d.file = r.string(file, w + "/file");
  const json& origin = r.at(j, "origin", w);
  if (!origin.is_null()) {
    const std::string o = w + "/origin";
    DesignOrigin out;
    out.generator = r.string(origin, "generator", o);
    out.seed = r.unsignedInteger(r.at(origin, "seed", o), o + "/seed");
    const json& params = r.at(origin, "params", o);
    if (!params.is_object()) r.fail(o + "/params", "expected an object");
    for (const auto& [name, value] : params.items())
      out.params[name] = r.number(value, o + "/params/" + name);
    d.origin = std::move(out);
  }
  return d;
}

DomainRecord readDomain(const Reader& r, const json& j) {
  const std::string w = "/domain";
  DomainRecord d{r.string(j, "file", w), r.string(j, "hash", w), r.string(j, "text", w)};
  if (fnv1a64(d.text) != d.hash)
    r.fail(w + "/hash", fmt::format("{} is not the hash of the text, {}", d.hash, fnv1a64(d.text)));
  return d;
}

RobotRecord readRobot(const Reader& r, const json& j, const std::string& w) {
  RobotRecord out;
  out.urdf = r.string(j, "urdf", w);
  out.urdf_hash = r.string(j, "urdf_hash", w);
  out.X_WB = r.pose(r.at(j, "X_WB", w), w + "/X_WB");
  out.tool = r.string(j, "tool", w);
  out.joints = r.strings(r.at(j, "joints", w), w + "/joints");
  const long n = static_cast<long>(out.joints.size());
  out.lower = r.numbers(r.at(j, "lower", w), w + "/lower", n);
  out.upper = r.numbers(r.at(j, "upper", w), w + "/upper", n);
  return out;
}

SiteRecord readSite(const Reader& r, const json& j) {
  const std::string w = "/site";
  SiteRecord s;
  s.part_scale = r.number(j, "part_scale", w);
  if (!(s.part_scale >= limits::kMinPartScale && s.part_scale <= 1))
    r.fail(w + "/part_scale", fmt::format("not in [{}, 1]", limits::kMinPartScale));
  const json& stock = r.array(j, "stock", w);
  for (std::size_t k = 0; k < stock.size(); ++k) {
    const std::string at = fmt::format("{}/stock/{}", w, k);
    s.stock.push_back(
        {r.string(stock[k], "part", at), r.pose(r.at(stock[k], "X_WP", at), at + "/X_WP")});
  }
  return s;
}

BoundAttempts readAttempts(const Reader& r, const json& j, const std::string& w) {
  return {r.count(j, "calls", w), r.count(j, "solves", w), r.count(j, "restarts", w),
          r.count(j, "restarted", w), r.count(j, "feasible", w)};
}

Subgoal readSubgoal(const Reader& r, const json& j, const std::string& w) {
  Subgoal s;
  s.index = r.count(j, "index", w);
  s.n_h = r.count(j, "n_h", w, 1);
  s.parts = r.strings(r.at(j, "parts", w), w + "/parts");
  s.skeleton = r.string(j, "skeleton", w);
  s.t_begin = r.number(j, "t_begin", w);
  s.t_end = r.number(j, "t_end", w);
  s.psi = r.number(j, "psi", w);
  const std::string c = w + "/candidates";
  const json& cand = r.at(j, "candidates", w);
  s.candidates.skeletons = r.unsignedInteger(r.at(cand, "skeletons", c), c + "/skeletons");
  s.candidates.expansions = r.unsignedInteger(r.at(cand, "expansions", c), c + "/expansions");
  s.candidates.evaluated = r.count(cand, "evaluated", c);
  s.candidates.exhausted = r.boolean(cand, "exhausted", c);
  const std::string used = r.string(j, "bound_used", w);
  const std::optional<BoundKind> kind = parseBoundName(used);
  if (!kind || (*kind != BoundKind::kFull && *kind != BoundKind::kRrt))
    r.fail(w + "/bound_used", fmt::format("\"{}\" is neither \"full\" nor \"rrt\"", used));
  s.bound_used = *kind;
  const json& attempts = r.at(j, "attempts", w);
  for (const BoundKind k : kGeometricBounds)
    s.attemptsOf(k) = readAttempts(r, r.at(attempts, boundName(k), w + "/attempts"),
                                   fmt::format("{}/attempts/{}", w, boundName(k)));
  const json& failed = r.array(j, "failed_horizons", w);
  for (std::size_t k = 0; k < failed.size(); ++k)
    s.failed_horizons.push_back(static_cast<int>(
        r.integer(failed[k], fmt::format("{}/failed_horizons/{}", w, k), 1, 1 << 20)));
  const std::string sw = w + "/seconds";
  const json& seconds = r.at(j, "seconds", w);
  for (const BoundKind k : kAllBoundKinds)
    s.secondsOf(k) = r.number(seconds, k == BoundKind::kStab ? "logic_stab" : boundName(k), sw);
  s.total_seconds = r.number(seconds, "total", sw);
  return s;
}

/// record: a journal record's samples, which may be none.
Trajectory readTrajectory(const Reader& r, const json& j, const Header& h, bool record) {
  const std::string w = "/trajectory";
  Trajectory out;
  out.t = r.numbers(r.at(j, "t", w), w + "/t");
  if (out.t.empty() && !record) r.fail(w + "/t", "no samples");
  for (int k = 0; k < kNumRobots; ++k) {
    const std::string rw = fmt::format("{}/{}", w, robotName(k));
    const json& qs = r.array(j, robotName(k), w);
    if (qs.size() != out.t.size())
      r.fail(rw, fmt::format("{} configurations for {} times", qs.size(), out.t.size()));
    const std::size_t nq = h.robots[k].joints.size();
    out.q[k].resize(qs.size());
    for (std::size_t i = 0; i < qs.size(); ++i)
      out.q[k][i] = r.vector(qs[i], fmt::format("{}/{}", rw, i), nq);
  }
  return out;
}

Grasp readGrasp(const Reader& r, const json& j, const std::string& w) {
  Grasp g;
  g.part = r.string(j, "part", w);
  const std::string robot = r.string(j, "robot", w);
  const std::optional<Robot> id = parseRobotName(robot);
  if (!id) r.fail(w + "/robot", fmt::format("\"{}\" is neither \"crane\" nor \"mobile\"", robot));
  g.robot = *id;
  g.t_begin = r.number(j, "t_begin", w);
  g.t_end = r.number(j, "t_end", w);
  if (g.t_end < g.t_begin) r.fail(w + "/t_end", "before t_begin");
  g.p_HP = r.fixed<3>(r.at(j, "p_HP", w), w + "/p_HP");
  g.q_HP = r.fixed<4>(r.at(j, "q_HP", w), w + "/q_HP");
  r.unitQuaternion(g.q_HP.data(), w + "/q_HP");
  g.subgoal = r.count(j, "subgoal", w);
  return g;
}

PlannerState readState(const Reader& r, const json& j) {
  const std::string w = "/planner_state";
  PlannerState s;
  s.n_h = r.count(j, "n_h", w, 1);
  s.successes_in_row = r.count(j, "successes_in_row", w);
  const json& failures = r.array(j, "failures", w);
  for (std::size_t k = 0; k < failures.size(); ++k) {
    const std::string at = fmt::format("{}/failures/{}", w, k);
    FailureRecord f;
    f.part = r.string(failures[k], "part", at);
    f.reason = r.string(failures[k], "reason", at);
    f.failing = r.boolean(failures[k], "failing", at);
    f.retry_at = r.count(failures[k], "retry_at", at, -1);
    f.tenure = r.count(failures[k], "tenure", at);
    s.failures.push_back(std::move(f));
  }
  return s;
}

Statistics readStatistics(const Reader& r, const json& j) {
  const std::string w = "/statistics";
  Statistics s;
  s.parts_placed = r.count(j, "parts_placed", w);
  s.parts_total = r.count(j, "parts_total", w);
  s.subgoals = r.count(j, "subgoals", w);
  s.nlp_instances = r.count(j, "nlp_instances", w);
  s.nlp_restarted_percent = r.number(j, "nlp_restarted_percent", w);
  s.motion_problems = r.count(j, "motion_problems", w);
  s.rrt_percent = r.number(j, "rrt_percent", w);
  const json& n_h = r.array(j, "n_h", w);
  for (std::size_t k = 0; k < n_h.size(); ++k)
    s.n_h.push_back(
        static_cast<int>(r.integer(n_h[k], fmt::format("{}/n_h/{}", w, k), 1, 1 << 20)));
  const std::string sw = w + "/seconds";
  const json& sec = r.at(j, "seconds", w);
  s.logic_stab_seconds = r.number(sec, "logic_stab", sw);
  s.pose_seconds = r.number(sec, "pose", sw);
  s.seq_seconds = r.number(sec, "seq", sw);
  s.rrt_full_seconds = r.number(sec, "rrt_full", sw);
  s.total_seconds = r.number(sec, "total", sw);
  return s;
}

Placement readPlacement(const Reader& r, const json& j, const std::string& w) {
  Placement pl{r.string(j, "part", w), r.number(j, "t", w), r.count(j, "subgoal", w), std::nullopt};
  if (!j.contains("insertion")) return pl;  // optional: plans before true size had none
  const std::string iw = w + "/insertion";
  const json& ins = r.at(j, "insertion", w);
  InsertionRecord rec;
  rec.direction = r.fixed<3>(r.at(ins, "direction", iw), iw + "/direction");
  const double n =
      std::sqrt(rec.direction[0] * rec.direction[0] + rec.direction[1] * rec.direction[1] +
                rec.direction[2] * rec.direction[2]);
  if (std::abs(n - 1) > 1e-6) r.fail(iw + "/direction", "not a unit vector");
  rec.distance = r.number(ins, "distance", iw);
  if (!(rec.distance >= 0 && rec.distance <= limits::kMaxLength))
    r.fail(iw + "/distance", fmt::format("not in [0, {:g}] m", limits::kMaxLength));
  rec.t_begin = r.number(ins, "t_begin", iw);
  if (rec.t_begin > pl.t) r.fail(iw + "/t_begin", "after the placement");
  pl.insertion = rec;
  return pl;
}

PropRecord readProp(const Reader& r, const json& j, const std::string& w) {
  PropRecord pr;
  pr.id = r.string(j, "id", w);
  pr.part = r.string(j, "part", w);
  pr.site = r.count(j, "site", w);
  pr.top = r.fixed<3>(r.at(j, "top", w), w + "/top");
  pr.installed_before = r.count(j, "installed_before", w);
  pr.removed_after = r.count(j, "removed_after", w, -1);
  pr.t_installed = r.number(j, "t_installed", w);
  pr.t_removed = r.number(j, "t_removed", w);
  if (pr.removed_after >= 0 && pr.removed_after < pr.installed_before)
    r.fail(w + "/removed_after", "before the subgoal it is installed for");
  if (!(pr.top[2] > 0)) r.fail(w + "/top", "not above the ground");
  return pr;
}

/// Everything of a plan document after its header (h), into p: also the whole of a journal
/// record (record true), whose trajectory may have no samples.
void readBody(const Reader& r, const json& doc, const Header& h, bool record, Plan& p) {
  if (!doc.is_object()) r.fail("", "not a JSON object");
  p.status.complete = r.boolean(doc, "complete", "");
  const json& subgoals = r.array(doc, "subgoals", "");
  for (std::size_t k = 0; k < subgoals.size(); ++k)
    p.subgoals.push_back(readSubgoal(r, subgoals[k], fmt::format("/subgoals/{}", k)));
  p.trajectory = readTrajectory(r, r.at(doc, "trajectory", ""), h, record);
  const json& grasps = r.array(doc, "grasps", "");
  for (std::size_t k = 0; k < grasps.size(); ++k)
    p.grasps.push_back(readGrasp(r, grasps[k], fmt::format("/grasps/{}", k)));
  const json& placements = r.array(doc, "placements", "");
  for (std::size_t k = 0; k < placements.size(); ++k)
    p.placements.push_back(readPlacement(r, placements[k], fmt::format("/placements/{}", k)));
  if (doc.contains("props")) {  // optional: plans without certification have none
    const json& props = r.array(doc, "props", "");
    for (std::size_t k = 0; k < props.size(); ++k)
      p.props.push_back(readProp(r, props[k], fmt::format("/props/{}", k)));
  }
  const json& unplaced = r.array(doc, "unplaced", "");
  for (std::size_t k = 0; k < unplaced.size(); ++k) {
    const std::string w = fmt::format("/unplaced/{}", k);
    p.status.unplaced.push_back(
        {r.string(unplaced[k], "part", w), r.string(unplaced[k], "reason", w)});
  }
  p.status.planner_state = readState(r, r.at(doc, "planner_state", ""));
  p.status.statistics = readStatistics(r, r.at(doc, "statistics", ""));
}

}  // namespace

PoseRecord toRecord(const Pose& X) {
  const Eigen::Quaterniond q(X.rotation());
  const Vec3 p = X.translation();
  return {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z()};
}

Pose toPose(const PoseRecord& r) {
  return makePose(Vec3(r[0], r[1], r[2]), Quat(r[3], r[4], r[5], r[6]));
}

Pose Grasp::X_HP() const {
  return makePose(Vec3(p_HP[0], p_HP[1], p_HP[2]), Quat(q_HP[0], q_HP[1], q_HP[2], q_HP[3]));
}

Plan fromJson(const json& doc, const std::string& file) {
  const Reader r{file};
  if (!doc.is_object()) r.fail("", "not a JSON object");
  if (r.string(r.at(doc, "format", ""), "/format") != kFormat)
    r.fail("/format", fmt::format("not \"{}\": not a baustelle plan file", kFormat));
  const json& version = r.at(doc, "version", "");
  if (!version.is_number_integer() || version.get<long long>() != kVersion)
    r.fail("/version", fmt::format("unsupported version (this build reads version {})", kVersion));
  Plan p;
  Header& h = p.header;
  h.design = readDesign(r, r.at(doc, "design", ""));
  const json& robots = r.at(doc, "robots", "");
  for (int k = 0; k < kNumRobots; ++k)
    h.robots[k] = readRobot(r, r.at(robots, robotName(k), "/robots"),
                            fmt::format("/robots/{}", robotName(k)));
  h.site = readSite(r, r.at(doc, "site", ""));
  h.options = r.at(doc, "options", "");
  if (!h.options.is_object()) r.fail("/options", "expected an object");
  h.seed = r.unsignedInteger(r.at(doc, "seed", ""), "/seed");
  if (const auto domain = doc.find("domain"); domain != doc.end())
    h.domain = readDomain(r, *domain);

  readBody(r, doc, h, false, p);
  return p;
}

namespace {

/// Appends the records of the journal at file to plan, the snapshot whose text is snapshot
/// (readPlanFile's comment says what is dropped, ignored or refused).
void applyJournal(Plan& plan, std::string_view snapshot, const std::string& file) {
  const std::string bytes = readTextFile(file, limits::kPlanBytes);
  std::size_t begin = 0;
  for (int line = 1; begin < bytes.size(); ++line) {
    const std::size_t end = bytes.find('\n', begin);
    const std::optional<std::string_view> record =
        end == std::string::npos
            ? std::nullopt
            : journalRecord(std::string_view(bytes).substr(begin, end - begin));
    const bool last = end == std::string::npos || end + 1 == bytes.size();
    const std::string where = fmt::format("{}:{}", file, line);
    if (!record && last && line > 1) {
      spdlog::warn(
          "{}: the last record ({} bytes) is incomplete, as a run killed (or still) writing "
          "it leaves it: dropped (the plan is its {} subgoals before it)",
          where, bytes.size() - begin, plan.subgoals.size());
      return;
    }
    if (!record)
      throw InputError(where, "",
                       "a damaged record (its hash is not its text's): remove the journal to "
                       "read the plan without its last subgoals");
    const json doc = parseJsonDocument(std::string(*record), where);
    const Reader r{where};
    if (line == 1) {
      if (r.string(r.at(doc, "format", ""), "/format") != kJournalFormat)
        r.fail("/format", fmt::format("not \"{}\": not a plan's journal", kJournalFormat));
      if (r.string(doc, "plan", "") != fnv1a64(snapshot)) {
        spdlog::warn(
            "{}: continues another version of the plan file (a run stopped between "
            "writing the two, or one that wrote a new plan file after it was read): ignored",
            file);
        return;
      }
    } else {
      Plan part;
      readBody(r, doc, plan.header, true, part);
      for (std::size_t k = 0; k < part.subgoals.size(); ++k)
        if (part.subgoals[k].index != static_cast<int>(plan.subgoals.size() + k))
          r.fail(fmt::format("/subgoals/{}/index", k),
                 fmt::format("{}, but the plan before it has {} subgoals", part.subgoals[k].index,
                             plan.subgoals.size() + k));
      if (!part.trajectory.t.empty() && !(part.trajectory.t.front() > plan.trajectory.t.back()))
        r.fail("/trajectory/t/0", "not after the plan's last sample");
      plan.subgoals.insert(plan.subgoals.end(), part.subgoals.begin(), part.subgoals.end());
      plan.trajectory.append(part.trajectory);
      plan.grasps.insert(plan.grasps.end(), part.grasps.begin(), part.grasps.end());
      plan.placements.insert(plan.placements.end(), part.placements.begin(), part.placements.end());
      plan.props = std::move(part.props);
      plan.status = std::move(part.status);
    }
    begin = end + 1;
  }
}

}  // namespace

Plan readPlanFile(const std::string& path) {
  const std::string text = readTextFile(path, limits::kPlanBytes);
  Plan plan = fromJson(parseJsonDocument(text, path), path);
  const std::string journal = journalPath(path);
  std::error_code ec;
  if (std::filesystem::exists(journal, ec)) applyJournal(plan, text, journal);
  return plan;
}

}  // namespace baustelle::plan
