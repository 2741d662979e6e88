// The generator registry, parameter validation and geometry helpers shared by the generators.

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/error.hpp"
#include "design/generate.hpp"
#include "design/generate_detail.hpp"

namespace baustelle {

namespace generate_detail {

std::string partId(int i, int n) {
  int width = 3;
  for (int m = std::max(n - 1, 0); m >= 1000; m /= 10) ++width;
  return fmt::format("P{:0{}d}", i, width);
}

Part makePart(std::string id, const ConvexPolytope& geometry_W, const Vec3& z_axis_W, double mass,
              bool ground, const Vec3& x_hint_W) {
  const Vec3 z = z_axis_W.normalized();
  Vec3 x = x_hint_W - x_hint_W.dot(z) * z;
  if (x.norm() < 1e-6) {
    const Vec3 other = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    x = other - other.dot(z) * z;
  }
  x.normalize();
  Mat3 R_WP;
  R_WP.col(0) = x;
  R_WP.col(1) = z.cross(x);
  R_WP.col(2) = z;
  const Vec3 p_WP = volumeCentroid(geometry_W);

  Part part;
  part.id = std::move(id);
  part.geometry.faces = geometry_W.faces;
  part.geometry.vertices.reserve(geometry_W.vertices.size());
  for (const Vec3& v_W : geometry_W.vertices)
    part.geometry.vertices.push_back(R_WP.transpose() * (v_W - p_WP));
  part.X_WP = Pose::Identity();
  part.X_WP.linear() = R_WP;
  part.X_WP.translation() = p_WP;
  part.mass = mass;
  part.ground = ground;
  return part;
}

Interface sharedFaceInterface(int a, int b, const ConvexPolytope& geometry_a_W, int f) {
  Interface iface;
  iface.a = a;
  iface.b = b;
  for (int k : geometry_a_W.faces[f]) iface.polygon_W.push_back(geometry_a_W.vertices[k]);
  iface.normal_W = faceNormal(geometry_a_W, f);
  iface.area = faceArea(geometry_a_W, f);
  return iface;
}

Interface groundInterface(int a, const ConvexPolytope& geometry_a_W, int f) {
  Interface iface;
  iface.a = a;
  iface.b = Interface::kGround;
  const auto& face = geometry_a_W.faces[f];
  for (auto it = face.rbegin(); it != face.rend(); ++it) {
    iface.polygon_W.push_back(geometry_a_W.vertices[*it]);
  }
  iface.normal_W = Vec3::UnitZ();
  iface.area = faceArea(geometry_a_W, f);
  return iface;
}

namespace {

using Vec2 = Eigen::Vector2d;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Sutherland-Hodgman: subject clipped by the convex counter-clockwise polygon clip.
std::vector<Vec2> clipConvex(std::vector<Vec2> subject, const std::vector<Vec2>& clip) {
  for (size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const Vec2 p = clip[e];
    const Vec2 d = clip[(e + 1) % clip.size()] - p;
    std::vector<Vec2> out;
    for (size_t k = 0; k < subject.size(); ++k) {
      const Vec2& s = subject[k];
      const Vec2& t = subject[(k + 1) % subject.size()];
      const double gs = cross2(d, s - p), gt = cross2(d, t - p);  // >= 0: inside (left)
      if (gs >= 0) out.push_back(s);
      if ((gs >= 0) != (gt >= 0)) out.push_back(s + (gs / (gs - gt)) * (t - s));
    }
    subject = std::move(out);
  }
  return subject;
}

}  // namespace

Interface coplanarFaceInterface(int a, const ConvexPolytope& geometry_a_W, int fa, int b,
                                const ConvexPolytope& geometry_b_W, int fb) {
  const Vec3 n = faceNormal(geometry_a_W, fa);
  const Vec3 o = faceCentroid(geometry_a_W, fa);
  const Vec3 u = n.unitOrthogonal();
  const Vec3 v = n.cross(u);
  auto to2 = [&](const Vec3& p) { return Vec2((p - o).dot(u), (p - o).dot(v)); };
  std::vector<Vec2> pa, pb;
  for (int k : geometry_a_W.faces[fa]) pa.push_back(to2(geometry_a_W.vertices[k]));
  const auto& face_b = geometry_b_W.faces[fb];
  for (auto it = face_b.rbegin(); it != face_b.rend(); ++it) {
    pb.push_back(to2(geometry_b_W.vertices[*it]));
  }
  const std::vector<Vec2> overlap = clipConvex(pa, pb);
  Interface iface;
  iface.a = a;
  iface.b = b;
  iface.normal_W = n;
  double twice_area = 0;
  for (size_t k = 0; k < overlap.size(); ++k) {
    twice_area += cross2(overlap[k], overlap[(k + 1) % overlap.size()]);
  }
  if (overlap.size() < 3 || twice_area <= 1e-12) return iface;
  for (const Vec2& q : overlap) iface.polygon_W.push_back(o + q.x() * u + q.y() * v);
  iface.area = 0.5 * twice_area;
  return iface;
}

namespace {

bool sameCorners(const ConvexPolytope& a, int fa, const ConvexPolytope& b, int fb, double tol) {
  if (a.faces[fa].size() != b.faces[fb].size()) return false;
  for (int i : a.faces[fa]) {
    bool found = false;
    for (int j : b.faces[fb]) found = found || (a.vertices[i] - b.vertices[j]).norm() <= tol;
    if (!found) return false;
  }
  return true;
}

bool onGround(const ConvexPolytope& poly, int f, double tol) {
  for (int v : poly.faces[f]) {
    if (std::abs(poly.vertices[v].z()) > tol) return false;
  }
  return faceNormal(poly, f).z() < -1 + 1e-9;
}

}  // namespace

std::vector<Interface> contactInterfaces(const std::vector<ConvexPolytope>& geometry_W,
                                         std::vector<bool>& ground, double tol) {
  const int n = static_cast<int>(geometry_W.size());
  ground.assign(n, false);
  std::vector<Aabb> boxes;
  std::vector<std::vector<Vec3>> normals(n), centroids(n);
  for (int i = 0; i < n; ++i) {
    boxes.push_back(boundingBox(geometry_W[i]));
    for (int f = 0; f < static_cast<int>(geometry_W[i].faces.size()); ++f) {
      normals[i].push_back(faceNormal(geometry_W[i], f));
      centroids[i].push_back(faceCentroid(geometry_W[i], f));
    }
  }
  std::vector<Interface> interfaces;
  for (int i = 0; i < n; ++i) {
    for (int f = 0; f < static_cast<int>(geometry_W[i].faces.size()); ++f) {
      if (onGround(geometry_W[i], f, tol)) {
        interfaces.push_back(groundInterface(i, geometry_W[i], f));
        ground[i] = true;
      }
    }
    for (int j = i + 1; j < n; ++j) {
      if (!boxes[i].overlaps(boxes[j], tol)) continue;
      for (size_t fa = 0; fa < normals[i].size(); ++fa) {
        for (size_t fb = 0; fb < normals[j].size(); ++fb) {
          if (normals[i][fa].dot(normals[j][fb]) > -1 + 1e-9) continue;
          if (std::abs(normals[i][fa].dot(centroids[j][fb] - centroids[i][fa])) > tol) continue;
          const int a = static_cast<int>(fa), b = static_cast<int>(fb);
          if (sameCorners(geometry_W[i], a, geometry_W[j], b, tol)) {
            interfaces.push_back(sharedFaceInterface(i, j, geometry_W[i], a));
            continue;
          }
          Interface iface = coplanarFaceInterface(i, geometry_W[i], a, j, geometry_W[j], b);
          // Clipping a polygon against an edge it touches leaves near-duplicate corners.
          std::vector<Vec3> clean;
          for (const Vec3& p : iface.polygon_W) {
            if (clean.empty() || (p - clean.back()).norm() > tol) clean.push_back(p);
          }
          while (clean.size() > 1 && (clean.front() - clean.back()).norm() <= tol) clean.pop_back();
          iface.polygon_W = std::move(clean);
          if (iface.polygon_W.size() >= 3 && iface.area > tol)
            interfaces.push_back(std::move(iface));
        }
      }
    }
  }
  return interfaces;
}

ConvexPolytope boxPolytope(const Vec3& lo, const Vec3& hi) {
  const std::array<Vec3, 4> b = {Vec3(lo.x(), lo.y(), lo.z()), Vec3(hi.x(), lo.y(), lo.z()),
                                 Vec3(hi.x(), hi.y(), lo.z()), Vec3(lo.x(), hi.y(), lo.z())};
  std::array<Vec3, 4> t = b;
  for (Vec3& p : t) p.z() = hi.z();
  return hexahedron(b, t);
}

ConvexPolytope hexahedron(std::span<const Vec3, 4> b, std::span<const Vec3, 4> t) {
  ConvexPolytope poly;
  for (const Vec3& p : b) poly.vertices.push_back(p);
  for (const Vec3& p : t) poly.vertices.push_back(p);
  poly.faces.push_back({3, 2, 1, 0});
  poly.faces.push_back({4, 5, 6, 7});
  for (int k = 0; k < 4; ++k) {
    const int k1 = (k + 1) % 4;
    poly.faces.push_back({k, k1, 4 + k1, 4 + k});
  }
  // Accept either winding of the input quads: turn the faces outward.
  if (volume(poly) < 0) {
    for (auto& face : poly.faces) std::reverse(face.begin(), face.end());
  }
  return poly;
}

void paramError(const std::string& generator, const std::string& problem) {
  throw InputError("<generator:" + generator + ">", "--param", problem);
}

}  // namespace generate_detail

namespace {

using namespace generate_detail;

struct GeneratorEntry {
  const char* name;
  const char* description;
  std::vector<ParamInfo> (*params)();
  Design (*generate)(const ParamValues&, uint64_t);
};

const std::vector<GeneratorEntry>& registry() {
  static const std::vector<GeneratorEntry> entries = {
      {"buga", "BUGA-like segmented timber shell: convex cassettes, three arches, three feet",
       &bugaParams, &generateBuga},
      {"wall", "running-bond brick wall on the ground", &wallParams, &generateWall},
      {"arch", "semicircular arch of voussoirs on two piers", &archParams, &generateArch},
      {"dome", "hemispherical dome of voussoir rings with an oculus", &domeParams, &generateDome},
      {"tower", "stack of block layers, alternating direction", &towerParams, &generateTower},
  };
  return entries;
}

const GeneratorEntry& entryFor(const std::string& name) {
  for (const GeneratorEntry& e : registry()) {
    if (name == e.name) return e;
  }
  std::string known;
  for (const GeneratorEntry& e : registry())
    known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw InputError("<generator:" + name + ">", "",
                   fmt::format("unknown generator '{}' (known: {})", name, known));
}

ParamValues resolve(const std::string& generator, const std::vector<ParamInfo>& infos,
                    const GeneratorParams& given) {
  std::map<std::string, double> values;
  for (const ParamInfo& info : infos) values[info.name] = info.default_value;
  for (const auto& given_param : given) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in the lambda.
    const std::string& name = given_param.first;
    const double value = given_param.second;
    auto it = std::find_if(infos.begin(), infos.end(),
                           [&](const ParamInfo& i) { return i.name == name; });
    if (it == infos.end()) {
      std::string known;
      for (const ParamInfo& i : infos) known += (known.empty() ? "" : ", ") + i.name;
      paramError(generator, fmt::format("unknown parameter '{}' (known: {})", name, known));
    }
    if (!std::isfinite(value))
      paramError(generator, fmt::format("{} = {} is not a finite number", name, value));
    if (it->integer && value != std::floor(value)) {
      paramError(generator, fmt::format("{} = {} must be a whole number", name, value));
    }
    if (value < it->min || value > it->max) {
      paramError(generator, fmt::format("{} = {} is out of range [{}, {}]{}", name, value, it->min,
                                        it->max, it->unit.empty() ? "" : " " + it->unit));
    }
    values[name] = value;
  }
  return ParamValues(std::move(values));
}

}  // namespace

std::vector<std::string> generatorNames() {
  std::vector<std::string> names;
  for (const GeneratorEntry& e : registry()) names.emplace_back(e.name);
  return names;
}

std::vector<ParamInfo> generatorParams(const std::string& name) { return entryFor(name).params(); }

std::string generatorDescription(const std::string& name) { return entryFor(name).description; }

Design generateDesignUnfinalized(const std::string& name, const GeneratorParams& params,
                                 uint64_t seed) {
  const GeneratorEntry& entry = entryFor(name);
  const ParamValues values = resolve(name, entry.params(), params);
  Design design = entry.generate(values, seed);
  design.name = name;
  design.source = "generator:" + name;
  design.origin = {name, seed, values.all()};
  return design;
}

}  // namespace baustelle
