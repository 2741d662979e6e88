#include "design/statistics.hpp"

#include <gtest/gtest.h>

#include "design/finalize.hpp"
#include "design/generate.hpp"

namespace baustelle {
namespace {

Part cube(const std::string& id, const Vec3& lo, double mass, bool ground) {
  Part part;
  part.id = id;
  part.geometry = convexHull(std::vector<Vec3>{
      Vec3(-0.5, -0.5, -0.5), Vec3(0.5, -0.5, -0.5), Vec3(0.5, 0.5, -0.5), Vec3(-0.5, 0.5, -0.5),
      Vec3(-0.5, -0.5, 0.5), Vec3(0.5, -0.5, 0.5), Vec3(0.5, 0.5, 0.5), Vec3(-0.5, 0.5, 0.5)});
  part.X_WP = Pose::Identity();
  part.X_WP.translation() = lo + Vec3::Constant(0.5);
  part.mass = mass;
  part.ground = ground;
  return part;
}

// Unit cubes: A and B side by side on the ground, C apart on the ground, D on A.
Design fourCubes() {
  Design d;
  d.name = "cubes";
  d.source = "test";
  d.parts = {cube("A", Vec3(0, 0, 0), 10, true), cube("B", Vec3(1, 0, 0), 20, true),
             cube("C", Vec3(5, 0, 0), 30, true), cube("D", Vec3(0, 0, 1), 40, false)};
  return d;
}

TEST(DesignStatistics, CountsOfAHandMadeDesign) {
  Design d = fourCubes();
  Interface ab;
  ab.a = 0;
  ab.b = 1;
  Interface ad;
  ad.a = 0;
  ad.b = 3;
  d.interfaces = {ab, ad};
  const DesignStatistics s = designStatistics(d);  // graph from the interfaces
  EXPECT_EQ(s.parts, 4);
  EXPECT_NEAR(s.extent_W.x(), 6, 1e-12);
  EXPECT_NEAR(s.extent_W.y(), 1, 1e-12);
  EXPECT_NEAR(s.apex, 2, 1e-12);
  EXPECT_NEAR(s.shell_area, 4.0, 1e-12);
  EXPECT_NEAR(s.face_area_min, 1.0, 1e-12);
  EXPECT_NEAR(s.face_area_max, 1.0, 1e-12);
  EXPECT_EQ(s.sides_histogram, (std::map<int, int>{{4, 4}}));
  EXPECT_NEAR(s.mean_degree, 1.0, 1e-12);  // degrees 2, 1, 0, 1
  EXPECT_EQ(s.ground_parts, 3);
  EXPECT_EQ(s.ground_groups, (std::vector<int>{2, 1}));
  EXPECT_FALSE(s.neighbour_graph_connected);
  EXPECT_NEAR(s.total_mass, 100, 1e-12);
  EXPECT_EQ(s.interfaces, 2);
  const std::string text = formatDesignStatistics(s);
  EXPECT_NE(text.find("2/1"), std::string::npos) << text;
  EXPECT_NE(text.find("NOT connected"), std::string::npos) << text;
}

TEST(DesignStatistics, FinalizedNeighboursGiveTheSameGroups) {
  Design d = fourCubes();
  finalizeDesign(d);
  const DesignStatistics s = designStatistics(d);
  // Within the neighbour distance B also touches D (along an edge): degrees 2, 2, 0, 2.
  EXPECT_NEAR(s.mean_degree, 1.5, 1e-12);
  EXPECT_EQ(s.ground_groups, (std::vector<int>{2, 1}));
  EXPECT_EQ(s.ground_interfaces, 3);
}

TEST(DesignStatistics, FaceAreaIsTheMeanOfTopAndBottom) {
  // A frustum of a square pyramid: bottom 1 x 1, top 2 x 2, height 0.1; its four sides are
  // smaller than either, so the face area is (1 + 4) / 2.
  Part p;
  p.id = "F";
  p.geometry = convexHull(std::vector<Vec3>{
      Vec3(-0.5, -0.5, 0), Vec3(0.5, -0.5, 0), Vec3(0.5, 0.5, 0), Vec3(-0.5, 0.5, 0),
      Vec3(-1, -1, 0.1), Vec3(1, -1, 0.1), Vec3(1, 1, 0.1), Vec3(-1, 1, 0.1)});
  p.mass = 1;
  p.ground = true;
  Design d;
  d.parts = {p};
  const DesignStatistics s = designStatistics(d);
  EXPECT_NEAR(s.shell_area, 2.5, 1e-12);
  EXPECT_EQ(s.sides_histogram, (std::map<int, int>{{4, 1}}));
  EXPECT_EQ(s.ground_groups, std::vector<int>{1});
  EXPECT_TRUE(s.neighbour_graph_connected);
}

TEST(DesignStatistics, TowerDegreesFromFinalize) {
  // One block per level: a plain stack, a path graph.
  const Design d = generateDesign("tower", {{"levels", 6}, {"blocks_per_level", 1}});
  const DesignStatistics s = designStatistics(d);
  EXPECT_NEAR(s.mean_degree, 2.0 * 5 / 6, 1e-12);
  EXPECT_TRUE(s.neighbour_graph_connected);
  EXPECT_EQ(s.ground_groups, std::vector<int>{1});
  EXPECT_EQ(s.interfaces, 5);
}

}  // namespace
}  // namespace baustelle
