// Fixed-function state of a draw: depth, stencil, blend, raster and viewport.
// Plain data; every default equals OpenGL's initial state (GL 4.6 core, tables 23.x).
#pragma once

#include <array>
#include <cstdint>

#include <glm/vec4.hpp>

namespace penumbra {

inline constexpr int kMaxColorTargets = 4;

// glDepthFunc / glStencilFunc comparison functions (GL 4.6 §17.3.5, §17.3.6).
enum class CompareFunc : std::uint8_t { Never, Less, Equal, LEqual, Greater, NotEqual, GEqual, Always };

// glStencilOp operations (GL 4.6 table 17.2).
enum class StencilOp : std::uint8_t { Keep, Zero, Replace, Incr, Decr, Invert, IncrWrap, DecrWrap };

// glBlendEquation (GL 4.6 §17.3.8); Min and Max ignore the factors.
enum class BlendEquation : std::uint8_t { Add, Subtract, ReverseSubtract, Min, Max };

// glBlendFunc factors (GL 4.6 table 17.3).
enum class BlendFactor : std::uint8_t {
  Zero, One,
  SrcColor, OneMinusSrcColor, DstColor, OneMinusDstColor,
  SrcAlpha, OneMinusSrcAlpha, DstAlpha, OneMinusDstAlpha,
  ConstantColor, OneMinusConstantColor, ConstantAlpha, OneMinusConstantAlpha,
};

// GL's glEnable(GL_CULL_FACE) + glCullFace folded into one value: None = disabled.
enum class CullMode : std::uint8_t { None, Front, Back, FrontAndBack };
enum class FrontFace : std::uint8_t { CCW, CW };

struct DepthState {
  bool test = false;               // GL_DEPTH_TEST, disabled by default
  bool write = true;               // glDepthMask
  CompareFunc func = CompareFunc::Less;
};

struct StencilFaceState {
  CompareFunc func = CompareFunc::Always;
  std::uint8_t ref = 0;
  std::uint8_t read_mask = 0xFF;   // glStencilFunc mask
  std::uint8_t write_mask = 0xFF;  // glStencilMask
  StencilOp sfail = StencilOp::Keep;
  StencilOp dpfail = StencilOp::Keep;
  StencilOp dppass = StencilOp::Keep;
};

// Two-sided stencil (glStencilOpSeparate): back applies to back-facing triangles;
// points and lines always use front (GL 4.6 §17.3.5).
struct StencilState {
  bool test = false;               // GL_STENCIL_TEST
  StencilFaceState front;
  StencilFaceState back;
};

struct BlendState {
  bool enable = false;
  BlendEquation equation_rgb = BlendEquation::Add;
  BlendEquation equation_alpha = BlendEquation::Add;
  BlendFactor src_rgb = BlendFactor::One;
  BlendFactor dst_rgb = BlendFactor::Zero;
  BlendFactor src_alpha = BlendFactor::One;
  BlendFactor dst_alpha = BlendFactor::Zero;
};

// glColorMaski: bit 0 = red ... bit 3 = alpha.
struct ColorMask {
  std::uint8_t bits = 0xF;
  static constexpr ColorMask none() { return ColorMask{0}; }
  constexpr bool any() const { return bits != 0; }
  constexpr bool channel(int c) const { return (bits >> c) & 1u; }
};

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
  constexpr bool empty() const { return width <= 0 || height <= 0; }
};

struct RasterState {
  CullMode cull = CullMode::None;
  FrontFace front_face = FrontFace::CCW;
  // glPolygonOffset, applied to filled triangles when enabled (GL_POLYGON_OFFSET_FILL).
  bool polygon_offset = false;
  float offset_factor = 0.0f;
  float offset_units = 0.0f;
  // GL_DEPTH_CLAMP: near and far clip planes disabled, fragment depth clamped to the range.
  bool depth_clamp = false;
  bool scissor_test = false;
  Rect scissor;
  float point_size = 1.0f;         // gl_PointSize when the program does not write it
};

// glClipControl's depth mode: the clip volume's z range and the depth range transform.
//   NegativeOneToOne (OpenGL's default): -w <= z <= w, window z = n + (f - n) (z / w + 1) / 2.
//   ZeroToOne (GL_ZERO_TO_ONE, Direct3D's): 0 <= z <= w, window z = n + (f - n) z / w.
// With a reversed projection (near plane -> 1, infinity -> 0) ZeroToOne lets a float depth
// buffer keep its relative precision at every distance: no "+ 1" rounds the small depths of far
// points away (shadows/camera_depth.h).
enum class ClipDepth : std::uint8_t { NegativeOneToOne, ZeroToOne };

// glViewport + glDepthRange (+ glClipControl's depth mode). A zero-sized viewport means "the
// whole framebuffer".
struct Viewport {
  int x = 0, y = 0, width = 0, height = 0;
  float near = 0.0f, far = 1.0f;
  ClipDepth clip_depth = ClipDepth::NegativeOneToOne;
};

struct DrawState {
  DepthState depth;
  StencilState stencil;
  std::array<BlendState, kMaxColorTargets> blend{};   // glBlendFunci per draw buffer
  glm::vec4 blend_constant{0.0f};                      // glBlendColor
  std::array<ColorMask, kMaxColorTargets> color_mask{};
  RasterState raster;
  Viewport viewport;
};

}  // namespace penumbra
