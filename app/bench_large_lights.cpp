// The large-lights block of the bench: wedges, PCSS and accumulation against the ray-traced
// truth as the area light grows, with error heat maps (issue 23 item 1).
#include "app/bench_large_lights.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <glm/geometric.hpp>

#include "app/cli_common.h"
#include "app/render_algo.h"
#include "app/table.h"
#include "pipeline/image_io.h"
#include "scene/builtin.h"
#include "shadows/ground_truth.h"
#include "shadows/shadow_map.h"

namespace penumbra::app {

const std::vector<std::string>& large_light_scenes() {
  static const std::vector<std::string> k = {"bunny", "fence", "torus", "slabs"};
  return k;
}

const std::vector<double>& large_light_ratios() {
  static const std::vector<double> k = {0.05, 0.1, 0.3, 0.5};
  return k;
}

std::string LargeLightAlgo::label() const { return knobs.empty() ? algo : algo + " " + shadows::knobs_text(knobs); }

const std::vector<LargeLightAlgo>& large_light_entries() {
  static const std::vector<LargeLightAlgo> k = {
      {"wedges", {}}, {"pcss", {}}, {"accum", {}}, {"wedges-split", {{"--split", 4}}}, {"wedges-split", {{"--split", 16}}}};
  return k;
}

const std::vector<std::string>& large_light_algorithms() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> names;
    for (const LargeLightAlgo& e : large_light_entries())
      if (std::find(names.begin(), names.end(), e.algo) == names.end()) names.push_back(e.algo);
    return names;
  }();
  return k;
}

scene::Scene large_light_scene(const std::string& name, scene::LightShape shape, double ratio, float* distance) {
  if (!(ratio > 0.0)) throw std::invalid_argument("large-lights: the light radius / caster distance must be > 0, got " + fmt("%g", ratio));
  scene::Scene sc = scene::make_builtin_scene(name);
  const shadows::PreparedScene ps = shadows::prepare(sc);
  const float d = glm::length(ps.light.position - shadows::caster_bounds(ps).centre());
  const float r = static_cast<float>(ratio) * d;
  sc.light.shape = shape;
  sc.light.radius = r;
  sc.light.size = glm::vec2(2.0f * r);
  if (distance) *distance = d;
  return sc;
}

namespace {

const char* shape_name(scene::LightShape s) { return s == scene::LightShape::Rect ? "rect" : "sphere"; }

// The quality knobs of the entry, at their registry defaults unless the entry sets them, spelled
// out ("--samples 64", "--split 16").
std::string knob_text(const LargeLightAlgo& e) {
  const shadows::TechniqueInfo* t = shadows::find_technique(e.algo);
  if (!t) return {};
  const AlgoArgs a = algo_args(e.algo, e.knobs, "large-lights");
  shadows::KnobSequence k;
  for (const std::string& flag : t->sweep.quality) k.emplace_back(flag, a.get(flag));
  return shadows::knobs_text(k);
}

std::string ratio_text(double r) { return fmt("%.2f", r); }

// "wedges", "wedges-split-split16": the entry's label as a file name.
std::string file_tag(const LargeLightAlgo& e) {
  std::string t = e.algo;
  for (const auto& [flag, v] : e.knobs) t += "-" + flag.substr(flag.find_first_not_of('-')) + shadows::knob_text(v);
  return t;
}

std::string heatmap_name(const std::string& scene, scene::LightShape shape, double ratio, const LargeLightAlgo& e) {
  return "large-lights/" + scene + "-" + shape_name(shape) + "-" + ratio_text(ratio) + "-" + file_tag(e) + ".png";
}

// An RGBA8 picture, rows bottom-up like the framebuffer and the heat maps.
struct Rgba {
  int width = 0, height = 0;
  std::vector<std::uint8_t> px;
};

// The truth's visibility as grey; background (no surface) dark blue like the heat maps.
Rgba truth_picture(const shadows::VisibilityImage& t) {
  Rgba img{t.width, t.height, std::vector<std::uint8_t>(static_cast<std::size_t>(t.width) * t.height * 4, 255)};
  for (std::size_t i = 0; i < t.visibility.size(); ++i) {
    std::uint8_t* p = &img.px[4 * i];
    if (!t.surface[i]) {
      p[0] = 0, p[1] = 0, p[2] = 96;
      continue;
    }
    const float v = std::clamp(t.visibility[i], 0.0f, 1.0f);
    p[0] = p[1] = p[2] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
  }
  return img;
}

// A contact sheet: a grid of equal tiles, each picture box-filtered down by `shrink`, with a
// white gap; a missing picture (a failed row) stays black.
class Sheet {
 public:
  Sheet(int rows, int cols, int w, int h, int shrink)
      : rows_(rows), cols_(cols), tw_(w / shrink), th_(h / shrink), shrink_(shrink) {
    img_.width = cols * tw_ + (cols + 1) * kGap;
    img_.height = rows * th_ + (rows + 1) * kGap;
    img_.px.assign(static_cast<std::size_t>(img_.width) * img_.height * 4, 255);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c)
        for (int y = 0; y < th_; ++y)
          for (int x = 0; x < tw_; ++x) put(r, c, x, y, {0, 0, 0, 255});
  }
  // Row 0 is the top row of the sheet.
  void place(int row, int col, const Rgba& pic) {
    for (int y = 0; y < th_; ++y)
      for (int x = 0; x < tw_; ++x) {
        std::array<unsigned, 4> sum{};
        for (int dy = 0; dy < shrink_; ++dy)
          for (int dx = 0; dx < shrink_; ++dx) {
            const std::size_t i = 4 * (static_cast<std::size_t>(y * shrink_ + dy) * pic.width + (x * shrink_ + dx));
            for (int k = 0; k < 4; ++k) sum[k] += pic.px[i + k];
          }
        const unsigned n = static_cast<unsigned>(shrink_ * shrink_);
        put(row, col, x, y, {static_cast<std::uint8_t>((sum[0] + n / 2) / n), static_cast<std::uint8_t>((sum[1] + n / 2) / n),
                             static_cast<std::uint8_t>((sum[2] + n / 2) / n), 255});
      }
  }
  const Rgba& image() const { return img_; }

 private:
  static constexpr int kGap = 4;
  void put(int row, int col, int x, int y, std::array<std::uint8_t, 4> c) {
    const int x0 = kGap + col * (tw_ + kGap);
    const int y0 = kGap + (rows_ - 1 - row) * (th_ + kGap);   // bottom-up rows: row 0 highest
    std::memcpy(&img_.px[4 * (static_cast<std::size_t>(y0 + y) * img_.width + (x0 + x))], c.data(), 4);
  }
  int rows_, cols_, tw_, th_, shrink_;
  Rgba img_;
};

}  // namespace

LargeLightsResult run_large_lights(const SweepOptions& o) {
  namespace fs = std::filesystem;
  const auto t_start = shadows::Clock::now();
  LargeLightsResult res;
  res.load_before = load_average();
  const bool fixed = o.width > 0 && o.height > 0;
  res.width = fixed ? o.width : o.quick ? 320 : 640;
  res.height = fixed ? o.height : o.quick ? 240 : 480;
  res.truth_samples = o.truth_samples > 0 ? o.truth_samples : o.quick ? 256 : shadows::kDefaultGroundTruthSamples;
  const int w = res.width, h = res.height;
  const std::vector<std::string> names = algorithm_names();
  for (const std::string& a : o.algorithms)
    if (std::find(names.begin(), names.end(), a) == names.end())
      throw std::invalid_argument("large-lights: unknown algorithm '" + a + "'");
  std::vector<LargeLightAlgo> algos;
  for (const LargeLightAlgo& e : large_light_entries())
    if (o.algorithms.empty() || std::find(o.algorithms.begin(), o.algorithms.end(), e.algo) != o.algorithms.end()) algos.push_back(e);
  if (algos.empty())
    throw std::invalid_argument("large-lights: the block measures wedges, pcss, accum and wedges-split; --algo " + o.algorithms.front() +
                                " leaves it no row");

  const std::vector<double>& ratios = large_light_ratios();
  const int shrink = std::max(1, w / 320);
  Pipeline p(PipelineOptions{.threads = 2});
  const std::size_t total = large_light_scenes().size() * 2 * ratios.size() * algos.size();
  for (const std::string& scene_name : large_light_scenes()) {
    std::unique_ptr<shadows::GroundTruth> gt;   // the geometry's: the same for every light size
    for (const scene::LightShape shape : {scene::LightShape::Sphere, scene::LightShape::Rect}) {
      Sheet sheet(static_cast<int>(ratios.size()), static_cast<int>(algos.size()) + 1, w, h, shrink);
      for (std::size_t ri = 0; ri < ratios.size(); ++ri) {
        const double ratio = ratios[ri];
        float distance = 0;
        scene::Scene sc;
        std::unique_ptr<shadows::PreparedScene> ps;
        std::string load_failure;
        try {
          sc = large_light_scene(scene_name, shape, ratio, &distance);
          ps = std::make_unique<shadows::PreparedScene>(shadows::prepare(sc));
          if (!gt) gt = std::make_unique<shadows::GroundTruth>(*ps);
        } catch (const std::exception& e) {
          load_failure = "scene '" + scene_name + "': " + e.what();
        }
        // Truths of this light, by the camera they were traced through (each pixel's own camera
        // ray: the finite and the infinite projection differ in the far plane).
        struct Truth {
          glm::mat4 view_projection;
          shadows::VisibilityImage image;
        };
        std::vector<Truth> truths;
        bool truth_placed = false;
        for (std::size_t ai = 0; ai < algos.size(); ++ai) {
          LargeLightRow row;
          row.scene = scene_name;
          const LargeLightAlgo& entry = algos[ai];
          row.algo = entry.algo;
          row.label = entry.label();
          row.knobs = knob_text(entry);
          row.shape = shape;
          row.ratio = ratio;
          row.distance = distance;
          row.radius = static_cast<float>(ratio) * distance;
          row.width = w;
          row.height = h;
          row.frames = std::max(1, o.frames);
          row.truth_samples = res.truth_samples;
          try {
            if (!load_failure.empty()) throw std::runtime_error(load_failure);
            BenchConfig cfg;
            cfg.algo = algo_args(row.algo, entry.knobs, "large-lights");
            cfg.scene_name = scene_name;
            cfg.width = w;
            cfg.height = h;
            cfg.threads = row.threads;
            cfg.frames = row.frames;
            Framebuffer fb = shadows::make_frame_buffer(w, h);
            const BenchRow b = time_frames(p, fb, *ps, sc, cfg);
            row.median_ms = b.median_ms;
            row.min_ms = b.min_ms;
            row.max_ms = b.max_ms;
            const std::vector<float>& depth = fb.depth_data();
            const shadows::CameraMatrices cam = technique_camera(row.algo, ps->camera, w, h);
            auto it = std::find_if(truths.begin(), truths.end(), [&](const Truth& t) {
              return t.view_projection == cam.view_projection;
            });
            if (it == truths.end()) {
              const shadows::AreaLight light = shadows::area_light_from(ps->light, shadows::caster_bounds(*ps).centre());
              shadows::TraceOptions to;
              to.threads = 0;   // every core: the truth is not what is timed
              const auto t0 = shadows::Clock::now();
              truths.push_back({cam.view_projection,
                                gt->visibility(fb, cam, light, res.truth_samples, cfg.algo.get_as<std::uint32_t>("--seed"), to)});
              row.truth_ms = shadows::ms_since(t0);
              it = truths.end() - 1;
            }
            const shadows::VisibilityImage& truth = it->image;
            const float* test = fb.color(1).floats().data();
            const std::vector<std::uint8_t> all = shadows::receiver_mask(truth, true);
            row.all = shadows::compare_visibility(test, truth.visibility.data(), all, w, h);
            row.penumbra = shadows::compare_visibility(test, truth.visibility.data(), shadows::penumbra_mask(truth, depth.data()), w, h);
            const Rgba heat{w, h, shadows::error_heatmap(test, truth.visibility.data(), all, w, h)};
            row.heatmap = heatmap_name(scene_name, shape, ratio, entry);
            write_png((fs::path(o.out_dir) / row.heatmap).string(), heat.px.data(), w, h);
            sheet.place(static_cast<int>(ri), static_cast<int>(ai) + 1, heat);
            if (!truth_placed) {
              sheet.place(static_cast<int>(ri), 0, truth_picture(truth));
              truth_placed = true;
            }
          } catch (const std::exception& e) {
            row.failure = e.what();
          }
          if (o.log) {
            std::fprintf(o.log, "[large-lights %zu/%zu] %s %s r/d %s (r %.3g) %s: ", res.rows.size() + 1, total, scene_name.c_str(),
                         shape_name(shape), ratio_text(ratio).c_str(), double(row.radius), row.label.c_str());
            if (!row.failure.empty()) std::fprintf(o.log, "FAILED: %s\n", row.failure.c_str());
            else
              std::fprintf(o.log, "%.2f ms, all mae %.4f p99 %.3f max %.3f, penumbra mae %.4f p99 %.3f (%zu px)%s\n", row.median_ms,
                           row.all.mae, row.all.p99, row.all.max_err, row.penumbra.mae, row.penumbra.p99, row.penumbra.pixels,
                           row.truth_ms > 0 ? fmt(" [truth %.1f s]", row.truth_ms / 1000.0).c_str() : "");
            std::fflush(o.log);
          }
          res.rows.push_back(std::move(row));
        }
      }
      const std::string sheet_name = "large-lights/sheet-" + scene_name + "-" + shape_name(shape) + ".png";
      write_png((fs::path(o.out_dir) / sheet_name).string(), sheet.image().px.data(), sheet.image().width, sheet.image().height);
      res.sheets.push_back(sheet_name);
    }
  }
  res.load_after = load_average();
  res.seconds = shadows::ms_since(t_start) / 1000.0;
  return res;
}

std::vector<std::string> large_lights_csv_columns() {
  return {"scene",        "light",        "ratio",      "distance",   "radius",      "algo",        "knobs",          "width",
          "height",       "threads",      "frames",     "truth_samples", "median_ms", "min_ms",     "max_ms",         "all_pixels",
          "all_mae",      "all_rmse",     "all_p99",    "all_max_err", "all_frac_over_005", "penumbra_pixels", "penumbra_mae",
          "penumbra_rmse", "penumbra_p99", "penumbra_max_err", "penumbra_frac_over_005", "truth_ms", "heatmap", "failure"};
}

std::string large_lights_markdown(const SweepOptions& o, const LargeLightsResult& r) {
  std::ostringstream m;
  m << "# Large lights: wedges, PCSS and accumulation against the truth\n\n"
    << "Scenes " ;
  for (std::size_t i = 0; i < large_light_scenes().size(); ++i) m << (i ? ", " : "") << large_light_scenes()[i];
  m << "; sphere and rect (square of side 2r) lights of radius r = ratio x d, d = distance from the light's centre to the "
    << "centre of the casters' bounding box; " << r.width << "x" << r.height << ", 2 threads, default knobs; "
    << "median of " << std::max(1, o.frames) << " timed frames after a warm-up. Error of the visibility against the "
    << "Embree truth (" << r.truth_samples << " rays per pixel, noise bound " << fmt("%.4f", shadows::noise_sigma(r.truth_samples))
    << " per pixel): `all` over every receiving pixel, `penumbra` over the penumbra region (truth strictly between 0 and 1, "
    << "one pixel away from depth edges). Heat maps (error 0 black, 0.17 red, 0.33 yellow, >= 0.5 white; blue: not counted) in "
    << "`large-lights/`, contact sheets `large-lights/sheet-SCENE-LIGHT.png` (rows: the ratios from the top; columns: the truth's "
    << "visibility, then";
  for (std::size_t i = 0; i < large_light_entries().size(); ++i) m << (i ? ", " : " ") << large_light_entries()[i].label();
  m << "). " << fmt("%.0f", r.seconds) << " s; load average before " << r.load_before << ", after " << r.load_after << ".\n\n";

  Table t({"scene", "light", "r/d", "r", "algo", "ms", "all px", "all MAE", "all p99", "all max", "pen px", "pen MAE", "pen p99", "pen max"},
          {Align::Left, Align::Left, Align::Right, Align::Right, Align::Left, Align::Right, Align::Right, Align::Right, Align::Right,
           Align::Right, Align::Right, Align::Right, Align::Right, Align::Right});
  for (const LargeLightRow& row : r.rows) {
    std::vector<std::string> c = {row.scene, shape_name(row.shape), ratio_text(row.ratio), fmt("%.3g", row.radius), row.label};
    if (!row.failure.empty()) {
      c.push_back("failed: " + row.failure);
      c.resize(t.columns());
      t.add(std::move(c));
      continue;
    }
    for (std::string x : {fmt(row.median_ms >= 100 ? "%.0f" : "%.1f", row.median_ms), std::to_string(row.all.pixels), fmt("%.4f", row.all.mae),
                          fmt("%.3f", row.all.p99), fmt("%.3f", row.all.max_err), std::to_string(row.penumbra.pixels),
                          fmt("%.4f", row.penumbra.mae), fmt("%.3f", row.penumbra.p99), fmt("%.3f", row.penumbra.max_err)})
      c.push_back(std::move(x));
    t.add(std::move(c));
  }
  m << t.markdown() << "\n";

  // The same numbers by ratio: one line per scene and light, one column per ratio.
  for (const LargeLightAlgo& entry : large_light_entries()) {
    std::vector<std::string> header = {"scene", "light"};
    for (double k : large_light_ratios()) header.push_back("r/d " + ratio_text(k));
    Table pivot(header);
    bool any = false;
    for (const std::string& s : large_light_scenes())
      for (const scene::LightShape shape : {scene::LightShape::Sphere, scene::LightShape::Rect}) {
        std::vector<std::string> c = {s, shape_name(shape)};
        for (double k : large_light_ratios()) {
          const auto it = std::find_if(r.rows.begin(), r.rows.end(), [&](const LargeLightRow& x) {
            return x.scene == s && x.shape == shape && x.ratio == k && x.label == entry.label();
          });
          if (it == r.rows.end()) c.push_back("-");
          else if (!it->failure.empty()) c.push_back("failed");
          else {
            c.push_back(fmt("%.4f", it->penumbra.mae) + " / " + fmt("%.3f", it->penumbra.p99));
            any = true;
          }
        }
        pivot.add(std::move(c));
      }
    if (!any) continue;
    m << "## " << entry.algo << " " << knob_text(entry) << ": penumbra MAE / p99 by light size\n\n" << pivot.markdown() << "\n";
  }
  return m.str();
}

std::vector<std::string> write_large_lights_outputs(const SweepOptions& o, const LargeLightsResult& r) {
  namespace fs = std::filesystem;
  fs::create_directories(o.out_dir);
  Table csv(large_lights_csv_columns());
  auto num = [](double v) { return stream_number(v); };
  for (const LargeLightRow& row : r.rows) {
    std::vector<std::string> c = {row.scene, shape_name(row.shape), num(row.ratio), num(row.distance), num(row.radius), row.algo, row.knobs,
                                  std::to_string(row.width), std::to_string(row.height), std::to_string(row.threads),
                                  std::to_string(row.frames), std::to_string(row.truth_samples)};
    if (row.failure.empty()) {
      for (std::string x : {num(row.median_ms), num(row.min_ms), num(row.max_ms), std::to_string(row.all.pixels), num(row.all.mae),
                            num(row.all.rmse), num(row.all.p99), num(row.all.max_err), num(row.all.frac_over_005),
                            std::to_string(row.penumbra.pixels), num(row.penumbra.mae), num(row.penumbra.rmse), num(row.penumbra.p99),
                            num(row.penumbra.max_err), num(row.penumbra.frac_over_005), num(row.truth_ms), row.heatmap, std::string()})
        c.push_back(std::move(x));
    } else {
      c.resize(csv.columns() - 1);
      c.push_back(row.failure);
    }
    csv.add(std::move(c));
  }
  const std::string c = (fs::path(o.out_dir) / "large_lights.csv").string(), m = (fs::path(o.out_dir) / "large_lights.md").string();
  write_text(c, csv.csv());   // whole, to a temporary name, then moved (contract 5)
  write_text(m, large_lights_markdown(o, r));
  return {c, m};
}

}  // namespace penumbra::app
