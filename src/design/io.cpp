// Format dispatch, file access (atomic writes) and the hull-checked mesh import shared by the
// OBJ and COMPAS loaders.
#include "design/io.hpp"
#include "core/file.hpp"
#include "core/limits.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "design/finalize.hpp"
#include "design/io_detail.hpp"

namespace baustelle {

namespace io_detail {

std::string stemOf(const std::string& file) {
  const std::string stem = std::filesystem::path(file).stem().string();
  return stem.empty() ? std::string("design") : stem;
}

MeshImport importConvexMesh(const std::vector<Vec3>& points,
                            const std::vector<std::vector<int>>& faces, double tol) {
  MeshImport out;
  if (points.size() < 4) {
    out.problem.message = fmt::format("has {} vertices, a solid needs 4 or more", points.size());
    return out;
  }
  try {
    out.hull = convexHull(points);
  } catch (const std::invalid_argument&) {
    out.problem.message = "is flat or degenerate (all its vertices lie on a plane or a line)";
    return out;
  }
  if (const GeometryProblem p = findGeometryProblem(out.hull, tol)) {
    out.problem.message = "is degenerate: its convex hull is not a valid solid (" + p.message + ")";
    return out;
  }
  const int nh = static_cast<int>(out.hull.faces.size());
  std::vector<Vec3> normal(nh), centroid(nh);
  for (int h = 0; h < nh; ++h) {
    normal[h] = faceNormal(out.hull, h);
    centroid[h] = faceCentroid(out.hull, h);
  }
  // Depth of a point below the hull boundary (0 on it, > 0 inside).
  const auto depth = [&](const Vec3& p) {
    double d = std::numeric_limits<double>::infinity();
    for (int h = 0; h < nh; ++h) d = std::min(d, -normal[h].dot(p - centroid[h]));
    return d;
  };
  for (int v = 0; v < static_cast<int>(points.size()); ++v) {
    const double d = depth(points[v]);
    if (d > tol) {
      out.problem = {
          v, -1, d,
          fmt::format("is not convex: vertex {} lies {:.3g} m inside its convex hull", v, d), true};
      return out;
    }
  }
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    bool on_hull_plane = false;
    for (int h = 0; h < nh && !on_hull_plane; ++h) {
      on_hull_plane = true;
      for (int i : faces[f]) {
        if (std::abs(normal[h].dot(points[i] - centroid[h])) > tol) {
          on_hull_plane = false;
          break;
        }
      }
    }
    if (!on_hull_plane) {
      out.problem = {-1, f, 0.0,
                     fmt::format("is not convex: face {} is not planar or cuts through the inside "
                                 "of its convex hull",
                                 f),
                     true};
      return out;
    }
  }
  return out;
}

Part partFromWorldGeometry(std::string id, const ConvexPolytope& geometry_W, double density) {
  Part part;
  part.id = std::move(id);
  const Vec3 c = volumeCentroid(geometry_W);
  part.geometry = geometry_W;
  for (Vec3& v : part.geometry.vertices) v -= c;
  part.X_WP = Pose::Identity();
  part.X_WP.translation() = c;
  part.mass = density * volume(part.geometry);
  return part;
}

}  // namespace io_detail

namespace {

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

Design parseDesign(std::string_view text, const std::string& file, const LoadOptions& options) {
  DesignFormat format = options.format;
  if (format == DesignFormat::kAuto) {
    const size_t first = text.find_first_not_of(" \t\r\n");
    const bool json = first != std::string_view::npos && (text[first] == '{' || text[first] == '[');
    format = json ? DesignFormat::kJson : DesignFormat::kObj;
  }
  if (format == DesignFormat::kObj) return io_detail::readObj(text, file, options);

  const io_detail::Json root = io_detail::parseJson(text, file);
  if (!root.is_object()) {
    throw InputError(file, "", "expected a JSON object at the top level");
  }
  if (root.contains("format")) return io_detail::readBaustelleJson(root, file, options);
  if (io_detail::isCompasAssembly(root)) return io_detail::readCompasAssembly(root, file, options);
  throw InputError(file, "/format",
                   "missing field \"format\": neither a baustelle-design file (\"format\": "
                   "\"baustelle-design\") nor a COMPAS assembly (\"dtype\": "
                   "\"compas_assembly.datastructures/Assembly\")");
}

Design loadDesign(const std::filesystem::path& path, const LoadOptions& options) {
  const std::string text = readTextFile(path.string(), limits::kDesignBytes);
  LoadOptions opts = options;
  if (opts.format == DesignFormat::kAuto) {
    const std::string ext = lowerExtension(path);
    if (ext == ".obj") opts.format = DesignFormat::kObj;
    if (ext == ".json") opts.format = DesignFormat::kJson;
  }
  return parseDesign(text, path.string(), opts);
}

void writeDesign(const Design& design, const std::filesystem::path& path) {
  writeFileAtomically(path.string(), designToJson(design));
}

}  // namespace baustelle
