#pragma once
// The adaptive horizon of DESIGN.md 5: start at n_max; a subgoal that finds nothing at n_h is
// tried again at n_h - 1; after two consecutive successes n_h grows by one, up to n_max.

#include <algorithm>

namespace baustelle::planner {

class Horizon {
 public:
  /// A run at n_max, or one resumed with its recorded n_h and successes in a row.
  explicit Horizon(int n_max, int n_h = -1, int successes_in_row = 0)
      : n_max_(n_max),
        n_h_(n_h < 1 ? n_max : std::clamp(n_h, 1, n_max)),
        successes_(successes_in_row) {}

  /// The horizon of the next attempt when `remaining` parts are left.
  int next(int remaining) const { return std::min(n_h_, remaining); }

  /// A subgoal succeeded.
  void succeeded() {
    ++successes_;
    if (successes_ >= 2 && n_h_ < n_max_) {
      ++n_h_;
      successes_ = 0;
    }
  }

  /// An attempt at horizon h found nothing. Returns whether a shorter horizon is left to try
  /// (false at h = 1: the run is stuck).
  bool failed(int h) {
    successes_ = 0;
    if (h <= 1) return false;
    n_h_ = h - 1;
    return true;
  }

  int n_h() const { return n_h_; }
  int successesInRow() const { return successes_; }

 private:
  int n_max_;
  int n_h_;
  int successes_;
};

}  // namespace baustelle::planner
