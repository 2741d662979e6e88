#include "design/io.hpp"
#include "geometry/distance.hpp"
#include "geometry/pieces.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "design/finalize.hpp"
#include "design/generate.hpp"
#include "design/test/box_polytope.hpp"

namespace baustelle {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

using test::boxPolytope;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            fmt::format("baustelle_io_test_{}_{}", ::getpid(),
                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path file(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct Failure {
  std::string what, where;
};

Failure errorOf(const std::string& text, const std::string& file, LoadOptions options = {}) {
  try {
    parseDesign(text, file, options);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file);
    return {e.what(), e.where()};
  }
  ADD_FAILURE() << "no InputError for " << file;
  return {};
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

uint64_t bits(double x) { return std::bit_cast<uint64_t>(x); }

void expectBitwiseEqual(const Vec3& a, const Vec3& b, const std::string& what) {
  for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(a[k]), bits(b[k])) << what << " [" << k << "]";
}

// Every field of the model, every double bit for bit (source excepted).
void expectIdentical(const Design& a, const Design& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.origin.generator, b.origin.generator);
  EXPECT_EQ(a.origin.seed, b.origin.seed);
  EXPECT_EQ(a.origin.params, b.origin.params);
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i) {
    const Part &p = a.parts[i], &q = b.parts[i];
    EXPECT_EQ(p.id, q.id);
    ASSERT_EQ(p.geometry.vertices.size(), q.geometry.vertices.size());
    for (size_t v = 0; v < p.geometry.vertices.size(); ++v) {
      expectBitwiseEqual(p.geometry.vertices[v], q.geometry.vertices[v], p.id + " vertex");
    }
    EXPECT_EQ(p.geometry.faces, q.geometry.faces) << p.id;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        EXPECT_EQ(bits(p.X_WP.matrix()(r, c)), bits(q.X_WP.matrix()(r, c))) << p.id << " pose";
      }
    }
    EXPECT_EQ(bits(p.mass), bits(q.mass)) << p.id;
    EXPECT_EQ(p.ground, q.ground) << p.id;
  }
  EXPECT_EQ(a.neighbours, b.neighbours);
  EXPECT_EQ(a.index_by_id, b.index_by_id);
  ASSERT_EQ(a.interfaces.size(), b.interfaces.size());
  for (size_t k = 0; k < a.interfaces.size(); ++k) {
    const Interface &c = a.interfaces[k], &d = b.interfaces[k];
    EXPECT_EQ(c.a, d.a);
    EXPECT_EQ(c.b, d.b);
    EXPECT_EQ(bits(c.area), bits(d.area));
    expectBitwiseEqual(c.normal_W, d.normal_W, "interface normal");
    ASSERT_EQ(c.polygon_W.size(), d.polygon_W.size());
    for (size_t v = 0; v < c.polygon_W.size(); ++v) {
      expectBitwiseEqual(c.polygon_W[v], d.polygon_W[v], "interface polygon");
    }
  }
}

// The interfaces between parts a and b.
std::vector<Interface> interfacesBetween(const Design& d, int a, int b) {
  std::vector<Interface> out;
  for (const Interface& c : d.interfaces) {
    if (c.a == a && c.b == b) out.push_back(c);
  }
  return out;
}

// Two stacked boxes: bottom [0,1]^2 x [0,1] on the ground, top shifted by (0.3, 0.2): their
// interface is 0.7 x 0.8.
constexpr double kOverlap = 0.7 * 0.8;
const Vec3 kBottomLo(0, 0, 0), kBottomHi(1, 1, 1), kTopLo(0.3, 0.2, 1), kTopHi(1.3, 1.2, 1.6);

void expectStackedBoxes(const Design& d, const std::string& bottom, const std::string& top) {
  ASSERT_EQ(d.size(), 2);
  const int b = d.indexOf(bottom), t = d.indexOf(top);
  ASSERT_GE(b, 0);
  ASSERT_GE(t, 0);
  EXPECT_TRUE(d.parts[b].ground);
  EXPECT_FALSE(d.parts[t].ground);
  EXPECT_EQ(d.groundParts(), std::vector<int>{b});
  EXPECT_EQ(d.neighbours[b], std::vector<int>{t});
  EXPECT_EQ(d.neighbours[t], std::vector<int>{b});
  const auto contact = interfacesBetween(d, std::min(b, t), std::max(b, t));
  ASSERT_EQ(contact.size(), 1u);
  EXPECT_NEAR(contact[0].area, kOverlap, 1e-12);
  EXPECT_NEAR(std::abs(contact[0].normal_W.z()), 1.0, 1e-12);
  const auto ground = interfacesBetween(d, b, Interface::kGround);
  ASSERT_EQ(ground.size(), 1u);
  EXPECT_NEAR(ground[0].area, 1.0, 1e-12);
  // World geometry where the file put it.
  const Aabb box = d.bounds();
  EXPECT_NEAR((box.lo - kBottomLo).norm(), 0, 1e-12);
  EXPECT_NEAR((box.hi - kTopHi).norm(), 0, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// baustelle-design JSON

json boxPartJson(const std::string& id, const Vec3& lo, const Vec3& hi, bool ground) {
  const Vec3 c = 0.5 * (lo + hi);
  const ConvexPolytope box = boxPolytope(lo - c, hi - c);
  json vertices = json::array();
  for (const Vec3& v : box.vertices) vertices.push_back({v.x(), v.y(), v.z()});
  return {{"id", id},
          {"vertices", vertices},
          {"faces", box.faces},
          {"mass", 100.0},
          {"pose", {{"position", {c.x(), c.y(), c.z()}}, {"quaternion", {1.0, 0.0, 0.0, 0.0}}}},
          {"ground", ground}};
}

json stackedBoxesJson() {
  return {
      {"format", "baustelle-design"},
      {"version", 1},
      {"name", "stack"},
      {"units", "m"},
      {"parts",
       {boxPartJson("A", kBottomLo, kBottomHi, true), boxPartJson("B", kTopLo, kTopHi, false)}}};
}

// A design worth round-tripping: rotated frames, random hull parts, awkward doubles, a given
// interface, finalized.
Design awkwardDesign() {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  Design d;
  d.name = "round \"trip\" / test";
  d.source = "<test>";
  for (int i = 0; i < 6; ++i) {
    Part part;
    part.id = fmt::format("part-{}", i);
    std::vector<Vec3> points;
    for (int k = 0; k < 12; ++k) points.emplace_back(u(rng), u(rng), u(rng));
    part.geometry = convexHull(points);
    const Quat q = Quat(u(rng) + 1, u(rng), u(rng), u(rng)).normalized();
    part.X_WP = makePose(Vec3(1.5 * i + 0.1 + 0.2, 1.0 / 3.0, 2.0), q);
    part.mass = 0.1 * (i + 1) + 1e-17;
    d.parts.push_back(std::move(part));
  }
  Part floor_part;
  floor_part.id = "floor";
  floor_part.geometry = boxPolytope(Vec3(-0.5, -0.5, -0.05), Vec3(0.5, 0.5, 0.05));
  floor_part.X_WP = Pose::Identity();
  floor_part.X_WP.translation() = Vec3(-3, 0, 0.05);
  floor_part.mass = 7.0 / 3.0;
  floor_part.ground = true;
  d.parts.push_back(floor_part);
  Interface given;  // exact, as a generator would give it: kept verbatim
  given.a = 6;
  given.b = Interface::kGround;
  given.polygon_W = {{-3.5, -0.5, 0}, {-3.5 + 1.0 / 3.0, -0.5, 0}, {-3.5, 0.1, 0}};
  given.normal_W = Vec3::UnitZ();
  given.area = 0.1;
  d.interfaces.push_back(given);
  finalizeDesign(d);
  return d;
}

TEST(JsonFormatTest, RoundTripIsBitwiseIdentical) {
  const TempDir dir;
  const Design original = awkwardDesign();
  const fs::path path = dir.path() / "design.json";
  writeDesign(original, path);
  const Design loaded = loadDesign(path);
  EXPECT_EQ(loaded.source, path.string());
  expectIdentical(original, loaded);
  // Writing the loaded design again gives the same bytes.
  EXPECT_EQ(designToJson(loaded), designToJson(original));
  // Nothing else was left in the folder (the temporary file was renamed).
  int files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(JsonFormatTest, GeneratedDesignsRoundTripBitwise) {
  const TempDir dir;
  for (const std::string& name : generatorNames()) {
    SCOPED_TRACE(name);
    const Design generated = generateDesign(name, {}, 7);
    EXPECT_EQ(generated.origin.generator, name);
    EXPECT_EQ(generated.origin.seed, 7u);
    EXPECT_FALSE(generated.origin.params.empty());
    const fs::path path = dir.path() / (name + ".json");
    writeDesign(generated, path);
    const Design loaded = loadDesign(path);
    expectIdentical(generated, loaded);
  }
}

TEST(JsonFormatTest, RoundTripOfDetectedInterfaces) {
  const Design stack = parseDesign(stackedBoxesJson().dump(), "stack.json");
  expectStackedBoxes(stack, "A", "B");
  const Design again = parseDesign(designToJson(stack), "again.json");
  expectIdentical(stack, again);
}

// Connections (docs/design-format.md, "Connections"): read with their parts, written back byte for
// byte, absent from files without them (so every design's hash stays what it was), and refused
// where they say what the design cannot have, each problem at its place.
TEST(JsonFormatTest, ConnectionsRoundTripAndNameTheirProblems) {
  json doc = stackedBoxesJson();
  doc["connections"] = json::array(
      {{{"a", "B"},
        {"b", "A"},
        {"mu", 0.35},
        {"bolts", {{"count", 2}, {"tension", 1e4}, {"shear", 8e3}}}},
       {{"a", "A"}, {"b", nullptr}, {"bolts", {{"spacing", 0.4}, {"tension", 1.2e4}}}}});
  const Design d = parseDesign(doc.dump(), "bolted.json");
  ASSERT_EQ(d.connections.size(), 2u);
  const Connection &ab = d.connections[0], &ground = d.connections[1];
  EXPECT_EQ(ab.a, d.indexOf("B"));
  EXPECT_EQ(ab.b, d.indexOf("A"));
  EXPECT_EQ(ab.mu, 0.35);
  ASSERT_TRUE(ab.bolts);
  EXPECT_EQ(ab.bolts->count, 2);
  EXPECT_EQ(ab.bolts->tension, 1e4);
  EXPECT_EQ(ab.bolts->shear, 8e3);
  EXPECT_EQ(ground.a, d.indexOf("A"));
  EXPECT_EQ(ground.b, Interface::kGround);
  EXPECT_LT(ground.mu, 0);  // not given
  ASSERT_TRUE(ground.bolts);
  EXPECT_EQ(ground.bolts->count, 0);
  EXPECT_EQ(ground.bolts->spacing, 0.4);
  const Design again = parseDesign(designToJson(d), "again.json");
  EXPECT_EQ(designToJson(again), designToJson(d));
  ASSERT_EQ(again.connections.size(), 2u);
  EXPECT_EQ(again.connections[1].bolts->spacing, 0.4);
  EXPECT_EQ(designToJson(parseDesign(stackedBoxesJson().dump(), "s.json")).find("connections"),
            std::string::npos);
  // In centimetres a spacing of 40 is 0.4 m.
  doc["units"] = "cm";
  for (json& part : doc["parts"]) {
    for (json& v : part["vertices"])
      for (json& x : v) x = x.get<double>() * 100;
    for (json& x : part["pose"]["position"]) x = x.get<double>() * 100;
  }
  doc["connections"][1]["bolts"]["spacing"] = 40;
  EXPECT_NEAR(parseDesign(doc.dump(), "cm.json").connections[1].bolts->spacing, 0.4, 1e-12);

  const auto fails = [&](const json& connections, const std::string& where,
                         const std::string& what) {
    json bad = stackedBoxesJson();
    bad["connections"] = connections;
    const Failure f = errorOf(bad.dump(), "bad.json");
    EXPECT_EQ(f.where, where) << f.what;
    EXPECT_TRUE(contains(f.what, what)) << f.what;
  };
  const auto one = [](json c) { return json::array({std::move(c)}); };
  fails(one({{"a", "C"}, {"b", "A"}}), "/connections/0/a", "unknown part id \"C\"");
  fails(one({{"a", "B"}, {"b", nullptr}}), "/connections/0", "B and the ground do not touch");
  fails(one({{"a", "A"}, {"b", "A"}}), "/connections/0/b", "two different parts");
  fails(one({{"a", "A"}, {"b", "B"}, {"mu", -1}}), "/connections/0/mu", "not in [0, 10]");
  fails(one({{"a", "A"}, {"b", "B"}, {"bolt", 1}}), "/connections/0/bolt", "unknown key");
  fails(one({{"a", "A"}, {"b", "B"}, {"bolts", {{"tension", 1}}}}), "/connections/0/bolts",
        "exactly one of count and spacing");
  fails(one({{"a", "A"}, {"b", "B"}, {"bolts", {{"count", 0}, {"tension", 1}}}}),
        "/connections/0/bolts/count", "not in [1, 10000]");
  fails(one({{"a", "A"}, {"b", "B"}, {"bolts", {{"spacing", 0.5}, {"tension", -1}}}}),
        "/connections/0/bolts/tension", "must be >= 0");
  fails(json::array({{{"a", "A"}, {"b", "B"}}, {{"a", "B"}, {"b", "A"}}}), "/connections/1",
        "a second connection of the same parts (also /connections/0)");
}

TEST(JsonFormatTest, OptionalFieldsAndUnits) {
  json doc = stackedBoxesJson();
  doc.erase("name");
  doc.erase("version");
  doc["units"] = "mm";
  for (json& part : doc["parts"]) {
    part.erase("mass");
    for (json& v : part["vertices"]) {
      for (json& x : v) x = x.get<double>() * 1000;
    }
    for (json& x : part["pose"]["position"]) x = x.get<double>() * 1000;
  }
  doc["parts"][1].erase("ground");
  LoadOptions options;
  options.density = 500;
  const Design d = parseDesign(doc.dump(), "/some/where/stack_mm.json", options);
  EXPECT_EQ(d.name, "stack_mm");
  expectStackedBoxes(d, "A", "B");
  EXPECT_NEAR(d.parts[0].mass, 500.0, 1e-9);        // 1 m^3
  EXPECT_NEAR(d.parts[1].mass, 500.0 * 0.6, 1e-9);  // 0.6 m^3
}

TEST(JsonFormatTest, ExactRotationIsUsedAndChecked) {
  json doc = stackedBoxesJson();
  const double c = std::cos(0.1), s = std::sin(0.1);
  json& pose = doc["parts"][1]["pose"];
  pose["quaternion"] = {std::cos(0.05), 0.0, 0.0, std::sin(0.05)};
  pose["rotation"] = {{c, -s, 0.0}, {s, c, 0.0}, {0.0, 0.0, 1.0}};
  const Design d = parseDesign(doc.dump(), "rot.json");
  EXPECT_EQ(bits(d.parts[1].X_WP.linear()(0, 1)), bits(-s));
  pose["quaternion"] = {1.0, 0.0, 0.0, 0.0};
  const Failure f = errorOf(doc.dump(), "rot.json");
  EXPECT_EQ(f.where, "/parts/1/pose/rotation");
  EXPECT_TRUE(contains(f.what, "disagree")) << f.what;
}

// A document whose value at a placeholder string is replaced by raw text (for what JSON
// libraries refuse to write: 1e999, NaN).
std::string withRawValue(json doc, const std::string& raw) {
  doc["parts"][1]["vertices"][2][1] = "@RAW@";
  std::string text = doc.dump(2);
  text.replace(text.find("\"@RAW@\""), 7, raw);
  return text;
}

TEST(JsonFormatTest, RejectsBadInputWithSpecificMessages) {
  const json good = stackedBoxesJson();
  {
    const std::string text = good.dump(2);
    const Failure f = errorOf(text.substr(0, text.size() / 2), "cut.json");
    EXPECT_EQ(f.where.rfind("line ", 0), 0u) << f.where;
    EXPECT_TRUE(contains(f.where, ", column ")) << f.where;
    EXPECT_TRUE(contains(f.what, "unexpected end of input")) << f.what;
    EXPECT_TRUE(contains(f.what, "truncated")) << f.what;
  }
  {
    json doc = good;
    doc["parts"][0].erase("pose");
    const Failure f = errorOf(doc.dump(), "nopose.json");
    EXPECT_EQ(f.where, "/parts/0");
    EXPECT_TRUE(contains(f.what, "missing field \"pose\"")) << f.what;
  }
  {
    const Failure f = errorOf(withRawValue(good, "1e999"), "inf.json");
    EXPECT_EQ(f.where, "/parts/1/vertices/2/1");
    EXPECT_TRUE(contains(f.what, "1e999 is not a finite double")) << f.what;
    EXPECT_TRUE(contains(f.what, "line ")) << f.what;
  }
  {
    const Failure f = errorOf(withRawValue(good, "NaN"), "nan.json");
    EXPECT_EQ(f.where.rfind("line ", 0), 0u) << f.where;
    EXPECT_TRUE(contains(f.what, "invalid JSON")) << f.what;
  }
  {
    // B's top centre pushed down into the box: a dent.
    json doc = good;
    json& b = doc["parts"][1];
    b["vertices"].push_back({0.0, 0.0, 0.1});
    b["faces"][1] = {4, 5, 8};
    b["faces"].push_back({5, 7, 8});
    b["faces"].push_back({7, 6, 8});
    b["faces"].push_back({6, 4, 8});
    const Failure f = errorOf(doc.dump(), "dent.json");
    EXPECT_EQ(f.where.rfind("/parts/1/faces/", 0), 0u) << f.where;
    EXPECT_TRUE(contains(f.what, "part \"B\": not convex: vertex")) << f.what;
    EXPECT_TRUE(contains(f.what, "hull_nonconvex")) << f.what;
    LoadOptions fix;
    fix.hull_nonconvex = true;
    const Design d = parseDesign(doc.dump(), "dent.json", fix);
    EXPECT_EQ(d.parts[1].geometry.vertices.size(), 8u);  // the dent vertex is inside the hull
    EXPECT_EQ(d.parts[1].geometry.faces.size(), 6u);
    EXPECT_NEAR(volume(d.parts[1].geometry), 0.6, 1e-12);
  }
  {
    json doc = good;
    doc["parts"][1]["pose"]["position"][2] = 1.2;  // 10 cm into A
    const Failure f = errorOf(doc.dump(), "overlap.json");
    EXPECT_TRUE(contains(f.what, "\"A\" and \"B\" by 100.0 mm")) << f.what;
    EXPECT_EQ(f.where, "/parts");
  }
  {
    json doc = good;
    doc["parts"][1]["id"] = "A";
    const Failure f = errorOf(doc.dump(), "dup.json");
    EXPECT_EQ(f.where, "/parts/1/id");
    EXPECT_TRUE(contains(f.what, "duplicate id \"A\" (also /parts/0)")) << f.what;
  }
  {
    json doc = good;
    doc["parts"][0]["ground"] = false;
    const Failure f = errorOf(doc.dump(), "floating.json");
    EXPECT_TRUE(contains(f.what, "no ground part")) << f.what;
  }
  {
    json doc = good;
    doc["format"] = "baustelle-plan";
    const Failure f = errorOf(doc.dump(), "tag.json");
    EXPECT_EQ(f.where, "/format");
    EXPECT_TRUE(contains(f.what, "unknown format \"baustelle-plan\"")) << f.what;
  }
  {
    json doc = good;
    doc["parts"][0]["faces"][2][1] = 8;
    const Failure f = errorOf(doc.dump(), "index.json");
    EXPECT_EQ(f.where, "/parts/0/faces/2/1");
    EXPECT_TRUE(contains(f.what, "vertex index 8 is out of range: part \"A\" has 8 vertices"))
        << f.what;
  }
  {
    json doc = good;
    doc["parts"][0]["pose"]["quaternion"] = {0.0, 0.0, 0.0, 0.0};
    const Failure f = errorOf(doc.dump(), "quat.json");
    EXPECT_EQ(f.where, "/parts/0/pose/quaternion");
    EXPECT_TRUE(contains(f.what, "zero norm")) << f.what;
  }
  {
    json doc = good;
    doc["parts"][0]["mass"] = "heavy";
    const Failure f = errorOf(doc.dump(), "type.json");
    EXPECT_EQ(f.where, "/parts/0/mass");
    EXPECT_TRUE(contains(f.what, "expected a number, got the string \"heavy\"")) << f.what;
  }
  {
    json doc = good;
    doc["parts"][1]["vertices"] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    doc["parts"][1]["faces"] = {{0, 1, 2}, {0, 2, 1}};
    const Failure f = errorOf(doc.dump(), "few.json");
    EXPECT_EQ(f.where, "/parts/1");
    EXPECT_TRUE(contains(f.what, "at least 4 vertices")) << f.what;
  }
  {
    json doc = good;
    for (json& v : doc["parts"][1]["vertices"]) v[2] = 0.0;  // flattened
    const Failure f = errorOf(doc.dump(), "flat.json");
    EXPECT_EQ(f.where.rfind("/parts/1/faces/", 0), 0u) << f.where;
    EXPECT_TRUE(contains(f.what, "zero area")) << f.what;
  }
  {
    json doc = good;
    doc["version"] = 2;
    const Failure f = errorOf(doc.dump(), "v2.json");
    EXPECT_EQ(f.where, "/version");
  }
  {
    std::string text = good.dump();
    text.replace(text.find("\"mass\":100.0"), 12, "\"mass\":100.0,\"mass\":5");
    const Failure f = errorOf(text, "key.json");
    EXPECT_EQ(f.where, "/parts/0/mass");
    EXPECT_TRUE(contains(f.what, "duplicate key \"mass\"")) << f.what;
  }
  {
    json doc = good;
    doc.erase("format");
    const Failure f = errorOf(doc.dump(), "what.json");
    EXPECT_EQ(f.where, "/format");
    EXPECT_TRUE(contains(f.what, "missing field \"format\"")) << f.what;
  }
  {
    const Failure f = errorOf("[1, 2]", "array.json");
    EXPECT_TRUE(contains(f.what, "expected a JSON object")) << f.what;
  }
  {
    json doc = good;
    doc["units"] = "ft";
    EXPECT_EQ(errorOf(doc.dump(), "ft.json").where, "/units");
  }
  {
    json doc = good;
    doc["interfaces"] = {{{"a", "A"},
                          {"b", "C"},
                          {"area", 1.0},
                          {"normal", {0, 0, 1}},
                          {"polygon", {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}}}}};
    const Failure f = errorOf(doc.dump(), "iface.json");
    EXPECT_EQ(f.where, "/interfaces/0/b");
    EXPECT_TRUE(contains(f.what, "unknown part id \"C\"")) << f.what;
  }
}

TEST(JsonFormatTest, FileErrors) {
  const TempDir dir;
  try {
    loadDesign(dir.path() / "missing.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "cannot read")) << e.what();
  }
  const Design d = parseDesign(stackedBoxesJson().dump(), "stack.json");
  try {
    writeDesign(d, dir.path() / "no" / "such" / "dir.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "cannot write")) << e.what();
  }
  // Overwriting an existing file replaces it whole.
  const fs::path target = dir.file("out.json", std::string(100000, 'x'));
  writeDesign(d, target);
  expectIdentical(d, loadDesign(target));
}

// ---------------------------------------------------------------------------------------------
// OBJ

// A box as OBJ text: 8 vertices, 12 triangles, 1-based indices from first.
std::string objBox(const std::string& keyword, const std::string& name, const Vec3& lo,
                   const Vec3& hi, int first) {
  const ConvexPolytope box = boxPolytope(lo, hi);
  std::string s = keyword + " " + name + "\n";
  for (const Vec3& v : box.vertices) s += fmt::format("v {} {} {}\n", v.x(), v.y(), v.z());
  for (const auto& f : box.faces) {
    s += fmt::format("f {} {} {}\n", f[0] + first, f[1] + first, f[2] + first);
    s += fmt::format("f {} {} {}\n", f[0] + first, f[2] + first, f[3] + first);
  }
  return s;
}

std::string stackedBoxesObj(const std::string& keyword = "o") {
  return "# two boxes\nmtllib boxes.mtl\n" + objBox(keyword, "bottom", kBottomLo, kBottomHi, 1) +
         "usemtl wood\ns off\n" + objBox(keyword, "top", kTopLo, kTopHi, 9);
}

TEST(ObjFormatTest, StackedBoxes) {
  const TempDir dir;
  const Design d = loadDesign(dir.file("boxes.obj", stackedBoxesObj()));
  EXPECT_EQ(d.name, "boxes");
  expectStackedBoxes(d, "bottom", "top");
  const Part& top = d.parts[d.indexOf("top")];
  // Frame at the volume centroid, world orientation; coplanar triangles merged into 6 faces.
  EXPECT_NEAR((top.X_WP.translation() - 0.5 * (kTopLo + kTopHi)).norm(), 0, 1e-12);
  EXPECT_EQ(top.X_WP.linear(), Mat3::Identity());
  EXPECT_NEAR(volumeCentroid(top.geometry).norm(), 0, 1e-12);
  EXPECT_EQ(top.geometry.faces.size(), 6u);
  EXPECT_NEAR(top.mass, 450.0 * 0.6, 1e-9);
  EXPECT_FALSE(findGeometryProblem(top.geometry, 1e-9));
}

TEST(ObjFormatTest, GroupsNegativeIndicesAndWindingDoNotMatter) {
  // Groups instead of objects, faces with texture/normal indices and relative indices, and the
  // top box wound clockwise: the hull is used, so the result is the same.
  std::string obj = stackedBoxesObj("g");
  const size_t top = obj.find("g top");
  std::string head = obj.substr(0, top), tail = obj.substr(top);
  std::string rewritten;
  std::istringstream lines(tail);
  for (std::string line; std::getline(lines, line);) {
    int a, b, c;
    if (std::sscanf(line.c_str(), "f %d %d %d", &a, &b, &c) == 3) {
      line = fmt::format("f {}/1/1 {}//2 {}", c - 17, b - 17, a - 17);  // 16 vertices so far
    }
    rewritten += line + "\nvn 0 0 1\n";
  }
  const Design d = parseDesign(head + rewritten, "groups.obj");
  expectStackedBoxes(d, "bottom", "top");
}

TEST(ObjFormatTest, RejectsBadInputWithLineNumbers) {
  {
    std::string obj = stackedBoxesObj();
    obj += "f 1 2 99\n";
    const int line = static_cast<int>(std::count(obj.begin(), obj.end(), '\n'));
    const Failure f = errorOf(obj, "index.obj");
    EXPECT_EQ(f.where, fmt::format("line {}", line));
    EXPECT_TRUE(contains(f.what, "face refers to vertex 99, but the file has 16 vertices"))
        << f.what;
  }
  {
    std::string obj = stackedBoxesObj();
    obj.replace(obj.find("v 0 0 0"), 7, "v 0 1e999 0");
    const Failure f = errorOf(obj, "inf.obj");
    EXPECT_EQ(f.where, "line 4");
    EXPECT_TRUE(contains(f.what, "1e999 is not a finite number")) << f.what;
  }
  {
    std::string obj = stackedBoxesObj();
    obj.replace(obj.find("v 0 0 0"), 7, "v 0 zero 0");
    EXPECT_TRUE(contains(errorOf(obj, "nan.obj").what, "\"zero\" is not a number"));
  }
  {
    // An L-shaped prism.
    const std::vector<Eigen::Vector2d> l = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
    std::string obj = "o L\n";
    for (double z : {0.0, 1.0}) {
      for (const auto& p : l) obj += fmt::format("v {} {} {}\n", p.x(), p.y(), z);
    }
    obj += "f 6 5 4 3 2 1\nf 7 8 9 10 11 12\n";
    for (int k = 0; k < 6; ++k) {
      const int a = k + 1, b = (k + 1) % 6 + 1;
      obj += fmt::format("f {} {} {} {}\n", a, b, b + 6, a + 6);
    }
    // Not convex: taken exactly, as its closed mesh and convex pieces (volume 3, not the hull's
    // 3.5); a point in the notch is outside it.
    LoadReport report;
    const Design exact = parseDesign(obj, "l.obj", {}, &report);
    EXPECT_EQ(report.nonconvex_parts, (std::vector<std::string>{"L"}));
    ASSERT_TRUE(exact.parts[0].pieces);
    EXPECT_GE(pieceCount(exact.parts[0]), 2);
    EXPECT_NEAR(volume(exact.parts[0].geometry), 3.0, 1e-12);
    const Vec3 notch_W(1.5, 1.5, 0.5);
    EXPECT_GT(signedDistance(partShape(exact.parts[0]), exact.parts[0].X_WP, Sphere{0.01},
                             Pose(Eigen::Translation3d(notch_W)))
                  .distance,
              0.4);
    LoadOptions fix;
    fix.hull_nonconvex = true;
    const Design d = parseDesign(obj, "l.obj", fix);
    EXPECT_NEAR(volume(d.parts[0].geometry), 3.5, 1e-12);  // the pentagon hull: 4 - 0.5
  }
  {
    const std::string obj =
        objBox("o", "a", kBottomLo, kBottomHi, 1) + objBox("o", "a", {2, 0, 0}, {3, 1, 1}, 9);
    const Failure f = errorOf(obj, "dup.obj");
    EXPECT_EQ(f.where, "line 22");
    EXPECT_TRUE(contains(f.what, "duplicate object name \"a\" (first at line 1)")) << f.what;
  }
  {
    const Failure f = errorOf("o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "short.obj");
    EXPECT_EQ(f.where, "line 5");
  }
  {
    const Failure f =
        errorOf("o flat\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n", "flat.obj");
    EXPECT_EQ(f.where, "line 1");
    EXPECT_TRUE(contains(f.what, "flat or degenerate")) << f.what;
  }
  {
    const std::string obj = objBox("o", "high", {0, 0, 1}, {1, 1, 2}, 1);
    EXPECT_TRUE(contains(errorOf(obj, "float.obj").what, "no ground part"));
  }
}

// ---------------------------------------------------------------------------------------------
// COMPAS assembly JSON

json compasMesh(const Vec3& lo, const Vec3& hi, bool wrap_v1) {
  const ConvexPolytope box = boxPolytope(lo, hi);
  json vertex = json::object(), face = json::object();
  for (size_t i = 0; i < box.vertices.size(); ++i) {
    const Vec3& v = box.vertices[i];
    vertex[std::to_string(i)] = {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}};
  }
  for (size_t f = 0; f < box.faces.size(); ++f) face[std::to_string(f)] = box.faces[f];
  json data = {{"attributes", {{"name", nullptr}}},
               {"default_vertex_attributes", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}}},
               {"vertex", vertex},
               {"face", face},
               {"facedata", json::object()},
               {"max_vertex", 7}};
  if (!wrap_v1) return data;
  return {{"dtype", "compas_assembly.datastructures/Block"}, {"data", data}, {"guid", "x"}};
}

// compas >= 1.7 / 2.x: the assembly holds a Graph whose nodes carry the blocks.
json compasAssemblyV1(bool supports = true) {
  json node = json::object();
  node["0"] = {{"block", compasMesh(kBottomLo, kBottomHi, true)}};
  if (supports) node["0"]["is_support"] = true;
  node["1"] = {{"block", compasMesh(kTopLo, kTopHi, true)}};
  json graph = {{"attributes", {{"name", "Graph"}}},
                {"default_node_attributes", {{"block", nullptr}, {"is_support", false}}},
                {"default_edge_attributes", {{"interfaces", nullptr}}},
                {"node", node},
                {"edge", {{"0", {{"1", json::object()}}}, {"1", json::object()}}},
                {"adjacency", {{"0", {{"1", nullptr}}}, {"1", {{"0", nullptr}}}}},
                {"max_node", 1}};
  return {{"dtype", "compas_assembly.datastructures/Assembly"},
          {"data",
           {{"attributes", {{"name", "Assembly"}}},
            {"graph", {{"dtype", "compas.datastructures/Graph"}, {"data", graph}}}}},
          {"guid", "y"}};
}

// compas 1.0 - 1.6: the assembly is the network; envelopes are {"dtype", "value": {"data"}}.
json compasAssemblyV16() {
  const auto wrap = [](json data, const std::string& dtype) {
    return json{{"dtype", dtype},
                {"value", {{"data", data}, {"datatype", dtype}, {"compas", "1.6.3"}}}};
  };
  json node = json::object();
  node["0"] = {{"x", 0.5},
               {"block", wrap(compasMesh(kBottomLo, kBottomHi, false), "compas_assembly/Block")},
               {"is_support", true}};
  node["1"] = {{"block", wrap(compasMesh(kTopLo, kTopHi, false), "compas_assembly/Block")}};
  json data = {{"node", node},
               {"node_attributes", {{"is_support", false}, {"block", nullptr}}},
               {"attributes", {{"name", "Assembly"}}},
               {"edge", json::object()},
               {"adjacency", json::object()}};
  return wrap(data, "compas_assembly.datastructures/Assembly");
}

// compas_assembly 0.x: network vertices plus a separate "blocks" dict.
json compasAssemblyV0() {
  json vertex = json::object();
  vertex["0"] = {{"x", 0.5}, {"is_support", true}};
  vertex["1"] = {{"x", 0.5}};
  return {
      {"assembly",
       {{"vertex", vertex}, {"dva", {{"is_support", false}}}, {"edge", json::object()}}},
      {"blocks",
       {{"0", compasMesh(kBottomLo, kBottomHi, false)}, {"1", compasMesh(kTopLo, kTopHi, false)}}}};
}

TEST(CompasFormatTest, StackedBoxesInEveryLayout) {
  const TempDir dir;
  int k = 0;
  for (const json& doc : {compasAssemblyV1(), compasAssemblyV16(), compasAssemblyV0()}) {
    const fs::path path = dir.file(fmt::format("assembly{}.json", k++), doc.dump());
    const Design d = loadDesign(path);
    SCOPED_TRACE(path.string());
    expectStackedBoxes(d, "0", "1");
    EXPECT_EQ(d.parts[1].geometry.faces.size(), 6u);
    EXPECT_NEAR(d.parts[1].mass, 450.0 * 0.6, 1e-9);
  }
}

TEST(CompasFormatTest, WithoutSupportsTheBlocksOnTheGroundAreGround) {
  const Design d = parseDesign(compasAssemblyV1(false).dump(), "nosupport.json");
  expectStackedBoxes(d, "0", "1");
}

TEST(CompasFormatTest, RejectsBadBlocks) {
  {
    // A vertex 0.3 m below the top face's centre, the top split into four triangles to it.
    json doc = compasAssemblyV1();
    json& mesh = doc["data"]["graph"]["data"]["node"]["1"]["block"]["data"];
    mesh["vertex"]["8"] = {{"x", 0.8}, {"y", 0.7}, {"z", 1.3}};
    mesh["face"]["1"] = {4, 5, 8};
    mesh["face"]["6"] = {5, 7, 8};
    mesh["face"]["7"] = {7, 6, 8};
    mesh["face"]["8"] = {6, 4, 8};
    // Not convex: loaded exactly (its pieces), the dent outside the part.
    LoadReport report;
    const Design exact = parseDesign(doc.dump(), "dent.json", {}, &report);
    EXPECT_EQ(report.nonconvex_parts, (std::vector<std::string>{"1"}));
    const Part& dented = exact.parts[exact.indexOf("1")];
    ASSERT_TRUE(dented.pieces);
    const Pose X_PW = dented.X_WP.inverse();
    EXPECT_LT(windingNumber(dented.geometry, X_PW * Vec3(0.8, 0.7, 1.45)), 0.5);  // in the dent
    EXPECT_GT(windingNumber(dented.geometry, X_PW * Vec3(0.8, 0.7, 1.2)), 0.5);   // below it
    LoadOptions fix;
    fix.hull_nonconvex = true;
    EXPECT_EQ(parseDesign(doc.dump(), "dent.json", fix).size(), 2);
  }
  {
    json doc = compasAssemblyV1();
    doc["data"]["graph"]["data"]["node"]["1"]["block"]["data"]["face"]["3"][0] = 42;
    const Failure f = errorOf(doc.dump(), "ref.json");
    EXPECT_EQ(f.where, "/data/graph/data/node/1/block/data/face/3/0");
    EXPECT_TRUE(contains(f.what, "vertex 42, which the mesh does not have")) << f.what;
  }
  {
    json doc = compasAssemblyV1();
    doc["data"]["graph"]["data"]["node"]["1"].erase("block");
    const Failure f = errorOf(doc.dump(), "noblock.json");
    EXPECT_EQ(f.where, "/data/graph/data/node/1");
  }
}

// ---------------------------------------------------------------------------------------------
// Sample files in tests/data/designs: the same two boxes in all three formats.

TEST(SampleFilesTest, AllFormatsDescribeTheSameStack) {
  const fs::path dir = fs::path(BAUSTELLE_SOURCE_DIR) / "tests" / "data" / "designs";
  const Design json_design = loadDesign(dir / "two_boxes.json");
  const Design obj_design = loadDesign(dir / "two_boxes.obj");
  const Design compas_design = loadDesign(dir / "two_boxes_compas.json");
  expectStackedBoxes(json_design, "bottom", "top");
  expectStackedBoxes(obj_design, "bottom", "top");
  expectStackedBoxes(compas_design, "0", "1");
}

// Issue 18: inputs that passed the loaders and failed later (every JSON writer on a non-UTF-8
// id, the stability LP on a part scaled by 1e100) or crashed a parser (nesting); messages that
// repeated a 100000-digit number.
TEST(IoRobustness, RefusesWhatLaterStagesCannotUse) {
  {
    std::string obj = stackedBoxesObj();
    obj.replace(obj.find("o bottom"), 8, "o bottom\xff\xfe");
    const Failure f = errorOf(obj, "latin1.obj");
    EXPECT_EQ(f.where, "line 3");
    EXPECT_TRUE(contains(f.what, "the object name is not UTF-8 text")) << f.what;
  }
  {
    json doc =
        json::parse(designToJson(generateDesign("wall", {{"bricks", 2}, {"courses", 1}}, 1)));
    for (json& v : doc["parts"][1]["vertices"])
      for (json& x : v) x = x.get<double>() * 1e100;
    const Failure f = errorOf(doc.dump(), "huge.json");
    EXPECT_EQ(f.where, "/parts/1/vertices/0");
    EXPECT_TRUE(contains(f.what, "more than 10000 m from the origin")) << f.what;
  }
  {
    const Failure f = errorOf(std::string(100000, '[') + std::string(100000, ']'), "deep.json");
    EXPECT_EQ(f.where, "line 1, column 129");
    EXPECT_TRUE(contains(f.what, "nested deeper than 128 levels")) << f.what;
  }
  {
    const Failure f = errorOf("{\"format\": 1" + std::string(100000, '0') + "}", "long.json");
    EXPECT_LT(f.what.size(), 200u) << f.what.substr(0, 300);
    EXPECT_TRUE(contains(f.what, "(100001 bytes)")) << f.what;
  }
}

}  // namespace
}  // namespace baustelle
