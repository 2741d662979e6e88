#pragma once
// The plan file being written (docs/plan-format.md): a header fixed at the start of a run, then
// one record per committed subgoal. The file is rewritten atomically after every commit; each
// record is serialised once when it is appended and the document is assembled from those
// pieces, so rewriting the whole pavilion's plan after every subgoal stays linear in its size
// per write (no re-serialisation of earlier subgoals).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace baustelle::planner {

/// What a plan says before its first subgoal: docs/plan-format.md's design, robots, site,
/// options, seed, and the first trajectory sample (t = 0, the start configurations).
struct PlanHeader {
  nlohmann::json design, robots, site, options;
  std::uint64_t seed = 0;
  int parts_total = 0;
  Eigen::VectorXd q_crane_start, q_mobile_start;
};

/// One committed subgoal: its "subgoals" entry and its share of the trajectory, grasps and
/// placements. Samples exclude the subgoal's first one (the previous subgoal's last).
struct SubgoalRecord {
  nlohmann::json meta;
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q_crane, q_mobile;
  nlohmann::json grasps = nlohmann::json::array();
  nlohmann::json placements = nlohmann::json::array();
};

/// The run's final or current status: the keys after the subgoals.
struct PlanStatus {
  bool complete = false;
  nlohmann::json unplaced = nlohmann::json::array();
  nlohmann::json planner_state = nlohmann::json::object();
  nlohmann::json statistics = nlohmann::json::object();
};

class PlanDocument {
 public:
  explicit PlanDocument(PlanHeader header);

  /// Rebuilds the document of a plan file (for --resume): header and committed subgoals.
  /// Throws InputError(file, JSON path, problem) when it is not a version-1 plan.
  static PlanDocument fromJson(const nlohmann::json& plan, const std::string& file);

  void append(const SubgoalRecord& record);

  /// The whole file's text.
  std::string text(const PlanStatus& status) const;
  /// Writes text(status) to path atomically (a temporary file beside it, then rename).
  void write(const std::string& path, const PlanStatus& status) const;

  const PlanHeader& header() const { return header_; }
  int numSubgoals() const { return static_cast<int>(subgoal_meta_.size()); }
  const std::vector<nlohmann::json>& subgoals() const { return subgoal_meta_; }
  /// The last trajectory sample: time and configurations.
  double lastTime() const { return last_t_; }
  const Eigen::VectorXd& lastCrane() const { return last_crane_; }
  const Eigen::VectorXd& lastMobile() const { return last_mobile_; }
  /// Part ids placed so far, in order.
  const std::vector<std::string>& placedIds() const { return placed_ids_; }

 private:
  PlanHeader header_;
  std::vector<nlohmann::json> subgoal_meta_;
  // Serialised array elements, each chunk starting with a comma except the very first.
  std::string subgoals_, t_, crane_, mobile_, grasps_, placements_;
  double last_t_ = 0;
  Eigen::VectorXd last_crane_, last_mobile_;
  std::vector<std::string> placed_ids_;
};

}  // namespace baustelle::planner
