// The bench sweep: plan (blocks, deduplicated), run (scene by scene, truth cached by depth
// buffer), and its outputs (CSV, Markdown, Pareto and growth plots, the report's tables).
#include "app/cli_common.h"
#include "app/bench_sweep.h"
#include "app/bench_skips.h"
#include "app/bench_lod.h"
#include "app/bench_large_lights.h"
#include "app/table.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "scene/load.h"
#include "shadows/area_light.h"
#include "shadows/shadow_map.h"

namespace penumbra::app {

const std::vector<std::string>& sweep_blocks() {
  static const std::vector<std::string> k = {"knobs", "scene-light", "res-threads", "growth-tris", "growth-px", "table-5.1", "table-5.2", "skips", "lod", "large-lights"};
  return k;
}

const std::vector<LightSize>& light_sizes() {
  static const std::vector<LightSize> k = {{"small", 0.1f}, {"medium", 0.3f}, {"large", 0.9f}};
  return k;
}

namespace {

float light_radius(const std::string& name) {
  for (const LightSize& l : light_sizes())
    if (l.name == name) return l.radius;
  throw std::invalid_argument("unknown light size '" + name + "'");
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string res_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// The quality knobs of an algorithm (its registry entry's sweep grid) at their defaults, spelled
// out, so that a knob sweep's default point and the default-knob rows of the other blocks are one
// configuration.
shadows::KnobSequence default_knobs(const std::string& algo) {
  const shadows::TechniqueInfo* t = shadows::find_technique(algo);
  if (!t) return {};
  const AlgoArgs defaults;
  shadows::KnobSequence knobs;
  for (const std::string& flag : t->sweep.quality) knobs.emplace_back(flag, defaults.get(flag));
  return knobs;
}

// `knobs` with `flag` set to `value`: in its place when present, else appended.
shadows::KnobSequence with(shadows::KnobSequence knobs, const std::string& flag, const shadows::KnobValue& value) {
  for (auto& [f, v] : knobs)
    if (f == flag) {
      v = value;
      return knobs;
    }
  knobs.emplace_back(flag, value);
  return knobs;
}

std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h = 14695981039346656037ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}


// Rays per pixel of the truth: the option, else 1024 (the full sweep) or 256 (quick: noise
// bound 0.031 per pixel instead of 0.016, still under the errors it measures, see ground_truth.h).
int truth_samples_of(const SweepOptions& o) {
  return o.truth_samples > 0 ? o.truth_samples : o.quick ? 256 : shadows::kDefaultGroundTruthSamples;
}

bool has_group(const SweepPoint& p, const std::string& g) {
  return std::find(p.groups.begin(), p.groups.end(), g) != p.groups.end();
}

}  // namespace

std::string SweepPoint::knob_text() const { return shadows::knobs_text(knobs); }

std::string SweepPoint::key() const {
  std::ostringstream o;
  o << scene << '|' << scene_resolution << '|' << light_radius << '|' << width << 'x' << height << '|' << threads << '|'
    << algo << '|' << knob_text();
  return o.str();
}

std::vector<SweepPoint> sweep_plan(const SweepOptions& o) {
  std::vector<std::string> algos = o.algorithms.empty() ? algorithm_names() : o.algorithms;
  const std::vector<std::string> names = algorithm_names();   // by value: one vector, one pair of iterators
  for (const std::string& a : algos)
    if (std::find(names.begin(), names.end(), a) == names.end())
      throw std::invalid_argument("sweep: unknown algorithm '" + a + "' (choose from " + join(names, ", ") + ")");
  auto has = [&](const std::string& a) { return std::find(algos.begin(), algos.end(), a) != algos.end(); };
  for (const std::string& b : o.blocks)
    if (std::find(sweep_blocks().begin(), sweep_blocks().end(), b) == sweep_blocks().end())
      throw std::invalid_argument("sweep: unknown block '" + b + "' (choose from " + join(sweep_blocks(), ", ") + ")");
  auto wanted = [&](const std::string& g) { return o.blocks.empty() || std::find(o.blocks.begin(), o.blocks.end(), g) != o.blocks.end(); };

  const bool fixed = o.width > 0 && o.height > 0;
  const int bw = fixed ? o.width : o.quick ? 320 : 640, bh = fixed ? o.height : o.quick ? 240 : 480;
  struct Res { int w, h; };
  std::vector<Res> resolutions = fixed ? std::vector<Res>{{bw, bh}}
                                 : o.quick ? std::vector<Res>{{320, 240}, {640, 480}}
                                           : std::vector<Res>{{640, 480}, {1024, 768}, {1920, 1080}};
  std::vector<Res> pixel_growth = fixed ? std::vector<Res>{{std::max(8, bw / 2), std::max(8, bh / 2)}, {bw, bh}, {2 * bw, 2 * bh}}
                                  : o.quick ? std::vector<Res>{{160, 120}, {320, 240}, {640, 480}}
                                            : std::vector<Res>{{320, 240}, {640, 480}, {1024, 768}, {1920, 1080}};
  // Torus tessellation n: 4 n^2 triangles (1k .. 1M in the full sweep).
  const std::vector<int> torus_n = o.quick ? (fixed ? std::vector<int>{8, 16, 32} : std::vector<int>{8, 32, 128})
                                           : std::vector<int>{16, 32, 64, 128, 256, 512};
  const std::vector<int> threads = {1, 2};
  // The simplified bunny of table 5.2 (meshoptimizer, target triangles).
  constexpr int kSimplifiedBunny = 1000;

  std::vector<SweepPoint> plan;
  std::map<std::string, std::size_t> index;
  auto add = [&](const std::string& group, const std::string& scene, int scene_res, const std::string& light, Res r, int t,
                 const std::string& algo, shadows::KnobSequence knobs, bool truth) {
    if (!has(algo) || !wanted(group)) return;
    SweepPoint p;
    p.scene = scene;
    p.scene_resolution = scene_res;
    p.light = light;
    p.light_radius = light_radius(light);
    p.width = r.w;
    p.height = r.h;
    p.threads = t;
    p.algo = algo;
    p.knobs = std::move(knobs);
    (void)algo_args(p.algo, p.knobs, "sweep");  // refuse a bad knob before hours of running
    const std::string k = p.key();
    auto it = index.find(k);
    if (it == index.end()) {
      p.groups = {group};
      p.truth = truth;
      index.emplace(k, plan.size());
      plan.push_back(std::move(p));
    } else {
      SweepPoint& q = plan[it->second];
      if (!has_group(q, group)) q.groups.push_back(group);
      q.truth = q.truth || truth;
    }
  };
  const Res base{bw, bh};
  const auto d = [](const std::string& a) { return default_knobs(a); };

  // knobs: every algorithm over its quality knobs on the base configuration, the points its
  // registry entry lists (SweepGrid), or its default point when it lists none.
  for (const shadows::TechniqueInfo& t : shadows::techniques()) {
    const std::vector<shadows::KnobSequence>& points = o.quick ? t.sweep.quick : t.sweep.full;
    if (points.empty()) add("knobs", "bunny", 0, "medium", base, 2, t.name, d(t.name), true);
    for (const shadows::KnobSequence& point : points) {
      shadows::KnobSequence k = d(t.name);
      for (const auto& [flag, v] : point) k = with(std::move(k), flag, v);
      add("knobs", "bunny", 0, "medium", base, 2, t.name, std::move(k), true);
    }
  }
  // Outside its knob block accumulation runs with 16 samples (4 in the quick sweep): at 64 it
  // alone would take most of the sweep's hour, and its N-against-error curve is in the knobs.
  auto dk = [&](const std::string& a) { return a == "accum" ? with(d(a), "--samples", o.quick ? 4 : 16) : d(a); };

  // scene-light: scenes x light sizes at default knobs.
  {
    const std::vector<std::string> scenes = {"bunny", "fence", "torus"};
    for (const auto& s : scenes)
      for (const LightSize& l : light_sizes()) {
        if (o.quick && !(s == "bunny" ? l.name == "large" : l.name == "medium")) continue;
        for (const auto& a : algos) add("scene-light", s, 0, l.name, base, 2, a, dk(a), true);
      }
  }
  // res-threads: output resolutions x threads at default knobs.
  for (const Res& r : o.quick && !fixed ? std::vector<Res>{base} : resolutions)
    for (int t : threads)
      for (const auto& a : algos) add("res-threads", "bunny", 0, "medium", r, t, a, dk(a), true);
  // growth-tris: the torus from ~1k to ~1M triangles; growth-px: pixels.
  for (int n : torus_n)
    for (const auto& a : algos)
      add("growth-tris", "torus", n, "medium", base, 2, a, dk(a), false);
  for (const Res& r : pixel_growth)
    for (const auto& a : algos) add("growth-px", "bunny", 0, "medium", r, 2, a, dk(a), false);
  // table-5.1: PCSS against wedges at the resolutions of the sweep.
  for (const Res& r : resolutions)
    for (const auto* a : {"pcss", "wedges"}) add("table-5.1", "bunny", 0, "medium", r, 2, a, d(a), true);
  // table-5.2: CPU against GS extrusion, hard volumes and wedges, two bunny meshes.
  for (int mesh : {0, kSimplifiedBunny})
    for (const auto* a : {"sv-zfail", "wedges"})
      for (const auto* e : {"cpu", "gs"})
        add("table-5.2", "bunny", mesh, "medium", base, 2, a, with(d(a), "--extrude", std::string(e)), true);

  // Run order: scene instance by scene instance (each loaded, prepared and put into Embree
  // once), in first-appearance order; the plan order within one.
  std::vector<std::string> instances;
  for (const SweepPoint& p : plan) {
    const std::string k = p.scene + "|" + std::to_string(p.scene_resolution) + "|" + p.light;
    if (std::find(instances.begin(), instances.end(), k) == instances.end()) instances.push_back(k);
  }
  std::stable_sort(plan.begin(), plan.end(), [&](const SweepPoint& a, const SweepPoint& b) {
    auto pos = [&](const SweepPoint& p) {
      const std::string k = p.scene + "|" + std::to_string(p.scene_resolution) + "|" + p.light;
      return std::find(instances.begin(), instances.end(), k) - instances.begin();
    };
    return pos(a) < pos(b);
  });
  return plan;
}

SweepResult run_sweep(const SweepOptions& o) {
  const auto t_start = shadows::Clock::now();
  SweepResult res;
  res.load_before = load_average();
  const std::vector<SweepPoint> plan = sweep_plan(o);
  const int truth_samples = truth_samples_of(o);

  std::size_t i = 0;
  while (i < plan.size()) {
    // One scene instance: [i, j).
    std::size_t j = i;
    while (j < plan.size() && plan[j].scene == plan[i].scene && plan[j].scene_resolution == plan[i].scene_resolution &&
           plan[j].light_radius == plan[i].light_radius)
      ++j;
    scene::Scene sc;
    std::unique_ptr<shadows::PreparedScene> ps;
    std::unique_ptr<shadows::GroundTruth> gt;
    std::string load_failure;
    std::size_t triangles = 0, caster_triangles = 0;
    try {
      scene::SceneOptions so;
      so.resolution = plan[i].scene_resolution;
      so.light.radius = plan[i].light_radius;
      sc = scene::load_scene(plan[i].scene, so);
      ps = std::make_unique<shadows::PreparedScene>(shadows::prepare(sc));
      for (const auto& ob : sc.objects) {
        triangles += ob.mesh.triangle_count();
        if (ob.casts_shadow) caster_triangles += (ob.shadow_mesh ? *ob.shadow_mesh : ob.mesh).triangle_count();   // the LOD casts
      }
    } catch (const std::exception& e) {
      load_failure = std::string("scene '") + plan[i].scene + "' (resolution " + std::to_string(plan[i].scene_resolution) +
                     "): " + e.what();
    }
    std::map<std::string, shadows::VisibilityImage> truths;  // the cache for this scene instance
    std::map<int, std::unique_ptr<Pipeline>> pipelines;
    for (; i < j; ++i) {
      SweepRow row;
      row.point = plan[i];
      row.triangles = triangles;
      row.caster_triangles = caster_triangles;
      const SweepPoint& p = row.point;
      BenchConfig& cfg = row.bench.config;
      cfg.scene_name = p.scene;
      cfg.width = p.width;
      cfg.height = p.height;
      cfg.threads = p.threads;
      cfg.frames = o.frames;
      cfg.truth = p.truth;
      cfg.truth_samples = truth_samples;
      try {
        if (!load_failure.empty()) throw std::runtime_error(load_failure);
        cfg.algo = algo_args(p.algo, p.knobs, "sweep");
        auto& pl = pipelines[p.threads];
        if (!pl) pl = std::make_unique<Pipeline>(PipelineOptions{.threads = p.threads});
        Framebuffer fb = shadows::make_frame_buffer(p.width, p.height);
        row.bench = time_frames(*pl, fb, *ps, sc, cfg);
        if (p.truth) {
          const shadows::CameraMatrices cam = technique_camera(p.algo, ps->camera, p.width, p.height);
          const auto& depth = fb.depth_data();
          std::uint64_t h = fnv1a(depth.data(), depth.size() * sizeof(float));
          h = fnv1a(&cam.view_projection, sizeof cam.view_projection, h);
          const std::string key = res_text(p.width, p.height) + "|" + std::to_string(truth_samples) + "|" +
                                  std::to_string(cfg.algo.get_as<std::uint32_t>("--seed")) + "|" + std::to_string(h);
          auto it = truths.find(key);
          if (it == truths.end()) {
            if (!gt) gt = std::make_unique<shadows::GroundTruth>(*ps);
            const shadows::AreaLight light = shadows::area_light_from(ps->light, shadows::caster_bounds(*ps).centre());
            shadows::TraceOptions to;
            to.threads = 0;  // every core: the truth is not what is being timed
            const auto t0 = shadows::Clock::now();
            it = truths.emplace(key, gt->visibility(fb, cam, light, truth_samples, cfg.algo.get_as<std::uint32_t>("--seed"), to)).first;
            row.truth_ms = shadows::ms_since(t0);
            ++res.truths_traced;
          } else {
            ++res.truths_reused;
          }
          row.bench.error = truth_error(fb, it->second);
        }
      } catch (const std::exception& e) {
        row.failure = e.what();
      }
      if (o.log) {
        std::fprintf(o.log, "[%zu/%zu] %s %s%s %s %s t%d %s %s: ", i + 1, plan.size(), join(p.groups, ",").c_str(),
                     p.scene.c_str(), p.scene_resolution ? ("(" + std::to_string(p.scene_resolution) + ")").c_str() : "",
                     p.light.c_str(), res_text(p.width, p.height).c_str(), p.threads, p.algo.c_str(), p.knob_text().c_str());
        if (!row.failure.empty()) std::fprintf(o.log, "FAILED: %s\n", row.failure.c_str());
        else {
          std::fprintf(o.log, "%.2f ms (%.2f .. %.2f)", row.bench.median_ms, row.bench.min_ms, row.bench.max_ms);
          if (row.bench.error) std::fprintf(o.log, ", mae %.5f", row.bench.error->mae);
          if (row.truth_ms > 0) std::fprintf(o.log, " [truth traced %.1f s]", row.truth_ms / 1000.0);
          std::fprintf(o.log, "\n");
        }
        std::fflush(o.log);
      }
      res.rows.push_back(std::move(row));
    }
  }
  res.load_after = load_average();
  res.seconds = shadows::ms_since(t_start) / 1000.0;
  return res;
}

// ---------------------------------------------------------------------------------------------
// Outputs

namespace {

std::vector<std::string> sweep_csv_columns() {
  std::vector<std::string> c = {"groups"};
  for (std::string& x : csv_columns()) c.push_back(std::move(x));
  for (const char* x : {"light", "light_radius", "scene_resolution", "triangles", "caster_triangles", "frames", "knobs", "pixels",
                        "truth_samples"})
    c.push_back(x);
  return c;
}

std::vector<std::string> sweep_csv_cells(const SweepRow& r) {
  std::vector<std::string> c = {join(r.point.groups, ";")};
  for (std::string& x : csv_cells(r.bench)) c.push_back(std::move(x));
  const bool e = r.bench.error.has_value();
  for (std::string x : {r.point.light, stream_number(r.point.light_radius), std::to_string(r.point.scene_resolution),
                        std::to_string(r.triangles), std::to_string(r.caster_triangles), std::to_string(r.bench.config.frames),
                        r.point.knob_text(), e ? std::to_string(r.bench.error->pixels) : std::string(),
                        e ? std::to_string(r.bench.config.truth_samples) : std::string()})
    c.push_back(std::move(x));
  return c;
}

}  // namespace

std::string sweep_csv_header() { return csv_line(sweep_csv_columns()); }

std::string sweep_csv_row(const SweepRow& r) { return csv_line(sweep_csv_cells(r)); }

namespace {

std::string ms_text(double ms) { return ms >= 100 ? fmt("%.0f", ms) : ms >= 10 ? fmt("%.1f", ms) : fmt("%.2f", ms); }

std::string scene_text(const SweepPoint& p) {
  return p.scene_resolution ? p.scene + " (" + std::to_string(p.scene_resolution) + ")" : p.scene;
}

std::string command_of(const SweepPoint& p, const SweepOptions& o) {
  std::string c = "penumbra bench --scene " + p.scene;
  if (p.scene_resolution) c += " --resolution " + std::to_string(p.scene_resolution);
  c += " --light-radius " + fmt("%g", p.light_radius) + " --res " + res_text(p.width, p.height) + " --threads " +
       std::to_string(p.threads) + " --frames " + std::to_string(o.frames) + " --algo " + p.algo;
  if (!p.knobs.empty()) c += " " + p.knob_text();
  if (p.truth) c += " --truth";
  return c;
}

const char* kBlockTitles[][2] = {
    {"knobs", "Quality knobs on the base configuration"},
    {"scene-light", "Scenes and light sizes at default knobs"},
    {"res-threads", "Output resolution and threads at default knobs"},
    {"growth-tris", "Cost growth: triangles (torus)"},
    {"growth-px", "Cost growth: pixels (bunny)"},
    {"table-5.1", "Report table 5.1: PCSS against wedges"},
    {"table-5.2", "Report table 5.2: CPU against GS extrusion"},
};

std::string md_table(const std::vector<const SweepRow*>& rows) {
  Table t({"algo", "knobs", "scene", "triangles", "light", "res", "threads", "median ms", "min", "max", "MAE", "RMSE", "p99", "max err",
           ">0.05", ">0.01"});
  for (const SweepRow* r : rows) {
    const auto& p = r->point;
    const auto& b = r->bench;
    std::vector<std::string> c = {p.algo, p.knob_text(), scene_text(p), std::to_string(r->triangles),
                                  p.light + " (" + fmt("%g", p.light_radius) + ")", res_text(p.width, p.height),
                                  std::to_string(p.threads), ms_text(b.median_ms), ms_text(b.min_ms), ms_text(b.max_ms)};
    if (b.error)
      for (std::string x : {fmt("%.4f", b.error->mae), fmt("%.4f", b.error->rmse), fmt("%.3f", b.error->p99), fmt("%.3f", b.error->max_err),
                            fmt("%.2f%%", 100 * b.error->frac_over_005), fmt("%.2f%%", 100 * b.error->frac_over_001)})
        c.push_back(std::move(x));
    else
      c.resize(c.size() + 6);
    t.add(std::move(c));
  }
  return t.markdown();
}

std::vector<const SweepRow*> rows_of(const SweepResult& r, const std::string& group) {
  std::vector<const SweepRow*> out;
  for (const SweepRow& row : r.rows)
    if (row.failure.empty() && has_group(row.point, group)) out.push_back(&row);
  return out;
}

std::vector<std::string> algos_in(const std::vector<const SweepRow*>& rows) {
  std::vector<std::string> out;
  for (const std::string& a : algorithm_names())
    for (const SweepRow* r : rows)
      if (r->point.algo == a) {
        out.push_back(a);
        break;
      }
  return out;
}

// Non-dominated rows (no other row both faster and more accurate), by increasing time.
std::vector<const SweepRow*> pareto_front(std::vector<const SweepRow*> rows) {
  rows.erase(std::remove_if(rows.begin(), rows.end(), [](const SweepRow* r) { return !r->bench.error; }), rows.end());
  std::sort(rows.begin(), rows.end(), [](const SweepRow* a, const SweepRow* b) {
    return a->bench.median_ms != b->bench.median_ms ? a->bench.median_ms < b->bench.median_ms : a->bench.error->mae < b->bench.error->mae;
  });
  std::vector<const SweepRow*> front;
  double best = std::numeric_limits<double>::infinity();
  for (const SweepRow* r : rows)
    if (r->bench.error->mae < best) {
      best = r->bench.error->mae;
      front.push_back(r);
    }
  return front;
}

// Least-squares slope of log(ms) against log(x), and the slope of the last segment.
struct Slopes {
  double fit = 0.0, last = 0.0;
};
Slopes loglog_slopes(const std::vector<plot::Point>& pts) {
  Slopes s;
  if (pts.size() < 2) return s;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(pts.size());
  for (const auto& q : pts) {
    const double x = std::log(q.x), y = std::log(q.y);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  const double den = n * sxx - sx * sx;
  s.fit = den != 0 ? (n * sxy - sx * sy) / den : 0.0;
  const auto& a = pts[pts.size() - 2];
  const auto& b = pts.back();
  s.last = std::log(b.y / a.y) / std::log(b.x / a.x);
  return s;
}

constexpr double kRealTimeMs = 1000.0 / 30.0;  // the report's bar: 30 Hz at 640x480

std::string bar_text(const SweepRow* r) {
  if (!r) return "-";
  if (r->point.width != 640 || r->point.height != 480) return "-";
  return r->bench.median_ms <= kRealTimeMs ? "**yes**" : "no";
}

const SweepRow* find_row(const std::vector<const SweepRow*>& rows, const std::string& algo, int w, int h, int mesh = -1,
                         const std::string& extrude = "") {
  for (const SweepRow* r : rows)
    if (r->point.algo == algo && r->point.width == w && r->point.height == h &&
        (mesh < 0 || r->point.scene_resolution == mesh) && (extrude.empty() || r->bench.config.algo.extrude == extrude))
      return r;
  return nullptr;
}

std::string passes_text(const SweepRow* r) {
  if (!r) return "-";
  std::string s;
  for (const auto& [n, v] : r->bench.pass_median_ms) s += (s.empty() ? "" : ", ") + n + " " + ms_text(v);
  return s;
}

}  // namespace

std::vector<std::string> write_sweep_outputs(const SweepOptions& o, const SweepResult& r) {
  namespace fs = std::filesystem;
  fs::create_directories(o.out_dir);
  auto out = [&](const std::string& name) { return (fs::path(o.out_dir) / name).string(); };
  std::vector<std::string> written;
  auto warn = [&](const std::vector<std::string>& ws) {
    for (const auto& w : ws)
      if (o.log) std::fprintf(o.log, "penumbra: warning: %s\n", w.c_str());
  };

  // sweep.csv
  {
    Table csv(sweep_csv_columns());
    for (const SweepRow& row : r.rows)
      if (row.failure.empty()) csv.add(sweep_csv_cells(row));
    write_text(out("sweep.csv"), csv.csv());
    written.push_back(out("sweep.csv"));
  }

  // pareto.png: the knob block (one configuration, every algorithm and knob).
  const std::vector<const SweepRow*> knob_rows = rows_of(r, "knobs");
  const std::vector<const SweepRow*> front = pareto_front(knob_rows);
  {
    plot::Figure f;
    f.width = 1300;
    f.height = 820;
    f.font = o.font;
    plot::Panel p;
    std::string where = knob_rows.empty() ? std::string("no rows")
                                          : "bunny, medium light, " + res_text(knob_rows[0]->point.width, knob_rows[0]->point.height) +
                                                ", 2 threads";
    p.title = "Run time against error, every algorithm and quality knob (" + where + ")";
    p.x_label = "median frame time (ms, log)";
    p.y_label = "mean absolute visibility error vs ray-traced truth (log)";
    const auto algos = algos_in(knob_rows);
    for (std::size_t k = 0; k < algos.size(); ++k) {
      plot::Series s;
      s.name = algos[k];
      s.color = plot::palette(k);
      s.marker = plot::marker_for(k);
      for (const SweepRow* row : knob_rows)
        if (row->point.algo == algos[k] && row->bench.error) s.points.push_back({row->bench.median_ms, row->bench.error->mae});
      p.series.push_back(std::move(s));
    }
    for (const SweepRow* row : front) p.front.push_back({row->bench.median_ms, row->bench.error->mae});
    if (!knob_rows.empty() && knob_rows[0]->point.width == 640 && knob_rows[0]->point.height == 480) {
      p.x_bar = kRealTimeMs;
      p.x_bar_label = "30 Hz at 640x480";
    }
    f.panels.push_back(std::move(p));
    warn(plot::write_plot(out("pareto.png"), f));
    written.push_back(out("pareto.png"));
  }

  // growth.csv and growth.png
  const std::vector<const SweepRow*> gt = rows_of(r, "growth-tris"), gp = rows_of(r, "growth-px");
  std::map<std::string, Slopes> slope_tris, slope_px;
  {
    Table csv({"axis", "algo", "knobs", "scene", "scene_resolution", "triangles", "width", "height", "pixels", "threads", "median_ms",
               "min_ms", "max_ms"});
    for (const auto& [axis, rows] : {std::pair{"triangles", &gt}, std::pair{"pixels", &gp}})
      for (const SweepRow* row : *rows) {
        const auto& p = row->point;
        csv.add({axis, p.algo, p.knob_text(), p.scene, std::to_string(p.scene_resolution), std::to_string(row->triangles),
                 std::to_string(p.width), std::to_string(p.height), std::to_string(static_cast<long long>(p.width) * p.height),
                 std::to_string(p.threads), stream_number(row->bench.median_ms), stream_number(row->bench.min_ms),
                 stream_number(row->bench.max_ms)});
      }
    write_text(out("growth.csv"), csv.csv());
    written.push_back(out("growth.csv"));

    plot::Figure f;
    f.width = 1700;
    f.height = 760;
    f.font = o.font;
    f.title = "Cost growth: median frame time against work, log-log (slope 1 = linear)";
    auto panel = [&](const std::vector<const SweepRow*>& rows, bool tris, std::map<std::string, Slopes>& slopes) {
      plot::Panel p;
      p.title = tris ? "torus, 640x480, 2 threads" : "bunny, 2 threads";
      if (!rows.empty() && tris) p.title = "torus, " + res_text(rows[0]->point.width, rows[0]->point.height) + ", 2 threads";
      p.x_label = tris ? "triangles in the scene" : "pixels";
      p.y_label = "median frame time (ms)";
      const auto algos = algos_in(rows);
      const std::vector<std::string> names = algorithm_names();
      double anchor_x = 0, anchor_y = 0, min_x = 0;
      for (std::size_t k = 0; k < algos.size(); ++k) {
        std::size_t ci = static_cast<std::size_t>(std::find(names.begin(), names.end(), algos[k]) - names.begin());
        plot::Series s;
        s.color = plot::palette(ci);
        s.marker = plot::marker_for(ci);
        s.lines = true;
        for (const SweepRow* row : rows)
          if (row->point.algo == algos[k])
            s.points.push_back({tris ? static_cast<double>(row->triangles) : double(row->point.width) * row->point.height,
                                row->bench.median_ms});
        std::sort(s.points.begin(), s.points.end(), [](auto& a, auto& b) { return a.x < b.x; });
        const Slopes sl = loglog_slopes(s.points);
        slopes[algos[k]] = sl;
        s.name = algos[k] + fmt(" (slope %.2f)", sl.last);
        if (!s.points.empty() && s.points.back().y > anchor_y) anchor_x = s.points.back().x, anchor_y = s.points.back().y;
        for (const auto& q : s.points) min_x = min_x > 0 ? std::min(min_x, q.x) : q.x;
        p.series.push_back(std::move(s));
      }
      if (anchor_x > 0) {
        plot::Series lin;
        lin.name = "linear (slope 1)";
        lin.color = {0.45f, 0.45f, 0.45f};
        lin.marker = plot::Marker::None;
        lin.lines = true;
        lin.dashed = true;
        lin.fit_range = false;
        // Through the slowest algorithm's largest point: what linear cost would have come from.
        lin.points = {{min_x, anchor_y * min_x / anchor_x}, {anchor_x, anchor_y}};
        p.series.push_back(std::move(lin));
      }
      return p;
    };
    f.panels.push_back(panel(gt, true, slope_tris));
    f.panels.push_back(panel(gp, false, slope_px));
    warn(plot::write_plot(out("growth.png"), f));
    written.push_back(out("growth.png"));
  }

  // tables.md: the report's tables 5.1 and 5.2.
  {
    std::ostringstream t;
    t << "# The report's tables 5.1 and 5.2, with our numbers\n\n";
    t << "Median ms per frame (timed frames after a warm-up: " << o.frames << "); bunny scene (3674-triangle bunny on a floor), "
      << "medium light (sphere radius 0.3), 2 threads. The report's real-time bar is 30 Hz at 640x480 (33.3 ms): "
      << "the \"30 Hz\" columns say whether a 640x480 row meets it (other resolutions: -). MAE against the ray-traced truth ("
      << truth_samples_of(o) << " rays per pixel).\n\n";
    const auto t51 = rows_of(r, "table-5.1");
    t << "## Table 5.1: PCSS against penumbra wedges\n\n";
    Table t1({"res", "PCSS ms", "PCSS Hz", "PCSS 30 Hz", "PCSS MAE", "wedges ms", "wedges Hz", "wedges 30 Hz", "wedges MAE",
              "wedges / PCSS time"});
    std::set<std::pair<int, int>> seen;
    std::vector<std::pair<int, int>> res51;
    for (const SweepRow* row : t51)
      if (seen.insert({row->point.width, row->point.height}).second) res51.push_back({row->point.width, row->point.height});
    std::sort(res51.begin(), res51.end(), [](auto a, auto b) { return a.first * a.second < b.first * b.second; });
    for (const auto& [w, h] : res51) {
      const SweepRow* a = find_row(t51, "pcss", w, h);
      const SweepRow* b = find_row(t51, "wedges", w, h);
      std::vector<std::string> c = {res_text(w, h)};
      for (const SweepRow* x : {a, b}) {
        if (!x) {
          c.insert(c.end(), 4, "-");
          continue;
        }
        c.push_back(ms_text(x->bench.median_ms));
        c.push_back(fmt("%.1f", 1000.0 / x->bench.median_ms));
        c.push_back(bar_text(x));
        c.push_back(x->bench.error ? fmt("%.4f", x->bench.error->mae) : std::string("-"));
      }
      c.push_back(a && b ? fmt("%.2f", b->bench.median_ms / a->bench.median_ms) : std::string("-"));
      t1.add(std::move(c));
    }
    t << t1.markdown();
    t << "\n## Table 5.2: geometry-shader against CPU extrusion\n\n";
    const auto t52 = rows_of(r, "table-5.2");
    Table t2({"bunny mesh", "bunny triangles", "algo", "CPU ms", "GS ms", "GS faster by", "CPU 30 Hz", "GS 30 Hz", "MAE", "passes CPU",
              "passes GS"});
    for (int mesh : {0, 1000}) {
      for (const auto* a : {"sv-zfail", "wedges"}) {
        const SweepRow* c = nullptr;
        const SweepRow* g = nullptr;
        for (const SweepRow* row : t52)
          if (row->point.algo == a && row->point.scene_resolution == mesh) (row->bench.config.algo.extrude == "cpu" ? c : g) = row;
        if (!c && !g) continue;
        const SweepRow* any = c ? c : g;
        t2.add({mesh ? "simplified (--resolution " + std::to_string(mesh) + ")" : std::string("builtin"),
                std::to_string(any->caster_triangles), a, c ? ms_text(c->bench.median_ms) : "-", g ? ms_text(g->bench.median_ms) : "-",
                c && g ? fmt("%+.0f%%", 100.0 * (c->bench.median_ms / g->bench.median_ms - 1.0)) : std::string("-"), bar_text(c),
                bar_text(g), any->bench.error ? fmt("%.4f", any->bench.error->mae) : std::string("-"), passes_text(c),
                passes_text(g)});
      }
    }
    t << t2.markdown();
    t << "\n\"GS faster by\" = CPU time / GS time - 1 (the report's headline: GS wedge extrusion 21% faster for certain meshes).\n";
    std::vector<std::string> missing;
    for (const SweepRow& row : r.rows)
      if (!row.failure.empty() && (has_group(row.point, "table-5.1") || has_group(row.point, "table-5.2")))
        missing.push_back(row.point.algo + " " + row.point.knob_text() + " on " + scene_text(row.point) + ": " + row.failure);
    if (!missing.empty()) {
      t << "\nRows that did not run:\n\n";
      for (const auto& m : missing) t << "- " << m << "\n";
    }
    write_text(out("tables.md"), t.str());
    written.push_back(out("tables.md"));
  }

  // sweep.md
  {
    std::ostringstream m;
    m << "# Bench sweep: run time against error\n\n";
    m << "Mode: " << (o.quick ? "quick" : "full") << (o.blocks.empty() ? "" : " (blocks " + join(o.blocks, ", ") + ")")
      << "; timed frames per row after one warm-up: " << o.frames << " (median, min, max); "
      << "error on the visibility term against the Embree ground truth, "
      << truth_samples_of(o) << " rays per pixel (noise bound "
      << fmt("%.4f", shadows::noise_sigma(truth_samples_of(o)))
      << " per pixel), over the pixels that receive light.\n\n";
    m << "Rows: " << r.rows.size() << "; ground truths traced " << r.truths_traced << ", reused from the cache " << r.truths_reused
      << "; " << fmt("%.0f", r.seconds) << " s; load average before " << r.load_before << ", after " << r.load_after << ".\n\n";
    m << "Any row alone: `penumbra bench --scene S [--resolution N] --light-radius R --res WxH --threads T --frames F --algo A <knobs> --truth`.\n\n";
    if (!front.empty()) {
      m << "## Pareto front (knob block): the most accurate algorithm at each budget\n\n";
      Table front_table({"up to ms", "algo", "knobs", "MAE"});
      for (const SweepRow* row : front)
        front_table.add({ms_text(row->bench.median_ms), row->point.algo, row->point.knob_text(), fmt("%.4f", row->bench.error->mae)});
      m << front_table.markdown() << "\n";
    }
    if (!slope_tris.empty() || !slope_px.empty()) {
      m << "## Cost growth: log-log slopes of time against work (1 = linear)\n\n";
      Table slopes({"algo", "slope vs triangles (fit)", "vs triangles (last step)", "slope vs pixels (fit)", "vs pixels (last step)"});
      for (const std::string& a : algorithm_names()) {
        const auto it = slope_tris.find(a), ip = slope_px.find(a);
        if (it == slope_tris.end() && ip == slope_px.end()) continue;
        slopes.add({a, it != slope_tris.end() ? fmt("%.2f", it->second.fit) : "-", it != slope_tris.end() ? fmt("%.2f", it->second.last) : "-",
                    ip != slope_px.end() ? fmt("%.2f", ip->second.fit) : "-", ip != slope_px.end() ? fmt("%.2f", ip->second.last) : "-"});
      }
      m << slopes.markdown() << "\n";
    }
    for (const auto& [g, title] : kBlockTitles) {
      const auto rows = rows_of(r, g);
      if (rows.empty()) continue;
      m << "## " << title << " (`" << g << "`)\n\n" << md_table(rows) << "\n";
    }
    std::vector<const SweepRow*> failed;
    for (const SweepRow& row : r.rows)
      if (!row.failure.empty()) failed.push_back(&row);
    if (!failed.empty()) {
      m << "## Rows that did not run\n\n";
      for (const SweepRow* row : failed) m << "- `" << command_of(row->point, o) << "`: " << row->failure << "\n";
      m << "\n";
    }
    write_text(out("sweep.md"), m.str());
    written.push_back(out("sweep.md"));
  }
  return written;
}

int sweep_command(const SweepOptions& o) {
  // The skips block (app/bench_skips.h) times pairs, not sweep rows: it runs on its own, and
  // the sweep proper only when some other block is wanted.
  // The lod block (app/bench_lod.h) compares frames, not sweep rows: on its own as well.
  const bool skips = o.blocks.empty() || std::find(o.blocks.begin(), o.blocks.end(), "skips") != o.blocks.end();
  const bool lod = o.blocks.empty() || std::find(o.blocks.begin(), o.blocks.end(), "lod") != o.blocks.end();
  // The large-lights block (app/bench_large_lights.h) compares frames with their own truths, on
  // its own too, and only when named: it traces two truths per light (64 at 1024 rays in the
  // full mode), more than the rest of a --quick run.
  const bool large = std::find(o.blocks.begin(), o.blocks.end(), "large-lights") != o.blocks.end();
  const bool sweep = o.blocks.empty() || std::any_of(o.blocks.begin(), o.blocks.end(), [](const std::string& b) {
                       return b != "skips" && b != "lod" && b != "large-lights";
                     });
  std::size_t failed = 0;
  if (large) {
    const LargeLightsResult lr = run_large_lights(o);
    const std::vector<std::string> files = write_large_lights_outputs(o, lr);
    std::size_t bad = 0;
    for (const LargeLightRow& row : lr.rows)
      if (!row.failure.empty()) {
        ++bad;
        std::fprintf(stderr, "penumbra: error: large-lights %s %s r/d %g %s failed: %s\n", row.scene.c_str(),
                     row.shape == scene::LightShape::Rect ? "rect" : "sphere", row.ratio, row.algo.c_str(), row.failure.c_str());
      }
    std::printf("penumbra bench: large-lights block, %zu rows (%zu failed), %.0f s, load %s -> %s\n", lr.rows.size(), bad, lr.seconds,
                lr.load_before.c_str(), lr.load_after.c_str());
    for (const auto& f : files) std::printf("  wrote %s\n", f.c_str());
    std::printf("  wrote %zu heat maps and %zu contact sheets under %s/large-lights/\n", lr.rows.size() - bad, lr.sheets.size(),
                o.out_dir.c_str());
    failed += bad;
    if (!sweep && !skips && !lod) return failed ? 1 : 0;
  }
  if (lod) {
    const LodResult lr = run_lod(o);
    const std::vector<std::string> files = write_lod_outputs(o, lr);
    std::size_t bad = 0;
    for (const LodRow& row : lr.rows) {
      if (!row.failure.empty()) {
        ++bad;
        std::fprintf(stderr, "penumbra: error: lod %s --resolution %d failed: %s\n", row.algo.c_str(), row.target, row.failure.c_str());
      } else if (!row.depth_identical) {
        ++bad;
        std::fprintf(stderr, "penumbra: error: lod %s --resolution %d: the camera's depth is not the full mesh's\n", row.algo.c_str(), row.target);
      }
    }
    std::printf("penumbra bench: lod block, %zu rows (%zu failed), %.0f s\n", lr.rows.size(), bad, lr.seconds);
    for (const auto& f : files) std::printf("  wrote %s\n", f.c_str());
    failed += bad;
    if (!sweep && !skips) return failed ? 1 : 0;
  }
  if (skips) {
    const SkipsResult sr = run_skips(o);
    const std::vector<std::string> files = write_skips_outputs(o, sr);
    std::size_t differ = 0, bad = 0;
    for (const SkipRow& row : sr.rows) {
      bad += row.failure.empty() ? 0 : 1;
      differ += row.failure.empty() && !row.image_identical ? 1 : 0;
      if (!row.failure.empty()) std::fprintf(stderr, "penumbra: error: skip %s on %s failed: %s\n", row.name.c_str(), row.algo.c_str(), row.failure.c_str());
      else if (!row.image_identical)
        std::fprintf(stderr, "penumbra: error: skip %s on %s changes the image (contract 4)\n", row.name.c_str(), row.algo.c_str());
    }
    std::printf("penumbra bench: skips block, %zu rows (%zu failed, %zu with a different image), %.0f s\n", sr.rows.size(), bad,
                differ, sr.seconds);
    for (const auto& f : files) std::printf("  wrote %s\n", f.c_str());
    failed += bad + differ;
    if (!sweep) return failed ? 1 : 0;
  }
  const SweepResult r = run_sweep(o);
  const std::vector<std::string> files = write_sweep_outputs(o, r);
  for (const SweepRow& row : r.rows) failed += row.failure.empty() ? 0 : 1;
  std::printf("penumbra bench: %s sweep, %zu rows (%zu failed), %d truths traced, %d reused, %.0f s, load %s -> %s\n",
              o.quick ? "quick" : "full", r.rows.size(), failed, r.truths_traced, r.truths_reused, r.seconds, r.load_before.c_str(),
              r.load_after.c_str());
  for (const auto& f : files) std::printf("  wrote %s\n", f.c_str());
  for (const SweepRow& row : r.rows)
    if (!row.failure.empty())
      std::fprintf(stderr, "penumbra: error: row %s failed: %s\n", command_of(row.point, o).c_str(), row.failure.c_str());
  return failed ? 1 : 0;
}

}  // namespace penumbra::app
