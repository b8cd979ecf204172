// penumbra: the command line. `penumbra render` draws a scene to a PNG.
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "app/cli_common.h"
#include "pipeline/draw.h"
#include "pipeline/image_io.h"
#include "scene/scene.h"
#include "shadows/frame.h"

using namespace penumbra;

namespace {

struct RenderArgs {
  std::string res = "640x480";
  int threads = 0;
  std::string out = "out/render.png";
};

int run_render(const RenderArgs& a) {
  const app::Resolution r = app::parse_resolution(a.res);
  const scene::Scene sc = scene::make_default_scene();
  const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline pipeline(PipelineOptions{.threads = a.threads});
  Framebuffer fb(r.width, r.height);
  shadows::FrameOptions fo;
  fo.width = r.width;
  fo.height = r.height;
  shadows::PassTimes times;
  shadows::render_unshadowed(pipeline, fb, ps, fo, times);
  write_png(a.out, fb.color(0));
  std::printf("penumbra render: scene %s, %dx%d, %d threads, %.2f ms -> %s\n", sc.name.c_str(), r.width, r.height,
              pipeline.threads(), times.total(), a.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Penumbra: real-time shadow algorithms on a deterministic software GPU pipeline"};
  app.require_subcommand(1);

  RenderArgs ra;
  CLI::App* render = app.add_subcommand("render", "Render a scene to a PNG image");
  render->add_option("--res", ra.res, "Output resolution WxH")->check(app::resolution_validator())->capture_default_str();
  render->add_option("--threads", ra.threads, "Worker threads (default: all hardware threads)")
      ->check(CLI::Range(1, 256));
  render->add_option("--out", ra.out, "Output PNG path")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*render) return run_render(ra);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
