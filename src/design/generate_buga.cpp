// The BUGA-like segmented shell (DESIGN.md section 8): a tangent-plane envelope of the height field
// f(x, y) = H (1 - beta q - (1 - beta) q^2), q = (x/a)^2 + (y/b)^2, cut by three vertical arch
// planes, thickened into convex cassettes whose side faces are shared exactly.
//
// Construction:
//  1. N seeds uniform in the footprint {q <= 1, n_k . x <= d_k}; T_i is the tangent plane of f at
//     seed i. f is concave, so T_i >= f and the envelope min_j T_j is a concave piecewise-linear
//     surface over the plan.
//  2. Cell i = {x : T_i(x) <= T_j(x) for all j, T_i(x) >= 0, n_k . x <= d_k}: an intersection of
//     half-planes (T_i - T_j is affine), hence a convex polygon. Clipped against the
//     clip_neighbours nearest seeds, then checked against all seeds.
//  3. Lloyd: seeds move to their cell centroids, lloyd_iterations times, N fixed.
//  4. Lifting cell i onto T_i gives a planar face; adjacent lifted cells share their edge exactly
//     (it lies on T_i = T_j).
//  5. Thickening: with d_i(X) the signed distance of X above plane T_i, the regions
//     R_i = {X : d_i(X) >= d_j(X) for all j} partition space (d_i - d_j is affine), and R_i meets
//     the envelope exactly in the lifted cell i. Cassette i = R_i ∩ {|d_i| <= t/2} ∩ {z >= 0} ∩
//     cuts: a convex polytope (half-space intersection), its side faces lie on the bisector planes
//     d_i = d_j through the shared edges, and neighbouring cassettes tile the thick shell without
//     gaps or overlaps. Cassettes whose lower corners would dip below the ground are cut by z = 0
//     and stand on it. Each vertex is recomputed from the sorted set of planes it lies on
//     (e.g. the three offset planes of cells i < j < k), so cassettes sharing a corner hold
//     bit-identical coordinates and shared faces coincide exactly.

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <fmt/format.h>

#include "core/error.hpp"
#include "design/generate_detail.hpp"

namespace baustelle::generate_detail {

namespace {

using Vec2 = Eigen::Vector2d;

constexpr int kGroundLabel = -1;
constexpr int kBoxLabel = -100;
int cutLabel(int k) { return -2 - k; }
int cutIndex(int label) { return -2 - label; }

/// The shell's height field and its plan domain.
struct Shell {
  double a, b, H, beta;
  std::array<Vec2, 3> cut_normal;
  std::array<double, 3> cut_distance;

  double q(const Vec2& p) const { return (p.x() / a) * (p.x() / a) + (p.y() / b) * (p.y() / b); }
  double f(const Vec2& p) const {
    const double s = q(p);
    return H * (1 - beta * s - (1 - beta) * s * s);
  }
  Vec2 grad(const Vec2& p) const {
    const double dfdq = -H * (beta + 2 * (1 - beta) * q(p));
    return dfdq * Vec2(2 * p.x() / (a * a), 2 * p.y() / (b * b));
  }
  bool insideCuts(const Vec2& p) const {
    for (int k = 0; k < 3; ++k) {
      if (cut_normal[k].dot(p) > cut_distance[k]) return false;
    }
    return true;
  }
};

/// Tangent plane z = g . x + c of f at a seed.
struct Tangent {
  Vec2 g;
  double c;
  double at(const Vec2& p) const { return g.dot(p) + c; }
};

/// A convex plan polygon, counter-clockwise; label[k] names the constraint of edge k -> k+1.
struct Cell {
  std::vector<Vec2> points;
  std::vector<int> labels;
};

/// Keeps the part of cell where w . x <= r; the new edge gets label.
void clip(Cell& cell, const Vec2& w, double r, int label) {
  const size_t n = cell.points.size();
  if (n == 0) return;
  Cell out;
  out.points.reserve(n + 1);
  out.labels.reserve(n + 1);
  for (size_t k = 0; k < n; ++k) {
    const Vec2& p = cell.points[k];
    const Vec2& q = cell.points[(k + 1) % n];
    const double gp = w.dot(p) - r, gq = w.dot(q) - r;
    const bool in_p = gp <= 0, in_q = gq <= 0;
    if (in_p) {
      out.points.push_back(p);
      out.labels.push_back(cell.labels[k]);
    }
    if (in_p != in_q) {
      out.points.push_back(p + (gp / (gp - gq)) * (q - p));
      out.labels.push_back(in_p ? label : cell.labels[k]);
    }
  }
  cell = std::move(out);
}

double polygonArea(const std::vector<Vec2>& pts) {
  double s = 0;
  for (size_t k = 0; k < pts.size(); ++k) {
    const Vec2& p = pts[k];
    const Vec2& q = pts[(k + 1) % pts.size()];
    s += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * s;
}

Vec2 polygonCentroid(const std::vector<Vec2>& pts) {
  double s = 0;
  Vec2 c = Vec2::Zero();
  for (size_t k = 0; k < pts.size(); ++k) {
    const Vec2& p = pts[k];
    const Vec2& q = pts[(k + 1) % pts.size()];
    const double w = p.x() * q.y() - p.y() * q.x();
    s += w;
    c += w * (p + q);
  }
  return c / (3 * s);
}

constexpr int kTopLabel = -20;
constexpr int kBottomLabel = -21;
constexpr int kBox3Label = -30;

/// A convex polytope under construction by half-space clipping. Every vertex records the labels
/// of the planes it lies on (sorted); every face the label of its plane.
struct ClipPolytope {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> on;  ///< plane labels through each vertex, sorted
  std::vector<int> face_label;
  std::vector<std::vector<int>> faces;  ///< counter-clockwise about the outward normal
};

void addLabel(std::vector<int>& set, int label) {
  auto it = std::lower_bound(set.begin(), set.end(), label);
  if (it == set.end() || *it != label) set.insert(it, label);
}

ClipPolytope boxClipPolytope(const Vec3& lo, const Vec3& hi) {
  ClipPolytope poly;
  for (int k = 0; k < 8; ++k) {
    poly.points.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(),
                             k & 4 ? hi.z() : lo.z());
  }
  // Faces -x, +x, -y, +y, -z, +z, counter-clockwise from outside.
  poly.faces = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  poly.on.assign(8, {});
  for (int f = 0; f < 6; ++f) {
    poly.face_label.push_back(kBox3Label - f);
    for (int v : poly.faces[f]) addLabel(poly.on[v], kBox3Label - f);
  }
  return poly;
}

/// Keeps the part of poly where w . x <= r; the cut face gets label. Vertices within eps of the
/// plane count as on it (no sliver edges).
void clip(ClipPolytope& poly, const Vec3& w, double r, int label, double eps) {
  const int n = static_cast<int>(poly.points.size());
  std::vector<double> s(n);
  std::vector<int> side(n);  // -1 in, 0 on, +1 out
  bool any_out = false, any_in = false;
  for (int v = 0; v < n; ++v) {
    s[v] = w.dot(poly.points[v]) - r;
    side[v] = s[v] > eps ? 1 : (s[v] < -eps ? -1 : 0);
    any_out = any_out || side[v] > 0;
    any_in = any_in || side[v] < 0;
  }
  if (!any_out) {
    for (int v = 0; v < n; ++v) {
      if (side[v] == 0) addLabel(poly.on[v], label);
    }
    return;
  }
  if (!any_in) {
    poly = ClipPolytope{};
    return;
  }
  std::vector<std::pair<std::pair<int, int>, int>> edge_points;  // (u, v) -> new vertex
  auto crossing = [&](int u, int v) {
    const std::pair<int, int> key(std::min(u, v), std::max(u, v));
    for (const auto& [k, idx] : edge_points) {
      if (k == key) return idx;
    }
    const int a = key.first, b = key.second;  // same arithmetic whichever face asks
    const Vec3 x = poly.points[a] + (s[a] / (s[a] - s[b])) * (poly.points[b] - poly.points[a]);
    std::vector<int> labels;
    std::set_intersection(poly.on[a].begin(), poly.on[a].end(), poly.on[b].begin(),
                          poly.on[b].end(), std::back_inserter(labels));
    addLabel(labels, label);
    poly.points.push_back(x);
    poly.on.push_back(std::move(labels));
    side.push_back(0);
    const int idx = static_cast<int>(poly.points.size()) - 1;
    edge_points.emplace_back(key, idx);
    return idx;
  };
  std::vector<std::vector<int>> faces;
  std::vector<int> labels;
  for (size_t f = 0; f < poly.faces.size(); ++f) {
    const std::vector<int>& loop = poly.faces[f];
    std::vector<int> out;
    for (size_t k = 0; k < loop.size(); ++k) {
      const int u = loop[k], v = loop[(k + 1) % loop.size()];
      if (side[u] <= 0) out.push_back(u);
      if (side[u] * side[v] < 0) out.push_back(crossing(u, v));
    }
    if (out.size() >= 3) {
      faces.push_back(std::move(out));
      labels.push_back(poly.face_label[f]);
    }
  }
  // The cap: every vertex on the plane, ordered counter-clockwise about w.
  std::vector<int> cap;
  for (int v = 0; v < static_cast<int>(poly.points.size()); ++v) {
    if (side[v] == 0) {
      addLabel(poly.on[v], label);
      cap.push_back(v);
    }
  }
  if (cap.size() >= 3) {
    Vec3 c = Vec3::Zero();
    for (int v : cap) c += poly.points[v];
    c /= static_cast<double>(cap.size());
    const Vec3 u = w.unitOrthogonal();
    const Vec3 t = w.normalized().cross(u);
    std::vector<double> angle(poly.points.size());
    for (int v : cap)
      angle[v] = std::atan2((poly.points[v] - c).dot(t), (poly.points[v] - c).dot(u));
    std::sort(cap.begin(), cap.end(), [&](int p, int q) { return angle[p] < angle[q]; });
    faces.push_back(std::move(cap));
    labels.push_back(label);
  }
  // Drop the vertices that were cut away.
  std::vector<int> remap(poly.points.size(), -1);
  ClipPolytope out;
  for (auto& face : faces) {
    for (int& v : face) {
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(out.points.size());
        out.points.push_back(poly.points[v]);
        out.on.push_back(poly.on[v]);
      }
      v = remap[v];
    }
  }
  out.faces = std::move(faces);
  out.face_label = std::move(labels);
  poly = std::move(out);
}

/// For every seed the k nearest seeds (itself included), via a uniform bucket grid:
/// after scanning the rings of buckets up to r around a seed, every unscanned seed is at least
/// r bucket widths away.
std::vector<std::vector<int>> nearestSeeds(const std::vector<Vec2>& seeds, int k) {
  const int n = static_cast<int>(seeds.size());
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec2& p : seeds) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec2 size = (hi - lo).cwiseMax(1e-9);
  const double h = std::max(std::sqrt(size.x() * size.y() / n), 1e-9 + 1e-3 * size.maxCoeff());
  const int nx = std::max(1, static_cast<int>(size.x() / h) + 1);
  const int ny = std::max(1, static_cast<int>(size.y() / h) + 1);
  auto bucketOf = [&](const Vec2& p) {
    return Eigen::Vector2i(std::clamp(static_cast<int>((p.x() - lo.x()) / h), 0, nx - 1),
                           std::clamp(static_cast<int>((p.y() - lo.y()) / h), 0, ny - 1));
  };
  std::vector<std::vector<int>> buckets(nx * ny);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2i b = bucketOf(seeds[i]);
    buckets[b.y() * nx + b.x()].push_back(i);
  }
  std::vector<std::vector<int>> nearest(n);
  std::vector<std::pair<double, int>> found;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2i c = bucketOf(seeds[i]);
    found.clear();
    for (int r = 0;; ++r) {
      for (int y = c.y() - r; y <= c.y() + r; ++y) {
        for (int x = c.x() - r; x <= c.x() + r; ++x) {
          if (x < 0 || y < 0 || x >= nx || y >= ny) continue;
          if (std::max(std::abs(x - c.x()), std::abs(y - c.y())) != r) continue;  // ring only
          for (int j : buckets[y * nx + x])
            found.emplace_back((seeds[j] - seeds[i]).squaredNorm(), j);
        }
      }
      const bool all_seen = r >= std::max(nx, ny);
      if (static_cast<int>(found.size()) >= k || all_seen) {
        std::nth_element(found.begin(), found.begin() + (std::min<size_t>(k, found.size()) - 1),
                         found.end());
        const double kth = found[std::min<size_t>(k, found.size()) - 1].first;
        if (all_seen || kth <= (r * h) * (r * h)) break;
      }
    }
    // The k nearest in any (deterministic) order: the cell does not depend on the clip order.
    if (static_cast<int>(found.size()) > k)
      std::nth_element(found.begin(), found.begin() + k, found.end());
    for (int m = 0; m < k && m < static_cast<int>(found.size()); ++m)
      nearest[i].push_back(found[m].second);
  }
  return nearest;
}

class BugaBuilder {
 public:
  BugaBuilder(const Shell& shell, double thickness, int clip_neighbours)
      : shell_(shell), half_t_(0.5 * thickness), clip_neighbours_(clip_neighbours) {
    const double m = std::max(shell.a, shell.b);
    box_ = {Vec2(-shell.a - m, -shell.b - m), Vec2(shell.a + m, -shell.b - m),
            Vec2(shell.a + m, shell.b + m), Vec2(-shell.a - m, shell.b + m)};
  }

  void setSeeds(std::vector<Vec2> seeds) {
    seeds_ = std::move(seeds);
    const int n = static_cast<int>(seeds_.size());
    tangents_.resize(n);
    normals_.resize(n);
    heights_.resize(n);
    for (int i = 0; i < n; ++i) {
      const Vec2 g = shell_.grad(seeds_[i]);
      tangents_[i] = {g, shell_.f(seeds_[i]) - g.dot(seeds_[i])};
      // z = g . x + c  <=>  (-g, 1) . X = c; normalised so d_i(X) = n_i . X - h_i is a distance.
      const Vec3 m(-g.x(), -g.y(), 1.0);
      normals_[i] = m / m.norm();
      heights_[i] = tangents_[i].c / m.norm();
    }
    nearest_ = nearestSeeds(seeds_, std::min(clip_neighbours_ + 1, n));
  }
  const std::vector<Vec2>& seeds() const { return seeds_; }
  const Vec3& normal(int i) const { return normals_[i]; }
  int size() const { return static_cast<int>(seeds_.size()); }

  /// The plan cell of seed i, clipped against its nearest seeds.
  Cell planCell(int i) const { return planCellAgainst(i, nearest_[i]); }

  /// The plan cell of seed i, verified against every seed.
  Cell verifiedPlanCell(int i) const {
    Cell cell = planCell(i);
    if (!planCellValid(i, cell)) cell = planCellAgainst(i, allSeeds());
    return cell;
  }

  /// Cassette i as a half-space intersection, with the plane labels of every vertex.
  ClipPolytope cassette(int i) const {
    ClipPolytope poly = cassetteAgainst(i, nearest_[i]);
    if (!cassetteValid(i, poly)) poly = cassetteAgainst(i, allSeeds());
    return poly;
  }

  /// The vertex on the planes named by the labels (of cassette i), computed from a canonical
  /// equation order so that every cassette sharing the vertex gets the same bits.
  Vec3 canonicalVertex(int i, const std::vector<int>& labels) const {
    std::vector<int> cells = {i};
    double offset = 0;
    bool has_offset = false;
    std::vector<Eigen::RowVector3d> rows;
    std::vector<double> rhs;
    for (int label : labels) {
      if (label >= 0) {
        cells.push_back(label);
      } else if (label == kTopLabel || label == kBottomLabel) {
        has_offset = true;
        offset = label == kTopLabel ? half_t_ : -half_t_;
      } else if (label == kGroundLabel) {
        rows.push_back(Vec3::UnitZ().transpose());
        rhs.push_back(0);
      } else if (label <= -2 && label >= -4) {
        const int k = cutIndex(label);
        rows.push_back(Vec3(shell_.cut_normal[k].x(), shell_.cut_normal[k].y(), 0).transpose());
        rhs.push_back(shell_.cut_distance[k]);
      }
    }
    std::sort(cells.begin(), cells.end());
    const int c0 = cells.front();
    if (has_offset) {
      rows.push_back(normals_[c0].transpose());
      rhs.push_back(heights_[c0] + offset);
    }
    for (size_t m = 1; m < cells.size(); ++m) {
      rows.push_back((normals_[c0] - normals_[cells[m]]).transpose());
      rhs.push_back(heights_[c0] - heights_[cells[m]]);
    }
    // The first three independent equations (more only at degenerate, four-fold corners).
    Eigen::Matrix3d A;
    Vec3 b;
    int used = 0;
    for (size_t m = 0; m < rows.size() && used < 3; ++m) {
      A.row(used) = rows[m];
      b[used] = rhs[m];
      if (A.topRows(used + 1).fullPivLu().rank() == used + 1) ++used;
    }
    if (used < 3) return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    Vec3 x = A.fullPivLu().solve(b);
    if (std::binary_search(labels.begin(), labels.end(), kGroundLabel)) x.z() = 0;
    return x;
  }

 private:
  std::vector<int> allSeeds() const {
    std::vector<int> all(seeds_.size());
    std::iota(all.begin(), all.end(), 0);
    return all;
  }

  Cell planCellAgainst(int i, std::span<const int> others) const {
    Cell cell;
    cell.points.assign(box_.begin(), box_.end());
    cell.labels.assign(4, kBoxLabel);
    const Tangent& Ti = tangents_[i];
    clip(cell, -Ti.g, Ti.c, kGroundLabel);  // T_i >= 0
    for (int k = 0; k < 3; ++k)
      clip(cell, shell_.cut_normal[k], shell_.cut_distance[k], cutLabel(k));
    for (int j : others) {
      if (j == i) continue;
      const Tangent& Tj = tangents_[j];
      clip(cell, Ti.g - Tj.g, Tj.c - Ti.c, j);  // T_i <= T_j
    }
    return cell;
  }

  bool planCellValid(int i, const Cell& cell) const {
    const double tol = 1e-9 * shell_.H;
    for (const Vec2& p : cell.points) {
      const double ti = tangents_[i].at(p);
      for (const Tangent& Tj : tangents_) {
        if (Tj.at(p) < ti - tol) return false;
      }
    }
    return true;
  }

  ClipPolytope cassetteAgainst(int i, std::span<const int> others) const {
    const Cell plan = planCellAgainst(i, others);
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec2& p : plan.points) {
      lo.head<2>() = lo.head<2>().cwiseMin(p);
      hi.head<2>() = hi.head<2>().cwiseMax(p);
    }
    const double margin = 4 * half_t_ + 1.0;
    lo -= Vec3(margin, margin, 0);
    hi += Vec3(margin, margin, 0);
    lo.z() = -margin;
    hi.z() = shell_.H + 2 * margin;
    ClipPolytope poly = boxClipPolytope(lo, hi);
    const double eps = 1e-11 * (1 + std::max(shell_.a, shell_.b));
    const Vec3& ni = normals_[i];
    clip(poly, ni, heights_[i] + half_t_, kTopLabel, eps);
    clip(poly, -ni, -(heights_[i] - half_t_), kBottomLabel, eps);
    clip(poly, -Vec3::UnitZ(), 0, kGroundLabel, eps);
    for (int k = 0; k < 3; ++k) {
      clip(poly, Vec3(shell_.cut_normal[k].x(), shell_.cut_normal[k].y(), 0),
           shell_.cut_distance[k], cutLabel(k), eps);
    }
    for (int j : others) {
      if (j == i) continue;
      // d_j <= d_i
      clip(poly, normals_[j] - ni, heights_[j] - heights_[i], j, eps);
    }
    return poly;
  }

  bool cassetteValid(int i, const ClipPolytope& poly) const {
    const double tol = 1e-9 * shell_.H;
    for (const Vec3& x : poly.points) {
      const double di = normals_[i].dot(x) - heights_[i];
      for (size_t j = 0; j < normals_.size(); ++j) {
        if (normals_[j].dot(x) - heights_[j] > di + tol) return false;
      }
    }
    return true;
  }

  Shell shell_;
  double half_t_;
  int clip_neighbours_;
  std::array<Vec2, 4> box_;
  std::vector<Vec2> seeds_;
  std::vector<Tangent> tangents_;
  std::vector<Vec3> normals_;
  std::vector<double> heights_;
  std::vector<std::vector<int>> nearest_;
};

std::vector<Vec2> sampleSeeds(const Shell& shell, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-shell.a, shell.a), uy(-shell.b, shell.b);
  std::vector<Vec2> seeds;
  seeds.reserve(n);
  const long max_tries = 1000L * n + 100000L;
  for (long tries = 0; static_cast<int>(seeds.size()) < n; ++tries) {
    if (tries > max_tries) {
      paramError("buga",
                 "the footprint left by the arch cuts is empty or tiny; increase the cut "
                 "distances");
    }
    // y drawn before x, in two statements: the order of a constructor's arguments is
    // unspecified (GCC draws them right to left, clang left to right: other designs).
    const double y = uy(rng);
    const double x = ux(rng);
    const Vec2 p(x, y);
    if (shell.q(p) <= 1 && shell.insideCuts(p)) seeds.push_back(p);
  }
  return seeds;
}

}  // namespace

std::vector<ParamInfo> bugaParams() {
  return {
      {"cells", 376, "number of cassettes (cells of the envelope)", "", 4, 5000, true},
      {"a", 16.5, "semi-axis of the footprint ellipse along x", "m", 0.5, 500, false},
      {"b", 15.0, "semi-axis of the footprint ellipse along y", "m", 0.5, 500, false},
      {"height", 7.0, "apex height H of the height field", "m", 0.1, 200, false},
      {"beta", 0.6, "shape: f = H (1 - beta q - (1 - beta) q^2)", "", 0, 1, false},
      {"cut1_angle", 270, "direction of arch cut 1: n = (cos, sin)", "deg", -360, 360, false},
      {"cut1_distance", 10.0, "arch cut 1 keeps n . x <= distance", "m", 0.1, 1000, false},
      {"cut2_angle", 30, "direction of arch cut 2", "deg", -360, 360, false},
      {"cut2_distance", 11.0, "arch cut 2 keeps n . x <= distance", "m", 0.1, 1000, false},
      {"cut3_angle", 150, "direction of arch cut 3", "deg", -360, 360, false},
      {"cut3_distance", 11.0, "arch cut 3 keeps n . x <= distance", "m", 0.1, 1000, false},
      {"thickness", 0.35, "cassette thickness t (offset +-t/2 along the cell normal)", "m", 0.01,
       2.0, false},
      {"areal_mass", 37, "mass per m^2 of cassette face (mid-surface)", "kg/m^2", 0.01, 10000,
       false},
      {"lloyd_iterations", 60, "Lloyd relaxation steps (seeds to cell centroids)", "", 0, 10000,
       true},
      {"clip_neighbours", 28, "nearest seeds each cell is clipped against (then verified)", "", 3,
       10000, true},
  };
}

Design generateBuga(const ParamValues& p, uint64_t seed) {
  Shell shell{p["a"], p["b"], p["height"], p["beta"], {}, {}};
  for (int k = 0; k < 3; ++k) {
    const double theta = p[fmt::format("cut{}_angle", k + 1)] * M_PI / 180.0;
    shell.cut_normal[k] = Vec2(std::cos(theta), std::sin(theta));
    shell.cut_distance[k] = p[fmt::format("cut{}_distance", k + 1)];
  }
  const int n = p.integer("cells");
  const double thickness = p["thickness"];
  BugaBuilder builder(shell, thickness, p.integer("clip_neighbours"));

  // Lloyd relaxation in the plan. Lifting onto a plane is affine, so the plan centroid is also the
  // projection of the lifted face's centroid.
  builder.setSeeds(sampleSeeds(shell, n, seed));
  const int iterations = p.integer("lloyd_iterations");
  for (int it = 0; it < iterations; ++it) {
    std::vector<Vec2> moved(n);
    for (int i = 0; i < n; ++i) {
      const Cell cell = builder.planCell(i);
      Vec2 c = polygonArea(cell.points) > 1e-12 ? polygonCentroid(cell.points) : builder.seeds()[i];
      // Keep the seed strictly inside the footprint so f(seed) > 0 and its cell stays non-empty.
      const double q = shell.q(c);
      if (q > 0.999) c *= std::sqrt(0.999 / q);
      moved[i] = c;
    }
    builder.setSeeds(std::move(moved));
  }

  // Number the cells from the apex outwards (by elliptic radius).
  std::vector<Vec2> seeds = builder.seeds();
  std::sort(seeds.begin(), seeds.end(),
            [&](const Vec2& u, const Vec2& v) { return shell.q(u) < shell.q(v); });
  builder.setSeeds(seeds);

  Design design;
  design.parts.reserve(n);
  for (int i = 0; i < n; ++i) {
    const Cell cell = builder.verifiedPlanCell(i);
    const double plan_area = cell.points.size() >= 3 ? polygonArea(cell.points) : 0.0;
    const ClipPolytope clipped = builder.cassette(i);
    if (plan_area <= 0 || clipped.faces.size() < 4) {
      paramError("buga", fmt::format("cell {} is empty; use fewer cells or a larger footprint", i));
    }
    ConvexPolytope poly;
    poly.faces = clipped.faces;
    for (size_t v = 0; v < clipped.points.size(); ++v) {
      poly.vertices.push_back(builder.canonicalVertex(i, clipped.on[v]));
      if (!poly.vertices.back().allFinite()) {
        throw DesignError("<generator:buga>", "",
                          fmt::format("cassette {} has a degenerate corner; try another seed", i));
      }
    }
    bool ground = false;
    for (size_t f = 0; f < clipped.faces.size(); ++f) {
      const int label = clipped.face_label[f];
      if (label <= kBox3Label) {
        paramError("buga", "the shell is unbounded by its ground line; use more cells");
      }
      if (label > i) {
        design.interfaces.push_back(sharedFaceInterface(i, label, poly, static_cast<int>(f)));
      } else if (label == kGroundLabel) {
        design.interfaces.push_back(groundInterface(i, poly, static_cast<int>(f)));
        ground = true;
      }
    }
    // The mid-surface face is the plan cell lifted onto T_i: area = plan area / n_z.
    const double face_area = plan_area / builder.normal(i).z();
    design.parts.push_back(
        makePart(partId(i, n), poly, builder.normal(i), p["areal_mass"] * face_area, ground));
  }
  return design;
}

}  // namespace baustelle::generate_detail
