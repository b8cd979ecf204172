// Plots with OpenImageIO's ImageBufAlgo: axes, ticks, grid, series, legend, a Pareto staircase.
#include "app/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "pipeline/image_io.h"

namespace penumbra::app::plot {

namespace IBA = OIIO::ImageBufAlgo;

Rgb palette(std::size_t i) {
  static constexpr Rgb k[10] = {{0.122f, 0.467f, 0.706f}, {1.000f, 0.498f, 0.055f}, {0.173f, 0.627f, 0.173f},
                                {0.839f, 0.153f, 0.157f}, {0.580f, 0.404f, 0.741f}, {0.549f, 0.337f, 0.294f},
                                {0.890f, 0.467f, 0.761f}, {0.498f, 0.498f, 0.498f}, {0.737f, 0.741f, 0.133f},
                                {0.090f, 0.745f, 0.812f}};
  return k[i % 10];
}

Marker marker_for(std::size_t i) {
  static constexpr Marker k[8] = {Marker::Square, Marker::Disc, Marker::Triangle, Marker::Diamond,
                                  Marker::Cross,  Marker::Plus, Marker::OpenSquare, Marker::TriangleDown};
  return k[i % 8];
}

namespace {

// One axis: a data range (log10 of it on a log axis) onto a pixel range.
struct Axis {
  bool log = true;
  double lo = 1.0, hi = 10.0;  // data units
  int p0 = 0, p1 = 1;          // pixels of lo and hi
  double t(double v) const { return log ? std::log10(v) : v; }
  bool shows(double v) const { return std::isfinite(v) && (!log || v > 0.0); }
  int pixel(double v) const {
    const double a = t(lo), b = t(hi);
    const double f = b > a ? (t(v) - a) / (b - a) : 0.5;
    return static_cast<int>(std::lround(p0 + f * (p1 - p0)));
  }
};

// The range that holds every value: whole decades on a log axis, 5% padding on a linear one.
void fit_range(Axis& a, const std::vector<double>& values) {
  double mn = std::numeric_limits<double>::infinity(), mx = -mn;
  for (double v : values)
    if (a.shows(v)) mn = std::min(mn, v), mx = std::max(mx, v);
  if (!(mn <= mx)) mn = a.log ? 1.0 : 0.0, mx = a.log ? 10.0 : 1.0;
  if (a.log) {
    a.lo = std::pow(10.0, std::floor(std::log10(mn) + 1e-9));
    a.hi = std::pow(10.0, std::ceil(std::log10(mx) - 1e-9));
    if (a.hi <= a.lo) a.hi = a.lo * 10.0;
  } else {
    const double pad = mx > mn ? 0.05 * (mx - mn) : 1.0;
    a.lo = mn - pad;
    a.hi = mx + pad;
  }
}

struct Tick {
  double v;
  bool major;
};

std::vector<Tick> ticks(const Axis& a) {
  std::vector<Tick> out;
  if (a.log) {
    const int d0 = static_cast<int>(std::lround(std::log10(a.lo))), d1 = static_cast<int>(std::lround(std::log10(a.hi)));
    const bool few = d1 - d0 <= 2;
    for (int d = d0; d <= d1; ++d) {
      const double base = std::pow(10.0, d);
      for (int m = 1; m <= 9; ++m) {
        const double v = m * base;
        if (v > a.hi * (1 + 1e-9)) break;
        out.push_back({v, m == 1 || (few && (m == 2 || m == 5))});
      }
    }
  } else {
    const double span = a.hi - a.lo;
    const double raw = span / 6.0;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    const double step = raw / mag < 2 ? 2 * mag : raw / mag < 5 ? 5 * mag : 10 * mag;
    for (double v = std::ceil(a.lo / step) * step; v <= a.hi; v += step) out.push_back({std::fabs(v) < 1e-12 * step ? 0.0 : v, true});
  }
  return out;
}

std::string tick_label(double v) {
  char buf[32];
  const double av = std::fabs(v);
  if (av >= 1e6) std::snprintf(buf, sizeof buf, "%gM", v / 1e6);
  else if (av >= 1e3) std::snprintf(buf, sizeof buf, "%gk", v / 1e3);
  else std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

class Canvas {
 public:
  Canvas(int w, int h, std::string font, std::vector<std::string>& warnings)
      : buf_(OIIO::ImageSpec(w, h, 4, OIIO::TypeDesc::FLOAT)), font_(std::move(font)), warnings_(warnings) {
    const float white[4] = {1, 1, 1, 1};
    IBA::fill(buf_, white);
    if (font_.empty() || !std::filesystem::exists(font_)) {
      warnings_.push_back("plot font '" + font_ + "' not found (install fonts-dejavu-core): the plot has no labels");
      text_ok_ = false;
    }
  }

  void line(int x0, int y0, int x1, int y1, Rgb c, OIIO::ROI clip = {}, bool dashed = false, int width = 1) {
    const float col[4] = {c.r, c.g, c.b, 1.0f};
    auto seg = [&](int a0, int b0, int a1, int b1) {
      for (int k = 0; k < width; ++k) {
        const bool steep = std::abs(b1 - b0) > std::abs(a1 - a0);
        const int dx = steep ? k : 0, dy = steep ? 0 : k;
        IBA::render_line(buf_, a0 + dx, b0 + dy, a1 + dx, b1 + dy, col, false, clip);
      }
    };
    if (!dashed) return seg(x0, y0, x1, y1);
    const double len = std::hypot(double(x1 - x0), double(y1 - y0));
    const double on = 7.0, off = 5.0;
    for (double s = 0.0; s < len; s += on + off) {
      const double e = std::min(len, s + on);
      seg(static_cast<int>(std::lround(x0 + (x1 - x0) * s / len)), static_cast<int>(std::lround(y0 + (y1 - y0) * s / len)),
          static_cast<int>(std::lround(x0 + (x1 - x0) * e / len)), static_cast<int>(std::lround(y0 + (y1 - y0) * e / len)));
    }
  }

  void box(int x0, int y0, int x1, int y1, Rgb c, bool fill) {
    const float col[4] = {c.r, c.g, c.b, 1.0f};
    IBA::render_box(buf_, x0, y0, x1, y1, col, fill);
  }

  void marker(int x, int y, Marker m, Rgb c, int r = 5) {
    // Filled shapes as horizontal spans of half-width w(dy).
    auto spans = [&](auto half_width) {
      for (int dy = -r; dy <= r; ++dy) {
        const int w = half_width(dy);
        if (w >= 0) line(x - w, y + dy, x + w, y + dy, c);
      }
    };
    switch (m) {
      case Marker::Square: box(x - r + 1, y - r + 1, x + r - 1, y + r - 1, c, true); break;
      case Marker::OpenSquare:
        box(x - r, y - r, x + r, y + r, c, false);
        box(x - r + 1, y - r + 1, x + r - 1, y + r - 1, c, false);
        break;
      case Marker::Disc: spans([&](int dy) { return static_cast<int>(std::floor(std::sqrt(double(r * r - dy * dy)))); }); break;
      case Marker::Diamond: spans([&](int dy) { return r - std::abs(dy); }); break;
      case Marker::Triangle: spans([&](int dy) { return (dy + r) / 2; }); break;
      case Marker::TriangleDown: spans([&](int dy) { return (r - dy) / 2; }); break;
      case Marker::Cross:
        line(x - r, y - r, x + r, y + r, c, {}, false, 2);
        line(x - r, y + r, x + r, y - r, c, {}, false, 2);
        break;
      case Marker::Plus:
        line(x - r, y, x + r, y, c, {}, false, 2);
        line(x, y - r, x, y + r, c, {}, false, 2);
        break;
      case Marker::None: break;
    }
  }

  void circle(int x, int y, int r, Rgb c) {
    int px = x + r, py = y;
    for (int k = 1; k <= 24; ++k) {
      const double a = k * 2.0 * 3.14159265358979323846 / 24.0;
      const int qx = x + static_cast<int>(std::lround(r * std::cos(a))), qy = y + static_cast<int>(std::lround(r * std::sin(a)));
      line(px, py, qx, qy, c);
      px = qx, py = qy;
    }
  }

  void text(int x, int y, const std::string& s, int size, Rgb c, OIIO::ImageBufAlgo::TextAlignX ax,
            OIIO::ImageBufAlgo::TextAlignY ay) {
    if (!text_ok_ || s.empty()) return;
    const float col[4] = {c.r, c.g, c.b, 1.0f};
    if (!IBA::render_text(buf_, x, y, s, size, font_, col, ax, ay)) text_failed();
  }

  // Text turned 90 degrees counter-clockwise, centred on (x, y), on a white background.
  void vertical_text(int x, int y, const std::string& s, int size, Rgb c) {
    if (!text_ok_ || s.empty()) return;
    const OIIO::ROI r = IBA::text_size(s, size, font_);
    if (!r.defined()) return text_failed();
    OIIO::ImageBuf t(OIIO::ImageSpec(r.width() + 4, r.height() + 4, 4, OIIO::TypeDesc::FLOAT));
    const float white[4] = {1, 1, 1, 1}, col[4] = {c.r, c.g, c.b, 1.0f};
    IBA::fill(t, white);
    if (!IBA::render_text(t, 2 - r.xbegin, 2 - r.ybegin, s, size, font_, col)) return text_failed();
    OIIO::ImageBuf rot = IBA::rotate270(t);
    IBA::paste(buf_, x - rot.spec().width / 2, y - rot.spec().height / 2, 0, 0, rot);
  }

  void write(const std::string& png) {
    const int w = buf_.spec().width, h = buf_.spec().height;
    std::vector<std::uint8_t> top_down(static_cast<std::size_t>(w) * h * 4), bottom_up(top_down.size());
    if (!buf_.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, 4), OIIO::TypeDesc::UINT8, top_down.data()))
      throw ImageError(png, "cannot convert the plot '" + png + "' to 8 bits: " + buf_.geterror());
    const std::size_t row = static_cast<std::size_t>(w) * 4;
    for (int y = 0; y < h; ++y)
      std::copy_n(top_down.begin() + static_cast<std::ptrdiff_t>(y * row), row,
                  bottom_up.begin() + static_cast<std::ptrdiff_t>((h - 1 - y) * row));
    write_png(png, bottom_up.data(), w, h);
  }

 private:
  void text_failed() {
    text_ok_ = false;
    warnings_.push_back("OpenImageIO could not render text with font '" + font_ + "': the plot has no labels (" +
                        buf_.geterror() + ")");
  }

  OIIO::ImageBuf buf_;
  std::string font_;
  std::vector<std::string>& warnings_;
  bool text_ok_ = true;
};

constexpr Rgb kBlack{0, 0, 0}, kGrid{0.88f, 0.88f, 0.88f}, kAxisGrey{0.35f, 0.35f, 0.35f}, kBar{0.8f, 0.1f, 0.1f};
using AX = OIIO::ImageBufAlgo::TextAlignX;
using AY = OIIO::ImageBufAlgo::TextAlignY;

void draw_panel(Canvas& cv, const Panel& p, int x0, int y0, int w, int h, std::vector<std::string>& warnings) {
  constexpr int kLeft = 78, kRight = 235, kTop = 34, kBottom = 56;
  const int px0 = x0 + kLeft, px1 = x0 + w - kRight, py0 = y0 + kTop, py1 = y0 + h - kBottom;
  Axis ax{p.log_x, 1, 10, px0, px1}, ay{p.log_y, 1, 10, py1, py0};
  std::vector<double> xs, ys;
  std::size_t dropped = 0;
  for (const Series& s : p.series)
    for (const Point& q : s.points) {
      if (!s.fit_range) continue;
      if (!ax.shows(q.x) || !ay.shows(q.y)) { ++dropped; continue; }
      xs.push_back(q.x), ys.push_back(q.y);
    }
  if (p.x_bar && ax.shows(*p.x_bar)) xs.push_back(*p.x_bar);
  fit_range(ax, xs);
  fit_range(ay, ys);
  if (dropped) warnings.push_back("plot '" + p.title + "': " + std::to_string(dropped) + " points not shown (not positive on a log axis)");

  const OIIO::ROI clip(px0, px1 + 1, py0, py1 + 1, 0, 1, 0, 4);
  for (const Tick& t : ticks(ax)) {
    const int x = ax.pixel(t.v);
    if (t.major) cv.line(x, py0, x, py1, kGrid);
    cv.line(x, py1, x, py1 + (t.major ? 6 : 3), kAxisGrey);
    if (t.major) cv.text(x, py1 + 9, tick_label(t.v), 13, kBlack, AX::Center, AY::Top);
  }
  for (const Tick& t : ticks(ay)) {
    const int y = ay.pixel(t.v);
    if (t.major) cv.line(px0, y, px1, y, kGrid);
    cv.line(px0 - (t.major ? 6 : 3), y, px0, y, kAxisGrey);
    if (t.major) cv.text(px0 - 9, y, tick_label(t.v), 13, kBlack, AX::Right, AY::Center);
  }
  cv.box(px0, py0, px1, py1, kAxisGrey, false);
  cv.text((px0 + px1) / 2, py0 - 12, p.title, 16, kBlack, AX::Center, AY::Baseline);
  cv.text((px0 + px1) / 2, py1 + 30, p.x_label, 14, kBlack, AX::Center, AY::Top);
  cv.vertical_text(x0 + 16, (py0 + py1) / 2, p.y_label, 14, kBlack);

  if (p.x_bar && ax.shows(*p.x_bar)) {
    const int x = ax.pixel(*p.x_bar);
    cv.line(x, py0, x, py1, kBar, clip, true, 2);
    cv.text(x + 4, py0 + 14, p.x_bar_label, 12, kBar, AX::Left, AY::Baseline);
  }
  // The front first, so the series' markers sit on top of its circles.
  std::vector<Point> front;
  for (const Point& q : p.front)
    if (ax.shows(q.x) && ay.shows(q.y)) front.push_back(q);
  for (std::size_t i = 0; i < front.size(); ++i) {
    const int x = ax.pixel(front[i].x), y = ay.pixel(front[i].y);
    cv.circle(x, y, 9, kBlack);
    if (i + 1 < front.size()) {
      const int xn = ax.pixel(front[i + 1].x), yn = ay.pixel(front[i + 1].y);
      cv.line(x, y, xn, y, kBlack, clip);
      cv.line(xn, y, xn, yn, kBlack, clip);
    }
  }
  for (const Series& s : p.series) {
    int lx = 0, ly = 0;
    bool have = false;
    for (const Point& q : s.points) {
      if (!ax.shows(q.x) || !ay.shows(q.y)) continue;
      const int x = ax.pixel(q.x), y = ay.pixel(q.y);
      if (s.lines && have) cv.line(lx, ly, x, y, s.color, clip, s.dashed, 2);
      lx = x, ly = y, have = true;
    }
    for (const Point& q : s.points)
      if (ax.shows(q.x) && ay.shows(q.y)) cv.marker(ax.pixel(q.x), ay.pixel(q.y), s.marker, s.color);
  }

  // Legend, right of the plot.
  int ly = py0 + 8;
  const int lx = px1 + 14;
  auto entry = [&](const std::string& name, auto draw) {
    draw(lx + 12, ly);
    cv.text(lx + 30, ly, name, 13, kBlack, AX::Left, AY::Center);
    ly += 20;
  };
  for (const Series& s : p.series) {
    if (!s.in_legend) continue;
    entry(s.name, [&](int x, int y) {
      if (s.lines) cv.line(x - 11, y, x + 11, y, s.color, {}, s.dashed, 2);
      cv.marker(x, y, s.marker, s.color);
    });
  }
  if (!front.empty())
    entry(p.front_label, [&](int x, int y) { cv.circle(x, y, 8, kBlack); });
  if (p.x_bar && !p.x_bar_label.empty())
    entry(p.x_bar_label, [&](int x, int y) { cv.line(x, y - 8, x, y + 8, kBar, {}, false, 2); });
}

}  // namespace

std::vector<std::string> write_plot(const std::string& png, const Figure& f) {
  if (f.width < 200 || f.height < 150) throw std::invalid_argument("plot '" + png + "': the figure must be at least 200 x 150 pixels");
  if (f.panels.empty()) throw std::invalid_argument("plot '" + png + "': no panels to draw");
  std::vector<std::string> warnings;
  Canvas cv(f.width, f.height, f.font, warnings);
  const int top = f.title.empty() ? 0 : 30;
  cv.text(f.width / 2, 22, f.title, 18, kBlack, AX::Center, AY::Baseline);
  const int n = static_cast<int>(f.panels.size());
  const int pw = f.width / n;
  for (int i = 0; i < n; ++i) draw_panel(cv, f.panels[static_cast<std::size_t>(i)], i * pw, top, pw, f.height - top, warnings);
  cv.write(png);
  return warnings;
}

}  // namespace penumbra::app::plot
