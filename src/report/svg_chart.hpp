#pragma once
// Small self-contained SVG charts for the run report: line/step charts, stacked and grouped bar
// charts and tables. Plain strings in, one UTF-8 SVG document out; no scripts, no external fonts.

#include <string>
#include <vector>

namespace baustelle {

/// Size and labels shared by every chart.
struct ChartFrame {
  std::string title;
  std::string x_label;
  std::string y_label;
  int width = 820;         ///< px
  int height = 360;        ///< px
  bool integer_x = true;   ///< x counts things (parts, subgoals): ticks at whole numbers only
  bool integer_y = false;  ///< the same for y
};

/// One line of a line chart: points (x[i], y[i]) in data units.
struct ChartSeries {
  std::string name;
  std::vector<double> x, y;
  std::string colour;  ///< CSS colour; empty: the palette's next
  bool steps = false;  ///< draw as a step function (value holds until the next x)
  /// A <circle class="point" data-x data-y> at each point, its data values in the attributes
  /// (for readers of the SVG, such as the tests).
  bool markers = false;
};

/// Lines over a shared x axis. Series with mismatched x/y sizes throw std::invalid_argument.
std::string lineChartSvg(const ChartFrame& frame, const std::vector<ChartSeries>& series);

/// Stacked bars: values[bar][layer] >= 0 (negative values throw std::invalid_argument); bar i
/// sits at x = i + 1. One <rect class="bar"> per non-zero value.
std::string stackedBarChartSvg(const ChartFrame& frame, const std::vector<std::string>& layers,
                               const std::vector<std::string>& colours,
                               const std::vector<std::vector<double>>& values);

/// Grouped bars: values[group][series], groups labelled along x.
std::string groupedBarChartSvg(const ChartFrame& frame, const std::vector<std::string>& groups,
                               const std::vector<std::string>& series,
                               const std::vector<std::string>& colours,
                               const std::vector<std::vector<double>>& values);

/// A table as SVG text: header row plus rows (every row as long as the header, else
/// std::invalid_argument). Rows whose first cell starts with "ref:" are drawn grey, without
/// the prefix.
std::string tableSvg(const std::string& title, const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows);

/// The colour palette (colour-blind friendly, Okabe-Ito), cycled.
const std::string& paletteColour(int i);

/// s with &, <, >, " escaped for XML text and attributes.
std::string escapeXmlText(const std::string& s);

}  // namespace baustelle
