#include "report/svg_chart.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace baustelle {

namespace {

/// Round tick step for a range: 1, 2 or 5 times a power of ten, about n ticks.
double tickStep(double range, int n) {
  if (!(range > 0)) return 1;
  const double raw = range / n;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10 * p;
}

std::string tickLabel(double v, double step) {
  if (std::abs(v) < 1e-12 * std::max(1.0, step)) return "0";
  if (step >= 1 && std::abs(v) < 1e7) return fmt::format("{:.0f}", v);
  const int digits = std::clamp(static_cast<int>(std::ceil(-std::log10(step))), 0, 6);
  return fmt::format("{:.{}f}", v, digits);
}

/// Plot area and axes of a chart.
struct Axes {
  double left = 64, right = 16, top = 40, bottom = 52;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  int width = 0, height = 0;
  double px(double x) const { return left + (x - x0) / (x1 - x0) * (width - left - right); }
  double py(double y) const {
    return height - bottom - (y - y0) / (y1 - y0) * (height - top - bottom);
  }
};

std::string header(const ChartFrame& f) {
  return fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
      "<rect width=\"{0}\" height=\"{1}\" fill=\"#fbfaf7\"/>\n"
      "<text x=\"12\" y=\"22\" font-size=\"15\" font-weight=\"bold\" fill=\"#222\">{2}</text>\n",
      f.width, f.height, escapeXmlText(f.title));
}

/// Ticks, grid lines and labels; x ticks are skipped when x_ticks is false (bar charts label
/// their own).
std::string axesSvg(const ChartFrame& f, const Axes& a, bool x_ticks) {
  std::string s = "<g class=\"axes\" fill=\"#444\" stroke=\"none\">\n";
  const double ys = std::max(tickStep(a.y1 - a.y0, 5), f.integer_y ? 1.0 : 0.0);
  for (double y = std::ceil(a.y0 / ys) * ys; y <= a.y1 + 1e-9 * ys; y += ys) {
    s += fmt::format(
        "<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#e3e0d8\"/>"
        "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{}</text>\n",
        a.left, a.width - a.right, a.py(y), a.py(y), a.left - 6, a.py(y) + 4, tickLabel(y, ys));
  }
  if (x_ticks) {
    const double xs = std::max(tickStep(a.x1 - a.x0, 8), f.integer_x ? 1.0 : 0.0);
    for (double x = std::ceil(a.x0 / xs) * xs; x <= a.x1 + 1e-9 * xs; x += xs) {
      s += fmt::format(
          "<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#888\"/>"
          "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4}</text>\n",
          a.px(x), a.height - a.bottom, a.height - a.bottom + 4, a.height - a.bottom + 17,
          tickLabel(x, xs));
    }
  }
  s += fmt::format(
      "<line x1=\"{0:.1f}\" x2=\"{1:.1f}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"#555\"/>\n"
      "<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{3:.1f}\" y2=\"{2:.1f}\" stroke=\"#555\"/>\n",
      a.left, a.width - a.right, a.height - a.bottom, a.top);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                   0.5 * (a.left + a.width - a.right), a.height - 12.0, escapeXmlText(f.x_label));
  s += fmt::format(
      "<text transform=\"translate(14 {:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
      0.5 * (a.top + a.height - a.bottom), escapeXmlText(f.y_label));
  return s + "</g>\n";
}

/// Legend entries in a row at the top right.
std::string legendSvg(const ChartFrame& f, const std::vector<std::string>& names,
                      const std::vector<std::string>& colours) {
  double width = 0;
  for (const auto& n : names) width += 26 + 6.6 * n.size();
  double x = std::max(200.0, f.width - 16 - width);
  std::string s = "<g class=\"legend\" fill=\"#333\">\n";
  for (size_t i = 0; i < names.size(); ++i) {
    s += fmt::format(
        "<rect x=\"{:.1f}\" y=\"12\" width=\"12\" height=\"12\" fill=\"{}\"/><text x=\"{:.1f}\" "
        "y=\"22\">{}</text>\n",
        x, colours[i], x + 16, escapeXmlText(names[i]));
    x += 26 + 6.6 * names[i].size();
  }
  return s + "</g>\n";
}

}  // namespace

const std::string& paletteColour(int i) {
  static const std::array<std::string, 8> palette = {"#0072b2", "#e69f00", "#009e73", "#cc79a7",
                                                     "#d55e00", "#56b4e9", "#f0e442", "#000000"};
  return palette[static_cast<size_t>(std::abs(i)) % palette.size()];
}

std::string escapeXmlText(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string lineChartSvg(const ChartFrame& frame, const std::vector<ChartSeries>& series) {
  Axes a;
  a.width = frame.width;
  a.height = frame.height;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymax = 0;
  for (const ChartSeries& s : series) {
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("lineChartSvg: x and y of \"" + s.name + "\" differ in size");
    for (size_t i = 0; i < s.x.size(); ++i) {
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      ymax = std::max(ymax, s.y[i]);
    }
  }
  if (!(xmax > xmin)) {
    xmin = std::isfinite(xmin) ? xmin - 0.5 : 0;
    xmax = xmin + 1;
  }
  a.x0 = xmin;
  a.x1 = xmax;
  a.y1 = ymax > 0 ? ymax * 1.08 : 1;
  std::string svg = header(frame) + axesSvg(frame, a, true);
  std::vector<std::string> names, colours;
  for (size_t k = 0; k < series.size(); ++k) {
    const ChartSeries& s = series[k];
    const std::string colour = s.colour.empty() ? paletteColour(static_cast<int>(k)) : s.colour;
    names.push_back(s.name);
    colours.push_back(colour);
    std::string points;
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (s.steps && i > 0) points += fmt::format("{:.1f},{:.1f} ", a.px(s.x[i]), a.py(s.y[i - 1]));
      points += fmt::format("{:.1f},{:.1f} ", a.px(s.x[i]), a.py(s.y[i]));
    }
    svg += fmt::format(
        "<polyline class=\"series\" data-name=\"{}\" fill=\"none\" stroke=\"{}\" "
        "stroke-width=\"2\" stroke-linejoin=\"round\" points=\"{}\"/>\n",
        escapeXmlText(s.name), colour, points);
    for (size_t i = 0; s.markers && i < s.x.size(); ++i)
      svg += fmt::format(
          "<circle class=\"point\" data-name=\"{}\" data-x=\"{:g}\" data-y=\"{:g}\" cx=\"{:.1f}\" "
          "cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>\n",
          escapeXmlText(s.name), s.x[i], s.y[i], a.px(s.x[i]), a.py(s.y[i]), colour);
  }
  if (series.size() > 1 || (series.size() == 1 && !series[0].name.empty()))
    svg += legendSvg(frame, names, colours);
  return svg + "</svg>\n";
}

std::string stackedBarChartSvg(const ChartFrame& frame, const std::vector<std::string>& layers,
                               const std::vector<std::string>& colours,
                               const std::vector<std::vector<double>>& values) {
  if (colours.size() < layers.size())
    throw std::invalid_argument("stackedBarChartSvg: fewer colours than layers");
  Axes a;
  a.width = frame.width;
  a.height = frame.height;
  double ymax = 0;
  for (const auto& bar : values) {
    if (bar.size() != layers.size())
      throw std::invalid_argument("stackedBarChartSvg: a bar has the wrong number of layers");
    double sum = 0;
    for (double v : bar) {
      if (!(v >= 0)) throw std::invalid_argument("stackedBarChartSvg: negative or NaN value");
      sum += v;
    }
    ymax = std::max(ymax, sum);
  }
  a.x0 = 0.5;
  a.x1 = std::max<double>(1, values.size()) + 0.5;
  a.y1 = ymax > 0 ? ymax * 1.08 : 1;
  std::string svg = header(frame) + axesSvg(frame, a, true);
  const double w = std::max(0.4, 0.8 * (a.px(2) - a.px(1)));
  svg += "<g class=\"bars\">\n";
  for (size_t i = 0; i < values.size(); ++i) {
    double base = 0;
    for (size_t l = 0; l < layers.size(); ++l) {
      const double v = values[i][l];
      if (v <= 0) continue;
      const double x = a.px(static_cast<double>(i + 1)) - 0.5 * w;
      svg += fmt::format(
          "<rect class=\"bar\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
          "fill=\"{}\"><title>{} {}: {:.3g}</title></rect>\n",
          x, a.py(base + v), w, a.py(base) - a.py(base + v), colours[l], i + 1,
          escapeXmlText(layers[l]), v);
      base += v;
    }
  }
  svg += "</g>\n" + legendSvg(frame, layers, colours);
  return svg + "</svg>\n";
}

std::string groupedBarChartSvg(const ChartFrame& frame, const std::vector<std::string>& groups,
                               const std::vector<std::string>& series,
                               const std::vector<std::string>& colours,
                               const std::vector<std::vector<double>>& values) {
  if (values.size() != groups.size() || colours.size() < series.size())
    throw std::invalid_argument("groupedBarChartSvg: sizes of groups, values, colours differ");
  Axes a;
  a.width = frame.width;
  a.height = frame.height;
  a.bottom = 64;
  double ymax = 0;
  for (const auto& g : values) {
    if (g.size() != series.size())
      throw std::invalid_argument("groupedBarChartSvg: a group has the wrong number of values");
    for (double v : g) {
      if (!(v >= 0)) throw std::invalid_argument("groupedBarChartSvg: negative or NaN value");
      ymax = std::max(ymax, v);
    }
  }
  a.x0 = 0.5;
  a.x1 = std::max<double>(1, groups.size()) + 0.5;
  a.y1 = ymax > 0 ? ymax * 1.15 : 1;
  std::string svg = header(frame) + axesSvg(frame, a, false);
  const double group_w = 0.8 * (a.px(2) - a.px(1));
  const double w = group_w / std::max<size_t>(1, series.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    const double left = a.px(static_cast<double>(g + 1)) - 0.5 * group_w;
    for (size_t s = 0; s < series.size(); ++s) {
      const double v = values[g][s];
      svg += fmt::format(
          "<rect class=\"bar\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
          "fill=\"{}\"><title>{}: {:.3g}</title></rect>\n"
          "<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\" font-size=\"11\" "
          "fill=\"#333\">{:.1f}</text>\n",
          left + s * w + 0.05 * w, a.py(v), 0.9 * w, a.py(0) - a.py(v), colours[s],
          escapeXmlText(series[s]), v, left + (s + 0.5) * w, a.py(v) - 4, v);
    }
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                       a.px(static_cast<double>(g + 1)), a.height - a.bottom + 17,
                       escapeXmlText(groups[g]));
  }
  svg += legendSvg(frame, series, colours);
  return svg + "</svg>\n";
}

std::string tableSvg(const std::string& title, const std::vector<std::string>& header_row,
                     const std::vector<std::vector<std::string>>& rows) {
  const size_t n = header_row.size();
  std::vector<double> widths(n, 0);
  auto cellText = [](const std::string& s) { return s.rfind("ref:", 0) == 0 ? s.substr(4) : s; };
  for (size_t c = 0; c < n; ++c) widths[c] = 7.0 * header_row[c].size() + 16;
  for (const auto& r : rows) {
    if (r.size() != n) throw std::invalid_argument("tableSvg: a row has the wrong number of cells");
    for (size_t c = 0; c < n; ++c)
      widths[c] = std::max(widths[c], 7.0 * cellText(r[c]).size() + 16);
  }
  double total = 24;
  for (double w : widths) total += w;
  const double row_h = 22, top = 40;
  ChartFrame f;
  f.title = title;
  f.width = static_cast<int>(std::ceil(total));
  f.height = static_cast<int>(std::ceil(top + row_h * (rows.size() + 1) + 12));
  std::string svg = header(f);
  auto rowSvg = [&](const std::vector<std::string>& cells, double y, bool bold, bool grey) {
    double x = 12;
    std::string s;
    for (size_t c = 0; c < n; ++c) {
      const bool first = c == 0;
      s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"{}\"{}{}>{}</text>",
                       first ? x + 4 : x + widths[c] - 6, y + 15, first ? "start" : "end",
                       bold ? " font-weight=\"bold\"" : "",
                       grey ? " fill=\"#888\"" : " fill=\"#222\"",
                       escapeXmlText(cellText(cells[c])));
      x += widths[c];
    }
    return s + "\n";
  };
  svg += fmt::format(
      "<rect x=\"12\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"#ecebe6\"/>\n", top,
      total - 24, row_h);
  svg += rowSvg(header_row, top, true, false);
  for (size_t r = 0; r < rows.size(); ++r) {
    const double y = top + row_h * (r + 1);
    svg +=
        fmt::format("<line x1=\"12\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>\n",
                    total - 12, y, y);
    svg += rowSvg(rows[r], y, false, rows[r][0].rfind("ref:", 0) == 0);
  }
  return svg + "</svg>\n";
}

}  // namespace baustelle
