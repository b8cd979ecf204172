// `penumbra explain` (app/explain_command.h, shadows/explain.h): for every algorithm on the
// bunny, at a lit, an umbra and a penumbra pixel (chosen from the wedges' visibility, a soft
// answer, on the floor), the technique's account adds up, to the last bit, to the visibility
// the frame holds there, which is the value an unwatched render writes to its --visibility EXR;
// the history names the passes and the fragments; bad pixels are refused with a clear message.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "app/explain_command.h"
#include "app/render_algo.h"
#include "pipeline/image_io.h"
#include "scene/load.h"
#include "shadows/frame.h"
#include "shadows/technique.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 160, kH = 120;

struct Frame {
  Framebuffer fb = shadows::make_frame_buffer(kW, kH);
};

app::AlgoArgs args(const std::string& algo) {
  app::AlgoArgs a;
  a.algo = algo;
  a.shadow_res = 512;
  a.samples = 16;
  return a;
}

// The unwatched frame's visibility buffer, as `render --visibility` writes it.
std::vector<float> visibility_of(const std::string& algo) {
  static const scene::Scene sc = scene::make_default_scene();
  static const shadows::PreparedScene ps = shadows::prepare(sc);
  Framebuffer fb = shadows::make_frame_buffer(kW, kH);
  shadows::FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  Pipeline p(PipelineOptions{.threads = 2});
  shadows::PassTimes t;
  app::FrameStats st;
  app::TechniqueState state;
  app::render_algorithm(p, fb, ps, sc, args(algo), fo, t, st, state);
  const fs::path exr = fs::path(PENUMBRA_TEST_OUT_DIR) / "explain" / (algo + ".exr");
  fs::create_directories(exr.parent_path());
  write_exr(exr.string(), fb.color(1));
  const Image im = read_image(exr.string());
  return im.pixels;
}

app::ExplainOptions options(const std::string& algo, glm::ivec2 pixel = {kW / 2, kH / 2}) {
  app::ExplainOptions o;
  o.algo = args(algo);
  o.width = kW;
  o.height = kH;
  o.threads = 2;
  o.pixel = pixel;
  return o;
}

struct Pixels {
  glm::ivec2 lit{-1}, umbra{-1}, penumbra{-1};
};

// From the wedges' visibility: floor pixels (the lower rows) fully lit, fully shadowed and
// half-shadowed; each the first in scan order.
Pixels choose_pixels() {
  const std::vector<float> v = visibility_of("wedges");
  Pixels p;
  for (int y = 2; y < kH / 3; ++y)
    for (int x = 2; x < kW - 2; ++x) {
      const float s = v[static_cast<std::size_t>(y) * kW + x];
      if (s == 1.0f && p.lit.x < 0 && x > kW / 2) p.lit = {x, y};
      if (s == 0.0f && p.umbra.x < 0) p.umbra = {x, y};
      if (s > 0.3f && s < 0.7f && p.penumbra.x < 0) p.penumbra = {x, y};
    }
  return p;
}

}  // namespace

TEST(Explain, EveryAccountAddsUpToTheVisibilityBufferAtLitUmbraAndPenumbraPixels) {
  static const scene::Scene sc = scene::make_default_scene();
  const Pixels px = choose_pixels();
  ASSERT_GE(px.lit.x, 0);
  ASSERT_GE(px.umbra.x, 0);
  ASSERT_GE(px.penumbra.x, 0);
  for (const std::string& algo : app::algorithm_names()) {
    const std::vector<float> exr = visibility_of(algo);
    for (const auto& [what, pixel] : {std::pair{"lit", px.lit}, std::pair{"umbra", px.umbra}, std::pair{"penumbra", px.penumbra}}) {
      app::ExplainOptions o = options(algo, pixel);
      const app::ExplainResult r = app::explain_pixel(sc, o);
      const float want = exr[static_cast<std::size_t>(pixel.y) * kW + pixel.x];
      const std::string where = algo + " at the " + what + " pixel " + std::to_string(pixel.x) + "," + std::to_string(pixel.y);
      EXPECT_TRUE(r.reached) << where;
      // Bit for bit: the watched frame's buffer, the account and the unwatched EXR.
      EXPECT_EQ(std::memcmp(&r.visibility, &want, sizeof(float)), 0) << where << ": watched " << r.visibility << ", EXR " << want;
      EXPECT_EQ(std::memcmp(&r.account.visibility, &want, sizeof(float)), 0)
          << where << ": the account says " << r.account.visibility << ", the EXR " << want << "\n"
          << app::explain_text(r, o);
      ASSERT_FALSE(r.account.lines.empty()) << where;
      // Every pass of the technique is in the history, and the lit surface's fragment with it.
      const std::string text = app::explain_text(r, o);
      for (const auto& p : r.passes) EXPECT_NE(text.find("pass " + p.name + ":"), std::string::npos) << where << ": " << p.name;
      const nlohmann::ordered_json j = app::explain_json(r, o);
      EXPECT_EQ(j["visibility"].get<float>(), want) << where;
      EXPECT_EQ(j["passes"].size(), r.passes.size()) << where;
    }
  }
}

TEST(Explain, TheTechniquesReasonInTheirOwnTerms) {
  static const scene::Scene sc = scene::make_default_scene();
  const Pixels px = choose_pixels();
  auto run = [&](const std::string& algo, glm::ivec2 pixel) {
    app::ExplainOptions o = options(algo, pixel);
    return app::explain_pixel(sc, o);
  };
  auto value = [](const app::ExplainResult& r, const std::string& key) {
    for (const auto& [k, v] : r.account.values)
      if (k == key) return v;
    ADD_FAILURE() << "no value '" << key << "'";
    return -1.0;
  };
  // Volumes: the umbra pixel's count is not 0, the lit pixel's is.
  for (const char* sv : {"sv-zpass", "sv-zfail"}) {
    EXPECT_NE(value(run(sv, px.umbra), "count"), 0.0) << sv;
    EXPECT_EQ(value(run(sv, px.lit), "count"), 0.0) << sv;
  }
  // PCF: taps lit over taps is the visibility; the umbra has none lit.
  const app::ExplainResult pcf = run("pcf", px.penumbra);
  EXPECT_FLOAT_EQ(static_cast<float>(value(pcf, "taps_lit") / value(pcf, "taps")), pcf.visibility);
  // Where PCF's own visibility is 0 (the wedges' umbra pixel may lie in PCF's filtered edge),
  // no tap is lit.
  // (A surface facing away is 0 without a lookup: light-facing rejection.)
  const std::vector<float> pv = visibility_of("pcf");
  int dark_pixels = 0;
  for (int y = 2; y < kH / 3 && dark_pixels < 3; ++y)
    for (int x = 2; x < kW - 2 && dark_pixels < 3; ++x) {
      if (pv[static_cast<std::size_t>(y) * kW + x] != 0.0f) continue;
      const app::ExplainResult pd = run("pcf", {x, y});
      if (value(pd, "n_dot_l") <= 0.0) continue;
      ++dark_pixels;
      app::ExplainOptions po;
      po.algo = args("pcf");
      EXPECT_EQ(value(pd, "taps_lit"), 0.0) << app::explain_text(pd, po);
    }
  EXPECT_EQ(dark_pixels, 3);
  // PCSS: blockers found at the penumbra pixel, with a positive penumbra width.
  const app::ExplainResult pcss = run("pcss", px.penumbra);
  EXPECT_GT(value(pcss, "blockers"), 0.0);
  EXPECT_GT(value(pcss, "penumbra_width"), 0.0);
  // Accumulation: samples lit of 16 times 1/16 is the visibility (powers of two: exact).
  const app::ExplainResult acc = run("accum", px.penumbra);
  EXPECT_EQ(value(acc, "samples"), 16.0);
  EXPECT_EQ(static_cast<float>(value(acc, "samples_lit") / 16.0), acc.visibility);
  EXPECT_GT(value(acc, "samples_lit"), 0.0);
  EXPECT_LT(value(acc, "samples_lit"), 16.0);
  // Wedges: at the penumbra pixel some wedge contributed.
  EXPECT_GT(value(run("wedges", px.penumbra), "wedges"), 0.0);
  // Split wedges (4 parts by default): four parts, each with its umbra pass, and wedges of some.
  const app::ExplainResult split = run("wedges-split", px.penumbra);
  EXPECT_EQ(value(split, "parts"), 4.0);
  EXPECT_GT(value(split, "wedges"), 0.0);
  int part_lines = 0;
  for (const auto& l : split.account.lines) part_lines += l.rfind("part ", 0) == 0 && l.find(" of 4: umbra value ") != std::string::npos;
  EXPECT_EQ(part_lines, 4);
}

TEST(Explain, BadPixelsAreRefusedAndAnEmptyPixelIsSaidSo) {
  static const scene::Scene sc = scene::make_default_scene();
  app::ExplainOptions o = options("pcf", {kW, 3});
  try {
    (void)app::explain_pixel(sc, o);
    FAIL() << "a pixel outside the image was explained";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("outside the 160x120 image"), std::string::npos) << e.what();
  }
  EXPECT_THROW(app::parse_pixel("12"), std::invalid_argument);
  EXPECT_THROW(app::parse_pixel("1,x"), std::invalid_argument);
  EXPECT_EQ(app::parse_pixel("3,4"), glm::ivec2(3, 4));
  // The top row is sky: nothing reached it, and the text says so.
  o.pixel = {kW / 2, kH - 1};
  const app::ExplainResult r = app::explain_pixel(sc, o);
  EXPECT_FALSE(r.reached);
  EXPECT_NE(app::explain_text(r, o).find("no primitive reached this pixel"), std::string::npos);

  // The command line: a clear error and a non-zero exit.
  std::vector<std::string> args_v = {"penumbra", "explain", "--algo", "pcf", "--res", "64x48", "--pixel", "64,0"};
  std::vector<char*> argv;
  for (auto& s : args_v) argv.push_back(s.data());
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const int code = app::run_cli(static_cast<int>(argv.size()), argv.data());
  (void)::testing::internal::GetCapturedStdout();
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 1);
  EXPECT_NE(err.find("--pixel 64,0 is outside the 64x48 image"), std::string::npos) << err;
}

TEST(Explain, PrimitiveShowsItsAdjacencyItsSilhouetteEdgesAndWhatTheGeometryShaderEmitted) {
  static const scene::Scene sc = scene::make_default_scene();
  const shadows::PreparedScene ps = shadows::prepare(sc);
  int caster = -1;
  for (std::size_t i = 0; i < ps.objects.size() && caster < 0; ++i)
    if (!ps.objects[i].adjacency.empty()) caster = static_cast<int>(i);
  ASSERT_GE(caster, 0);
  const shadows::DrawableObject& o = ps.objects[static_cast<std::size_t>(caster)];
  // The light as a point (the default scene's is one) in double: an oracle for facing.
  ASSERT_NE(ps.light.type, scene::LightType::Directional);
  const glm::dvec3 L(ps.light.position);
  // The cosine between the triangle's normal and the direction to the light from its centroid.
  auto faces = [&](glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    return glm::dot(glm::normalize(glm::cross(b - a, c - a)), glm::normalize(L - (a + b + c) / 3.0));
  };
  auto world = [&](std::uint32_t t, int k) { return glm::dvec3(o.model * glm::vec4(o.caster_vertices()[o.adjacency[6 * t + k]].position, 1.0f)); };
  // Every 61st triangle, and the first five that the oracle finds clearly on the silhouette.
  std::vector<std::uint32_t> tris;
  for (std::uint32_t t = 0; t < o.silhouette_candidates; t += 61) tris.push_back(t);
  int found = 0;
  for (std::uint32_t t = 0; t < o.silhouette_candidates && found < 5; ++t) {
    if (faces(world(t, 0), world(t, 2), world(t, 4)) < 1e-3) continue;
    for (int e = 0; e < 3; ++e)
      if (faces(world(t, 2 * e), world(t, 2 * e + 1), world(t, (2 * e + 2) % 6)) < -1e-3) {
        tris.push_back(t);
        ++found;
        break;
      }
  }
  ASSERT_EQ(found, 5);
  int checked = 0, with_silhouette = 0;
  for (const std::uint32_t t : tris) {
    app::ExplainOptions opt = options("sv-zfail", {kW / 2, kH / 2});
    opt.primitive = t;
    const app::ExplainResult r = app::explain_pixel(sc, opt);
    ASSERT_TRUE(r.primitive);
    const shadows::AdjacencyPrimitive& a = *r.primitive;
    glm::dvec3 w[6];
    for (int k = 0; k < 6; ++k) {
      w[k] = world(t, k);
      EXPECT_EQ(glm::vec3(w[k]), a.world[static_cast<std::size_t>(k)]) << "triangle " << t << " vertex " << k;
    }
    const double f = faces(w[0], w[2], w[4]);
    if (std::abs(f) < 1e-3) continue;   // grazing: the oracle's rounding is not the shader's
    ++checked;
    EXPECT_EQ(a.facing > 0.0f, f > 0.0) << "triangle " << t;
    int silhouettes = 0;
    for (int e = 0; e < 3; ++e) {
      const double n = faces(w[2 * e], w[2 * e + 1], w[(2 * e + 2) % 6]);
      if (std::abs(n) < 1e-3) continue;
      EXPECT_EQ(a.silhouette[static_cast<std::size_t>(e)], f > 0.0 && n <= 0.0) << "triangle " << t << " edge " << e;
    }
    for (bool s : a.silhouette) silhouettes += s ? 1 : 0;
    with_silhouette += silhouettes > 0;
    // z-fail draws the volumes in one geometry-shader draw of the caster: both caps and a quad
    // (two triangles) per silhouette edge when the triangle faces the light, nothing otherwise.
    ASSERT_EQ(r.history.emitted.size(), 1u) << "triangle " << t;
    EXPECT_EQ(r.history.emitted[0].pass, "volumes");
    EXPECT_EQ(r.history.emitted[0].primitives.size(), a.facing > 0.0f ? static_cast<std::size_t>(2 + 2 * silhouettes) : 0u)
        << "triangle " << t;
  }
  EXPECT_GE(checked, 30);
  EXPECT_GE(with_silhouette, 5);
  app::ExplainOptions bad = options("sv-zfail");
  bad.primitive = static_cast<std::uint32_t>(o.silhouette_candidates);
  EXPECT_THROW((void)app::explain_pixel(sc, bad), std::invalid_argument);
}

TEST(Explain, PrimitivesThatCoveredThePixelButLeftNoFragmentAreNamed) {
  // A pixel on the bunny: its triangles behind the visible one cover the pixel too, and the lit
  // pass culls them as back faces; the history says so.
  static const scene::Scene sc = scene::make_default_scene();
  app::ExplainOptions o = options("pcf");
  bool seen = false;
  for (int x = kW / 2 - 10; x <= kW / 2 + 10 && !seen; x += 5) {
    o.pixel = {x, kH / 2};
    const app::ExplainResult r = app::explain_pixel(sc, o);
    const std::string text = app::explain_text(r, o);
    if (text.find("covers the pixel centre but was culled (back-facing, cull mode Back)") == std::string::npos) continue;
    seen = true;
    const nlohmann::ordered_json j = app::explain_json(r, o);
    bool in_json = false;
    for (const auto& p : j["passes"])
      for (const auto& d : p["draws"])
        for (const auto& l : d["no_fragment"]) in_json = in_json || l.get<std::string>().find("culled") != std::string::npos;
    EXPECT_TRUE(in_json);
  }
  EXPECT_TRUE(seen) << "no pixel near the frame's centre showed a culled back face of the bunny";
}

namespace {

// Moller-Trumbore in double: whether the segment origin -> target (t in [0, 1]) meets the
// triangle, within a relative tolerance (an oracle apart from Embree).
bool segment_hits(glm::dvec3 o, glm::dvec3 target, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
  const glm::dvec3 d = target - o, e1 = b - a, e2 = c - a;
  const glm::dvec3 p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const glm::dvec3 s = o - a;
  const double u = glm::dot(s, p) * inv;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) * inv, t = glm::dot(e2, q) * inv;
  constexpr double tol = 1e-4;
  return u >= -tol && v >= -tol && u + v <= 1.0 + tol && t >= -tol && t <= 1.0 + tol;
}

}  // namespace

TEST(Explain, TheTruthsRaysAddUpToItsImageAndNameTheTrianglesThatBlockThem) {
  // The command line's bunny (`--scene bunny`, not the library's default scene).
  static const scene::Scene sc = scene::load_scene("bunny", scene::SceneOptions{});
  const shadows::PreparedScene ps = shadows::prepare(sc);
  constexpr int kSamples = 64;
  // Shadow maps and volumes draw the camera with different far planes (technique_camera).
  for (const std::string algo : {"pcf", "sv-zfail"}) {
    // `render --truth-visibility`: the truth of that frame's camera, as an EXR.
    const fs::path exr = fs::path(PENUMBRA_TEST_OUT_DIR) / "explain" / ("truth_" + algo + ".exr");
    fs::create_directories(exr.parent_path());
    std::vector<std::string> args_v = {"penumbra", "render", "--algo", algo, "--res", std::to_string(kW) + "x" + std::to_string(kH),
                                       "--shadow-res", "512", "--threads", "2", "--out",
                                       (exr.parent_path() / ("truth_" + algo + ".png")).string(), "--truth-visibility", exr.string(),
                                       "--truth-samples", std::to_string(kSamples)};
    std::vector<char*> argv;
    for (auto& s : args_v) argv.push_back(s.data());
    ::testing::internal::CaptureStdout();
    ASSERT_EQ(app::run_cli(static_cast<int>(argv.size()), argv.data()), 0);
    (void)::testing::internal::GetCapturedStdout();
    const Image truth = read_image(exr.string());
    ASSERT_EQ(truth.width, kW);
    ASSERT_EQ(truth.channels, 1);
    // From the truth itself: floor pixels (the lower rows) lit, in the umbra and in the penumbra.
    Pixels px;
    for (int y = 2; y < kH / 3; ++y)
      for (int x = 2; x < kW - 2; ++x) {
        const float v = truth.pixels[static_cast<std::size_t>(y) * kW + x];
        if (v == 1.0f && px.lit.x < 0 && x > kW / 2) px.lit = {x, y};
        if (v == 0.0f && px.umbra.x < 0) px.umbra = {x, y};
        if (v > 0.3f && v < 0.7f && px.penumbra.x < 0) px.penumbra = {x, y};
      }
    ASSERT_GE(px.lit.x, 0) << algo;
    ASSERT_GE(px.umbra.x, 0) << algo;
    ASSERT_GE(px.penumbra.x, 0) << algo;
    for (const auto& [what, pixel] : {std::pair{"lit", px.lit}, std::pair{"umbra", px.umbra}, std::pair{"penumbra", px.penumbra}}) {
      app::ExplainOptions o = options(algo, pixel);
      o.algo = args(algo);
      o.algo.samples = 64;   // the command line's default (accum only)
      o.truth = true;
      o.truth_samples = kSamples;
      const app::ExplainResult r = app::explain_pixel(sc, o);
      const std::string where = algo + " at the " + what + " pixel " + std::to_string(pixel.x) + "," + std::to_string(pixel.y);
      ASSERT_TRUE(r.truth) << where;
      const shadows::PixelTruth& t = *r.truth;
      ASSERT_TRUE(t.surface) << where;
      const float want = truth.pixels[static_cast<std::size_t>(pixel.y) * kW + pixel.x];
      EXPECT_EQ(std::memcmp(&t.visibility, &want, sizeof(float)), 0) << where << ": explain " << t.visibility << ", EXR " << want;
      ASSERT_EQ(t.rays.size(), static_cast<std::size_t>(kSamples)) << where;
      int lit = 0;
      for (const auto& ray : t.rays) lit += ray.lit ? 1 : 0;
      EXPECT_EQ(lit, t.lit) << where;
      EXPECT_EQ(static_cast<float>(lit) / kSamples, t.visibility) << where;
      if (std::string(what) == "lit") {
        EXPECT_EQ(lit, kSamples) << where;
      }
      if (std::string(what) == "umbra") {
        EXPECT_EQ(lit, 0) << where;
      }
      if (std::string(what) == "penumbra") {
        EXPECT_GT(lit, 0) << where;
        EXPECT_LT(lit, kSamples) << where;
      }
      // Every blocked ray names a triangle that the segment to its emitter point really meets.
      for (const auto& ray : t.rays) {
        if (ray.lit) continue;
        ASSERT_GE(ray.object, 0) << where;
        const shadows::DrawableObject& ob = ps.objects[static_cast<std::size_t>(ray.object)];
        ASSERT_LT(3 * ray.triangle + 2, ob.indices.size()) << where;
        glm::dvec3 v[3];
        for (int k = 0; k < 3; ++k)
          v[k] = glm::dvec3(ob.model * glm::vec4(ob.vertices[ob.indices[3 * ray.triangle + static_cast<std::uint32_t>(k)]].position, 1.0f));
        EXPECT_TRUE(segment_hits(glm::dvec3(t.origin), glm::dvec3(ray.target), v[0], v[1], v[2]))
            << where << ": object " << ray.object << " triangle " << ray.triangle;
      }
      const std::string text = app::explain_text(r, o);
      EXPECT_NE(text.find(std::to_string(lit) + " of " + std::to_string(kSamples) + " rays lit"), std::string::npos) << text;
      const nlohmann::ordered_json j = app::explain_json(r, o);
      EXPECT_EQ(j["truth"]["visibility"].get<float>(), want) << where;
      EXPECT_EQ(j["truth"]["rays"].size(), static_cast<std::size_t>(kSamples)) << where;
    }
  }
}
