#pragma once
// Temporary props (DESIGN.md 6; issue 14): vertical shores from the ground to a point on the
// underside of a part, compression only, each up to a capacity. A state that does not stand
// on its interfaces may stand on props; `Shoring` answers the three questions a certified plan
// asks of every state: does it stand with these props, which fewest props must be added so
// that it does, and which props can come out now.
//
// Prop sites: on every face of a part that faces down (world normal z <= -cos 60 deg), its
// centroid and points 85% of the way from it to (up to six of) its corners, where the vertical
// line from the point to the ground z = 0 passes through no part of the design (so a prop is
// never in the way of a part placed while it stands) and is at most max_length long. The prop
// pushes straight up: on an inclined underside its head is taken to be shaped to the face.
//
// The fewest props: 0 when the state stands with the props present; else one, when a single
// site under a part the LP names as falling suffices (an LP each, warm-started); else the
// integer program
//     min sum_j y_j   s.t. the equilibrium rows of equilibrium.hpp without slack,
//                          0 <= s_j <= capacity y_j,  y_j in {0, 1},
// over the sites under the present parts, solved by COIN-OR CBC (deterministic: one thread, a
// node limit instead of a time limit).

#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "design/design.hpp"
#include "stability/equilibrium.hpp"

namespace baustelle {

struct PropOptions {
  /// N per prop: an adjustable steel shore of about 2 t working load (EN 1065 class D at
  /// 3-4 m extension carries 20-30 kN).
  double capacity = 20e3;
  double max_length = 12;  ///< m: the longest shore the crew has
  double radius = 0.05;    ///< m: the shore's collision cylinder
  /// s the crew needs to install or remove one prop (between subgoals).
  double event_seconds = 600;
};

/// Throws std::invalid_argument naming the bad option.
void validate(const PropOptions& options);

/// Where a prop can stand: under `part`, its head at top_W, its foot at (top_W.x, top_W.y, 0).
struct PropSite {
  int part = 0;
  Vec3 top_W = Vec3::Zero();
  double length() const { return top_W.z(); }
};

/// Whether the vertical segment {(x, y, z) : 0 <= z <= top} passes through the part's interior
/// (its convex polytope at its target) for more than a micrometre: a prop standing there would.
bool verticalLineHits(const Part& part, double x, double y, double top);

/// Every prop site of the design (file comment), by part, then face, then point.
std::vector<PropSite> propSites(const Design& design, const PropOptions& options = {});

/// The fewest props to add (PropSite indices, ascending), and whether the count is proven
/// minimal (false only when CBC stopped at its node limit with a solution).
struct NewProps {
  std::vector<int> sites;
  bool proven_minimal = true;
};

/// What a Shoring has done (for the run's log and the benchmarks).
struct ShoringCounts {
  long long checks = 0;    ///< equilibrium LPs (setBase, check, the single-prop tries)
  long long programs = 0;  ///< integer programs
  /// removal tries answered without an LP: the standing solution did not load the prop
  long long skipped = 0;
  double check_seconds = 0, program_seconds = 0;
};

/// The stability of states with props, on one solver (warm-started between states that share
/// a base: setBase). Not thread-safe.
class Shoring {
 public:
  Shoring(const StabilityModel& model, std::vector<PropSite> sites,
          EquilibriumOptions equilibrium = {}, PropOptions props = {});

  /// The state the next queries build on (the placed parts and the props standing): solved
  /// once and remembered, so each candidate's state warm-starts from it.
  void setBase(std::span<const int> parts, std::span<const int> props);
  /// Equilibrium of `parts` (all free) standing on the props (site indices) as well.
  EquilibriumResult check(std::span<const int> parts, std::span<const int> props);
  /// The fewest sites to add to `props` so that `parts` stands (file comment); nullopt when no
  /// set of the sites under the present parts makes it stand.
  std::optional<NewProps> fewestNew(std::span<const int> parts, std::span<const int> props);
  /// The props (of `props`, tried in their order) that can come out one after another with
  /// `parts` still standing on the rest.
  std::vector<int> removable(std::span<const int> parts, std::span<const int> props);

  const std::vector<PropSite>& sites() const { return sites_; }
  const PropOptions& propOptions() const { return props_; }
  const ShoringCounts& counts() const { return counts_; }
  /// The site indices under part p: [first, last). (Not a std::ranges::iota_view: clang 14
  /// cannot use libstdc++ 12's.)
  std::pair<int, int> sitesUnder(int p) const;

 private:
  std::vector<PointSupport> supportsOf(std::span<const int> props) const;
  std::optional<NewProps> solveIntegerProgram(std::span<const int> parts,
                                              std::span<const int> props,
                                              std::span<const int> candidates);

  const StabilityModel& model_;
  std::vector<PropSite> sites_;
  std::vector<int> site_begin_;  ///< sites of part p: [site_begin_[p], site_begin_[p + 1])
  EquilibriumOptions equilibrium_;
  PropOptions props_;
  EquilibriumSolver solver_;
  ShoringCounts counts_;
};

}  // namespace baustelle
