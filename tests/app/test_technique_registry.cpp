// The technique registry: the built-in techniques under their `--algo` names with their traits,
// and a test-only technique that took one type and one registration line to appear in
// `--algo`, get its knobs on the command line (help, range, default from its descriptors) and
// render through render_algorithm and the frame skeleton.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <sstream>

#include "shaders/camera_depth.h"
#include "app/render_algo.h"
#include "scene/scene.h"
#include "shaders/basic.h"
#include "shadows/frame_skeleton.h"
#include "shadows/technique.h"

using namespace penumbra;

namespace {

// The test-only technique: every surface gets one visibility, `level`, and is lit by it.
struct FlatSettings {
  float level = 0.5f;
  bool write_visibility = true;
};

struct FlatFS {
  float level = 0.5f;
  glm::vec3 albedo{0.8f};
  FragmentOutput operator()(const shaders::LitVaryings&, const FragCoord&) const {
    FragmentOutput o;
    o.color[0] = glm::vec4(albedo * level, 1.0f);
    o.color[1] = glm::vec4(level, 0.0f, 0.0f, 1.0f);
    return o;
  }
};

class FlatTechnique final : public shadows::TechniqueWith<FlatSettings> {
 public:
  FlatTechnique() : TechniqueWith(knobs()) {}
  static const shadows::KnobList<FlatSettings>& knobs() {
    using S = FlatSettings;
    static const shadows::KnobList<S> k = {
        shadows::float_knob<S>("--flat-level", &S::level, "flat: the visibility of every surface", 0.0f, 1.0f),
        shadows::switch_knob<S>("--flat-no-visibility", &S::write_visibility, false, "flat: leave the visibility target cleared"),
    };
    return k;
  }
  void prepare(const shadows::PreparedScene& s) override { objects_ = s.objects.size(); }
  void render(shadows::TechniqueFrame& fr) override {
    shadows::FrameSkeleton f(fr.pipeline, fr.fb, fr.options, fr.times, shadows::kVisibility, "flat");
    f.pass("lit", [&] {
      const shadows::CameraMatrices cam = f.camera(fr.scene.camera);
      f.clear(shadows::kColor | shadows::kVisibility | shadows::kDepth);
      DrawState st = shaders::camera_depth::camera_state();   // the camera's reversed Z
      st.depth.test = true;
      st.raster.cull = CullMode::Back;
      if (!settings().write_visibility) st.color_mask[1] = ColorMask::none();
      for (const auto& obj : fr.scene.objects)
        fr.pipeline.draw(fr.fb, st, obj.view(), shaders::LitVS{obj.model, cam.view_projection, obj.normal_matrix},
                         FlatFS{settings().level, obj.albedo});
    });
    fr.stats.add("objects", static_cast<double>(objects_));
  }

 private:
  std::size_t objects_ = 0;
};

// The one registration line.
const bool kFlatRegistered = shadows::register_technique(
    shadows::describe<FlatTechnique>("flat", "every surface at one visibility (a test)", {}, {{"lit", "the flat pass"}}));

shadows::FrameOptions small_frame() {
  shadows::FrameOptions fo;
  fo.width = 96;
  fo.height = 72;
  return fo;
}

}  // namespace

TEST(TechniqueRegistry, BuiltInNamesInTheirOrder) {
  ASSERT_TRUE(kFlatRegistered);
  std::vector<std::string> names = app::algorithm_names();
  ASSERT_GE(names.size(), 9u);
  names.resize(9);
  EXPECT_EQ(names, (std::vector<std::string>{"none", "shadowmap", "pcf", "pcss", "sv-zpass", "sv-zfail", "accum", "wedges", "wedges-split"}));
}

TEST(TechniqueRegistry, TraitsOfTheBuiltIns) {
  std::set<std::string> exact, soft, extrusion;
  for (const auto& t : shadows::techniques()) {
    if (t.name == "flat") continue;
    if (t.traits.exact) exact.insert(t.name);
    if (t.traits.soft) soft.insert(t.name);
    if (t.traits.extrusion) extrusion.insert(t.name);
    EXPECT_FALSE(t.passes.empty()) << t.name;
    EXPECT_EQ(t.knobs.size(), t.defaults.size()) << t.name;
  }
  EXPECT_EQ(exact, (std::set<std::string>{"sv-zpass", "sv-zfail"}));
  EXPECT_EQ(soft, (std::set<std::string>{"pcss", "accum", "wedges", "wedges-split"}));
  EXPECT_EQ(extrusion, (std::set<std::string>{"sv-zpass", "sv-zfail", "accum", "wedges", "wedges-split"}));
}

TEST(TechniqueRegistry, EveryKnobOnceWithItsDefaultInRange) {
  std::set<std::string> flags;
  for (const auto& k : shadows::all_knobs()) {
    EXPECT_TRUE(flags.insert(k.info.flag).second) << k.info.flag;
    EXPECT_FALSE(k.info.help.empty()) << k.info.flag;
    EXPECT_NO_THROW(shadows::check_knob_value(k.info, k.default_value)) << k.info.flag;
  }
  // The defaults the command line shows are the settings structs' own.
  const app::AlgoArgs a;
  EXPECT_EQ(int(a.shadow_res), 2048);
  EXPECT_EQ(a.get_as<int>("--pcf"), 3);
  EXPECT_EQ(a.get_as<int>("--blocker-grid"), 6);
  EXPECT_EQ(a.get_as<float>("--offset-factor"), 1.5f);
  EXPECT_EQ(a.text("--extrude"), "gs");
  EXPECT_TRUE(flags.count("--flat-level"));
}

TEST(TechniqueRegistry, TestTechniqueOnTheCommandLine) {
  CLI::App cli{"test"};
  app::AlgoArgs a;
  app::add_algo_options(&cli, a);
  cli.parse("--algo flat --flat-level 0.25", false);
  EXPECT_EQ(a.algo, "flat");
  EXPECT_EQ(a.get_as<float>("--flat-level"), 0.25f);
  const std::string help = cli.help();
  EXPECT_NE(help.find("--flat-level"), std::string::npos);
  EXPECT_NE(help.find("flat: the visibility of every surface"), std::string::npos);

  CLI::App bad{"test"};
  app::AlgoArgs b;
  app::add_algo_options(&bad, b);
  EXPECT_THROW(bad.parse("--algo flat --flat-level 2", false), CLI::ValidationError);
  EXPECT_THROW(app::parse_algo_args("flat", {"--flat-level", "-1"}, "test"), std::invalid_argument);
  EXPECT_THROW(shadows::register_technique(shadows::describe<FlatTechnique>("flat", "again", {}, {})), std::invalid_argument);
}

TEST(TechniqueRegistry, TestTechniqueRendersThroughRenderAlgorithm) {
  const scene::Scene sc = scene::make_default_scene();
  const shadows::PreparedScene ps = shadows::prepare(sc);
  const shadows::FrameOptions fo = small_frame();
  Pipeline p(PipelineOptions{.threads = 2});
  for (const bool write : {true, false}) {
    SCOPED_TRACE(write ? "visibility written" : "--flat-no-visibility");
    Framebuffer fb = shadows::make_frame_buffer(fo.width, fo.height);
    const app::AlgoArgs a = write ? app::parse_algo_args("flat", {"--flat-level", "0.25"}, "test")
                                  : app::parse_algo_args("flat", {"--flat-level", "0.25", "--flat-no-visibility"}, "test");
    shadows::PassTimes t;
    app::FrameStats st;
    app::render_algorithm(p, fb, ps, sc, a, fo, t, st);
    ASSERT_EQ(t.ms.size(), 1u);
    EXPECT_EQ(t.ms[0].first, "lit");
    ASSERT_EQ(st.values.size(), 1u);
    EXPECT_EQ(st.values[0].second, static_cast<double>(ps.objects.size()));
    std::size_t surface = 0, sky = 0;
    const auto& vis = fb.color(1).floats();
    for (std::size_t i = 0; i < fb.depth_data().size(); ++i) {
      const bool drawn = shaders::camera_depth::is_surface(fb.depth_data()[i]);
      (drawn ? surface : sky) += 1;
      EXPECT_EQ(vis[i], drawn && write ? 0.25f : 1.0f) << "pixel " << i;
      if (vis[i] != (drawn && write ? 0.25f : 1.0f)) break;
    }
    EXPECT_GT(surface, 0u);
    EXPECT_GT(sky, 0u);
  }
}
