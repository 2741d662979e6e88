// The baustelle-design JSON format (docs/design-format.md) and the JSON plumbing shared with the
// COMPAS loader.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "core/error.hpp"
#include "core/json.hpp"
#include "core/text.hpp"
#include "design/finalize.hpp"
#include "design/io_detail.hpp"

namespace baustelle::io_detail {

namespace {

std::string typeOf(const Json& j) {
  if (j.is_number_integer()) return "an integer";
  if (j.is_number()) return "a number";
  if (j.is_string()) return fmt::format("the string {}", j.dump());
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (j.is_null()) return "null";
  if (j.is_array()) return "an array";
  return "an object";
}

Json vec3Json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

void requireFinite(const Vec3& v, const std::string& what) {
  if (!v.allFinite()) throw std::invalid_argument(what + " is not finite");
}

}  // namespace

std::string lineColumn(std::string_view text, size_t offset) {
  return lineAndColumn(text, std::min(offset, text.size()));
}

std::string pointerEscape(std::string_view key) { return jsonPointerEscape(key); }

Json parseJson(std::string_view text, const std::string& file) {
  return parseJsonDocument(text, file);
}

void JsonAt::fail(const std::string& problem) const { throw InputError(*file_, path_, problem); }

JsonAt JsonAt::operator[](std::string_view key) const {
  if (!value_->is_object()) fail(fmt::format("expected an object, got {}", typeOf(*value_)));
  const auto it = value_->find(key);
  if (it == value_->end()) fail(fmt::format("missing field \"{}\"", key));
  const JsonAt member(*it, path_ + "/" + pointerEscape(key), *file_);
  if (it->is_null()) member.fail("is null");
  return member;
}

std::optional<JsonAt> JsonAt::find(std::string_view key) const {
  if (!value_->is_object()) fail(fmt::format("expected an object, got {}", typeOf(*value_)));
  const auto it = value_->find(key);
  if (it == value_->end() || it->is_null()) return std::nullopt;
  return JsonAt(*it, path_ + "/" + pointerEscape(key), *file_);
}

JsonAt JsonAt::at(size_t i) const {
  return JsonAt((*value_)[i], path_ + "/" + std::to_string(i), *file_);
}

size_t JsonAt::arraySize(long n) const {
  if (!value_->is_array()) fail(fmt::format("expected an array, got {}", typeOf(*value_)));
  if (n >= 0 && value_->size() != static_cast<size_t>(n)) {
    fail(fmt::format("expected {} numbers, got {}", n, value_->size()));
  }
  return value_->size();
}

std::vector<std::string> JsonAt::keys() const {
  if (!value_->is_object()) fail(fmt::format("expected an object, got {}", typeOf(*value_)));
  std::vector<std::string> out;
  for (auto it = value_->begin(); it != value_->end(); ++it) out.push_back(it.key());
  return out;
}

double JsonAt::number() const {
  if (!value_->is_number()) fail(fmt::format("expected a number, got {}", typeOf(*value_)));
  const double v = value_->get<double>();
  if (!std::isfinite(v)) fail("not a finite number");
  return v;
}

long JsonAt::integer() const {
  if (!value_->is_number_integer()) {
    fail(fmt::format("expected an integer, got {}", typeOf(*value_)));
  }
  if (value_->is_number_unsigned() && value_->get<Json::number_unsigned_t>() > 1ull << 53) {
    fail("integer out of range");
  }
  return value_->get<long>();
}

bool JsonAt::boolean() const {
  if (!value_->is_boolean()) fail(fmt::format("expected true or false, got {}", typeOf(*value_)));
  return value_->get<bool>();
}

std::string JsonAt::string() const {
  if (!value_->is_string()) fail(fmt::format("expected a string, got {}", typeOf(*value_)));
  return value_->get<std::string>();
}

Vec3 JsonAt::vec3() const {
  arraySize(3);
  return Vec3(at(0).number(), at(1).number(), at(2).number());
}

namespace {

double unitScale(const JsonAt& units) {
  const std::string u = units.string();
  if (u == "m") return 1.0;
  if (u == "cm") return 0.01;
  if (u == "mm") return 0.001;
  units.fail(fmt::format("unknown units \"{}\": use \"m\", \"cm\" or \"mm\"", u));
}

Pose readPose(const JsonAt& pose, double scale) {
  const Vec3 p = pose["position"].vec3() * scale;
  const JsonAt qj = pose["quaternion"];
  qj.arraySize(4);
  const Quat q(qj.at(0).number(), qj.at(1).number(), qj.at(2).number(), qj.at(3).number());
  const double norm = q.norm();
  if (!(norm > 1e-12)) qj.fail("quaternion [w, x, y, z] has zero norm");
  if (std::abs(norm - 1.0) > 1e-6) {
    spdlog::debug("{}: quaternion norm {} normalised", qj.path(), norm);
  }
  Pose X = makePose(p, q);
  if (const auto rj = pose.find("rotation")) {
    // The exact matrix the writer stored, so that reading back is bitwise identical.
    rj->arraySize(3);
    Mat3 R;
    for (int r = 0; r < 3; ++r) {
      const JsonAt row = rj->at(r);
      row.arraySize(3);
      for (int c = 0; c < 3; ++c) R(r, c) = row.at(c).number();
    }
    if ((R.transpose() * R - Mat3::Identity()).norm() > 1e-9 || R.determinant() <= 0) {
      rj->fail(
          "\"rotation\" is not a rotation matrix (rows of an orthonormal, right-handed "
          "matrix)");
    }
    if (rotationAngle(R, X.linear()) > 1e-6) {
      rj->fail(
          "\"rotation\" and \"quaternion\" disagree (remove \"rotation\" after editing the "
          "quaternion)");
    }
    X.linear() = R;
  }
  return X;
}

// The part's geometry as the file gives it when it is a convex solid with planar faces. Faces
// that are planar only within the planarity tolerance: its convex hull (planar facets), as long
// as that is its shape within the same slack (importConvexMesh) and every face is wound
// counter-clockwise. Anything else is an error, or with hull_nonconvex its convex hull.
void checkPartGeometry(Part& part, const JsonAt& pj, const LoadOptions& options,
                       LoadReport& report) {
  using Kind = GeometryProblem::Kind;
  const double tol = options.design.geometry_tolerance;
  const GeometryProblem p = findGeometryProblem(part.geometry, tol);
  const bool maybe_fixable = p.kind == Kind::kNotConvex || p.kind == Kind::kNotPlanar;
  const auto at = [&](int face, int vertex) {
    if (face >= 0) return fmt::format("{}/faces/{}", pj.path(), face);
    if (vertex >= 0) return fmt::format("{}/vertices/{}", pj.path(), vertex);
    return pj.path();
  };
  if (p && !maybe_fixable)
    throw InputError(pj.file(), at(p.face, p.vertex),
                     fmt::format("part \"{}\": {}", part.id, p.message));
  const MeshImport mesh = importConvexMesh(part.geometry.vertices, part.geometry.faces, tol,
                                           options.planarity_fraction);
  noteFaces(
      report, part.id, mesh, tol, [](int f) { return fmt::format("face {}", f); },
      [&](int f) { return at(f, -1); });
  if (!p) return;
  const MeshProblem& problem = mesh.problem;
  if (problem.kind == MeshProblem::Kind::kNone) {
    for (int f = 0; f < static_cast<int>(part.geometry.faces.size()); ++f) {
      const Vec3 outwards = faceCentroid(part.geometry, f) - volumeCentroid(mesh.hull);
      if (faceNormal(part.geometry, f).dot(outwards) <= 0)
        throw InputError(pj.file(), at(f, -1),
                         fmt::format("part \"{}\": face {} is clockwise seen from outside (its "
                                     "normal points inwards)",
                                     part.id, f));
    }
    spdlog::info(
        "{}: {}: part \"{}\": {}; faces within the planarity tolerance, using its "
        "convex hull",
        pj.file(), pj.path(), part.id, p.message);
    part.geometry = mesh.hull;
    report.hulled_parts.push_back(part.id);
    return;
  }
  const bool use_hull = problem.fixable() && options.hull_nonconvex;
  // A part that is not convex in the file's own terms (a vertex outside a face's plane) says so;
  // otherwise the mesh check names the face or vertex.
  std::string clause, where;
  if (p.kind == Kind::kNotConvex && problem.kind != MeshProblem::Kind::kFaceNotPlanar) {
    clause = ": " + p.message + (use_hull || !problem.fixable() ? "" : kHullHint);
    where = at(p.face, p.vertex);
  } else if (problem.kind == MeshProblem::Kind::kDegenerate) {
    clause = ": " + p.message;
    where = at(p.face, p.vertex);
  } else {
    clause = " " + meshProblemClause(mesh, fmt::format("vertex {}", problem.vertex),
                                     fmt::format("face {}", problem.face),
                                     options.planarity_fraction, !use_hull);
    where = at(problem.face, problem.vertex);
  }
  if (!use_hull) throw InputError(pj.file(), where, fmt::format("part \"{}\"{}", part.id, clause));
  spdlog::warn("{}: {}: part \"{}\"{}; using its convex hull", pj.file(), where, part.id, clause);
  part.geometry = mesh.hull;
  report.hulled_parts.push_back(part.id);
}

Part readPart(const JsonAt& pj, double scale, const LoadOptions& options, LoadReport& report) {
  if (!pj.isObject()) pj.fail("expected a part object");
  Part part;
  part.id = pj["id"].string();
  const JsonAt vj = pj["vertices"];
  const size_t nv = vj.arraySize();
  for (size_t v = 0; v < nv; ++v) part.geometry.vertices.push_back(vj.at(v).vec3() * scale);
  const JsonAt fj = pj["faces"];
  const size_t nf = fj.arraySize();
  for (size_t f = 0; f < nf; ++f) {
    const JsonAt face = fj.at(f);
    const size_t k = face.arraySize();
    if (k < 3) face.fail(fmt::format("a face needs 3 or more vertex indices, got {}", k));
    std::vector<int> indices;
    for (size_t i = 0; i < k; ++i) {
      const long index = face.at(i).integer();
      if (index < 0 || index >= static_cast<long>(nv)) {
        face.at(i).fail(
            fmt::format("vertex index {} is out of range: part \"{}\" has {} vertices "
                        "(0..{})",
                        index, part.id, nv, static_cast<long>(nv) - 1));
      }
      indices.push_back(static_cast<int>(index));
    }
    part.geometry.faces.push_back(std::move(indices));
  }
  part.X_WP = readPose(pj["pose"], scale);
  if (const auto g = pj.find("ground")) part.ground = g->boolean();
  checkPartGeometry(part, pj, options, report);
  if (const auto m = pj.find("mass")) {
    part.mass = m->number();
    if (part.mass <= 0) m->fail(fmt::format("mass must be positive (kg), got {}", part.mass));
  } else {
    part.mass = options.density * volume(part.geometry);
  }
  return part;
}

// The part a JSON id names (failing there when the design has none of that id).
int partIndexAt(const JsonAt& id, const std::unordered_map<std::string, int>& index) {
  const std::string s = id.string();
  const auto it = index.find(s);
  if (it == index.end()) id.fail(fmt::format("unknown part id \"{}\"", s));
  return it->second;
}

Interface readInterface(const JsonAt& ij, double scale,
                        const std::unordered_map<std::string, int>& index) {
  Interface c;
  c.a = partIndexAt(ij["a"], index);
  const auto b = ij.find("b");  // null or absent: the ground
  c.b = b ? partIndexAt(*b, index) : Interface::kGround;
  c.normal_W = ij["normal"].vec3();
  c.area = ij["area"].number() * scale * scale;
  const JsonAt poly = ij["polygon"];
  const size_t n = poly.arraySize();
  for (size_t k = 0; k < n; ++k) c.polygon_W.push_back(poly.at(k).vec3() * scale);
  return c;
}

// A connection (docs/design-format.md, "Connections"): its parts, and what it says of them.
Connection readConnection(const JsonAt& cj, double scale,
                          const std::unordered_map<std::string, int>& index) {
  Connection c;
  for (const std::string& key : cj.keys())
    if (key != "a" && key != "b" && key != "mu" && key != "bolts")
      cj[key].fail("unknown key of a connection (a, b, mu, bolts)");
  c.a = partIndexAt(cj["a"], index);
  const auto b = cj.find("b");  // null or absent: the ground
  c.b = b ? partIndexAt(*b, index) : Interface::kGround;
  if (c.a == c.b) cj["b"].fail("a connection joins two different parts");
  if (const auto mu = cj.find("mu")) {
    c.mu = mu->number();
    if (!(c.mu >= 0 && c.mu <= 10)) mu->fail(fmt::format("mu {} is not in [0, 10]", c.mu));
  }
  if (const auto bj = cj.find("bolts")) {
    Bolts bolts;
    for (const std::string& key : bj->keys())
      if (key != "count" && key != "spacing" && key != "tension" && key != "shear")
        (*bj)[key].fail("unknown key of bolts (count or spacing, tension, shear)");
    const auto count = bj->find("count"), spacing = bj->find("spacing");
    if (static_cast<bool>(count) == static_cast<bool>(spacing))
      bj->fail("bolts need exactly one of count and spacing");
    if (count) {
      const long n = count->integer();
      if (n < 1 || n > 10000) count->fail(fmt::format("count {} is not in [1, 10000]", n));
      bolts.count = static_cast<int>(n);
    } else {
      bolts.spacing = spacing->number() * scale;
      if (!(bolts.spacing > 0 && std::isfinite(bolts.spacing)))
        spacing->fail(fmt::format("spacing {} must be positive", spacing->number()));
    }
    const auto newtons = [](const JsonAt& j, const char* what) {
      const double x = j.number();
      if (!(x >= 0 && std::isfinite(x))) j.fail(fmt::format("{} {} N must be >= 0", what, x));
      return x;
    };
    bolts.tension = newtons((*bj)["tension"], "tension");
    if (const auto shear = bj->find("shear")) bolts.shear = newtons(*shear, "shear");
    c.bolts = bolts;
  }
  return c;
}

}  // namespace

Design readBaustelleJson(const Json& root, const std::string& file, const LoadOptions& options,
                         LoadReport& report) {
  const JsonAt doc(root, "", file);
  const JsonAt format = doc["format"];
  if (format.string() != "baustelle-design") {
    format.fail(
        fmt::format("unknown format \"{}\": expected \"baustelle-design\"", format.string()));
  }
  if (const auto version = doc.find("version"); version && version->integer() != 1) {
    version->fail(
        fmt::format("unsupported version {}: this build reads version 1", version->integer()));
  }
  const double scale = [&] {
    const auto units = doc.find("units");
    return units ? unitScale(*units) : 1.0;
  }();

  Design design;
  design.source = file;
  if (const auto name = doc.find("name")) {
    design.name = name->string();
  } else {
    design.name = stemOf(file);
  }
  if (const auto origin = doc.find("origin")) {
    design.origin.generator = (*origin)["generator"].string();
    design.origin.seed = static_cast<uint64_t>((*origin)["seed"].integer());
    if (const auto params = origin->find("params")) {
      for (const auto& [key, value] : root["origin"]["params"].items()) {
        if (!value.is_number()) (*params)[key].fail("a parameter value must be a number");
        design.origin.params[key] = value.get<double>();
      }
    }
  }
  const JsonAt parts = doc["parts"];
  const size_t n = parts.arraySize();
  if (n == 0) parts.fail("the design has no parts");
  std::unordered_map<std::string, int> index;
  for (size_t i = 0; i < n; ++i) {
    const JsonAt pj = parts.at(i);
    Part part = readPart(pj, scale, options, report);
    const auto [it, fresh] = index.emplace(part.id, static_cast<int>(i));
    if (!fresh) {
      pj["id"].fail(fmt::format("duplicate id \"{}\" (also /parts/{})", part.id, it->second));
    }
    design.parts.push_back(std::move(part));
  }
  if (const auto interfaces = doc.find("interfaces")) {
    const size_t m = interfaces->arraySize();
    for (size_t k = 0; k < m; ++k) {
      design.interfaces.push_back(readInterface(interfaces->at(k), scale, index));
    }
  }
  finalizeDesign(design, options.design);
  if (const auto connections = doc.find("connections")) {
    const size_t m = connections->arraySize();
    for (size_t k = 0; k < m; ++k) {
      const JsonAt cj = connections->at(k);
      const Connection c = readConnection(cj, scale, index);
      const auto same = [&](int a, int b) { return std::minmax(a, b) == std::minmax(c.a, c.b); };
      for (size_t j = 0; j < k; ++j)
        if (same(design.connections[j].a, design.connections[j].b))
          cj.fail(fmt::format("a second connection of the same parts (also /connections/{})", j));
      // Only parts that touch are connected: their interfaces carry what it says.
      if (std::none_of(design.interfaces.begin(), design.interfaces.end(),
                       [&](const Interface& f) { return same(f.a, f.b); }))
        cj.fail(fmt::format("{} and {} do not touch (no interface between them)",
                            design.parts[c.a].id,
                            c.b == Interface::kGround ? "the ground" : design.parts[c.b].id));
      design.connections.push_back(c);
    }
  }
  return design;
}

}  // namespace baustelle::io_detail

namespace baustelle {

std::string designToJson(const Design& design) {
  using io_detail::Json;
  using io_detail::vec3Json;
  std::string out;
  out += "{\n  \"format\": \"baustelle-design\",\n  \"version\": 1,\n";
  out += "  \"name\": " + Json(design.name).dump() + ",\n  \"units\": \"m\",\n";
  if (!design.origin.generator.empty()) {
    const Json origin = {{"generator", design.origin.generator},
                         {"seed", design.origin.seed},
                         {"params", design.origin.params}};
    out += "  \"origin\": " + origin.dump() + ",\n";
  }
  out += "  \"parts\": [";
  for (size_t i = 0; i < design.parts.size(); ++i) {
    const Part& part = design.parts[i];
    const std::string what = fmt::format("part \"{}\"", part.id);
    for (const Vec3& v : part.geometry.vertices) io_detail::requireFinite(v, what + " vertex");
    if (!part.X_WP.matrix().allFinite() || !std::isfinite(part.mass)) {
      throw std::invalid_argument(what + ": pose or mass is not finite");
    }
    const Mat3 R = part.X_WP.linear();
    Quat q(R);
    q.normalize();
    if (q.w() < 0) q.coeffs() *= -1.0;
    Json rotation = Json::array();
    for (int r = 0; r < 3; ++r) rotation.push_back(Json::array({R(r, 0), R(r, 1), R(r, 2)}));
    Json pose = {{"position", vec3Json(part.X_WP.translation())},
                 {"quaternion", Json::array({q.w(), q.x(), q.y(), q.z()})},
                 {"rotation", rotation}};
    Json vertices = Json::array();
    for (const Vec3& v : part.geometry.vertices) vertices.push_back(vec3Json(v));
    out += i == 0 ? "\n" : ",\n";
    out += "    {\"id\": " + Json(part.id).dump() + ", \"mass\": " + Json(part.mass).dump() +
           ", \"ground\": " + (part.ground ? "true" : "false") + ",\n";
    out += "     \"pose\": " + pose.dump() + ",\n";
    out += "     \"vertices\": " + vertices.dump() + ",\n";
    out += "     \"faces\": " + Json(part.geometry.faces).dump() + "}";
  }
  out += "\n  ]";
  if (!design.interfaces.empty()) {
    out += ",\n  \"interfaces\": [";
    for (size_t k = 0; k < design.interfaces.size(); ++k) {
      const Interface& c = design.interfaces[k];
      if (c.a < 0 || c.a >= design.size() || c.b < Interface::kGround || c.b >= design.size()) {
        throw std::invalid_argument(fmt::format("interface {} joins parts that do not exist", k));
      }
      Json polygon = Json::array();
      for (const Vec3& p : c.polygon_W) {
        io_detail::requireFinite(p, "interface polygon");
        polygon.push_back(vec3Json(p));
      }
      io_detail::requireFinite(c.normal_W, "interface normal");
      if (!std::isfinite(c.area)) throw std::invalid_argument("interface area is not finite");
      const Json b = c.b == Interface::kGround ? Json(nullptr) : Json(design.parts[c.b].id);
      out += k == 0 ? "\n" : ",\n";
      out += "    {\"a\": " + Json(design.parts[c.a].id).dump() + ", \"b\": " + b.dump() +
             ", \"area\": " + Json(c.area).dump() + ", \"normal\": " + vec3Json(c.normal_W).dump() +
             ",\n     \"polygon\": " + polygon.dump() + "}";
    }
    out += "\n  ]";
  }
  if (!design.connections.empty()) {
    out += ",\n  \"connections\": [";
    for (size_t k = 0; k < design.connections.size(); ++k) {
      const Connection& c = design.connections[k];
      if (c.a < 0 || c.a >= design.size() || c.b < Interface::kGround || c.b >= design.size()) {
        throw std::invalid_argument(fmt::format("connection {} joins parts that do not exist", k));
      }
      Json j = {{"a", design.parts[c.a].id},
                {"b", c.b == Interface::kGround ? Json(nullptr) : Json(design.parts[c.b].id)}};
      if (c.mu >= 0) j["mu"] = c.mu;
      if (c.bolts) {
        Json bolts = {{"tension", c.bolts->tension}, {"shear", c.bolts->shear}};
        if (c.bolts->count > 0)
          bolts["count"] = c.bolts->count;
        else
          bolts["spacing"] = c.bolts->spacing;
        j["bolts"] = bolts;
      }
      out += (k == 0 ? "\n    " : ",\n    ") + j.dump();
    }
    out += "\n  ]";
  }
  out += "\n}\n";
  return out;
}

}  // namespace baustelle
