// Render target storage, format conversion and clears.
#include "pipeline/framebuffer.h"

#include <algorithm>
#include <cmath>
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
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) store(x, y, c, mask);
}

Framebuffer::Framebuffer(const FramebufferDesc& desc) : width_(desc.width), height_(desc.height) {
  check_size(desc.width, desc.height);
  for (int i = 0; i < kMaxColorTargets; ++i)
    if (desc.color[i]) color_[i].emplace(*desc.color[i], width_, height_);
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  if (desc.depth) depth_.assign(n, 1.0f);
  if (desc.stencil) stencil_.assign(n, 0);
}

void Framebuffer::throw_no_color(int i) {
  throw std::out_of_range("framebuffer has no colour target " + std::to_string(i));
}

Rect Framebuffer::clear_rect(const DrawState* state) const {
  if (state && state->raster.scissor_test) return intersect(bounds(), state->raster.scissor);
  return bounds();
}

void Framebuffer::clear_color(int target, glm::vec4 c, const DrawState* state) {
  // Validate the target before reading its mask: color_mask[target] is out of bounds for a
  // bad index (glClearBufferfv with a bad draw buffer is an error, GL 4.6 §17.4.3.1).
  ColorTarget& t = color(target);
  const ColorMask mask = state ? state->color_mask[target] : ColorMask{};
  t.clear(c, clear_rect(state), mask);
}

void Framebuffer::clear_depth(float d, const DrawState* state) {
  if (!has_depth()) return;
  if (state && !state->depth.write) return;
  // Depth clear values are clamped to [0, 1] (glClearDepth); NaN clears to 1.
  const float v = std::isnan(d) ? 1.0f : std::clamp(d, 0.0f, 1.0f);
  const Rect r = clear_rect(state);
  for (int y = r.y; y < r.y + r.height; ++y)
    std::fill_n(depth_.begin() + static_cast<std::ptrdiff_t>(index(r.x, y)), r.width, v);
}

void Framebuffer::clear_stencil(std::uint8_t s, const DrawState* state) {
  if (!has_stencil()) return;
  const std::uint8_t mask = state ? state->stencil.front.write_mask : 0xFF;
  const Rect r = clear_rect(state);
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      std::uint8_t& v = stencil_[index(x, y)];
      v = static_cast<std::uint8_t>((v & ~mask) | (s & mask));
    }
}

}  // namespace penumbra
