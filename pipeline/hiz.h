// Hierarchical depth: per 8x8 block of the depth buffer its minimum and maximum,
// so a triangle whose depth range over a block lies wholly behind (or wholly in front of) it
// is decided for the whole block without per-fragment work, when that outcome changes nothing.
//
// Exactness (design contract 4): a block is skipped only when every covered fragment would
// provably get the skipped outcome and that outcome writes nothing; the statistics of the
// skipped fragments are counted exactly (coverage from the same edge tests), so images,
// buffers and counts are identical with PipelineOptions::hierarchical_depth on or off.
//
// The cache lives for one draw: every draw starts with all blocks unknown and computes a
// block's bounds from the depth buffer the first time a triangle meets it, and again after
// a rasterized block may have written depth. So clears, direct writes between draws and
// framebuffer resizes need no bookkeeping. A block lies inside one 32x32 sub-tile (32 is a
// multiple of 8), and a sub-tile is rasterized by one thread, so each entry has one owner.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "pipeline/framebuffer.h"
#include "pipeline/raster.h"
#include "pipeline/state.h"

namespace penumbra {

inline constexpr int kHizBlock = 8;

// What one draw lets the hierarchical test skip, per facing (index 1 = front facing).
struct HizPolicy {
  CompareFunc func = CompareFunc::Less;
  bool skip_fail[2] = {false, false};   // failing the depth test changes nothing
  bool skip_pass[2] = {false, false};   // passing it changes nothing
  bool shaded_on_pass = false;          // a passing fragment would run the fragment shader
  bool depth_write = false;             // rasterized blocks may change the depth buffer
  float clamp_lo = 0.0f, clamp_hi = 1.0f;   // finalize_depth's range
  bool any() const { return skip_fail[0] || skip_fail[1] || skip_pass[0] || skip_pass[1]; }
};

// The policy of a triangle draw with early tests. `color_writes`: some colour target can be
// written; `shader_outputs`: the fragment shader returns colour (so it runs on passing
// fragments). Returns a policy with any() false when nothing may be skipped: depth test off,
// a depth function other than Less / LEqual / Greater / GEqual (Never, Always, Equal and
// NotEqual are not decided by a range), or a stencil state under which the outcome is not
// known (stencil function other than Always) or writes (the op for it is not Keep).
inline HizPolicy make_hiz_policy(const DrawState& st, const Framebuffer& fb, bool color_writes, bool shader_outputs) {
  HizPolicy p;
  if (!st.depth.test || !fb.has_depth()) return p;
  const CompareFunc f = st.depth.func;
  if (f != CompareFunc::Less && f != CompareFunc::LEqual && f != CompareFunc::Greater && f != CompareFunc::GEqual) return p;
  // finalize_depth's clamp range, by the same expression.
  float lo = 0.0f, hi = 1.0f;
  if (st.raster.depth_clamp) {
    lo = std::max(0.0f, std::min(st.viewport.near, st.viewport.far));
    hi = std::min(1.0f, std::max(st.viewport.near, st.viewport.far));
  }
  if (!(lo <= hi)) return p;
  p.func = f;
  p.clamp_lo = lo;
  p.clamp_hi = hi;
  p.depth_write = st.depth.write;
  p.shaded_on_pass = shader_outputs;
  const bool stencil_on = st.stencil.test && fb.has_stencil();
  for (int front = 0; front < 2; ++front) {
    const StencilFaceState& s = front ? st.stencil.front : st.stencil.back;
    const bool fail_keeps = !stencil_on || s.write_mask == 0 || s.dpfail == StencilOp::Keep;
    const bool pass_keeps = !stencil_on || s.write_mask == 0 || s.dppass == StencilOp::Keep;
    const bool stencil_passes = !stencil_on || s.func == CompareFunc::Always;
    p.skip_fail[front] = stencil_passes && fail_keeps;
    p.skip_pass[front] = stencil_passes && pass_keeps && !st.depth.write && !color_writes;
  }
  return p;
}

// Conservative bounds [lo, hi] on the final depth (interpolate_depth, then finalize_depth)
// of every covered pixel centre of [x0, x1] x [y0, y1].
//
// Precision argument. A covered centre has exact barycentrics l_k = e_k / area2 >= 0 summing
// to 1, so the exact plane value T = sum l_k z_k lies in [min z_k, max z_k] and, the plane
// being linear, between its extremes at the rectangle's four corner centres (evaluated here
// in double from the exact integer edge values, each with an error below 2^-50 of the sum of
// its terms' magnitudes; 2^-48 is allowed). The rasterizer computes lin_k = float(e_k *
// inv_area2), three float products, and three float sums with the polygon offset: seven
// roundings of relative size 2^-24 on terms bounded by max|z_k| (sum l_k = 1) and |offset|,
// plus subnormal absolute errors below 2^-149 each; 2^-20 (max|z_k| + |offset|) + 2^-140
// covers them with room. finalize_depth's clamp is monotone, so it is applied to the bounds.
inline void triangle_depth_bounds(const TriangleSetup& s, int x0, int y0, int x1, int y1, const HizPolicy& p,
                                  double& lo, double& hi) {
  const double z[3] = {s.z[0], s.z[1], s.z[2]};
  const double w[3] = {s.inv_area2 * z[0], s.inv_area2 * z[1], s.inv_area2 * z[2]};
  double plo = HUGE_VAL, phi = -HUGE_VAL;
  const std::int64_t dx = static_cast<std::int64_t>(x1 - x0) * kSubPixelScale, dy = static_cast<std::int64_t>(y1 - y0) * kSubPixelScale;
  std::int64_t e00[3];
  for (int k = 0; k < 3; ++k) e00[k] = s.edge(k, centre_fixed(x0), centre_fixed(y0));
  for (int c = 0; c < 4; ++c) {
    double v = 0.0, m = 0.0;
    for (int k = 0; k < 3; ++k) {   // the corner's exact edge value, then e * (inv_area2 * z)
      const std::int64_t e = e00[k] + ((c & 1) ? s.a[k] * dx : 0) + ((c >> 1) ? s.b[k] * dy : 0);
      const double t = static_cast<double>(e) * w[k];
      v += t;
      m += std::abs(t);
    }
    const double err = m * 0x1p-48;
    plo = std::min(plo, v - err);
    phi = std::max(phi, v + err);
  }
  lo = std::max(plo, std::min({z[0], z[1], z[2]}));
  hi = std::min(phi, std::max({z[0], z[1], z[2]}));
  const double off = s.depth_offset;
  const double zmax = std::max({std::abs(z[0]), std::abs(z[1]), std::abs(z[2])});
  const double margin = (zmax + std::abs(off)) * 0x1p-20 + 0x1p-140;
  lo = std::clamp(lo + off - margin, static_cast<double>(p.clamp_lo), static_cast<double>(p.clamp_hi));
  hi = std::clamp(hi + off + margin, static_cast<double>(p.clamp_lo), static_cast<double>(p.clamp_hi));
}

enum class HizOutcome : std::uint8_t { Unknown, AllFail, AllPass };

// The depth test's outcome for every incoming depth in [zlo, zhi] against every stored depth
// in [dmin, dmax]. IEEE comparisons: -0 and +0 compare equal here as in compare().
inline HizOutcome hiz_outcome(CompareFunc f, double zlo, double zhi, double dmin, double dmax) {
  switch (f) {
    case CompareFunc::Less:      // passes iff z < d
      if (zlo >= dmax) return HizOutcome::AllFail;
      if (zhi < dmin) return HizOutcome::AllPass;
      break;
    case CompareFunc::LEqual:    // passes iff z <= d
      if (zlo > dmax) return HizOutcome::AllFail;
      if (zhi <= dmin) return HizOutcome::AllPass;
      break;
    case CompareFunc::Greater:   // passes iff z > d
      if (zhi <= dmin) return HizOutcome::AllFail;
      if (zlo > dmax) return HizOutcome::AllPass;
      break;
    case CompareFunc::GEqual:    // passes iff z >= d
      if (zhi < dmin) return HizOutcome::AllFail;
      if (zlo >= dmax) return HizOutcome::AllPass;
      break;
    default: break;
  }
  return HizOutcome::Unknown;
}

// Quads and fragments the rasterizer would produce for the triangle over [x0, x1] x [y0, y1]
// (quads aligned to even coordinates, lanes inside the rectangle and, unless `full`, passing
// the edge tests): the counts a skipped block must still report.
// Set bits of an 8-bit mask by table (baseline x86-64 has no popcnt instruction).
inline constexpr auto kQuadsOfPairs = [] {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) t[i] = static_cast<std::uint8_t>(std::popcount(i));
  return t;
}();

inline void count_coverage(const TriangleSetup& s, int x0, int y0, int x1, int y1, bool full, std::uint64_t& quads,
                           std::uint64_t& frags) {
  if (full) {
    quads += static_cast<std::uint64_t>((x1 >> 1) - (x0 >> 1) + 1) * static_cast<std::uint64_t>((y1 >> 1) - (y0 >> 1) + 1);
    frags += static_cast<std::uint64_t>(x1 - x0 + 1) * static_cast<std::uint64_t>(y1 - y0 + 1);
    return;
  }
  // One 8-bit coverage mask per row of the 8x8 block (bit = x - block x); a quad (even-aligned
  // 2x2) counts when any lane is set. Along a row, edge k covers x0 + i for E + i A >= 0 (E its
  // exact value at x0 with the top-left bias, A = a_k * 256): a half-line whose end is the
  // quotient -E / A. E and A are integers below 2^53 (exact doubles) and the division is
  // correctly rounded, so an integer quotient comes out exact, and a non-integer one is at
  // least 1 / |A| >= 2^-34 from an integer while its rounding error is below 16 * 2^-53 for the
  // quotients up to 16 that matter (larger ones are clamped): ceil / floor are exact.
  const int bxa = x0 & ~(kHizBlock - 1), bya = y0 & ~(kHizBlock - 1);
  const int n = x1 - x0 + 1;
  unsigned rows[kHizBlock] = {};
  std::int64_t er[3];
  for (int k = 0; k < 3; ++k) er[k] = s.edge(k, centre_fixed(x0), centre_fixed(y0)) + s.bias[k];
  for (int y = y0; y <= y1; ++y) {
    int lo = 0, hi = n - 1;
    for (int k = 0; k < 3; ++k) {
      const std::int64_t E = er[k], A = s.a[k] * kSubPixelScale;
      if (A == 0) {
        if (E < 0) hi = -1;
      } else if (A > 0) {
        if (E < 0) {   // ceil of a positive quotient, by truncation (no SSE4.1 roundsd on baseline x86-64)
          const double q = std::min(static_cast<double>(-E) / static_cast<double>(A), 16.0);
          const int c = static_cast<int>(q);
          lo = std::max(lo, c + (static_cast<double>(c) < q ? 1 : 0));
        }
      } else {
        if (E < 0) hi = -1;
        else hi = std::min(hi, static_cast<int>(std::min(static_cast<double>(E) / static_cast<double>(-A), 16.0)));
      }
      er[k] += s.b[k] * kSubPixelScale;
    }
    if (lo <= hi) {
      rows[y - bya] = ((1u << (hi - lo + 1)) - 1u) << (lo + x0 - bxa);
      frags += static_cast<std::uint64_t>(hi - lo + 1);
    }
  }
  for (int r = 0; r < kHizBlock; r += 2) {
    const unsigned q = rows[r] | rows[r + 1];
    quads += kQuadsOfPairs[(q | q >> 1) & 0x55u];
  }
}

// Per-block depth bounds of one framebuffer, valid for the current draw (see the top).
class HierarchicalDepth {
 public:
  // Starts a draw on fb: all blocks unknown.
  void begin_draw(const Framebuffer& fb) {
    const int bw = (fb.width() + kHizBlock - 1) / kHizBlock, bh = (fb.height() + kHizBlock - 1) / kHizBlock;
    if (bw != bw_ || bh != bh_ || ++epoch_ == 0) {
      bw_ = bw;
      bh_ = bh;
      blocks_.assign(static_cast<std::size_t>(bw) * bh, Block{});
      tx_ = (fb.width() + kGateTile - 1) / kGateTile;
      gates_.assign(static_cast<std::size_t>(tx_) * ((fb.height() + kGateTile - 1) / kGateTile), Gate{});
      epoch_ = 1;
    }
    depth_ = fb.has_depth() ? fb.depth_data().data() : nullptr;
    width_ = fb.width();
    height_ = fb.height();
  }

  // Decides the triangle over [x0, x1] x [y0, y1] (inside one block, covering some of it;
  // `full`: all of it). Returns true when the block was skipped, with its counts added to
  // `stats` as the rasterizer would have; false when it must be rasterized (and then marks
  // the block for recomputation if the draw writes depth).
  template <class Stats>
  bool skip(const TriangleSetup& s, int x0, int y0, int x1, int y1, bool full, const HizPolicy& p, Stats& stats) {
    const int face = s.front_facing ? 1 : 0;
    if (!depth_ || !(p.skip_fail[face] || p.skip_pass[face])) return false;
    // Gate: a tile where this draw's queries rarely skip stops asking (the query costs about
    // as much as rasterizing a small block). Per tile, in submission order: deterministic.
    Gate& g = gates_[static_cast<std::size_t>(y0 / kGateTile) * tx_ + static_cast<std::size_t>(x0 / kGateTile)];
    if (g.epoch != epoch_) g = Gate{epoch_, 0, 0};
    if (g.queries >= kGateQueries && g.skips * kGateRatio < g.queries) {
      if (p.depth_write) blocks_[static_cast<std::size_t>(y0 / kHizBlock) * bw_ + static_cast<std::size_t>(x0 / kHizBlock)].dirty = true;
      return false;
    }
    ++g.queries;
    Block& b = blocks_[static_cast<std::size_t>(y0 / kHizBlock) * bw_ + static_cast<std::size_t>(x0 / kHizBlock)];
    if (b.epoch != epoch_ || b.dirty) recompute(b, x0 / kHizBlock, y0 / kHizBlock);
    double zlo, zhi;
    triangle_depth_bounds(s, x0, y0, x1, y1, p, zlo, zhi);
    const HizOutcome o = hiz_outcome(p.func, zlo, zhi, b.min, b.max);
    const bool skip = (o == HizOutcome::AllFail && p.skip_fail[face]) || (o == HizOutcome::AllPass && p.skip_pass[face]);
    if (!skip) {
      if (p.depth_write) b.dirty = true;
      return false;
    }
    ++g.skips;
    std::uint64_t quads = 0, frags = 0;
    count_coverage(s, x0, y0, x1, y1, full, quads, frags);
    stats.quads += quads;
    stats.fragments += frags;
    if (o == HizOutcome::AllFail) {
      stats.depth_failed += frags;
      ++stats.blocks_depth_rejected;
    } else {
      stats.fragments_passed += frags;
      if (p.shaded_on_pass) stats.fragments_shaded += frags;
      ++stats.blocks_depth_passed;
    }
    return true;
  }

 private:
  struct Block {
    float min = 0.0f, max = 0.0f;
    std::uint32_t epoch = 0;
    bool dirty = false;
  };

  void recompute(Block& b, int bx, int by) {
    const int xa = bx * kHizBlock, ya = by * kHizBlock;
    const int nx = std::min(kHizBlock, width_ - xa), ny = std::min(kHizBlock, height_ - ya);
    const float* p = depth_ + static_cast<std::size_t>(ya) * width_ + xa;
    float mn = p[0], mx = p[0];
#if defined(__SSE2__)
    if (nx == kHizBlock) {   // whole rows of 8: two lanes of 4 (no NaN in the buffer, contract 3)
      __m128 lo0 = _mm_loadu_ps(p), lo1 = _mm_loadu_ps(p + 4), hi0 = lo0, hi1 = lo1;
      for (int y = 1; y < ny; ++y) {
        const float* row = p + static_cast<std::size_t>(y) * width_;
        const __m128 r0 = _mm_loadu_ps(row), r1 = _mm_loadu_ps(row + 4);
        lo0 = _mm_min_ps(lo0, r0); lo1 = _mm_min_ps(lo1, r1);
        hi0 = _mm_max_ps(hi0, r0); hi1 = _mm_max_ps(hi1, r1);
      }
      alignas(16) float l[4], h[4];
      _mm_store_ps(l, _mm_min_ps(lo0, lo1));
      _mm_store_ps(h, _mm_max_ps(hi0, hi1));
      mn = std::min(std::min(l[0], l[1]), std::min(l[2], l[3]));
      mx = std::max(std::max(h[0], h[1]), std::max(h[2], h[3]));
    } else
#endif
    {
      for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
          const float d = p[static_cast<std::size_t>(y) * width_ + x];
          mn = std::min(mn, d);
          mx = std::max(mx, d);
        }
    }
    b.min = mn;
    b.max = mx;
    b.epoch = epoch_;
    b.dirty = false;
  }

  // The gate's tiles are the 32x32 quarters of the pipeline's 64x64 tiles: the smallest task
  // the draw hands a thread (PipelineOptions::split_tiles), so each gate has one owner thread.
  static constexpr int kGateTile = 32, kGateQueries = 32, kGateRatio = 8;
  struct Gate {
    std::uint32_t epoch = 0, queries = 0, skips = 0;
  };
  std::vector<Gate> gates_;
  int tx_ = 0;
  std::vector<Block> blocks_;
  int bw_ = 0, bh_ = 0, width_ = 0, height_ = 0;
  std::uint32_t epoch_ = 0;
  const float* depth_ = nullptr;
};

// What a tile's rasterizer needs: the draw's cache and policy (null when the draw skips nothing).
struct HizContext {
  HierarchicalDepth* cache = nullptr;
  HizPolicy policy;
};

}  // namespace penumbra
