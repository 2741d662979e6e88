#pragma once
// Hand-built designs for the stability tests and bench: convex blocks (convexHull) with their
// interfaces detected here (coplanar opposite faces, overlap by polygon clipping; faces on z = 0
// are ground interfaces), so the tests do not depend on the design module's loaders.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "design/design.hpp"

namespace baustelle::testing {

inline constexpr double kDensity = 2000.0;  // kg/m^3

/// Adds a part with geometry given in its own frame and placed at X_WP; mass from kDensity
/// unless mass > 0.
inline int addPart(Design& d, const std::string& id, const std::vector<Vec3>& points_P,
                   const Pose& X_WP = Pose::Identity(), double mass = 0) {
  Part p;
  p.id = id;
  p.geometry = convexHull(points_P);
  p.X_WP = X_WP;
  p.mass = mass > 0 ? mass : kDensity * volume(p.geometry);
  d.index_by_id[id] = d.size();
  d.parts.push_back(std::move(p));
  d.neighbours.emplace_back();
  return d.size() - 1;
}

inline std::vector<Vec3> boxCorners(const Vec3& lo, const Vec3& hi) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) {
    pts.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  }
  return pts;
}

inline std::vector<Vec3> worldFace(const Part& p, int f) {
  std::vector<Vec3> out;
  for (int v : p.geometry.faces[f]) out.push_back(p.X_WP * p.geometry.vertices[v]);
  return out;
}

/// Intersection of two convex polygons lying in one plane with normal n (Sutherland-Hodgman).
inline std::vector<Vec3> clipPolygons(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                                      const Vec3& n) {
  const Vec3 u = n.unitOrthogonal(), w = n.cross(u);
  const Vec3 o = a[0];
  using P2 = Eigen::Vector2d;
  const auto to2 = [&](const std::vector<Vec3>& poly) {
    std::vector<P2> out;
    for (const Vec3& p : poly) out.emplace_back((p - o).dot(u), (p - o).dot(w));
    double area = 0;
    for (size_t i = 0; i < out.size(); ++i) {
      const P2& p = out[i];
      const P2& q = out[(i + 1) % out.size()];
      area += p.x() * q.y() - p.y() * q.x();
    }
    if (area < 0) std::reverse(out.begin(), out.end());
    return out;
  };
  std::vector<P2> subject = to2(a);
  const std::vector<P2> clip = to2(b);
  for (size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const P2 c0 = clip[e], c1 = clip[(e + 1) % clip.size()];
    const auto side = [&](const P2& p) {
      return (c1.x() - c0.x()) * (p.y() - c0.y()) - (c1.y() - c0.y()) * (p.x() - c0.x());
    };
    std::vector<P2> out;
    for (size_t i = 0; i < subject.size(); ++i) {
      const P2 p = subject[i], q = subject[(i + 1) % subject.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
    subject = std::move(out);
  }
  std::vector<Vec3> result;
  for (const P2& p : subject) {
    const Vec3 q = o + p.x() * u + p.y() * w;
    if (result.empty() || (q - result.back()).norm() > 1e-9) result.push_back(q);
  }
  if (result.size() > 1 && (result.front() - result.back()).norm() <= 1e-9) result.pop_back();
  return result;
}

inline double polygonArea(const std::vector<Vec3>& poly) {
  Vec3 s = Vec3::Zero();
  for (size_t i = 0; i < poly.size(); ++i) s += poly[i].cross(poly[(i + 1) % poly.size()]);
  return 0.5 * s.norm();
}

/// Fills design.interfaces, neighbours (interface partners) and Part::ground.
inline void detectInterfaces(Design& d, double tol = 1e-7) {
  d.interfaces.clear();
  const int n = d.size();
  std::vector<Aabb> box(n);
  for (int i = 0; i < n; ++i) box[i] = boundingBox(d.parts[i].geometry, d.parts[i].X_WP);
  for (int i = 0; i < n; ++i) {
    Part& p = d.parts[i];
    for (int f = 0; f < static_cast<int>(p.geometry.faces.size()); ++f) {
      const Vec3 nf = p.X_WP.linear() * faceNormal(p.geometry, f);
      if (nf.z() > -1 + 1e-9) continue;
      const std::vector<Vec3> face = worldFace(p, f);
      if (std::all_of(face.begin(), face.end(),
                      [&](const Vec3& v) { return std::abs(v.z()) < 1e-6; })) {
        Interface in;
        in.a = i;
        in.b = Interface::kGround;
        in.polygon_W = face;
        in.normal_W = Vec3::UnitZ();
        in.area = polygonArea(face);
        d.interfaces.push_back(in);
        p.ground = true;
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (!box[i].overlaps(box[j], 1e-6)) continue;
      const Part& a = d.parts[i];
      const Part& b = d.parts[j];
      for (int f = 0; f < static_cast<int>(a.geometry.faces.size()); ++f) {
        const Vec3 na = a.X_WP.linear() * faceNormal(a.geometry, f);
        const std::vector<Vec3> fa = worldFace(a, f);
        for (int g = 0; g < static_cast<int>(b.geometry.faces.size()); ++g) {
          const Vec3 nb = b.X_WP.linear() * faceNormal(b.geometry, g);
          if (na.dot(nb) > -1 + 1e-9) continue;
          const std::vector<Vec3> fb = worldFace(b, g);
          bool coplanar = true;
          for (const Vec3& v : fb) coplanar = coplanar && std::abs((v - fa[0]).dot(na)) < 1e-6;
          if (!coplanar) continue;
          std::vector<Vec3> poly = clipPolygons(fa, fb, na);
          if (poly.size() < 3 || polygonArea(poly) < tol) continue;
          Interface in;
          in.a = i;
          in.b = j;
          in.polygon_W = std::move(poly);
          in.normal_W = na;  // from a into b
          in.area = polygonArea(in.polygon_W);
          d.interfaces.push_back(std::move(in));
          d.neighbours[i].push_back(j);
          d.neighbours[j].push_back(i);
        }
      }
    }
  }
  for (auto& nb : d.neighbours) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
}

/// Three-block arch (trilithon): posts x in [-1.5, -0.5] and [0.5, 1.5], z in [0, 2]; lintel
/// x in [-1, 1], z in [2, 2.5]; depth y in [-0.5, 0.5]. Parts: 0 left post, 1 right post, 2 lintel.
inline Design trilithon() {
  Design d;
  d.name = "trilithon";
  addPart(d, "post_l", boxCorners({-1.5, -0.5, 0}, {-0.5, 0.5, 2}));
  addPart(d, "post_r", boxCorners({0.5, -0.5, 0}, {1.5, 0.5, 2}));
  addPart(d, "lintel", boxCorners({-1, -0.5, 2}, {1, 0.5, 2.5}));
  detectInterfaces(d);
  return d;
}

/// A tower of n unit-depth blocks of width w and height h, block i shifted by i*shift in x.
inline Design offsetTower(int n, double shift, double w = 1.0, double h = 0.5) {
  Design d;
  d.name = "tower";
  for (int i = 0; i < n; ++i) {
    const double x = i * shift;
    addPart(d, fmt::format("b{}", i),
            boxCorners({x - w / 2, -0.5, i * h}, {x + w / 2, 0.5, (i + 1) * h}));
  }
  detectInterfaces(d);
  return d;
}

/// A stack of n blocks of length len: block k from the top (k = 1..n) overhangs the block
/// below by factor[k-1] * len / (2k) (the harmonic stack for factor 1). Part 0 is the bottom.
inline Design harmonicStack(const std::vector<double>& factor, double len = 1.0, double h = 0.2) {
  const int n = static_cast<int>(factor.size());
  std::vector<double> left(n + 1, 0.0);  // left[k]: left edge of block k from the top
  for (int k = n - 1; k >= 1; --k) left[k] = left[k + 1] + factor[k - 1] * len / (2.0 * k);
  Design d;
  d.name = "stack";
  for (int i = 0; i < n; ++i) {  // bottom first
    const int k = n - i;
    addPart(d, fmt::format("s{}", i),
            boxCorners({left[k], -0.5, i * h}, {left[k] + len, 0.5, (i + 1) * h}));
  }
  detectInterfaces(d);
  return d;
}

/// A fixed wedge (part 0, slope angle theta) with a 0.8 x 1 x 0.2 block (part 1) on its incline;
/// the block is given in its own frame and placed by a rotation about y.
inline Design blockOnSlope(double theta) {
  Design d;
  d.name = "slope";
  const double len = 2.0, top = len * std::tan(theta);
  addPart(d, "wedge",
          {{0, -1, 0}, {len, -1, 0}, {len, -1, top}, {0, 1, 0}, {len, 1, 0}, {len, 1, top}});
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(-theta, Vec3::UnitY()).toRotationMatrix();
  X.translation() = Vec3(len / 2, 0, top / 2);
  addPart(d, "block", boxCorners({-0.4, -0.5, 0}, {0.4, 0.5, 0.2}), X);
  detectInterfaces(d);
  return d;
}

/// A semicircular arch of n voussoirs with radial joints: centre-line radius R, thickness t,
/// depth D; voussoir j spans angles [pi j / n, pi (j+1) / n] from +x; both springers on z = 0.
inline Design voussoirArch(int n, double R, double t, double D = 0.5) {
  Design d;
  d.name = "arch";
  for (int j = 0; j < n; ++j) {
    std::vector<Vec3> pts;
    for (double a : {std::numbers::pi * j / n, std::numbers::pi * (j + 1) / n}) {
      for (double r : {R - t / 2, R + t / 2}) {
        const double z = std::abs(std::sin(a)) < 1e-12 ? 0.0 : r * std::sin(a);
        for (double y : {-D / 2, D / 2}) pts.emplace_back(r * std::cos(a), y, z);
      }
    }
    addPart(d, fmt::format("v{}", j), pts);
  }
  detectInterfaces(d);
  return d;
}

/// A dome of horizontal courses with staggered vertical joints (a shell-like synthetic state):
/// mean radius R, thickness t, `courses` courses up to latitude max_lat, blocks about
/// block_len long. Parts are ordered course by course, bottom first.
inline Design courseDome(double R = 8.0, double t = 0.5, int courses = 12,
                         double max_lat = std::numbers::pi / 3, double block_len = 1.2) {
  Design d;
  d.name = "dome";
  const double ri = R - t / 2, ro = R + t / 2;
  const auto rho = [](double r, double z) { return std::sqrt(r * r - z * z); };
  for (int k = 0; k < courses; ++k) {
    const double z0 = R * std::sin(max_lat * k / courses);
    const double z1 = R * std::sin(max_lat * (k + 1) / courses);
    const double mid = max_lat * (k + 0.5) / courses;
    const int segs = std::max(
        6, static_cast<int>(std::lround(2 * std::numbers::pi * R * std::cos(mid) / block_len)));
    const double step = 2 * std::numbers::pi / segs;
    const double offset = (k % 2) * 0.5 * step;
    for (int s = 0; s < segs; ++s) {
      std::vector<Vec3> pts;
      for (double a : {offset + s * step, offset + (s + 1) * step}) {
        for (double z : {z0, z1}) {
          for (double r : {ri, ro}) {
            pts.emplace_back(rho(r, z) * std::cos(a), rho(r, z) * std::sin(a), z);
          }
        }
      }
      addPart(d, fmt::format("c{}_{}", k, s), pts);
    }
  }
  detectInterfaces(d);
  return d;
}

/// Indices 0..n-1.
inline std::vector<int> firstParts(int n) {
  std::vector<int> v(n);
  for (int i = 0; i < n; ++i) v[i] = i;
  return v;
}

}  // namespace baustelle::testing
