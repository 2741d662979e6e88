#include "report/design_picture.hpp"
#include "report/svg_chart.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/file.hpp"

namespace baustelle {

namespace {

using Vec2 = Eigen::Vector2d;

/// A face of a part at its target, in world coordinates.
struct WorldFace {
  int part = 0;
  std::vector<Vec3> points;
  Vec3 normal;
  Vec3 centroid;
};

/// An orthographic view: screen right and up, and the unit vector towards the viewer.
struct View {
  Vec3 right, up, toward;
  Vec2 project(const Vec3& p) const { return Vec2(p.dot(right), p.dot(up)); }
  double depth(const Vec3& p) const { return p.dot(toward); }
};

View planView() { return {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()}; }

View obliqueView(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * M_PI / 180, el = elevation_deg * M_PI / 180;
  View v;
  v.toward = Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  v.right = Vec3(-std::sin(az), std::cos(az), 0);
  v.up = v.toward.cross(v.right);
  return v;
}

struct Rgb {
  double r, g, b;
};

Rgb hexColour(unsigned hex) {
  return {((hex >> 16) & 0xff) / 255.0, ((hex >> 8) & 0xff) / 255.0, (hex & 0xff) / 255.0};
}

std::string css(const Rgb& c) {
  auto byte = [](double x) { return static_cast<int>(std::lround(std::clamp(x, 0.0, 1.0) * 255)); };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(c.r), byte(c.g), byte(c.b));
}

Rgb scaled(const Rgb& c, double s) { return {c.r * s, c.g * s, c.b * s}; }

/// Dark-to-light ramp (close to matplotlib's magma, without its near-black end).
Rgb ramp(double t) {
  static const std::array<Rgb, 5> stops = {hexColour(0x221150), hexColour(0x5f187f),
                                           hexColour(0xb63679), hexColour(0xf7705c),
                                           hexColour(0xfcefb4)};
  const double x = std::clamp(t, 0.0, 1.0) * (stops.size() - 1);
  const size_t k = std::min(static_cast<size_t>(x), stops.size() - 2);
  const double f = x - k;
  return {stops[k].r + f * (stops[k + 1].r - stops[k].r),
          stops[k].g + f * (stops[k + 1].g - stops[k].g),
          stops[k].b + f * (stops[k + 1].b - stops[k].b)};
}

const Rgb kPartColour = hexColour(0xd9b47e);    // timber
const Rgb kGroundColour = hexColour(0xc4553b);  // terracotta
const char* kStroke = "#2e2a26";

/// The faces of all parts, without those completely covered by interfaces (the shared side
/// faces of a shell are never visible and would only confuse the painter's algorithm).
std::vector<WorldFace> visibleCandidateFaces(const Design& design) {
  const int n = design.size();
  std::vector<std::vector<const Interface*>> touching(n);
  for (const Interface& c : design.interfaces) {
    if (c.a >= 0 && c.a < n) touching[c.a].push_back(&c);
    if (c.b >= 0 && c.b < n) touching[c.b].push_back(&c);
  }
  std::vector<WorldFace> faces;
  for (int i = 0; i < n; ++i) {
    const ConvexPolytope world = transformed(design.parts[i].geometry, design.parts[i].X_WP);
    for (int f = 0; f < static_cast<int>(world.faces.size()); ++f) {
      WorldFace face;
      face.part = i;
      for (int v : world.faces[f]) face.points.push_back(world.vertices[v]);
      face.normal = faceNormal(world, f);
      face.centroid = faceCentroid(world, f);
      double covered = 0;
      for (const Interface* c : touching[i]) {
        if (c->polygon_W.empty()) continue;
        const double facing = c->a == i ? 1.0 : -1.0;
        if (face.normal.dot(c->normal_W) * facing < 1 - 1e-6) continue;
        if (std::abs(face.normal.dot(c->polygon_W[0] - face.centroid)) > 1e-6) continue;
        covered += c->area;
      }
      if (covered < (1 - 1e-3) * faceArea(world, f)) faces.push_back(std::move(face));
    }
  }
  return faces;
}

/// A 5-ish m scale bar length for a plan of the given width: 1, 2 or 5 times a power of ten.
double niceLength(double width) {
  const double target = width / 5;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * p <= target) return m * p;
  }
  return p;
}

std::string formatLength(double metres) {
  return metres >= 1 ? fmt::format("{:g} m", metres) : fmt::format("{:g} cm", metres * 100);
}

}  // namespace

std::string designSvg(const Design& design, const DesignPictureOptions& options) {
  const int n = design.size();
  const bool by_value = !options.part_values.empty();
  if (by_value && static_cast<int>(options.part_values.size()) != n) {
    throw std::invalid_argument(
        fmt::format("designSvg: {} part values for {} parts", options.part_values.size(), n));
  }
  for (double v : options.part_values) {
    if (!(v >= 0 && v <= 1))
      throw std::invalid_argument("designSvg: part values must be in [0, 1]");
  }
  const std::vector<WorldFace> faces = visibleCandidateFaces(design);
  const Aabb bounds = design.bounds();
  const std::array<View, 2> views = {planView(),
                                     obliqueView(options.azimuth_deg, options.elevation_deg)};

  // The ground patch under the oblique view: the plan bounds grown by 5%.
  const Vec3 grow = 0.05 * Vec3(bounds.size().x(), bounds.size().y(), 0) +
                    0.05 * bounds.size().z() * Vec3(1, 1, 0);
  const std::array<Vec3, 4> ground_patch = {
      Vec3(bounds.lo.x() - grow.x(), bounds.lo.y() - grow.y(), 0),
      Vec3(bounds.hi.x() + grow.x(), bounds.lo.y() - grow.y(), 0),
      Vec3(bounds.hi.x() + grow.x(), bounds.hi.y() + grow.y(), 0),
      Vec3(bounds.lo.x() - grow.x(), bounds.hi.y() + grow.y(), 0)};

  // Extents of both views on screen (model units).
  std::array<Vec2, 2> lo, hi;
  for (int k = 0; k < 2; ++k) {
    lo[k] = Vec2::Constant(std::numeric_limits<double>::infinity());
    hi[k] = -lo[k];
    auto extend = [&](const Vec3& p) {
      const Vec2 q = views[k].project(p);
      lo[k] = lo[k].cwiseMin(q);
      hi[k] = hi[k].cwiseMax(q);
    };
    for (const Part& part : design.parts) {
      for (const Vec3& v : part.geometry.vertices) extend(part.X_WP * v);
    }
    if (k == 1) {
      for (const Vec3& p : ground_patch) extend(p);
    }
  }
  const double W = std::max(options.width, 200);
  const double margin = 0.025 * W, title_h = 0.045 * W, caption_h = 0.02 * W, legend_h = 0.04 * W;
  const double panel_w = (W - 3 * margin) / 2;
  // Each view fills its panel's width (tall designs are limited to 1.2 panel widths).
  std::array<double, 2> scale;
  double panel_h = 0;
  for (int k = 0; k < 2; ++k) {
    const Vec2 size = (hi[k] - lo[k]).cwiseMax(1e-9);
    scale[k] = std::min(panel_w / size.x(), 1.2 * panel_w / size.y());
    panel_h = std::max(panel_h, scale[k] * size.y());
  }
  const double top = title_h + caption_h;
  const double H = top + panel_h + legend_h + margin;

  auto toScreen = [&](int k, const Vec3& p) {
    const Vec2 q = views[k].project(p);
    const double x0 =
        margin + k * (panel_w + margin) + 0.5 * (panel_w - scale[k] * (hi[k].x() - lo[k].x()));
    const double y0 = top + 0.5 * (panel_h - scale[k] * (hi[k].y() - lo[k].y()));
    return Vec2(x0 + scale[k] * (q.x() - lo[k].x()), y0 + scale[k] * (hi[k].y() - q.y()));
  };
  auto polygonPoints = [&](int k, const auto& points) {
    std::string s;
    for (const Vec3& p : points) {
      const Vec2 q = toScreen(k, p);
      s += fmt::format("{}{:.1f},{:.1f}", s.empty() ? "" : " ", q.x(), q.y());
    }
    return s;
  };

  const Vec3 light = Vec3(-0.35, -0.55, 1.0).normalized();
  const double stroke_w = std::clamp(0.0009 * W, 0.4, 1.2);
  std::string svg;
  svg += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 "
      "{:.0f} {:.0f}\" font-family=\"Helvetica, Arial, sans-serif\">\n",
      W, H, W, H);
  svg += fmt::format("<rect width=\"{:.0f}\" height=\"{:.0f}\" fill=\"#fbfaf7\"/>\n", W, H);
  const std::string title =
      options.title.empty()
          ? fmt::format("{} \u2013 {} parts", design.name.empty() ? "design" : design.name, n)
          : options.title;
  svg += fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{:.1f}\" font-weight=\"bold\" "
      "fill=\"#222\">{}</text>\n",
      margin, 0.65 * title_h, 0.5 * title_h, escapeXmlText(title));
  const std::string oblique_caption =
      fmt::format("oblique view (azimuth {:g}\u00b0, elevation {:g}\u00b0)", options.azimuth_deg,
                  options.elevation_deg);
  for (int k = 0; k < 2; ++k) {
    svg += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{:.1f}\" fill=\"#555\">{}</text>\n",
        margin + k * (panel_w + margin), title_h + 0.5 * caption_h, 0.65 * caption_h,
        k == 0 ? "plan (top view)" : oblique_caption);
  }
  svg += fmt::format(
      "<g stroke=\"{}\" stroke-width=\"{:.2f}\" stroke-linejoin=\"round\" "
      "stroke-opacity=\"0.7\">\n",
      kStroke, stroke_w);
  svg += fmt::format("<polygon points=\"{}\" fill=\"#ecebe6\" stroke=\"#d6d4cc\"/>\n",
                     polygonPoints(1, ground_patch));

  for (int k = 0; k < 2; ++k) {
    std::vector<std::pair<double, int>> order;
    for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
      if (faces[f].normal.dot(views[k].toward) <= 1e-6) continue;  // back face
      order.emplace_back(views[k].depth(faces[f].centroid), f);
    }
    std::sort(order.begin(), order.end());
    svg += fmt::format("<g id=\"{}\">\n", k == 0 ? "plan" : "oblique");
    for (const auto& [depth, f] : order) {
      const WorldFace& face = faces[f];
      const Part& part = design.parts[face.part];
      const double lambert = std::max(0.0, face.normal.dot(light));
      Rgb colour;
      if (by_value) {
        colour = scaled(ramp(options.part_values[face.part]), 0.72 + 0.28 * lambert);
      } else {
        colour = scaled(part.ground ? kGroundColour : kPartColour, 0.5 + 0.5 * lambert);
      }
      const bool outline = by_value && part.ground;
      svg += fmt::format(
          "<polygon points=\"{}\" fill=\"{}\"{}/>\n", polygonPoints(k, face.points), css(colour),
          outline ? fmt::format(" stroke=\"#111\" stroke-width=\"{:.2f}\"", 2.5 * stroke_w) : "");
    }
    svg += "</g>\n";
  }
  svg += "</g>\n";

  if (options.label_parts) {
    const double font = std::clamp(
        0.35 * scale[0] * std::sqrt(bounds.size().x() * bounds.size().y() / std::max(n, 1)), 5.0,
        14.0);
    svg += fmt::format("<g font-size=\"{:.1f}\" text-anchor=\"middle\" fill=\"#222\">\n", font);
    for (int i = 0; i < n; ++i) {
      const Vec2 q = toScreen(0, design.parts[i].X_WP.translation());
      svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", q.x(), q.y() + 0.35 * font,
                         escapeXmlText(design.parts[i].id));
    }
    svg += "</g>\n";
  }

  // Scale bar under the plan, north arrow style axes hint.
  const double bar = niceLength(bounds.size().x());
  const double ly = top + panel_h + 0.45 * legend_h;
  const double font = 0.32 * legend_h;
  svg += fmt::format(
      "<g font-size=\"{:.1f}\" fill=\"#333\">\n<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" "
      "height=\"{:.1f}\" fill=\"#333\"/>\n<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n",
      font, margin, ly - 0.1 * legend_h, scale[0] * bar, 0.12 * legend_h,
      margin + scale[0] * bar + 0.3 * font, ly + 0.05 * legend_h, formatLength(bar));
  // Legend.
  double x = margin + panel_w + margin;
  const double sw = 0.35 * legend_h;
  auto swatch = [&](const std::string& fill, double outline_w, const std::string& text) {
    svg += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\" "
        "stroke=\"{}\" stroke-width=\"{:.2f}\"/>\n<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n",
        x, ly - 0.8 * sw, sw, sw, fill, kStroke, outline_w, x + 1.3 * sw, ly, escapeXmlText(text));
    x += 1.3 * sw + 0.62 * font * text.size() + 1.5 * sw;
  };
  if (by_value) {
    const int steps = 24;
    const double ramp_w = 0.3 * panel_w;
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}: first</text>\n", x, ly,
                       escapeXmlText(options.value_label));
    x += 0.62 * font * (options.value_label.size() + 8);
    for (int s = 0; s < steps; ++s) {
      svg += fmt::format(
          "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.2f}\" height=\"{:.1f}\" fill=\"{}\"/>\n",
          x + s * ramp_w / steps, ly - 0.8 * sw, ramp_w / steps + 0.3, sw,
          css(ramp((s + 0.5) / steps)));
    }
    x += ramp_w + 0.4 * font;
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">last</text>\n", x, ly);
    x += 4 * font;
    swatch("none", 2.5 * stroke_w, "ground part");
  } else {
    swatch(css(kPartColour), stroke_w, "part");
    swatch(css(kGroundColour), stroke_w,
           fmt::format("ground part ({})", static_cast<int>(design.groundParts().size())));
  }
  svg += "</g>\n</svg>\n";
  return svg;
}

void writeDesignSvg(const Design& design, const std::string& path,
                    const DesignPictureOptions& options) {
  writeFileAtomically(path, designSvg(design, options));
}

}  // namespace baustelle
