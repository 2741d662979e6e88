#pragma once
// Bounds on what Baustelle reads, so that no input makes it run out of memory, time or stack.
// Each is far above what a real input needs: the 376-part pavilion's design is 2 MB, its plan
// about 4 MB, the URDFs 6 kB, the domain 3 kB, and no document nests deeper than 12 levels.

#include <cstddef>

namespace baustelle::limits {

inline constexpr std::size_t kMiB = std::size_t{1} << 20;

// Bytes per kind of file (readTextFile's max_bytes).
inline constexpr std::size_t kDesignBytes = 256 * kMiB;   ///< baustelle JSON, OBJ, COMPAS
inline constexpr std::size_t kPlanBytes = 1024 * kMiB;    ///< plan files
inline constexpr std::size_t kFramesBytes = 1024 * kMiB;  ///< frames exports (report --frames)
inline constexpr std::size_t kUrdfBytes = 16 * kMiB;
inline constexpr std::size_t kMeshBytes = 256 * kMiB;  ///< OBJ/STL meshes a URDF names
inline constexpr std::size_t kPddlBytes = 16 * kMiB;   ///< domains and problems
inline constexpr std::size_t kOrderBytes = 64 * kMiB;  ///< stability --order files
inline constexpr std::size_t kDefaultBytes = 256 * kMiB;

/// Nesting depth of JSON arrays and objects, XML elements and PDDL lists: parsers (nlohmann's
/// DOM, TinyXML, urdfdom, the PDDL formula parser) recurse once per level.
inline constexpr int kMaxNesting = 128;

/// m: coordinates, sizes and offsets in designs and robot models (10 km). A building site is
/// far smaller; beyond it, products of poses overflow or lose every digit of a millimetre.
inline constexpr double kMaxLength = 1e4;

/// The smallest scale at which parts may be used (--part-scale, a plan's site.part_scale): a
/// part shrunk to nothing (1e-320) is a point, on which the optimiser's collision features fail.
inline constexpr double kMinPartScale = 0.1;

/// m: the largest penetration a held part may have with the parts it has interfaces with
/// (--contact-tolerance of plan and verify, a plan's options.contact_tolerance): beyond a
/// centimetre parts are not built flush but through each other.
inline constexpr double kMaxContactTolerance = 0.01;

/// Characters of an input quoted in an error message (a 100000-digit number is not repeated).
inline constexpr std::size_t kMaxQuoted = 40;

}  // namespace baustelle::limits
