// Render targets: up to four colour targets, a D32F depth buffer and an 8-bit stencil buffer.
// Storage is row-major with row 0 at the bottom, as GL window coordinates (y up).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <vector>

#include <glm/vec4.hpp>

#include "pipeline/hot_inline.h"
#include "pipeline/state.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace penumbra {

enum class ColorFormat : std::uint8_t { RGBA8, RGBA32F, R32F };

const char* to_string(ColorFormat f);

// One colour attachment. RGBA8 is unsigned-normalized (GL 4.6 §2.3.5.1 conversion),
// the float formats store IEEE floats. Stored values are never NaN or Inf (contract 3).
class ColorTarget {
 public:
  ColorTarget() = default;
  ColorTarget(ColorFormat format, int width, int height);

  ColorFormat format() const { return format_; }
  int width() const { return width_; }
  int height() const { return height_; }

  inline glm::vec4 load(int x, int y) const;
  // Stores c after the format's conversion; returns true when c had to be sanitized
  // (NaN or Inf replaced), so the caller can count it.
  PENUMBRA_HOT_INLINE bool store(int x, int y, glm::vec4 c, ColorMask mask = {});
  void clear(glm::vec4 c, const Rect& rect, ColorMask mask = {});

  const std::vector<std::uint8_t>& rgba8() const { return unorm_; }
  const std::vector<float>& floats() const { return float_; }
  int channels() const { return format_ == ColorFormat::R32F ? 1 : 4; }

 private:
  ColorFormat format_ = ColorFormat::RGBA8;
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> unorm_;  // RGBA8
  std::vector<float> float_;         // RGBA32F (4 per pixel) or R32F (1 per pixel)
};

// How a clear may spread its work over threads: run(n, f) calls f(i) once for every i in
// [0, n), in any order, on any threads, and returns when all are done (Pipeline::parallel_for;
// Pipeline::clear_color and friends pass one). Clears hand it disjoint pieces of the buffer,
// each written with the same value by whichever thread runs it, so the bytes do not depend on
// it (design contract 1).
using ParallelFor = std::function<void(std::size_t, const std::function<void(std::size_t)>&)>;

struct FramebufferDesc {
  int width = 0, height = 0;
  std::array<std::optional<ColorFormat>, kMaxColorTargets> color{ColorFormat::RGBA8};
  bool depth = true;
  bool stencil = true;
};

class Framebuffer {
 public:
  Framebuffer() = default;
  explicit Framebuffer(const FramebufferDesc& desc);
  Framebuffer(int width, int height) : Framebuffer(FramebufferDesc{width, height}) {}

  int width() const { return width_; }
  int height() const { return height_; }
  Rect bounds() const { return Rect{0, 0, width_, height_}; }

  bool has_color(int i) const { return i >= 0 && i < kMaxColorTargets && color_[i].has_value(); }
  ColorTarget& color(int i) {
    if (!has_color(i)) throw_no_color(i);
    return *color_[i];
  }
  const ColorTarget& color(int i) const {
    if (!has_color(i)) throw_no_color(i);
    return *color_[i];
  }
  bool has_depth() const { return !depth_.empty(); }
  bool has_stencil() const { return !stencil_.empty(); }

  float& depth(int x, int y) { return depth_[index(x, y)]; }
  float depth(int x, int y) const { return depth_[index(x, y)]; }
  std::uint8_t& stencil(int x, int y) { return stencil_[index(x, y)]; }
  std::uint8_t stencil(int x, int y) const { return stencil_[index(x, y)]; }
  const std::vector<float>& depth_data() const { return depth_; }
  const std::vector<std::uint8_t>& stencil_data() const { return stencil_; }
  std::vector<float>& depth_data() { return depth_; }
  std::vector<std::uint8_t>& stencil_data() { return stencil_; }

  // glClear honours the scissor and the write masks (GL 4.6 §17.4.3). Pass the draw state
  // whose scissor and masks apply, or nothing to clear the whole buffer.
  // `par` (optional) spreads the rows over threads: the same bytes, a shorter serial gap
  // between draws at high resolutions (bench/RESULTS.md, thread scaling outside the draw).
  void clear_color(int target, glm::vec4 c, const DrawState* state = nullptr, const ParallelFor* par = nullptr);
  void clear_depth(float d, const DrawState* state = nullptr, const ParallelFor* par = nullptr);
  void clear_stencil(std::uint8_t s, const DrawState* state = nullptr, const ParallelFor* par = nullptr);

  // Clearing only what was touched (off by default, a switch of design contract 4).
  // The framebuffer always keeps, per attachment, which 64x64 tiles may differ from the value
  // of its last full clear (whole buffer, all channels); with the switch on, a full clear to
  // that same value rewrites only those tiles, with the same bytes as a whole clear. Pipeline::
  // draw marks the tiles it rasterizes for every attachment the draw can write; partial clears
  // mark their rectangle. Code that writes the buffers directly (depth(x, y) = ...,
  // depth_data(), color(i).store(...)) must mark what it wrote (mark_touched) or call
  // mark_all_touched() afterwards.
  void set_clear_touched_only(bool on);
  bool clear_touched_only() const { return track_touched_; }
  void mark_all_touched();
  // Attachment bits for mark_touched: colour target i is bit i.
  static constexpr unsigned kTouchDepth = 1u << kMaxColorTargets, kTouchStencil = kTouchDepth << 1;
  static constexpr int kTouchTile = 64;
  // Tile (tx, ty) of kTouchTile pixels may have been written in the attachments of `bits`.
  void mark_touched(unsigned bits, int tx, int ty) {
    const std::size_t i = static_cast<std::size_t>(ty) * touch_tiles_x_ + static_cast<std::size_t>(tx);
    for (int a = 0; a < kAttachments; ++a)
      if (bits >> a & 1u) touched_[a].tiles[i] = 1;
  }
  // Tiles rewritten by full clears while the switch was on (for the tests and the bench).
  std::uint64_t tiles_cleared() const { return tiles_cleared_; }

  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width_ + x; }

 private:
  Rect clear_rect(const DrawState* state) const;
  [[noreturn]] static void throw_no_color(int i);

  static constexpr int kAttachments = kMaxColorTargets + 2;
  struct Touched {
    bool known = false;                  // value holds the last full clear's, tiles are tracked
    std::array<std::uint32_t, 4> value{};   // bits of that clear value
    std::vector<std::uint8_t> tiles;     // 1 = may differ from value
  };
  // A full clear of attachment a to `value`: true when only the touched tiles need it
  // (they are listed in `out` and forgotten); false when the whole buffer must be cleared.
  bool touched_only(int a, const std::array<std::uint32_t, 4>& value, std::vector<Rect>& out);
  void mark_rect(int a, const Rect& r);
  // Runs fill over `rects` (disjoint), cut into pieces of whole rows for `par`.
  void fill_rects(const std::vector<Rect>& rects, const ParallelFor* par, const std::function<void(const Rect&)>& fill);

  int width_ = 0, height_ = 0;
  std::array<std::optional<ColorTarget>, kMaxColorTargets> color_;
  std::vector<float> depth_;
  std::vector<std::uint8_t> stencil_;
  bool track_touched_ = false;
  int touch_tiles_x_ = 0, touch_tiles_y_ = 0;
  std::array<Touched, kAttachments> touched_;
  std::uint64_t tiles_cleared_ = 0;
  std::vector<Rect> clear_rects_, clear_pieces_;   // scratch of the clears, kept across frames
};

// Intersection of two rectangles (empty when they do not overlap).
Rect intersect(const Rect& a, const Rect& b);

// ---------------------------------------------------------------------------------------
// Inline conversions: they run once per written fragment.

// Float -> unorm8 (GL 4.6 eq. 2.3: round(clamp(f) * 255)); NaN maps to 0. The argument of
// the cast is >= 0.5, so truncation equals floor.
inline std::uint8_t to_unorm8(float f) {
  const float c = f > 0.0f ? (f < 1.0f ? f : 1.0f) : 0.0f;
  return static_cast<std::uint8_t>(c * 255.0f + 0.5f);
}

// The four channels of an RGBA8 store: out[k] = to_unorm8(c[k]); returns true when some c[k]
// is NaN (the store reports it as sanitized). The portable reference, one channel at a time.
inline bool to_unorm8x4_scalar(const float c[4], std::uint8_t out[4]) {
  bool nan = false;
  for (int k = 0; k < 4; ++k) {
    nan |= c[k] != c[k];
    out[k] = to_unorm8(c[k]);
  }
  return nan;
}

// The same four conversions in one SSE2 register (the per-channel branches of the scalar
// form cost a measurable part of a pcf frame, bench/RESULTS.md). Each lane runs exactly to_unorm8's
// IEEE operations: MAXPS(f, 0) returns its second operand, +0, unless f > 0 (so NaN and -0 give +0,
// as `f > 0 ? .. : 0`); MINPS(c, 1) returns c exactly when c < 1; then one MULPS by 255 and one
// ADDPS of 0.5 (no fusion: separate instructions, -ffp-contract=off elsewhere), and CVTTPS2DQ
// truncates like the scalar cast (the value is in [0.5, 255.5], so 0..255 and both packs are
// exact). NaN is found by an unordered self-compare, as c != c. test_framebuffer checks the two
// forms byte for byte on random, special and boundary values.
PENUMBRA_HOT_INLINE bool to_unorm8x4(const float c[4], std::uint8_t out[4]) {
#if defined(__SSE2__)
  const __m128 v = _mm_loadu_ps(c);
  const int nan = _mm_movemask_ps(_mm_cmpunord_ps(v, v));
  const __m128 clamped = _mm_min_ps(_mm_max_ps(v, _mm_setzero_ps()), _mm_set1_ps(1.0f));
  const __m128 scaled = _mm_add_ps(_mm_mul_ps(clamped, _mm_set1_ps(255.0f)), _mm_set1_ps(0.5f));
  const __m128i i32 = _mm_cvttps_epi32(scaled);
  const __m128i i16 = _mm_packs_epi32(i32, i32);
  const std::uint32_t bytes = static_cast<std::uint32_t>(_mm_cvtsi128_si32(_mm_packus_epi16(i16, i16)));
  std::memcpy(out, &bytes, 4);   // lane k is byte k (little-endian, as every SSE2 target)
  return nan != 0;
#else
  return to_unorm8x4_scalar(c, out);
#endif
}

// Contract 3: NaN becomes 0, +-Inf becomes +-FLT_MAX.
inline float sanitize_float(float f, bool& changed) {
  if (f != f) { changed = true; return 0.0f; }
  if (f > 3.402823466e38f) { changed = true; return 3.402823466e38f; }
  if (f < -3.402823466e38f) { changed = true; return -3.402823466e38f; }
  return f;
}

inline glm::vec4 ColorTarget::load(int x, int y) const {
  const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
  switch (format_) {
    case ColorFormat::RGBA8: {
      const std::uint8_t* p = &unorm_[i * 4];
      return glm::vec4(p[0], p[1], p[2], p[3]) * (1.0f / 255.0f);
    }
    case ColorFormat::RGBA32F: {
      const float* p = &float_[i * 4];
      return glm::vec4(p[0], p[1], p[2], p[3]);
    }
    case ColorFormat::R32F: return glm::vec4(float_[i], 0.0f, 0.0f, 1.0f);
  }
  return glm::vec4(0.0f);
}

PENUMBRA_HOT_INLINE bool ColorTarget::store(int x, int y, glm::vec4 c, ColorMask mask) {
  const std::size_t i = static_cast<std::size_t>(y) * width_ + x;
  bool changed = false;
  switch (format_) {
    case ColorFormat::RGBA8: {
      std::uint8_t* p = &unorm_[i * 4];
      const float f[4] = {c[0], c[1], c[2], c[3]};
      std::uint8_t b[4];
      changed = to_unorm8x4(f, b);
      if (mask.bits == 0xF) {
        std::memcpy(p, b, 4);
      } else {
        for (int k = 0; k < 4; ++k)
          if (mask.channel(k)) p[k] = b[k];
      }
      break;
    }
    case ColorFormat::RGBA32F: {
      float* p = &float_[i * 4];
      for (int k = 0; k < 4; ++k) {
        const float v = sanitize_float(c[k], changed);
        if (mask.channel(k)) p[k] = v;
      }
      break;
    }
    case ColorFormat::R32F: {
      const float v = sanitize_float(c[0], changed);
      if (mask.channel(0)) float_[i] = v;
      break;
    }
  }
  return changed;
}

}  // namespace penumbra
