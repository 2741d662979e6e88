#pragma once
// The one reader and the one writer of plan files (docs/plan-format.md).
//
// The text is compact JSON with the top-level keys in the schema's order (format, version,
// complete, design, robots, site, options, seed, subgoals, trajectory, grasps, placements,
// unplaced, planner_state, statistics) and every nested object's keys sorted. Writing a plan
// that was read gives the same text: numbers are written in their shortest round-trip form.
//
// A run's plan file is a journal while the run goes on (docs/plan-format.md, "The journal"):
// PLAN is a complete plan (a snapshot), and PLAN.journal beside it holds, one record a line, the
// subgoals committed since. PlanWriter::checkpoint appends a record after every subgoal and
// rewrites the snapshot only now and then (kMaxJournalSubgoals), so a run writes its plan's bytes
// a few times, not once per subgoal; PlanWriter::write writes the finished file once and removes
// the journal. readPlanFile reads both, so every command is given PLAN alone. PlanWriter keeps
// each record serialised once, when it is appended, so a snapshot costs the file's length, not
// its re-serialisation, and a record costs its own.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "plan/plan.hpp"

namespace baustelle::plan {

/// Validates a parsed document: a version-1 plan with every key of the schema, each of its type,
/// numbers finite (and integers where the schema says so), the trajectory's arrays of equal
/// length with one value per joint, quaternions of unit length, grasps' robots "crane" or
/// "mobile", "bound_used" "full" or "rrt". Throws InputError(file, JSON pointer, problem) at the
/// first problem. Cross-references (part ids against a design, sample times) are not its
/// business: the verifier checks those.
Plan fromJson(const nlohmann::json& doc, const std::string& file);

/// Reads and validates the plan file at path; InputError when it cannot be read, is not JSON (the
/// message names the line and column) or not a plan (fromJson). When path's journal is beside it
/// (a run still going, or killed), the plan is the snapshot with the journal's records appended:
/// a last record cut short (by a kill while it was written) is dropped with a warning, a journal
/// of another version of the snapshot (a run stopped between writing the two) is ignored with a
/// warning, and any other damage is an InputError naming the journal's line.
Plan readPlanFile(const std::string& path);

/// The journal beside the plan file at plan_path: plan_path + ".journal".
std::string journalPath(const std::string& plan_path);

/// A journal holds at most this many subgoals, and at most as many as its snapshot: the snapshot
/// is rewritten when a checkpoint would exceed either. A run of n subgoals thus writes about
/// n / kMaxJournalSubgoals + log2(kMaxJournalSubgoals) snapshots, and a reader replays at most
/// kMaxJournalSubgoals records.
inline constexpr int kMaxJournalSubgoals = 32;

/// The file's text (file comment), ending with a newline.
std::string toText(const Plan& plan);
/// toText parsed: for tools and tests that edit a plan as JSON.
nlohmann::json toJson(const Plan& plan);
/// One entry of the file's "props" (docs/plan-format.md), for the files that quote it.
nlohmann::json toJson(const PropRecord& prop);
/// Writes toText(plan) to path atomically.
void writePlanFile(const Plan& plan, const std::string& path);

/// A plan's start: the header and the first trajectory sample (t = 0) of a run.
Plan startPlan(Header header, const Eigen::VectorXd& q_crane, const Eigen::VectorXd& q_mobile);

/// One committed subgoal: its record and its share of the trajectory, grasps and placements.
/// The samples exclude the subgoal's first one (the previous subgoal's last).
struct SubgoalBlock {
  Subgoal subgoal;
  Trajectory samples;
  std::vector<Grasp> grasps;
  std::vector<Placement> placements;
};

/// The plan of a run being written (file comment).
class PlanWriter {
 public:
  /// Starts from plan (startPlan's, or one read for --resume); it must have a trajectory sample.
  explicit PlanWriter(Plan plan);

  /// Appends a committed subgoal. Throws std::invalid_argument (a planner bug) when its samples
  /// are of unequal length or their times do not increase past the plan's last.
  void append(SubgoalBlock block);

  const Plan& plan() const { return plan_; }
  /// The run's status, written with the next text() or write().
  Status& status() { return plan_.status; }
  /// The props so far, written whole with the next text() or write() (a prop's removal is
  /// recorded subgoals after it was installed).
  std::vector<PropRecord>& props() { return plan_.props; }

  std::string text() const;
  /// Writes text() to path atomically and removes path's journal: the finished plan file.
  void write(const std::string& path) const;
  /// Makes what was appended since the last checkpoint, and the status and props as they are
  /// now, durable at path (file comment): as one record appended to path's journal, or, at this
  /// writer's first checkpoint and when the journal is full (kMaxJournalSubgoals), as a new
  /// snapshot written atomically to path and an empty journal. After a kill at any moment,
  /// readPlanFile(path) is the plan of the checkpoint that was being made or of the one before.
  void checkpoint(const std::string& path);

 private:
  /// The serialised array elements, comma-separated, of the file's growing arrays.
  enum Chunk { kSubgoals, kTimes, kCraneQ, kMobileQ, kGrasps, kPlacements, kNumChunks };
  using Ends = std::array<std::size_t, kNumChunks>;

  /// Appends the serialised samples and records to the chunks.
  void serialise(const Trajectory& samples, const std::vector<Grasp>& grasps,
                 const std::vector<Placement>& placements);
  /// The document of the chunks' elements after from (all of them: {}) and the status and
  /// props; with the header, the plan file's text, without, a journal record.
  std::string compose(const Ends& from, bool with_header) const;
  Ends ends() const;
  void writeSnapshot(const std::string& path);

  Plan plan_;
  std::string header_;  ///< design .. seed, serialised once
  std::array<std::string, kNumChunks> chunks_;
  Ends checkpointed_{};         ///< the chunks' lengths at the last checkpoint
  int snapshot_subgoals_ = -1;  ///< subgoals in the last snapshot; -1: none written yet
};

}  // namespace baustelle::plan
