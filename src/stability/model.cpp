#include "stability/model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace baustelle {
namespace {

// Drops repeated corners and corners on the line through their neighbours: each corner is an LP
// contact point, so redundant ones only cost columns.
std::vector<Vec3> cleanPolygon(const std::vector<Vec3>& poly, double scale) {
  const double dup = 1e-9 * scale;
  std::vector<Vec3> out;
  for (const Vec3& p : poly) {
    if (out.empty() || (p - out.back()).norm() > dup) out.push_back(p);
  }
  while (out.size() > 1 && (out.front() - out.back()).norm() <= dup) out.pop_back();
  bool changed = true;
  while (changed && out.size() > 3) {
    changed = false;
    for (size_t i = 0; i < out.size(); ++i) {
      const Vec3& prev = out[(i + out.size() - 1) % out.size()];
      const Vec3& next = out[(i + 1) % out.size()];
      const Vec3 e1 = out[i] - prev, e2 = next - out[i];
      if (e1.cross(e2).norm() <= 1e-10 * e1.norm() * e2.norm()) {
        out.erase(out.begin() + static_cast<long>(i));
        changed = true;
        break;
      }
    }
  }
  return out;
}

// Area vector (normal * area, Newell) and area centroid of a planar polygon.
void polygonAreaCentroid(const std::vector<Vec3>& poly, Vec3& area_vec, Vec3& centroid) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : poly) mean += p;
  mean /= static_cast<double>(poly.size());
  area_vec.setZero();
  Vec3 weighted = Vec3::Zero();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vec3& p = poly[i];
    const Vec3& q = poly[(i + 1) % poly.size()];
    const Vec3 tri = 0.5 * (p - mean).cross(q - mean);
    area_vec += tri;
    weighted += tri.norm() * (mean + p + q) / 3.0;
  }
  double total = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    total += 0.5 * (poly[i] - mean).cross(poly[(i + 1) % poly.size()] - mean).norm();
  }
  centroid = total > 0 ? Vec3(weighted / total) : mean;
}

}  // namespace

StabilityModel makeStabilityModel(const Design& design) {
  StabilityModel model;
  const int n = design.size();
  model.ids.reserve(n);
  model.parts.resize(n);
  double weight_sum = 0, length_sum = 0;
  for (int i = 0; i < n; ++i) {
    const Part& part = design.parts[i];
    if (!(part.mass >= 0)) {
      throw std::invalid_argument(
          fmt::format("part '{}' has a negative or NaN mass {}", part.id, part.mass));
    }
    StabilityPart& sp = model.parts[i];
    model.ids.push_back(part.id);
    sp.com_W = part.X_WP * volumeCentroid(part.geometry);
    sp.weight = part.mass * kGravity;
    double length = 0;
    for (const Vec3& v : part.geometry.vertices) {
      length = std::max(length, (part.X_WP * v - sp.com_W).norm());
    }
    sp.length = length > 0 ? length : 1.0;
    sp.on_ground = part.ground;
    weight_sum += sp.weight;
    length_sum += sp.length;
    if (i < static_cast<int>(design.neighbours.size())) sp.neighbours = design.neighbours[i];
  }
  if (n > 0) {
    model.force_scale = weight_sum > 0 ? weight_sum / n : 1.0;
    model.length_scale = length_sum / n;
  }

  for (int k = 0; k < static_cast<int>(design.interfaces.size()); ++k) {
    const Interface& in = design.interfaces[k];
    const auto where = [&] { return fmt::format("interface {} ({}, {})", k, in.a, in.b); };
    if (in.a < 0 || in.a >= n || (in.b != Interface::kGround && (in.b < 0 || in.b >= n)) ||
        in.a == in.b) {
      throw std::invalid_argument(where() + ": part index out of range or repeated");
    }
    ContactInterface c;
    c.source = k;
    const double scale = model.parts[in.a].length;
    c.vertices_W = cleanPolygon(in.polygon_W, scale);
    if (c.vertices_W.size() < 3) {
      throw std::invalid_argument(where() + ": polygon has fewer than 3 distinct corners");
    }
    Vec3 area_vec;
    polygonAreaCentroid(c.vertices_W, area_vec, c.centroid_W);
    c.area = area_vec.norm();
    Vec3 nrm =
        in.normal_W.norm() > 0 ? Vec3(in.normal_W.normalized()) : Vec3(area_vec.normalized());
    if (in.b == Interface::kGround) {
      c.body0 = Interface::kGround;
      c.body1 = in.a;
      const double s = nrm.dot(model.parts[in.a].com_W - c.centroid_W);
      if (std::abs(s) < 1e-12 * scale) {
        throw std::invalid_argument(where() + ": ground normal lies in the part's centre plane");
      }
      if (s < 0) nrm = -nrm;  // ground normals point up into the part
    } else {
      const double sa = nrm.dot(model.parts[in.a].com_W - c.centroid_W);
      const double sb = nrm.dot(model.parts[in.b].com_W - c.centroid_W);
      if (sa < 0 && sb > 0) {
        c.body0 = in.a;
        c.body1 = in.b;
      } else if (sa > 0 && sb < 0) {
        c.body0 = in.b;
        c.body1 = in.a;
      } else {
        // A non-convex or long part's centre need not lie behind its contact plane (interlocking
        // blocks, an abutment under a voussoir): the design's convention decides, the normal
        // points out of a into b (design.hpp).
        c.body0 = in.a;
        c.body1 = in.b;
      }
      if (nrm.z() < -1e-12) {  // the upper part is body1
        std::swap(c.body0, c.body1);
        nrm = -nrm;
      }
    }
    c.normal_W = nrm;
    const Vec3 down = -Vec3::UnitZ() + nrm.z() * nrm;  // gravity projected into the plane
    if (down.norm() > 1e-9) {
      c.t1_W = down.normalized();
    } else {
      const Vec3 edge = c.vertices_W[1] - c.vertices_W[0];
      c.t1_W = (edge - edge.dot(nrm) * nrm).normalized();
    }
    c.t2_W = nrm.cross(c.t1_W);
    model.interfaces.push_back(std::move(c));
  }

  // The file's connections: per pair of bodies, on each of their interfaces.
  for (const Connection& connection : design.connections) {
    const auto pair = std::minmax(connection.a, connection.b);
    const auto joins = [&](const ContactInterface& c) {
      return std::minmax(c.body0, c.body1) == pair;
    };
    double area = 0;
    for (const ContactInterface& c : model.interfaces)
      if (joins(c)) area += c.area;
    for (ContactInterface& c : model.interfaces) {
      if (!joins(c)) continue;
      c.mu = connection.mu;
      if (connection.bolts)
        c.tension = boltsAcross(*connection.bolts, c, area > 0 ? c.area / area : 1) *
                    connection.bolts->tension;
    }
  }

  for (int k = 0; k < static_cast<int>(model.interfaces.size()); ++k) {
    const ContactInterface& c = model.interfaces[k];
    model.parts[c.body1].interfaces.push_back(k);
    if (c.body0 == Interface::kGround) {
      model.parts[c.body1].on_ground = true;
    } else {
      model.parts[c.body0].interfaces.push_back(k);
      model.parts[c.body0].neighbours.push_back(c.body1);
      model.parts[c.body1].neighbours.push_back(c.body0);
    }
  }
  for (StabilityPart& sp : model.parts) {
    std::sort(sp.neighbours.begin(), sp.neighbours.end());
    sp.neighbours.erase(std::unique(sp.neighbours.begin(), sp.neighbours.end()),
                        sp.neighbours.end());
  }
  return model;
}

double boltsAcross(const Bolts& bolts, const ContactInterface& c, double share) {
  if (bolts.count > 0) return bolts.count * share;
  double extent = 0;
  for (const Vec3& p : c.vertices_W)
    for (const Vec3& q : c.vertices_W) extent = std::max(extent, (p - q).norm());
  return std::max(1.0, std::floor(extent / bolts.spacing + 1e-9));
}

}  // namespace baustelle
