// The penumbra command line (app/cli.h): the subcommands render, bench, stress and info, their
// options and the exit codes. `penumbra render` draws a scene to a PNG; `penumbra info` describes
// a scene's meshes (triangles, welding, bounds, edges, closedness).
#include "app/cli.h"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/bench_command.h"
#include "app/bench_scaling.h"
#include "app/bench_sweep.h"
#include "app/peer_command.h"
#include "app/stress_command.h"
#include "app/cli_common.h"
#include "app/explain_command.h"
#include "app/pass_dump.h"
#include "app/render_algo.h"
#include "app/walkthrough.h"
#include "pipeline/draw.h"
#include "pipeline/image_io.h"
#include "scene/load.h"
#include "scene/prepare.h"
#include "scene/scene.h"
#include "shadows/frame.h"
#include "shadows/shadow_map.h"
#include "shadows/ground_truth.h"

using namespace penumbra;

namespace {

// Options every subcommand that loads a scene shares.
struct SceneArgs {
  std::string scene = "bunny";
  int resolution = 0;
  std::string light_shape;
  std::optional<float> light_radius;
  std::string light_size;
  std::string floor = "auto";
};

// --simd: the lane width of lane fragment shaders (PipelineOptions::simd); the same bytes either way.
const std::map<std::string, Simd> kSimdNames = {{"scalar", Simd::Scalar}, {"sse2", Simd::Sse2}};

void add_simd_option(CLI::App* cmd, std::string& simd) {
  cmd->add_option("--simd", simd, "Lane width of the fragment shaders: scalar (one fragment per call) or sse2 (a 2x2 quad per call)")
      ->check(CLI::IsMember({"scalar", "sse2"}))
      ->capture_default_str();
}

struct RenderArgs {
  SceneArgs scene;
  std::string res = "640x480";
  int threads = 0;
  std::string simd = "sse2";
  std::string out = "out/render.png";
  app::AlgoArgs algo;
  std::string visibility;   // R32F EXR of the visibility term
  std::string truth_visibility;   // R32F EXR of the ray-traced truth's visibility for the frame
  int truth_samples = shadows::kDefaultGroundTruthSamples;
  std::string stencil;      // the stencil buffer as a picture
  std::string dump_passes;  // a folder: every pass's pictures and index.html (app/pass_dump.h)
  bool stats = false;
};

struct BenchArgs {
  SceneArgs scene;
  std::string res = "640x480";
  int threads = 2;
  std::string simd = "sse2";
  int frames = 5;
  bool truth = false;
  int truth_samples = 1024;
  std::string format = "json";
  app::AlgoArgs algo;
  // The sweep (app/bench_sweep.h): without --algo, or with --sweep / --quick.
  bool sweep = false, quick = false;
  std::string out_dir = "out/bench";
  std::string font = app::plot::kDefaultFont;
  std::vector<std::string> blocks;
  // --peer (app/peer_command.h): against Mesa llvmpipe, in alternation.
  bool peer = false;
  std::string peer_exe;
  int peer_rounds = 3;
  std::vector<std::string> peer_algos;
  // --scaling (app/bench_scaling.h): 1 thread against --threads in one process, interleaved.
  bool scaling = false;
  std::vector<std::string> scaling_algos;
  // The bench subcommand as parsed, for the modes that act on whether an option was given rather
  // than on its value (CLI11's count): --algo choosing one configuration, the sweep's --res and
  // --truth-samples, the scaling bench's own default of --frames and its table without --format.
  const CLI::App* cmd = nullptr;
  bool given(const char* option) const { return cmd && cmd->count(option) > 0; }
};

struct StressArgs {
  bool quick = false;
  int threads = 2;
  std::string out = "bench/STRESS.md";
  std::vector<std::string> algos;
  std::string format = "text";
  std::string dump;
  std::optional<double> time_limit;   // seconds per (point, algorithm); unset: 30 quick, 120 full
  std::string assets;                 // --assets DIR: every glTF file under DIR instead of the matrix
};

struct ExplainArgs {
  SceneArgs scene;
  std::string res = "640x480";
  int threads = 1;
  std::string pixel;
  std::string format = "text";
  app::AlgoArgs algo;
  std::optional<std::uint32_t> primitive;
  int object = -1;
  bool truth = false;
  int truth_samples = shadows::kDefaultGroundTruthSamples;
};

// `penumbra explain` (app/explain_command.h).
int run_explain(const ExplainArgs& a);

struct InfoArgs {
  SceneArgs scene;
  std::string format = "text";
};

void add_scene_options(CLI::App* cmd, SceneArgs& a) {
  cmd->add_option("--resolution", a.resolution,
                  "Resolution of a procedural scene (sphere, torus, knot: tessellation n; fence: pickets)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--light-shape", a.light_shape, "Area-light shape, overriding the scene's")
      ->check(CLI::IsMember({"sphere", "rect"}));
  cmd->add_option("--light-radius", a.light_radius, "Sphere area-light radius (scene units)")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            float f = 0.0f;
            const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), f);
            if (ec != std::errc() || p != v.data() + v.size() || !(f > 0.0f) || !std::isfinite(f))
              return "expected a positive number, got '" + v + "'";
            return {};
          },
          "R"));
  cmd->add_option("--light-size", a.light_size, "Rect area-light size WxH (scene units)");
  cmd->add_option("--floor", a.floor, "Add a floor under a glTF scene: auto (when the file has no light), on, off")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
}

scene::Scene load(const SceneArgs& a) {
  scene::SceneOptions o;
  o.resolution = a.resolution;
  if (!a.light_shape.empty()) o.light.shape = a.light_shape == "rect" ? scene::LightShape::Rect : scene::LightShape::Sphere;
  if (a.light_radius) o.light.radius = *a.light_radius;
  if (!a.light_size.empty()) {
    const app::SizeWH s = app::parse_size(a.light_size, "--light-size");
    o.light.size = glm::vec2(s.width, s.height);
  }
  o.floor = a.floor == "on" ? scene::FloorMode::On : a.floor == "off" ? scene::FloorMode::Off : scene::FloorMode::Auto;
  scene::Scene s = scene::load_scene(a.scene, o);
  for (const auto& w : s.warnings) std::fprintf(stderr, "penumbra: warning: %s\n", w.c_str());
  return s;
}

int run_explain(const ExplainArgs& a) {
  const app::Resolution r = app::parse_resolution(a.res);
  app::ExplainOptions o;
  o.algo = a.algo;
  o.width = r.width;
  o.height = r.height;
  o.threads = a.threads;
  o.pixel = app::parse_pixel(a.pixel);
  o.primitive = a.primitive;
  o.object = a.object;
  o.truth = a.truth;
  o.truth_samples = a.truth_samples;
  const scene::Scene sc = load(a.scene);
  const app::ExplainResult res = app::explain_pixel(sc, o);
  if (a.format == "json") std::printf("%s\n", app::explain_json(res, o).dump().c_str());
  else std::printf("%s", app::explain_text(res, o).c_str());
  return 0;
}

int run_render(const RenderArgs& a) {
  const app::Resolution r = app::parse_resolution(a.res);
  const scene::Scene sc = load(a.scene);
  const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline pipeline(PipelineOptions{.threads = a.threads, .simd = kSimdNames.at(a.simd)});
  Framebuffer fb = shadows::make_frame_buffer(r.width, r.height);
  shadows::FrameOptions fo;
  fo.width = r.width;
  fo.height = r.height;
  shadows::PassTimes times;
  app::FrameStats stats;
  std::optional<app::PassDump> dump;
  if (!a.dump_passes.empty()) {
    dump.emplace(a.dump_passes, fb, app::plot::kDefaultFont);
    dump->attach(pipeline, ps);
    fo.observer = &*dump;
  }
  app::render_algorithm(pipeline, fb, ps, sc, a.algo, fo, times, stats);
  write_png(a.out, fb.color(0));
  if (dump) {
    const shadows::TechniqueInfo* t = shadows::find_technique(a.algo.algo);
    std::string title = "scene " + sc.name + ", " + std::to_string(r.width) + "x" + std::to_string(r.height);
    for (const auto& [flag, v] : a.algo.knobs.all()) title += ", " + flag + " " + shadows::knob_text(v);
    const std::vector<std::string> files = dump->finish(fb, *t, title);
    for (const auto& w : dump->warnings()) std::fprintf(stderr, "penumbra: warning: %s\n", w.c_str());
    std::fprintf(stderr, "penumbra render: %zu pictures of %zu passes and %s\n", dump->pictures().size(), t->passes.size(),
                 files.back().c_str());
  }
  if (!a.visibility.empty()) write_exr(a.visibility, fb.color(1));
  if (!a.truth_visibility.empty()) {
    // The truth of this frame's camera (each pixel's own camera ray), as `bench --truth` compares it.
    const shadows::GroundTruth gt(ps);
    const shadows::AreaLight light = shadows::area_light_from(ps.light, shadows::caster_bounds(ps).centre());
    const shadows::CameraMatrices cam = app::technique_camera(a.algo.algo, ps.camera, r.width, r.height);
    shadows::TraceOptions to;
    to.threads = pipeline.threads();
    const shadows::VisibilityImage v = gt.visibility(fb, cam, light, a.truth_samples, a.algo.get_as<std::uint32_t>("--seed"), to);
    write_exr(a.truth_visibility, v.visibility.data(), v.width, v.height, 1);
  }
  if (!a.stencil.empty()) shadows::write_stencil_png(a.stencil, fb);
  if (a.stats) {
    std::printf("%s\n", app::stats_json(a.algo.algo, times, stats).c_str());
  } else {
    std::printf("penumbra render: scene %s, %s, %dx%d, %d threads, %.2f ms -> %s\n", sc.name.c_str(), a.algo.algo.c_str(),
                r.width, r.height, pipeline.threads(), times.total(), a.out.c_str());
  }
  return 0;
}

// One way `penumbra bench` runs: the mode its options choose (the first in bench_modes() whose
// chosen() holds), its refusals of options it cannot honour (check: std::invalid_argument, exit
// 1, before any work), and the run (its exit code).
class BenchMode {
 public:
  virtual ~BenchMode() = default;
  virtual bool chosen(const BenchArgs& a) const = 0;
  virtual void check(const BenchArgs&) const {}
  virtual int run(const BenchArgs& a) const = 0;
};

// `penumbra bench --scaling`: every algorithm (or --scaling-algo ..., or
// --algo) at 1 and --threads threads, frames interleaved in one process; the table, or one JSON
// object / CSV row per algorithm with --format. Exit 1 when the two sides' frames differ.
class ScalingMode final : public BenchMode {
 public:
  bool chosen(const BenchArgs& a) const override { return a.scaling; }
  void check(const BenchArgs& a) const override {
    if (a.truth || a.sweep || a.quick || !a.blocks.empty() || a.peer)
      throw std::invalid_argument("--scaling times frames only: drop --truth, --sweep, --quick, --blocks, --peer");
    if (a.threads < 2)
      throw std::invalid_argument("--scaling compares 1 thread with --threads N, which must be at least 2 (got " +
                                  std::to_string(a.threads) + ")");
  }
  int run(const BenchArgs& a) const override {
    const app::Resolution r = app::parse_resolution(a.res);
    app::ScalingOptions o;
    o.scene_name = a.scene.scene;
    o.width = r.width;
    o.height = r.height;
    o.threads = a.threads;
    o.frames = a.given("--frames") ? a.frames : 20;
    // The algorithm options given (knobs) apply to every row; only the algorithm changes.
    const std::vector<std::string> names = !a.scaling_algos.empty() ? a.scaling_algos
                                           : a.given("--algo")     ? std::vector<std::string>{a.algo.algo}
                                                                   : app::algorithm_names();
    for (const auto& n : names) {
      app::AlgoArgs x = a.algo;
      x.algo = n;
      o.algos.push_back(x);
    }
    o.progress = [](const std::string& line) { std::fprintf(stderr, "penumbra bench --scaling: %s\n", line.c_str()); };
    const scene::Scene sc = load(a.scene);
    const app::ScalingResult res = app::run_scaling(sc, o);
    if (!a.given("--format")) std::printf("%s", app::scaling_markdown(o, res).c_str());
    else if (a.format == "csv") {
      std::printf("%s\n", app::scaling_csv_header().c_str());
      for (const auto& row : res.rows) std::printf("%s\n", app::scaling_csv(row).c_str());
    } else {
      for (const auto& row : res.rows) std::printf("%s\n", app::scaling_json(row).c_str());
    }
    std::fflush(stdout);
    for (const auto& row : res.rows)
      if (!row.image_identical)
        std::fprintf(stderr, "penumbra: error: bench --scaling: %s: the 1-thread and %d-thread frames differ (%s)\n",
                     row.algo.c_str(), row.threads, row.mismatch.c_str());
    return res.all_identical() ? 0 : 1;
  }
};

// `penumbra bench --peer`: penumbra's frame times against llvmpipe's, same settings.
class PeerMode final : public BenchMode {
 public:
  bool chosen(const BenchArgs& a) const override { return a.peer; }
  void check(const BenchArgs& a) const override {
    if (a.scene.resolution != 0 || !a.scene.light_shape.empty() || a.scene.light_radius || !a.scene.light_size.empty() ||
        a.scene.floor != "auto")
      throw std::invalid_argument("--peer: the peer renders the scene as loaded by name; drop --resolution, --light-*, --floor");
    if (a.truth || a.sweep || a.quick) throw std::invalid_argument("--peer times frames only: drop --truth, --sweep, --quick");
  }
  int run(const BenchArgs& a) const override {
    const app::Resolution r = app::parse_resolution(a.res);
    app::PeerBenchOptions o;
    if (!a.peer_algos.empty()) o.algorithms = a.peer_algos;
    else if (a.given("--algo")) o.algorithms = {a.algo.algo};
    o.scene_name = a.scene.scene;
    o.width = r.width;
    o.height = r.height;
    o.threads = a.threads;
    o.frames = a.frames;
    o.rounds = a.peer_rounds;
    o.peer_exe = app::find_peer_exe(a.peer_exe);   // a clear error before any work
    o.progress = [](const std::string& line) { std::fprintf(stderr, "penumbra bench --peer: %s\n", line.c_str()); };
    const scene::Scene sc = load(a.scene);
    std::printf("%s", app::peer_table_markdown(app::run_peer_bench(sc, o), o).c_str());
    return 0;
  }
};

// `penumbra bench` without --algo: the sweep over algorithms, knobs, scenes, lights,
// resolutions and threads; --algo restricts it to one algorithm, --res puts every row at one size.
class SweepMode final : public BenchMode {
 public:
  bool chosen(const BenchArgs& a) const override { return a.sweep || a.quick || !a.blocks.empty() || !a.given("--algo"); }
  int run(const BenchArgs& a) const override {
    app::SweepOptions o;
    o.quick = a.quick;
    o.out_dir = a.out_dir;
    o.frames = a.frames;
    o.font = a.font;
    o.blocks = a.blocks;
    o.truth_samples = a.given("--truth-samples") ? a.truth_samples : 0;
    if (a.given("--res")) {
      const app::Resolution r = app::parse_resolution(a.res);
      o.width = r.width;
      o.height = r.height;
    }
    if (a.given("--algo")) o.algorithms = {a.algo.algo};
    if (a.given("--scene") || a.given("--threads"))
      std::fprintf(stderr, "penumbra: warning: the sweep chooses its own scenes and threads; --scene and --threads are ignored\n");
    return app::sweep_command(o);
  }
};

// `penumbra bench --algo A`: one configuration, one JSON object (or CSV row).
class SingleMode final : public BenchMode {
 public:
  bool chosen(const BenchArgs&) const override { return true; }
  int run(const BenchArgs& a) const override {
    const app::Resolution r = app::parse_resolution(a.res);
    const scene::Scene sc = load(a.scene);
    app::BenchConfig c;
    c.algo = a.algo;
    c.scene_name = a.scene.scene;
    c.width = r.width;
    c.height = r.height;
    c.threads = a.threads;
    c.simd = kSimdNames.at(a.simd);
    c.frames = a.frames;
    c.truth = a.truth;
    c.truth_samples = a.truth_samples;
    const app::BenchRow row = app::run_bench(sc, c);
    if (a.format == "csv") std::printf("%s\n%s\n", app::csv_header().c_str(), app::to_csv(row).c_str());
    else std::printf("%s\n", app::to_json(row).c_str());
    return 0;
  }
};

// In the order they are tried: the single configuration is what remains.
const std::vector<const BenchMode*>& bench_modes() {
  static const ScalingMode scaling;
  static const PeerMode peer;
  static const SweepMode sweep;
  static const SingleMode single;
  static const std::vector<const BenchMode*> k = {&scaling, &peer, &sweep, &single};
  return k;
}

int run_bench(const BenchArgs& a) {
  for (const BenchMode* m : bench_modes())
    if (m->chosen(a)) {
      m->check(a);
      return m->run(a);
    }
  throw std::logic_error("bench: no mode chosen");
}

// Shortest decimal that reads back as the same float, as a JSON number (not 17 digits of double).
double json_float(float f) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, f);
  double d = 0.0;
  std::from_chars(buf, res.ptr, d);
  return d;
}

std::string vec(glm::vec3 v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", double(v.x), double(v.y), double(v.z));
  return buf;
}

// The stress matrix (issue 9): report to --out (temporary name, then renamed), failures to stdout.
int run_stress(const StressArgs& a, const std::string& command) {
  app::StressOptions o;
  o.quick = a.quick;
  o.threads = a.threads;
  o.algos = a.algos;
  o.dump_dir = a.dump;
  o.time_limit_s = a.time_limit;
  o.assets = a.assets;
  o.progress = [](const std::string& line) { std::fprintf(stderr, "penumbra stress: %s\n", line.c_str()); };
  const app::StressReport r = app::run_stress(o);
  std::string md = a.assets.empty() ? app::stress_markdown(r, command) : app::assets_markdown(r, command);
  const std::string load = app::load_average();
  const std::time_t now = std::time(nullptr);
  char date[32] = {};
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  md.insert(md.find('\n') + 1, "\nMachine: 2-core AMD EPYC VM, Debian 12, GCC 12.2, Release build; " + std::string(date) +
                                  "; load average (1 min) at the end of the run: " + load.substr(0, load.find(' ')) + ".\n");
  app::write_text(a.out, md);
  std::printf("%s", (a.format == "json" ? app::stress_json(r) : app::stress_text(r)).c_str());
  return r.failures() == 0 ? 0 : 1;
}

int run_info(const InfoArgs& a) {
  const scene::Scene sc = load(a.scene);
  if (a.format == "json") {
    for (const auto& o : sc.objects) {
      const scene::MeshInfo m = scene::describe(o);
      nlohmann::ordered_json j;
      j["name"] = m.name;
      j["triangles"] = m.triangles;
      j["vertices"] = m.vertices;
      j["welded_vertices"] = m.welded_vertices;
      j["bounds_min"] = {json_float(m.bounds.min.x), json_float(m.bounds.min.y), json_float(m.bounds.min.z)};
      j["bounds_max"] = {json_float(m.bounds.max.x), json_float(m.bounds.max.y), json_float(m.bounds.max.z)};
      j["boundary_edges"] = m.edges.boundary_edges;
      j["nonmanifold_edges"] = m.edges.nonmanifold_edges;
      j["misoriented_edges"] = m.edges.misoriented_edges;
      j["degenerate_triangles"] = m.degenerate_triangles;
      j["closed"] = m.closed();
      j["casts_shadow"] = m.casts_shadow;
      std::printf("%s\n", j.dump().c_str());
    }
    return 0;
  }
  const auto& c = sc.camera;
  const auto& l = sc.light;
  std::printf("scene %s: %zu meshes\n", sc.name.c_str(), sc.objects.size());
  std::printf("  camera: eye %s, target %s, fov %g, near %g, far %g\n", vec(c.eye).c_str(), vec(c.target).c_str(),
              double(c.fov_y_degrees), double(c.near), double(c.far));
  const char* type = l.type == scene::LightType::Directional ? "directional" : l.type == scene::LightType::Spot ? "spot" : "point";
  if (l.shape == scene::LightShape::Sphere)
    std::printf("  light: %s at %s, sphere radius %g\n", type, vec(l.position).c_str(), double(l.radius));
  else
    std::printf("  light: %s at %s, rect %g x %g\n", type, vec(l.position).c_str(), double(l.size.x), double(l.size.y));
  for (const auto& o : sc.objects) {
    const scene::MeshInfo m = scene::describe(o);
    std::printf("mesh %s%s\n", m.name.c_str(), m.casts_shadow ? "" : " (not a caster)");
    std::printf("  triangles %zu, vertices %zu (welded %zu)\n", m.triangles, m.vertices, m.welded_vertices);
    std::printf("  bounds %s .. %s\n", vec(m.bounds.min).c_str(), vec(m.bounds.max).c_str());
    std::printf("  edges %zu: boundary %zu, non-manifold %zu, misoriented %zu; degenerate triangles %zu\n", m.edges.edges,
                m.edges.boundary_edges, m.edges.nonmanifold_edges, m.edges.misoriented_edges, m.degenerate_triangles);
    std::printf("  closed: %s\n", m.closed() ? "yes" : "no");
  }
  return 0;
}

}  // namespace

int penumbra::app::run_cli(int argc, char** argv) {
  CLI::App app{"Penumbra: real-time shadow algorithms on a deterministic software GPU pipeline"};
  app.require_subcommand(1);

  RenderArgs ra;
  CLI::App* render = app.add_subcommand("render", "Render a scene to a PNG image");
  render->add_option("--scene", ra.scene.scene, "bunny|sphere|torus|knot|fence|boxes|slabs|shapes or PATH.gltf|PATH.glb")
      ->capture_default_str();
  add_scene_options(render, ra.scene);
  render->add_option("--res", ra.res, "Output resolution WxH")->check(app::resolution_validator())->capture_default_str();
  render->add_option("--threads", ra.threads, "Worker threads (default: all hardware threads)")
      ->check(CLI::Range(1, 256));
  add_simd_option(render, ra.simd);
  render->add_option("--out", ra.out, "Output PNG path")->capture_default_str();
  app::add_algo_options(render, ra.algo);
  render->add_option("--visibility", ra.visibility, "Also write the visibility term as an R32F EXR");
  render->add_option("--truth-visibility", ra.truth_visibility,
                     "Also write the ray-traced truth's visibility (Embree, each pixel's own camera ray) as an R32F EXR")
      ->type_name("PATH");
  render->add_option("--truth-samples", ra.truth_samples, "Ground-truth rays per pixel (--truth-visibility)")
      ->check(CLI::Range(1, shadows::kMaxSamples))
      ->capture_default_str();
  render->add_option("--stencil", ra.stencil, "Also write the stencil buffer as a PNG (green 0, red non-zero)");
  render->add_option("--dump-passes", ra.dump_passes,
                     "Also write, after each pass, pictures of the buffers it changed (depth, stencil counts, visibility, "
                     "shadow map, radiance, colour) and DIR/index.html, a contact sheet of them")
      ->type_name("DIR");
  render->add_flag("--stats", ra.stats, "Print one JSON line: total_ms, <pass>_ms and the technique's counts");

  BenchArgs ba;
  CLI::App* bench = app.add_subcommand("bench", "Time one configuration (--algo; median of frames, with --truth its error), or without --algo sweep them all");
  bench->add_option("--scene", ba.scene.scene, "bunny|sphere|torus|knot|fence|boxes|slabs|shapes or PATH.gltf|PATH.glb")
      ->capture_default_str();
  add_scene_options(bench, ba.scene);
  bench->add_option("--res", ba.res, "Output resolution WxH")->check(app::resolution_validator())->capture_default_str();
  bench->add_option("--threads", ba.threads, "Worker threads")->check(CLI::Range(1, 256))->capture_default_str();
  add_simd_option(bench, ba.simd);
  bench->add_option("--frames", ba.frames, "Timed frames after one warm-up frame")->check(CLI::Range(1, 10000))->capture_default_str();
  bench->add_flag("--truth", ba.truth, "Compare the visibility with the ray-traced ground truth");
  bench->add_option("--truth-samples", ba.truth_samples, "Ground-truth rays per pixel")->check(CLI::Range(1, 65536))->capture_default_str();
  bench->add_option("--format", ba.format, "json (one object per line) or csv")->check(CLI::IsMember({"json", "csv"}))->capture_default_str();
  app::add_algo_options(bench, ba.algo);
  bench->add_flag("--sweep", ba.sweep, "Run the sweep (the default without --algo; with --algo only that algorithm)");
  bench->add_flag("--quick", ba.quick, "The reduced sweep (under 2 minutes)");
  bench->add_option("--out-dir", ba.out_dir, "Sweep outputs: sweep.csv, sweep.md, pareto.png, growth.csv, growth.png, tables.md")
      ->capture_default_str();
  bench->add_option("--font", ba.font, "TrueType font of the sweep's plot labels")->capture_default_str();
  bench->add_option("--blocks", ba.blocks, "Sweep only these blocks (repeatable; large-lights runs only when named)")->check(CLI::IsMember(app::sweep_blocks()));
  bench->add_flag("--peer", ba.peer, "Time penumbra against Mesa llvmpipe (bench/penumbra_peer) in alternation; print the ratios");
  bench->add_option("--peer-exe", ba.peer_exe, "The peer program (default: bench/penumbra_peer next to penumbra)");
  bench->add_option("--peer-rounds", ba.peer_rounds, "--peer: rounds of alternation")->check(CLI::Range(1, 100))->capture_default_str();
  bench->add_flag("--scaling", ba.scaling,
                  "1 thread against --threads N (default 2) in one process, frames interleaved; ratios, cores used, same-bytes check");
  bench->add_option("--scaling-algo", ba.scaling_algos, "--scaling: only these algorithms (repeatable; default all, or --algo)")
      ->check(CLI::IsMember(app::algorithm_names()));
  bench->add_option("--peer-algo", ba.peer_algos, "--peer: only these algorithms (repeatable; default all shared)")
      ->check(CLI::IsMember(app::peer_algorithms()));

  StressArgs sa;
  CLI::App* stress = app.add_subcommand("stress", "Run every algorithm through the numerical stress matrix and check its invariants");
  stress->add_flag("--quick", sa.quick, "The reduced matrix (as the tests run it)");
  stress->add_option("--threads", sa.threads, "Worker threads of the main render (determinism also runs 1, 2 and 3)")
      ->check(CLI::Range(1, 256))->capture_default_str();
  stress->add_option("--out", sa.out, "Markdown report path")->capture_default_str();
  stress->add_option("--algo", sa.algos, "Restrict to these algorithms (repeatable)")->check(CLI::IsMember(app::algorithm_names()));
  stress->add_option("--format", sa.format, "Standard output: text (failures and a summary) or json (one object per run)")
      ->check(CLI::IsMember({"text", "json"}))->capture_default_str();
  stress->add_option("--assets", sa.assets,
                     "Instead of the matrix, every glTF file under DIR (.gltf, .glb) that loads, at 320x240, through every "
                     "algorithm and the same invariants (no truth, no studies); write the report with --out (e.g. bench/ASSETS.md)")
      ->type_name("DIR");
  stress->add_option("--dump", sa.dump, "Also write every main render as PNGs (colour, stencil, visibility) into this folder");
  stress->add_option("--time-limit", sa.time_limit,
                     "Seconds each (point, algorithm) may take before it fails, scaled up with the pixels beyond 1001x733 "
                     "(default 30 with --quick, 120 without; 0: no limit and no hang watchdog)")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            double d = 0.0;
            const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), d);
            if (ec != std::errc() || p != v.data() + v.size() || !(d >= 0.0) || !std::isfinite(d))
              return "expected a number of seconds >= 0 (0: no limit), got '" + v + "'";
            return {};
          },
          "SECONDS"));

  ExplainArgs ea;
  CLI::App* explain = app.add_subcommand("explain", "Why a pixel has its value: its history through every pass, and the technique's account");
  explain->add_option("--scene", ea.scene.scene, "bunny|sphere|torus|knot|fence|boxes|slabs|shapes or PATH.gltf|PATH.glb")
      ->capture_default_str();
  add_scene_options(explain, ea.scene);
  explain->add_option("--res", ea.res, "Frame resolution WxH")->check(app::resolution_validator())->capture_default_str();
  explain->add_option("--threads", ea.threads, "Worker threads (the history is the same for any count)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  explain->add_option("--pixel", ea.pixel, "The pixel X,Y (0,0 the bottom-left pixel, as gl_FragCoord)")->required();
  explain->add_option("--format", ea.format, "Output format: text, or json (one object: visibility, passes, account)")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  explain->add_option("--primitive", ea.primitive,
                      "Also show the geometry stage of this input triangle of a caster's triangles with adjacency: its six "
                      "vertices, its and its neighbours' facing, the silhouette edges and what the geometry shader emitted");
  explain->add_option("--object", ea.object, "The object of --primitive (default: the first shadow caster)")->check(CLI::NonNegativeNumber);
  explain->add_flag("--truth", ea.truth,
                    "Also trace the ray-traced truth at the pixel (Embree, the pixel's own camera ray): each ray to the "
                    "light, lit or blocked and by which triangle, samples lit of samples");
  explain->add_option("--truth-samples", ea.truth_samples, "Ground-truth rays (--truth)")
      ->check(CLI::Range(1, shadows::kMaxSamples))
      ->capture_default_str();
  app::add_algo_options(explain, ea.algo);

  app::WalkthroughOptions wo;
  CLI::App* walk = app.add_subcommand("walkthrough",
                                      "Write DIR/walkthrough.md: one bunny triangle through every stage and one shadowed pixel through every "
                                      "pass, with the pictures, from real output");
  walk->add_option("--out", wo.out, "The folder of walkthrough.md (its pictures go to DIR/walkthrough/)")->capture_default_str();

  InfoArgs ia;
  ia.scene.floor = "off";
  CLI::App* info = app.add_subcommand("info", "Describe a scene's meshes: triangles, welding, bounds, edges, closedness");
  info->add_option("scene", ia.scene.scene, "bunny|sphere|torus|knot|fence|boxes|slabs|shapes or PATH.gltf|PATH.glb")->required();
  add_scene_options(info, ia.scene);
  info->add_option("--format", ia.format, "Output format: text, or json (one object per mesh and line)")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*render) return run_render(ra);
    if (*info) return run_info(ia);
    if (*explain) return run_explain(ea);
    if (*walk) {
      const std::vector<std::string> files = app::write_walkthrough(wo);
      std::printf("penumbra walkthrough: %zu files, %s\n", files.size(), files.back().c_str());
      return 0;
    }
    if (*bench) {
      ba.cmd = bench;
      return run_bench(ba);
    }
    if (*stress) {
      std::string command = "penumbra";
      for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
      return run_stress(sa, command);
    }
  } catch (const CLI::ValidationError& e) {
    std::fprintf(stderr, "penumbra: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
