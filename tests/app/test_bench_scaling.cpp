// `penumbra bench --scaling` (app/bench_scaling.h) on a tiny configuration: a row per chosen
// algorithm with finite non-negative figures and the same-bytes check passed, JSON / CSV / Markdown
// carrying them, the check catching frames that differ, and --threads 1 refused. No timing
// assertion: the figures depend on the machine (a clock too coarse for a tiny frame may read 0).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/bench_scaling.h"
#include "app/render_algo.h"
#include "scene/load.h"
#include "shadows/frame.h"

using namespace penumbra;

namespace {

app::ScalingOptions tiny_options() {
  app::ScalingOptions o;
  o.algos = {app::parse_algo_args("sv-zfail", {}, "test"), app::parse_algo_args("pcf", {"--shadow-res", "256"}, "test")};
  o.width = 64;
  o.height = 48;
  o.threads = 2;
  o.frames = 2;
  return o;
}

std::size_t count_of(const std::string& s, char c) {
  std::size_t n = 0;
  for (char x : s) n += x == c;
  return n;
}

Framebuffer rendered(const std::string& algo, int w, int h) {
  const scene::Scene sc = scene::load_scene("bunny");
  const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline p(PipelineOptions{.threads = 1});
  Framebuffer fb = shadows::make_frame_buffer(w, h);
  shadows::FrameOptions fo;
  fo.width = w;
  fo.height = h;
  shadows::PassTimes t;
  app::FrameStats st;
  app::render_algorithm(p, fb, ps, sc, app::parse_algo_args(algo, {"--shadow-res", "256"}, "test"), fo, t, st);
  return fb;
}

}  // namespace

TEST(BenchScaling, TinyRunHasARowPerAlgorithmWithFiniteFiguresAndIdenticalFrames) {
  const app::ScalingOptions o = tiny_options();
  const app::ScalingResult r = app::run_scaling(scene::load_scene("bunny"), o);
  ASSERT_EQ(r.rows.size(), 2u);
  EXPECT_EQ(r.rows[0].algo, "sv-zfail");
  EXPECT_EQ(r.rows[1].algo, "pcf");
  EXPECT_TRUE(r.all_identical());
  for (const app::ScalingRow& row : r.rows) {
    SCOPED_TRACE(row.algo);
    EXPECT_TRUE(row.image_identical) << row.mismatch;
    EXPECT_TRUE(row.mismatch.empty());
    EXPECT_EQ(row.threads, 2);
    EXPECT_EQ(row.frames, 2);
    EXPECT_EQ(row.width, 64);
    for (const double v : {row.ms_1t, row.ms_nt, row.min_ms_1t, row.min_ms_nt, row.ratio_median, row.ratio_pairs, row.ratio_min,
                           row.cpu_ms_1t, row.cpu_ms_nt, row.cores_1t, row.cores_nt}) {
      EXPECT_TRUE(std::isfinite(v)) << v;
      EXPECT_GE(v, 0.0);
    }
    EXPECT_LE(row.min_ms_1t, row.ms_1t);
    EXPECT_LE(row.min_ms_nt, row.ms_nt);

    const nlohmann::json j = nlohmann::json::parse(app::scaling_json(row));
    EXPECT_EQ(j.at("algo"), row.algo);
    EXPECT_EQ(j.at("res"), "64x48");
    EXPECT_EQ(j.at("threads"), 2);
    EXPECT_EQ(j.at("image_identical"), true);
    EXPECT_FALSE(j.contains("mismatch"));
    for (const char* k : {"ms_1t", "ms_nt", "ratio_median", "ratio_pairs", "ratio_min", "cpu_ms_1t", "cpu_ms_nt", "cores_1t", "cores_nt"}) {
      ASSERT_TRUE(j.contains(k)) << k;
      EXPECT_GE(j.at(k).get<double>(), 0.0) << k;
    }
    const std::string csv = app::scaling_csv(row);
    EXPECT_EQ(count_of(csv, ','), count_of(app::scaling_csv_header(), ','));
    EXPECT_EQ(csv.rfind(row.algo + ",", 0), 0u);
    EXPECT_NE(csv.find(",true,"), std::string::npos);
  }
  const std::string md = app::scaling_markdown(o, r);
  EXPECT_NE(md.find("| sv-zfail |"), std::string::npos);
  EXPECT_NE(md.find("| pcf |"), std::string::npos);
  EXPECT_EQ(md.find("**NO**"), std::string::npos);
}

TEST(BenchScaling, FrameDifferenceNamesTheBufferThatDiffers) {
  const Framebuffer a = rendered("pcf", 40, 30);
  EXPECT_EQ(app::frame_difference(a, rendered("pcf", 40, 30)), "");
  // Another algorithm: the shadow differs, so the lit image does.
  EXPECT_EQ(app::frame_difference(a, rendered("none", 40, 30)), "colour target 0 differs");
  EXPECT_EQ(app::frame_difference(a, rendered("pcf", 40, 31)), "frame sizes differ");

  // One pixel of the visibility target only.
  Framebuffer b = rendered("pcf", 40, 30);
  glm::vec4 v = b.color(1).load(7, 5);
  v.r += 0.25f;
  b.color(1).store(7, 5, v);
  EXPECT_EQ(app::frame_difference(a, b), "colour target 1 (visibility) differs");

  Framebuffer d = rendered("pcf", 40, 30);
  d.depth_data()[3] = std::nextafter(d.depth_data()[3], 0.0f);
  EXPECT_EQ(app::frame_difference(a, d), "depth differs");

  Framebuffer s = rendered("pcf", 40, 30);
  s.stencil_data()[5] ^= 1u;
  EXPECT_EQ(app::frame_difference(a, s), "stencil differs");
}

TEST(BenchScaling, RefusesOneThreadAndNoFrames) {
  app::ScalingOptions o = tiny_options();
  o.threads = 1;
  EXPECT_THROW(app::run_scaling(scene::load_scene("bunny"), o), std::invalid_argument);
  o.threads = 2;
  o.frames = 0;
  EXPECT_THROW(app::run_scaling(scene::load_scene("bunny"), o), std::invalid_argument);
}

TEST(BenchScaling, MarkdownNotesRowsWhoseNThreadSideDidNotGetNCores) {
  app::ScalingOptions o = tiny_options();
  app::ScalingResult r;
  for (const double cores : {1.95, 1.1}) {
    app::ScalingRow row;
    row.algo = cores > 1.5 ? "none" : "pcf";
    row.threads = 2;
    row.cores_1t = 1.0;
    row.cores_nt = cores;
    row.image_identical = true;
    r.rows.push_back(row);
  }
  const std::string md = app::scaling_markdown(o, r);
  EXPECT_NE(md.find("fewer than 1.8 cores in 1 of 2 rows (least 1.10)"), std::string::npos) << md;
  r.rows.pop_back();
  EXPECT_EQ(app::scaling_markdown(o, r).find("fewer than"), std::string::npos);
}
