// Tests of the per-fragment operations (pipeline/fragment_ops.h), alone and through
// Pipeline::draw: depth and stencil tests and their updates, blending, masks, sanitizing.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "pipeline/draw.h"
#include "pipeline/fragment_ops.h"

using namespace penumbra;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

constexpr CompareFunc kFuncs[8] = {CompareFunc::Never,   CompareFunc::Less,     CompareFunc::Equal,
                                   CompareFunc::LEqual,  CompareFunc::Greater,  CompareFunc::NotEqual,
                                   CompareFunc::GEqual,  CompareFunc::Always};
// Expected pass for incoming {less than, equal to, greater than} the stored value
// (GL 4.6 §17.3.5 / §17.3.6: the incoming value is the left operand).
constexpr bool kFuncPasses[8][3] = {
    {false, false, false},  // Never
    {true, false, false},   // Less
    {false, true, false},   // Equal
    {true, true, false},    // LEqual
    {false, false, true},   // Greater
    {true, false, true},    // NotEqual
    {false, true, true},    // GEqual
    {true, true, true},     // Always
};

struct In { glm::vec4 pos; };
struct V { glm::vec4 position; };
struct PassVS { V operator()(const In& i) const { return {i.pos}; } };

struct ConstFS {
  glm::vec4 c{1.0f};
  glm::vec4 operator()(const V&, const FragCoord&) const { return c; }
};

// Writes gl_FragDepth: `left` for pixels with x < split, `right` otherwise.
struct DepthFS {
  static constexpr bool writes_depth = true;
  float left = 0.5f, right = 0.5f;
  int split = 1 << 20;
  glm::vec4 c{1.0f};
  FragmentOutput operator()(const V&, const FragCoord& f) const {
    FragmentOutput o;
    o.color.fill(c);
    o.depth = f.pixel.x < split ? left : right;
    return o;
  }
};

struct MrtFS {
  std::array<glm::vec4, kMaxColorTargets> c{};
  FragmentOutput operator()(const V&, const FragCoord&) const {
    FragmentOutput o;
    o.color = c;
    return o;
  }
};

// Discards every fragment in an even pixel column.
struct DiscardEvenFS {
  glm::vec4 c{1.0f};
  std::optional<glm::vec4> operator()(const V&, const FragCoord& f) const {
    if (f.pixel.x % 2 == 0) return std::nullopt;
    return c;
  }
};

struct DiscardEvenDepthFS {
  static constexpr bool writes_depth = true;
  float depth = 0.25f;
  std::optional<FragmentOutput> operator()(const V&, const FragCoord& f) const {
    if (f.pixel.x % 2 == 0) return std::nullopt;
    FragmentOutput o;
    o.color.fill(glm::vec4(1.0f));
    o.depth = depth;
    return o;
  }
};

PipelineOptions options(int threads = 1, bool early = true) {
  PipelineOptions o;
  o.threads = threads;
  o.early_tests = early;
  return o;
}

// One triangle that covers the whole viewport (and then some), at constant NDC depth z.
// Counter-clockwise in window space unless ccw is false.
std::vector<In> fullscreen(float z, bool ccw = true) {
  std::vector<In> v = {{{-1, -1, z, 1}}, {{3, -1, z, 1}}, {{-1, 3, z, 1}}};
  if (!ccw) std::swap(v[1], v[2]);
  return v;
}

// Two triangles covering pixels [x0, x1) x [y0, y1) of a w x h viewport exactly: the edges
// lie on pixel boundaries, never on a pixel centre, and the shared diagonal is owned by one
// triangle only (top-left rule).
std::vector<In> pixel_quad(int w, int h, int x0, int y0, int x1, int y1, float z, bool ccw = true) {
  auto nx = [&](int x) { return 2.0f * static_cast<float>(x) / static_cast<float>(w) - 1.0f; };
  auto ny = [&](int y) { return 2.0f * static_cast<float>(y) / static_cast<float>(h) - 1.0f; };
  const glm::vec4 a(nx(x0), ny(y0), z, 1), b(nx(x1), ny(y0), z, 1), c(nx(x1), ny(y1), z, 1), d(nx(x0), ny(y1), z, 1);
  if (ccw) return {{a}, {b}, {c}, {a}, {c}, {d}};
  return {{a}, {c}, {b}, {a}, {d}, {c}};
}

template <class FS>
DrawStats draw(Framebuffer& fb, const DrawState& st, const std::vector<In>& verts, const FS& fs,
               PipelineOptions o = options()) {
  Pipeline p(o);
  MeshView<In> mesh;
  mesh.vertices = verts;
  return p.draw(fb, st, mesh, PassVS{}, fs);
}

FramebufferDesc desc(int w, int h) {
  FramebufferDesc d;
  d.width = w;
  d.height = h;
  return d;
}

std::uint8_t byte_at(const ColorTarget& t, int x, int y, int channel) {
  return t.rgba8()[(static_cast<std::size_t>(y) * static_cast<std::size_t>(t.width()) + static_cast<std::size_t>(x)) * 4 +
                   static_cast<std::size_t>(channel)];
}

DrawState stencil_always(StencilOp dppass, std::uint8_t ref = 0) {
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.func = st.stencil.back.func = CompareFunc::Always;
  st.stencil.front.dppass = st.stencil.back.dppass = dppass;
  st.stencil.front.ref = st.stencil.back.ref = ref;
  return st;
}

// ---- A deliberately plain double-precision blend reference (GL 4.6 §17.3.6.1, table 17.3).
using D4 = std::array<double, 4>;

double ref_factor(BlendFactor f, int c, const D4& s, const D4& d, const D4& k) {
  switch (f) {
    case BlendFactor::Zero: return 0.0;
    case BlendFactor::One: return 1.0;
    case BlendFactor::SrcColor: return s[c];
    case BlendFactor::OneMinusSrcColor: return 1.0 - s[c];
    case BlendFactor::DstColor: return d[c];
    case BlendFactor::OneMinusDstColor: return 1.0 - d[c];
    case BlendFactor::SrcAlpha: return s[3];
    case BlendFactor::OneMinusSrcAlpha: return 1.0 - s[3];
    case BlendFactor::DstAlpha: return d[3];
    case BlendFactor::OneMinusDstAlpha: return 1.0 - d[3];
    case BlendFactor::ConstantColor: return k[c];
    case BlendFactor::OneMinusConstantColor: return 1.0 - k[c];
    case BlendFactor::ConstantAlpha: return k[3];
    case BlendFactor::OneMinusConstantAlpha: return 1.0 - k[3];
  }
  return 0.0;
}

D4 ref_blend(const BlendState& b, D4 s, const D4& d, D4 k, bool unorm) {
  if (unorm)
    for (int c = 0; c < 4; ++c) { s[c] = std::clamp(s[c], 0.0, 1.0); k[c] = std::clamp(k[c], 0.0, 1.0); }
  D4 o{};
  for (int c = 0; c < 4; ++c) {
    const BlendEquation e = c == 3 ? b.equation_alpha : b.equation_rgb;
    const double fs = ref_factor(c == 3 ? b.src_alpha : b.src_rgb, c, s, d, k);
    const double fd = ref_factor(c == 3 ? b.dst_alpha : b.dst_rgb, c, s, d, k);
    switch (e) {
      case BlendEquation::Add: o[c] = s[c] * fs + d[c] * fd; break;
      case BlendEquation::Subtract: o[c] = s[c] * fs - d[c] * fd; break;
      case BlendEquation::ReverseSubtract: o[c] = d[c] * fd - s[c] * fs; break;
      case BlendEquation::Min: o[c] = std::min(s[c], d[c]); break;
      case BlendEquation::Max: o[c] = std::max(s[c], d[c]); break;
    }
  }
  return o;
}

D4 to_d4(const glm::vec4& v) { return {v.r, v.g, v.b, v.a}; }

constexpr BlendFactor kFactors[14] = {
    BlendFactor::Zero,          BlendFactor::One,
    BlendFactor::SrcColor,      BlendFactor::OneMinusSrcColor,
    BlendFactor::DstColor,      BlendFactor::OneMinusDstColor,
    BlendFactor::SrcAlpha,      BlendFactor::OneMinusSrcAlpha,
    BlendFactor::DstAlpha,      BlendFactor::OneMinusDstAlpha,
    BlendFactor::ConstantColor, BlendFactor::OneMinusConstantColor,
    BlendFactor::ConstantAlpha, BlendFactor::OneMinusConstantAlpha,
};
constexpr BlendEquation kEquations[5] = {BlendEquation::Add, BlendEquation::Subtract, BlendEquation::ReverseSubtract,
                                         BlendEquation::Min, BlendEquation::Max};

BlendState blend_state(BlendEquation rgb, BlendEquation alpha, BlendFactor sr, BlendFactor dr, BlendFactor sa,
                       BlendFactor da) {
  BlendState b;
  b.enable = true;
  b.equation_rgb = rgb;
  b.equation_alpha = alpha;
  b.src_rgb = sr;
  b.dst_rgb = dr;
  b.src_alpha = sa;
  b.dst_alpha = da;
  return b;
}

}  // namespace

// =======================================================================================
// Depth test (GL 4.6 §17.3.6), on the function alone.

TEST(DepthTest, AllFuncsOnEqualLessGreaterWithWriteMask) {
  const float incoming[3] = {0.25f, 0.5f, 0.75f};
  for (int fi = 0; fi < 8; ++fi)
    for (int w = 0; w < 2; ++w)
      for (int i = 0; i < 3; ++i) {
        SCOPED_TRACE(testing::Message() << "func " << fi << " write " << w << " incoming " << incoming[i]);
        FramebufferDesc d = desc(1, 1);
        d.stencil = false;
        Framebuffer fb(d);
        fb.clear_depth(0.5f);
        DrawState st;
        st.depth.test = true;
        st.depth.write = w == 1;
        st.depth.func = kFuncs[fi];
        const TestOutcome o = depth_stencil_test(fb, st, 0, 0, incoming[i], true);
        const bool pass = kFuncPasses[fi][i];
        EXPECT_EQ(o, pass ? TestOutcome::Pass : TestOutcome::DepthFail);
        EXPECT_EQ(fb.depth(0, 0), pass && w == 1 ? incoming[i] : 0.5f);
        EXPECT_EQ(compare(kFuncs[fi], incoming[i], 0.5f), pass);
      }
}

TEST(DepthTest, DisabledTestPassesAndNeverWritesDepth) {
  // GL 4.6 §17.3.6: with the depth test disabled the depth buffer is not updated, even
  // with the depth mask on and a function that would fail.
  Framebuffer fb(1, 1);
  fb.clear_depth(0.5f);
  DrawState st;
  st.depth.test = false;
  st.depth.write = true;
  st.depth.func = CompareFunc::Never;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.125f, true), TestOutcome::Pass);
  EXPECT_EQ(fb.depth(0, 0), 0.5f);
}

TEST(DepthTest, NoDepthBufferMeansTheTestPasses) {
  // GL 4.6 §17.3.6: "If there is no depth buffer, it is as if the depth test always passes."
  FramebufferDesc d = desc(1, 1);
  d.depth = false;
  Framebuffer fb(d);
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::Never;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::Pass);
  // ... and with stencil on, the depth-pass op runs.
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::IncrWrap;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::Pass);
  EXPECT_EQ(fb.stencil(0, 0), 1);
}

TEST(DepthTest, FinalizeDepthClampsAndRejectsNaN) {
  DrawState st;
  float z = 1.5f;
  EXPECT_TRUE(finalize_depth(z, st));
  EXPECT_EQ(z, 1.0f);
  z = -0.25f;
  EXPECT_TRUE(finalize_depth(z, st));
  EXPECT_EQ(z, 0.0f);
  z = kInf;
  EXPECT_TRUE(finalize_depth(z, st));
  EXPECT_EQ(z, 1.0f);
  z = -kInf;
  EXPECT_TRUE(finalize_depth(z, st));
  EXPECT_EQ(z, 0.0f);
  z = 0.3f;
  EXPECT_TRUE(finalize_depth(z, st));
  EXPECT_EQ(z, 0.3f);
  z = kNaN;
  EXPECT_FALSE(finalize_depth(z, st));
  // Under depth clamp the range is [min(n, f), max(n, f)] (GL 4.6 §13.7.2).
  st.raster.depth_clamp = true;
  st.viewport.near = 0.75f;
  st.viewport.far = 0.25f;
  z = 0.9f;
  EXPECT_TRUE(finalize_depth(z, st));
  EXPECT_EQ(z, 0.75f);
  z = 0.1f;
  EXPECT_TRUE(finalize_depth(z, st));
  EXPECT_EQ(z, 0.25f);
}

// Depth test through whole draws, with exact depths from gl_FragDepth.
TEST(DepthTest, AllFuncsThroughDrawWithWriteMask) {
  const float incoming[3] = {0.25f, 0.5f, 0.75f};
  for (int fi = 0; fi < 8; ++fi)
    for (int w = 0; w < 2; ++w)
      for (int i = 0; i < 3; ++i) {
        SCOPED_TRACE(testing::Message() << "func " << fi << " write " << w << " incoming " << incoming[i]);
        Framebuffer fb(2, 2);
        fb.clear_depth(0.5f);
        DrawState st;
        st.depth.test = true;
        st.depth.write = w == 1;
        st.depth.func = kFuncs[fi];
        DepthFS fs;
        fs.left = fs.right = incoming[i];
        const DrawStats s = draw(fb, st, fullscreen(0.0f), fs);
        const bool pass = kFuncPasses[fi][i];
        EXPECT_EQ(s.fragments, 4u);
        EXPECT_EQ(s.fragments_passed, pass ? 4u : 0u);
        EXPECT_EQ(s.depth_failed, pass ? 0u : 4u);
        for (int y = 0; y < 2; ++y)
          for (int x = 0; x < 2; ++x) {
            EXPECT_EQ(fb.depth(x, y), pass && w == 1 ? incoming[i] : 0.5f);
            EXPECT_EQ(byte_at(fb.color(0), x, y, 0), pass ? 255 : 0);
          }
      }
}

TEST(DepthTest, InterpolatedDepthOrdersAndEqualIsInvariant) {
  // NDC z -0.5 / 0.5 land at window depth 0.25 / 0.75 (GL 4.6 eq. 13.8 with n = 0, f = 1).
  for (bool early : {true, false}) {
    Framebuffer fb(4, 4);
    fb.clear_depth(0.5f);
    DrawState st;
    st.depth.test = true;
    st.depth.func = CompareFunc::Less;
    draw(fb, st, fullscreen(0.5f), ConstFS{glm::vec4(1, 0, 0, 1)}, options(1, early));  // behind: fails
    for (int i = 0; i < 16; ++i) EXPECT_EQ(fb.depth_data()[static_cast<std::size_t>(i)], 0.5f);
    EXPECT_EQ(byte_at(fb.color(0), 1, 1, 0), 0);
    draw(fb, st, fullscreen(-0.5f), ConstFS{glm::vec4(0, 1, 0, 1)}, options(1, early));  // in front
    for (float z : fb.depth_data()) EXPECT_NEAR(z, 0.25f, 1e-6f);
    EXPECT_EQ(byte_at(fb.color(0), 2, 3, 1), 255);
    // The same triangle again: GL's invariance rule (GL 4.6 appendix A) makes the depths
    // bit-identical, so Equal passes everywhere and Less nowhere.
    st.depth.func = CompareFunc::Less;
    DrawStats s = draw(fb, st, fullscreen(-0.5f), ConstFS{glm::vec4(0, 0, 1, 1)}, options(1, early));
    EXPECT_EQ(s.fragments_passed, 0u);
    st.depth.func = CompareFunc::Equal;
    s = draw(fb, st, fullscreen(-0.5f), ConstFS{glm::vec4(0, 0, 1, 1)}, options(1, early));
    EXPECT_EQ(s.fragments_passed, 16u);
    EXPECT_EQ(byte_at(fb.color(0), 0, 0, 2), 255);
  }
}

TEST(DepthTest, DisabledDepthTestNeverWritesDepthThroughDraw) {
  Framebuffer fb(4, 4);
  DrawState st;
  st.depth.test = false;
  st.depth.write = true;
  const DrawStats s = draw(fb, st, fullscreen(-0.5f), ConstFS{});
  EXPECT_EQ(s.fragments_passed, 16u);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 1.0f);
  for (std::uint8_t b : fb.color(0).rgba8()) EXPECT_EQ(b, 255);
}

// =======================================================================================
// Stencil (GL 4.6 §17.3.5, table 17.2).

TEST(StencilOps, AllEightOpsSaturateAndWrap) {
  const std::uint8_t ref = 0x3C;
  const std::uint8_t in[5] = {0, 1, 0x5A, 254, 255};
  struct Row { StencilOp op; std::uint8_t out[5]; };
  const Row rows[] = {
      {StencilOp::Keep, {0, 1, 0x5A, 254, 255}},
      {StencilOp::Zero, {0, 0, 0, 0, 0}},
      {StencilOp::Replace, {0x3C, 0x3C, 0x3C, 0x3C, 0x3C}},
      {StencilOp::Incr, {1, 2, 0x5B, 255, 255}},        // saturates at 255
      {StencilOp::Decr, {0, 0, 0x59, 253, 254}},        // saturates at 0
      {StencilOp::Invert, {255, 254, 0xA5, 1, 0}},
      {StencilOp::IncrWrap, {1, 2, 0x5B, 255, 0}},      // 255 wraps to 0
      {StencilOp::DecrWrap, {255, 0, 0x59, 253, 254}},  // 0 wraps to 255
  };
  for (const Row& r : rows)
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(apply_stencil_op(r.op, in[i], ref), r.out[i]) << "op " << static_cast<int>(r.op) << " in " << int{in[i]};
      // Through the fragment test with full write mask.
      Framebuffer fb(1, 1);
      fb.stencil(0, 0) = in[i];
      const DrawState st = stencil_always(r.op, ref);
      EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::Pass);
      EXPECT_EQ(fb.stencil(0, 0), r.out[i]) << "op " << static_cast<int>(r.op) << " in " << int{in[i]};
    }
}

TEST(StencilOps, AllEightOpsThroughDraw) {
  struct Case { StencilOp op; std::uint8_t start, expected; };
  const Case cases[] = {
      {StencilOp::Keep, 7, 7},          {StencilOp::Zero, 7, 0},          {StencilOp::Replace, 7, 0x3C},
      {StencilOp::Incr, 255, 255},      {StencilOp::Incr, 7, 8},          {StencilOp::Decr, 0, 0},
      {StencilOp::Decr, 7, 6},          {StencilOp::Invert, 0x0F, 0xF0},  {StencilOp::IncrWrap, 255, 0},
      {StencilOp::IncrWrap, 7, 8},      {StencilOp::DecrWrap, 0, 255},    {StencilOp::DecrWrap, 7, 6},
  };
  for (const Case& c : cases) {
    Framebuffer fb(3, 3);
    fb.clear_stencil(c.start);
    const DrawStats s = draw(fb, stencil_always(c.op, 0x3C), fullscreen(0.0f), ConstFS{});
    EXPECT_EQ(s.fragments_passed, 9u);
    for (std::uint8_t v : fb.stencil_data())
      EXPECT_EQ(v, c.expected) << "op " << static_cast<int>(c.op) << " from " << int{c.start};
  }
}

TEST(StencilFunc, ReadMaskAppliesToRefAndStoredValue) {
  // GL 4.6 §17.3.5: the test compares (ref & mask) with (stored & mask), ref on the left.
  struct Case { CompareFunc f; std::uint8_t ref, mask, stored; bool pass; };
  const Case cases[] = {
      {CompareFunc::Equal, 0x13, 0x0F, 0xF3, true},    // 3 == 3
      {CompareFunc::Equal, 0x13, 0xFF, 0xF3, false},
      {CompareFunc::Less, 0x13, 0x0F, 0x14, true},     // 3 < 4
      {CompareFunc::Greater, 0x13, 0x0F, 0x14, false},
      {CompareFunc::Greater, 0x25, 0xF0, 0x1F, true},  // 0x20 > 0x10
      {CompareFunc::Less, 0x25, 0xF0, 0x1F, false},
      {CompareFunc::Less, 0x25, 0x0F, 0x1F, true},     // 5 < 15
      {CompareFunc::Equal, 0xFF, 0x01, 0x01, true},    // the mask applies to ref too
      {CompareFunc::LEqual, 0x10, 0x30, 0x20, true},   // 0x10 <= 0x20
      {CompareFunc::GEqual, 0x10, 0x30, 0x20, false},
      {CompareFunc::NotEqual, 0x80, 0x7F, 0x00, false},  // both 0 after the mask
      {CompareFunc::Never, 0x00, 0xFF, 0x00, false},
      {CompareFunc::Always, 0x00, 0x00, 0xFF, true},
      {CompareFunc::Less, 0xFF, 0x00, 0x00, false},    // mask 0: 0 < 0 fails
      {CompareFunc::LEqual, 0xFF, 0x00, 0x00, true},
  };
  for (const Case& c : cases) {
    Framebuffer fb(1, 1);
    fb.stencil(0, 0) = c.stored;
    DrawState st;
    st.stencil.test = true;
    st.stencil.front.func = c.f;
    st.stencil.front.ref = c.ref;
    st.stencil.front.read_mask = c.mask;
    st.stencil.front.sfail = StencilOp::Zero;
    st.stencil.front.dppass = StencilOp::Replace;
    const TestOutcome o = depth_stencil_test(fb, st, 0, 0, 0.5f, true);
    SCOPED_TRACE(testing::Message() << "func " << static_cast<int>(c.f) << " ref " << int{c.ref} << " mask "
                                    << int{c.mask} << " stored " << int{c.stored});
    EXPECT_EQ(o, c.pass ? TestOutcome::Pass : TestOutcome::StencilFail);
    // Replace writes the whole ref: the read mask does not touch what is written.
    EXPECT_EQ(fb.stencil(0, 0), c.pass ? c.ref : 0);
  }
}

TEST(StencilFunc, AllFuncsOnLessEqualGreaterRef) {
  const std::uint8_t refs[3] = {4, 5, 6};  // ref less than, equal to, greater than stored 5
  for (int fi = 0; fi < 8; ++fi)
    for (int i = 0; i < 3; ++i) {
      Framebuffer fb(1, 1);
      fb.stencil(0, 0) = 5;
      DrawState st;
      st.stencil.test = true;
      st.stencil.front.func = kFuncs[fi];
      st.stencil.front.ref = refs[i];
      EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true) == TestOutcome::Pass, kFuncPasses[fi][i])
          << "func " << fi << " ref " << int{refs[i]};
    }
}

TEST(StencilWriteMask, OnlyMaskedBitsChange) {
  struct Case { StencilOp op; std::uint8_t stored, ref, mask, expected; };
  const Case cases[] = {
      {StencilOp::Replace, 0xAA, 0x55, 0x0F, 0xA5},
      {StencilOp::Invert, 0x3C, 0x00, 0xF0, 0xCC},    // ~0x3C = 0xC3; high nibble from it
      {StencilOp::IncrWrap, 0xFF, 0x00, 0x0F, 0xF0},  // 0xFF + 1 wraps to 0; low nibble cleared
      {StencilOp::Zero, 0xFF, 0x00, 0x81, 0x7E},
      {StencilOp::Incr, 0x0F, 0x00, 0x10, 0x1F},      // 0x10 written into bit 4 only
      {StencilOp::DecrWrap, 0x00, 0x00, 0x03, 0x03},
      {StencilOp::Replace, 0x12, 0xFF, 0x00, 0x12},   // mask 0: nothing
  };
  for (const Case& c : cases) {
    Framebuffer fb(1, 1);
    fb.stencil(0, 0) = c.stored;
    DrawState st = stencil_always(c.op, c.ref);
    st.stencil.front.write_mask = c.mask;
    depth_stencil_test(fb, st, 0, 0, 0.5f, true);
    EXPECT_EQ(fb.stencil(0, 0), c.expected) << "op " << static_cast<int>(c.op);
  }
  // The write mask applies to sfail updates too.
  Framebuffer fb(1, 1);
  fb.stencil(0, 0) = 0xF0;
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.func = CompareFunc::Never;
  st.stencil.front.sfail = StencilOp::Invert;
  st.stencil.front.write_mask = 0x3C;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::StencilFail);
  EXPECT_EQ(fb.stencil(0, 0), 0xCC);  // bits 2..5 inverted
}

TEST(StencilWriteMask, PartialMaskThroughDraw) {
  Framebuffer fb(2, 2);
  fb.clear_stencil(0xAA);
  DrawState st = stencil_always(StencilOp::Replace, 0x55);
  st.stencil.front.write_mask = 0x0F;
  draw(fb, st, fullscreen(0.0f), ConstFS{});
  for (std::uint8_t v : fb.stencil_data()) EXPECT_EQ(v, 0xA5);
}

TEST(StencilOutcomes, SfailDpfailDppassEachSelectTheirOp) {
  // Stencil test first, then depth (GL 4.6 §17.3.5-6): a stencil failure never reaches the
  // depth test, so its depth is untouched too.
  Framebuffer fb(1, 1);
  DrawState st;
  st.stencil.test = true;
  st.depth.test = true;
  st.depth.func = CompareFunc::Less;
  StencilFaceState& f = st.stencil.front;
  f.func = CompareFunc::NotEqual;
  f.ref = 0x40;
  f.sfail = StencilOp::IncrWrap;
  f.dpfail = StencilOp::Replace;
  f.dppass = StencilOp::Invert;
  // Stencil fails (stored == ref).
  fb.stencil(0, 0) = 0x40;
  fb.depth(0, 0) = 0.75f;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::StencilFail);
  EXPECT_EQ(fb.stencil(0, 0), 0x41);
  EXPECT_EQ(fb.depth(0, 0), 0.75f);
  // Stencil passes, depth fails.
  fb.stencil(0, 0) = 0x10;
  fb.depth(0, 0) = 0.25f;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::DepthFail);
  EXPECT_EQ(fb.stencil(0, 0), 0x40);
  EXPECT_EQ(fb.depth(0, 0), 0.25f);
  // Both pass.
  fb.stencil(0, 0) = 0x10;
  fb.depth(0, 0) = 0.75f;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::Pass);
  EXPECT_EQ(fb.stencil(0, 0), 0xEF);
  EXPECT_EQ(fb.depth(0, 0), 0.5f);
  // Depth test disabled: the depth-pass op applies (GL 4.6 §17.3.5).
  st.depth.test = false;
  fb.stencil(0, 0) = 0x10;
  fb.depth(0, 0) = 0.25f;
  EXPECT_EQ(depth_stencil_test(fb, st, 0, 0, 0.5f, true), TestOutcome::Pass);
  EXPECT_EQ(fb.stencil(0, 0), 0xEF);
  EXPECT_EQ(fb.depth(0, 0), 0.25f);
}

TEST(StencilOutcomes, SfailDpfailDppassThroughDraw) {
  // Three columns of a 3x1 buffer, prepared so that column 0 fails the stencil test,
  // column 1 fails the depth test and column 2 passes both.
  Framebuffer fb(3, 1);
  fb.stencil(0, 0) = 0x40;
  fb.stencil(1, 0) = 0x10;
  fb.stencil(2, 0) = 0x10;
  fb.depth(0, 0) = 0.75f;
  fb.depth(1, 0) = 0.25f;
  fb.depth(2, 0) = 0.75f;
  DrawState st;
  st.stencil.test = true;
  st.depth.test = true;
  StencilFaceState& f = st.stencil.front;
  f.func = CompareFunc::NotEqual;
  f.ref = 0x40;
  f.sfail = StencilOp::IncrWrap;
  f.dpfail = StencilOp::Replace;
  f.dppass = StencilOp::Invert;
  for (bool early : {true, false}) {
    Framebuffer b = fb;
    const DrawStats s = draw(b, st, fullscreen(0.0f), ConstFS{}, options(1, early));  // window z 0.5
    EXPECT_EQ(s.stencil_failed, 1u);
    EXPECT_EQ(s.depth_failed, 1u);
    EXPECT_EQ(s.fragments_passed, 1u);
    EXPECT_EQ(b.stencil(0, 0), 0x41);
    EXPECT_EQ(b.stencil(1, 0), 0x40);
    EXPECT_EQ(b.stencil(2, 0), 0xEF);
    EXPECT_EQ(b.depth(0, 0), 0.75f);
    EXPECT_EQ(b.depth(1, 0), 0.25f);
    EXPECT_NEAR(b.depth(2, 0), 0.5f, 1e-6f);
    EXPECT_EQ(byte_at(b.color(0), 0, 0, 0), 0);
    EXPECT_EQ(byte_at(b.color(0), 1, 0, 0), 0);
    EXPECT_EQ(byte_at(b.color(0), 2, 0, 0), 255);
  }
}

TEST(StencilOutcomes, NoStencilBufferMeansTheTestPasses) {
  // GL 4.6 §17.3.5: "If there is no stencil buffer ... it is as if the stencil test always passes."
  FramebufferDesc d = desc(2, 2);
  d.stencil = false;
  Framebuffer fb(d);
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.func = st.stencil.back.func = CompareFunc::Never;
  const DrawStats s = draw(fb, st, fullscreen(0.0f), ConstFS{});
  EXPECT_EQ(s.fragments_passed, 4u);
  EXPECT_EQ(byte_at(fb.color(0), 1, 1, 0), 255);
}

TEST(StencilOutcomes, DepthMaskOffStillRunsDppass) {
  Framebuffer fb(2, 2);
  fb.clear_depth(0.75f);
  DrawState st = stencil_always(StencilOp::IncrWrap);
  st.depth.test = true;
  st.depth.write = false;
  draw(fb, st, fullscreen(0.0f), ConstFS{});
  for (std::uint8_t v : fb.stencil_data()) EXPECT_EQ(v, 1);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 0.75f);
}

// ---- Two-sided stencil (glStencilOpSeparate): each facing uses its own state.

TEST(TwoSidedStencil, CcwAndCwTrianglesUseTheirOwnFaceState) {
  // Left half: counter-clockwise (front); right half: clockwise (back).
  const int W = 8, H = 4;
  std::vector<In> verts = pixel_quad(W, H, 0, 0, 4, 4, 0.0f, true);
  const std::vector<In> right = pixel_quad(W, H, 4, 0, 8, 4, 0.0f, false);
  verts.insert(verts.end(), right.begin(), right.end());
  for (FrontFace ff : {FrontFace::CCW, FrontFace::CW}) {
    const bool left_front = ff == FrontFace::CCW;
    // Different ops and refs per face.
    {
      Framebuffer fb(W, H);
      fb.clear_stencil(5);
      DrawState st;
      st.raster.front_face = ff;
      st.stencil.test = true;
      st.stencil.front.dppass = StencilOp::IncrWrap;
      st.stencil.back.dppass = StencilOp::DecrWrap;
      draw(fb, st, verts, ConstFS{});
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          const bool front = (x < 4) == left_front;
          EXPECT_EQ(fb.stencil(x, y), front ? 6 : 4) << x << "," << y;
        }
      st.stencil.front.dppass = st.stencil.back.dppass = StencilOp::Replace;
      st.stencil.front.ref = 7;
      st.stencil.back.ref = 9;
      draw(fb, st, verts, ConstFS{});
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) EXPECT_EQ(fb.stencil(x, y), ((x < 4) == left_front) ? 7 : 9);
    }
    // Different functions, read masks and write masks per face.
    {
      Framebuffer fb(W, H);
      fb.clear_stencil(0x0F);
      DrawState st;
      st.raster.front_face = ff;
      st.stencil.test = true;
      st.stencil.front.func = CompareFunc::Never;
      st.stencil.front.ref = 1;
      st.stencil.front.sfail = StencilOp::Replace;
      st.stencil.front.write_mask = 0xFF;
      st.stencil.back.func = CompareFunc::Equal;
      st.stencil.back.ref = 0x33;
      st.stencil.back.read_mask = 0x03;  // 0x33 & 3 == 0x0F & 3
      st.stencil.back.dppass = StencilOp::Invert;
      st.stencil.back.write_mask = 0xF0;
      const DrawStats s = draw(fb, st, verts, ConstFS{});
      EXPECT_EQ(s.stencil_failed, 16u);
      EXPECT_EQ(s.fragments_passed, 16u);
      for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
          const bool front = (x < 4) == left_front;
          EXPECT_EQ(fb.stencil(x, y), front ? 0x01 : 0xFF) << x << "," << y;
          EXPECT_EQ(byte_at(fb.color(0), x, y, 0), front ? 0 : 255);
        }
    }
  }
}

TEST(TwoSidedStencil, PointsAndLinesUseFrontState) {
  // GL 4.6 §17.3.5: points and lines are always front-facing for the stencil test.
  Framebuffer fb(4, 4);
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::Replace;
  st.stencil.front.ref = 3;
  st.stencil.back.dppass = StencilOp::Replace;
  st.stencil.back.ref = 8;
  // A point at the centre of pixel (1, 2): NDC x = 1.5 / 4 * 2 - 1, y = 2.5 / 4 * 2 - 1.
  std::vector<In> pt = {{{-0.25f, 0.25f, 0.0f, 1.0f}}};
  Pipeline p(options());
  MeshView<In> mesh;
  mesh.vertices = pt;
  mesh.topology = Topology::Points;
  const DrawStats s = p.draw(fb, st, mesh, PassVS{}, ConstFS{});
  EXPECT_EQ(s.fragments_passed, 1u);
  EXPECT_EQ(fb.stencil(1, 2), 3);
  // A horizontal line through row 1 from x = 0 to x = 4.
  std::vector<In> line = {{{-1.0f, -0.25f, 0.0f, 1.0f}}, {{1.0f, -0.25f, 0.0f, 1.0f}}};
  mesh.vertices = line;
  mesh.topology = Topology::Lines;
  p.draw(fb, st, mesh, PassVS{}, ConstFS{});
  for (int x = 0; x < 4; ++x) EXPECT_EQ(fb.stencil(x, 1), 3) << x;
}

TEST(TwoSidedStencil, ZFailCounting) {
  // Carmack's reverse (z-fail shadow volumes): back faces IncrWrap on depth fail, front
  // faces DecrWrap on depth fail; a pixel is in shadow when the count ends non-zero.
  // Scene depth per column band: 0.2 (volume behind the scene), 0.5 (scene inside the
  // volume), 0.8 (volume in front). The volume's front face is at 0.3, back face at 0.7.
  const int W = 6, H = 2;
  Framebuffer fb(W, H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) fb.depth(x, y) = x < 2 ? 0.2f : (x < 4 ? 0.5f : 0.8f);
  DrawState st;
  st.depth.test = true;
  st.depth.write = false;
  st.color_mask[0] = ColorMask::none();
  st.stencil.test = true;
  st.stencil.back.dpfail = StencilOp::IncrWrap;
  st.stencil.front.dpfail = StencilOp::DecrWrap;
  // NDC z for window depth d: 2d - 1.
  const std::vector<In> front = fullscreen(2.0f * 0.3f - 1.0f, true);
  const std::vector<In> back = fullscreen(2.0f * 0.7f - 1.0f, false);
  draw(fb, st, front, ConstFS{});
  for (int x = 0; x < W; ++x) EXPECT_EQ(fb.stencil(x, 0), x < 2 ? 255 : 0) << x;  // 0 - 1 wraps to 255
  draw(fb, st, back, ConstFS{});
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) EXPECT_EQ(fb.stencil(x, y), (x >= 2 && x < 4) ? 1 : 0) << x << "," << y;
  // Both faces in one draw, in either order, give the same counts.
  for (int order = 0; order < 2; ++order) {
    Framebuffer f2(W, H);
    f2.depth_data() = fb.depth_data();
    std::vector<In> both = order == 0 ? front : back;
    const std::vector<In>& second = order == 0 ? back : front;
    both.insert(both.end(), second.begin(), second.end());
    draw(f2, st, both, ConstFS{}, options(2));
    EXPECT_EQ(f2.stencil_data(), fb.stencil_data());
  }
}

// =======================================================================================
// Blending (GL 4.6 §17.3.6), on the function alone with exact dyadic values.

TEST(Blend, EveryFactorAsSourceAndDestinationFloat) {
  const glm::vec4 s(0.75f, 0.5f, 0.25f, 0.5f), d(0.5f, 0.25f, 1.0f, 0.75f), k(0.25f, 0.5f, 0.75f, 0.125f);
  // Factor values per channel, written out by hand from table 17.3.
  struct Row { BlendFactor f; glm::vec4 v; };
  const Row rows[] = {
      {BlendFactor::Zero, {0, 0, 0, 0}},
      {BlendFactor::One, {1, 1, 1, 1}},
      {BlendFactor::SrcColor, {0.75f, 0.5f, 0.25f, 0.5f}},
      {BlendFactor::OneMinusSrcColor, {0.25f, 0.5f, 0.75f, 0.5f}},
      {BlendFactor::DstColor, {0.5f, 0.25f, 1.0f, 0.75f}},
      {BlendFactor::OneMinusDstColor, {0.5f, 0.75f, 0.0f, 0.25f}},
      {BlendFactor::SrcAlpha, {0.5f, 0.5f, 0.5f, 0.5f}},
      {BlendFactor::OneMinusSrcAlpha, {0.5f, 0.5f, 0.5f, 0.5f}},
      {BlendFactor::DstAlpha, {0.75f, 0.75f, 0.75f, 0.75f}},
      {BlendFactor::OneMinusDstAlpha, {0.25f, 0.25f, 0.25f, 0.25f}},
      {BlendFactor::ConstantColor, {0.25f, 0.5f, 0.75f, 0.125f}},
      {BlendFactor::OneMinusConstantColor, {0.75f, 0.5f, 0.25f, 0.875f}},
      {BlendFactor::ConstantAlpha, {0.125f, 0.125f, 0.125f, 0.125f}},
      {BlendFactor::OneMinusConstantAlpha, {0.875f, 0.875f, 0.875f, 0.875f}},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(testing::Message() << "factor " << static_cast<int>(r.f));
    for (int c = 0; c < 4; ++c) EXPECT_EQ(blend_factor(r.f, c, s, d, k), r.v[c]) << "channel " << c;
    // As source factor: s * f (products of dyadic rationals are exact).
    BlendState b = blend_state(BlendEquation::Add, BlendEquation::Add, r.f, BlendFactor::Zero, r.f, BlendFactor::Zero);
    EXPECT_EQ(blend(b, s, d, k, false), s * r.v);
    // As destination factor: d * f.
    b = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::Zero, r.f, BlendFactor::Zero, r.f);
    EXPECT_EQ(blend(b, s, d, k, false), d * r.v);
  }
}

TEST(Blend, EveryEquationFloat) {
  const glm::vec4 s(0.75f, 0.5f, 0.25f, 0.5f), d(0.5f, 0.25f, 1.0f, 0.75f), k(0.0f);
  // Factors SrcAlpha / OneMinusSrcAlpha are both 0.5 here: s*fs = (.375,.25,.125,.25),
  // d*fd = (.25,.125,.5,.375). Min and Max ignore the factors.
  struct Row { BlendEquation e; glm::vec4 out; };
  const Row rows[] = {
      {BlendEquation::Add, {0.625f, 0.375f, 0.625f, 0.625f}},
      {BlendEquation::Subtract, {0.125f, 0.125f, -0.375f, -0.125f}},
      {BlendEquation::ReverseSubtract, {-0.125f, -0.125f, 0.375f, 0.125f}},
      {BlendEquation::Min, {0.5f, 0.25f, 0.25f, 0.5f}},
      {BlendEquation::Max, {0.75f, 0.5f, 1.0f, 0.75f}},
  };
  for (const Row& r : rows) {
    const BlendState b = blend_state(r.e, r.e, BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha,
                                     BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
    EXPECT_EQ(blend(b, s, d, k, false), r.out) << "equation " << static_cast<int>(r.e);
  }
}

TEST(Blend, SeparateRgbAndAlphaEquationsAndFactors) {
  const glm::vec4 s(0.75f, 0.5f, 0.25f, 0.5f), d(0.5f, 0.25f, 1.0f, 0.75f), k(0.0f);
  BlendState b = blend_state(BlendEquation::Add, BlendEquation::ReverseSubtract, BlendFactor::One, BlendFactor::One,
                             BlendFactor::One, BlendFactor::One);
  EXPECT_EQ(blend(b, s, d, k, false), glm::vec4(1.25f, 0.75f, 1.25f, 0.25f));
  b = blend_state(BlendEquation::Min, BlendEquation::Subtract, BlendFactor::Zero, BlendFactor::Zero,
                  BlendFactor::One, BlendFactor::DstAlpha);
  EXPECT_EQ(blend(b, s, d, k, false), glm::vec4(0.5f, 0.25f, 0.25f, 0.5f - 0.5625f));
  // glBlendFuncSeparate: colour from the source, alpha kept from the destination.
  b = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::One, BlendFactor::Zero, BlendFactor::Zero,
                  BlendFactor::One);
  EXPECT_EQ(blend(b, s, d, k, false), glm::vec4(0.75f, 0.5f, 0.25f, 0.75f));
  // Alpha factors in the RGB slots read alpha; colour factors in the alpha slot read alpha.
  b = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::DstAlpha, BlendFactor::Zero,
                  BlendFactor::DstColor, BlendFactor::Zero);
  EXPECT_EQ(blend(b, s, d, k, false), glm::vec4(0.5625f, 0.375f, 0.1875f, 0.375f));
}

TEST(Blend, UnormClampsSourceAndConstantFloatDoesNot) {
  // GL 4.6 §17.3.6.1: for fixed-point buffers source, destination and factors are clamped
  // to [0, 1] before the equation; floating-point buffers are not clamped.
  const glm::vec4 s(1.5f, -0.5f, 0.25f, 2.0f), d(0.5f), k(2.0f, -1.0f, 0.5f, 1.5f);
  BlendState b = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::One, BlendFactor::Zero,
                             BlendFactor::One, BlendFactor::Zero);
  EXPECT_EQ(blend(b, s, d, k, true), glm::vec4(1.0f, 0.0f, 0.25f, 1.0f));
  EXPECT_EQ(blend(b, s, d, k, false), s);
  b = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::ConstantColor, BlendFactor::Zero,
                  BlendFactor::ConstantColor, BlendFactor::Zero);
  EXPECT_EQ(blend(b, s, d, k, true), glm::vec4(1.0f, 0.0f, 0.125f, 1.0f));
  EXPECT_EQ(blend(b, s, d, k, false), glm::vec4(3.0f, 0.5f, 0.125f, 3.0f));
  // One minus a clamped source alpha: 1 - 1 = 0 for unorm, 1 - 2 = -1 for float.
  b = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::Zero, BlendFactor::OneMinusSrcAlpha,
                  BlendFactor::Zero, BlendFactor::OneMinusSrcAlpha);
  EXPECT_EQ(blend(b, s, d, k, true), glm::vec4(0.0f));
  EXPECT_EQ(blend(b, s, d, k, false), glm::vec4(-0.5f));
  // Max on unorm sees the clamped source.
  b = blend_state(BlendEquation::Max, BlendEquation::Max, BlendFactor::One, BlendFactor::One, BlendFactor::One,
                  BlendFactor::One);
  EXPECT_EQ(blend(b, s, d, k, true), glm::vec4(1.0f, 0.5f, 0.5f, 1.0f));
  EXPECT_EQ(blend(b, s, d, k, false), glm::vec4(1.5f, 0.5f, 0.5f, 2.0f));
}

TEST(Blend, WriteColorRgba8RoundsToNearestAndClamps) {
  Framebuffer fb(4, 1);
  ColorTarget& t = fb.color(0);
  auto set_bytes = [&](int x, int r, int g, int b, int a) {
    t.store(x, 0, glm::vec4(static_cast<float>(r), static_cast<float>(g), static_cast<float>(b), static_cast<float>(a)) / 255.0f);
  };
  set_bytes(0, 100, 200, 30, 255);
  DrawState st;
  st.blend[0] = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha,
                            BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha);
  // 0.25 * 255 * s + 0.75 * dst_byte:
  //   r: 0.25*204    + 75    = 126      -> 126
  //   g: 0.25*25.5   + 150   = 156.375  -> 156
  //   b: 0.25*153    + 22.5  = 60.75    -> 61   (nearest, not truncation)
  //   a: 0.25*63.75  + 191.25 = 207.1875 -> 207
  EXPECT_FALSE(write_color(fb, st, 0, 0, 0, glm::vec4(0.8f, 0.1f, 0.6f, 0.25f)));
  EXPECT_EQ(byte_at(t, 0, 0, 0), 126);
  EXPECT_EQ(byte_at(t, 0, 0, 1), 156);
  EXPECT_EQ(byte_at(t, 0, 0, 2), 61);
  EXPECT_EQ(byte_at(t, 0, 0, 3), 207);
  // Destination scaled by constant alpha 0.4: 3 -> 1.2 -> 1, 5 -> 2, 9 -> 3.6 -> 4, 255 -> 102.
  set_bytes(1, 3, 5, 9, 255);
  st.blend[0] = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::Zero, BlendFactor::ConstantAlpha,
                            BlendFactor::Zero, BlendFactor::ConstantAlpha);
  st.blend_constant = glm::vec4(0.0f, 0.0f, 0.0f, 0.4f);
  write_color(fb, st, 0, 1, 0, glm::vec4(1.0f));
  EXPECT_EQ(byte_at(t, 1, 0, 0), 1);
  EXPECT_EQ(byte_at(t, 1, 0, 1), 2);
  EXPECT_EQ(byte_at(t, 1, 0, 2), 4);
  EXPECT_EQ(byte_at(t, 1, 0, 3), 102);
  // Results above 1 or below 0 clamp when converted to unorm.
  set_bytes(2, 200, 200, 10, 10);
  st.blend[0] = blend_state(BlendEquation::Add, BlendEquation::Subtract, BlendFactor::One, BlendFactor::One,
                            BlendFactor::One, BlendFactor::One);
  write_color(fb, st, 0, 2, 0, glm::vec4(0.75f, 0.75f, 0.75f, 0.0f));
  EXPECT_EQ(byte_at(t, 2, 0, 0), 255);
  EXPECT_EQ(byte_at(t, 2, 0, 1), 255);
  EXPECT_EQ(byte_at(t, 2, 0, 2), 201);  // 191.25 + 10 = 201.25
  EXPECT_EQ(byte_at(t, 2, 0, 3), 0);    // 0 - 10/255 < 0
  // Blending disabled: the source is written as is (after conversion).
  st.blend[0].enable = false;
  write_color(fb, st, 0, 3, 0, glm::vec4(0.25f, 1.25f, -1.0f, 0.2f));
  EXPECT_EQ(byte_at(t, 3, 0, 0), 64);  // 63.75
  EXPECT_EQ(byte_at(t, 3, 0, 1), 255);
  EXPECT_EQ(byte_at(t, 3, 0, 2), 0);
  EXPECT_EQ(byte_at(t, 3, 0, 3), 51);
}

TEST(Blend, WriteColorFloatIsUnclampedAndMasked) {
  FramebufferDesc d = desc(1, 1);
  d.color[0] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(0.5f));
  DrawState st;
  st.blend[0] = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::One, BlendFactor::One,
                            BlendFactor::One, BlendFactor::One);
  write_color(fb, st, 0, 0, 0, glm::vec4(2.0f, -1.0f, 0.5f, 0.25f));
  EXPECT_EQ(fb.color(0).load(0, 0), glm::vec4(2.5f, -0.5f, 1.0f, 0.75f));
  st.color_mask[0] = ColorMask{0b0010};
  write_color(fb, st, 0, 0, 0, glm::vec4(1.0f));
  EXPECT_EQ(fb.color(0).load(0, 0), glm::vec4(2.5f, 0.5f, 1.0f, 0.75f));
  st.color_mask[0] = ColorMask::none();
  EXPECT_FALSE(write_color(fb, st, 0, 0, 0, glm::vec4(kNaN)));
  EXPECT_EQ(fb.color(0).load(0, 0), glm::vec4(2.5f, 0.5f, 1.0f, 0.75f));
}

// Every equation x every factor (as source and destination, RGB and alpha slots) through a
// whole draw, into RGBA8 and RGBA32F, against the double-precision reference.
TEST(Blend, AllEquationsAndFactorsThroughDraw) {
  const glm::vec4 src(0.613f, 0.291f, 0.877f, 0.433f);
  const glm::vec4 k(0.217f, 0.373f, 0.691f, 0.537f);
  // RGBA8 destination bytes 51, 102, 204, 153, and the same values for the float target.
  const glm::vec4 dst_unorm(51.0f / 255.0f, 102.0f / 255.0f, 204.0f / 255.0f, 153.0f / 255.0f);
  const glm::vec4 dst_float(0.2f, 0.4f, 0.8f, 0.6f);
  FramebufferDesc d = desc(1, 1);
  d.color[1] = ColorFormat::RGBA32F;
  int checked = 0;
  for (BlendEquation e : kEquations)
    for (BlendFactor fs : kFactors)
      for (BlendFactor fd : kFactors) {
        if (fd != BlendFactor::Zero && fs != BlendFactor::One && fs != fd) continue;  // a covering subset
        Framebuffer fb(d);
        fb.color(0).store(0, 0, dst_unorm);
        fb.color(1).store(0, 0, dst_float);
        DrawState st;
        // RGB uses (fs, fd); alpha uses them swapped, and the alpha equation differs, so
        // the separate slots are exercised too.
        const BlendEquation ea = kEquations[(static_cast<int>(e) + 2) % 5];
        st.blend[0] = st.blend[1] = blend_state(e, ea, fs, fd, fd, fs);
        st.blend_constant = k;
        MrtFS mfs;
        mfs.c[0] = mfs.c[1] = src;
        draw(fb, st, fullscreen(0.0f), mfs);
        const D4 ru = ref_blend(st.blend[0], to_d4(src), {51 / 255.0, 102 / 255.0, 204 / 255.0, 153 / 255.0}, to_d4(k), true);
        const D4 rf = ref_blend(st.blend[1], to_d4(src), to_d4(dst_float), to_d4(k), false);
        const glm::vec4 got = fb.color(1).load(0, 0);
        for (int c = 0; c < 4; ++c) {
          SCOPED_TRACE(testing::Message() << "eq " << static_cast<int>(e) << " fs " << static_cast<int>(fs) << " fd "
                                          << static_cast<int>(fd) << " channel " << c);
          const double scaled = std::clamp(ru[c], 0.0, 1.0) * 255.0;
          // The test data keeps away from rounding ties, so float and double agree.
          ASSERT_GT(std::abs(scaled - std::floor(scaled) - 0.5), 1e-3);
          EXPECT_EQ(byte_at(fb.color(0), 0, 0, c), std::lround(scaled));
          EXPECT_NEAR(got[c], rf[c], 1e-6);
        }
        ++checked;
      }
  EXPECT_GT(checked, 100);
}

TEST(Blend, PerTargetBlendStateAndConstant) {
  // glBlendFunci: target 0 adds, target 1 does not blend at all.
  FramebufferDesc d = desc(2, 2);
  d.color[0] = ColorFormat::RGBA32F;
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(0.25f));
  fb.clear_color(1, glm::vec4(0.25f));
  DrawState st;
  st.blend[0] = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::ConstantColor, BlendFactor::One,
                            BlendFactor::OneMinusConstantAlpha, BlendFactor::One);
  st.blend_constant = glm::vec4(0.5f, 0.25f, 2.0f, 0.75f);
  MrtFS fs;
  fs.c[0] = fs.c[1] = glm::vec4(1.0f);
  draw(fb, st, fullscreen(0.0f), fs);
  EXPECT_EQ(fb.color(0).load(1, 1), glm::vec4(0.75f, 0.5f, 2.25f, 0.5f));
  EXPECT_EQ(fb.color(1).load(1, 1), glm::vec4(1.0f));
}

// =======================================================================================
// Multiple render targets, masks, and sanitizing.

TEST(MultipleTargets, FourOutputsIntoMixedFormatsWithPerTargetMasks) {
  FramebufferDesc d = desc(3, 2);
  d.color[0] = ColorFormat::RGBA8;
  d.color[1] = ColorFormat::RGBA32F;
  d.color[2] = ColorFormat::R32F;
  d.color[3] = ColorFormat::RGBA8;
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(0.2f, 0.4f, 0.6f, 0.8f));
  fb.clear_color(1, glm::vec4(-1.0f));
  fb.clear_color(2, glm::vec4(-1.0f));
  fb.clear_color(3, glm::vec4(0.0f));
  DrawState st;
  st.color_mask[0] = ColorMask{0b0011};
  st.color_mask[1] = ColorMask{0b1111};
  st.color_mask[2] = ColorMask{0b0001};
  st.color_mask[3] = ColorMask{0b1000};
  MrtFS fs;
  fs.c[0] = glm::vec4(1.0f, 0.0f, 1.0f, 0.0f);
  fs.c[1] = glm::vec4(2.5f, -3.0f, 0.125f, 100.0f);
  fs.c[2] = glm::vec4(42.0f, 1.0f, 1.0f, 1.0f);
  fs.c[3] = glm::vec4(0.0f, 1.0f, 0.0f, 0.6f);
  const DrawStats s = draw(fb, st, fullscreen(0.0f), fs);
  EXPECT_EQ(s.fragments_passed, 6u);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) {
      EXPECT_EQ(byte_at(fb.color(0), x, y, 0), 255);
      EXPECT_EQ(byte_at(fb.color(0), x, y, 1), 0);
      EXPECT_EQ(byte_at(fb.color(0), x, y, 2), 153);  // 0.6 kept
      EXPECT_EQ(byte_at(fb.color(0), x, y, 3), 204);  // 0.8 kept
      EXPECT_EQ(fb.color(1).load(x, y), glm::vec4(2.5f, -3.0f, 0.125f, 100.0f));
      EXPECT_EQ(fb.color(2).load(x, y).r, 42.0f);
      EXPECT_EQ(byte_at(fb.color(3), x, y, 0), 0);
      EXPECT_EQ(byte_at(fb.color(3), x, y, 1), 0);
      EXPECT_EQ(byte_at(fb.color(3), x, y, 3), 153);
    }
  // R32F with its red channel masked keeps its value.
  st.color_mask[2] = ColorMask{0b1110};
  fs.c[2] = glm::vec4(7.0f);
  draw(fb, st, fullscreen(0.0f), fs);
  EXPECT_EQ(fb.color(2).load(0, 0).r, 42.0f);
}

TEST(MultipleTargets, MissingAttachmentsAreSkipped) {
  FramebufferDesc d = desc(2, 2);
  d.color[0] = std::nullopt;
  d.color[2] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  MrtFS fs;
  fs.c[2] = glm::vec4(0.5f, 1.5f, 2.5f, 3.5f);
  const DrawStats s = draw(fb, DrawState{}, fullscreen(0.0f), fs);
  EXPECT_EQ(s.fragments_passed, 4u);
  EXPECT_EQ(fb.color(2).load(1, 0), glm::vec4(0.5f, 1.5f, 2.5f, 3.5f));
}

TEST(Sanitize, NanAndInfFromFragmentShaderNeverReachABuffer) {
  FramebufferDesc d = desc(4, 4);
  d.color[0] = ColorFormat::RGBA8;
  d.color[1] = ColorFormat::RGBA32F;
  d.color[2] = ColorFormat::R32F;
  d.color[3] = ColorFormat::RGBA32F;
  for (bool blending : {false, true}) {
    Framebuffer fb(d);
    DrawState st;
    if (blending)
      for (int t = 0; t < 4; ++t)
        st.blend[t] = blend_state(BlendEquation::Add, BlendEquation::Add, BlendFactor::One, BlendFactor::One,
                                  BlendFactor::Zero, BlendFactor::SrcAlpha);
    MrtFS fs;
    fs.c[0] = glm::vec4(kNaN, kInf, -kInf, kNaN);
    fs.c[1] = glm::vec4(kNaN, kInf, -kInf, 0.5f);
    fs.c[2] = glm::vec4(kNaN, 0.0f, 0.0f, 0.0f);
    fs.c[3] = glm::vec4(kInf, 1.0f, 1.0f, kInf);
    const DrawStats s = draw(fb, st, fullscreen(0.0f), fs);
    SCOPED_TRACE(blending ? "blending" : "no blending");
    EXPECT_EQ(s.fragments_passed, 16u);
    EXPECT_EQ(s.values_sanitized, 64u);  // every target of every fragment held a non-finite value
    for (int t = 1; t < 4; ++t)
      for (float f : fb.color(t).floats()) EXPECT_TRUE(std::isfinite(f)) << "target " << t;
    for (float z : fb.depth_data()) EXPECT_TRUE(std::isfinite(z));
  }
}

TEST(Sanitize, FiniteOutputsAreNotCounted) {
  FramebufferDesc d = desc(2, 2);
  d.color[0] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  const DrawStats s = draw(fb, DrawState{}, fullscreen(0.0f), ConstFS{glm::vec4(1e30f, -1e30f, 0.0f, 1.0f)});
  EXPECT_EQ(s.values_sanitized, 0u);
  EXPECT_EQ(fb.color(0).load(0, 0), glm::vec4(1e30f, -1e30f, 0.0f, 1.0f));
}

TEST(FragmentDepth, OutOfRangeShaderDepthIsClamped) {
  // gl_FragDepth is clamped to the depth range before the test (GL 4.6 §15.2.3 / §13.8).
  struct Case { float in, stored; };
  const Case cases[] = {{1.5f, 1.0f}, {-0.5f, 0.0f}, {kInf, 1.0f}, {-kInf, 0.0f}, {0.625f, 0.625f}};
  for (bool early : {true, false})
    for (const Case& c : cases) {
      Framebuffer fb(2, 1);
      fb.clear_depth(0.5f);
      DrawState st;
      st.depth.test = true;
      st.depth.func = CompareFunc::Always;
      DepthFS fs;
      fs.left = fs.right = c.in;
      const DrawStats s = draw(fb, st, fullscreen(0.0f), fs, options(1, early));
      EXPECT_EQ(s.fragments_passed, 2u);
      for (float z : fb.depth_data()) EXPECT_EQ(z, c.stored) << c.in;
    }
  // The clamped value is what the test compares: 1.5 -> 1.0 passes LEqual against 1.0.
  Framebuffer fb(1, 1);
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::LEqual;
  DepthFS fs;
  fs.left = fs.right = 1.5f;
  EXPECT_EQ(draw(fb, st, fullscreen(0.0f), fs).fragments_passed, 1u);
}

TEST(FragmentDepth, NanShaderDepthDropsTheFragment) {
  Framebuffer fb(2, 2);
  fb.clear_depth(0.5f);
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::Always;
  st.stencil = stencil_always(StencilOp::IncrWrap).stencil;
  DepthFS fs;
  fs.left = fs.right = kNaN;
  const DrawStats s = draw(fb, st, fullscreen(0.0f), fs);
  EXPECT_EQ(s.fragments_passed, 0u);
  EXPECT_EQ(s.values_sanitized, 4u);
  for (float z : fb.depth_data()) EXPECT_EQ(z, 0.5f);
  for (std::uint8_t v : fb.stencil_data()) EXPECT_EQ(v, 0);
  for (std::uint8_t b : fb.color(0).rgba8()) EXPECT_EQ(b, 0);
}

TEST(FragmentDepth, ShaderDepthIsUsedInTheDepthTest) {
  // The geometry is at window depth 0.5 (NDC 0); the shader writes 0.25 on the left half and
  // 0.75 on the right; the stored depth is 0.6 and the test Less.
  for (bool early : {true, false}) {
    Framebuffer fb(4, 2);
    fb.clear_depth(0.6f);
    DrawState st;
    st.depth.test = true;
    st.depth.func = CompareFunc::Less;
    st.stencil.test = true;
    st.stencil.front.dpfail = StencilOp::Replace;
    st.stencil.front.dppass = StencilOp::Incr;
    st.stencil.front.ref = 9;
    DepthFS fs;
    fs.left = 0.25f;
    fs.right = 0.75f;
    fs.split = 2;
    const DrawStats s = draw(fb, st, fullscreen(0.0f), fs, options(1, early));
    EXPECT_EQ(s.fragments_passed, 4u);
    EXPECT_EQ(s.depth_failed, 4u);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 4; ++x) {
        EXPECT_EQ(fb.depth(x, y), x < 2 ? 0.25f : 0.6f);
        EXPECT_EQ(fb.stencil(x, y), x < 2 ? 1 : 9);
        EXPECT_EQ(byte_at(fb.color(0), x, y, 0), x < 2 ? 255 : 0);
      }
  }
}

TEST(Discard, DiscardedFragmentsWriteNothing) {
  // A discarded fragment has no effect on any buffer (GLSL 4.60 §6.4), stencil included:
  // the tests run after the shader when it may discard.
  for (bool early : {true, false}) {
    Framebuffer fb(4, 2);
    fb.clear_color(0, glm::vec4(0.0f, 0.0f, 1.0f, 0.0f));
    fb.clear_depth(0.75f);
    fb.clear_stencil(3);
    DrawState st;
    st.depth.test = true;
    st.depth.func = CompareFunc::Always;
    st.stencil.test = true;
    st.stencil.front.sfail = st.stencil.front.dpfail = st.stencil.front.dppass = StencilOp::Replace;
    st.stencil.front.ref = 5;
    const DrawStats s = draw(fb, st, fullscreen(0.0f), DiscardEvenFS{glm::vec4(1, 0, 0, 1)}, options(1, early));
    EXPECT_EQ(s.discarded, 4u);
    EXPECT_EQ(s.fragments_passed, 4u);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 4; ++x) {
        const bool kept = x % 2 == 1;
        EXPECT_EQ(byte_at(fb.color(0), x, y, 0), kept ? 255 : 0) << x;
        EXPECT_EQ(byte_at(fb.color(0), x, y, 2), kept ? 0 : 255) << x;
        EXPECT_EQ(fb.stencil(x, y), kept ? 5 : 3) << x;
        if (kept) {
          EXPECT_NEAR(fb.depth(x, y), 0.5f, 1e-6f);
        } else {
          EXPECT_EQ(fb.depth(x, y), 0.75f);
        }
      }
  }
}

TEST(Discard, DiscardWithShaderDepthAndMultipleTargets) {
  FramebufferDesc d = desc(4, 1);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  fb.clear_stencil(3);
  DrawState st;
  st.depth.test = true;
  st.stencil = stencil_always(StencilOp::Zero).stencil;
  const DrawStats s = draw(fb, st, fullscreen(0.0f), DiscardEvenDepthFS{});
  EXPECT_EQ(s.discarded, 2u);
  for (int x = 0; x < 4; ++x) {
    const bool kept = x % 2 == 1;
    EXPECT_EQ(fb.depth(x, 0), kept ? 0.25f : 1.0f);
    EXPECT_EQ(fb.stencil(x, 0), kept ? 0 : 3);
    EXPECT_EQ(fb.color(1).load(x, 0), kept ? glm::vec4(1.0f) : glm::vec4(0.0f));
    EXPECT_EQ(byte_at(fb.color(0), x, 0, 0), kept ? 255 : 0);
  }
}

// =======================================================================================
// process_fragment: the whole per-fragment sequence on one fragment (GL 4.6 chapter 17 order:
// pixel ownership, scissor, stencil, depth, blending, masked writes).

TEST(ProcessFragment, OwnershipAndScissorDropBeforeAnyTest) {
  Framebuffer fb(4, 4);
  DrawState st = stencil_always(StencilOp::IncrWrap);
  const glm::vec4 c(1.0f);
  for (const glm::ivec2 p : {glm::ivec2(-1, 0), glm::ivec2(0, -1), glm::ivec2(4, 0), glm::ivec2(0, 4)}) {
    const FragmentResult r = process_fragment(fb, st, p.x, p.y, 0.5f, true, &c, 1);
    EXPECT_TRUE(r.dropped);
    EXPECT_FALSE(r.written);
  }
  st.raster.scissor_test = true;
  st.raster.scissor.x = 1;
  st.raster.scissor.y = 1;
  st.raster.scissor.width = 2;
  st.raster.scissor.height = 1;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const bool in = (x == 1 || x == 2) && y == 1;
      const FragmentResult r = process_fragment(fb, st, x, y, 0.5f, true, &c, 1);
      EXPECT_EQ(r.dropped, !in) << x << "," << y;
      EXPECT_EQ(r.written, in);
      EXPECT_EQ(fb.stencil(x, y), in ? 1 : 0);
      EXPECT_EQ(byte_at(fb.color(0), x, y, 0), in ? 255 : 0);
    }
  // The scissor rectangle is ignored while the scissor test is off.
  st.raster.scissor_test = false;
  EXPECT_TRUE(process_fragment(fb, st, 3, 3, 0.5f, true, &c, 1).written);
}

TEST(ProcessFragment, DepthIsFinalizedThenTestedThenColoursWritten) {
  FramebufferDesc d = desc(1, 1);
  d.color[1] = ColorFormat::RGBA32F;
  Framebuffer fb(d);
  DrawState st;
  st.depth.test = true;
  st.depth.func = CompareFunc::LEqual;
  const glm::vec4 colors[2] = {glm::vec4(1.0f, 0.0f, 0.0f, 1.0f), glm::vec4(-2.0f, 4.0f, 0.5f, 8.0f)};
  FragmentResult r = process_fragment(fb, st, 0, 0, 1.5f, true, colors, 2);  // clamps to 1.0, 1.0 <= 1.0
  EXPECT_FALSE(r.dropped);
  EXPECT_EQ(r.depth, 1.0f);
  EXPECT_EQ(r.outcome, TestOutcome::Pass);
  EXPECT_TRUE(r.written);
  EXPECT_EQ(byte_at(fb.color(0), 0, 0, 0), 255);
  EXPECT_EQ(fb.color(1).load(0, 0), colors[1]);
  r = process_fragment(fb, st, 0, 0, kNaN, true, colors, 2);
  EXPECT_TRUE(r.dropped);
  EXPECT_EQ(fb.depth(0, 0), 1.0f);
  // Only color_count outputs are written.
  fb.clear_color(1, glm::vec4(0.0f));
  r = process_fragment(fb, st, 0, 0, 0.25f, true, colors, 1);
  EXPECT_TRUE(r.written);
  EXPECT_EQ(fb.depth(0, 0), 0.25f);
  EXPECT_EQ(fb.color(1).load(0, 0), glm::vec4(0.0f));
  // A depth failure writes no colour.
  fb.clear_color(0, glm::vec4(0.0f));
  r = process_fragment(fb, st, 0, 0, 0.75f, true, colors, 2);
  EXPECT_EQ(r.outcome, TestOutcome::DepthFail);
  EXPECT_FALSE(r.written);
  EXPECT_EQ(byte_at(fb.color(0), 0, 0, 0), 0);
  EXPECT_EQ(fb.color(1).load(0, 0), glm::vec4(0.0f));
}

TEST(ProcessFragment, StencilFailureUpdatesStencilOnlyAndBackStateForBackFaces) {
  Framebuffer fb(1, 1);
  fb.clear_stencil(0x20);
  DrawState st;
  st.stencil.test = true;
  st.stencil.front.func = CompareFunc::Always;
  st.stencil.front.dppass = StencilOp::Incr;
  st.stencil.back.func = CompareFunc::Never;
  st.stencil.back.sfail = StencilOp::Invert;
  st.depth.test = true;
  const glm::vec4 c(1.0f);
  FragmentResult r = process_fragment(fb, st, 0, 0, 0.5f, false, &c, 1);
  EXPECT_EQ(r.outcome, TestOutcome::StencilFail);
  EXPECT_FALSE(r.written);
  EXPECT_EQ(fb.stencil(0, 0), 0xDF);
  EXPECT_EQ(fb.depth(0, 0), 1.0f);
  EXPECT_EQ(byte_at(fb.color(0), 0, 0, 0), 0);
  r = process_fragment(fb, st, 0, 0, 0.5f, true, &c, 1);
  EXPECT_TRUE(r.written);
  EXPECT_EQ(fb.stencil(0, 0), 0xE0);
  EXPECT_EQ(fb.depth(0, 0), 0.5f);
}
