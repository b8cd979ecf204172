// `penumbra bench --blocks large-lights` (app/bench_large_lights.h) on a tiny frame: every row
// runs, the CSV and Markdown have their rows and columns, the errors are finite visibility
// differences, the heat maps and contact sheets are written, and the orderings that physics
// dictates hold. And the slabs scene is what it is for: the two slabs' penumbrae overlap.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <glm/matrix.hpp>

#include "shaders/camera_depth.h"
#include "app/bench_command.h"
#include "app/bench_large_lights.h"
#include "app/render_algo.h"
#include "pipeline/image_io.h"
#include "scene/builtin.h"
#include "shadows/ground_truth.h"
#include "shadows/shadow_map.h"
#include "testing/golden.h"
#include "tests/support/text_lines.h"

using namespace penumbra;

namespace {

using testing_support::lines_of;
using testing_support::split;

const app::LargeLightRow& find(const app::LargeLightsResult& r, const std::string& scene, scene::LightShape shape, double ratio,
                               const std::string& algo) {
  for (const auto& row : r.rows)
    if (row.scene == scene && row.shape == shape && row.ratio == ratio && row.algo == algo) return row;
  throw std::runtime_error("no row " + scene + " " + algo);
}

// The same by the entry's label ("wedges-split --split 16").
const app::LargeLightRow& find_label(const app::LargeLightsResult& r, const std::string& scene, scene::LightShape shape, double ratio,
                                     const std::string& label) {
  for (const auto& row : r.rows)
    if (row.scene == scene && row.shape == shape && row.ratio == ratio && row.label == label) return row;
  throw std::runtime_error("no row " + scene + " " + label);
}

// One run of the block for the tests below (it is the expensive part): 96x72, 1 frame, 64 rays.
// Its folder is named after the first test that asks (ctest runs each test in a process of its
// own, maybe in parallel: no two share a folder).
const app::LargeLightsResult& tiny_run(app::SweepOptions* opts = nullptr) {
  static app::SweepOptions o = [] {
    app::SweepOptions x;
    const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    x.quick = true;
    x.width = 96;
    x.height = 72;
    x.frames = 1;
    x.truth_samples = 64;
    x.out_dir = testkit::output_path("bench_large_lights/" + test);
    x.log = nullptr;
    x.blocks = {"large-lights"};
    std::filesystem::remove_all(x.out_dir);
    return x;
  }();
  static const app::LargeLightsResult r = [] {
    app::LargeLightsResult x = app::run_large_lights(o);
    app::write_large_lights_outputs(o, x);
    return x;
  }();
  if (opts) *opts = o;
  return r;
}

}  // namespace

TEST(BenchLargeLights, EveryRowRunsWithFiniteErrorsInTheUnitInterval) {
  app::SweepOptions o;
  const app::LargeLightsResult& r = tiny_run(&o);
  const std::size_t expected =
      app::large_light_scenes().size() * 2 * app::large_light_ratios().size() * app::large_light_entries().size();
  ASSERT_EQ(r.rows.size(), expected);
  EXPECT_EQ(expected, 160u);   // 4 scenes x 2 shapes x 4 ratios x (3 algorithms + wedges-split at K = 4 and 16)
  EXPECT_EQ(app::large_light_algorithms(), (std::vector<std::string>{"wedges", "pcss", "accum", "wedges-split"}));
  for (const auto& row : r.rows) {
    SCOPED_TRACE(row.scene + " " + row.algo + " " + std::to_string(row.ratio));
    ASSERT_TRUE(row.failure.empty()) << row.failure;
    EXPECT_NEAR(row.radius, static_cast<float>(row.ratio) * row.distance, 1e-5f * row.distance);
    EXPECT_GT(row.distance, 1.0f);
    EXPECT_GT(row.all.pixels, 0u);
    EXPECT_GT(row.median_ms, 0.0);
    for (const shadows::ErrorMetrics* e : {&row.all, &row.penumbra})
      for (double v : {e->mae, e->rmse, e->p99, e->max_err, e->frac_over_005}) {
        EXPECT_TRUE(std::isfinite(v));
        EXPECT_GE(v, 0.0);
        EXPECT_LE(v, 1.0);
      }
    EXPECT_LE(row.all.mae, row.all.max_err);
    EXPECT_LE(row.all.p99, row.all.max_err);
    EXPECT_LE(row.penumbra.pixels, row.all.pixels);
    EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/" + row.heatmap)) << row.heatmap;
  }
  // One heat map per row, as an image of the frame's size.
  const Image heat = read_image(o.out_dir + "/" + r.rows.front().heatmap);
  EXPECT_EQ(heat.width, 96);
  EXPECT_EQ(heat.height, 72);
  // Contact sheets: one per scene and light shape, 4 rows of 1 + 5 tiles.
  ASSERT_EQ(r.sheets.size(), 8u);
  for (const auto& s : r.sheets) {
    const Image sheet = read_image(o.out_dir + "/" + s);
    EXPECT_EQ(sheet.width, 6 * 96 + 7 * 4) << s;
    EXPECT_EQ(sheet.height, 4 * 72 + 5 * 4) << s;
  }
}

TEST(BenchLargeLights, CsvAndMarkdownHaveEveryRowAndColumn) {
  app::SweepOptions o;
  const app::LargeLightsResult& r = tiny_run(&o);
  const std::vector<std::string> lines = lines_of(o.out_dir + "/large_lights.csv");
  ASSERT_EQ(lines.size(), r.rows.size() + 1);
  const std::vector<std::string> header = split(lines[0], ',');
  EXPECT_EQ(header, app::large_lights_csv_columns());
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* name : {"scene", "light", "ratio", "algo", "median_ms", "all_mae", "all_p99", "all_max_err", "penumbra_mae",
                           "penumbra_p99", "penumbra_max_err", "heatmap"})
    ASSERT_TRUE(col.count(name)) << name;
  std::map<std::string, int> per_scene;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> c = split(lines[i], ',');
    ASSERT_EQ(c.size(), header.size()) << lines[i];
    ++per_scene[c[col["scene"]]];
    for (const char* name : {"all_mae", "all_p99", "all_max_err", "penumbra_mae", "penumbra_p99", "penumbra_max_err"}) {
      const double v = std::stod(c[col[name]]);
      EXPECT_TRUE(std::isfinite(v) && v >= 0.0 && v <= 1.0) << name << " " << lines[i];
    }
  }
  for (const std::string& s : app::large_light_scenes()) EXPECT_EQ(per_scene[s], 40) << s;
  // The Markdown: the main table has one line per row (with its header and rule), then the
  // five by-ratio tables (one per entry) of 8 lines each.
  const std::vector<std::string> md = lines_of(o.out_dir + "/large_lights.md");
  std::size_t table_lines = 0;
  for (const auto& l : md) table_lines += !l.empty() && l[0] == '|';
  EXPECT_EQ(table_lines, (r.rows.size() + 2) + 5 * (8 + 2));
  const std::string text = [&] {
    std::string t;
    for (const auto& l : md) t += l + "\n";
    return t;
  }();
  for (const char* s : {"| slabs | rect | 0.50 |", "## wedges", "## pcss", "## accum --samples 64", "## wedges-split --split 4", "## wedges-split --split 16",
                        "| wedges-split --split 16 |", "pen p99"})
    EXPECT_NE(text.find(s), std::string::npos) << s;
}

// Orderings that must hold whatever the tuning: the truth's penumbra region widens with the
// light; accumulation with a small light (64 hard shadows spread over a small emitter, each
// penumbra a few pixels wide) is closer to the truth than wedges or PCSS with the largest,
// where their single-silhouette and single-blocker-depth assumptions fail; and on the slabs,
// where the penumbrae overlap, wedges' error grows with the light.
TEST(BenchLargeLights, ErrorsOrderAsThePhysicsSays) {
  const app::LargeLightsResult& r = tiny_run();
  using scene::LightShape;
  for (const std::string& s : app::large_light_scenes())
    for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
      SCOPED_TRACE(s + (shape == LightShape::Rect ? " rect" : " sphere"));
      EXPECT_GT(find(r, s, shape, 0.5, "accum").penumbra.pixels, find(r, s, shape, 0.05, "accum").penumbra.pixels);
      EXPECT_LT(find(r, s, shape, 0.05, "accum").all.mae, find(r, s, shape, 0.5, "pcss").all.mae);
    }
  for (const LightShape shape : {LightShape::Sphere, LightShape::Rect}) {
    EXPECT_LT(find(r, "slabs", shape, 0.05, "accum").all.mae, find(r, "slabs", shape, 0.5, "wedges").all.mae);
    EXPECT_LT(find(r, "slabs", shape, 0.05, "wedges").all.mae, find(r, "slabs", shape, 0.5, "wedges").all.mae);
  }
  // The rect light split into 16 exact parts: at the largest light on the slabs, where the
  // wedges' one silhouette and added penumbrae fail, the penumbra error falls well below theirs.
  EXPECT_LT(find_label(r, "slabs", LightShape::Rect, 0.5, "wedges-split --split 16").penumbra.mae,
            0.5 * find(r, "slabs", LightShape::Rect, 0.5, "wedges").penumbra.mae);
}

TEST(BenchLargeLights, RefusesAnUnknownAlgorithmAndKnowsTheBlock) {
  app::SweepOptions o;
  o.algorithms = {"nosuch"};
  o.log = nullptr;
  EXPECT_THROW(app::run_large_lights(o), std::invalid_argument);
  o.algorithms = {"pcf"};   // known, but not one the block measures: no row at all
  EXPECT_THROW(app::run_large_lights(o), std::invalid_argument);
  const auto& b = app::sweep_blocks();
  EXPECT_NE(std::find(b.begin(), b.end(), "large-lights"), b.end());
  o.algorithms = {};
  o.blocks = {"large-lights"};
  EXPECT_NO_THROW(app::sweep_plan(o));   // --blocks large-lights is accepted
  EXPECT_THROW(app::large_light_scene("slabs", scene::LightShape::Sphere, 0.0), std::invalid_argument);
}

// The slabs scene's reason to exist: pixels where both slabs' penumbrae lie. The truth of each
// slab alone (the other removed from the ray tracer's scene, the same camera depth, seed and
// per-pixel rotation: the same rays) is strictly between 0 and 1 in that slab's penumbra region;
// some pixels are in both regions, and the truth of both there is strictly between 0 and 1 too.
// Over the same rays the rays blocked by both slabs are the union of each one's, so
// v_both <= min(v_upper, v_lower) exactly (on the floor, where every ray starts at the same
// origin in the three scenes); and where the two block the same part of the light,
// v_both is well above v_upper + v_lower - 1, what adding the penumbrae would give.
TEST(BenchLargeLights, SlabsPenumbraeOverlap) {
  constexpr int kW = 160, kH = 120, kSamples = 256;
  const scene::Scene sc = app::large_light_scene("slabs", scene::LightShape::Sphere, 0.3);
  const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline p(PipelineOptions{.threads = 2});
  Framebuffer fb = shadows::make_frame_buffer(kW, kH);
  shadows::FrameOptions fo;
  fo.width = kW;
  fo.height = kH;
  shadows::PassTimes t;
  app::FrameStats st;
  app::render_algorithm(p, fb, ps, sc, app::algo_args("wedges", {}, "test"), fo, t, st);
  const shadows::CameraMatrices cam = app::technique_camera("wedges", ps.camera, kW, kH);
  const shadows::AreaLight light = shadows::area_light_from(ps.light, shadows::caster_bounds(ps).centre());
  shadows::TraceOptions to;
  to.threads = 2;
  const float* depth = fb.depth_data().data();
  auto truth_of = [&](int keep) {   // keep: -1 both slabs, else the index among the casters
    scene::Scene one = sc;
    if (keep >= 0) {
      int k = 0;
      std::vector<scene::Object> objects;
      for (auto& o : one.objects)
        if (!o.casts_shadow || k++ == keep) objects.push_back(o);
      one.objects = std::move(objects);
    }
    const shadows::PreparedScene pone = shadows::prepare(one);
    return shadows::GroundTruth(pone).visibility(kW, kH, cam, light, kSamples, 1, to);
  };
  const shadows::VisibilityImage both = truth_of(-1), upper = truth_of(0), lower = truth_of(1);
  const std::vector<std::uint8_t> mb = shadows::penumbra_mask(both, depth), mu = shadows::penumbra_mask(upper, depth),
                                  ml = shadows::penumbra_mask(lower, depth);
  // Floor pixels (world y = 0 within depth rounding): there the camera ray meets the same
  // surface in all three ray-traced scenes, so the shadow rays start at the same origin.
  const glm::mat4 inv = glm::inverse(cam.view_projection);
  auto on_floor = [&](int x, int y) {
    const float d = depth[static_cast<std::size_t>(y * kW + x)];
    const glm::vec4 c = inv * glm::vec4((static_cast<float>(x) + 0.5f) / kW * 2.0f - 1.0f, (static_cast<float>(y) + 0.5f) / kH * 2.0f - 1.0f, shaders::camera_depth::ndc_z(d), 1.0f);
    return shaders::camera_depth::is_surface(d) && std::abs(c.y / c.w) < 0.02f;
  };
  std::size_t in_both = 0, shared_blocking = 0, pen_u = 0, pen_l = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = static_cast<std::size_t>(y * kW + x);
      if (!on_floor(x, y)) continue;
      pen_u += mu[i];
      pen_l += ml[i];
      if (!(mu[i] && ml[i] && mb[i])) continue;
      const float vb = both.visibility[i], vu = upper.visibility[i], vl = lower.visibility[i];
      ++in_both;
      EXPECT_LE(vb, std::min(vu, vl)) << "pixel " << x << ", " << y;
      shared_blocking += vb > vu + vl - 1.0f + 0.1f;
    }
  std::printf("slabs at r/d 0.3, %dx%d: penumbra px upper %zu, lower %zu, in both %zu, of them %zu with shared blocking > 0.1\n", kW,
              kH, pen_u, pen_l, in_both, shared_blocking);
  EXPECT_GE(pen_u, 200u);
  EXPECT_GE(pen_l, 200u);
  EXPECT_GE(in_both, 100u);
  EXPECT_GE(shared_blocking, 50u);
}
