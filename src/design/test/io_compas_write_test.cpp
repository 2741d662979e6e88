// compasAssemblyJson read back by the COMPAS importer (io_compas.cpp): the same blocks under the
// same keys, the same vertices in world coordinates (1e-9 m), the same supports; the layout of
// the envelopes is the samples' (tests/data/compas).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "design/generate.hpp"
#include "design/io.hpp"
#include "design/io_compas.hpp"

namespace baustelle {
namespace {

using nlohmann::json;

const std::string kCompasSamples = std::string(BAUSTELLE_SOURCE_DIR) + "/tests/data/compas/";

// Largest distance from a vertex of a to the nearest of b, and back (both parts at their targets).
double vertexSetDistance(const Design& a, int i, const Design& b, int j) {
  const std::vector<Vec3> va = a.worldVertices(i), vb = b.worldVertices(j);
  auto oneWay = [](const std::vector<Vec3>& from, const std::vector<Vec3>& to) {
    double worst = 0;
    for (const Vec3& p : from) {
      double best = std::numeric_limits<double>::infinity();
      for (const Vec3& q : to) best = std::min(best, (p - q).norm());
      worst = std::max(worst, best);
    }
    return worst;
  };
  return std::max(oneWay(va, vb), oneWay(vb, va));
}

// "xxxxxxxx-xxxx-4xxx-yxxx-xxxxxxxxxxxx", lower-case hex, y one of 8, 9, a, b (a version 4 UUID;
// no std::regex: GCC 12 warns inside it under the sanitizers).
bool isGuid(const std::string& s) {
  if (s.size() != 36) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
    const char c = s[i];
    if (dash != (c == '-')) return false;
    if (!dash && !((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return s[14] == '4' && std::string("89ab").find(s[19]) != std::string::npos;
}

CompasAssemblyExtras seeded(const std::string& seed) {
  CompasAssemblyExtras extras;
  extras.guid_seed = seed;
  return extras;
}

// The interfaces of `back` are those of `original`: as many between each pair of parts and with
// the ground, and each part-part one with the same polygon (its corners within 1e-9 m, in the
// same or the reverse order), area and normal (out of the lower-indexed part). The normal within
// 1e-6: the reader takes the polygon's Newell normal, the detector its contact plane's, and the
// samples' polygons are planar to a few 1e-7 (bridge.json).
void expectSameInterfaces(const Design& original, const Design& back, const std::string& name) {
  ASSERT_EQ(back.interfaces.size(), original.interfaces.size()) << name;
  const auto oriented = [](const Interface& f) {  // out of min(a, b)
    return f.b != Interface::kGround && f.a > f.b ? Vec3(-f.normal_W) : f.normal_W;
  };
  for (const Interface& f : original.interfaces) {
    const auto same = [&](const Interface& g) {
      if (std::minmax(f.a, f.b) != std::minmax(g.a, g.b)) return false;
      if (f.b == Interface::kGround) return g.b == Interface::kGround && g.a == f.a;
      if (g.polygon_W.size() != f.polygon_W.size()) return false;
      if (std::abs(g.area - f.area) > 1e-9 || (oriented(g) - oriented(f)).norm() > 1e-6)
        return false;
      for (const Vec3& p : f.polygon_W)
        if (std::none_of(g.polygon_W.begin(), g.polygon_W.end(),
                         [&](const Vec3& q) { return (p - q).norm() <= 1e-9; }))
          return false;
      return true;
    };
    EXPECT_EQ(std::count_if(back.interfaces.begin(), back.interfaces.end(), same),
              std::count_if(original.interfaces.begin(), original.interfaces.end(), same))
        << name << ": the interface of " << original.parts[f.a].id << " and "
        << (f.b == Interface::kGround ? "the ground" : original.parts[f.b].id);
  }
}

// The written data read back by the importer: same keys (ids), supports, vertices and
// interfaces.
void expectRoundTrip(const Design& original, const std::string& name) {
  const json doc = compasAssemblyJson(original, seeded(name));
  const Design back = parseDesign(doc.dump(), name + ".compas.json");
  ASSERT_EQ(back.size(), original.size()) << name;
  const std::vector<std::string> keys = compasNodeKeys(original);
  for (int i = 0; i < original.size(); ++i) {
    EXPECT_EQ(back.parts[i].id, keys[i]) << name;
    EXPECT_EQ(back.parts[i].ground, original.parts[i].ground) << name << " " << keys[i];
    EXPECT_EQ(back.parts[i].geometry.vertices.size(), original.parts[i].geometry.vertices.size())
        << name << " " << keys[i];
    EXPECT_LE(vertexSetDistance(original, i, back, i), 1e-9) << name << " " << keys[i];
    EXPECT_EQ(static_cast<bool>(back.parts[i].pieces), static_cast<bool>(original.parts[i].pieces))
        << name << " " << keys[i];
  }
  EXPECT_EQ(back.name, original.name);
  expectSameInterfaces(original, back, name);
}

TEST(CompasWrite, SamplesReadBackWithTheirKeysAndVertices) {
  // Convex cubes, concave-long's interlocking (non-convex) blocks, the shelf's U-shaped frame,
  // bridge's slightly twisted voussoirs (its meshes triangulated on load).
  for (const char* file : {"cubes.json", "concave-long.json", "shelf-s1.json", "bridge.json"}) {
    const Design d = loadDesign(kCompasSamples + file);
    expectRoundTrip(d, file);
    // A block's key is the file's key (the ids of a COMPAS design are its keys).
    for (int i = 0; i < d.size(); ++i) EXPECT_EQ(compasNodeKeys(d)[i], d.parts[i].id) << file;
  }
}

TEST(CompasWrite, GeneratedDesignsAreKeyedByIndexWithTheirIdsAsAttributes) {
  const Design wall = generateDesign("wall", {{"bricks", 3}, {"courses", 2}}, 1);
  expectRoundTrip(wall, "wall");
  const json doc = compasAssemblyJson(wall);
  const json& node = doc["data"]["graph"]["data"]["node"];
  const int n = wall.size();
  ASSERT_GT(n, 2);
  ASSERT_EQ(static_cast<int>(node.size()), n);
  EXPECT_EQ(node["0"]["part"], wall.parts[0].id);
  EXPECT_EQ(node["0"]["mass"], wall.parts[0].mass);
  EXPECT_EQ(node[std::to_string(n - 1)]["part"], wall.parts[n - 1].id);
  EXPECT_EQ(doc["data"]["graph"]["data"]["max_node"], n - 1);
  // Two bricks side by side touch: an edge between them, and adjacency both ways.
  const json& adjacency = doc["data"]["graph"]["data"]["adjacency"];
  EXPECT_FALSE(adjacency["0"].empty());
  for (const auto& [u, row] : adjacency.items())
    for (const auto& [v, value] : row.items()) EXPECT_TRUE(adjacency[v].contains(u)) << u << v;
  // Each edge holds its contact polygons as compas_cra stores them: Interface data with the
  // points, the area as "size" and a right-handed frame whose z axis is the normal.
  const json& edges = doc["data"]["graph"]["data"]["edge"];
  int written = 0;
  for (const auto& [u, row] : edges.items())
    for (const auto& [v, attributes] : row.items())
      for (const json& f : attributes.at("interfaces")) {
        ++written;
        EXPECT_EQ(f["dtype"], "compas_assembly.datastructures/Interface");
        const json& data = f["data"];
        const auto vec = [](const json& j) {
          return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
        };
        const json& frame = data["frame"]["data"];
        const Vec3 x = vec(frame["xaxis"]), y = vec(frame["yaxis"]);
        EXPECT_NEAR(x.norm(), 1, 1e-12);
        EXPECT_NEAR(y.norm(), 1, 1e-12);
        EXPECT_NEAR(x.dot(y), 0, 1e-12);
        EXPECT_GE(data["points"].size(), 3u);
        EXPECT_GT(data["size"].get<double>(), 0);
        EXPECT_LE((vec(frame["point"]) - vec(data["points"][0])).norm(), 1e-12);
        // The points lie in the frame's plane.
        for (const json& p : data["points"])
          EXPECT_NEAR((vec(p) - vec(frame["point"])).dot(x.cross(y)), 0, 1e-9) << u << "-" << v;
      }
  const auto part_part =
      std::count_if(wall.interfaces.begin(), wall.interfaces.end(),
                    [](const Interface& f) { return f.b != Interface::kGround; });
  EXPECT_EQ(written, part_part);
}

TEST(CompasWrite, EnvelopesMirrorTheSamples) {
  std::ifstream in(kCompasSamples + "cubes.json");
  const json sample = json::parse(in);
  const Design d = loadDesign(kCompasSamples + "cubes.json");
  CompasAssemblyExtras extras = seeded("cubes");
  extras.attributes = {{"extra", 1}};
  extras.node_defaults = {{"order", nullptr}};
  extras.node_attributes = {{{"order", 2}}, json::object(), json::object()};
  const json doc = compasAssemblyJson(d, extras);
  auto keysOf = [](const json& j) {
    std::set<std::string> out;
    for (const auto& [k, v] : j.items()) out.insert(k);
    return out;
  };
  EXPECT_EQ(keysOf(doc), keysOf(sample));
  EXPECT_EQ(doc["dtype"], sample["dtype"]);
  EXPECT_EQ(keysOf(doc["data"]), keysOf(sample["data"]));
  EXPECT_EQ(keysOf(doc["data"]["graph"]), keysOf(sample["data"]["graph"]));
  EXPECT_EQ(doc["data"]["graph"]["dtype"], sample["data"]["graph"]["dtype"]);
  const json& graph = doc["data"]["graph"]["data"];
  const json& sample_graph = sample["data"]["graph"]["data"];
  EXPECT_EQ(keysOf(graph), keysOf(sample_graph));
  const json& block = graph["node"]["0"]["block"];
  const json& sample_block = sample_graph["node"]["0"]["block"];
  EXPECT_EQ(keysOf(block), keysOf(sample_block));
  EXPECT_EQ(block["dtype"], sample_block["dtype"]);
  EXPECT_EQ(keysOf(block["data"]), keysOf(sample_block["data"]));
  EXPECT_TRUE(isGuid(block["guid"].get<std::string>())) << block["guid"];
  // The caller's additions, and the GUIDs are distinct and reproducible.
  EXPECT_EQ(doc["data"]["attributes"]["extra"], 1);
  EXPECT_EQ(graph["node"]["0"]["order"], 2);
  EXPECT_TRUE(graph["default_node_attributes"].contains("order"));
  EXPECT_NE(block["guid"], graph["node"]["1"]["block"]["guid"]);
  EXPECT_EQ(compasAssemblyJson(d, seeded("cubes"))["guid"],
            compasAssemblyJson(d, seeded("cubes"))["guid"]);
  extras.node_attributes = {json::object()};
  EXPECT_THROW(compasAssemblyJson(d, extras), std::invalid_argument);
  EXPECT_FALSE(isGuid("086b35ee-05bc-32b2-9fae-032a6802a87f"));  // version 3
  EXPECT_TRUE(isGuid(sample_block["guid"].get<std::string>()));
}

}  // namespace
}  // namespace baustelle
