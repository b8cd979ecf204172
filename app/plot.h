// Scatter and line plots as PNG for the bench (run time against error, cost growth), drawn with
// OpenImageIO's ImageBufAlgo (render_line, render_box, render_text) on linear or log axes.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace penumbra::app::plot {

struct Rgb {
  float r = 0.0f, g = 0.0f, b = 0.0f;
};

struct Point {
  double x = 0.0, y = 0.0;
};

// Marker shapes; a series' marker is drawn at each of its points.
enum class Marker { Square, Disc, Triangle, Diamond, Cross, Plus, OpenSquare, TriangleDown, None };

struct Series {
  std::string name;             // legend text
  std::vector<Point> points;    // joined in this order when `lines`
  Rgb color;
  Marker marker = Marker::Square;
  bool lines = false;
  bool dashed = false;
  bool in_legend = true;
  bool fit_range = true;        // false: a guide that the axes do not grow for (drawn clipped)
};

struct Panel {
  std::string title, x_label, y_label;
  bool log_x = true, log_y = true;
  std::vector<Series> series;
  // Points circled and joined by a staircase (a Pareto front: the step goes right, then down).
  std::vector<Point> front;
  std::string front_label = "Pareto front";
  // A vertical bar at this x (e.g. 33.3 ms, the 30 Hz real-time budget), labelled.
  std::optional<double> x_bar;
  std::string x_bar_label;
};

// The font of the labels: Debian's fonts-dejavu-core (cmake/setup.sh installs it).
inline constexpr const char* kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct Figure {
  int width = 1200, height = 800;
  std::string title;
  std::vector<Panel> panels;      // side by side, each with its legend on its right
  std::string font = kDefaultFont;  // a TrueType file; missing: no text at all, with a warning
};

// A colour per series index, distinct for the first 10 (Tableau 10), then repeating.
Rgb palette(std::size_t i);
Marker marker_for(std::size_t i);

// Writes the figure as an 8-bit RGBA PNG through pipeline/image_io.h (temporary file, then
// renamed into place). Points that a log axis cannot show (<= 0, not finite) are left out.
// Returns the warnings (font missing, points left out) for the caller to print; throws
// ImageError when the file cannot be written, std::invalid_argument for a figure under
// 200 x 150 pixels or without panels.
std::vector<std::string> write_plot(const std::string& png, const Figure& figure);

}  // namespace penumbra::app::plot
