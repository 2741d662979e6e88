#include "stability/props.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <coin/CbcModel.hpp>
#include <coin/CoinPackedVector.hpp>
#include <coin/OsiClpSolverInterface.hpp>

#include "core/stopwatch.hpp"
#include "geometry/convex.hpp"

namespace baustelle {

namespace {

constexpr double kDownFacing = -0.5;     // a face whose world normal has z <= this faces down
constexpr double kTowardCorner = 0.85;   // site points between the face centroid and a corner
constexpr int kCornersPerFace = 6;       // at most this many corner points per face
constexpr double kMinLength = 0.05;      // m: a part this close to the ground needs no shore
constexpr double kLineTolerance = 1e-6;  // m: a line grazing a part within this is clear
constexpr int kNodeLimit = 20000;        // CBC's branch-and-bound nodes (deterministic)

/// verticalLineHits for one convex polytope at X_WP.
bool lineHitsConvex(const ConvexPolytope& poly, const Pose& X_WP, double x, double y, double top) {
  double lo = 0, hi = top - kLineTolerance;
  for (int f = 0; f < static_cast<int>(poly.faces.size()) && lo < hi; ++f) {
    const Vec3 n = X_WP.linear() * faceNormal(poly, f);
    const Vec3 p = X_WP * poly.vertices[poly.faces[f][0]];
    // Inside the face's half-space shrunk by the tolerance: n . (x, y, z) <= n . p - tolerance.
    const double rest = n.dot(p) - kLineTolerance - n.x() * x - n.y() * y;
    if (std::abs(n.z()) < 1e-12) {
      if (rest < 0) return false;  // the line runs outside this face's plane
    } else if (n.z() > 0) {
      hi = std::min(hi, rest / n.z());
    } else {
      lo = std::max(lo, rest / n.z());
    }
  }
  return hi - lo > kLineTolerance;
}
}  // namespace

bool verticalLineHits(const Part& q, double x, double y, double top) {
  if (!q.pieces) return lineHitsConvex(q.geometry, q.X_WP, x, y, top);
  for (const ConvexPolytope& piece : q.pieces->pieces)
    if (lineHitsConvex(piece, q.X_WP, x, y, top)) return true;
  return false;
}

void validate(const PropOptions& o) {
  const auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument(fmt::format("prop {} must be positive and finite", what));
  };
  positive(o.capacity, "capacity");
  positive(o.max_length, "maximum length");
  positive(o.radius, "radius");
  if (!(o.event_seconds >= 0) || !std::isfinite(o.event_seconds))
    throw std::invalid_argument("prop event seconds must be finite and >= 0");
}

std::vector<PropSite> propSites(const Design& design, const PropOptions& options) {
  validate(options);
  std::vector<Aabb> boxes;
  for (const Part& q : design.parts) boxes.push_back(boundingBox(partHull(q), q.X_WP));
  std::vector<PropSite> out;
  for (int p = 0; p < design.size(); ++p) {
    const Part& part = design.parts[p];
    for (int f = 0; f < static_cast<int>(part.geometry.faces.size()); ++f) {
      const Vec3 n = part.X_WP.linear() * faceNormal(part.geometry, f);
      if (n.z() > kDownFacing) continue;
      const std::vector<int>& face = part.geometry.faces[f];
      const Vec3 c = part.X_WP * faceCentroid(part.geometry, f);
      std::vector<Vec3> points{c};
      const int corners = static_cast<int>(face.size());
      const int used = std::min(corners, kCornersPerFace);
      for (int k = 0; k < used; ++k) {
        const Vec3 v = part.X_WP * part.geometry.vertices[face[k * corners / used]];
        points.push_back(c + kTowardCorner * (v - c));
      }
      for (const Vec3& top : points) {
        if (top.z() < kMinLength || top.z() > options.max_length) continue;
        bool clear = true;
        for (int q = 0; q < design.size() && clear; ++q) {
          const Aabb& b = boxes[q];
          if (top.x() < b.lo.x() || top.x() > b.hi.x() || top.y() < b.lo.y() ||
              top.y() > b.hi.y() || b.lo.z() >= top.z())
            continue;
          clear = !verticalLineHits(design.parts[q], top.x(), top.y(), top.z());
        }
        if (clear) out.push_back({p, top});
      }
    }
  }
  return out;
}

namespace {
/// The warm simplex along the whole chain of states: a barrier solve would leave no basis, and
/// every candidate after it would be solved cold (a second each for a 200-part shell).
EquilibriumOptions chained(EquilibriumOptions o) {
  o.warm_start = true;
  o.barrier_min_rows = std::numeric_limits<int>::max();
  return o;
}
}  // namespace

Shoring::Shoring(const StabilityModel& model, std::vector<PropSite> sites,
                 EquilibriumOptions equilibrium, PropOptions props)
    : model_(model),
      sites_(std::move(sites)),
      equilibrium_(chained(std::move(equilibrium))),
      props_(props),
      solver_(model_, equilibrium_) {
  validate(props_);
  site_begin_.assign(model_.size() + 1, 0);
  for (std::size_t j = 0; j < sites_.size(); ++j) {
    const int p = sites_[j].part;
    if (p < 0 || p >= model_.size() || (j > 0 && p < sites_[j - 1].part))
      throw std::invalid_argument("prop sites must name parts of the design, sorted by part");
    ++site_begin_[p + 1];
  }
  for (int p = 0; p < model_.size(); ++p) site_begin_[p + 1] += site_begin_[p];
}

std::pair<int, int> Shoring::sitesUnder(int p) const {
  return {site_begin_[p], site_begin_[p + 1]};
}

std::vector<PointSupport> Shoring::supportsOf(std::span<const int> props) const {
  std::vector<PointSupport> out;
  for (const int j : props) {
    if (j < 0 || j >= static_cast<int>(sites_.size()))
      throw std::invalid_argument(fmt::format("prop site {} out of range", j));
    out.push_back({j, sites_[j].part, sites_[j].top_W, props_.capacity});
  }
  return out;
}

void Shoring::setBase(std::span<const int> parts, std::span<const int> props) {
  // The planner's bases grow (U, then U plus the chosen candidate): each extends the last.
  const std::vector<int> base = solver_.checkpointParts();
  std::vector<int> sorted(parts.begin(), parts.end());
  std::sort(sorted.begin(), sorted.end());
  if (std::includes(sorted.begin(), sorted.end(), base.begin(), base.end()))
    solver_.restoreCheckpoint();
  else
    solver_.reset();
  solver_.solve(parts, {}, supportsOf(props));
  solver_.saveCheckpoint();
}

EquilibriumResult Shoring::check(std::span<const int> parts, std::span<const int> props) {
  // From the base when it lies inside this state (candidates of one subgoal), else on from
  // wherever the solver is (it rebuilds when it cannot extend).
  const std::vector<int> base = solver_.checkpointParts();
  std::vector<int> sorted(parts.begin(), parts.end());
  std::sort(sorted.begin(), sorted.end());
  if (!base.empty() && std::includes(sorted.begin(), sorted.end(), base.begin(), base.end()))
    solver_.restoreCheckpoint();
  const Stopwatch clock;
  EquilibriumResult r = solver_.solve(parts, {}, supportsOf(props));
  ++counts_.checks;
  counts_.check_seconds += clock.seconds();
  return r;
}

std::optional<NewProps> Shoring::fewestNew(std::span<const int> parts, std::span<const int> props) {
  const EquilibriumResult now = check(parts, props);
  if (now.stands) return NewProps{};
  std::vector<char> standing(sites_.size(), 0);
  for (const int j : props) standing[j] = 1;
  // One prop under a part that falls, the worst first.
  std::vector<int> with(props.begin(), props.end());
  with.push_back(-1);
  for (const PartImbalance& b : now.unbalanced) {
    const auto [first, last] = sitesUnder(b.part);
    for (int j = first; j < last; ++j) {
      if (standing[j]) continue;
      with.back() = j;
      if (check(parts, with).stands) return NewProps{{j}, true};
    }
  }
  std::vector<int> candidates;
  for (const int p : parts) {
    const auto [first, last] = sitesUnder(p);
    for (int j = first; j < last; ++j)
      if (!standing[j]) candidates.push_back(j);
  }
  std::sort(candidates.begin(), candidates.end());
  return solveIntegerProgram(parts, props, candidates);
}

std::optional<NewProps> Shoring::solveIntegerProgram(std::span<const int> parts,
                                                     std::span<const int> props,
                                                     std::span<const int> candidates) {
  if (candidates.empty()) return std::nullopt;
  const Stopwatch clock;
  ++counts_.programs;
  struct Charge {
    ShoringCounts& c;
    const Stopwatch& clock;
    ~Charge() { c.program_seconds += clock.seconds(); }
  } charge{counts_, clock};
  std::vector<int> all(props.begin(), props.end());
  all.insert(all.end(), candidates.begin(), candidates.end());
  const LinearProgram lp =
      equilibriumLp(model_, parts, {}, equilibrium_, supportsOf(std::span<const int>(all)));
  OsiClpSolverInterface si;
  std::vector<double> upper = lp.col_upper, cost(lp.numCols(), 0.0);
  std::vector<int> support_col(sites_.size(), -1);
  for (int c = 0; c < lp.numCols(); ++c) {
    const LpColumn& col = lp.columns[c];
    if (col.isSlack()) upper[c] = 0;  // no help but the props
    if (col.kind == LpColumn::Kind::kSupport) support_col[col.vertex] = c;
  }
  si.loadProblem(lp.numCols(), lp.numRows(), lp.start.data(), lp.index.data(), lp.value.data(),
                 lp.col_lower.data(), upper.data(), cost.data(), lp.row_lower.data(),
                 lp.row_upper.data());
  // y_j with s_j <= (capacity / F0) y_j.
  std::vector<int> y_of;
  for (const int j : candidates) {
    if (support_col[j] < 0) continue;  // under a part that is not in the state
    const int y = si.getNumCols();
    si.addCol(0, nullptr, nullptr, 0.0, 1.0, 1.0);
    si.setInteger(y);
    CoinPackedVector row;
    row.insert(support_col[j], 1.0);
    row.insert(y, -props_.capacity / lp.force_scale);
    si.addRow(row, -si.getInfinity(), 0.0);
    y_of.push_back(j);
  }
  si.setHintParam(OsiDoReducePrint, true, OsiHintTry);
  si.messageHandler()->setLogLevel(0);
  CbcModel cbc(si);
  cbc.setLogLevel(0);
  cbc.messageHandler()->setLogLevel(0);
  cbc.setMaximumNodes(kNodeLimit);
  cbc.setNumberThreads(0);
  cbc.branchAndBound();
  if (cbc.bestSolution() == nullptr) return std::nullopt;
  NewProps out;
  out.proven_minimal = cbc.isProvenOptimal();
  const double* x = cbc.bestSolution();
  for (std::size_t k = 0; k < y_of.size(); ++k)
    if (x[lp.numCols() + static_cast<int>(k)] > 0.5) out.sites.push_back(y_of[k]);
  return out;
}

std::vector<int> Shoring::removable(std::span<const int> parts, std::span<const int> props) {
  std::vector<int> kept(props.begin(), props.end()), out;
  // A standing solution for the props kept: a prop it does not load comes out without an LP
  // (the same forces stand without it), the answer the LP would give.
  // Each try starts from that state (a checkpoint, which the next setBase extends); the LP
  // decides with the prop's force priced as a prop's (EquilibriumSolver::stands).
  EquilibriumResult now = check(parts, kept);
  solver_.saveCheckpoint();
  const auto loaded = [&](int j) {
    if (!now.stands) return true;
    for (const auto& [id, force] : now.support_forces)
      if (id == j) return force > 0;
    return false;
  };
  for (const int j : props) {
    std::vector<int> without;
    for (const int k : kept)
      if (k != j) without.push_back(k);
    if (!loaded(j)) {
      ++counts_.skipped;
    } else {
      solver_.restoreCheckpoint();
      const Stopwatch clock;
      std::optional<EquilibriumResult> r = solver_.standing(parts, {}, supportsOf(without));
      ++counts_.checks;
      counts_.check_seconds += clock.seconds();
      if (!r) continue;
      now = std::move(*r);  // its forces, for the next prop
    }
    kept = std::move(without);
    out.push_back(j);
  }
  return out;
}

}  // namespace baustelle
