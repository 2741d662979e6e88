#include "design/design.hpp"

namespace baustelle {

int Design::indexOf(const std::string& id) const {
  if (!index_by_id.empty()) {
    const auto it = index_by_id.find(id);
    return it == index_by_id.end() ? -1 : it->second;
  }
  // Before finalizeDesign (e.g. inside a generator) fall back to a scan.
  for (int i = 0; i < size(); ++i) {
    if (parts[i].id == id) return i;
  }
  return -1;
}

std::vector<int> Design::groundParts() const {
  std::vector<int> out;
  for (int i = 0; i < size(); ++i) {
    if (parts[i].ground) out.push_back(i);
  }
  return out;
}

std::vector<Vec3> Design::worldVertices(int i) const {
  const Part& part = parts.at(i);
  std::vector<Vec3> out;
  out.reserve(part.geometry.vertices.size());
  for (const Vec3& v : part.geometry.vertices) out.push_back(part.X_WP * v);
  return out;
}

Aabb Design::bounds() const {
  Aabb box;
  for (const Part& part : parts) box.extend(boundingBox(part.geometry, part.X_WP));
  return box;
}

}  // namespace baustelle
