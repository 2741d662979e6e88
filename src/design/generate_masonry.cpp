// Small masonry designs for tests and demonstrations: a running-bond wall, a semicircular arch on
// two piers, a dome of voussoir rings and a stacked block tower. Parts touch exactly (shared or
// coplanar faces), so every contact is an exact interface.

#include <cmath>

#include <fmt/format.h>

#include "design/generate_detail.hpp"

namespace baustelle::generate_detail {

namespace {

/// Parts from world-frame geometry with their exact contacts; z_axes[i] is z_P of part i and
/// x_hints[i] the direction x_P is taken from.
Design assemble(const std::vector<ConvexPolytope>& geometry_W, const std::vector<Vec3>& z_axes,
                const std::vector<Vec3>& x_hints, double density) {
  Design design;
  std::vector<bool> ground;
  design.interfaces = contactInterfaces(geometry_W, ground);
  const int n = static_cast<int>(geometry_W.size());
  for (int i = 0; i < n; ++i) {
    design.parts.push_back(makePart(partId(i, n), geometry_W[i], z_axes[i],
                                    density * volume(geometry_W[i]), ground[i], x_hints[i]));
  }
  return design;
}

Design assembleAxisAligned(const std::vector<ConvexPolytope>& geometry_W, double density) {
  const std::vector<Vec3> z(geometry_W.size(), Vec3::UnitZ()), x(geometry_W.size(), Vec3::UnitX());
  return assemble(geometry_W, z, x, density);
}

}  // namespace

std::vector<ParamInfo> wallParams() {
  return {
      {"bricks", 8, "full bricks per even course (odd courses: bricks - 1 and two halves)", "", 1,
       1000, true},
      {"courses", 6, "number of courses", "", 1, 1000, true},
      {"brick_length", 0.5, "brick length (along the wall, x)", "m", 0.01, 10, false},
      {"brick_depth", 0.25, "brick depth (across the wall, y)", "m", 0.01, 10, false},
      {"brick_height", 0.2, "brick height", "m", 0.01, 10, false},
      {"density", 2000, "material density", "kg/m^3", 1, 20000, false},
  };
}

// Running bond centred on the origin along x: even courses hold `bricks` full bricks, odd
// courses a half brick at each end and bricks - 1 full ones, so the ends stay flush.
Design generateWall(const ParamValues& p, uint64_t /*seed*/) {
  const int bricks = p.integer("bricks"), courses = p.integer("courses");
  const double L = p["brick_length"], D = p["brick_depth"], h = p["brick_height"];
  const double x0 = -0.5 * bricks * L;
  std::vector<ConvexPolytope> geometry;
  for (int c = 0; c < courses; ++c) {
    std::vector<double> joints;  // x of the head joints, ends included
    joints.push_back(x0);
    if (c % 2 == 1) joints.push_back(x0 + 0.5 * L);
    for (int k = 1; k < bricks; ++k) joints.push_back(x0 + (c % 2 == 1 ? k + 0.5 : k) * L);
    joints.push_back(x0 + bricks * L);
    for (size_t k = 0; k + 1 < joints.size(); ++k) {
      geometry.push_back(
          boxPolytope(Vec3(joints[k], -0.5 * D, c * h), Vec3(joints[k + 1], 0.5 * D, (c + 1) * h)));
    }
  }
  return assembleAxisAligned(geometry, p["density"]);
}

std::vector<ParamInfo> archParams() {
  return {
      {"span", 4.0, "clear span (inner diameter of the semicircle)", "m", 0.1, 100, false},
      {"thickness", 0.4, "radial thickness of the voussoirs (and pier width)", "m", 0.01, 10,
       false},
      {"depth", 0.6, "depth of the arch (along y)", "m", 0.01, 10, false},
      {"voussoirs", 11, "number of voussoirs (odd: a keystone at the crown)", "", 3, 1000, true},
      {"pier_height", 1.0, "height of the two piers (0: the arch springs from the ground)", "m", 0,
       100, false},
      {"density", 2400, "material density", "kg/m^3", 1, 20000, false},
  };
}

// The arch lies in the xz-plane, centred on x = 0, springing at z = pier_height. Voussoir k spans
// the angles [k, k + 1] * pi / voussoirs; joints are radial, so neighbours share faces exactly.
// Parts: the voussoirs from the +x springer to the -x springer, then the +x and -x piers.
Design generateArch(const ParamValues& p, uint64_t /*seed*/) {
  const int n = p.integer("voussoirs");
  const double r = 0.5 * p["span"], R = r + p["thickness"], D = p["depth"];
  const double zs = p["pier_height"];
  std::vector<double> c(n + 1), s(n + 1);
  for (int k = 0; k <= n; ++k) {
    c[k] = std::cos(M_PI * k / n);
    s[k] = std::sin(M_PI * k / n);
  }
  c[n] = -1;  // exact horizontal beds at both springers
  s[n] = 0;
  std::vector<ConvexPolytope> geometry;
  std::vector<Vec3> z_axes, x_hints;
  for (int k = 0; k < n; ++k) {
    auto at = [&](double radius, int m, double y) {
      return Vec3(radius * c[m], y, zs + radius * s[m]);
    };
    const std::array<Vec3, 4> front = {at(r, k, -0.5 * D), at(R, k, -0.5 * D),
                                       at(R, k + 1, -0.5 * D), at(r, k + 1, -0.5 * D)};
    const std::array<Vec3, 4> back = {at(r, k, 0.5 * D), at(R, k, 0.5 * D), at(R, k + 1, 0.5 * D),
                                      at(r, k + 1, 0.5 * D)};
    geometry.push_back(hexahedron(front, back));
    const double mid = M_PI * (k + 0.5) / n;
    z_axes.emplace_back(std::cos(mid), 0, std::sin(mid));
    x_hints.push_back(Vec3::UnitY());
  }
  if (zs > 0) {
    for (double side : {1.0, -1.0}) {
      const double x_in = side * r, x_out = side * R;
      geometry.push_back(boxPolytope(Vec3(std::min(x_in, x_out), -0.5 * D, 0),
                                     Vec3(std::max(x_in, x_out), 0.5 * D, zs)));
      z_axes.push_back(Vec3::UnitZ());
      x_hints.push_back(Vec3::UnitX());
    }
  }
  return assemble(geometry, z_axes, x_hints, p["density"]);
}

std::vector<ParamInfo> domeParams() {
  return {
      {"radius", 3.0, "inner radius of the hemisphere", "m", 0.1, 100, false},
      {"thickness", 0.3, "radial thickness of the voussoirs", "m", 0.01, 10, false},
      {"rings", 6, "number of rings (courses) from the ground to the oculus", "", 1, 200, true},
      {"segments", 16, "voussoirs per ring", "", 3, 1000, true},
      {"oculus", 15, "half-angle of the opening at the top, from the vertical", "deg", 1, 80,
       false},
      {"density", 2000, "material density", "kg/m^3", 1, 20000, false},
  };
}

// A hemisphere centred on the origin. Ring k spans the elevations [k, k + 1] * (90 deg - oculus)
// / rings; bed joints are cones through the centre (planar between adjacent corners), head
// joints meridian planes. Segments are aligned from ring to ring so bed faces are shared exactly
// (staggering them would make the planar beds of adjacent rings cross). Parts: ring by ring from
// the ground, counter-clockwise from +x.
Design generateDome(const ParamValues& p, uint64_t /*seed*/) {
  const int rings = p.integer("rings"), segments = p.integer("segments");
  const double r = p["radius"], R = r + p["thickness"];
  const double top = (90.0 - p["oculus"]) * M_PI / 180.0;
  std::vector<double> ce(rings + 1), se(rings + 1), ca(segments + 1), sa(segments + 1);
  for (int k = 0; k <= rings; ++k) {
    ce[k] = std::cos(top * k / rings);
    se[k] = std::sin(top * k / rings);
  }
  for (int m = 0; m <= segments; ++m) {
    ca[m] = std::cos(2 * M_PI * m / segments);
    sa[m] = std::sin(2 * M_PI * m / segments);
  }
  ca[segments] = ca[0];
  sa[segments] = sa[0];
  std::vector<ConvexPolytope> geometry;
  std::vector<Vec3> z_axes, x_hints;
  for (int k = 0; k < rings; ++k) {
    for (int m = 0; m < segments; ++m) {
      auto at = [&](double radius, int e, int a) {
        return Vec3(radius * ce[e] * ca[a], radius * ce[e] * sa[a], radius * se[e]);
      };
      const std::array<Vec3, 4> bed = {at(r, k, m), at(R, k, m), at(R, k, m + 1), at(r, k, m + 1)};
      const std::array<Vec3, 4> head = {at(r, k + 1, m), at(R, k + 1, m), at(R, k + 1, m + 1),
                                        at(r, k + 1, m + 1)};
      geometry.push_back(hexahedron(bed, head));
      const double e = top * (k + 0.5) / rings, a = 2 * M_PI * (m + 0.5) / segments;
      z_axes.emplace_back(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      x_hints.emplace_back(-std::sin(a), std::cos(a), 0);
    }
  }
  return assemble(geometry, z_axes, x_hints, p["density"]);
}

std::vector<ParamInfo> towerParams() {
  return {
      {"levels", 10, "number of levels", "", 1, 1000, true},
      {"blocks_per_level", 3, "blocks side by side in each level", "", 1, 100, true},
      {"block_width", 0.3, "block width; the length is blocks_per_level * width", "m", 0.01, 10,
       false},
      {"block_height", 0.2, "block height", "m", 0.01, 10, false},
      {"density", 500, "material density", "kg/m^3", 1, 20000, false},
  };
}

// Square levels centred on the z axis; even levels run along x, odd levels along y (with one
// block per level the blocks are square in plan and simply stacked). Parts level by level.
Design generateTower(const ParamValues& p, uint64_t /*seed*/) {
  const int levels = p.integer("levels"), per = p.integer("blocks_per_level");
  const double w = p["block_width"], h = p["block_height"], half = 0.5 * per * w;
  std::vector<ConvexPolytope> geometry;
  for (int l = 0; l < levels; ++l) {
    for (int b = 0; b < per; ++b) {
      const double a0 = -half + b * w, a1 = -half + (b + 1) * w;
      const Vec3 lo = l % 2 == 0 ? Vec3(-half, a0, l * h) : Vec3(a0, -half, l * h);
      const Vec3 hi = l % 2 == 0 ? Vec3(half, a1, (l + 1) * h) : Vec3(a1, half, (l + 1) * h);
      geometry.push_back(boxPolytope(lo, hi));
    }
  }
  return assembleAxisAligned(geometry, p["density"]);
}

}  // namespace baustelle::generate_detail
