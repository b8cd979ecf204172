// Texture lookups: the pinned texel-selection rule, wrap modes, bilinear filtering and PCF.
#include "pipeline/sampler.h"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>

namespace penumbra {

namespace {

// 2^24: beyond it a float has no fractional bits, and it keeps i0 + 1 and 2·size
// arithmetic far from int overflow.
constexpr float kCoordLimit = 16777216.0f;
constexpr float kSubTexelScale = static_cast<float>(1 << kSubTexelBits);
constexpr float kInvSubTexelScale = 1.0f / kSubTexelScale;
constexpr float kMaxFrac = (kSubTexelScale - 1.0f) * kInvSubTexelScale;

// Step 0 of the rule in sampler.h: coord * size with NaN -> 0 and a clamp that also takes
// +-Inf (NaN is handled first because a clamp does not remove it).
inline float scaled_coord(float coord, int size) {
  if (std::isnan(coord)) coord = 0.0f;
  const float u = coord * static_cast<float>(size);
  return std::clamp(u, -kCoordLimit, kCoordLimit);
}

// fmod(a, b) of GL 4.6 table 8.20: a - b·floor(a/b), non-negative for b > 0.
inline int positive_mod(int a, int b) {
  const int r = a % b;
  return r < 0 ? r + b : r;
}

// The border colour as a texel of tex's format (GL 4.6 §8.14.2: border values are clamped
// to the representable range of the format, depth takes the first component). NaN in the
// sampler's colour reads as 0, so a border never injects NaN (contract 3).
glm::vec4 border_texel(const Texture2D& tex, glm::vec4 b) {
  for (int k = 0; k < 4; ++k)
    if (std::isnan(b[k])) b[k] = 0.0f;
  switch (tex.format()) {
    case TextureFormat::RGBA8: return glm::clamp(b, glm::vec4(0.0f), glm::vec4(1.0f));
    case TextureFormat::RGBA32F: return b;
    case TextureFormat::R32F:
    case TextureFormat::Depth32F: return glm::vec4(b.x, 0.0f, 0.0f, 1.0f);
  }
  return b;
}

// The texel at wrapped coordinates; only ClampToBorder produces coordinates outside.
inline glm::vec4 texel_or_border(const Texture2D& tex, const Sampler& s, int i, int j) {
  if (i < 0 || j < 0 || i >= tex.width() || j >= tex.height()) return border_texel(tex, s.border_color);
  return tex.fetch(i, j);
}

// The 1 or 4 texels of a lookup and their weights, shared by texture and texture_compare
// so both select exactly the same footprint.
struct Footprint {
  int count = 1;
  int x[4] = {0, 0, 0, 0};
  int y[4] = {0, 0, 0, 0};
  float w[4] = {1.0f, 0.0f, 0.0f, 0.0f};
};

Footprint footprint(const Texture2D& tex, const Sampler& s, glm::vec2 uv) {
  Footprint f;
  const int w = tex.width(), h = tex.height();
  if (s.mag_filter == Filter::Nearest) {
    f.x[0] = wrap_texel(nearest_texel(uv.x, w), w, s.wrap_s);
    f.y[0] = wrap_texel(nearest_texel(uv.y, h), h, s.wrap_t);
    return f;
  }
  const LinearFootprint fs = linear_footprint(uv.x, w);
  const LinearFootprint ft = linear_footprint(uv.y, h);
  const int i0 = wrap_texel(fs.i0, w, s.wrap_s), i1 = wrap_texel(fs.i0 + 1, w, s.wrap_s);
  const int j0 = wrap_texel(ft.i0, h, s.wrap_t), j1 = wrap_texel(ft.i0 + 1, h, s.wrap_t);
  const float a = fs.frac, b = ft.frac;
  f.count = 4;
  // Order (i0,j0), (i1,j0), (i0,j1), (i1,j1), as the sum in sampler.h.
  f.x[0] = i0; f.y[0] = j0; f.w[0] = (1.0f - a) * (1.0f - b);
  f.x[1] = i1; f.y[1] = j0; f.w[1] = a * (1.0f - b);
  f.x[2] = i0; f.y[2] = j1; f.w[2] = (1.0f - a) * b;
  f.x[3] = i1; f.y[3] = j1; f.w[3] = a * b;
  return f;
}

// `ref FUNC texel`, GL 4.6 table 8.21 (the reference is on the left, as for the depth
// test's incoming fragment).
inline bool compare_ref(CompareFunc func, float ref, float texel) {
  switch (func) {
    case CompareFunc::Never: return false;
    case CompareFunc::Less: return ref < texel;
    case CompareFunc::Equal: return ref == texel;
    case CompareFunc::LEqual: return ref <= texel;
    case CompareFunc::Greater: return ref > texel;
    case CompareFunc::NotEqual: return ref != texel;
    case CompareFunc::GEqual: return ref >= texel;
    case CompareFunc::Always: return true;
  }
  return false;
}

inline float clamp01(float v) { return v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f; }

}  // namespace

LinearFootprint linear_footprint(float coord, int size) {
  const float u = scaled_coord(coord, size) - 0.5f;
  const float fl = std::floor(u);
  LinearFootprint f;
  f.i0 = static_cast<int>(fl);
  // u - fl lies in [0, 1] and the products by 2^±8 are exact, so the floor truncates to 8
  // fractional bits. The subtraction can round up to exactly 1 when u is a tiny negative
  // number (fl = -1); exact truncation would give 255/256 there, so clamp to it and keep
  // frac < 1 as the rule promises.
  f.frac = std::min(std::floor((u - fl) * kSubTexelScale) * kInvSubTexelScale, kMaxFrac);
  return f;
}

int nearest_texel(float coord, int size) {
  return static_cast<int>(std::floor(scaled_coord(coord, size)));
}

int wrap_texel(int i, int size, Wrap wrap) {
  switch (wrap) {
    case Wrap::Repeat: return positive_mod(i, size);
    case Wrap::MirroredRepeat: {
      const int a = positive_mod(i, 2 * size) - size;
      const int mirrored = a >= 0 ? a : -(1 + a);
      return (size - 1) - mirrored;
    }
    case Wrap::ClampToEdge: return std::clamp(i, 0, size - 1);
    case Wrap::ClampToBorder: return std::clamp(i, -1, size);
  }
  return 0;
}

glm::vec4 texture(const Texture2D& tex, const Sampler& s, glm::vec2 uv) {
  const Footprint f = footprint(tex, s, uv);
  if (f.count == 1) return texel_or_border(tex, s, f.x[0], f.y[0]);
  glm::vec4 sum = texel_or_border(tex, s, f.x[0], f.y[0]) * f.w[0];
  for (int k = 1; k < 4; ++k) sum += texel_or_border(tex, s, f.x[k], f.y[k]) * f.w[k];
  return sum;
}

float texture_compare(const Texture2D& tex, const Sampler& s, glm::vec3 uv_ref) {
  const bool depth = is_depth(tex.format());
  float ref = std::isnan(uv_ref.z) ? 0.0f : uv_ref.z;
  if (depth) ref = clamp01(ref);
  const Footprint f = footprint(tex, s, glm::vec2(uv_ref));
  float sum = 0.0f;
  for (int k = 0; k < f.count; ++k) {
    const float dt = texel_or_border(tex, s, f.x[k], f.y[k]).x;
    if (compare_ref(s.compare_func, ref, depth ? clamp01(dt) : dt)) sum += f.w[k];
  }
  return sum;
}

namespace {

// Per-face sampler of a cube lookup: clamp to edge on the face (see sampler.h).
inline Sampler face_sampler(const Sampler& s) {
  Sampler fs = s;
  fs.wrap_s = Wrap::ClampToEdge;
  fs.wrap_t = Wrap::ClampToEdge;
  return fs;
}

}  // namespace

glm::vec4 texture(const TextureCube& tex, const Sampler& s, glm::vec3 dir) {
  const CubeCoord c = cube_face_coord(dir);
  return texture(tex.face(c.face), face_sampler(s), c.st);
}

float texture_compare(const TextureCube& tex, const Sampler& s, glm::vec4 dir_ref) {
  const CubeCoord c = cube_face_coord(glm::vec3(dir_ref));
  return texture_compare(tex.face(c.face), face_sampler(s), glm::vec3(c.st, dir_ref.w));
}

glm::vec4 texel_fetch(const Texture2D& tex, glm::ivec2 p) {
  if (p.x < 0 || p.y < 0 || p.x >= tex.width() || p.y >= tex.height()) return glm::vec4(0.0f);
  return tex.fetch(p.x, p.y);
}

glm::ivec2 texture_size(const Texture2D& tex) { return glm::ivec2(tex.width(), tex.height()); }

}  // namespace penumbra
