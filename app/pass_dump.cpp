// Pictures of every pass (app/pass_dump.h).
#include "app/pass_dump.h"
#include "shaders/camera_depth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "app/cli_common.h"
#include "pipeline/image_io.h"

namespace penumbra::app {

namespace {

namespace IBA = OIIO::ImageBufAlgo;
namespace fs = std::filesystem;

constexpr int kBarWidth = 14;     // the colour bar's gradient
constexpr int kBarMargin = 78;    // pixels right of the image: gap, bar, labels
constexpr int kFontSize = 11;
constexpr int kMaxPicture = 512;   // texels a side of a shown shadow map

// An RGBA float canvas of the picture (top-down, as OpenImageIO's images are), with the bar's
// strip on the right when `bar`.
struct Canvas {
  OIIO::ImageBuf buf;
  int w = 0, h = 0;
  Canvas(int width, int height, bool bar) : w(width), h(height) {
    buf.reset(OIIO::ImageSpec(width + (bar ? kBarMargin : 0), height, 4, OIIO::TypeDesc::FLOAT));
    const float white[4] = {1, 1, 1, 1};
    IBA::fill(buf, white);
  }
  // Pixel (x, y) of the buffer, y bottom-up.
  void set(int x, int y, float r, float g, float b) {
    const float c[4] = {r, g, b, 1.0f};
    buf.setpixel(x, h - 1 - y, c);
  }
  Rgba8Picture bytes() const {
    Rgba8Picture p;
    p.width = buf.spec().width;
    p.height = buf.spec().height;
    p.rgba.resize(static_cast<std::size_t>(p.width) * p.height * 4);
    std::vector<float> px(4);
    for (int y = 0; y < p.height; ++y)
      for (int x = 0; x < p.width; ++x) {
        buf.getpixel(x, y, px.data(), 4);
        // Bottom-up rows, as write_png takes them.
        std::uint8_t* o = &p.rgba[(static_cast<std::size_t>(p.height - 1 - y) * p.width + x) * 4];
        for (int c = 0; c < 4; ++c) o[c] = static_cast<std::uint8_t>(std::lround(std::clamp(px[c], 0.0f, 1.0f) * 255.0f));
      }
    return p;
  }
};

// OpenImageIO's named colour maps are tables of linear values; a PNG holds sRGB-encoded ones
// (IEC 61966-2-1), so each mapped value is encoded before it is stored.
float srgb_encode(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

bool font_usable(const std::string& font) { return !font.empty() && fs::exists(font); }

void label(Canvas& c, int x, int y, const std::string& text, const std::string& font) {
  if (!font_usable(font)) return;
  const float black[4] = {0, 0, 0, 1};
  IBA::render_text(c.buf, x, y, text, kFontSize, font, black);
}

// The vertical bar of map `name` from lo (bottom) to hi (top), labelled.
void colour_bar(Canvas& c, const char* name, const std::string& lo, const std::string& hi, const std::string& font) {
  const int top = 6, bottom = std::max(top + 2, c.h - 6), x0 = c.w + 8;
  OIIO::ImageBuf ramp(OIIO::ImageSpec(kBarWidth, bottom - top, 1, OIIO::TypeDesc::FLOAT));
  for (int y = 0; y < bottom - top; ++y) {
    const float t = 1.0f - static_cast<float>(y) / static_cast<float>(std::max(1, bottom - top - 1));
    for (int x = 0; x < kBarWidth; ++x) ramp.setpixel(x, y, &t, 1);
  }
  const OIIO::ImageBuf mapped = IBA::color_map(ramp, 0, name);
  std::vector<float> px(3);
  for (int y = 0; y < bottom - top; ++y)
    for (int x = 0; x < kBarWidth; ++x) {
      mapped.getpixel(x, y, px.data(), 3);
      const float rgba[4] = {srgb_encode(px[0]), srgb_encode(px[1]), srgb_encode(px[2]), 1.0f};
      c.buf.setpixel(x0 + x, top + y, rgba);
    }
  label(c, x0 + kBarWidth + 4, top + kFontSize - 2, hi, font);
  label(c, x0 + kBarWidth + 4, bottom, lo, font);
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

Rgba8Picture depth_picture(const float* depth, int width, int height, const std::string& font, std::string* range,
                           float clear) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  const auto drawn = [clear](float d) { return d == d && d != clear; };   // NaN is not (there is none: contract 3)
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < n; ++i)
    if (drawn(depth[i])) {
      lo = std::min(lo, depth[i]);
      hi = std::max(hi, depth[i]);
    }
  const bool any = lo <= hi;
  OIIO::ImageBuf t(OIIO::ImageSpec(width, height, 1, OIIO::TypeDesc::FLOAT));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float d = depth[static_cast<std::size_t>(y) * width + x];
      const float v = any && hi > lo ? (d - lo) / (hi - lo) : 0.0f;
      t.setpixel(x, height - 1 - y, &v, 1);
    }
  const OIIO::ImageBuf mapped = IBA::color_map(t, 0, "viridis");
  Canvas c(width, height, true);
  std::vector<float> px(3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float d = depth[static_cast<std::size_t>(y) * width + x];
      if (!drawn(d)) {
        c.set(x, y, 0, 0, 0);
        continue;
      }
      mapped.getpixel(x, height - 1 - y, px.data(), 3);
      c.set(x, y, srgb_encode(px[0]), srgb_encode(px[1]), srgb_encode(px[2]));
    }
  const std::string l = any ? num(lo) : "-", h = any ? num(hi) : "-";
  colour_bar(c, "viridis", l, h, font);
  const std::string cleared = num(clear);
  if (range)
    *range = any ? "depth " + l + " to " + h + ", black: " + cleared + " (cleared)" + (clear == 0.0f ? "; reversed Z: nearer is larger" : "")
                 : "every pixel at the cleared depth " + cleared;
  return c.bytes();
}

Rgba8Picture stencil_picture(const std::uint8_t* stencil, int width, int height, std::string* range) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  int pos = 0, neg = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (stencil[i] >= 1 && stencil[i] <= 127) pos = std::max(pos, int(stencil[i]));
    if (stencil[i] >= 128) neg = std::max(neg, 256 - int(stencil[i]));
  }
  Canvas c(width, height, false);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const int s = stencil[static_cast<std::size_t>(y) * width + x];
      if (s == 0) c.set(x, y, 0.0f, 0.62f, 0.0f);
      else if (s <= 127) c.set(x, y, 0.35f + 0.65f * float(s) / float(pos), 0.0f, 0.0f);
      else c.set(x, y, 0.0f, 0.0f, 0.35f + 0.65f * float(256 - s) / float(neg));
    }
  if (range) {
    *range = "green 0 (lit), red 1 to " + std::to_string(pos) + " (darker: fewer volumes)";
    if (neg) *range += ", blue -1 to -" + std::to_string(neg) + " (a count below zero)";
  }
  return c.bytes();
}

Rgba8Picture visibility_picture(const float* v, int width, int height, const std::string& font, std::string* range) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  std::size_t nan = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(v[i])) {
      ++nan;
      continue;
    }
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
  }
  OIIO::ImageBuf ramp(OIIO::ImageSpec(1, 1, 1, OIIO::TypeDesc::FLOAT));
  Canvas c(width, height, true);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float s = v[static_cast<std::size_t>(y) * width + x];
      if (std::isnan(s)) c.set(x, y, 1.0f, 0.0f, 1.0f);
      else if (s < 0.0f) c.set(x, y, 0.1f, 0.2f, std::min(1.0f, 0.5f - s));
      else if (s > 1.0f) c.set(x, y, 1.0f, std::max(0.3f, 1.6f - s), 0.0f);
      else c.set(x, y, s, s, s);
    }
  colour_bar(c, "inferno", "0", "1", font);
  // The bar shows the grey scale's two ends; the inferno ramp between is only its frame.
  {
    const int top = 6, bottom = std::max(top + 2, height - 6), x0 = width + 8;
    for (int y = top; y < bottom; ++y) {
      const float t = 1.0f - float(y - top) / float(std::max(1, bottom - top - 1));
      const float g[4] = {t, t, t, 1.0f};
      for (int x = 0; x < kBarWidth; ++x) c.buf.setpixel(x0 + x, y, g);
    }
  }
  if (range) {
    *range = lo <= hi ? "values " + num(lo) + " to " + num(hi) : "no finite value";
    if (lo < 0.0f || hi > 1.0f) *range += " (blue below 0, orange above 1)";
    if (nan) *range += ", " + std::to_string(nan) + " NaN (magenta)";
  }
  return c.bytes();
}

namespace {
// "black 0 to max; F fragments over P pixels (mean per covered pixel)" of n counts.
std::string overdraw_range(const std::uint32_t* count, std::size_t n) {
  std::uint32_t hi = 0;
  std::uint64_t total = 0, covered = 0;
  for (std::size_t i = 0; i < n; ++i) {
    hi = std::max(hi, count[i]);
    total += count[i];
    covered += count[i] ? 1 : 0;
  }
  char mean[32];
  std::snprintf(mean, sizeof mean, "%.2f", covered ? static_cast<double>(total) / static_cast<double>(covered) : 0.0);
  return "black 0 to " + std::to_string(hi) + "; " + std::to_string(total) + " fragments over " + std::to_string(covered) +
         " pixels (" + mean + " per covered pixel)";
}
}  // namespace

Rgba8Picture overdraw_picture(const std::uint32_t* count, int width, int height, const std::string& font, std::string* range) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  std::uint32_t hi = 0;
  for (std::size_t i = 0; i < n; ++i) hi = std::max(hi, count[i]);
  OIIO::ImageBuf t(OIIO::ImageSpec(width, height, 1, OIIO::TypeDesc::FLOAT));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float v = hi ? static_cast<float>(count[static_cast<std::size_t>(y) * width + x]) / static_cast<float>(hi) : 0.0f;
      t.setpixel(x, height - 1 - y, &v, 1);
    }
  const OIIO::ImageBuf mapped = IBA::color_map(t, 0, "inferno");
  Canvas c(width, height, true);
  std::vector<float> px(3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (count[static_cast<std::size_t>(y) * width + x] == 0) {
        c.set(x, y, 0, 0, 0);
        continue;
      }
      mapped.getpixel(x, height - 1 - y, px.data(), 3);
      c.set(x, y, srgb_encode(px[0]), srgb_encode(px[1]), srgb_encode(px[2]));
    }
  colour_bar(c, "inferno", "0", std::to_string(hi), font);
  if (range) *range = overdraw_range(count, n);
  return c.bytes();
}

PassDump::Snapshot PassDump::take(const Framebuffer& fb) {
  Snapshot s;
  for (int i = 0; i < kMaxColorTargets; ++i) {
    if (!fb.has_color(i)) {
      s.colors.emplace_back();
      continue;
    }
    const ColorTarget& t = fb.color(i);
    if (t.format() == ColorFormat::RGBA8) {
      s.colors.emplace_back(t.rgba8());
    } else {
      const auto* b = reinterpret_cast<const std::uint8_t*>(t.floats().data());
      s.colors.emplace_back(b, b + t.floats().size() * sizeof(float));
    }
  }
  if (fb.has_depth()) s.depth.assign(fb.depth_data().begin(), fb.depth_data().end());
  if (fb.has_stencil()) s.stencil.assign(fb.stencil_data().begin(), fb.stencil_data().end());
  return s;
}

PassDump::PassDump(std::string dir, const Framebuffer& initial, std::string font)
    : dir_(std::move(dir)), font_(std::move(font)), before_(take(initial)), frame_(&initial) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("--dump-passes: cannot create the folder '" + dir_ + "': " + ec.message());
  if (!font_usable(font_)) warnings_.push_back("font '" + font_ + "' not found (install fonts-dejavu-core): the colour bars have no labels");
}

std::string PassDump::next_file(const std::string& pass, const std::string& buffer) {
  char b[16];
  std::snprintf(b, sizeof b, "%02d", ++serial_);
  std::string name = std::string(b) + "_" + pass + "_" + buffer;
  for (char& ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-')) ch = '_';
  return name + ".png";
}

void PassDump::add(const std::string& pass, const std::string& buffer, const std::string& file, const std::string& caption) {
  pictures_.push_back({pass, buffer, file, caption});
  files_.push_back((fs::path(dir_) / file).string());
}

namespace {
void write_picture(const std::string& path, const Rgba8Picture& p) { write_png(path, p.rgba.data(), p.width, p.height); }

// A colour target's RGB as an opaque picture: its alpha is data (a pre-pass writes 0, the
// radiance target's marks coverage), and a page would show it as transparency.
void write_opaque(const std::string& path, const ColorTarget& t) {
  std::vector<std::uint8_t> rgba = to_rgba8(t);
  for (std::size_t i = 3; i < rgba.size(); i += 4) rgba[i] = 255;
  write_png(path, rgba.data(), t.width(), t.height());
}

// What each buffer is, for the captions; the report's figure where it has one.
std::string what_of(const std::string& buffer) {
  if (buffer == "stencil") return "stencil counts (report fig. 2.6: the count of shadow volumes in front of each point)";
  if (buffer == "depth") return "depth";
  if (buffer == "visibility") return "visibility of the light, 1 = lit";
  if (buffer == "radiance") return "linear radiance (before the display resolve)";
  if (buffer == "colour") return "colour target 0, the display image (alpha not shown)";
  return buffer;
}
}  // namespace

void PassDump::attach(Pipeline& p, const shadows::PreparedScene& scene) {
  pipeline_ = &p;
  scene_ = &scene;
  p.set_record(&record_);
  p.set_observer(this);
}

void PassDump::detach() {
  if (!pipeline_) return;
  pipeline_->set_record(nullptr);
  pipeline_->set_observer(nullptr);
  pipeline_ = nullptr;
}

void PassDump::count_overdraw(const Framebuffer& fb, const DrawStats& s) {
  auto it = std::find_if(overdraw_.begin(), overdraw_.end(), [&](const Overdraw& o) { return o.fb == &fb; });
  if (it == overdraw_.end() || it->width != fb.width() || it->height != fb.height()) {
    if (it != overdraw_.end()) overdraw_.erase(it);
    Overdraw o;
    o.fb = &fb;
    o.width = fb.width();
    o.height = fb.height();
    o.count.assign(static_cast<std::size_t>(o.width) * o.height, 0);
    overdraw_.push_back(std::move(o));
    it = std::prev(overdraw_.end());
  }
  ++it->draws;
  it->fragments += s.fragments;
  if (s.fragment_work_skipped) return;   // the draw could write nothing: no fragment ran
  for (const TriangleSetup& t : record_.rasterized)
    for (int y = std::max(t.y0, 0); y <= std::min(t.y1, it->height - 1); ++y) {
      int x0 = 0, x1 = -1;
      if (!covered_span(t, y, x0, x1)) continue;
      x0 = std::max(x0, 0);
      x1 = std::min(x1, it->width - 1);
      std::uint32_t* row = &it->count[static_cast<std::size_t>(y) * it->width];
      for (int x = x0; x <= x1; ++x) ++row[x];
    }
}

void PassDump::picture_overdraw(const std::string& pass) {
  for (Overdraw& o : overdraw_) {
    std::uint64_t counted = 0;
    for (std::uint32_t c : o.count) counted += c;
    if (counted == 0 && o.fragments == 0) continue;
    if (counted != o.fragments)
      warnings_.push_back("overdraw of pass " + pass + ": " + std::to_string(counted) + " fragments counted from the triangles, " +
                          std::to_string(o.fragments) + " in the draws' statistics");
    // The frame at its size, as its other pictures; the technique's own buffer (a shadow map)
    // larger than kMaxPicture a side shows each k x k block's largest count.
    const bool frame = o.fb == frame_;
    const int k = frame ? 1 : std::max(1, (std::max(o.width, o.height) + kMaxPicture - 1) / kMaxPicture);
    const int sw = (o.width + k - 1) / k, sh = (o.height + k - 1) / k;
    std::vector<std::uint32_t> shown(static_cast<std::size_t>(sw) * sh, 0);
    for (int y = 0; y < o.height; ++y)
      for (int x = 0; x < o.width; ++x) {
        std::uint32_t& m = shown[static_cast<std::size_t>(y / k) * sw + x / k];
        m = std::max(m, o.count[static_cast<std::size_t>(y) * o.width + x]);
      }
    std::string range;
    const Rgba8Picture p = overdraw_picture(shown.data(), sw, sh, font_, &range);
    const std::string buffer = frame ? "overdraw" : "overdraw " + std::to_string(o.width) + "x" + std::to_string(o.height);
    const std::string f = next_file(pass, frame ? "overdraw" : "overdraw_own");
    write_picture((fs::path(dir_) / f).string(), p);
    std::string caption = "overdraw: triangle fragments the rasterizer generated per pixel (before the depth and stencil tests) in " +
                          std::to_string(o.draws) + " draw" + (o.draws == 1 ? "" : "s") +
                          (frame ? " into the frame" : " into the technique's own " + std::to_string(o.width) + "x" + std::to_string(o.height) + " buffer");
    // The figures are the buffer's; a reduced picture shows each block's largest count.
    if (k > 1) range = overdraw_range(o.count.data(), o.count.size()) + ", each " + std::to_string(k) + "x" + std::to_string(k) + " block's largest shown";
    add(pass, buffer, f, caption + "; " + range);
  }
  overdraw_.clear();
}

void PassDump::after_draw(const Framebuffer& fb, const DrawState&, const DrawInfo& d, const DrawStats& s) {
  if (pipeline_) count_overdraw(fb, s);
  if (!scene_ || &fb != frame_) return;   // not attached; the shadow map's and other buffers' draws
  // Volumes and wedges: a caster's triangles with adjacency through a geometry shader, or the
  // technique's own CPU-built geometry (no object's mesh).
  bool own = true;
  for (const auto& o : scene_->objects)
    if (d.vertices == o.vertices.data() || d.vertices == o.caster_vertices().data()) own = false;
  const bool gs = d.geometry_shader && d.topology == Topology::TrianglesAdjacency;
  if (!gs && !own) return;
  (gs ? wire_gs_ : wire_cpu_) = true;
  constexpr std::size_t kMaxWire = 400000;   // triangles a pass's picture draws (accumulation: N lights)
  for (const RecordedPrimitive& pr : record_.post_clip)
    if (pr.kind == PrimitiveKind::Triangle && pr.vertices.size() == 3 && wire_.size() < kMaxWire)
      wire_.push_back({pr.vertices[0].position, pr.vertices[1].position, pr.vertices[2].position});
}

Rgba8Picture lines_over(const std::vector<std::uint8_t>& base, int w, int h, const std::vector<std::array<glm::vec2, 2>>& segments,
                        const float colour[4], float dim) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(w, h, 4, OIIO::TypeDesc::FLOAT));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* p = &base[(static_cast<std::size_t>(y) * w + x) * 4];
      const float px[4] = {dim * p[0] / 255.0f, dim * p[1] / 255.0f, dim * p[2] / 255.0f, 1.0f};
      buf.setpixel(x, h - 1 - y, px);
    }
  for (const auto& s : segments) {
    const glm::vec2 a = s[0], b = s[1];
    if (!(std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(b.x) && std::isfinite(b.y))) continue;
    const auto clampc = [](float v) { return static_cast<int>(std::clamp(v, -1e6f, 1e6f)); };
    IBA::render_line(buf, clampc(a.x), h - 1 - clampc(a.y), clampc(b.x), h - 1 - clampc(b.y), OIIO::cspan<float>(colour, 4), true);
  }
  Rgba8Picture out;
  out.width = w;
  out.height = h;
  out.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  std::vector<float> px(4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      buf.getpixel(x, h - 1 - y, px.data(), 4);
      std::uint8_t* o = &out.rgba[(static_cast<std::size_t>(y) * w + x) * 4];
      for (int c = 0; c < 3; ++c) o[c] = static_cast<std::uint8_t>(std::lround(std::clamp(px[c], 0.0f, 1.0f) * 255.0f));
      o[3] = 255;
    }
  return out;
}

namespace {
glm::vec2 to_window(const glm::vec4& clip, int w, int h) {
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return {(ndc.x * 0.5f + 0.5f) * static_cast<float>(w), (ndc.y * 0.5f + 0.5f) * static_cast<float>(h)};
}
}  // namespace

void PassDump::after_pass(const std::string& pass, const Framebuffer& fb) {
  picture_overdraw(pass);
  if (!wire_.empty()) {
    std::vector<std::array<glm::vec2, 2>> seg;
    seg.reserve(wire_.size() * 3);
    for (const auto& t : wire_)
      for (int k = 0; k < 3; ++k) seg.push_back({to_window(t[static_cast<std::size_t>(k)], fb.width(), fb.height()),
                                                 to_window(t[static_cast<std::size_t>((k + 1) % 3)], fb.width(), fb.height())});
    const float cyan[4] = {0.0f, 0.85f, 1.0f, 1.0f};
    const Rgba8Picture p = lines_over(to_rgba8(fb.color(0)), fb.width(), fb.height(), seg, cyan);
    const std::string f = next_file(pass, "wireframe");
    write_picture((fs::path(dir_) / f).string(), p);
    add(pass, "wireframe", f,
        std::to_string(wire_.size()) + " triangles of " + (wire_gs_ && wire_cpu_ ? "geometry-shader and CPU" : wire_gs_ ? "geometry-shader" : "CPU") +
            "-extruded geometry after clipping (volumes, wedges), over the colour target dimmed");
    wire_.clear();
    wire_gs_ = wire_cpu_ = false;
  }
  Snapshot now = take(fb);
  const int w = fb.width(), h = fb.height();
  auto changed_color = [&](int i) {
    return i < static_cast<int>(now.colors.size()) && !now.colors[i].empty() &&
           (i >= static_cast<int>(before_.colors.size()) || now.colors[i] != before_.colors[i]);
  };
  if (changed_color(0)) {
    const std::string f = next_file(pass, "colour");
    write_opaque((fs::path(dir_) / f).string(), fb.color(0));
    add(pass, "colour", f, what_of("colour"));
  }
  if (changed_color(1) && fb.color(1).format() == ColorFormat::R32F) {
    std::string range;
    const Rgba8Picture p = visibility_picture(fb.color(1).floats().data(), w, h, font_, &range);
    const std::string f = next_file(pass, "visibility");
    write_picture((fs::path(dir_) / f).string(), p);
    add(pass, "visibility", f, what_of("visibility") + "; " + range);
  }
  if (changed_color(2)) {
    const std::string f = next_file(pass, "radiance");
    write_opaque((fs::path(dir_) / f).string(), fb.color(2));
    add(pass, "radiance", f, what_of("radiance") + ", clamped to [0, 1]");
  }
  if (!now.depth.empty() && now.depth != before_.depth) {
    std::string range;
    const Rgba8Picture p = depth_picture(now.depth.data(), w, h, font_, &range, shaders::camera_depth::kClear);
    const std::string f = next_file(pass, "depth");
    write_picture((fs::path(dir_) / f).string(), p);
    add(pass, "depth", f, what_of("depth") + ", " + range);
  }
  if (!now.stencil.empty() && now.stencil != before_.stencil) {
    std::string range;
    const Rgba8Picture p = stencil_picture(now.stencil.data(), w, h, &range);
    const std::string f = next_file(pass, "stencil");
    write_picture((fs::path(dir_) / f).string(), p);
    add(pass, "stencil", f, what_of("stencil") + "; " + range);
  }
  before_ = std::move(now);
}

void PassDump::show_depth(const std::string& pass, const std::string& what, const Texture2D& depth) {
  // A map larger than kMaxPicture texels a side is shown at every k-th texel (k the smallest
  // whole factor that fits), so a 4096² map does not make a 16-megapixel page.
  const int w = depth.width(), h = depth.height();
  const int k = std::max(1, (std::max(w, h) + kMaxPicture - 1) / kMaxPicture);
  std::vector<float> shown;
  const float* d = depth.data();
  int sw = w, sh = h;
  if (k > 1) {
    sw = (w + k - 1) / k;
    sh = (h + k - 1) / k;
    shown.resize(static_cast<std::size_t>(sw) * sh);
    for (int y = 0; y < sh; ++y)
      for (int x = 0; x < sw; ++x) shown[static_cast<std::size_t>(y) * sw + x] = d[static_cast<std::size_t>(y * k) * w + x * k];
    d = shown.data();
  }
  std::string range;
  const Rgba8Picture p = depth_picture(d, sw, sh, font_, &range);
  const std::string f = next_file(pass, what);
  write_picture((fs::path(dir_) / f).string(), p);
  add(pass, what, f, what + " (" + std::to_string(w) + "x" + std::to_string(h) +
                         (k > 1 ? ", every " + std::to_string(k) + "th texel shown" : std::string()) + ", depth from the light), " + range);
}

void PassDump::show_buffer(const std::string& pass, const std::string& what, const Framebuffer& fb) {
  if (!fb.has_color(1) || fb.color(1).format() != ColorFormat::R32F) return;
  std::string range;
  const Rgba8Picture p = visibility_picture(fb.color(1).floats().data(), fb.width(), fb.height(), font_, &range);
  const std::string f = next_file(pass, what);
  write_picture((fs::path(dir_) / f).string(), p);
  add(pass, what, f, what + " (" + std::to_string(fb.width()) + "x" + std::to_string(fb.height()) + "): " + what_of("visibility") + "; " + range);
}

namespace {
std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}
}  // namespace

std::vector<std::string> PassDump::finish(const Framebuffer& fb, const shadows::TechniqueInfo& t, const std::string& title) {
  detach();
  const std::string f = next_file("frame", "colour");
  write_opaque((fs::path(dir_) / f).string(), fb.color(0));
  add("frame", "colour", f, "the frame as shown");
  if (scene_ && t.traits.extrusion) {
    // Silhouette edges from the light (report 2.3): edges between a light-facing triangle and a
    // neighbour that is not, by the volume shaders' own test (shadows::adjacency_primitive).
    const shadows::CameraMatrices cam = shadows::camera_matrices(scene_->camera, fb.width(), fb.height());
    std::vector<std::array<glm::vec2, 2>> seg;
    std::size_t edges = 0;
    for (std::size_t oi = 0; oi < scene_->objects.size(); ++oi) {
      const auto& o = scene_->objects[oi];
      for (std::uint32_t tri = 0; tri < o.silhouette_candidates; ++tri) {
        const shadows::AdjacencyPrimitive a = shadows::adjacency_primitive(*scene_, static_cast<int>(oi), tri);
        for (int e = 0; e < 3; ++e) {
          if (!a.silhouette[static_cast<std::size_t>(e)]) continue;
          const glm::vec4 p0 = cam.view_projection * glm::vec4(a.world[static_cast<std::size_t>(2 * e)], 1.0f);
          const glm::vec4 p1 = cam.view_projection * glm::vec4(a.world[static_cast<std::size_t>((2 * e + 2) % 6)], 1.0f);
          ++edges;
          if (p0.w > 1e-6f && p1.w > 1e-6f) seg.push_back({to_window(p0, fb.width(), fb.height()), to_window(p1, fb.width(), fb.height())});
        }
      }
    }
    const float red[4] = {1.0f, 0.15f, 0.1f, 1.0f};
    const Rgba8Picture p = lines_over(to_rgba8(fb.color(0)), fb.width(), fb.height(), seg, red);
    const std::string sf = next_file("frame", "silhouettes");
    write_picture((fs::path(dir_) / sf).string(), p);
    add("frame", "silhouette edges", sf,
        std::to_string(edges) + " silhouette edges from the light (report 2.3, 4.4: a light-facing triangle beside one that is not), over the frame dimmed");
  }

  std::map<std::string, std::string> what, report;
  for (const shadows::PassInfo& p : t.passes) {
    what[p.name] = p.what;
    report[p.name] = p.report;
  }
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << html_escape(t.name + ": " + title)
    << "</title>\n<style>\n"
       "body { font-family: sans-serif; margin: 1em; background: #f4f4f4; }\n"
       ".sheet { display: flex; flex-wrap: wrap; gap: 12px; }\n"
       "figure { margin: 0; padding: 8px; background: #fff; border: 1px solid #ccc; max-width: 420px; }\n"
       "figure img { max-width: 400px; image-rendering: pixelated; display: block; }\n"
       "figcaption { font-size: 13px; margin-top: 4px; }\n"
       ".pass { font-weight: bold; }\n"
       "</style>\n</head>\n<body>\n";
  h << "<h1>" << html_escape(t.name) << "</h1>\n<p>" << html_escape(t.summary) << "</p>\n<p>" << html_escape(title) << "</p>\n";
  h << "<ol>\n";
  for (const shadows::PassInfo& p : t.passes)
    h << "<li><span class=\"pass\">" << html_escape(p.name) << "</span>: " << html_escape(p.what)
      << (p.report.empty() ? "" : " (report " + html_escape(p.report) + ")") << "</li>\n";
  h << "</ol>\n<div class=\"sheet\">\n";
  for (const PassPicture& p : pictures_) {
    h << "<figure data-pass=\"" << html_escape(p.pass) << "\" data-buffer=\"" << html_escape(p.buffer) << "\">\n<img src=\""
      << html_escape(p.file) << "\" alt=\"" << html_escape(p.pass + ": " + p.buffer) << "\">\n<figcaption><span class=\"pass\">"
      << html_escape(p.pass) << "</span> &middot; " << html_escape(p.buffer);
    const auto it = what.find(p.pass);
    if (it != what.end()) h << "<br>" << html_escape(it->second);
    const auto sec = report.find(p.pass);
    if (sec != report.end() && !sec->second.empty()) h << " (report " << html_escape(sec->second) << ")";
    h << "<br>" << html_escape(p.caption) << "</figcaption>\n</figure>\n";
  }
  h << "</div>\n"
       // The browser test reads this line: how many pictures the browser decoded.
       "<p id=\"decoded\">not checked</p>\n"
       "<script>\n"
       "window.addEventListener('load', () => {\n"
       "  const imgs = Array.from(document.images);\n"
       "  const ok = imgs.filter(i => i.complete && i.naturalWidth > 0);\n"
       "  const bad = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src'));\n"
       "  document.getElementById('decoded').textContent = ok.length + ' of ' + imgs.length + ' images decoded' +\n"
       "      (bad.length ? ': not ' + bad.join(', ') : '');\n"
       "});\n"
       "</script>\n</body>\n</html>\n";
  const std::string index = (fs::path(dir_) / "index.html").string();
  write_text(index, h.str());
  files_.push_back(index);
  return files_;
}

}  // namespace penumbra::app
