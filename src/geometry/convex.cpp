#include "geometry/convex.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace baustelle {

ConvexPolytope convexHull(std::span<const Vec3> points) {
  if (points.size() < 4) {
    throw std::invalid_argument(
        fmt::format("convex hull needs at least 4 points, got {}", points.size()));
  }
  std::vector<double> coords;
  coords.reserve(points.size() * 3);
  for (const Vec3& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});

  // Qhull's C++ wrapper does not compile as C++20 on Debian 12; use the reentrant C API.
  // Default options merge coplanar facets: one polygon per planar face.
  qhT qh_storage;
  qhT* qh = &qh_storage;
  QHULL_LIB_CHECK
  qh_zero(qh, nullptr);
  char flags[] = "qhull Qs";
  FILE* null_err = std::fopen("/dev/null", "w");
  const int code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, flags,
                                nullptr, null_err);
  ConvexPolytope hull;
  if (code == 0) {
    std::vector<int> index_of(points.size(), -1);
    facetT* facet;
    FORALLfacets {
      const Vec3 n(facet->normal[0], facet->normal[1], facet->normal[2]);
      std::vector<int> face;
      Vec3 c = Vec3::Zero();
      vertexT *vertex, **vertexp;
      FOREACHvertex_(facet->vertices) {
        const int id = qh_pointid(qh, vertex->point);
        if (index_of[id] < 0) {
          index_of[id] = static_cast<int>(hull.vertices.size());
          hull.vertices.push_back(points[id]);
        }
        face.push_back(index_of[id]);
        c += hull.vertices[index_of[id]];
      }
      c /= static_cast<double>(face.size());
      // Order counter-clockwise about the outward normal.
      const Vec3 u = n.unitOrthogonal();
      const Vec3 w = n.cross(u);
      std::sort(face.begin(), face.end(), [&](int a, int b) {
        const Vec3 da = hull.vertices[a] - c, db = hull.vertices[b] - c;
        return std::atan2(da.dot(w), da.dot(u)) < std::atan2(db.dot(w), db.dot(u));
      });
      hull.faces.push_back(std::move(face));
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (null_err) std::fclose(null_err);
  if (code != 0) {
    throw std::invalid_argument("degenerate point set (flat, collinear or coincident points)");
  }
  return hull;
}

namespace {
Vec3 newellNormal(const ConvexPolytope& poly, int f) {
  const auto& face = poly.faces[f];
  Vec3 n = Vec3::Zero();
  for (size_t i = 0; i < face.size(); ++i) {
    const Vec3& a = poly.vertices[face[i]];
    const Vec3& b = poly.vertices[face[(i + 1) % face.size()]];
    n += a.cross(b);
  }
  return n;  // 2 * area * unit normal
}
}  // namespace

Vec3 faceNormal(const ConvexPolytope& poly, int f) { return newellNormal(poly, f).normalized(); }

double faceArea(const ConvexPolytope& poly, int f) { return 0.5 * newellNormal(poly, f).norm(); }

Vec3 faceCentroid(const ConvexPolytope& poly, int f) {
  const auto& face = poly.faces[f];
  const Vec3& o = poly.vertices[face[0]];
  Vec3 sum = Vec3::Zero();
  double area = 0;
  for (size_t i = 1; i + 1 < face.size(); ++i) {
    const Vec3& a = poly.vertices[face[i]];
    const Vec3& b = poly.vertices[face[i + 1]];
    const double t = 0.5 * (a - o).cross(b - o).norm();
    sum += t * (o + a + b) / 3.0;
    area += t;
  }
  if (area <= 0) {
    Vec3 c = Vec3::Zero();
    for (int i : face) c += poly.vertices[i];
    return c / static_cast<double>(face.size());
  }
  return sum / area;
}

double surfaceArea(const ConvexPolytope& poly) {
  double a = 0;
  for (int f = 0; f < static_cast<int>(poly.faces.size()); ++f) a += faceArea(poly, f);
  return a;
}

double volume(const ConvexPolytope& poly) {
  double v = 0;
  for (const auto& face : poly.faces) {
    const Vec3& o = poly.vertices[face[0]];
    for (size_t i = 1; i + 1 < face.size(); ++i) {
      v += o.dot(poly.vertices[face[i]].cross(poly.vertices[face[i + 1]]));
    }
  }
  return v / 6.0;
}

Vec3 volumeCentroid(const ConvexPolytope& poly) {
  // Tetrahedra from an interior reference point to each face triangle.
  Vec3 ref = Vec3::Zero();
  for (const Vec3& p : poly.vertices) ref += p;
  ref /= static_cast<double>(std::max<size_t>(1, poly.vertices.size()));
  Vec3 sum = Vec3::Zero();
  double vol = 0;
  for (const auto& face : poly.faces) {
    const Vec3& o = poly.vertices[face[0]];
    for (size_t i = 1; i + 1 < face.size(); ++i) {
      const Vec3& a = poly.vertices[face[i]];
      const Vec3& b = poly.vertices[face[i + 1]];
      const double t = (o - ref).dot((a - ref).cross(b - ref)) / 6.0;
      sum += t * (ref + o + a + b) / 4.0;
      vol += t;
    }
  }
  return std::abs(vol) > 0 ? Vec3(sum / vol) : ref;
}

Aabb boundingBox(const ConvexPolytope& poly, const Pose& X) {
  Aabb box;
  for (const Vec3& v : poly.vertices) box.extend(X * v);
  return box;
}

ConvexityReport checkConvexity(const ConvexPolytope& poly, double tol) {
  ConvexityReport r;
  const int nv = static_cast<int>(poly.vertices.size());
  if (nv < 4 || poly.faces.size() < 4) {
    r.degenerate = true;
    r.problem =
        fmt::format("needs at least 4 vertices and 4 faces, has {} and {}", nv, poly.faces.size());
    return r;
  }
  for (const Vec3& v : poly.vertices) {
    if (!v.allFinite()) {
      r.degenerate = true;
      r.problem = "a vertex is not finite (NaN or inf)";
      return r;
    }
  }
  for (size_t f = 0; f < poly.faces.size(); ++f) {
    const auto& face = poly.faces[f];
    if (face.size() < 3) {
      r.degenerate = true;
      r.problem = fmt::format("face {} has {} vertices (needs 3 or more)", f, face.size());
      return r;
    }
    for (int i : face) {
      if (i < 0 || i >= nv) {
        r.degenerate = true;
        r.problem = fmt::format("face {} refers to vertex {}, which does not exist", f, i);
        return r;
      }
    }
    if (faceArea(poly, static_cast<int>(f)) < tol * tol) {
      r.degenerate = true;
      r.problem = fmt::format("face {} has zero area", f);
      return r;
    }
  }
  if (volume(poly) <= 0) {
    if (volume(poly) < 0) {
      r.oriented = false;
      r.problem = "faces are oriented clockwise from outside (inside out)";
    } else {
      r.degenerate = true;
      r.problem = "the solid has zero volume";
    }
    return r;
  }
  const Vec3 inside = volumeCentroid(poly);
  for (size_t f = 0; f < poly.faces.size() && r.valid(); ++f) {
    const Vec3 n = faceNormal(poly, static_cast<int>(f));
    const Vec3 c = faceCentroid(poly, static_cast<int>(f));
    if (n.dot(c - inside) <= 0) {
      r.oriented = false;
      r.problem = fmt::format("face {} is oriented clockwise from outside", f);
      break;
    }
    for (int i : poly.faces[f]) {
      const double d = std::abs(n.dot(poly.vertices[i] - c));
      if (d > tol) {
        r.planar = false;
        r.problem =
            fmt::format("face {} is not planar (vertex {} is {:.3g} m off its plane)", f, i, d);
        break;
      }
    }
    if (!r.valid()) break;
    for (int i = 0; i < nv; ++i) {
      const double d = n.dot(poly.vertices[i] - c);
      if (d > tol) {
        r.convex = false;
        r.problem =
            fmt::format("not convex: vertex {} is {:.3g} m outside the plane of face {}", i, d, f);
        break;
      }
    }
  }
  return r;
}

ConvexPolytope scaledAbout(const ConvexPolytope& poly, double s, const Vec3& center) {
  ConvexPolytope out = poly;
  for (Vec3& v : out.vertices) v = center + s * (v - center);
  return out;
}

ConvexPolytope transformed(const ConvexPolytope& poly, const Pose& X) {
  ConvexPolytope out = poly;
  for (Vec3& v : out.vertices) v = X * v;
  return out;
}

}  // namespace baustelle
