// The skips block of the bench: each skip on and off, alternating, same frame bytes.
#include "app/cli_common.h"
#include "app/bench_skips.h"
#include "app/table.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include <glm/gtc/matrix_transform.hpp>

#include "scene/load.h"

namespace penumbra::app {

const std::vector<SkipSwitch>& skip_switches() {
  using P = PipelineOptions;
  using A = AlgoArgs;
  static const std::vector<SkipSwitch> k = {
      {"skip_empty_tiles", "visit only 64x64 tiles whose bin is non-empty", "pcf", {}, [](P& p, A&) { p.skip_empty_tiles = false; },
       "PipelineOptions::skip_empty_tiles = false"},
      {"hierarchical_reject", "bin / rasterize only tiles and 8x8 blocks the edge functions can reach", "pcf", {},
       [](P& p, A&) { p.hierarchical_reject = false; p.trivial_accept = false; },
       "PipelineOptions::hierarchical_reject = false (and trivial_accept: it needs it)"},
      {"trivial_accept", "8x8 blocks wholly inside a triangle skip the per-pixel edge tests", "pcf", {},
       [](P& p, A&) { p.trivial_accept = false; }, "PipelineOptions::trivial_accept = false"},
      {"early_tests", "depth / stencil test before the fragment shader (early and stencil rejection)", "sv-zfail", {},
       [](P& p, A&) { p.early_tests = false; }, "PipelineOptions::early_tests = false"},
      {"early_tests", "depth test before the fragment shader (early depth rejection)", "pcss", {},
       [](P& p, A&) { p.early_tests = false; }, "PipelineOptions::early_tests = false"},
      {"hierarchical_depth", "8x8 blocks that provably all fail (or pass) the depth test decided as a whole", "sv-zfail", {},
       [](P& p, A&) { p.hierarchical_depth = false; }, "PipelineOptions::hierarchical_depth = false"},
      {"hierarchical_depth", "8x8 blocks that provably all fail (or pass) the depth test decided as a whole", "pcf", {},
       [](P& p, A&) { p.hierarchical_depth = false; }, "PipelineOptions::hierarchical_depth = false"},
      {"skip_null_draws", "no fragment work for draws that write nothing", "wedges", {},
       [](P& p, A&) { p.skip_null_draws = false; }, "PipelineOptions::skip_null_draws = false"},
      {"fast_no_shader", "depth / stencil-only draws without fragment-stage calls", "sv-zfail", {},
       [](P& p, A&) { p.fast_no_shader = false; }, "PipelineOptions::fast_no_shader = false"},
      {"fast_no_shader", "depth-only shadow-map pass without fragment-stage calls", "pcf", {},
       [](P& p, A&) { p.fast_no_shader = false; }, "PipelineOptions::fast_no_shader = false"},
      {"pcss_early_outs", "PCSS: no filter where its footprint is provably all lit / all blocked", "pcss", {}, [](P&, A& a) { a.set("--no-early-out", true); },
       "--no-early-out"},
      {"light_facing_rejection", "no shadow lookup for fragments facing away from the light", "pcss", {},
       [](P&, A& a) { a.set("--no-light-facing-rejection", true); }, "--no-light-facing-rejection"},
      {"light_facing_rejection", "no shadow lookup for fragments facing away from the light", "pcf", {},
       [](P&, A& a) { a.set("--no-light-facing-rejection", true); }, "--no-light-facing-rejection"},
      {"clear_touched_only", "full clears rewrite only the 64x64 tiles touched since the last clear", "pcf", {},
       [](P&, A& a) { a.set("--no-touched-clears", true); }, "--no-touched-clears"},
      {"clear_touched_only", "full clears rewrite only the 64x64 tiles touched since the last clear", "sv-zfail", {},
       [](P&, A& a) { a.set("--no-touched-clears", true); }, "--no-touched-clears"},
      {"clear_touched_only", "full clears rewrite only the 64x64 tiles touched since the last clear", "wedges", {},
       [](P&, A& a) { a.set("--no-touched-clears", true); }, "--no-touched-clears"},
      {"wedge_plane_rejection", "wedges: no coverage for fragments outside the wedge planes", "wedges", {},
       [](P&, A& a) { a.set("--no-wedge-plane-rejection", true); }, "--no-wedge-plane-rejection"},
      {"caster_culling", "no volume for casters whose shadow cannot reach the view", "sv-zfail", {},
       [](P&, A& a) { a.set("--no-caster-culling", true); }, "--no-caster-culling"},
      {"caster_culling", "no volume for casters whose shadow cannot reach the view", "accum", {{"--samples", 4}},
       [](P&, A& a) { a.set("--no-caster-culling", true); }, "--no-caster-culling"},
      {"caster_culling", "no map draw for casters none of whose texels a visible fragment reads", "pcf", {},
       [](P&, A& a) { a.set("--no-caster-culling", true); }, "--no-caster-culling"},
      {"caster_culling", "no umbra or wedges for casters none of whose primitives can reach the view", "wedges", {},
       [](P&, A& a) { a.set("--no-caster-culling", true); }, "--no-caster-culling"},
      // The same where it fires. The copies widen the casters' bounds around the light, which
      // would pick a cube map (never culled) for pcf: the frustum projection is asked for.
      {"caster_culling", "no volume for casters whose shadow cannot reach the view", "sv-zfail", {},
       [](P&, A& a) { a.set("--no-caster-culling", true); }, "--no-caster-culling", "bunny-offscreen"},
      {"caster_culling", "no map draw for casters none of whose texels a visible fragment reads", "pcf",
       {{"--shadow-projection", std::string("frustum")}}, [](P&, A& a) { a.set("--no-caster-culling", true); }, "--no-caster-culling",
       "bunny-offscreen"},
      // The map's casters are culled there, so whole tiles of the 2048^2 map stay untouched.
      {"clear_touched_only", "full clears rewrite only the 64x64 tiles touched since the last clear", "pcf",
       {{"--shadow-projection", std::string("frustum")}}, [](P&, A& a) { a.set("--no-touched-clears", true); }, "--no-touched-clears",
       "bunny-offscreen"},
      {"caster_culling", "no umbra or wedges for casters none of whose primitives can reach the view", "wedges", {},
       [](P&, A& a) { a.set("--no-caster-culling", true); }, "--no-caster-culling", "bunny-offscreen"},
  };
  return k;
}

scene::Scene skips_scene(const std::string& name) {
  scene::SceneOptions so;
  so.light.radius = 0.3f;  // the sweep's medium light
  if (name == "bunny") return scene::load_scene("bunny", so);
  if (name == "bunny-offscreen") {
    scene::Scene s = scene::load_scene("bunny", so);
    s.name = name;
    const scene::Object* bunny = nullptr;
    for (const auto& o : s.objects)
      if (o.casts_shadow) bunny = &o;
    if (!bunny) throw std::invalid_argument("skips: the bunny scene has no caster");
    const scene::Object copy = *bunny;
    // Beside the view (the camera at (1.5, 6.5, 13) looks at (0, 2, 0)) and behind it; the light
    // at (-6, 12, 5) throws their shadows further out.
    for (const glm::vec3 at : {glm::vec3(-24.0f, 0.0f, -2.0f), glm::vec3(24.0f, 0.0f, -4.0f), glm::vec3(-14.0f, 0.0f, 22.0f),
                               glm::vec3(12.0f, 0.0f, 24.0f)}) {
      scene::Object o = copy;
      o.transform = glm::translate(glm::mat4(1.0f), at) * copy.transform;
      s.objects.push_back(std::move(o));
    }
    return s;
  }
  throw std::invalid_argument("skips: unknown scene '" + name + "'");
}

namespace {

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}


std::string stats_text(const std::vector<std::pair<std::string, double>>& s, const char* sep) {
  std::string out;
  for (const auto& [k, v] : s) out += (out.empty() ? "" : sep) + k + "=" + fmt("%.0f", v);
  return out;
}

}  // namespace

SkipsResult run_skips(const SweepOptions& o) {
  const auto t_start = shadows::Clock::now();
  SkipsResult res;
  res.load_before = load_average();
  const bool fixed = o.width > 0 && o.height > 0;
  const int w = fixed ? o.width : o.quick ? 320 : 640, h = fixed ? o.height : o.quick ? 240 : 480;
  const int frames = std::max(1, o.frames);
  std::map<std::string, std::pair<scene::Scene, shadows::PreparedScene>> scenes;
  shadows::FrameOptions fo;
  fo.width = w;
  fo.height = h;
  const auto& rows = skip_switches();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const SkipSwitch& sw = rows[i];
    if (!o.algorithms.empty() && std::find(o.algorithms.begin(), o.algorithms.end(), sw.algo) == o.algorithms.end()) continue;
    SkipRow row;
    row.name = sw.name;
    row.what = sw.what;
    row.algo = sw.algo;
    row.knobs = shadows::knobs_text(sw.knobs);
    row.off_text = sw.off_text;
    row.scene = sw.scene;
    row.width = w;
    row.height = h;
    row.threads = 2;
    row.frames = frames;
    try {
      if (!scenes.count(sw.scene)) {
        scene::Scene sc = skips_scene(sw.scene);
        shadows::PreparedScene ps = shadows::prepare(sc);
        scenes.emplace(sw.scene, std::make_pair(std::move(sc), std::move(ps)));
      }
      const scene::Scene& sc = scenes.at(sw.scene).first;
      const shadows::PreparedScene& ps = scenes.at(sw.scene).second;
      PipelineOptions po_on{.threads = 2}, po_off{.threads = 2};
      AlgoArgs a_on = algo_args(sw.algo, sw.knobs, "skips"), a_off = a_on;
      sw.off(po_off, a_off);
      Pipeline p_on(po_on), p_off(po_off);
      Framebuffer fb_on = shadows::make_frame_buffer(w, h), fb_off = shadows::make_frame_buffer(w, h);
      std::vector<double> t_on, t_off;
      auto frame = [&](bool on, bool timed) {
        shadows::PassTimes t;
        FrameStats st;
        const auto t0 = shadows::Clock::now();
        render_algorithm(on ? p_on : p_off, on ? fb_on : fb_off, ps, sc, on ? a_on : a_off, fo, t, st);
        const double ms = shadows::ms_since(t0);
        if (timed) (on ? t_on : t_off).push_back(ms);
        (on ? row.stats_on : row.stats_off) = st.values;
      };
      frame(true, false);  // warm-up of each side: caches, allocations
      frame(false, false);
      for (int f = 0; f < frames; ++f) {
        const bool on_first = f % 2 == 0;
        frame(on_first, true);
        frame(!on_first, true);
      }
      row.ms_on = median_of(t_on);
      row.ms_off = median_of(t_off);
      row.ratio = row.ms_on > 0 ? row.ms_off / row.ms_on : 0.0;
      row.image_identical = same_bytes(fb_on.color(0).rgba8(), fb_off.color(0).rgba8()) &&
                            same_bytes(fb_on.color(1).floats(), fb_off.color(1).floats());
    } catch (const std::exception& e) {
      row.failure = e.what();
    }
    if (o.log) {
      std::fprintf(o.log, "[skips %zu/%zu] %s on %s%s: ", i + 1, rows.size(), row.name.c_str(), row.algo.c_str(),
                   row.scene == "bunny" ? "" : (" (" + row.scene + ")").c_str());
      if (!row.failure.empty()) std::fprintf(o.log, "FAILED: %s\n", row.failure.c_str());
      else
        std::fprintf(o.log, "on %.2f ms, off %.2f ms, off/on %.3f, image %s\n", row.ms_on, row.ms_off, row.ratio,
                     row.image_identical ? "identical" : "DIFFERS");
      std::fflush(o.log);
    }
    res.rows.push_back(std::move(row));
  }
  res.load_after = load_average();
  res.seconds = shadows::ms_since(t_start) / 1000.0;
  return res;
}

namespace {

std::vector<std::string> skips_csv_columns() {
  return {"skip", "algo", "scene", "knobs", "off", "res", "threads", "frames", "ms_on", "ms_off", "ratio_off_on", "image_identical",
          "stats_on", "stats_off", "failure"};
}

}  // namespace

std::string skips_csv_header() { return csv_line(skips_csv_columns()); }

std::string skips_markdown(const SweepOptions& o, const SkipsResult& r) {
  std::ostringstream m;
  m << "# Skips (design contract 4): each on and off\n\n";
  m << "Bunny scene (bunny-offscreen: with four copies of the bunny out of view), medium light (sphere radius 0.3), "
    << (r.rows.empty() ? std::string("-") : std::to_string(r.rows[0].width) + "x" + std::to_string(r.rows[0].height))
    << ", 2 threads; per side one warm-up frame, then " << std::max(1, o.frames)
    << " timed frames, on and off alternating (medians). `off / on` > 1: the skip saves time. "
    << "`image identical`: colour (target 0) and visibility (target 1) bytes equal with the skip on and off. "
    << fmt("%.0f", r.seconds) << " s; load average before " << r.load_before << ", after " << r.load_after << ".\n\n";
  Table t({"skip", "what it skips", "algo", "off by", "ms on", "ms off", "off / on", "image identical",
           "counters on (off where different)"});
  for (const SkipRow& row : r.rows) {
    std::vector<std::string> c = {row.name, row.what,
                                  row.algo + (row.knobs.empty() ? "" : " " + row.knobs) + (row.scene == "bunny" ? "" : " (" + row.scene + ")"),
                                  "`" + row.off_text + "`"};
    if (!row.failure.empty()) {
      c.push_back("failed: " + row.failure);
      c.resize(t.columns());
      t.add(std::move(c));
      continue;
    }
    std::string counters = stats_text(row.stats_on, ", ");
    if (row.stats_on != row.stats_off) counters += " (off: " + stats_text(row.stats_off, ", ") + ")";
    for (std::string x : {fmt("%.2f", row.ms_on), fmt("%.2f", row.ms_off), fmt("%.3f", row.ratio),
                          std::string(row.image_identical ? "yes" : "**NO**"), counters})
      c.push_back(std::move(x));
    t.add(std::move(c));
  }
  m << t.markdown();
  return m.str();
}

std::vector<std::string> write_skips_outputs(const SweepOptions& o, const SkipsResult& r) {
  namespace fs = std::filesystem;
  fs::create_directories(o.out_dir);
  const std::string csv_path = (fs::path(o.out_dir) / "skips.csv").string();
  const std::string md_path = (fs::path(o.out_dir) / "skips.md").string();
  Table csv(skips_csv_columns());
  for (const SkipRow& row : r.rows) {
    std::vector<std::string> c = {row.name,   row.algo, row.scene, row.knobs, row.off_text, std::to_string(row.width) + "x" + std::to_string(row.height),
                                  std::to_string(row.threads), std::to_string(row.frames)};
    if (row.failure.empty()) {
      for (std::string x : {stream_number(row.ms_on), stream_number(row.ms_off), stream_number(row.ratio),
                            std::string(row.image_identical ? "true" : "false"), stats_text(row.stats_on, ";"),
                            stats_text(row.stats_off, ";"), std::string()})
        c.push_back(std::move(x));
    } else {
      c.resize(csv.columns() - 1);
      c.push_back(row.failure);   // quoted by the writer when it holds a comma
    }
    csv.add(std::move(c));
  }
  write_text(csv_path, csv.csv());
  write_text(md_path, skips_markdown(o, r));
  return {csv_path, md_path};
}

}  // namespace penumbra::app
