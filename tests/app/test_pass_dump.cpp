// `penumbra render --dump-passes DIR` (app/pass_dump.h): a frame watched by the pass observer has
// the bytes of one that is not; each pass's pictures show what the buffers held after it (the
// stencil picture read back from its file against the stencil buffer, the colour maps against
// matplotlib's viridis end points); index.html names every picture; bad folders are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.h"
#include "app/pass_dump.h"
#include "app/plot.h"
#include "app/render_algo.h"
#include "pipeline/image_io.h"
#include "scene/load.h"
#include "scene/scene.h"
#include "shadows/frame.h"
#include "shadows/technique.h"
#include "tests/support/frame_bytes.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(PENUMBRA_TEST_OUT_DIR) / "pass_dump" / name;
  fs::remove_all(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Rendered {
  Framebuffer fb;
  std::vector<std::string> pass_names;
};

Rendered render(const std::string& algo, shadows::PassObserver* observer, int w, int h, const Framebuffer* initial = nullptr) {
  static const scene::Scene sc = scene::make_default_scene();
  static const shadows::PreparedScene ps = shadows::prepare(sc);
  app::AlgoArgs a;
  a.algo = algo;
  a.shadow_res = 256;
  a.samples = 4;
  shadows::FrameOptions fo;
  fo.width = w;
  fo.height = h;
  fo.observer = observer;
  Rendered r{initial ? *initial : shadows::make_frame_buffer(w, h), {}};
  Pipeline p(PipelineOptions{.threads = 2});
  shadows::PassTimes t;
  app::FrameStats st;
  app::TechniqueState state;
  app::render_algorithm(p, r.fb, ps, sc, a, fo, t, st, state);
  for (const auto& [name, ms] : t.ms) r.pass_names.push_back(name);
  return r;
}

// The RGBA8 bytes of a picture file, rows bottom-up as read_image gives them.
std::vector<int> pixel(const Image& im, int x, int y) {
  std::vector<int> c(4);
  for (int k = 0; k < 4; ++k) c[k] = static_cast<int>(std::lround(im.pixels[(static_cast<std::size_t>(y) * im.width + x) * im.channels + k] * 255.0f));
  return c;
}

std::vector<int> at(const app::Rgba8Picture& p, int x, int y) {
  const std::uint8_t* o = &p.rgba[(static_cast<std::size_t>(y) * p.width + x) * 4];
  return {o[0], o[1], o[2], o[3]};
}

}  // namespace

TEST(PassDump, WatchedFramesHaveTheBytesOfUnwatchedOnesForEveryTechnique) {
  for (const std::string& algo : app::algorithm_names()) {
    const Rendered plain = render(algo, nullptr, 96, 72);
    const Framebuffer start = shadows::make_frame_buffer(96, 72);
    app::PassDump dump(fresh_dir(algo).string(), start, app::plot::kDefaultFont);
    const Rendered watched = render(algo, &dump, 96, 72);
    EXPECT_TRUE(testing_support::same_bytes(testing_support::FrameBytes::of(plain.fb), testing_support::FrameBytes::of(watched.fb)))
        << algo;
    EXPECT_EQ(plain.pass_names, watched.pass_names) << algo;
    // Every picture belongs to one of the technique's passes, and every pass wrote something.
    const shadows::TechniqueInfo* t = shadows::find_technique(algo);
    ASSERT_NE(t, nullptr);
    std::set<std::string> names, pictured;
    for (const auto& p : t->passes) names.insert(p.name);
    for (const auto& p : dump.pictures()) {
      EXPECT_TRUE(names.count(p.pass)) << algo << ": picture of an unknown pass '" << p.pass << "'";
      pictured.insert(p.pass);
    }
    for (const auto& n : names) EXPECT_TRUE(pictured.count(n)) << algo << ": pass '" << n << "' has no picture";
  }
}

TEST(PassDump, TheSheetNamesEveryPictureAndEachFileDecodes) {
  const fs::path dir = fresh_dir("sheet");
  const Framebuffer start = shadows::make_frame_buffer(96, 72);
  app::PassDump dump(dir.string(), start, app::plot::kDefaultFont);
  const Rendered r = render("pcf", &dump, 96, 72);
  const shadows::TechniqueInfo* t = shadows::find_technique("pcf");
  const std::vector<std::string> files = dump.finish(r.fb, *t, "test");
  ASSERT_GE(files.size(), 4u);
  EXPECT_EQ(fs::path(files.back()).filename(), "index.html");
  const std::string html = slurp(files.back());
  bool map_seen = false;
  for (const app::PassPicture& p : dump.pictures()) {
    EXPECT_NE(html.find("src=\"" + p.file + "\""), std::string::npos) << p.file;
    const Image im = read_image((dir / p.file).string());
    EXPECT_GT(im.width, 0) << p.file;
    if (p.buffer == "shadow map") {
      map_seen = true;
      EXPECT_EQ(im.height, 256) << "the map at --shadow-res (under 512: every texel)";
    } else {
      EXPECT_EQ(im.height, 72) << p.file;
    }
  }
  EXPECT_TRUE(map_seen) << "the shadow_map pass shows its map";
  // Each pass's description from the registry is on the sheet.
  for (const auto& p : t->passes) EXPECT_NE(html.find(p.what), std::string::npos) << p.name;
  // The last picture is the frame as shown: colour target 0's RGB byte for byte, opaque.
  const Image last = read_image((dir / dump.pictures().back().file).string());
  const std::vector<std::uint8_t> want = to_rgba8(r.fb.color(0));
  ASSERT_EQ(last.channels, 4);
  ASSERT_EQ(last.width * last.height * 4, static_cast<int>(want.size()));
  for (std::size_t i = 0; i < want.size(); ++i)
    ASSERT_EQ(std::lround(last.pixels[i] * 255.0f), i % 4 == 3 ? 255 : want[i]) << "byte " << i;
}

TEST(PassDump, TheVolumesPassStencilPictureIsTheStencilBuffer) {
  // The lit pass reads the stencil without writing it, so the frame's stencil buffer is what
  // the (single-light) volumes pass left; the picture read back from its file must grade it.
  for (const char* algo : {"sv-zpass", "sv-zfail"}) {
    const fs::path dir = fresh_dir(std::string("stencil_") + algo);
    const Framebuffer start = shadows::make_frame_buffer(128, 96);
    app::PassDump dump(dir.string(), start, app::plot::kDefaultFont);
    const Rendered r = render(algo, &dump, 128, 96);
    const app::PassPicture* pic = nullptr;
    for (const auto& p : dump.pictures())
      if (p.pass == "volumes" && p.buffer == "stencil") pic = &p;
    ASSERT_NE(pic, nullptr) << algo;
    const Image im = read_image((dir / pic->file).string());
    ASSERT_EQ(im.width, 128);
    ASSERT_EQ(im.height, 96);
    std::size_t zero = 0, counted = 0;
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 128; ++x) {
        const int s = r.fb.stencil_data()[static_cast<std::size_t>(y) * 128 + x];
        const std::vector<int> c = pixel(im, x, y);
        if (s == 0) {
          ++zero;
          ASSERT_TRUE(c[0] == 0 && c[1] > 100 && c[2] == 0) << algo << " (" << x << ", " << y << ") count 0 is green";
        } else if (s < 128) {
          ++counted;
          ASSERT_TRUE(c[0] > 80 && c[1] == 0 && c[2] == 0) << algo << " (" << x << ", " << y << ") count " << s << " is red";
        } else {
          ASSERT_TRUE(c[2] > 80 && c[0] == 0) << algo << " (" << x << ", " << y << ") wrapped count " << s << " is blue";
        }
      }
    EXPECT_GT(zero, 0u) << algo;
    EXPECT_GT(counted, 100u) << algo << ": the bunny's shadow is in the stencil";
  }
}

TEST(PassDump, StencilCountsAreGraded) {
  const std::uint8_t s[5] = {0, 1, 2, 4, 255};
  std::string range;
  const app::Rgba8Picture p = app::stencil_picture(s, 5, 1, &range);
  ASSERT_EQ(p.width, 5);
  EXPECT_EQ(at(p, 0, 0), (std::vector<int>{0, 158, 0, 255}));
  EXPECT_LT(at(p, 1, 0)[0], at(p, 2, 0)[0]) << "more volumes, brighter red";
  EXPECT_LT(at(p, 2, 0)[0], at(p, 3, 0)[0]);
  EXPECT_EQ(at(p, 3, 0), (std::vector<int>{255, 0, 0, 255})) << "the largest count is full red";
  EXPECT_EQ(at(p, 4, 0), (std::vector<int>{0, 0, 255, 255})) << "255 is a count of -1";
  EXPECT_NE(range.find("1 to 4"), std::string::npos) << range;
  EXPECT_NE(range.find("-1"), std::string::npos) << range;
}

TEST(PassDump, DepthIsNormalizedOverItsRangeIntoViridis) {
  // Viridis from 0 to 1 runs from (68, 1, 84) to (253, 231, 37) (matplotlib's table).
  const float d[4] = {1.0f, 0.2f, 0.6f, 0.4f};
  std::string range;
  const app::Rgba8Picture p = app::depth_picture(d, 4, 1, "", &range);
  EXPECT_GT(p.width, 4) << "the colour bar is beside the image";
  EXPECT_EQ(at(p, 0, 0), (std::vector<int>{0, 0, 0, 255})) << "the clear depth is black";
  const std::vector<int> lo = at(p, 1, 0), hi = at(p, 2, 0), mid = at(p, 3, 0);
  const int want_lo[3] = {68, 1, 84}, want_hi[3] = {253, 231, 37};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(lo[k], want_lo[k], 3) << k;
    EXPECT_NEAR(hi[k], want_hi[k], 3) << k;
  }
  EXPECT_GT(mid[1], lo[1]);
  EXPECT_LT(mid[1], hi[1]);
  EXPECT_NE(range.find("0.2"), std::string::npos) << range;
  EXPECT_NE(range.find("0.6"), std::string::npos) << range;
}

TEST(PassDump, OverdrawIsBlackForNoneAndInfernoUpToTheLargestCount) {
  // Inferno at 1/4 and 1 is (87, 16, 110) and (252, 255, 164) (matplotlib's table).
  const std::uint32_t c[4] = {0, 1, 4, 2};
  std::string range;
  const app::Rgba8Picture p = app::overdraw_picture(c, 4, 1, "", &range);
  EXPECT_GT(p.width, 4) << "the colour bar is beside the image";
  EXPECT_EQ(at(p, 0, 0), (std::vector<int>{0, 0, 0, 255}));
  const std::vector<int> one = at(p, 1, 0), top = at(p, 2, 0), two = at(p, 3, 0);
  const int want_one[3] = {87, 16, 110}, want_top[3] = {252, 255, 164};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(one[k], want_one[k], 4) << k;
    EXPECT_NEAR(top[k], want_top[k], 3) << k;
  }
  EXPECT_GT(two[0], one[0]);
  EXPECT_LT(two[1], top[1]);
  EXPECT_NE(range.find("black 0 to 4; 7 fragments over 3 pixels (2.33 per covered pixel)"), std::string::npos) << range;
}

TEST(PassDump, VisibilityIsGreyInsideZeroToOneAndMarkedOutside) {
  const float v[5] = {0.0f, 0.5f, 1.0f, -0.5f, 1.5f};
  std::string range;
  const app::Rgba8Picture p = app::visibility_picture(v, 5, 1, "", &range);
  EXPECT_EQ(at(p, 0, 0), (std::vector<int>{0, 0, 0, 255}));
  EXPECT_EQ(at(p, 1, 0), (std::vector<int>{128, 128, 128, 255}));
  EXPECT_EQ(at(p, 2, 0), (std::vector<int>{255, 255, 255, 255}));
  const std::vector<int> below = at(p, 3, 0), above = at(p, 4, 0);
  EXPECT_TRUE(below[2] > below[0] && below[2] > below[1]) << "below 0 is blue";
  EXPECT_TRUE(above[0] == 255 && above[2] == 0 && above[1] < 255) << "above 1 is orange";
  EXPECT_NE(range.find("-0.5 to 1.5"), std::string::npos) << range;
}

TEST(PassDump, RenderCommandWritesTheSheetAndRefusesAFileForAFolder) {
  const fs::path dir = fresh_dir("cli");
  const fs::path out = dir / "frame.png";
  auto cli = [](std::vector<std::string> args) {
    args.insert(args.begin(), "penumbra");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::testing::internal::CaptureStderr();
    ::testing::internal::CaptureStdout();
    const int code = app::run_cli(static_cast<int>(args.size()), argv.data());
    (void)::testing::internal::GetCapturedStdout();
    return std::make_pair(code, ::testing::internal::GetCapturedStderr());
  };
  const auto ok = cli({"render", "--algo", "sv-zfail", "--res", "64x48", "--threads", "1", "--out", out.string(),
                       "--dump-passes", (dir / "passes").string()});
  ASSERT_EQ(ok.first, 0) << ok.second;
  EXPECT_TRUE(fs::exists(dir / "passes" / "index.html"));
  EXPECT_NE(ok.second.find("index.html"), std::string::npos) << ok.second;
  EXPECT_TRUE(fs::exists(out));

  // A regular file where the folder should be: a clear error, and no frame written.
  fs::create_directories(dir);
  const fs::path file = dir / "not_a_folder";
  std::ofstream(file) << "x";
  const fs::path out2 = dir / "frame2.png";
  const auto bad = cli({"render", "--algo", "pcf", "--res", "64x48", "--threads", "1", "--out", out2.string(), "--dump-passes",
                        file.string()});
  EXPECT_NE(bad.first, 0);
  EXPECT_NE(bad.second.find("not_a_folder"), std::string::npos) << bad.second;
  EXPECT_FALSE(fs::exists(out2));
}

TEST(PassDump, AttachedToThePipelineItDrawsTheVolumesAndTheSilhouettesWithoutChangingTheFrame) {
  static const scene::Scene sc = scene::make_default_scene();
  static const shadows::PreparedScene ps = shadows::prepare(sc);
  for (const char* algo : {"sv-zfail", "wedges", "pcf"}) {
    const Rendered plain = render(algo, nullptr, 128, 96);
    const fs::path dir = fresh_dir(std::string("attached_") + algo);
    Framebuffer fb = shadows::make_frame_buffer(128, 96);
    app::PassDump dump(dir.string(), fb, app::plot::kDefaultFont);
    Pipeline p(PipelineOptions{.threads = 2});
    dump.attach(p, ps);
    app::AlgoArgs a;
    a.algo = algo;
    a.shadow_res = 256;
    shadows::FrameOptions fo;
    fo.width = 128;
    fo.height = 96;
    fo.observer = &dump;
    shadows::PassTimes t;
    app::FrameStats st;
    app::TechniqueState state;
    app::render_algorithm(p, fb, ps, sc, a, fo, t, st, state);
    (void)dump.finish(fb, *shadows::find_technique(algo), "test");
    EXPECT_EQ(p.observer(), nullptr) << "finish detaches";
    EXPECT_TRUE(testing_support::same_bytes(testing_support::FrameBytes::of(plain.fb), testing_support::FrameBytes::of(fb))) << algo;
    std::set<std::string> wired, kinds, overdrawn;
    for (const auto& pic : dump.pictures()) {
      kinds.insert(pic.buffer);
      if (pic.buffer == "wireframe") wired.insert(pic.pass);
      if (pic.buffer == "overdraw") overdrawn.insert(pic.pass);
      EXPECT_TRUE(fs::exists(dir / pic.file)) << pic.file;
    }
    // Overdraw: every pass that drew triangles into the frame has its heat map, shadow maps
    // theirs at the map's size; the counts from the recorded setups add up to the draws'
    // fragment statistics (else a warning says by how much).
    for (const auto& w : dump.warnings()) EXPECT_EQ(w.find("overdraw"), std::string::npos) << algo << ": " << w;
    if (std::string(algo) == "sv-zfail") {
      EXPECT_EQ(overdrawn, (std::set<std::string>{"depth_prepass", "volumes", "lit"})) << algo;
    }
    if (std::string(algo) == "pcf") {
      EXPECT_TRUE(kinds.count("overdraw 256x256")) << algo;
    }
    if (std::string(algo) == "sv-zfail") {
      EXPECT_EQ(wired, (std::set<std::string>{"volumes"}));
      EXPECT_TRUE(kinds.count("silhouette edges"));
    } else if (std::string(algo) == "wedges") {
      EXPECT_EQ(wired, (std::set<std::string>{"umbra", "wedges"}));
      EXPECT_TRUE(kinds.count("silhouette edges"));
    } else {
      EXPECT_TRUE(wired.empty()) << "shadow maps extrude nothing";
      EXPECT_FALSE(kinds.count("silhouette edges"));
    }
  }
}
