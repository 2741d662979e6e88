#pragma once
// What the planner remembers of parts whose bounds failed. A single-part candidate's failure is
// that part's; a longer one's is only recorded for parts with no reason yet (the horizon is then
// shortened and they are tried alone). A failed part goes after all others for a while (4
// subgoals, doubling with every failure), then ranks normally again: tried only at the very end,
// its neighbours would by then have closed in on it, and many failures are a local minimum that
// a changed start avoids. The memory is part of the plan's planner_state, so --resume ranks
// exactly as the uninterrupted run.

#include <limits>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "design/design.hpp"
#include "plan/plan.hpp"

namespace baustelle::planner {

class FailureMemory {
 public:
  static constexpr int kNever = std::numeric_limits<int>::max();
  static constexpr int kFirstTenure = 4;

  explicit FailureMemory(int parts);

  /// A part no robot can reach: it waits for ever.
  void markUnreachable(int part, std::string reason);
  /// The candidate placing `parts` failed at subgoal for reason.
  void recordFailure(std::span<const int> parts, const std::string& reason, int subgoal);

  /// Whether part still waits at subgoal (its candidates go after all others).
  bool waiting(int part, int subgoal) const {
    return failing_[part] != 0 && subgoal < retry_at_[part];
  }
  /// Whether part failed before (its candidates get the retry budgets).
  bool failedBefore(int part) const { return reason_.count(part) > 0; }
  /// Its last reason, or nullptr.
  const std::string* reason(int part) const;
  int tenure(int part) const { return tenure_[part]; }
  int retryAt(int part) const { return retry_at_[part]; }

  /// As the plan records it (parts by id, in design order).
  std::vector<plan::FailureRecord> records(const Design& design) const;
  /// Restores recorded failures (records of parts not in design are ignored).
  void restore(std::span<const plan::FailureRecord> records, const Design& design);

 private:
  std::vector<char> failing_;
  std::vector<int> retry_at_;  ///< subgoal from which a failed part ranks normally again
  std::vector<int> tenure_;    ///< subgoals it waited after its last failure
  std::map<int, std::string> reason_;
};

}  // namespace baustelle::planner
