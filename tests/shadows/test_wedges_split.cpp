// Penumbra wedges over a light split into K parts (shadows/wedges_split.h): the parts, the knob's
// refusals, K = 1 equal to the wedges bit for bit, CPU = GS, the skips and the thread count
// changing no byte, the visibility finite and in [0, 1], and on the slabs under a large rect light
// (radius / caster distance 0.5) the penumbra-region error against the ray-traced truth falling
// from K = 1 to 4 to 16; for a sphere, the split converging to accumulation's emitter.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "scene/builtin.h"
#include "shadows/accumulation.h"
#include "shadows/error_metrics.h"
#include "shadows/ground_truth.h"
#include "shadows/penumbra_wedge.h"
#include "shadows/technique.h"
#include "shadows/wedges_split.h"

using namespace penumbra;
using namespace penumbra::shadows;

namespace {

constexpr int kW = 160, kH = 120;

// The slabs with the light's radius set to `ratio` x the caster distance (d: the light centre to
// the casters' box centre; the rect a square of side 2r), as app/bench_large_lights.cpp sets it.
scene::Scene large_light_slabs(LightShape shape, float ratio) {
  scene::Scene sc = scene::make_builtin_scene("slabs");
  const PreparedScene ps = prepare(sc);
  const float r = ratio * glm::length(ps.light.position - caster_bounds(ps).centre());
  sc.light.shape = shape;
  sc.light.radius = r;
  sc.light.size = glm::vec2(2.0f * r);
  return sc;
}

struct Rendered {
  Framebuffer fb = make_frame_buffer(kW, kH);
  PassTimes times;
  FrameStats stats;
};

// One frame of the registry's technique `algo` with `knobs`, as the command line renders it.
std::unique_ptr<Rendered> render(const PreparedScene& ps, const std::string& algo, const KnobValues& knobs, int threads = 2,
                                 bool touched_clears = true) {
  const TechniqueInfo* info = find_technique(algo);
  EXPECT_NE(info, nullptr) << algo;
  auto out = std::make_unique<Rendered>();
  if (!info) return out;
  std::unique_ptr<Technique> t = info->make();
  t->configure(knobs);
  t->prepare(ps);
  Pipeline p(PipelineOptions{.threads = threads});
  FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  fo.clear_touched_only = touched_clears;
  TechniqueFrame f{p, out->fb, ps, fo, out->times, out->stats};
  t->render(f);
  return out;
}

KnobValues split_knobs(int k, const std::string& extrude = "gs") {
  KnobValues v;
  v.set("--split", k);
  v.set("--extrude", extrude);
  return v;
}

bool same_floats(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

double stat(const Rendered& r, const std::string& key) {
  for (const auto& [k, v] : r.stats.values)
    if (k == key) return v;
  ADD_FAILURE() << "no stat " << key;
  return -1.0;
}

}  // namespace

TEST(WedgesSplit, PartsTileTheRectAndShrinkTheSphere) {
  AreaLight rect;
  rect.shape = LightShape::Rect;
  rect.centre = {1.0f, 5.0f, -2.0f};
  rect.size = {2.0f, 1.0f};
  rect.normal = {0.0f, -1.0f, 0.0f};
  rect.tangent = {1.0f, 0.0f, 0.0f};
  const std::vector<WedgeLightPart> parts = split_light(rect, glm::vec3(0.0f), 4);
  ASSERT_EQ(parts.size(), 4u);
  // Row by row: (i, j) = (0, 0), (1, 0), (0, 1), (1, 1); each a w/2 x h/2 rect at its cell centre.
  const glm::vec3 t = rect.tangent, b = rect.bitangent();
  const float du[4] = {-0.5f, 0.5f, -0.5f, 0.5f}, dv[4] = {-0.25f, -0.25f, 0.25f, 0.25f};
  for (int k = 0; k < 4; ++k) {
    const WedgeLightPart& part = parts[static_cast<std::size_t>(k)];
    EXPECT_EQ(part.weight, 0.25f);
    EXPECT_EQ(part.light.shape, LightShape::Rect);
    EXPECT_EQ(part.light.size, glm::vec2(1.0f, 0.5f));
    EXPECT_EQ(part.light.normal, rect.normal);
    EXPECT_EQ(part.light.tangent, rect.tangent);
    EXPECT_LT(glm::length(part.light.centre - (rect.centre + du[k] * t + dv[k] * b)), 1e-6f) << k;
  }
  // The sphere: K disks of radius r / n centred on the disk facing the reference, weight 1/K.
  AreaLight sphere;
  sphere.centre = {0.0f, 6.0f, 0.0f};
  sphere.radius = 1.2f;
  const std::vector<WedgeLightPart> sp = split_light(sphere, glm::vec3(0.0f), 9);
  ASSERT_EQ(sp.size(), 9u);
  float weights = 0.0f;
  for (const WedgeLightPart& part : sp) {
    EXPECT_EQ(part.light.shape, LightShape::Sphere);
    EXPECT_FLOAT_EQ(part.light.radius, 0.4f);
    weights += part.weight;
    // On the disk facing the reference (straight below): y stays the centre's, within the radius.
    EXPECT_NEAR(part.light.centre.y, 6.0f, 1e-6f);
    EXPECT_LT(glm::length(part.light.centre - sphere.centre), sphere.radius);
  }
  EXPECT_NEAR(weights, 1.0f, 1e-6f);
  // The middle cell's centre is the light's centre.
  EXPECT_LT(glm::length(sp[4].light.centre - sphere.centre), 1e-6f);
  // K = 1 is the whole light.
  const std::vector<WedgeLightPart> one = split_light(sphere, glm::vec3(0.0f), 1);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].weight, 1.0f);
  EXPECT_EQ(one[0].light.centre, sphere.centre);
  EXPECT_EQ(one[0].light.radius, sphere.radius);
}

TEST(WedgesSplit, OnlySquaresAreAccepted) {
  for (int k : {1, 4, 9, 16, 25, 36, 49, 64}) EXPECT_EQ(split_side(k) * split_side(k), k);
  for (int k : {0, 2, 3, 8, 12, 15, 65, 81, -4}) {
    try {
      (void)split_side(k);
      ADD_FAILURE() << k << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--split: " + std::to_string(k) + " is not a square"), std::string::npos) << e.what();
    }
  }
  // Through the knob: refused when configured, naming the flag and the value.
  const TechniqueInfo* info = find_technique("wedges-split");
  ASSERT_NE(info, nullptr);
  std::unique_ptr<Technique> t = info->make();
  KnobValues v;
  v.set("--split", 8);
  try {
    t->configure(v);
    ADD_FAILURE() << "--split 8 was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--split: 8 is not a square"), std::string::npos) << e.what();
  }
  v.set("--split", 65);   // outside the range
  EXPECT_THROW(t->configure(v), std::invalid_argument);
  v.set("--split", 16);
  EXPECT_NO_THROW(t->configure(v));
}

// K = 1: one part, the whole light, weight 1: the wedges' visibility and image, bit for bit.
TEST(WedgesSplit, OnePartIsTheWedgesBitForBit) {
  for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
    for (const float ratio : {0.1f, 0.5f}) {
      const PreparedScene ps = prepare(large_light_slabs(shape, ratio));
      for (const char* ex : {"gs", "cpu"}) {
        KnobValues wk;
        wk.set("--extrude", std::string(ex));
        const auto wedges = render(ps, "wedges", wk);
        const auto split = render(ps, "wedges-split", split_knobs(1, ex));
        const std::string where = std::string(shape == LightShape::Rect ? "rect" : "sphere") + " ratio " + std::to_string(ratio) + " " + ex;
        EXPECT_TRUE(same_floats(wedges->fb.color(1).floats(), split->fb.color(1).floats())) << where;
        EXPECT_TRUE(wedges->fb.color(0).rgba8() == split->fb.color(0).rgba8()) << where;
        EXPECT_EQ(stat(*split, "parts"), 1.0);
        EXPECT_EQ(stat(*split, "wedges"), stat(*wedges, "wedges")) << where;
      }
    }
  }
  // And the default bunny scene.
  const PreparedScene ps = prepare(scene::make_builtin_scene("bunny"));
  EXPECT_TRUE(same_floats(render(ps, "wedges", {})->fb.color(1).floats(), render(ps, "wedges-split", split_knobs(1))->fb.color(1).floats()));
}

// CPU = GS, every skip off, 1 and 3 threads: the same bytes; finite and in [0, 1].
TEST(WedgesSplit, CpuEqualsGsAndSkipsAndThreadsChangeNothing) {
  for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
    const PreparedScene ps = prepare(large_light_slabs(shape, 0.3f));
    const auto gs = render(ps, "wedges-split", split_knobs(4, "gs"));
    const std::vector<float> v = gs->fb.color(1).floats();
    const char* name = shape == LightShape::Rect ? "rect" : "sphere";
    EXPECT_TRUE(same_floats(v, render(ps, "wedges-split", split_knobs(4, "cpu"))->fb.color(1).floats())) << name << ": CPU != GS";
    KnobValues off = split_knobs(4);
    off.set("--no-wedge-plane-rejection", true);
    off.set("--no-caster-culling", true);
    EXPECT_TRUE(same_floats(v, render(ps, "wedges-split", off)->fb.color(1).floats())) << name << ": skips";
    EXPECT_TRUE(same_floats(v, render(ps, "wedges-split", split_knobs(4), 2, false)->fb.color(1).floats())) << name << ": touched clears";
    const auto one = render(ps, "wedges-split", split_knobs(4), 1);
    const auto three = render(ps, "wedges-split", split_knobs(4), 3);
    EXPECT_TRUE(same_floats(v, one->fb.color(1).floats())) << name << ": 1 thread";
    EXPECT_TRUE(same_floats(v, three->fb.color(1).floats())) << name << ": 3 threads";
    EXPECT_TRUE(gs->fb.color(0).rgba8() == three->fb.color(0).rgba8()) << name;
    std::size_t soft = 0;
    for (float x : v) {
      ASSERT_TRUE(std::isfinite(x)) << name;
      ASSERT_GE(x, 0.0f) << name;
      ASSERT_LE(x, 1.0f) << name;
      soft += x > 0.0f && x < 1.0f;
    }
    EXPECT_GT(soft, 100u) << name << ": a penumbra";
    // The pass times: one entry per pass, the parts' times summed.
    std::vector<std::string> names;
    for (const auto& [n, ms] : gs->times.ms) names.push_back(n);
    EXPECT_EQ(names, (std::vector<std::string>{"depth_prepass", "umbra", "wedges", "lit"}));
    EXPECT_EQ(stat(*gs, "parts"), 4.0);
    // Four parts, each with its own silhouette: more wedges than the one light's.
    EXPECT_GT(stat(*gs, "wedges"), 2.0 * stat(*render(ps, "wedges-split", split_knobs(1)), "wedges")) << name;
  }
}

// On the slabs (overlapping penumbrae) under a rect light of radius 0.5 x the caster distance,
// the error against the truth where the penumbra is (penumbra_mask) falls as the parts shrink:
// the rect's parts partition it exactly, so each part's two wedge approximations (one
// silhouette, penumbrae added) shrink with it.
TEST(WedgesSplit, RectErrorInThePenumbraFallsWithK) {
  const PreparedScene ps = prepare(large_light_slabs(LightShape::Rect, 0.5f));
  const GroundTruth gt(ps);
  const AreaLight light = area_light_from(ps.light, caster_bounds(ps).centre());
  const CameraMatrices cam = camera_matrices_infinite(ps.camera, kW, kH);
  double last = 1.0;
  ErrorMetrics first{};
  std::unique_ptr<VisibilityImage> truth;
  std::vector<std::uint8_t> mask;
  for (int k : {1, 4, 16}) {
    const auto r = render(ps, "wedges-split", split_knobs(k));
    if (!truth) {
      truth = std::make_unique<VisibilityImage>(gt.visibility(r->fb, cam, light, 1024, 1));
      mask = penumbra_mask(*truth, r->fb.depth_data().data());
    }
    const ErrorMetrics m = compare_visibility(r->fb.color(1).floats().data(), truth->visibility.data(), mask, kW, kH);
    std::printf("rect r/d 0.5, K = %d: penumbra mae %.4f, p99 %.3f, max %.3f over %zu px\n", k, m.mae, m.p99, m.max_err, m.pixels);
    ASSERT_GT(m.pixels, 500u) << "a penumbra region to measure";
    if (k == 1) first = m;
    EXPECT_LT(m.mae, last) << "K = " << k;
    last = m.mae;
  }
  // Not a rounding-level change: K = 16 at most half the error of the unsplit wedges.
  EXPECT_LT(last, 0.5 * first.mae);
}

// A sphere's parts are disks facing each point, centred on the disk facing the casters' centre:
// as K grows the sum approaches accumulation (whose points lie on that same disk), closer at
// K = 16 than the unsplit wedges are.
TEST(WedgesSplit, SphereSplitApproachesAccumulationsEmitter) {
  const PreparedScene ps = prepare(large_light_slabs(LightShape::Sphere, 0.5f));
  KnobValues acc;
  acc.set("--samples", 256);
  const std::vector<float> ref = render(ps, "accum", acc)->fb.color(1).floats();
  std::vector<double> err;
  for (int k : {1, 16}) {
    const auto r = render(ps, "wedges-split", split_knobs(k));
    const std::vector<float> v = r->fb.color(1).floats();
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (!(ref[i] > 0.0f && ref[i] < 1.0f)) continue;   // accumulation's penumbra
      sum += std::abs(double(v[i]) - double(ref[i]));
      ++n;
    }
    ASSERT_GT(n, 500u);
    err.push_back(sum / double(n));
    std::printf("sphere r/d 0.5, K = %d: mean |split - accum 256| over accum's penumbra %.4f (%zu px)\n", k, err.back(), n);
  }
  EXPECT_LT(err[1], 0.5 * err[0]);
}
