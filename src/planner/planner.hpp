#pragma once
// The LGP planner (DESIGN.md 2-5): receding horizon over subgoals, each a limited-horizon tree
// search. One subgoal:
//   1. logic: enumerate, breadth-first, the skeletons that place n_h more parts from the current
//      symbolic state (support rule in the domain), within the expansion budget;
//   2. P_stab: rank them by psi; the epsilon rule decides how many (B') are collected;
//   3. geometry: the best candidate through P_pose -> P_seq -> P_full -> (P_RRT + smoothing); on
//      a failure the next candidate (with --stability certify the admissible ones, fewest new
//      props first; the props standing through the subgoal are obstacles in its scene);
//   4. commit the first candidate that passes: its trajectory (re-timed so no joint exceeds its
//      velocity limit), grasps and placements are appended to the plan file's journal
//      (plan/plan_io.hpp: PlanWriter::checkpoint); the finished file is written once, atomically.
// Adaptive horizon: start at n_max; a subgoal that finds nothing retries at n_h - 1; two
// consecutive successes raise n_h by one (up to n_max). At n_h = 1 every supported part is tried
// before the run stops; it then reports the parts left and why (which bound failed for which
// candidate) and keeps the plan of everything placed.
//
// Reproducible: the random numbers of subgoal i, horizon n_h, candidate c come from a generator
// seeded by (seed, i, n_h, c), so a run resumed from its plan file continues exactly as the
// uninterrupted run would.
//
// Threads (options.threads): with two, P_RRT runs beside P_full of the same candidate (its verdict
// used only when P_full fails); each further thread evaluates one more candidate speculatively
// beside the first, in rank order. A candidate's verdicts depend only on its inputs (each
// sufficient bound has its own copy of the random numbers, hierarchy.hpp), the first accepted
// candidate in rank order wins, and the work of the candidates after it is stopped and dropped:
// counts, failure memory and plan are exactly those of one thread. Candidates are certified
// (--stability certify) on the calling thread, in order, and one is evaluated ahead only when it
// needs no certification of its own (CertifiedOrder::ready). The wall-clock safety nets (t_max)
// are the one way the thread count could change a plan: a bound on a loaded core could hit one
// that it would not have hit alone. They are set far above what the counted budgets need
// (options.hpp), and the plan does not say whether one was hit.
//
// The stages are units of their own: candidates.hpp (steps 1-2), hierarchy.hpp (step 3),
// plan_records.hpp (step 4), horizon.hpp, failure_memory.hpp (parts that failed wait) and
// statistics.hpp (the run's table).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "design/design.hpp"
#include "logic/pddl_ast.hpp"
#include "plan/plan.hpp"
#include "planner/options.hpp"
#include "robot/model.hpp"

namespace baustelle::planner {

/// What the planner plans for. Pointers are not owned and must outlive the call.
struct PlanInput {
  const Design* design = nullptr;
  std::string design_file;  ///< as given by the user; "" for a generated design
  const RobotModel* crane = nullptr;
  const RobotModel* mobile = nullptr;
  /// URDF paths relative to the data directory ("robots/crane.urdf") and their text (hashed).
  std::string crane_urdf, mobile_urdf;
  std::string crane_urdf_text, mobile_urdf_text;
  const logic::Domain* domain = nullptr;
  /// The domain's file as given and its text, recorded in the plan (plan::DomainRecord).
  std::string domain_file, domain_text;
};

/// Reported after every subgoal attempt.
struct Progress {
  int placed = 0, total = 0;
  int subgoal = 0;              ///< committed subgoals so far
  int n_h = 1;                  ///< the horizon of the next attempt
  double elapsed = 0, eta = 0;  ///< s (this run; eta from the mean time per part so far)
  std::string message;          ///< what just happened, one line
};
using ProgressCallback = std::function<void(const Progress&)>;
/// Asked before every subgoal and every candidate (every batch of candidates evaluated at once,
/// with threads): true stops the run there. The plan file then
/// holds the last committed subgoal, exactly as after a kill, so `--resume` continues it to the
/// plan of the uninterrupted run (the Python module's Ctrl-C and progress callbacks use it).
using CancelCallback = std::function<bool()>;

struct PlanResult {
  bool complete = false;
  int placed = 0, total = 0;
  int subgoals = 0;
  std::vector<plan::Unplaced> unplaced;  ///< the parts the run could not place, and why
  plan::Statistics statistics;
  double seconds = 0;      ///< this run's wall time
  bool cancelled = false;  ///< stopped by the cancel callback; the file is not rewritten after it
};

/// Plans input with options and seed, making the plan durable at out_path after every committed
/// subgoal (out_path and its journal, plan::PlanWriter::checkpoint) and writing the finished file
/// once at the end. resume: a plan of the same design to continue (options and seed are then taken
/// from it, not from the arguments). Throws InputError for a resume plan of another design, robots,
/// site or domain. The caller checks the resumed plan first (the CLI runs the verifier on it).
/// cancelled (may be empty) can stop the run between subgoals and candidates (CancelCallback).
PlanResult runPlanner(const PlanInput& input, const PlannerOptions& options, std::uint64_t seed,
                      const std::string& out_path, const plan::Plan* resume,
                      const std::string& resume_file, const ProgressCallback& progress,
                      const CancelCallback& cancelled = {});

}  // namespace baustelle::planner
