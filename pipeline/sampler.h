// Samplers and the GLSL texture lookups: filtering, wrap modes, depth comparison (PCF),
// cube maps, texelFetch and textureSize. Textures themselves live in pipeline/texture.h.
#pragma once

#include <cstdint>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/state.h"
#include "pipeline/texture.h"

namespace penumbra {

// GL_TEXTURE_MAG_FILTER / GL_TEXTURE_MIN_FILTER without the mipmap variants.
enum class Filter : std::uint8_t { Nearest, Linear };

// GL_TEXTURE_WRAP_S / _T (GL 4.6 §8.14.2, table 8.20).
enum class Wrap : std::uint8_t { Repeat, MirroredRepeat, ClampToEdge, ClampToBorder };

// A GL sampler object (glSamplerParameter), defaults as GL's initial sampler state except
// min_filter: GL's default NEAREST_MIPMAP_LINEAR needs mipmaps, and textures here have one
// level.
//
// One level means no mipmaps, so there is nothing for the minification filter to do that
// the magnification filter does not: the lookups below take no derivatives, so they cannot
// compute the level of detail λ (GL 4.6 §8.14.1) and behave as GLSL textureLod(..., 0.0).
// With λ = 0 GL selects the magnification filter (λ <= c, GL 4.6 §8.14, §8.15), so
// mag_filter is the filter that applies; min_filter is kept for parity with GL and should be
// set equal to it (min = mag: with one level they would mean the same thing).
//
// compare mirrors GL_TEXTURE_COMPARE_MODE. As in GLSL, the lookup function (texture or
// texture_compare) picks the behaviour, and GL leaves a mismatch with the compare mode
// undefined (GL 4.6 §8.23.1, §11.1.3.5 Texture Access): texture_compare always compares with
// compare_func, texture never compares.
struct Sampler {
  Filter mag_filter = Filter::Linear;
  Filter min_filter = Filter::Linear;  // unused: one level, see above
  Wrap wrap_s = Wrap::Repeat, wrap_t = Wrap::Repeat;
  glm::vec4 border_color{0.0f};         // GL_TEXTURE_BORDER_COLOR, for Wrap::ClampToBorder
  bool compare = false;                 // GL_TEXTURE_COMPARE_MODE == COMPARE_REF_TO_TEXTURE
  CompareFunc compare_func = CompareFunc::LEqual;  // GL_TEXTURE_COMPARE_FUNC
};

// ---------------------------------------------------------------------------------------
// The pinned texel-selection rule. Every lookup follows it, in this order, in float
// arithmetic (contract 1: the same bytes on every compiler and build):
//
//   0. A NaN coordinate is replaced by 0; the scaled coordinate u = coord * size is clamped
//      to [-2^24, 2^24] (which also catches +-Inf and overflow), so the int conversions
//      below never overflow. Beyond 2^24 a float has no fractional bits left anyway.
//   Nearest (GL 4.6 §8.14.2):  i = floor(u), then wrapped.
//   Linear  (GL 4.6 §8.14.2):  u' = u - 0.5,  i0 = floor(u'),  i1 = i0 + 1 (both wrapped),
//      frac = floor((u' - i0) * 256) / 256, at most 255/256 (u' - i0 can round up to 1 in
//      float when u' is a tiny negative number; exact arithmetic gives 255/256 there).
//
// The quantization of frac to kSubTexelBits = 8 bits is what GPUs do (the D3D11 functional
// spec requires at least 8 bits of sub-texel precision, and desktop GPUs use 8). It
// truncates: a coordinate between two quantization steps gets the lower step's weight. The
// bilinear result is GL's (GL 4.6 §8.14.2), summed in this order:
//   (1-a)(1-b)·T(i0,j0) + a(1-b)·T(i1,j0) + (1-a)b·T(i0,j1) + ab·T(i1,j1)
// Weights are multiples of 2^-16 and so exact in float: PCF results are exact fractions.
//
// Wrapping is applied to the integer texel coordinates (GL 4.6 table 8.20):
//   Repeat          fmod(i, size)                               (always non-negative)
//   MirroredRepeat  (size-1) - mirror(fmod(i, 2·size) - size), mirror(a) = a >= 0 ? a : -(1+a)
//   ClampToEdge     clamp(i, 0, size-1)
//   ClampToBorder   clamp(i, -1, size); a texel outside the image reads the border colour,
//                   converted to the texture's format (GL 4.6 §8.14.2: clamped to [0,1] for
//                   RGBA8, (r,0,0,1) for R32F, r as the depth for Depth32F).
// ---------------------------------------------------------------------------------------
inline constexpr int kSubTexelBits = 8;

// Step 0 and the linear footprint along one axis, before wrapping: i0 (i1 = i0 + 1) and
// the quantized weight of i1. Exposed so the rule can be tested on its own.
struct LinearFootprint {
  int i0 = 0;
  float frac = 0.0f;
};
LinearFootprint linear_footprint(float coord, int size);
// Step 0 and the nearest texel along one axis, before wrapping.
int nearest_texel(float coord, int size);
// A texel coordinate after the wrap mode (may be -1 or size for ClampToBorder).
int wrap_texel(int i, int size, Wrap wrap);

// GLSL texture(sampler2D, P) at level 0 (see Sampler): filtered RGBA.
glm::vec4 texture(const Texture2D& tex, const Sampler& s, glm::vec2 uv);

// GLSL texture(sampler2DShadow, P): P.z is the reference D_ref. Each of the 1 (Nearest) or
// 4 (Linear) texels selected above gives 1 when `D_ref compare_func D_t` holds and 0
// otherwise (GL 4.6 §8.23.1, table 8.21), and the 0/1 results are weighted bilinearly with
// the quantized weights: hardware 2x2 percentage-closer filtering. Results are in [0, 1].
//
// For Depth32F textures D_ref and D_t are clamped to [0, 1]. GL 4.6 §8.23.1 clamps only
// fixed-point depth formats and leaves float depth unclamped; Penumbra clamps Depth32F too,
// so a shadow map behaves like the DEPTH_COMPONENT24 textures the shadow algorithms were
// written for (a receiver beyond the far plane, ref > 1, compares as ref = 1). Other
// formats compare their first channel unclamped. A NaN reference counts as 0.
float texture_compare(const Texture2D& tex, const Sampler& s, glm::vec3 uv_ref);

// GLSL texture(samplerCube, P). The face and (s, t) come from cube_face_coord. Seamless
// cube filtering (GL 4.6 §8.13.1) is NOT done: a linear footprint never crosses onto the
// neighbouring face. Instead each face is clamped to its edge; the sampler's wrap modes
// are ignored, as GL ignores them for seamless cube maps. Along face edges this differs
// from a seamless GPU by at most half a texel of blending.
glm::vec4 texture(const TextureCube& tex, const Sampler& s, glm::vec3 dir);
// GLSL texture(samplerCubeShadow, P): P.xyz is the direction, P.w the reference; the
// comparison and filtering as texture_compare above, per face as texture(samplerCube).
float texture_compare(const TextureCube& tex, const Sampler& s, glm::vec4 dir_ref);

// GLSL texelFetch(sampler2D, P, 0): the raw texel, no sampler. GL 4.6 §11.1.3.2 leaves an
// out-of-range P undefined; like robust image access (KHR_robustness) it returns
// (0, 0, 0, 0) here, so a bad index never reads outside the texture.
glm::vec4 texel_fetch(const Texture2D& tex, glm::ivec2 p);

// GLSL textureSize(sampler2D, 0).
glm::ivec2 texture_size(const Texture2D& tex);

}  // namespace penumbra
