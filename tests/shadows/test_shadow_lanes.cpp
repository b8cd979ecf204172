// The lane forms of the receiver shaders (pipeline/fragment_lanes.h) against their per-fragment
// forms: the same bytes, statistics and fragment record at 4 lanes (Simd::Sse2), at 1 lane
// (Simd::Scalar) and through the per-fragment interface, for every shadow policy, over many
// random triangles with a perspective light, for 1 and 3 threads, with early and late tests.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "pipeline/draw.h"
#include "shaders/basic.h"
#include "shaders/pcss_shaders.h"
#include "shaders/shadow_map_shaders.h"
#include "tests/support/wavy_shadow_map.h"

using namespace penumbra;
using namespace penumbra::shaders;

namespace {

// The per-fragment interface of a shader that has both: hides shade<N>, so the pipeline takes
// its per-fragment path (the reference).
template <class FS>
struct PerFragment {
  FS fs;
  auto operator()(const ShadowReceiverVaryings& in, const FragCoord& f, const Quad<ShadowReceiverVaryings>& q) const { return fs(in, f, q); }
};
struct LambertPerFragment {
  LambertFS fs;
  glm::vec4 operator()(const LitVaryings& in, const FragCoord& f) const { return fs(in, f); }
};


std::vector<MeshVertex> random_triangles(std::uint32_t seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-1.0f, 1.0f), size(0.05f, 0.5f);
  std::vector<MeshVertex> verts;
  // Each draw in its own statement: the order in which a call's arguments are evaluated is
  // unspecified (GCC and Clang differ), and the scene must be the same for both compilers.
  auto vec = [&](float ox, float oy, float oz, float sx, float sz) {
    const float x = pos(rng), y = pos(rng), z = pos(rng);
    return glm::vec3(x * sx + ox, y + oy, z * sz + oz);
  };
  for (int i = 0; i < count; ++i) {
    const glm::vec3 c = vec(0.0f, 0.0f, 0.0f, 2.0f, 2.0f);
    const float r = size(rng);
    for (int k = 0; k < 3; ++k) {
      MeshVertex v;
      v.position = c + r * vec(0.0f, 0.0f, 0.0f, 1.0f, 1.0f);
      // Some normals face away from the light (attached shadow, light-facing rejection).
      v.normal = glm::normalize(vec(0.0f, 0.6f, 0.0f, 1.0f, 1.0f));
      verts.push_back(v);
    }
  }
  return verts;
}

struct Frame {
  std::vector<std::uint8_t> color;
  std::vector<float> vis;
  std::vector<float> extra;   // targets 2 and 3: a lane shader must write what FragmentOutput wrote there
  DrawStats stats;
  std::vector<RecordedFragment> record;
};

template <class VS, class FS>
Frame draw(const VS& vs, const FS& fs, const PipelineOptions& o, Topology topo = Topology::Triangles,
           std::optional<glm::ivec2> watch = std::nullopt) {
  static const std::vector<MeshVertex> verts = random_triangles(23, 160);
  FramebufferDesc d;
  d.width = 101;
  d.height = 77;
  d.color = {ColorFormat::RGBA8, ColorFormat::R32F, ColorFormat::RGBA32F, ColorFormat::RGBA32F};
  Framebuffer fb(d);
  fb.clear_color(0, glm::vec4(0.0f));
  fb.clear_color(1, glm::vec4(0.0f));
  fb.clear_color(2, glm::vec4(0.25f));
  fb.clear_color(3, glm::vec4(0.5f));
  fb.clear_depth(1.0f);
  Pipeline p(o);
  DrawRecord rec;
  if (watch) {
    rec.pixel = *watch;
    p.set_record(&rec);
  }
  MeshView<MeshVertex> mesh;
  mesh.vertices = verts;
  mesh.topology = topo;
  DrawState st;
  st.raster.point_size = 3.0f;
  st.depth.test = true;   // overlapping triangles: some fragments fail, some overwrite
  st.depth.func = CompareFunc::Less;
  Frame f;
  f.stats = p.draw(fb, st, mesh, vs, fs);
  f.color = fb.color(0).rgba8();
  f.vis = fb.color(1).floats();
  f.extra = fb.color(2).floats();
  const auto t3 = fb.color(3).floats();
  f.extra.insert(f.extra.end(), t3.begin(), t3.end());
  f.record = rec.fragments;
  return f;
}

ShadowReceiverVS receiver_vs() {
  ShadowReceiverVS vs;
  vs.view_projection = glm::mat4(0.5f, 0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.0f, 0.2f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f);
  // A perspective light looking down -y from above: w varies over each triangle.
  vs.light_view_projection = glm::mat4(0.4f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 1.0f, 0.0f, 0.4f, 0.0f, 0.0f, 0.0f, 0.0f, 0.2f, 3.0f);
  vs.light_view = glm::mat4(1.0f);
  return vs;
}

void expect_same(const Frame& a, const Frame& b, const std::string& what) {
  EXPECT_EQ(a.color, b.color) << what;
  ASSERT_EQ(a.vis.size(), b.vis.size()) << what;
  EXPECT_EQ(std::memcmp(a.vis.data(), b.vis.data(), a.vis.size() * sizeof(float)), 0) << what << ": visibility bits differ";
  ASSERT_EQ(a.extra.size(), b.extra.size()) << what;
  EXPECT_EQ(std::memcmp(a.extra.data(), b.extra.data(), a.extra.size() * sizeof(float)), 0) << what << ": targets 2 and 3 differ";
  EXPECT_EQ(a.stats.quads, b.stats.quads) << what;
  EXPECT_EQ(a.stats.fragments, b.stats.fragments) << what;
  EXPECT_EQ(a.stats.fragments_shaded, b.stats.fragments_shaded) << what;
  EXPECT_EQ(a.stats.fragments_passed, b.stats.fragments_passed) << what;
  EXPECT_EQ(a.stats.depth_failed, b.stats.depth_failed) << what;
  EXPECT_EQ(a.stats.values_sanitized, b.stats.values_sanitized) << what;
  ASSERT_EQ(a.record.size(), b.record.size()) << what;
  for (std::size_t i = 0; i < a.record.size(); ++i) {
    const RecordedFragment &x = a.record[i], &y = b.record[i];
    EXPECT_EQ(x.pixel, y.pixel) << what;
    EXPECT_EQ(x.primitive_id, y.primitive_id) << what;
    EXPECT_EQ(x.barycentric, y.barycentric) << what;
    EXPECT_EQ(x.depth, y.depth) << what;
    EXPECT_EQ(x.outcome, y.outcome) << what;
    EXPECT_EQ(x.shaded, y.shaded) << what;
    EXPECT_EQ(x.written, y.written) << what;
    EXPECT_EQ(std::memcmp(&x.color, &y.color, sizeof x.color), 0) << what << ": recorded colour of fragment " << i;
  }
}

// Lane 4, lane 1 and per-fragment draws of `fs` agree at 1 and 3 threads, with early and late
// tests. Returns the visibility frame (for the callers' checks that the test has teeth).
template <class VS, class FS, class Ref>
Frame check_widths(const VS& vs, const FS& fs, const Ref& ref, const std::string& what, Topology topo = Topology::Triangles) {
  static_assert(detail::FragmentStage<std::decay_t<decltype(vs(MeshVertex{}))>, FS>::kLanes);
  static_assert(!detail::FragmentStage<std::decay_t<decltype(vs(MeshVertex{}))>, Ref>::kLanes);
  Frame first;
  for (int threads : {1, 3})
    for (bool early : {true, false}) {
      PipelineOptions o;
      o.threads = threads;
      o.early_tests = early;
      const std::string w = what + " threads " + std::to_string(threads) + (early ? " early" : " late");
      o.simd = Simd::Sse2;
      const Frame four = draw(vs, fs, o, topo);
      o.simd = Simd::Scalar;
      const Frame one = draw(vs, fs, o, topo);
      const Frame scalar = draw(vs, ref, o, topo);
      expect_same(four, scalar, w + ": 4 lanes vs per-fragment");
      expect_same(one, scalar, w + ": 1 lane vs per-fragment");
      if (threads == 1 && early) first = four;
    }
  return first;
}

std::size_t partly_lit(const Frame& f) {
  std::size_t n = 0;
  for (float v : f.vis) n += v > 0.0f && v < 1.0f;
  return n;
}

}  // namespace

TEST(ShadowLanes, ReceiversAtFourAndOneLanesEqualThePerFragmentShaders) {
  const Texture2D map = testing_support::wavy_shadow_map(67);
  DepthRangePyramid pyramid;
  pyramid.build(map);
  const ShadowReceiverVS vs = receiver_vs();
  const auto lit = [](auto fs, bool reject) { fs.reject_facing_away = reject; return fs; };
  for (bool reject : {true, false}) {
    const std::string r = reject ? " (light-facing rejection)" : " (no rejection)";
    const ShadowedLambertFS<HardShadow> hard = lit(ShadowedLambertFS<HardShadow>{{&map}}, reject);
    const Frame h = check_widths(vs, hard, PerFragment<decltype(hard)>{hard}, "hard" + r);
    EXPECT_GT(h.stats.fragments_shaded, 1500u);
    const ShadowedLambertFS<BilinearShadow> bil = lit(ShadowedLambertFS<BilinearShadow>{{&map}}, reject);
    const std::size_t partial = partly_lit(check_widths(vs, bil, PerFragment<decltype(bil)>{bil}, "bilinear" + r));
    EXPECT_GT(partial, 10u);   // 19 with either compiler
    for (const auto& [n, bilinear] : std::vector<std::pair<int, bool>>{{1, false}, {3, false}, {4, false}, {3, true}, {4, true}, {66, true}}) {
      const ShadowedLambertFS<PcfShadow> pcf = lit(ShadowedLambertFS<PcfShadow>{{&map, n, bilinear}}, reject);
      const Frame f = check_widths(vs, pcf, PerFragment<decltype(pcf)>{pcf}, "pcf " + std::to_string(n) + (bilinear ? " bilinear" : "") + r);
      if (n > 1) { EXPECT_GT(partly_lit(f), 40u) << n; }
    }
  }
  for (const bool poisson : {false, true})
    for (const bool adaptive : {false, true}) {
      PcssShadow pc;
      pc.map = &map;
      pc.pyramid = &pyramid;
      pc.near = 0.5f;
      pc.far = 30.0f;
      pc.extent = 0.6f;
      pc.light_size = 1.5f;
      pc.poisson = poisson;
      pc.adaptive = adaptive;
      const PcssFS pcss{pc};
      const Frame f = check_widths(vs, pcss, PerFragment<PcssFS>{pcss}, std::string("pcss") + (poisson ? " poisson" : "") + (adaptive ? " adaptive" : ""));
      EXPECT_GT(partly_lit(f), 100u);
    }
}

TEST(ShadowLanes, LambertOnTrianglesLinesAndPointsEqualsThePerFragmentShader) {
  LitVS vs;
  vs.view_projection = glm::mat4(0.5f, 0.0f, 0.0f, 0.0f, 0.0f, 0.5f, 0.0f, 0.0f, 0.0f, 0.0f, 0.2f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f);
  LambertFS fs;
  fs.light_position = glm::vec3(0.3f, 2.0f, -0.5f);
  for (Topology t : {Topology::Triangles, Topology::Lines, Topology::Points}) {
    const Frame f = check_widths(vs, fs, LambertPerFragment{fs}, "lambert topology " + std::to_string(static_cast<int>(t)), t);
    EXPECT_GT(f.stats.fragments_passed, t == Topology::Triangles ? 1500u : 100u);
  }
}

// The watched pixel's record (pipeline/record.h) is the same through the lane path: every
// fragment that reached it, its depth, outcome, shading and colour.
TEST(ShadowLanes, WatchedPixelRecordIsTheSameThroughTheLanes) {
  const Texture2D map = testing_support::wavy_shadow_map(67);
  const ShadowReceiverVS vs = receiver_vs();
  const ShadowedLambertFS<PcfShadow> pcf{{&map, 3, false}};
  PipelineOptions o;
  o.threads = 2;
  std::size_t recorded = 0, failed = 0;
  for (int y = 3; y < 77; y += 9)
    for (int x = 2; x < 101; x += 9) {
    const glm::ivec2 px(x, y);
    o.simd = Simd::Sse2;
    const Frame four = draw(vs, pcf, o, Topology::Triangles, px);
    o.simd = Simd::Scalar;
    const Frame one = draw(vs, pcf, o, Topology::Triangles, px);
    const Frame ref = draw(vs, PerFragment<decltype(pcf)>{pcf}, o, Topology::Triangles, px);
    expect_same(four, ref, "watched 4 lanes");
    expect_same(one, ref, "watched 1 lane");
    recorded += four.record.size();
    for (const auto& r : four.record) failed += r.outcome != TestOutcome::Pass;
  }
  EXPECT_GT(recorded, 25u);  // the pixels are reached, some more than once
  EXPECT_GT(failed, 0u);     // and some fragments there fail the depth test
}
