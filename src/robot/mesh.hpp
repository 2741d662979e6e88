#pragma once
// Minimal mesh readers for collision geometry: only the vertices matter, because a mesh becomes
// the convex hull of its vertices.

#include <string>
#include <vector>

#include "geometry/pose.hpp"

namespace baustelle {

/// The vertices of an OBJ ("v x y z" lines) or STL (binary or ASCII) file, chosen by extension
/// (case-insensitive .obj / .stl). Throws InputError (design/error.hpp) naming the file for an
/// unreadable file, an unknown extension, a malformed number or a truncated binary STL.
std::vector<Vec3> readMeshVertices(const std::string& path);

}  // namespace baustelle
