// Per-fragment operations in GL order (GL 4.6 chapter 17): stencil test, depth test,
// blending and masked writes. Inline: they sit in the innermost loop.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/common.hpp>
#include <glm/vec4.hpp>

#include "pipeline/framebuffer.h"
#include "pipeline/hot_inline.h"
#include "pipeline/state.h"


namespace penumbra {

template <class T>
PENUMBRA_HOT_INLINE bool compare(CompareFunc f, T incoming, T stored) {
  switch (f) {
    case CompareFunc::Never: return false;
    case CompareFunc::Less: return incoming < stored;
    case CompareFunc::Equal: return incoming == stored;
    case CompareFunc::LEqual: return incoming <= stored;
    case CompareFunc::Greater: return incoming > stored;
    case CompareFunc::NotEqual: return incoming != stored;
    case CompareFunc::GEqual: return incoming >= stored;
    case CompareFunc::Always: return true;
  }
  return false;
}

// GL 4.6 table 17.2. Incr / Decr saturate at 255 / 0; the wrap forms wrap modulo 256.
PENUMBRA_HOT_INLINE std::uint8_t apply_stencil_op(StencilOp op, std::uint8_t s, std::uint8_t ref) {
  switch (op) {
    case StencilOp::Keep: return s;
    case StencilOp::Zero: return 0;
    case StencilOp::Replace: return ref;
    case StencilOp::Incr: return s == 255 ? 255 : static_cast<std::uint8_t>(s + 1);
    case StencilOp::Decr: return s == 0 ? 0 : static_cast<std::uint8_t>(s - 1);
    case StencilOp::Invert: return static_cast<std::uint8_t>(~s);
    case StencilOp::IncrWrap: return static_cast<std::uint8_t>(s + 1);
    case StencilOp::DecrWrap: return static_cast<std::uint8_t>(s - 1);
  }
  return s;
}

PENUMBRA_HOT_INLINE void stencil_update(std::uint8_t& s, StencilOp op, const StencilFaceState& f) {
  if (op == StencilOp::Keep) return;
  const std::uint8_t v = apply_stencil_op(op, s, f.ref);
  s = static_cast<std::uint8_t>((s & ~f.write_mask) | (v & f.write_mask));
}

enum class TestOutcome : std::uint8_t { StencilFail, DepthFail, Pass };

// Stencil then depth test for one fragment (GL 4.6 §17.3.5-6), with their buffer updates.
// `depth` must already be clamped and finite. With the stencil test disabled the stencil
// buffer is left alone; with the depth test disabled the depth buffer is not written.
PENUMBRA_HOT_INLINE TestOutcome depth_stencil_test(Framebuffer& fb, const DrawState& st, int x, int y, float depth,
                                      bool front_facing) {
  const bool stencil_on = st.stencil.test && fb.has_stencil();
  const bool depth_on = st.depth.test && fb.has_depth();
  if (!stencil_on && !depth_on) return TestOutcome::Pass;
  const std::size_t i = fb.index(x, y);
  if (stencil_on) {
    const StencilFaceState& f = front_facing ? st.stencil.front : st.stencil.back;
    std::uint8_t& s = fb.stencil_data()[i];
    if (!compare<unsigned>(f.func, f.ref & f.read_mask, s & f.read_mask)) {
      stencil_update(s, f.sfail, f);
      return TestOutcome::StencilFail;
    }
    if (depth_on) {
      float& d = fb.depth_data()[i];
      if (!compare(st.depth.func, depth, d)) {
        stencil_update(s, f.dpfail, f);
        return TestOutcome::DepthFail;
      }
      if (st.depth.write) d = depth;
    }
    stencil_update(s, f.dppass, f);
    return TestOutcome::Pass;
  }
  float& d = fb.depth_data()[i];
  if (!compare(st.depth.func, depth, d)) return TestOutcome::DepthFail;
  if (st.depth.write) d = depth;
  return TestOutcome::Pass;
}

inline float blend_factor(BlendFactor f, int channel, const glm::vec4& s, const glm::vec4& d, const glm::vec4& k) {
  switch (f) {
    case BlendFactor::Zero: return 0.0f;
    case BlendFactor::One: return 1.0f;
    case BlendFactor::SrcColor: return s[channel];
    case BlendFactor::OneMinusSrcColor: return 1.0f - s[channel];
    case BlendFactor::DstColor: return d[channel];
    case BlendFactor::OneMinusDstColor: return 1.0f - d[channel];
    case BlendFactor::SrcAlpha: return s.a;
    case BlendFactor::OneMinusSrcAlpha: return 1.0f - s.a;
    case BlendFactor::DstAlpha: return d.a;
    case BlendFactor::OneMinusDstAlpha: return 1.0f - d.a;
    case BlendFactor::ConstantColor: return k[channel];
    case BlendFactor::OneMinusConstantColor: return 1.0f - k[channel];
    case BlendFactor::ConstantAlpha: return k.a;
    case BlendFactor::OneMinusConstantAlpha: return 1.0f - k.a;
  }
  return 0.0f;
}

inline float blend_equation(BlendEquation e, float s, float d, float fs, float fd) {
  switch (e) {
    case BlendEquation::Add: return s * fs + d * fd;
    case BlendEquation::Subtract: return s * fs - d * fd;
    case BlendEquation::ReverseSubtract: return d * fd - s * fs;
    case BlendEquation::Min: return std::min(s, d);
    case BlendEquation::Max: return std::max(s, d);
  }
  return s;
}

// GL 4.6 §17.3.8. For unsigned-normalized targets source, destination and constant are
// clamped to [0, 1] before blending.
inline glm::vec4 blend(const BlendState& b, glm::vec4 s, glm::vec4 d, glm::vec4 k, bool unorm) {
  if (unorm) {
    s = glm::clamp(s, glm::vec4(0.0f), glm::vec4(1.0f));
    k = glm::clamp(k, glm::vec4(0.0f), glm::vec4(1.0f));
  }
  // Additive blending (One, One, Add on all four channels: light accumulation passes) as s + d,
  // the same bits as the general form's s * 1 + d * 1 (x * 1 is exact, NaN stays NaN).
  if (b.equation_rgb == BlendEquation::Add && b.equation_alpha == BlendEquation::Add && b.src_rgb == BlendFactor::One &&
      b.dst_rgb == BlendFactor::One && b.src_alpha == BlendFactor::One && b.dst_alpha == BlendFactor::One)
    return s + d;
  glm::vec4 o;
  for (int c = 0; c < 4; ++c) {
    const bool alpha = c == 3;
    const BlendFactor sf = alpha ? b.src_alpha : b.src_rgb, df = alpha ? b.dst_alpha : b.dst_rgb;
    o[c] = blend_equation(alpha ? b.equation_alpha : b.equation_rgb, s[c], d[c], blend_factor(sf, c, s, d, k),
                          blend_factor(df, c, s, d, k));
  }
  return o;
}

// Blends (where enabled) and writes one colour output to target t under its write mask.
// Returns true when a NaN / Inf value had to be sanitized (contract 3).
// write_color on target t = `ct` already looked up, its mask known to be non-empty.
PENUMBRA_HOT_INLINE bool write_color_to(ColorTarget& ct, const DrawState& st, int t, int x, int y, glm::vec4 c) {
  if (st.blend[t].enable) c = blend(st.blend[t], c, ct.load(x, y), st.blend_constant, ct.format() == ColorFormat::RGBA8);
  return ct.store(x, y, c, st.color_mask[t]);
}
PENUMBRA_HOT_INLINE bool write_color(Framebuffer& fb, const DrawState& st, int t, int x, int y, glm::vec4 c) {
  ColorTarget& ct = fb.color(t);
  if (!st.color_mask[t].any()) return false;
  return write_color_to(ct, st, t, x, y, c);
}

// Final fragment depth: clamped to [0, 1] for the D32F buffer (GL 4.6 §13.8: depth values
// are clamped to the depth range), or to [min(n,f), max(n,f)] under depth clamp. NaN
// depth is reported as false: the fragment is dropped, not written.
PENUMBRA_HOT_INLINE bool finalize_depth(float& z, const DrawState& st) {
  if (std::isnan(z)) return false;
  float lo = 0.0f, hi = 1.0f;
  if (st.raster.depth_clamp) {
    lo = std::max(0.0f, std::min(st.viewport.near, st.viewport.far));
    hi = std::min(1.0f, std::max(st.viewport.near, st.viewport.far));
  }
  z = std::clamp(z, lo, hi);
  return true;
}

}  // namespace penumbra

namespace penumbra {

// The per-fragment operations on one fragment, standalone (for unit tests and teaching), in
// GL order: pixel ownership (inside the framebuffer), scissor, depth finalization, stencil
// and depth tests with their updates, then blending and masked writes of `colors` (output i
// to colour target i). Returns what happened; a fragment outside the framebuffer or the
// scissor, or with NaN depth, is reported as `dropped`.
struct FragmentResult {
  TestOutcome outcome = TestOutcome::Pass;
  bool dropped = false;      // removed before the tests (ownership, scissor, NaN depth)
  bool written = false;      // passed every test; colours were written (under their masks)
  float depth = 0.0f;        // the depth the tests saw
};

inline FragmentResult process_fragment(Framebuffer& fb, const DrawState& st, int x, int y, float depth,
                                       bool front_facing, const glm::vec4* colors, int color_count) {
  FragmentResult r;
  if (x < 0 || y < 0 || x >= fb.width() || y >= fb.height()) { r.dropped = true; return r; }
  if (st.raster.scissor_test) {
    const Rect& s = st.raster.scissor;
    if (x < s.x || y < s.y || x >= s.x + s.width || y >= s.y + s.height) { r.dropped = true; return r; }
  }
  if (!finalize_depth(depth, st)) { r.dropped = true; return r; }
  r.depth = depth;
  r.outcome = depth_stencil_test(fb, st, x, y, depth, front_facing);
  if (r.outcome != TestOutcome::Pass) return r;
  for (int t = 0; t < color_count && t < kMaxColorTargets; ++t)
    if (fb.has_color(t)) write_color(fb, st, t, x, y, colors[t]);
  r.written = true;
  return r;
}

}  // namespace penumbra
