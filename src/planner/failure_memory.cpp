#include "planner/failure_memory.hpp"

namespace baustelle::planner {

FailureMemory::FailureMemory(int parts)
    : failing_(static_cast<std::size_t>(parts), 0),
      retry_at_(static_cast<std::size_t>(parts), 0),
      tenure_(static_cast<std::size_t>(parts), 0) {}

void FailureMemory::markUnreachable(int part, std::string reason) {
  failing_[part] = 1;
  retry_at_[part] = kNever;
  reason_[part] = std::move(reason);
}

void FailureMemory::recordFailure(std::span<const int> parts, const std::string& reason,
                                  int subgoal) {
  for (const int p : parts) {
    if (parts.size() == 1) {
      failing_[p] = 1;
      tenure_[p] = tenure_[p] == 0 ? kFirstTenure : 2 * tenure_[p];
      if (retry_at_[p] != kNever) retry_at_[p] = subgoal + tenure_[p];
      reason_[p] = reason;
    } else if (!reason_.count(p)) {
      reason_[p] = reason;
    }
  }
}

const std::string* FailureMemory::reason(int part) const {
  const auto it = reason_.find(part);
  return it == reason_.end() ? nullptr : &it->second;
}

std::vector<plan::FailureRecord> FailureMemory::records(const Design& design) const {
  std::vector<plan::FailureRecord> out;
  for (const auto& [p, reason] : reason_)
    out.push_back({design.parts[p].id, reason, failing_[p] != 0,
                   retry_at_[p] == kNever ? -1 : retry_at_[p], tenure_[p]});
  return out;
}

void FailureMemory::restore(std::span<const plan::FailureRecord> records, const Design& design) {
  for (const plan::FailureRecord& f : records) {
    const int p = design.indexOf(f.part);
    if (p < 0) continue;
    reason_[p] = f.reason;
    failing_[p] = f.failing ? 1 : 0;
    retry_at_[p] = f.retry_at < 0 ? kNever : f.retry_at;
    tenure_[p] = f.tenure;
  }
}

}  // namespace baustelle::planner
