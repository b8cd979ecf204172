// Render target storage, format conversion and clears.
#include "pipeline/framebuffer.h"

#include "pipeline/draw_profile.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace penumbra {

const char* to_string(ColorFormat f) {
  switch (f) {
    case ColorFormat::RGBA8: return "RGBA8";
    case ColorFormat::RGBA32F: return "RGBA32F";
    case ColorFormat::R32F: return "R32F";
  }
  return "?";
}

Rect intersect(const Rect& a, const Rect& b) {
  const int x0 = std::max(a.x, b.x), y0 = std::max(a.y, b.y);
  const int x1 = std::min(a.x + a.width, b.x + b.width), y1 = std::min(a.y + a.height, b.y + b.height);
  if (x1 <= x0 || y1 <= y0) return Rect{x0, y0, 0, 0};
  return Rect{x0, y0, x1 - x0, y1 - y0};
}

namespace {

void check_size(int width, int height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw std::invalid_argument("framebuffer size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is outside 1..16384");
}

}  // namespace

ColorTarget::ColorTarget(ColorFormat format, int width, int height)
    : format_(format), width_(width), height_(height) {
  check_size(width, height);
  const std::size_t n = static_cast<std::size_t>(width) * height;
  switch (format) {
    case ColorFormat::RGBA8: unorm_.assign(n * 4, 0); break;
    case ColorFormat::RGBA32F: float_.assign(n * 4, 0.0f); break;
    case ColorFormat::R32F: float_.assign(n, 0.0f); break;
  }
}

void ColorTarget::clear(glm::vec4 c, const Rect& rect, ColorMask mask) {
  const Rect r = intersect(rect, Rect{0, 0, width_, height_});
  if (r.empty()) return;
  if (mask.bits != 0xF) {
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) store(x, y, c, mask);
    return;
  }
  // All channels: every pixel gets the same stored value, so convert once and copy it.
  store(r.x, r.y, c, mask);
  const std::size_t first = static_cast<std::size_t>(r.y) * width_ + r.x;
  if (format_ == ColorFormat::RGBA8) {
    std::uint8_t px[4];
    std::memcpy(px, &unorm_[first * 4], 4);
    for (int y = r.y; y < r.y + r.height; ++y) {
      std::uint8_t* row = &unorm_[(static_cast<std::size_t>(y) * width_ + r.x) * 4];
      for (int x = 0; x < r.width; ++x) std::memcpy(row + 4 * x, px, 4);
    }
    return;
  }
  const int n = channels();
  float px[4];
  std::memcpy(px, &float_[first * n], sizeof(float) * n);
  for (int y = r.y; y < r.y + r.height; ++y) {
    float* row = &float_[(static_cast<std::size_t>(y) * width_ + r.x) * n];
    for (int x = 0; x < r.width; ++x)
      for (int k = 0; k < n; ++k) row[x * n + k] = px[k];
  }
}

Framebuffer::Framebuffer(const FramebufferDesc& desc) : width_(desc.width), height_(desc.height) {
  check_size(desc.width, desc.height);
  for (int i = 0; i < kMaxColorTargets; ++i)
    if (desc.color[i]) color_[i].emplace(*desc.color[i], width_, height_);
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  if (desc.depth) depth_.assign(n, 1.0f);
  if (desc.stencil) stencil_.assign(n, 0);
  touch_tiles_x_ = (width_ + kTouchTile - 1) / kTouchTile;
  touch_tiles_y_ = (height_ + kTouchTile - 1) / kTouchTile;
  for (Touched& t : touched_) t.tiles.assign(static_cast<std::size_t>(touch_tiles_x_) * touch_tiles_y_, 0);
}

void Framebuffer::throw_no_color(int i) {
  throw std::out_of_range("framebuffer has no colour target " + std::to_string(i));
}

Rect Framebuffer::clear_rect(const DrawState* state) const {
  if (state && state->raster.scissor_test) return intersect(bounds(), state->raster.scissor);
  return bounds();
}

void Framebuffer::set_clear_touched_only(bool on) {
  // The tiles are tracked whatever the switch says, so switching it on and off between frames
  // (the bench alternates) keeps what is known.
  track_touched_ = on;
}

void Framebuffer::mark_all_touched() {
  for (Touched& t : touched_) t.known = false;
}

bool Framebuffer::touched_only(int a, const std::array<std::uint32_t, 4>& value, std::vector<Rect>& out) {
  Touched& t = touched_[a];
  if (!track_touched_ || !t.known || t.value != value) {
    // A whole clear follows: from now on every tile holds `value` until marked.
    t.known = true;
    t.value = value;
    std::fill(t.tiles.begin(), t.tiles.end(), std::uint8_t{0});
    if (track_touched_) tiles_cleared_ += t.tiles.size();
    return false;
  }
  out.clear();
  for (int ty = 0; ty < touch_tiles_y_; ++ty)
    for (int tx = 0; tx < touch_tiles_x_; ++tx) {
      std::uint8_t& f = t.tiles[static_cast<std::size_t>(ty) * touch_tiles_x_ + tx];
      if (!f) continue;
      f = 0;
      ++tiles_cleared_;
      const Rect r = intersect(bounds(), Rect{tx * kTouchTile, ty * kTouchTile, kTouchTile, kTouchTile});
      // A run of touched tiles in one tile row is one rectangle (same rows, adjacent columns):
      // fewer, longer rows to fill, and bigger pieces for a parallel clear.
      if (!out.empty() && out.back().y == r.y && out.back().x + out.back().width == r.x) out.back().width += r.width;
      else out.push_back(r);
    }
  return true;
}

void Framebuffer::fill_rects(const std::vector<Rect>& rects, const ParallelFor* par,
                             const std::function<void(const Rect&)>& fill) {
  if (!par) {
    for (const Rect& r : rects) fill(r);
    return;
  }
  // Pieces of whole rows, about kPiecePixels each (a 64x64 tile is one piece, a 1920-wide
  // rectangle 8 rows): a full 1080p clear becomes ~130 pieces, enough to balance 2..8
  // threads, each long enough (16 K pixels, 16 to 256 KB) that handing it out costs little.
  constexpr int kPiecePixels = 16384;
  clear_pieces_.clear();
  for (const Rect& r : rects) {
    const int rows = std::max(1, kPiecePixels / std::max(1, r.width));
    for (int y = r.y; y < r.y + r.height; y += rows)
      clear_pieces_.push_back(Rect{r.x, y, r.width, std::min(rows, r.y + r.height - y)});
  }
  if (clear_pieces_.size() <= 1) {
    for (const Rect& r : clear_pieces_) fill(r);
    return;
  }
  const std::vector<Rect>& pieces = clear_pieces_;
  (*par)(pieces.size(), [&](std::size_t i) { fill(pieces[i]); });
}

void Framebuffer::mark_rect(int a, const Rect& r) {
  if (r.empty()) return;
  for (int ty = r.y / kTouchTile; ty <= (r.y + r.height - 1) / kTouchTile; ++ty)
    for (int tx = r.x / kTouchTile; tx <= (r.x + r.width - 1) / kTouchTile; ++tx)
      touched_[a].tiles[static_cast<std::size_t>(ty) * touch_tiles_x_ + tx] = 1;
}

namespace {
std::array<std::uint32_t, 4> clear_bits(const void* v, std::size_t n) {
  std::array<std::uint32_t, 4> b{};
  std::memcpy(b.data(), v, n);
  return b;
}
bool whole(const Rect& r, int w, int h) { return r.x == 0 && r.y == 0 && r.width == w && r.height == h; }
}  // namespace

void Framebuffer::clear_color(int target, glm::vec4 c, const DrawState* state, const ParallelFor* par) {
  const draw_profile::Scope prof(draw_profile::kClear);
  // Validate the target before reading its mask: color_mask[target] is out of bounds for a
  // bad index (glClearBufferfv with a bad draw buffer is an error, GL 4.6 §17.4.3.1).
  ColorTarget& t = color(target);
  const ColorMask mask = state ? state->color_mask[target] : ColorMask{};
  const Rect r = clear_rect(state);
  const bool full = mask.bits == 0xF && whole(r, width_, height_);
  auto fill = [&](const Rect& q) { t.clear(c, q, mask); };
  if (!(full && touched_only(target, clear_bits(&c, sizeof(c)), clear_rects_))) clear_rects_.assign(1, r);
  fill_rects(clear_rects_, par, fill);
  if (!full) mark_rect(target, r);
}

void Framebuffer::clear_depth(float d, const DrawState* state, const ParallelFor* par) {
  const draw_profile::Scope prof(draw_profile::kClear);
  if (!has_depth()) return;
  if (state && !state->depth.write) return;
  // Depth clear values are clamped to [0, 1] (glClearDepth); NaN clears to 1.
  const float v = std::isnan(d) ? 1.0f : std::clamp(d, 0.0f, 1.0f);
  const Rect r = clear_rect(state);
  const bool full = whole(r, width_, height_);
  auto fill = [&](const Rect& q) {
    for (int y = q.y; y < q.y + q.height; ++y)
      std::fill_n(depth_.begin() + static_cast<std::ptrdiff_t>(index(q.x, y)), q.width, v);
  };
  if (!(full && touched_only(kMaxColorTargets, clear_bits(&v, sizeof(v)), clear_rects_))) clear_rects_.assign(1, r);
  fill_rects(clear_rects_, par, fill);
  if (!full) mark_rect(kMaxColorTargets, r);
}

void Framebuffer::clear_stencil(std::uint8_t s, const DrawState* state, const ParallelFor* par) {
  const draw_profile::Scope prof(draw_profile::kClear);
  if (!has_stencil()) return;
  const std::uint8_t mask = state ? state->stencil.front.write_mask : 0xFF;
  const Rect r = clear_rect(state);
  const bool full = mask == 0xFF && whole(r, width_, height_);
  auto fill = [&](const Rect& q) {
    for (int y = q.y; y < q.y + q.height; ++y)
      for (int x = q.x; x < q.x + q.width; ++x) {
        std::uint8_t& v = stencil_[index(x, y)];
        v = static_cast<std::uint8_t>((v & ~mask) | (s & mask));
      }
  };
  if (!(full && touched_only(kMaxColorTargets + 1, clear_bits(&s, sizeof(s)), clear_rects_))) clear_rects_.assign(1, r);
  fill_rects(clear_rects_, par, fill);
  if (!full && mask != 0) mark_rect(kMaxColorTargets + 1, r);
}

}  // namespace penumbra
