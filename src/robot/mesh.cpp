#include "robot/mesh.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/file.hpp"
#include "core/limits.hpp"

namespace baustelle {

namespace {

std::string lowerExtension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string readWholeFile(const std::string& path) {
  return readTextFile(path, limits::kMeshBytes);
}

Vec3 parseTriple(std::istringstream& in, const std::string& path, int line) {
  Vec3 v;
  if (!(in >> v.x() >> v.y() >> v.z())) {
    throw InputError(path, fmt::format("line {}", line), "expected three numbers");
  }
  return v;
}

// Every "v x y z" line; faces, normals and texture coordinates do not matter for a hull.
std::vector<Vec3> readObj(const std::string& path, const std::string& text) {
  std::vector<Vec3> vertices;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    std::istringstream in(line);
    std::string tag;
    if (!(in >> tag) || tag != "v") continue;
    vertices.push_back(parseTriple(in, path, number));
  }
  return vertices;
}

std::vector<Vec3> readAsciiStl(const std::string& path, const std::string& text) {
  std::vector<Vec3> vertices;
  std::istringstream lines(text);
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    std::istringstream in(line);
    std::string tag;
    if (!(in >> tag) || tag != "vertex") continue;
    vertices.push_back(parseTriple(in, path, number));
  }
  return vertices;
}

std::vector<Vec3> readBinaryStl(const std::string& path, const std::string& bytes) {
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, sizeof count);
  if (bytes.size() < 84 + 50 * static_cast<std::size_t>(count)) {
    throw InputError(
        path, "",
        fmt::format("binary STL truncated: {} bytes for {} triangles", bytes.size(), count));
  }
  std::vector<Vec3> vertices;
  vertices.reserve(3 * count);
  for (std::uint32_t t = 0; t < count; ++t) {
    const char* tri = bytes.data() + 84 + 50 * static_cast<std::size_t>(t) + 12;  // skip normal
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, tri + 12 * k, sizeof xyz);
      vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
  }
  return vertices;
}

}  // namespace

std::vector<Vec3> readMeshVertices(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext != "obj" && ext != "stl") {
    throw InputError(path, "", "unsupported mesh format (use .obj or .stl)");
  }
  const std::string bytes = readWholeFile(path);
  if (ext == "obj") return readObj(path, bytes);
  // A binary STL may also start with "solid"; its exact size decides.
  if (bytes.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, sizeof count);
    const bool looks_binary = bytes.size() == 84 + 50 * static_cast<std::size_t>(count);
    if (looks_binary || bytes.compare(0, 5, "solid") != 0) return readBinaryStl(path, bytes);
  }
  if (bytes.compare(0, 5, "solid") == 0) return readAsciiStl(path, bytes);
  throw InputError(path, "", "not an STL file (too short)");
}

}  // namespace baustelle
