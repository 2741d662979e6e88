#include "assembly/insertion.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace baustelle {

namespace {

constexpr double kTight = 1e-9;     // |d . n| below this: n is tight at d
constexpr double kParallel = 1e-9;  // normals this close (1 - cos) are one
constexpr double kTiny = 1e-12;     // vectors shorter than this have no direction

/// How good a candidate direction is: feasible (every d . n >= -kTight), then fewer tight
/// normals (a direction in the relative interior of a degenerate cone has exactly its implicit
/// equalities tight), then depth, then height (the cranes lower from above).
struct Score {
  bool feasible = false;
  int tight = 0;
  double depth = 0;
  double height = 0;
};

Score scoreOf(const Vec3& d, std::span<const Vec3> normals) {
  Score s;
  s.feasible = true;
  s.depth = 1;
  s.height = d.z();
  for (const Vec3& n : normals) {
    const double v = n.dot(d);
    if (v < -kTight) s.feasible = false;
    if (std::abs(v) <= kTight) {
      ++s.tight;
    } else {
      s.depth = std::min(s.depth, v);
    }
  }
  return s;
}

bool better(const Score& a, const Score& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.tight != b.tight) return a.tight < b.tight;
  if (std::abs(a.depth - b.depth) > 1e-12) return a.depth > b.depth;
  return a.height > b.height + 1e-12;
}

/// Unit normals without (near) duplicates.
std::vector<Vec3> distinct(std::span<const Vec3> normals) {
  std::vector<Vec3> out;
  for (const Vec3& n : normals) {
    const Vec3 u = n.normalized();
    bool seen = false;
    for (const Vec3& v : out) seen = seen || 1 - u.dot(v) < kParallel;
    if (!seen) out.push_back(u);
  }
  return out;
}

/// The candidate directions of the file comment: the optimum of the interior problem (one, two
/// or three active normals at equal values), of a cone in the plane perpendicular to a normal
/// (its in-plane projections, equal-value pairs, a basis), of a cone on a line (cross products).
std::vector<Vec3> candidates(const std::vector<Vec3>& n) {
  std::vector<Vec3> out = {Vec3::UnitZ()};
  auto add = [&](const Vec3& v) {
    if (v.norm() > kTiny) {
      out.push_back(v.normalized());
    }
  };
  const int m = static_cast<int>(n.size());
  for (int i = 0; i < m; ++i) {
    add(n[i]);
    for (int j = i + 1; j < m; ++j) {
      add(n[i] + n[j]);
      add(n[i].cross(n[j]));
      add(-n[i].cross(n[j]));
      for (int k = j + 1; k < m; ++k) {
        // N d = (1, 1, 1) by Cramer's rule: d = (n_j x n_k + n_k x n_i + n_i x n_j) / det N.
        const double det = n[i].dot(n[j].cross(n[k]));
        if (std::abs(det) > 1e-9)
          add((n[j].cross(n[k]) + n[k].cross(n[i]) + n[i].cross(n[j])) / det);
      }
    }
  }
  for (const Vec3& u : n) {  // the plane perpendicular to u
    const auto inPlane = [&](const Vec3& v) { return v - v.dot(u) * u; };
    add(inPlane(Vec3::UnitZ()));
    const Vec3 a = u.unitOrthogonal(), b = u.cross(a);
    for (const Vec3& v : {a, b, Vec3(-a), Vec3(-b)}) add(v);
    for (int k = 0; k < m; ++k) {
      add(inPlane(n[k]));
      for (int l = k + 1; l < m; ++l) {
        add(u.cross(n[k] - n[l]));
        add(-u.cross(n[k] - n[l]));
      }
    }
  }
  return out;
}

}  // namespace

ConeDirection deepestDirection(std::span<const Vec3> normals) {
  const std::vector<Vec3> n = distinct(normals);
  ConeDirection out;
  Score best;
  bool any = false;
  for (const Vec3& d : candidates(n)) {
    const Score s = scoreOf(d, n);
    if (!any || better(s, best)) {
      best = s;
      out.d = d;
      any = true;
    }
  }
  out.blocked = !best.feasible;
  out.depth = best.feasible ? best.depth : 0;
  out.tight = best.feasible ? best.tight : 0;
  return out;
}

Insertion insertionOf(const Design& design, int part, std::span<const char> placed) {
  Insertion ins;
  std::vector<int> contact_of_normal;
  for (const Interface& f : design.interfaces) {
    int other = -2;
    Vec3 n = f.normal_W;  // from a into b
    if (f.b == Interface::kGround) {
      if (f.a == part) other = Interface::kGround;
    } else if (f.b == part && placed[f.a]) {
      other = f.a;
    } else if (f.a == part && placed[f.b]) {
      other = f.b;
      n = -n;
    }
    if (other == -2) continue;
    ins.normals.push_back(n);
    contact_of_normal.push_back(other);
    if (std::find(ins.contacts.begin(), ins.contacts.end(), other) == ins.contacts.end())
      ins.contacts.push_back(other);
  }
  ins.cone = deepestDirection(ins.normals);
  if (!ins.cone.blocked) return ins;
  // A smallest blocking set: drop every contact without which the rest still blocks.
  std::vector<int> keep = ins.contacts;
  for (const int c : ins.contacts) {
    std::vector<Vec3> rest;
    for (std::size_t k = 0; k < ins.normals.size(); ++k)
      if (contact_of_normal[k] != c &&
          std::find(keep.begin(), keep.end(), contact_of_normal[k]) != keep.end())
        rest.push_back(ins.normals[k]);
    if (deepestDirection(rest).blocked) std::erase(keep, c);
  }
  ins.blockers = keep;
  return ins;
}

std::string namesOf(const Design& design, std::span<const int> parts) {
  std::string out;
  for (const int p : parts) {
    if (!out.empty()) out += ", ";
    out += p == Interface::kGround ? std::string("ground") : design.parts[p].id;
  }
  return out;
}

}  // namespace baustelle
