#pragma once
// A request to stop early, made on one thread and polled on others (a speculative solve whose
// answer is no longer needed, planner/hierarchy.hpp). A flag may have a parent: it counts as
// requested when the parent is, so a stage inside a speculative candidate stops with either.
// Plain pointers to it sit in options structs (nullptr: never stopped), which stay trivially
// copyable.

#include <atomic>

namespace baustelle {

class StopFlag {
 public:
  explicit StopFlag(const StopFlag* parent = nullptr) : parent_(parent) {}
  StopFlag(const StopFlag&) = delete;
  StopFlag& operator=(const StopFlag&) = delete;

  void request() { requested_.store(true, std::memory_order_release); }
  bool requested() const {
    return requested_.load(std::memory_order_acquire) ||
           (parent_ != nullptr && parent_->requested());
  }

 private:
  std::atomic<bool> requested_ = false;
  const StopFlag* parent_;
};

/// Whether stop (nullptr: none) is requested.
inline bool stopRequested(const StopFlag* stop) { return stop != nullptr && stop->requested(); }

}  // namespace baustelle
