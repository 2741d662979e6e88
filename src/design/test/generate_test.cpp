#include "design/generate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "core/error.hpp"
#include "design/finalize.hpp"
#include "design/statistics.hpp"
#include "geometry/distance.hpp"

namespace baustelle {
namespace {

std::vector<ConvexPolytope> worldGeometry(const Design& d) {
  std::vector<ConvexPolytope> out;
  for (const Part& p : d.parts) out.push_back(transformed(p.geometry, p.X_WP));
  return out;
}

/// Deepest penetration over all pairs whose boxes overlap, by exact signed distance (GJK/EPA).
double deepestOverlap(const Design& d) {
  std::vector<Shape> shapes;
  std::vector<Aabb> boxes;
  for (const Part& p : d.parts) {
    shapes.emplace_back(Convex{std::make_shared<const ConvexPolytope>(p.geometry)});
    boxes.push_back(boundingBox(p.geometry, p.X_WP));
  }
  double deepest = 0;
  for (int i = 0; i < d.size(); ++i) {
    for (int j = i + 1; j < d.size(); ++j) {
      if (!boxes[i].overlaps(boxes[j])) continue;
      const SignedDistance sd =
          signedDistance(shapes[i], d.parts[i].X_WP, shapes[j], d.parts[j].X_WP);
      deepest = std::max(deepest, -sd.distance);
    }
  }
  return deepest;
}

void expectValidParts(const Design& d) {
  for (const Part& p : d.parts) {
    const ConvexityReport r = checkConvexity(p.geometry, 1e-9);
    EXPECT_TRUE(r.valid()) << p.id << ": " << r.problem;
    // The part frame sits at the volume centroid and is a rotation.
    EXPECT_LT(volumeCentroid(p.geometry).norm(), 1e-9) << p.id;
    EXPECT_LT((p.X_WP.linear().transpose() * p.X_WP.linear() - Mat3::Identity()).norm(), 1e-12);
    EXPECT_GT(p.mass, 0) << p.id;
  }
}

/// Signed distance of q from the boundary of the convex polytope (> 0 outside, < 0 inside).
double boundaryDistance(const ConvexPolytope& poly, const Vec3& q) {
  double d = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < static_cast<int>(poly.faces.size()); ++f) {
    d = std::max(d, faceNormal(poly, f).dot(q - poly.vertices[poly.faces[f][0]]));
  }
  return d;
}

/// How far polygon is from being one face of poly (largest corner mismatch; inf if no face has
/// as many corners).
double faceMismatch(const ConvexPolytope& poly, const std::vector<Vec3>& polygon) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& face : poly.faces) {
    if (face.size() != polygon.size()) continue;
    double worst = 0;
    for (const Vec3& q : polygon) {
      double nearest = std::numeric_limits<double>::infinity();
      for (int v : face) nearest = std::min(nearest, (poly.vertices[v] - q).norm());
      worst = std::max(worst, nearest);
    }
    best = std::min(best, worst);
  }
  return best;
}

/// Every interface polygon lies on the surfaces of both its parts (or on z = 0), has the stated
/// area, b lies on the normal's side and a on the other. With whole_faces, the polygon is also a
/// complete face of a and of b (exactly shared faces).
void expectExactInterfaces(const Design& d, double tol, bool whole_faces) {
  const std::vector<ConvexPolytope> W = worldGeometry(d);
  for (const Interface& c : d.interfaces) {
    ASSERT_GE(c.polygon_W.size(), 3u);
    const std::string pair =
        d.parts[c.a].id + " / " + (c.b == Interface::kGround ? "ground" : d.parts[c.b].id);
    Vec3 twice_area = Vec3::Zero();
    for (size_t k = 0; k < c.polygon_W.size(); ++k) {
      twice_area += c.polygon_W[k].cross(c.polygon_W[(k + 1) % c.polygon_W.size()]);
    }
    EXPECT_NEAR(0.5 * twice_area.dot(c.normal_W), c.area, 1e-9) << pair;  // CCW about normal
    EXPECT_GT(c.area, 0) << pair;
    for (const Vec3& q : c.polygon_W) EXPECT_NEAR(boundaryDistance(W[c.a], q), 0, tol) << pair;
    if (c.b == Interface::kGround) {
      for (const Vec3& q : c.polygon_W) EXPECT_NEAR(q.z(), 0, tol) << pair;
      EXPECT_NEAR(c.normal_W.z(), 1, 1e-12);
      continue;
    }
    for (const Vec3& q : c.polygon_W) EXPECT_NEAR(boundaryDistance(W[c.b], q), 0, tol) << pair;
    if (whole_faces) {
      EXPECT_LT(faceMismatch(W[c.a], c.polygon_W), tol) << pair;
      EXPECT_LT(faceMismatch(W[c.b], c.polygon_W), tol) << pair;
    }
    const Vec3& o = c.polygon_W[0];
    for (const Vec3& v : W[c.b].vertices) EXPECT_GT(c.normal_W.dot(v - o), -tol) << pair;
    for (const Vec3& v : W[c.a].vertices) EXPECT_LT(c.normal_W.dot(v - o), tol) << pair;
  }
}

class DefaultPavilion : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    design_ = std::make_unique<Design>(generateDesign("buga", {}, 1));
  }
  static void TearDownTestSuite() { design_.reset(); }
  static std::unique_ptr<Design> design_;
};
std::unique_ptr<Design> DefaultPavilion::design_;

TEST_F(DefaultPavilion, MatchesTheShellOfDesignSection8) {
  const Design& d = *design_;
  const DesignStatistics s = designStatistics(d);
  EXPECT_EQ(d.size(), 376);
  EXPECT_EQ(d.source, "generator:buga");
  EXPECT_NEAR(s.extent_W.x(), 32.0, 0.05 * 32.0);
  EXPECT_NEAR(s.extent_W.y(), 25.0, 0.05 * 25.0);
  EXPECT_NEAR(s.apex, 7.0, 0.3);
  EXPECT_NEAR(s.shell_area, 600.0, 0.05 * 600.0);
  EXPECT_TRUE(s.neighbour_graph_connected);
  EXPECT_EQ(s.ground_groups.size(), 3u);
  // The arch cut at 270 deg is the plane y = -10: the shell ends on it.
  EXPECT_NEAR(d.bounds().lo.y(), -10.0, 1e-9);
  // Mostly hexagons, as a relaxed Voronoi-like tessellation should be.
  EXPECT_GT(s.sides_histogram.at(6), d.size() / 2);
}

TEST_F(DefaultPavilion, CassettesAreConvexSlabsOfTheGivenThickness) {
  const Design& d = *design_;
  expectValidParts(d);
  double mass = 0, mean_area = 0;
  for (const Part& p : d.parts) {
    // Top and bottom faces: the two faces with normals +-z_P, t = 0.35 m apart.
    int top = -1, bottom = -1;
    for (int f = 0; f < static_cast<int>(p.geometry.faces.size()); ++f) {
      const Vec3 n = faceNormal(p.geometry, f);
      if (n.z() > 1 - 1e-9) top = f;
      if (n.z() < -1 + 1e-9) bottom = f;
    }
    ASSERT_GE(top, 0) << p.id;
    ASSERT_GE(bottom, 0) << p.id;
    const double t = faceCentroid(p.geometry, top).z() - faceCentroid(p.geometry, bottom).z();
    EXPECT_NEAR(t, 0.35, 1e-9) << p.id;
    // Mass is 37 kg per m^2 of mid-surface. The face area is quadratic in the offset, so the
    // mean of top and bottom exceeds the mid-surface by O(t^2): most at feet by an arch, where
    // two boundary planes meet at a sharp corner.
    const double mid = 0.5 * (faceArea(p.geometry, top) + faceArea(p.geometry, bottom));
    EXPECT_NEAR(p.mass / 37.0, mid, 0.02 * mid) << p.id;
    mass += p.mass;
    mean_area += mid;
  }
  EXPECT_NEAR(mass / 37.0, mean_area, 0.002 * mean_area);
}

TEST_F(DefaultPavilion, NoTwoCassettesOverlap) { EXPECT_LT(deepestOverlap(*design_), 1e-3); }

TEST_F(DefaultPavilion, SharedSideFacesCoincideExactly) {
  const Design& d = *design_;
  expectExactInterfaces(d, 1e-9, true);
  // Every neighbour pair the generator knows shares a face; a cassette has 3 to 9 of them.
  int shared = 0;
  for (const Interface& c : d.interfaces) shared += c.b != Interface::kGround;
  EXPECT_GT(shared, 2 * d.size());
  for (int i = 0; i < d.size(); ++i) {
    EXPECT_GE(d.neighbours[i].size(), 2u) << d.parts[i].id;
    EXPECT_LE(d.neighbours[i].size(), 10u) << d.parts[i].id;
  }
}

TEST_F(DefaultPavilion, GroundPartsStandOnTheGround) {
  const Design& d = *design_;
  std::vector<bool> has_ground_face(d.size(), false);
  for (const Interface& c : d.interfaces) {
    if (c.b == Interface::kGround) has_ground_face[c.a] = true;
  }
  for (int i = 0; i < d.size(); ++i) {
    const Aabb box = boundingBox(d.parts[i].geometry, d.parts[i].X_WP);
    EXPECT_GT(box.lo.z(), -1e-9) << d.parts[i].id;
    EXPECT_EQ(d.parts[i].ground, has_ground_face[i]) << d.parts[i].id;
    if (d.parts[i].ground) {
      EXPECT_NEAR(box.lo.z(), 0, 1e-9) << d.parts[i].id;
    } else {
      EXPECT_GT(box.lo.z(), 1e-6) << d.parts[i].id;
    }
  }
  // The feet lie on the footprint ellipse q = 1 (a = 16.5, b = 15), outside the arch cuts.
  for (int i : d.groundParts()) {
    const Vec3 c = d.parts[i].X_WP.translation();
    const double q = std::pow(c.x() / 16.5, 2) + std::pow(c.y() / 15.0, 2);
    EXPECT_GT(q, 0.8) << d.parts[i].id;
    EXPECT_LT(q, 1.1) << d.parts[i].id;
  }
}

TEST(Generate, SameSeedSameDesignOtherSeedOtherDesign) {
  const GeneratorParams small = {{"cells", 80}, {"lloyd_iterations", 4}};
  const Design a = generateDesignUnfinalized("buga", small, 7);
  const Design b = generateDesignUnfinalized("buga", small, 7);
  const Design c = generateDesignUnfinalized("buga", small, 8);
  ASSERT_EQ(a.size(), 80);
  ASSERT_EQ(b.size(), 80);
  ASSERT_EQ(c.size(), 80);
  bool identical = true, same_as_other = true;
  for (int i = 0; i < a.size(); ++i) {
    identical = identical && a.parts[i].X_WP.matrix() == b.parts[i].X_WP.matrix() &&
                a.parts[i].geometry.vertices == b.parts[i].geometry.vertices;
    same_as_other = same_as_other &&
                    (a.parts[i].X_WP.translation() - c.parts[i].X_WP.translation()).norm() < 1e-6;
  }
  EXPECT_TRUE(identical);
  EXPECT_FALSE(same_as_other);
}

TEST(Generate, SmallShellsAreValidForSeveralSeeds) {
  for (uint64_t seed : {2, 3, 4}) {
    const Design d = generateDesign("buga", {{"cells", 120}, {"lloyd_iterations", 15}}, seed);
    EXPECT_EQ(d.size(), 120);
    expectValidParts(d);
    expectExactInterfaces(d, 1e-9, true);
    EXPECT_EQ(designStatistics(d).ground_groups.size(), 3u) << "seed " << seed;
  }
}

TEST(Generate, ParameterErrorsNameGeneratorAndProblem) {
  try {
    generateDesign("buga", {{"cels", 10}});
    FAIL() << "no error for an unknown parameter";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<generator:buga>");
    EXPECT_EQ(e.where(), "--param");
    EXPECT_NE(std::string(e.what()).find("cels"), std::string::npos) << e.what();
  }
  EXPECT_THROW(generateDesign("buga", {{"thickness", -0.1}}), InputError);
  EXPECT_THROW(generateDesign("buga", {{"cells", 10.5}}), InputError);
  EXPECT_THROW(generateDesign("buga", {{"beta", 1.5}}), InputError);
  EXPECT_THROW(generateDesign("wall", {{"bricks", 0}}), InputError);
  EXPECT_THROW(generateDesign("dome", {{"oculus", std::nan("")}}), InputError);
  EXPECT_THROW(generateDesign("pyramid"), InputError);
  EXPECT_THROW(generatorParams("pyramid"), InputError);
}

TEST(Generate, ExplicitDefaultsChangeNothing) {
  for (const std::string& name : generatorNames()) {
    GeneratorParams defaults;
    for (const ParamInfo& info : generatorParams(name)) {
      EXPECT_FALSE(info.meaning.empty()) << name << "." << info.name;
      EXPECT_GE(info.default_value, info.min) << name << "." << info.name;
      EXPECT_LE(info.default_value, info.max) << name << "." << info.name;
      defaults[info.name] = info.default_value;
    }
    // A smaller shell keeps the test fast; DefaultPavilion covers the default cell count.
    const GeneratorParams few = name == "buga"
                                    ? GeneratorParams{{"lloyd_iterations", 3}, {"cells", 100}}
                                    : GeneratorParams{};
    for (const auto& [key, value] : few) defaults[key] = value;
    const Design a = generateDesignUnfinalized(name, few, 3);
    const Design b = generateDesignUnfinalized(name, defaults, 3);
    ASSERT_EQ(a.size(), b.size()) << name;
    for (int i = 0; i < a.size(); ++i)
      EXPECT_EQ(a.parts[i].X_WP.matrix(), b.parts[i].X_WP.matrix());
  }
}

TEST(Generate, WallIsARunningBond) {
  const int bricks = 5, courses = 4;
  const double L = 0.4, D = 0.2, h = 0.1, rho = 1800;
  const Design d = generateDesign("wall", {{"bricks", bricks},
                                           {"courses", courses},
                                           {"brick_length", L},
                                           {"brick_depth", D},
                                           {"brick_height", h},
                                           {"density", rho}});
  // Even courses: 5 full bricks; odd courses: 4 full and 2 halves.
  EXPECT_EQ(d.size(), 2 * bricks + 2 * (bricks + 1));
  expectValidParts(d);
  EXPECT_LT(deepestOverlap(d), 1e-9);
  expectExactInterfaces(d, 1e-9, false);
  const DesignStatistics s = designStatistics(d);
  EXPECT_NEAR(s.total_mass, rho * bricks * L * D * h * courses, 1e-9);
  EXPECT_NEAR(s.extent_W.x(), bricks * L, 1e-12);
  EXPECT_NEAR(s.apex, courses * h, 1e-12);
  EXPECT_EQ(s.ground_parts, bricks);
  EXPECT_EQ(s.ground_groups, std::vector<int>{bricks});
  // Head joints: 4 per even course, 5 per odd; bed joints: 2 per brick of the upper even/odd
  // course pair (every full brick straddles two below, halves sit on one).
  const int head = 2 * (bricks - 1) + 2 * bricks;
  const int bed = (courses - 1) * 2 * bricks;
  EXPECT_EQ(s.interfaces, head + bed);
  for (const Part& p : d.parts) {
    if (p.ground) {
      EXPECT_NEAR(p.X_WP.translation().z(), 0.5 * h, 1e-12);
    }
  }
}

TEST(Generate, ArchVoussoirsOnTwoPiers) {
  const int n = 9;
  const double span = 3.0, t = 0.3, depth = 0.5, pier = 0.8;
  const Design d = generateDesign("arch", {{"voussoirs", n},
                                           {"span", span},
                                           {"thickness", t},
                                           {"depth", depth},
                                           {"pier_height", pier}});
  EXPECT_EQ(d.size(), n + 2);
  expectValidParts(d);
  EXPECT_LT(deepestOverlap(d), 1e-9);
  expectExactInterfaces(d, 1e-9, false);
  const DesignStatistics s = designStatistics(d);
  EXPECT_EQ(s.ground_parts, 2);
  EXPECT_TRUE(d.parts[n].ground && d.parts[n + 1].ground);
  EXPECT_EQ(s.interfaces, (n - 1) + 2);
  // The keystone (odd n) is flat on top: its outer chord spans the crown.
  EXPECT_NEAR(s.apex, pier + (0.5 * span + t) * std::cos(M_PI / (2 * n)), 1e-9);
  EXPECT_NEAR(s.extent_W.x(), span + 2 * t, 1e-9);
  // Volume of the polygonal half ring: n trapezoids of angle pi/n, plus the piers.
  const double r = 0.5 * span, R = r + t;
  const double ring = n * 0.5 * (R * R - r * r) * std::sin(M_PI / n) * depth;
  EXPECT_NEAR(s.total_mass, 2400 * (ring + 2 * t * depth * pier), 1e-6);
  // Without piers the springers stand on the ground.
  const Design bare = generateDesign("arch", {{"voussoirs", n}, {"pier_height", 0}});
  EXPECT_EQ(bare.size(), n);
  EXPECT_TRUE(bare.parts[0].ground && bare.parts[n - 1].ground);
  EXPECT_EQ(designStatistics(bare).ground_parts, 2);
}

TEST(Generate, DomeRingsOfVoussoirs) {
  const int rings = 4, segments = 10;
  const double r = 2.0, t = 0.25, oculus = 20;
  const Design d = generateDesign("dome", {{"rings", rings},
                                           {"segments", segments},
                                           {"radius", r},
                                           {"thickness", t},
                                           {"oculus", oculus}});
  EXPECT_EQ(d.size(), rings * segments);
  expectValidParts(d);
  EXPECT_LT(deepestOverlap(d), 1e-9);
  expectExactInterfaces(d, 1e-9, true);
  const DesignStatistics s = designStatistics(d);
  EXPECT_EQ(s.ground_parts, segments);  // the first ring
  EXPECT_EQ(s.ground_groups, std::vector<int>{segments});
  EXPECT_EQ(s.interfaces, rings * segments + (rings - 1) * segments);
  EXPECT_NEAR(s.apex, (r + t) * std::sin((90 - oculus) * M_PI / 180), 1e-9);
  for (int i = 0; i < segments; ++i) EXPECT_TRUE(d.parts[i].ground);
}

TEST(Generate, TowerOfAlternatingLevels) {
  const int levels = 5, per = 3;
  const double w = 0.2, h = 0.1;
  const Design d = generateDesign(
      "tower",
      {{"levels", levels}, {"blocks_per_level", per}, {"block_width", w}, {"block_height", h}});
  EXPECT_EQ(d.size(), levels * per);
  expectValidParts(d);
  EXPECT_LT(deepestOverlap(d), 1e-9);
  expectExactInterfaces(d, 1e-9, false);
  const DesignStatistics s = designStatistics(d);
  EXPECT_EQ(s.ground_parts, per);
  EXPECT_NEAR(s.apex, levels * h, 1e-12);
  // Side contacts within a level, and every block crosses every block of the next level.
  EXPECT_EQ(s.interfaces, levels * (per - 1) + (levels - 1) * per * per);
  EXPECT_NEAR(s.total_mass, 500 * levels * per * w * (per * w) * h, 1e-9);
}

}  // namespace
}  // namespace baustelle
