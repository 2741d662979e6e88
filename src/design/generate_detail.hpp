#pragma once
// Internals shared by the generate_*.cpp files (not part of the public API).

#include <map>
#include <span>
#include <string>
#include <vector>

#include "design/generate.hpp"

namespace baustelle::generate_detail {

/// Parameter values after defaults and validation.
class ParamValues {
 public:
  explicit ParamValues(std::map<std::string, double> values) : values_(std::move(values)) {}
  double operator[](const std::string& name) const { return values_.at(name); }
  int integer(const std::string& name) const { return static_cast<int>(values_.at(name)); }
  const std::map<std::string, double>& all() const { return values_; }

 private:
  std::map<std::string, double> values_;
};

/// "P000"-style id of part i of n.
std::string partId(int i, int n);

/// A part from its world-frame geometry (faces counter-clockwise from outside): the part frame
/// is put at the volume centroid with z_P = z_axis_W (normalised) and x_P the projection of
/// x_hint_W (or of another world axis when x_hint_W is parallel to z_axis_W).
Part makePart(std::string id, const ConvexPolytope& geometry_W, const Vec3& z_axis_W, double mass,
              bool ground, const Vec3& x_hint_W = Vec3::UnitX());

/// The interface of a face known to be shared exactly: polygon_W is face f of a's world
/// geometry (counter-clockwise about a's outward normal, which points into b).
Interface sharedFaceInterface(int a, int b, const ConvexPolytope& geometry_a_W, int f);

/// The ground interface of face f of part a's world geometry (lying on z = 0, facing down):
/// the polygon reversed so it is counter-clockwise about +z.
Interface groundInterface(int a, const ConvexPolytope& geometry_a_W, int f);

/// The overlap of two coplanar, opposite faces (face fa of geometry a, face fb of geometry b,
/// world frame) as an interface from a into b; empty polygon if they do not overlap.
Interface coplanarFaceInterface(int a, const ConvexPolytope& geometry_a_W, int fa, int b,
                                const ConvexPolytope& geometry_b_W, int fb);

/// The contact interfaces between the world-frame geometries of a set of parts: for every pair of
/// faces with opposite normals on the same plane (within tol, metres), their overlap (the face
/// itself when both faces have the same corners); and for every face on z = 0 facing down, a
/// ground interface. ground[i] is set when part i has a ground interface.
std::vector<Interface> contactInterfaces(const std::vector<ConvexPolytope>& geometry_W,
                                         std::vector<bool>& ground, double tol = 1e-9);

/// Axis-aligned box [lo, hi] as a polytope (faces counter-clockwise from outside).
ConvexPolytope boxPolytope(const Vec3& lo, const Vec3& hi);

/// A hexahedron from its 8 corners: quads b[0..3] and t[0..3] with b_k joined to t_k (both in the
/// same rotational order). Faces: b, t, and the sides (b_k, b_k+1, t_k+1, t_k), wound outward
/// whichever rotational order the quads have.
ConvexPolytope hexahedron(std::span<const Vec3, 4> b, std::span<const Vec3, 4> t);

/// Throws InputError("<generator:NAME>", "--param", problem).
[[noreturn]] void paramError(const std::string& generator, const std::string& problem);

// The generators (params already validated against their ParamInfo lists).
std::vector<ParamInfo> bugaParams();
std::vector<ParamInfo> wallParams();
std::vector<ParamInfo> archParams();
std::vector<ParamInfo> domeParams();
std::vector<ParamInfo> towerParams();
Design generateBuga(const ParamValues& p, uint64_t seed);
Design generateWall(const ParamValues& p, uint64_t seed);
Design generateArch(const ParamValues& p, uint64_t seed);
Design generateDome(const ParamValues& p, uint64_t seed);
Design generateTower(const ParamValues& p, uint64_t seed);

}  // namespace baustelle::generate_detail
