#pragma once
// A picture of a design: one self-contained SVG with a plan (top view) and an oblique
// (axonometric) view side by side, faces shaded and depth-sorted (painter's algorithm).

#include <string>
#include <vector>

#include "design/design.hpp"

namespace baustelle {

/// What to draw and how.
struct DesignPictureOptions {
  int width = 1600;   ///< px, whole picture; the height follows from the design's proportions
  std::string title;  ///< empty: "<design name> - N parts"
  /// Empty, or one value per part in [0, 1] (e.g. placement step / (N - 1)): parts are then
  /// coloured on a dark-to-light ramp by value instead of by ground/other.
  std::vector<double> part_values;
  std::string value_label = "placement order";  ///< legend caption of the ramp
  double azimuth_deg = -55;   ///< oblique view: direction the viewer stands in, from +x about z
  double elevation_deg = 30;  ///< oblique view: angle of the line of sight above the horizon
  bool label_parts = false;   ///< write part ids in the plan (readable for small designs only)
};

/// The SVG document (UTF-8 text) of design at its target poses. Throws std::invalid_argument if
/// options.part_values is neither empty nor one value per part, or a value is outside [0, 1].
std::string designSvg(const Design& design, const DesignPictureOptions& options = {});

/// Writes designSvg to path atomically (a temporary file beside it, then rename). Throws
/// InputError(path, "", problem) when the file cannot be written.
void writeDesignSvg(const Design& design, const std::string& path,
                    const DesignPictureOptions& options = {});

}  // namespace baustelle
