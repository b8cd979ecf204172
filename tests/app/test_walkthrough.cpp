// `penumbra walkthrough` (app/walkthrough.h): the page links only pictures it wrote and every
// picture it wrote; the pixel it follows is what it says (in the volumes' shadow, halfway into
// the wedges' penumbra: checked by explaining it again); the triangle is a light-facing caster
// triangle whose volume reached the pixel; every technique has its row. CI compares the
// checked-in docs/walkthrough.md with a fresh one (.ci/run), which this test does not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "app/explain_command.h"
#include "app/walkthrough.h"
#include "scene/load.h"
#include "shadows/explain.h"
#include "shadows/technique.h"

using namespace penumbra;
namespace fs = std::filesystem;

TEST(Walkthrough, LinksWhatItWroteAndFollowsThePixelAndTriangleItNames) {
  app::WalkthroughOptions o;
  o.out = (fs::path(PENUMBRA_TEST_OUT_DIR) / "walkthrough").string();
  o.width = 160;
  o.height = 120;
  const std::vector<std::string> files = app::write_walkthrough(o);
  ASSERT_FALSE(files.empty());
  EXPECT_EQ(fs::path(files.back()).filename(), "walkthrough.md");
  for (const auto& f : files) EXPECT_TRUE(fs::exists(f)) << f;
  std::ifstream in(files.back());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string md = ss.str();

  // Every picture linked exists; every picture written is linked.
  std::set<std::string> linked;
  const std::regex link(R"(\]\((walkthrough/[^)]+)\))");
  for (auto it = std::sregex_iterator(md.begin(), md.end(), link); it != std::sregex_iterator(); ++it) linked.insert((*it)[1].str());
  const fs::path dir = fs::path(o.out);
  for (const auto& l : linked) EXPECT_TRUE(fs::exists(dir / l)) << l;
  for (const auto& e : fs::recursive_directory_iterator(dir / "walkthrough")) {
    if (e.path().extension() == ".png" || e.path().extension() == ".html") {
      EXPECT_TRUE(linked.count(fs::relative(e.path(), dir).generic_string())) << e.path() << " is not linked";
    }
  }
  EXPECT_TRUE(linked.count("walkthrough/triangle.png"));
  EXPECT_TRUE(linked.count("walkthrough/triangle_zoom.png"));

  // The pixel and the triangle it names.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(md, m, std::regex(R"(\*\*triangle (\d+) of object (\d+)\*\*)")));
  const std::uint32_t triangle = static_cast<std::uint32_t>(std::stoul(m[1].str()));
  const int object = std::stoi(m[2].str());
  ASSERT_TRUE(std::regex_search(md, m, std::regex(R"(\*\*pixel (\d+),(\d+)\*\*)")));
  const glm::ivec2 px(std::stoi(m[1].str()), std::stoi(m[2].str()));
  EXPECT_LT(px.y, o.height / 3) << "a floor pixel, in the lowest third";
  const scene::Scene sc = scene::load_scene("bunny", scene::SceneOptions{});
  auto explain = [&](const std::string& algo, std::optional<std::uint32_t> prim = std::nullopt) {
    app::ExplainOptions e;
    e.algo.algo = algo;
    e.width = o.width;
    e.height = o.height;
    e.threads = 2;
    e.pixel = px;
    e.primitive = prim;
    e.object = prim ? object : -1;
    return app::explain_pixel(sc, e);
  };
  EXPECT_EQ(explain("sv-zfail").visibility, 0.0f);
  const float soft = explain("wedges").visibility;
  EXPECT_GT(soft, 0.25f);
  EXPECT_LT(soft, 0.75f);
  const app::ExplainResult r = explain("sv-zfail", triangle);
  ASSERT_TRUE(r.primitive);
  EXPECT_GT(r.primitive->facing, 0.0f) << "only a light-facing triangle's volume is emitted";
  bool reached = false;
  for (const auto& s : shadows::stencil_steps(shadows::draws_of(r.history, "volumes")))
    reached = reached || (s.draw->object == object && s.draw->source_triangle(s.fragment->primitive_id, r.scene) == static_cast<long>(triangle));
  EXPECT_TRUE(reached) << "the triangle's volume changed the pixel's stencil";
  // What the geometry shader emitted is on the page, one row per primitive.
  ASSERT_FALSE(r.history.emitted.empty());
  EXPECT_NE(md.find("it emitted " + std::to_string(r.history.emitted.front().primitives.size()) + " primitives"), std::string::npos);

  // Every technique's row, and the truth's.
  for (const auto& t : shadows::techniques()) {
    if (t.name != "none") {
      EXPECT_NE(md.find("| `" + t.name + "` | "), std::string::npos) << t.name;
    }
  }
  EXPECT_NE(md.find("| ray-traced truth | "), std::string::npos);
}
