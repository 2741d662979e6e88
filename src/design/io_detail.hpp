#pragma once
// Internals shared by the design loaders (io_*.cpp): JSON parsing with error positions, a JSON
// accessor that knows its path for error messages, and the hull-checked import of polygon
// meshes. Not part of the public API (see io.hpp).

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "design/design.hpp"
#include "design/io.hpp"

namespace baustelle::io_detail {

/// Appended to a fixable geometry error: what replaces the part by its convex hull (only
/// `inspect` has the flag; the API has the option).
inline constexpr const char* kHullHint =
    " (its convex hull would do: `baustelle inspect --hull` loads it so, LoadOptions::"
    "hull_nonconvex in the API)";

using Json = nlohmann::json;

/// Parses JSON text. Syntax errors (truncated file, NaN literal, ...) throw InputError with
/// where = "line L, column C"; numbers that overflow a double (1e999) and duplicate keys throw
/// with where = the JSON path of the value.
Json parseJson(std::string_view text, const std::string& file);

/// "line L, column C" of a byte offset in text.
std::string lineColumn(std::string_view text, size_t offset);

/// JSON pointer component for key ("~" -> "~0", "/" -> "~1").
std::string pointerEscape(std::string_view key);

/// A JSON value with its path (a JSON pointer) in a file, for one-line error messages.
class JsonAt {
 public:
  JsonAt(const Json& value, std::string path, const std::string& file)
      : value_(&value), path_(std::move(path)), file_(&file) {}

  const Json& json() const { return *value_; }
  const std::string& path() const { return path_; }
  const std::string& file() const { return *file_; }
  /// Throws InputError(file, path, problem).
  [[noreturn]] void fail(const std::string& problem) const;

  bool isObject() const { return value_->is_object(); }
  bool isArray() const { return value_->is_array(); }
  /// The member key; fails with "missing field" if absent or null, or if this is no object.
  JsonAt operator[](std::string_view key) const;
  /// The member key, or nothing when absent or null.
  std::optional<JsonAt> find(std::string_view key) const;
  /// Element i of an array (i < size()).
  JsonAt at(size_t i) const;
  /// Number of elements; fails unless this is an array (of exactly n elements, if n >= 0).
  size_t arraySize(long n = -1) const;
  /// Keys of an object, in the file's (sorted) order; fails unless this is an object.
  std::vector<std::string> keys() const;

  double number() const;       ///< a finite number
  long integer() const;        ///< an integer
  bool boolean() const;        ///< true/false
  std::string string() const;  ///< a string
  Vec3 vec3() const;           ///< [x, y, z], finite

 private:
  const Json* value_;
  std::string path_;
  const std::string* file_;
};

/// Why a polygon mesh is not a valid convex part (see importConvexMesh).
struct MeshProblem {
  int vertex = -1;       ///< offending vertex (index into the points given), or -1
  int face = -1;         ///< offending face (index into the faces given), or -1
  double depth = 0;      ///< m: how far the vertex lies inside the hull
  std::string message;   ///< one clause, empty when the mesh is fine
  bool fixable = false;  ///< true when the convex hull is a valid solid (non-convex input)
};

/// A mesh checked against its convex hull.
struct MeshImport {
  ConvexPolytope hull;  ///< convex hull of the points (same frame), coplanar facets merged
  MeshProblem problem;  ///< empty message: the mesh is convex and hull is its exact shape
};

/// Checks that the closed polygon mesh (points, faces) is convex: every point on the boundary of
/// the convex hull and every face on one hull plane, within tol (m). The face winding does not
/// matter: the hull's faces are used.
MeshImport importConvexMesh(const std::vector<Vec3>& points,
                            const std::vector<std::vector<int>>& faces, double tol);

/// A part from its world-frame geometry: part frame at the volume centroid with the world's
/// orientation, mass = density * volume.
Part partFromWorldGeometry(std::string id, const ConvexPolytope& geometry_W, double density);

/// The file's stem, the default design name.
std::string stemOf(const std::string& file);

/// Loaders (io_json.cpp, io_obj.cpp, io_compas.cpp); each returns a finalized design.
Design readBaustelleJson(const Json& root, const std::string& file, const LoadOptions& options);
Design readObj(std::string_view text, const std::string& file, const LoadOptions& options);
bool isCompasAssembly(const Json& root);
Design readCompasAssembly(const Json& root, const std::string& file, const LoadOptions& options);

}  // namespace baustelle::io_detail
