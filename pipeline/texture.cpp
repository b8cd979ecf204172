// Texture storage, format conversion and the cube-map face rule.
#include "pipeline/texture.h"

#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <utility>

namespace penumbra {

const char* to_string(TextureFormat f) {
  switch (f) {
    case TextureFormat::R32F: return "R32F";
    case TextureFormat::RGBA32F: return "RGBA32F";
    case TextureFormat::RGBA8: return "RGBA8";
    case TextureFormat::Depth32F: return "Depth32F";
  }
  return "?";
}

int channel_count(TextureFormat f) {
  return (f == TextureFormat::R32F || f == TextureFormat::Depth32F) ? 1 : 4;
}

bool is_depth(TextureFormat f) { return f == TextureFormat::Depth32F; }

namespace {

// Same scale as ColorTarget::load, so a texture made from an RGBA8 target fetches exactly
// the values the target loads.
constexpr float kInv255 = 1.0f / 255.0f;

// Float -> unorm8 -> float with the framebuffer's conversion (to_unorm8, GL 4.6 §2.3.5.1),
// so an RGBA8 texture holds exactly what an RGBA8 render target would.
inline float quantize_unorm8(float f) { return static_cast<float>(to_unorm8(f)) * kInv255; }

// Contract 3, the framebuffer's rule (sanitize_float): NaN becomes 0, +-Inf becomes +-FLT_MAX.
inline float sanitize(float f) {
  bool changed = false;
  return sanitize_float(f, changed);
}

void check_size(int width, int height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw std::invalid_argument("texture size " + std::to_string(width) + "x" + std::to_string(height) +
                                " is outside 1..16384");
}

TextureFormat texture_format_of(ColorFormat f) {
  switch (f) {
    case ColorFormat::RGBA8: return TextureFormat::RGBA8;
    case ColorFormat::RGBA32F: return TextureFormat::RGBA32F;
    case ColorFormat::R32F: return TextureFormat::R32F;
  }
  throw std::invalid_argument("unknown colour format");
}

// Runs f(y0, y1) over bands of 64 rows [y0, y1) covering [0, height): on `par` when given and
// there is more than one band, else in order. The bands are disjoint, so any order and any
// thread write the same bytes. (A 2048-wide depth map: 512 KiB per band, 32 bands.)
void for_row_bands(std::size_t height, const ParallelFor* par, const std::function<void(std::size_t, std::size_t)>& f) {
  constexpr std::size_t kBandRows = 64;
  const std::size_t bands = (height + kBandRows - 1) / kBandRows;
  const auto band = [&](std::size_t b) { f(b * kBandRows, std::min(height, (b + 1) * kBandRows)); };
  if (par && bands > 1) (*par)(bands, band);
  else for (std::size_t b = 0; b < bands; ++b) band(b);
}

}  // namespace

Texture2D::Texture2D(TextureFormat format, int width, int height)
    : format_(format), width_(width), height_(height), channels_(channel_count(format)) {
  check_size(width, height);
  data_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                   static_cast<std::size_t>(channels_),
               0.0f);
}

void Texture2D::set(int x, int y, glm::vec4 v) {
  float* p = data_.data() + index(x, y) * static_cast<std::size_t>(channels_);
  switch (format_) {
    case TextureFormat::RGBA8:
      for (int k = 0; k < 4; ++k) p[k] = quantize_unorm8(v[k]);
      break;
    case TextureFormat::RGBA32F:
      for (int k = 0; k < 4; ++k) p[k] = sanitize(v[k]);
      break;
    case TextureFormat::R32F:
    case TextureFormat::Depth32F:
      // Depth is stored unclamped, exactly as the depth buffer holds it; comparisons clamp
      // (see texture_compare in pipeline/sampler.h).
      p[0] = sanitize(v.x);
      break;
  }
}

Texture2D Texture2D::from_depth(const Framebuffer& fb) {
  Texture2D tex(TextureFormat::Depth32F, 1, 1);
  tex.copy_depth(fb);
  return tex;
}

void Texture2D::copy_depth(const Framebuffer& fb, const ParallelFor* par) {
  if (!fb.has_depth())
    throw std::invalid_argument("Texture2D::from_depth: the " + std::to_string(fb.width()) + "x" +
                                std::to_string(fb.height()) + " framebuffer has no depth buffer");
  if (format_ != TextureFormat::Depth32F || width_ != fb.width() || height_ != fb.height())
    *this = Texture2D(TextureFormat::Depth32F, fb.width(), fb.height());
  // Same row order (row 0 = bottom) on both sides, so this is a straight copy. The depth
  // buffer is finite and in [0, 1] by contract 3 (clears clamp, fragments pass
  // finalize_depth), so no texel needs sanitizing; Debug builds check that nobody broke it.
  const std::vector<float>& src = fb.depth_data();
  const std::size_t W = static_cast<std::size_t>(width_);
  for_row_bands(static_cast<std::size_t>(height_), par, [&](std::size_t y0, std::size_t y1) {
    std::memcpy(data_.data() + y0 * W, src.data() + y0 * W, (y1 - y0) * W * sizeof(float));
  });
#ifndef NDEBUG
  for (const float d : src) assert(std::isfinite(d) && "contract 3: the depth buffer holds no NaN or Inf");
#endif
}

void Texture2D::swap_depth(Framebuffer& fb) {
  if (!fb.has_depth() || format_ != TextureFormat::Depth32F || width_ != fb.width() || height_ != fb.height())
    throw std::invalid_argument("Texture2D::swap_depth: a " + std::to_string(width_) + "x" + std::to_string(height_) + " " +
                                to_string(format_) + " texture cannot swap with the " + std::to_string(fb.width()) + "x" +
                                std::to_string(fb.height()) + (fb.has_depth() ? "" : " depth-less") + " framebuffer's depth");
  data_.swap(fb.depth_data());
#ifndef NDEBUG
  for (const float d : data_) assert(std::isfinite(d) && "contract 3: the depth buffer holds no NaN or Inf");
#endif
}

Texture2D Texture2D::from_color(const ColorTarget& target) {
  Texture2D tex(texture_format_of(target.format()), target.width(), target.height());
  tex.copy_color(target);
  return tex;
}

void Texture2D::copy_color(const ColorTarget& target, const ParallelFor* par) {
  const TextureFormat f = texture_format_of(target.format());
  if (format_ != f || width_ != target.width() || height_ != target.height())
    *this = Texture2D(f, target.width(), target.height());
  // RGBA8 is widened to [0, 1] floats; float targets are finite by contract 3, sanitized anyway
  // so a texture never carries NaN into a sampler.
  const std::size_t row = static_cast<std::size_t>(width_) * static_cast<std::size_t>(channels_);
  for_row_bands(static_cast<std::size_t>(height_), par, [&](std::size_t y0, std::size_t y1) {
    const std::size_t i0 = y0 * row, i1 = y1 * row;
    if (target.format() == ColorFormat::RGBA8) {
      const std::uint8_t* src = target.rgba8().data();
      for (std::size_t i = i0; i < i1; ++i) data_[i] = static_cast<float>(src[i]) * kInv255;
    } else {
      const float* src = target.floats().data();
      for (std::size_t i = i0; i < i1; ++i) data_[i] = sanitize(src[i]);
    }
  });
}

TextureCube::TextureCube(TextureFormat format, int size) {
  check_size(size, size);
  faces_.reserve(6);
  for (int i = 0; i < 6; ++i) faces_.emplace_back(format, size, size);
}

TextureCube::TextureCube(std::vector<Texture2D> faces) : faces_(std::move(faces)) {
  if (faces_.size() != 6)
    throw std::invalid_argument("TextureCube needs 6 faces, got " + std::to_string(faces_.size()));
  const Texture2D& f0 = faces_[0];
  for (std::size_t i = 0; i < 6; ++i) {
    const Texture2D& f = faces_[i];
    if (f.width() != f.height() || f.width() != f0.width() || f.format() != f0.format())
      throw std::invalid_argument("TextureCube face " + std::to_string(i) + " is " + to_string(f.format()) + " " +
                                  std::to_string(f.width()) + "x" + std::to_string(f.height()) +
                                  ", but every face must be square " + to_string(f0.format()) + " " +
                                  std::to_string(f0.width()) + "x" + std::to_string(f0.width()));
  }
}

const Texture2D& TextureCube::face(int i) const {
  if (i < 0 || i >= 6) throw std::out_of_range("TextureCube has no face " + std::to_string(i));
  return faces_[static_cast<std::size_t>(i)];
}

Texture2D& TextureCube::face(int i) {
  if (i < 0 || i >= 6) throw std::out_of_range("TextureCube has no face " + std::to_string(i));
  return faces_[static_cast<std::size_t>(i)];
}

CubeCoord cube_face_coord(glm::vec3 dir) {
  for (int k = 0; k < 3; ++k) {
    if (std::isnan(dir[k])) dir[k] = 0.0f;
    else if (std::isinf(dir[k])) dir[k] = dir[k] > 0.0f ? FLT_MAX : -FLT_MAX;
  }
  const float ax = std::fabs(dir.x), ay = std::fabs(dir.y), az = std::fabs(dir.z);
  CubeCoord c;
  float sc = 0.0f, tc = 0.0f, ma = 0.0f;
  // GL 4.6 table 8.19 (face, sc, tc, ma).
  if (ax >= ay && ax >= az) {
    ma = ax;
    if (dir.x >= 0.0f) { c.face = 0; sc = -dir.z; tc = -dir.y; }
    else               { c.face = 1; sc = dir.z;  tc = -dir.y; }
  } else if (ay >= az) {
    ma = ay;
    if (dir.y >= 0.0f) { c.face = 2; sc = dir.x; tc = dir.z; }
    else               { c.face = 3; sc = dir.x; tc = -dir.z; }
  } else {
    ma = az;
    if (dir.z >= 0.0f) { c.face = 4; sc = dir.x;  tc = -dir.y; }
    else               { c.face = 5; sc = -dir.x; tc = -dir.y; }
  }
  if (!(ma > 0.0f)) return CubeCoord{};  // zero vector: no major axis, +X centre
  // |sc| <= ma and |tc| <= ma, and IEEE division is correctly rounded, so the quotients are
  // already within [-1, 1]; the result is exactly within [0, 1].
  c.st = glm::vec2(0.5f * (sc / ma + 1.0f), 0.5f * (tc / ma + 1.0f));
  return c;
}

}  // namespace penumbra
