// Texture images: 2D textures (colour and depth) and cube maps, plus the GL cube-map face rule.
// Storage only; filtering and wrapping live in pipeline/sampler.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "pipeline/framebuffer.h"

namespace penumbra {

// Internal formats (GL 4.6 table 8.12 / 8.13 names: GL_R32F, GL_RGBA32F, GL_RGBA8,
// GL_DEPTH_COMPONENT32F).
enum class TextureFormat : std::uint8_t { R32F, RGBA32F, RGBA8, Depth32F };

const char* to_string(TextureFormat f);
// 1 for R32F and Depth32F, 4 for RGBA32F and RGBA8.
int channel_count(TextureFormat f);
bool is_depth(TextureFormat f);

// A single-level 2D texture image. Row 0 is t = 0 (GL 4.6 §8.5: the first row of an image
// is the bottom one), which is also how Framebuffer stores rows, so a render target copies
// into a texture without a flip.
//
// Every format is stored as a contiguous float array with channel_count() floats per texel,
// so a sampler reads texels without any per-format decode. RGBA8 texels are stored as the
// exact unorm values k/255 (set() quantizes, GL 4.6 §2.3.5.1), so they sample exactly like
// an 8-bit texture. Stored values are never NaN or Inf (contract 3): set() replaces NaN
// with 0 and +-Inf with +-FLT_MAX in the float formats.
class Texture2D {
 public:
  // Throws std::invalid_argument naming the size when width or height is outside 1..16384.
  // Texels start at zero (depth 0 for Depth32F).
  Texture2D(TextureFormat format, int width, int height);

  TextureFormat format() const { return format_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }

  // The raw texel, no filtering. RGBA8 comes back as unorm floats; single-channel formats
  // return (v, 0, 0, 1) as GL's texture swizzle does for R and depth (GL 4.6 table 15.1).
  // x and y must be inside the image (use texel_fetch for a bounds-checked read).
  glm::vec4 fetch(int x, int y) const {
    const float* p = data_.data() + index(x, y) * static_cast<std::size_t>(channels_);
    return channels_ == 1 ? glm::vec4(p[0], 0.0f, 0.0f, 1.0f) : glm::vec4(p[0], p[1], p[2], p[3]);
  }
  // Stores v after the format's conversion (only v.x for single-channel formats).
  void set(int x, int y, glm::vec4 v);

  // Contiguous texels, row-major, row 0 at the bottom, channels() floats per texel.
  const float* data() const { return data_.data(); }
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
  }

  // A Depth32F copy of the framebuffer's depth buffer (the shadow-map "render to depth
  // texture" step). Throws std::invalid_argument when the framebuffer has no depth buffer.
  static Texture2D from_depth(const Framebuffer& fb);
  // The same into this texture, reusing its storage when the size already matches (a shadow
  // map re-rendered every frame allocates once). With `par` (Pipeline::copy_depth passes
  // one) bands of rows are copied on the pipeline's threads: the same bytes.
  void copy_depth(const Framebuffer& fb, const ParallelFor* par = nullptr);
  // Exchanges this Depth32F texture's texels with fb's depth buffer of the same size: O(1),
  // render to texture without a copy (the shadow map swaps its storage in, draws, swaps it
  // back). Throws std::invalid_argument for another format or size, or no depth buffer.
  void swap_depth(Framebuffer& fb);
  // A copy of a colour target in the matching format (RGBA8, RGBA32F or R32F).
  static Texture2D from_color(const ColorTarget& target);
  // The same into this texture, reusing its storage when format and size already match (a
  // visibility buffer read back every frame allocates once); `par` as for copy_depth.
  void copy_color(const ColorTarget& target, const ParallelFor* par = nullptr);

 private:
  TextureFormat format_;
  int width_;
  int height_;
  int channels_;
  std::vector<float> data_;
};

// Cube-map faces in GL order: GL_TEXTURE_CUBE_MAP_POSITIVE_X + i (GL 4.6 table 8.19).
enum class CubeFace : int { PositiveX = 0, NegativeX, PositiveY, NegativeY, PositiveZ, NegativeZ };

// Six square faces of one size and one format.
class TextureCube {
 public:
  // Six zeroed faces of size x size. Throws std::invalid_argument for a bad size.
  TextureCube(TextureFormat format, int size);
  // Takes six faces in GL order; throws std::invalid_argument unless there are exactly six,
  // all square, of one size and one format (GL 4.6 §8.17 cube completeness).
  explicit TextureCube(std::vector<Texture2D> faces);

  TextureFormat format() const { return faces_[0].format(); }
  int size() const { return faces_[0].width(); }
  // Throws std::out_of_range for i outside 0..5.
  const Texture2D& face(int i) const;
  Texture2D& face(int i);
  const Texture2D& face(CubeFace f) const { return face(static_cast<int>(f)); }
  Texture2D& face(CubeFace f) { return face(static_cast<int>(f)); }

 private:
  std::vector<Texture2D> faces_;
};

struct CubeCoord {
  int face = 0;           // 0..5, GL order (+X, -X, +Y, -Y, +Z, -Z)
  glm::vec2 st{0.5f};     // face coordinates in [0, 1], t = 0 is the face's row 0
};

// GL 4.6 §8.13 cube-map face selection: the major axis picks the face and table 8.19 gives
// (sc, tc, ma); s = (sc/|ma| + 1)/2, t = (tc/|ma| + 1)/2 (eq. 8.8).
// Ties in magnitude (which GL leaves to the implementation) go to X, then Y, then Z, so a
// direction on a cube edge or corner always lands on the same face.
// Never produces NaN: NaN components count as 0, infinite ones as +-FLT_MAX, and the zero
// direction (which has no major axis) returns the centre of +X.
CubeCoord cube_face_coord(glm::vec3 dir);

}  // namespace penumbra
