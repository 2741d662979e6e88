// Writing a design as COMPAS assembly data (io_compas.hpp). The keys and their order follow
// compas 1.x's json_dump of compas_cra's samples (tests/data/compas), which io_compas.cpp reads.
#include <algorithm>
#include <stdexcept>

#include "core/hash.hpp"
#include "design/io_compas.hpp"

namespace baustelle {

namespace {

using nlohmann::json;

bool isCanonicalWholeNumber(const std::string& s) {
  if (s.empty() || s.size() > 18) return false;   // fits a long on every platform
  if (s.size() > 1 && s[0] == '0') return false;  // "007" is no Python literal
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The part as compas_assembly Block data (a compas Mesh): vertices at the target in world
// coordinates, keyed 0..n-1, faces as the part's exact surface has them.
json blockData(const Design& design, int i) {
  const Part& part = design.parts[i];
  json vertex = json::object(), face = json::object(), facedata = json::object();
  const std::vector<Vec3> world = design.worldVertices(i);
  for (std::size_t v = 0; v < world.size(); ++v)
    vertex[std::to_string(v)] = {{"x", world[v].x()}, {"y", world[v].y()}, {"z", world[v].z()}};
  for (std::size_t f = 0; f < part.geometry.faces.size(); ++f) {
    face[std::to_string(f)] = part.geometry.faces[f];
    facedata[std::to_string(f)] = json::object();
  }
  return {{"attributes", {{"name", part.id}, {"node", nullptr}}},
          {"default_vertex_attributes", {{"x", 0.0}, {"y", 0.0}, {"z", 0.0}}},
          {"default_edge_attributes", json::object()},
          {"default_face_attributes", json::object()},
          {"vertex", std::move(vertex)},
          {"face", std::move(face)},
          {"facedata", std::move(facedata)},
          {"edgedata", json::object()},
          {"max_vertex", static_cast<long>(world.size()) - 1},
          {"max_face", static_cast<long>(part.geometry.faces.size()) - 1}};
}

// A contact polygon as compas_assembly Interface data, as compas_cra stores them in its edges
// (tests/data/compas/concave-long.json): the polygon's points in world coordinates, its area
// ("size") and a frame at its first point whose z axis is the interface's normal.
json interfaceData(const Interface& contact, const std::string& guid_seed) {
  const std::vector<Vec3>& points = contact.polygon_W;
  const Vec3 z = contact.normal_W.normalized();
  Vec3 x = z.unitOrthogonal();
  for (std::size_t k = 1; k < points.size(); ++k) {
    const Vec3 edge = points[k] - points[0];
    const Vec3 in_plane = edge - edge.dot(z) * z;
    if (in_plane.norm() > 1e-12) {
      x = in_plane.normalized();
      break;
    }
  }
  const auto xyz = [](const Vec3& v) { return json{v.x(), v.y(), v.z()}; };
  json point_list = json::array();
  for (const Vec3& v : points) point_list.push_back(xyz(v));
  const json frame = {{"point", xyz(points.empty() ? Vec3::Zero() : points[0])},
                      {"xaxis", xyz(x)},
                      {"yaxis", xyz(z.cross(x))}};
  return {{"frame", compasEnvelope("compas.geometry/Frame", frame, guid_seed + "/frame")},
          {"size", contact.area},
          {"points", std::move(point_list)},
          {"forces", nullptr},
          {"mesh", nullptr}};
}

}  // namespace

std::vector<std::string> compasNodeKeys(const Design& design) {
  std::vector<std::string> keys;
  const bool ids_are_keys = std::all_of(design.parts.begin(), design.parts.end(),
                                        [](const Part& p) { return isCanonicalWholeNumber(p.id); });
  for (int i = 0; i < design.size(); ++i)
    keys.push_back(ids_are_keys ? design.parts[i].id : std::to_string(i));
  return keys;
}

std::string compasGuid(std::string_view seed) {
  const std::string prefix = "fnv1a64:";
  std::string hex = fnv1a64(std::string(seed) + "#guid-a").substr(prefix.size()) +
                    fnv1a64(std::string(seed) + "#guid-b").substr(prefix.size());
  hex[12] = '4';  // version 4
  const int y = hex[16] <= '9' ? hex[16] - '0' : hex[16] - 'a' + 10;
  hex[16] = "89ab"[y & 3];  // the RFC 4122 variant
  return hex.substr(0, 8) + "-" + hex.substr(8, 4) + "-" + hex.substr(12, 4) + "-" +
         hex.substr(16, 4) + "-" + hex.substr(20, 12);
}

json compasEnvelope(std::string_view dtype, json data, std::string_view guid_seed) {
  return {{"dtype", dtype}, {"data", std::move(data)}, {"guid", compasGuid(guid_seed)}};
}

json compasAssemblyJson(const Design& design, const CompasAssemblyExtras& extras) {
  const int n = design.size();
  const bool per_part = static_cast<int>(extras.node_attributes.size()) == n &&
                        std::all_of(extras.node_attributes.begin(), extras.node_attributes.end(),
                                    [](const json& j) { return j.is_object(); });
  if (!extras.node_attributes.empty() && !per_part)
    throw std::invalid_argument(
        "compasAssemblyJson: node_attributes must be empty or one object a part");
  const std::vector<std::string> keys = compasNodeKeys(design);
  json node = json::object(), edge = json::object(), adjacency = json::object();
  long max_node = -1;
  for (int i = 0; i < n; ++i) {
    const std::string& key = keys[i];
    json attributes = {
        {"block", compasEnvelope("compas_assembly.datastructures/Block", blockData(design, i),
                                 extras.guid_seed + "/block/" + key)},
        {"is_support", design.parts[i].ground},
        {"part", design.parts[i].id},
        {"mass", design.parts[i].mass}};
    if (!extras.node_attributes.empty()) attributes.update(extras.node_attributes[i]);
    node[key] = std::move(attributes);
    edge[key] = json::object();
    adjacency[key] = json::object();
    max_node = std::max(max_node, std::stol(key));
  }
  // One edge a pair of touching parts, holding their contact polygons (the ground has no node:
  // its interfaces are the supports' is_support).
  for (std::size_t k = 0; k < design.interfaces.size(); ++k) {
    const Interface& contact = design.interfaces[k];
    if (contact.b == Interface::kGround) continue;
    const std::string &u = keys[contact.a], &v = keys[contact.b];
    json& attributes = edge[u][v];
    if (!attributes.contains("interfaces")) attributes["interfaces"] = json::array();
    const std::string seed = extras.guid_seed + "/interface/" + std::to_string(k);
    attributes["interfaces"].push_back(compasEnvelope("compas_assembly.datastructures/Interface",
                                                      interfaceData(contact, seed), seed));
    adjacency[u][v] = nullptr;
    adjacency[v][u] = nullptr;
  }
  json node_defaults = {
      {"block", nullptr}, {"is_support", false}, {"part", nullptr}, {"mass", nullptr}};
  node_defaults.update(extras.node_defaults);
  json graph = {{"attributes", {{"name", "Graph"}}},
                {"default_node_attributes", std::move(node_defaults)},
                {"default_edge_attributes", {{"interfaces", nullptr}}},
                {"node", std::move(node)},
                {"edge", std::move(edge)},
                {"adjacency", std::move(adjacency)},
                {"max_node", max_node}};
  json attributes = {{"name", design.name}};
  attributes.update(extras.attributes);
  // The graph's envelope has no guid in the samples either.
  json data = {{"attributes", std::move(attributes)},
               {"graph", {{"dtype", "compas.datastructures/Graph"}, {"data", std::move(graph)}}}};
  return compasEnvelope("compas_assembly.datastructures/Assembly", std::move(data),
                        extras.guid_seed + "/assembly");
}

}  // namespace baustelle
