// The plan file's reader and writer: round trips to the byte, a plan written by an earlier build,
// the writer's incremental text, the validation of every kind of bad field, a plan's design.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/hash.hpp"
#include "design/generate.hpp"
#include "design/io.hpp"
#include "plan/plan_design.hpp"
#include "plan/plan_io.hpp"

namespace baustelle::plan {
namespace {

using nlohmann::json;

/// A plan file of b2ff14f (before src/plan existed): `baustelle plan --generate wall --param
/// bricks=3 --param courses=1 --seed 4`.
const std::string kOldPlan = BAUSTELLE_SOURCE_DIR "/src/plan/test/data/wall-b2ff14f.plan.json";

Header smallHeader() {
  Header h;
  h.design = {"d", 2, fnv1a64("x"), std::nullopt, DesignOrigin{"wall", 3, {{"bricks", 2.0}}}};
  h.robots[kCrane] = {"robots/crane.urdf",
                      fnv1a64("c"),
                      {1, 2, 3, 1, 0, 0, 0},
                      "crane_hook",
                      {"a"},
                      {-1e30},
                      {1e30}};
  h.robots[kMobile] = {"robots/mobile.urdf",
                       fnv1a64("m"),
                       {0, 0, 0, 0, 0, 0, 1},
                       "mobile_gripper",
                       {"b", "c"},
                       {-1, -2},
                       {1, 2}};
  h.site.part_scale = 0.8;
  h.site.stock = {{"A", {0.1, 0.2, 0.3, 1, 0, 0, 0}}, {"B", {1.0 / 3, 0, 0, 0, 1, 0, 0}}};
  h.options = {{"psi", "neighbors"}, {"n_max", 1}};
  h.seed = 42;
  h.domain = DomainRecord{"d.pddl", fnv1a64("(define (domain d))"), "(define (domain d))"};
  return h;
}

/// Subgoal index placing `part` from t0 to t0 + 2 in two samples.
SubgoalBlock block(int index, double t0, const std::string& part) {
  SubgoalBlock b;
  b.subgoal.index = index;
  b.subgoal.parts = {part};
  b.subgoal.skeleton = "(place mobile " + part + ")";
  b.subgoal.t_begin = t0;
  b.subgoal.t_end = t0 + 2;
  b.subgoal.psi = -1.0 / 3.0;
  b.subgoal.bound_used = index % 2 ? BoundKind::kRrt : BoundKind::kFull;
  b.subgoal.attemptsOf(BoundKind::kPose) = {1, 3, 2, 1, 1};
  b.subgoal.secondsOf(BoundKind::kStab) = 0.125;
  b.subgoal.total_seconds = 0.5;
  b.subgoal.failed_horizons = {2};
  for (int s = 1; s <= 2; ++s) {
    b.samples.t.push_back(t0 + s);
    b.samples.q[kCrane].push_back(Eigen::VectorXd::Constant(1, t0 + s + 1.0 / 3.0));
    b.samples.q[kMobile].push_back(Eigen::VectorXd::Constant(2, -(t0 + s) / 7.0));
  }
  b.grasps.push_back({part, kMobile, t0 + 1, t0 + 2, {0.1, 0, 0}, {0, 0, 1, 0}, index});
  // The second subgoal's part is inserted along a line, the first's is not (as in a plan from
  // before true size).
  std::optional<InsertionRecord> insertion;
  if (index % 2) insertion = InsertionRecord{{0, 0.6, 0.8}, 0.15, t0 + 1};
  b.placements.push_back({part, t0 + 2, index, insertion});
  return b;
}

Plan twoSubgoals() {
  PlanWriter w(startPlan(smallHeader(), Eigen::VectorXd::Constant(1, 0.1),
                         Eigen::VectorXd::Constant(2, 0.2)));
  w.append(block(0, 0.0, "A"));
  w.append(block(1, 2.0, "B"));
  w.status().complete = true;
  w.status().planner_state = {2, 1, {{"B", "P_seq: x", true, 7, 4}}};
  w.status().statistics.n_h = {1, 1};
  w.status().statistics.rrt_percent = 50;
  return w.plan();
}

TEST(PlanIo, WrittenAndReadBackIsTheSameText) {
  const Plan p = twoSubgoals();
  const std::string text = toText(p);
  const Plan back = fromJson(json::parse(text), "p.json");
  EXPECT_EQ(toText(back), text);
  EXPECT_EQ(back.trajectory.numSamples(), 5);
  ASSERT_EQ(back.placements.size(), 2u);
  EXPECT_EQ(back.placements[1].part, "B");
  EXPECT_FALSE(back.placements[0].insertion);
  ASSERT_TRUE(back.placements[1].insertion);
  EXPECT_EQ(back.placements[1].insertion->direction[1], 0.6);
  EXPECT_EQ(back.placements[1].insertion->t_begin, 3.0);
  EXPECT_EQ(back.subgoals[1].bound_used, BoundKind::kRrt);
  EXPECT_EQ(back.subgoals[0].attemptsOf(BoundKind::kPose).restarts, 2);
  EXPECT_EQ(back.header.robots, p.header.robots);
  EXPECT_EQ(back.header.site, p.header.site);
  EXPECT_EQ(back.header.domain, p.header.domain);
  EXPECT_EQ(back.status.planner_state.failures[0].retry_at, 7);
  EXPECT_EQ(back.header.design.origin->params.at("bricks"), 2.0);
  EXPECT_EQ(back.trajectory.q[kMobile][3], p.trajectory.q[kMobile][3]);  // to the last bit
}

TEST(PlanIo, TheWriterAppendsWhatToTextWritesWhole) {
  // A run's writer (records serialised as they come) and a resumed one (serialised from the plan
  // read) give the text that toText gives for the whole plan.
  const Plan p = twoSubgoals();
  PlanWriter resumed(fromJson(toJson(p), "p.json"));
  EXPECT_EQ(resumed.text(), toText(p));
  resumed.append(block(2, 4.0, "C"));
  Plan expected = p;
  SubgoalBlock c = block(2, 4.0, "C");
  expected.subgoals.push_back(c.subgoal);
  expected.trajectory.t.insert(expected.trajectory.t.end(), c.samples.t.begin(), c.samples.t.end());
  for (int r = 0; r < kNumRobots; ++r)
    expected.trajectory.q[r].insert(expected.trajectory.q[r].end(), c.samples.q[r].begin(),
                                    c.samples.q[r].end());
  expected.grasps.push_back(c.grasps[0]);
  expected.placements.push_back(c.placements[0]);
  EXPECT_EQ(resumed.text(), toText(expected));
}

TEST(PlanIo, AppendRejectsTimeGoingBackwardsAndRaggedSamples) {
  PlanWriter w(startPlan(smallHeader(), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(2)));
  w.append(block(0, 0.0, "A"));
  EXPECT_THROW(w.append(block(1, 0.5, "B")), std::invalid_argument);
  SubgoalBlock ragged = block(1, 2.0, "B");
  ragged.samples.q[kCrane].pop_back();
  EXPECT_THROW(w.append(ragged), std::invalid_argument);
  EXPECT_THROW(PlanWriter(Plan{}), std::invalid_argument);
}

TEST(PlanIo, APlanOfAnEarlierBuildReadsAndWritesBackToTheByte) {
  const Plan p = readPlanFile(kOldPlan);
  EXPECT_TRUE(p.status.complete);
  EXPECT_EQ(p.placements.size(), 3u);
  EXPECT_EQ(p.subgoals.size(), 3u);
  EXPECT_EQ(p.grasps.size(), 6u);
  EXPECT_EQ(p.trajectory.numSamples(), 241);
  EXPECT_EQ(p.header.seed, 4u);
  EXPECT_EQ(p.header.design.origin->generator, "wall");
  EXPECT_EQ(p.status.statistics.parts_placed, 3);
  EXPECT_EQ(toText(p), readTextFile(kOldPlan));
}

TEST(PlanIo, WritePlanFileIsAtomic) {
  const std::string path =
      (std::filesystem::temp_directory_path() / fmt::format("plan_io_{}.json", ::getpid()))
          .string();
  writePlanFile(twoSubgoals(), path);
  EXPECT_EQ(readTextFile(path), toText(twoSubgoals()));
  EXPECT_EQ(toText(readPlanFile(path)), toText(twoSubgoals()));
  std::filesystem::remove(path);
}

/// A run's writer: subgoal i places part "Q<i>" and changes the status and, every third, the
/// props, as the planner does before each checkpoint.
struct JournalRun {
  std::string path = (std::filesystem::temp_directory_path() /
                      fmt::format("plan_journal_{}_{}.json", ::getpid(), counter++))
                         .string();
  PlanWriter w{startPlan(smallHeader(), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(2))};
  std::vector<std::string> texts;  ///< w.text() at each checkpoint

  ~JournalRun() {
    std::filesystem::remove(path);
    std::filesystem::remove(journalPath(path));
  }
  void subgoal() {
    const int i = static_cast<int>(w.plan().subgoals.size());
    w.append(block(i, w.plan().trajectory.t.back(), fmt::format("Q{}", i)));
    w.status().planner_state.n_h = 1 + i % 2;
    w.status().statistics.n_h.push_back(1);
    w.status().statistics.subgoals = i + 1;
    if (i % 3 == 0) w.props().push_back({fmt::format("S{}", i), "Q0", i, {0, 0, 1}, i, -1, 0, -1});
    if (i % 3 == 2) w.props().front().removed_after = i;
    w.checkpoint(path);
    texts.push_back(w.text());
  }
  std::string journal() const { return readTextFile(journalPath(path)); }
  void setJournal(const std::string& bytes) const {
    std::ofstream(journalPath(path), std::ios::binary | std::ios::trunc) << bytes;
  }
  static inline int counter = 0;
};

std::size_t lines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

TEST(PlanJournal, EveryCheckpointReadsBackAsThePlanSoFarAndTheFinalFileIsTheWholeWrite) {
  JournalRun run;
  std::vector<std::size_t> snapshots;  // subgoal counts at which the journal was started anew
  for (int i = 0; i < 70; ++i) {
    run.subgoal();
    ASSERT_EQ(toText(readPlanFile(run.path)), run.texts.back()) << "after subgoal " << i;
    if (lines(run.journal()) == 1) snapshots.push_back(i + 1);
    EXPECT_LE(lines(run.journal()), 1u + kMaxJournalSubgoals);
  }
  // Doubling while the plan is short, then every kMaxJournalSubgoals + 1 subgoals.
  EXPECT_EQ(snapshots, (std::vector<std::size_t>{1, 3, 7, 15, 31, 63}));
  run.w.status().complete = true;
  run.w.write(run.path);
  EXPECT_FALSE(std::filesystem::exists(journalPath(run.path)));
  // The same plan written whole in one go (the writer before journals): the same bytes.
  PlanWriter whole(startPlan(smallHeader(), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(2)));
  for (const Subgoal& s : run.w.plan().subgoals) {
    const Plan& p = run.w.plan();
    SubgoalBlock b{s, {}, {}, {}};
    const std::size_t first = 1 + 2 * static_cast<std::size_t>(s.index);
    b.samples.t.assign(p.trajectory.t.begin() + first, p.trajectory.t.begin() + first + 2);
    for (int r = 0; r < kNumRobots; ++r)
      b.samples.q[r].assign(p.trajectory.q[r].begin() + first,
                            p.trajectory.q[r].begin() + first + 2);
    b.grasps = {p.grasps[s.index]};
    b.placements = {p.placements[s.index]};
    whole.append(std::move(b));
  }
  whole.status() = run.w.plan().status;
  whole.props() = run.w.plan().props;
  EXPECT_EQ(readTextFile(run.path), whole.text());
  EXPECT_EQ(toText(readPlanFile(run.path)), whole.text());
}

TEST(PlanJournal, ALastRecordCutAtAnyByteIsDroppedAndThePlanIsTheCheckpointBefore) {
  JournalRun run;
  for (int i = 0; i < 6; ++i) run.subgoal();  // the snapshot of 3 subgoals, records 4, 5, 6
  const std::string journal = run.journal();
  ASSERT_EQ(lines(journal), 4u);
  const std::size_t last = journal.rfind('\n', journal.size() - 2) + 1;
  const spdlog::level::level_enum level = spdlog::get_level();
  spdlog::set_level(spdlog::level::err);  // not a warning for each cut
  // Shortened a byte at a time (rewriting it for each cut costs a flush on ext4).
  for (std::size_t cut = journal.size() - 1; cut >= last; --cut) {
    std::filesystem::resize_file(journalPath(run.path), cut);
    ASSERT_EQ(toText(readPlanFile(run.path)), run.texts[4]) << "cut at byte " << cut;
  }
  spdlog::set_level(level);
  // Its bytes all there but one changed (a disk that lost a write): dropped too.
  std::string flipped = journal;
  flipped[last + 40] ^= 1;
  run.setJournal(flipped);
  EXPECT_EQ(toText(readPlanFile(run.path)), run.texts[4]);
  run.setJournal(journal);
  EXPECT_EQ(toText(readPlanFile(run.path)), run.texts[5]);
  // The run resumed from the plan read goes on to the same file as one not interrupted.
  run.setJournal(journal.substr(0, last + 7));
  JournalRun resumed, straight;
  resumed.w = PlanWriter(readPlanFile(run.path));
  resumed.texts = {run.texts.begin(), run.texts.begin() + 5};
  for (int i = 5; i < 9; ++i) resumed.subgoal();
  for (int i = 0; i < 9; ++i) straight.subgoal();
  EXPECT_EQ(resumed.texts, straight.texts);
  resumed.w.write(resumed.path);
  straight.w.write(straight.path);
  EXPECT_EQ(readTextFile(resumed.path), readTextFile(straight.path));
}

TEST(PlanJournal, AStaleJournalIsIgnoredAndADamagedRecordBeforeTheLastIsAnError) {
  JournalRun run;
  for (int i = 0; i < 6; ++i) run.subgoal();
  const std::string journal = run.journal();
  // A kill between the snapshot of subgoal 7 and its new journal leaves the old journal.
  run.subgoal();
  ASSERT_EQ(lines(run.journal()), 1u);
  run.setJournal(journal);
  EXPECT_EQ(toText(readPlanFile(run.path)), run.texts[6]);
  // A damaged record that is not the last one is not a kill's doing: refused, with its line.
  JournalRun damaged;
  for (int i = 0; i < 6; ++i) damaged.subgoal();
  std::string bytes = damaged.journal();
  bytes[bytes.find('\n', bytes.find('\n') + 1) - 5] ^= 1;  // in the first of 3 records (line 2)
  damaged.setJournal(bytes);
  try {
    readPlanFile(damaged.path);
    ADD_FAILURE() << "a damaged record was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), journalPath(damaged.path) + ":2");
    EXPECT_NE(std::string(e.what()).find("damaged record"), std::string::npos);
  }
  // A record that does not continue its plan (the one before it lost) is refused.
  std::string other = damaged.journal();
  other.erase(other.find('\n') + 1, other.find('\n', other.find('\n') + 1) - other.find('\n'));
  damaged.setJournal(other);
  EXPECT_THROW(readPlanFile(damaged.path), InputError);
}

/// The InputError's place for a document edited by `edit`, or "accepted".
std::string errorAt(const std::function<void(json&)>& edit) {
  json j = toJson(twoSubgoals());
  edit(j);
  try {
    fromJson(j, "p.json");
    return "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "p.json");
    return e.where();
  }
}

TEST(PlanIo, EveryBadFieldIsAnInputErrorAtItsPlace) {
  EXPECT_EQ(errorAt([](json&) {}), "accepted");
  EXPECT_EQ(errorAt([](json& j) { j["format"] = "baustelle-frames"; }), "/format");
  EXPECT_EQ(errorAt([](json& j) { j["version"] = 2; }), "/version");
  EXPECT_EQ(errorAt([](json& j) { j["version"] = 1.5; }), "/version");
  EXPECT_EQ(errorAt([](json& j) { j.erase("grasps"); }), "");
  EXPECT_EQ(errorAt([](json& j) { j["complete"] = 1; }), "/complete");
  EXPECT_EQ(errorAt([](json& j) { j["seed"] = -1; }), "/seed");
  EXPECT_EQ(errorAt([](json& j) { j["design"]["parts"] = "2"; }), "/design/parts");
  EXPECT_EQ(errorAt([](json& j) { j["design"]["origin"]["seed"] = 1.5; }), "/design/origin/seed");
  EXPECT_EQ(errorAt([](json& j) { j["robots"].erase("mobile"); }), "/robots");
  EXPECT_EQ(errorAt([](json& j) { j["robots"]["crane"]["X_WB"][3] = 0; }), "/robots/crane/X_WB");
  EXPECT_EQ(errorAt([](json& j) { j["robots"]["mobile"]["lower"] = {1}; }), "/robots/mobile/lower");
  EXPECT_EQ(errorAt([](json& j) { j["site"]["part_scale"] = 0; }), "/site/part_scale");
  EXPECT_EQ(errorAt([](json& j) { j["options"] = json::array(); }), "/options");
  EXPECT_EQ(errorAt([](json& j) { j["subgoals"][1]["n_h"] = 0; }), "/subgoals/1/n_h");
  EXPECT_EQ(errorAt([](json& j) { j["subgoals"][1]["bound_used"] = "pose"; }),
            "/subgoals/1/bound_used");
  EXPECT_EQ(errorAt([](json& j) { j["subgoals"][0]["attempts"]["rrt"].erase("calls"); }),
            "/subgoals/0/attempts/rrt");
  EXPECT_EQ(errorAt([](json& j) { j["subgoals"][0]["seconds"]["pose"] = nullptr; }),
            "/subgoals/0/seconds/pose");
  EXPECT_EQ(errorAt([](json& j) { j["trajectory"]["t"] = json::array(); }), "/trajectory/t");
  EXPECT_EQ(errorAt([](json& j) { j["trajectory"]["mobile"].erase(1); }), "/trajectory/mobile");
  EXPECT_EQ(errorAt([](json& j) { j["trajectory"]["mobile"][2].erase(0); }),
            "/trajectory/mobile/2");
  EXPECT_EQ(errorAt([](json& j) { j["trajectory"]["crane"][1][0] = "x"; }),
            "/trajectory/crane/1/0");
  EXPECT_EQ(errorAt([](json& j) { j["grasps"][0]["robot"] = "tractor"; }), "/grasps/0/robot");
  EXPECT_EQ(errorAt([](json& j) { j["grasps"][1]["q_HP"] = {0, 0, 0, 0}; }), "/grasps/1/q_HP");
  EXPECT_EQ(errorAt([](json& j) { j["grasps"][1]["t_end"] = -5; }), "/grasps/1/t_end");
  EXPECT_EQ(errorAt([](json& j) { j["placements"][0]["subgoal"] = -1; }), "/placements/0/subgoal");
  EXPECT_EQ(errorAt([](json& j) { j["unplaced"] = {{{"part", 3}}}; }), "/unplaced/0/part");
  EXPECT_EQ(errorAt([](json& j) {
              j["placements"][1]["insertion"]["direction"] = {0, 0, 2};
            }),
            "/placements/1/insertion/direction");
  EXPECT_EQ(errorAt([](json& j) { j["placements"][1]["insertion"]["t_begin"] = 99; }),
            "/placements/1/insertion/t_begin");
  EXPECT_EQ(errorAt([](json& j) { j["planner_state"]["failures"][0]["retry_at"] = -2; }),
            "/planner_state/failures/0/retry_at");
  EXPECT_EQ(errorAt([](json& j) { j["statistics"].erase("n_h"); }), "/statistics");
  // The domain record is optional (plans written before it still read); when there, its text
  // must have its hash.
  EXPECT_EQ(errorAt([](json& j) { j.erase("domain"); }), "accepted");
  EXPECT_EQ(errorAt([](json& j) { j["domain"]["text"] = "(define (domain e))"; }), "/domain/hash");
  EXPECT_EQ(errorAt([](json& j) { j["domain"]["text"] = 3; }), "/domain/text");
  EXPECT_EQ(errorAt([](json& j) { j["site"]["part_scale"] = 1e-320; }), "/site/part_scale");
}

TEST(PlanIo, UnreadableFilesNameTheFileAndThePlace) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  const std::string path = fmt::format("{}/plan_io_bad_{}.json", dir, ::getpid());
  auto errorOf = [&](const std::string& text) {
    writeFileAtomically(path, text);
    try {
      readPlanFile(path);
      return std::string("accepted");
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      return std::string(e.what());
    }
  };
  EXPECT_NE(errorOf("{\"format\":\n  \"baustelle-plan\",,}").find("line 2, column"),
            std::string::npos);
  // A syntax error says what is wrong; a number beyond a double says where (issue 18).
  EXPECT_NE(errorOf("{\"format\": tru}").find("invalid JSON: syntax error"), std::string::npos);
  EXPECT_EQ(errorOf("{\"version\": 1e999}"),
            path + ": /version: number 1e999 is not a finite double (at line 1, column 13)");
  EXPECT_LT(errorOf("{\"version\": 1" + std::string(100000, '0') + "}").size(), path.size() + 200);
  EXPECT_NE(errorOf(std::string(100000, '[')).find("nested deeper than 128 levels"),
            std::string::npos);
  EXPECT_NE(errorOf("[1, 2]").find("not a JSON object"), std::string::npos);
  std::filesystem::remove(path);
  EXPECT_THROW(readPlanFile(path), InputError);
}

TEST(PlanDesign, FromTheFileBesideThePlanElseRegeneratedAndHashChecked) {
  const Design wall = generateDesign("wall", {{"bricks", 2}, {"courses", 1}}, 3);
  Header h = smallHeader();
  h.design = {wall.name, wall.size(), fnv1a64(designToJson(wall)), std::nullopt, wall.origin};
  EXPECT_EQ(designToJson(loadPlanDesign(h, "x/p.json", "")), designToJson(wall));
  // The file as given is missing but lies beside the plan.
  const auto dir =
      std::filesystem::temp_directory_path() / fmt::format("plan_design_{}", ::getpid());
  std::filesystem::create_directories(dir);
  writeDesign(wall, dir / "wall.json");
  h.design.file = "wall.json";
  h.design.origin.reset();
  EXPECT_EQ(designToJson(loadPlanDesign(h, (dir / "p.json").string(), "")), designToJson(wall));
  // Another design: refused with the hash, unless the hash is not checked.
  const Design other = generateDesign("wall", {{"bricks", 3}, {"courses", 1}}, 3);
  writeDesign(other, dir / "other.json");
  try {
    loadPlanDesign(h, "p.json", (dir / "other.json").string());
    FAIL() << "another design accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "/design/hash");
  }
  EXPECT_EQ(loadPlanDesign(h, "p.json", (dir / "other.json").string(), false).size(), 3);
  // Neither a file nor an origin.
  h.design.file.reset();
  EXPECT_THROW(loadPlanDesign(h, "p.json", ""), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace baustelle::plan
