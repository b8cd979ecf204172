// A min/max pyramid of a depth texture (levels from 2x2 texels up): a conservative range of
// the depths of any texel rectangle in at most kSpan x kSpan reads, so PCSS can prove that a
// whole filter footprint is lit or blocked without running the filter (shaders/pcss_shaders.h).
//
// Ranges are of clamp(d, 0, 1), the value the shadow compare reads (shadow_map_shaders.h). min and
// max are exact operations (no rounding) and Depth32F texels are never NaN (texture.h), so a
// node's range is exactly the range of its texels, and the build is deterministic whatever
// the order. A query answered from nodes covers a superset of the rectangle: its min is <= the
// rectangle's min and its max >= the rectangle's max, which keeps every decision made from it
// exact (it may only decide less often). Rectangles of at most kSpan texels per axis are read
// from the map itself, so their range is exact.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "pipeline/texture.h"

namespace penumbra::shaders {

// Range of clamp(d, 0, 1) over a set of texels; empty when min > max.
struct DepthRange {
  float min = 1.0f, max = 0.0f;
  void add(float d) {
    min = std::min(min, d);
    max = std::max(max, d);
  }
  void add(const DepthRange& r) {
    min = std::min(min, r.min);
    max = std::max(max, r.max);
  }
};

class DepthRangePyramid {
 public:
  // Rectangles up to kSpan texels per axis are read texel by texel; larger ones from at most
  // kSpan x kSpan nodes of the finest level where they span that few.
  static constexpr int kSpan = 4;

  // Level l >= 1 has ceil(W / 2^l) x ceil(H / 2^l) nodes; node (x, y) covers texels
  // [x 2^l, (x+1) 2^l - 1] x [y 2^l, (y+1) 2^l - 1] clipped to the map. The last level is 1x1.
  static std::size_t node_count(int width, int height) {
    std::size_t n = 0;
    for (int w = width, h = height; w > 1 || h > 1;) {
      w = (w + 1) / 2;
      h = (h + 1) / 2;
      n += static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    }
    return n;
  }
  static std::size_t bytes_for(int width, int height) { return node_count(width, height) * sizeof(DepthRange); }

  // Rebuilds every level from `map` (one channel, as Depth32F and R32F are), reusing storage
  // when the size is unchanged. Sequential: each texel is read once and each node of
  // the levels above (a third as many) once more.
  void build(const Texture2D& map) {
    width_ = map.width();
    height_ = map.height();
    levels_.clear();
    nodes_.resize(node_count(width_, height_));
    std::size_t offset = 0;
    int pw = width_, ph = height_;
    for (int level = 1; pw > 1 || ph > 1; ++level) {
      const Level l{(pw + 1) / 2, (ph + 1) / 2, offset};
      DepthRange* out = nodes_.data() + offset;
      if (level == 1) {
        const float* t = map.data();
        for (int y = 0; y < l.h; ++y) {
          const float* r0 = t + map.index(0, 2 * y);
          const float* r1 = 2 * y + 1 < ph ? t + map.index(0, 2 * y + 1) : r0;
          DepthRange* o = out + static_cast<std::size_t>(y) * static_cast<std::size_t>(l.w);
          const int pairs = pw / 2;   // full 2-texel columns; an odd width leaves one
          for (int x = 0; x < pairs; ++x) {
            const float a = clamp01(r0[2 * x]), b = clamp01(r0[2 * x + 1]);
            const float c = clamp01(r1[2 * x]), d = clamp01(r1[2 * x + 1]);
            o[x].min = std::min(std::min(a, b), std::min(c, d));
            o[x].max = std::max(std::max(a, b), std::max(c, d));
          }
          if (pairs < l.w) {
            const float a = clamp01(r0[pw - 1]), c = clamp01(r1[pw - 1]);
            o[pairs].min = std::min(a, c);
            o[pairs].max = std::max(a, c);
          }
        }
      } else {
        const Level& p = levels_.back();
        const DepthRange* in = nodes_.data() + p.offset;
        for (int y = 0; y < l.h; ++y) {
          const DepthRange* r0 = in + static_cast<std::size_t>(2 * y) * static_cast<std::size_t>(p.w);
          const DepthRange* r1 = 2 * y + 1 < p.h ? r0 + p.w : r0;
          for (int x = 0; x < l.w; ++x) {
            const int x1 = std::min(2 * x + 1, p.w - 1);
            DepthRange r = r0[2 * x];
            r.add(r0[x1]);
            r.add(r1[2 * x]);
            r.add(r1[x1]);
            out[static_cast<std::size_t>(y) * static_cast<std::size_t>(l.w) + static_cast<std::size_t>(x)] = r;
          }
        }
      }
      levels_.push_back(l);
      offset += static_cast<std::size_t>(l.w) * static_cast<std::size_t>(l.h);
      pw = l.w;
      ph = l.h;
    }
  }

  // Size of the map it was last built from (0 x 0 before the first build).
  int width() const { return width_; }
  int height() const { return height_; }
  bool built_for(const Texture2D& map) const { return width_ == map.width() && height_ == map.height(); }
  int levels() const { return static_cast<int>(levels_.size()); }
  int level_width(int level) const { return levels_[static_cast<std::size_t>(level - 1)].w; }
  int level_height(int level) const { return levels_[static_cast<std::size_t>(level - 1)].h; }
  const DepthRange& node(int level, int x, int y) const {
    const Level& l = levels_[static_cast<std::size_t>(level - 1)];
    return nodes_[l.offset + static_cast<std::size_t>(y) * static_cast<std::size_t>(l.w) + static_cast<std::size_t>(x)];
  }

  // The exact range of the texels [x0, x1] x [y0, y1] of `map` (inside it, x0 <= x1, y0 <= y1).
  static DepthRange texel_range(const Texture2D& map, int x0, int y0, int x1, int y1) {
    DepthRange r;
    for (int y = y0; y <= y1; ++y) {
      const float* row = map.data() + map.index(0, y);
      for (int x = x0; x <= x1; ++x) r.add(clamp01(row[x]));
    }
    return r;
  }

  // A range containing the range of the texels [x0, x1] x [y0, y1] (inside the map, non-empty)
  // of `map`, which must be the map this pyramid was built from: exact up to kSpan texels
  // per axis, otherwise the range of the level-l nodes the rectangle touches, for the finest
  // l where that is at most kSpan per axis (the top level's single node always is).
  DepthRange range(const Texture2D& map, int x0, int y0, int x1, int y1) const {
    if (x1 - x0 < kSpan && y1 - y0 < kSpan) return texel_range(map, x0, y0, x1, y1);
    for (int level = 1; level <= levels(); ++level) {
      const int nx0 = x0 >> level, nx1 = x1 >> level, ny0 = y0 >> level, ny1 = y1 >> level;
      if (nx1 - nx0 >= kSpan || ny1 - ny0 >= kSpan) continue;
      DepthRange r;
      for (int y = ny0; y <= ny1; ++y)
        for (int x = nx0; x <= nx1; ++x) r.add(node(level, x, y));
      return r;
    }
    return texel_range(map, x0, y0, x1, y1);   // not reached for the map it was built from
  }

 private:
  struct Level {
    int w = 0, h = 0;
    std::size_t offset = 0;
  };
  static float clamp01(float d) { return std::clamp(d, 0.0f, 1.0f); }

  int width_ = 0, height_ = 0;
  std::vector<Level> levels_;
  std::vector<DepthRange> nodes_;
};

}  // namespace penumbra::shaders
