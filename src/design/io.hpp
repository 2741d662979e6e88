#pragma once
// Reading and writing designs: the project's JSON format ("baustelle-design", docs/
// design-format.md), Wavefront OBJ (one object per part) and COMPAS assembly JSON
// (compas_assembly / compas_cra `Assembly` data). Every loader validates its input and throws
// InputError(file, where, problem) with a one-line message; loaded designs are finalized
// (finalizeDesign: neighbours, interfaces, overlap and ground checks).

#include <filesystem>
#include <string>
#include <string_view>

#include "design/design.hpp"

namespace baustelle {

/// The file formats loadDesign reads.
enum class DesignFormat {
  kAuto,  ///< by extension (.obj, .json) and, failing that, by content
  kJson,  ///< baustelle-design JSON or COMPAS assembly JSON, told apart by content
  kObj,   ///< Wavefront OBJ
};

/// How to load a design.
struct LoadOptions {
  DesignOptions design;  ///< neighbour/interface/ground tolerances
  DesignFormat format = DesignFormat::kAuto;
  /// A non-convex part (or a JSON part with a non-planar face) is an error naming the part and
  /// the offending vertex/face. true: replace it by its convex hull and log a warning instead.
  bool hull_nonconvex = false;
  /// kg/m^3: mass = density * volume where the file gives no mass (OBJ, COMPAS, JSON parts
  /// without "mass"). Default: softwood timber.
  double density = 450.0;
};

/// Loads the design in path (format from options.format), validates and finalizes it.
/// design.source = path as given. Throws InputError for unreadable files and bad content.
Design loadDesign(const std::filesystem::path& path, const LoadOptions& options = {});

/// The same from text in memory; file names the source in error messages. kAuto sniffs the
/// content ('{' first: JSON, otherwise OBJ).
Design parseDesign(std::string_view text, const std::string& file, const LoadOptions& options = {});

/// Writes design as baustelle-design JSON (version 1) to path atomically: a temporary file in
/// the same folder, then rename. Doubles are written so that they read back bitwise; the exact
/// rotation matrix of every pose and all interfaces are stored, so loadDesign(writeDesign(d))
/// reproduces d (except source). Throws InputError if the file cannot be written and
/// std::invalid_argument for a design with non-finite numbers.
void writeDesign(const Design& design, const std::filesystem::path& path);

/// The text writeDesign writes.
std::string designToJson(const Design& design);

}  // namespace baustelle
