// `penumbra stress`: the invariants at every matrix point, the studies and the report.
#include "app/cli_common.h"
#include "shaders/camera_depth.h"
#include "app/stress_command.h"
#include "app/table.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "app/bench_command.h"
#include "pipeline/image_io.h"
#include "scene/error.h"
#include "scene/load.h"
#include "scene/procedural.h"
#include "shaders/shadow_volume_shaders.h"
#include "shadows/area_light.h"
#include "shadows/ground_truth.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"

namespace penumbra::app {

std::size_t StressReport::failures() const {
  std::size_t n = 0;
  for (const auto& r : results) n += r.failures.size();
  return n;
}

namespace {

using shadows::Clock;
using shadows::ms_since;

// Aborts the process when one (point, algorithm) runs past its limit: a hang is a failure that
// must not stall CI. It names the point.
class Watchdog {
 public:
  Watchdog() : thread_([this] { loop(); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> l(m_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void arm(const std::string& what, double seconds) {
    std::lock_guard<std::mutex> l(m_);
    what_ = what;
    deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    armed_ = true;
    cv_.notify_all();
  }
  void disarm() {
    std::lock_guard<std::mutex> l(m_);
    armed_ = false;
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> l(m_);
    while (!quit_) {
      if (!armed_) {
        cv_.wait(l);
        continue;
      }
      if (cv_.wait_until(l, deadline_) == std::cv_status::timeout && armed_ && Clock::now() >= deadline_) {
        std::fprintf(stderr, "penumbra stress: hang: %s did not finish in time; aborting\n", what_.c_str());
        std::fflush(stderr);
        std::_Exit(3);
      }
    }
  }
  std::mutex m_;
  std::condition_variable cv_;
  std::string what_;
  Clock::time_point deadline_{};
  bool armed_ = false, quit_ = false;
  std::thread thread_;
};

std::string& dump_dir() {
  static std::string d;
  return d;
}

Watchdog& watchdog() {
  static Watchdog w;
  return w;
}

// Every buffer of a frame, for byte comparisons.
struct Snapshot {
  std::vector<std::uint8_t> c0, stencil;
  std::vector<float> c1, c2, depth;
};

Snapshot snapshot(const Framebuffer& fb) {
  Snapshot s;
  s.c0 = fb.color(0).rgba8();
  s.c1 = fb.color(1).floats();
  s.c2 = fb.color(2).floats();
  s.depth = fb.depth_data();
  s.stencil = fb.stencil_data();
  return s;
}

bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// The first buffer in which two snapshots differ and how many elements differ, or "".
std::string first_difference(const Snapshot& a, const Snapshot& b) {
  auto count_f = [](const std::vector<float>& x, const std::vector<float>& y) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) n += std::memcmp(&x[i], &y[i], sizeof(float)) != 0;
    return n;
  };
  auto count_b = [](const std::vector<std::uint8_t>& x, const std::vector<std::uint8_t>& y) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) n += x[i] != y[i];
    return n;
  };
  if (a.c0 != b.c0) return "colour 0 (" + std::to_string(count_b(a.c0, b.c0)) + " bytes)";
  if (!same_bytes(a.c1, b.c1)) return "visibility (" + std::to_string(count_f(a.c1, b.c1)) + " pixels)";
  if (!same_bytes(a.c2, b.c2)) return "radiance (" + std::to_string(count_f(a.c2, b.c2)) + " floats)";
  if (!same_bytes(a.depth, b.depth)) return "depth (" + std::to_string(count_f(a.depth, b.depth)) + " pixels)";
  if (a.stencil != b.stencil) return "stencil (" + std::to_string(count_b(a.stencil, b.stencil)) + " pixels)";
  return "";
}

AlgoArgs args_for(const StressPoint& pt, const std::string& algo) {
  AlgoArgs a;
  a.algo = algo;
  a.set("--shadow-res", pt.shadow_res);
  a.set("--samples", pt.samples);
  a.set("--sv-far", pt.sv_far);
  return a;
}

struct Rendered {
  Framebuffer fb;
  double ms = 0.0;
  FrameStats stats;
};

Rendered render(const StressPoint& pt, const shadows::PreparedScene& ps, const AlgoArgs& a, int threads) {
  Pipeline p(PipelineOptions{.threads = threads});
  Rendered r{shadows::make_frame_buffer(pt.width, pt.height), 0.0, {}};
  shadows::FrameOptions fo;
  fo.width = pt.width;
  fo.height = pt.height;
  shadows::PassTimes t;
  const auto t0 = Clock::now();
  render_algorithm(p, r.fb, ps, pt.scene, a, fo, t, r.stats);
  r.ms = ms_since(t0);
  return r;
}

// The registry's traits of an algorithm.
const shadows::TechniqueTraits& traits(const std::string& algo) {
  const shadows::TechniqueInfo* t = shadows::find_technique(algo);
  if (!t) throw std::invalid_argument("stress: unknown algorithm '" + algo + "'");
  return t->traits;
}
bool is_exact(const std::string& algo) { return traits(algo).exact; }
bool is_soft(const std::string& algo) { return traits(algo).soft; }
bool has_extrusion(const std::string& algo) { return traits(algo).extrusion; }

// The eye and a 9 x 9 grid over 1.25 x its near rectangle: all outside every volume?
bool camera_outside_volumes(const scene::Scene& s, int w, int h) {
  const scene::Camera& c = s.camera;
  const glm::dvec3 eye(c.eye), fwd = glm::normalize(glm::dvec3(c.target) - eye);
  const glm::dvec3 right = glm::normalize(glm::cross(fwd, glm::dvec3(c.up)));
  const glm::dvec3 up = glm::cross(right, fwd);
  const double n = c.near, th = std::tan(glm::radians(double(c.fov_y_degrees)) / 2.0);
  const double hh = 1.25 * n * th, hw = hh * double(w) / double(h);
  const VolumeProbe probe(s);
  if (probe.inside(eye)) return false;
  for (int j = 0; j <= 8; ++j)
    for (int i = 0; i <= 8; ++i) {
      const glm::dvec3 p = eye + n * fwd + (i / 4.0 - 1.0) * hw * right + (j / 4.0 - 1.0) * hh * up;
      if (probe.inside(p)) return false;
    }
  return true;
}

// Pixels whose 3 x 3 neighbourhood in `img` is uniform (0 or 1 everywhere): away from shadow
// boundaries, where rasterization and ray casting must agree for an exact algorithm.
bool uniform_at(const std::vector<float>& img, const std::vector<std::uint8_t>& mask, int w, int h, int x, int y) {
  const float v = img[static_cast<std::size_t>(y) * w + x];
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx, yy = y + dy;
      if (xx < 0 || yy < 0 || xx >= w || yy >= h) return false;
      const std::size_t i = static_cast<std::size_t>(yy) * w + xx;
      if (!mask[i] || img[i] != v) return false;
    }
  return true;
}

struct TruthResult {
  shadows::ErrorMetrics m;
  std::size_t interior = 0, interior_wrong = 0;   // uniform-truth pixels, and those off by > 0.5
  std::size_t lit_truth = 0, acne = 0;            // truth 1 (lit, receiving) and the test < 0.5 there
  std::size_t dark_truth = 0, leak = 0;           // truth 0 and the test > 0.5 there
  std::vector<float> truth;
  shadows::ErrorMetrics region;                   // soft: over the penumbra region
};

void write_grey_png(const std::string& path, const std::vector<float>& v, int w, int h) {
  std::vector<std::uint8_t> rgba(v.size() * 4);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto g = static_cast<std::uint8_t>(std::clamp(v[i], 0.0f, 1.0f) * 255.0f + 0.5f);
    rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = g;
    rgba[4 * i + 3] = 255;
  }
  write_png(path, rgba.data(), w, h);
}

// The ray-traced truth at the technique's depth buffer: a point light (radius 0, one ray) for
// hard algorithms, the scene's area light (64 rays) for soft ones.
TruthResult compare_truth(const StressPoint& pt, const shadows::PreparedScene& ps, const Framebuffer& fb,
                          const std::string& algo, int threads) {
  const shadows::GroundTruth gt(ps);
  scene::Light l = ps.light;
  const bool soft = is_soft(algo);
  if (!soft) l.radius = 0.0f;
  const shadows::AreaLight light = shadows::area_light_from(l, shadows::caster_bounds(ps).centre());
  const shadows::CameraMatrices cam = technique_camera(algo, ps.camera, pt.width, pt.height);
  shadows::TraceOptions to;
  to.threads = threads;
  const shadows::VisibilityImage truth = gt.visibility(fb, cam, light, soft ? 64 : 1, 1, to);
  const auto mask = shadows::receiver_mask(truth, true);
  TruthResult r;
  r.truth = truth.visibility;
  const float* test = fb.color(1).floats().data();
  r.m = shadows::compare_visibility(test, truth.visibility.data(), mask, pt.width, pt.height);
  if (soft)
    r.region = shadows::compare_visibility(test, truth.visibility.data(), shadows::penumbra_mask(truth, fb.depth_data().data()),
                                           pt.width, pt.height);
  for (int y = 0; y < pt.height; ++y)
    for (int x = 0; x < pt.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * pt.width + x;
      if (!mask[i]) continue;
      const float tv = truth.visibility[i];
      if (tv == 1.0f) { ++r.lit_truth; r.acne += test[i] < 0.5f; }
      if (tv == 0.0f) { ++r.dark_truth; r.leak += test[i] > 0.5f; }
      if (!soft && uniform_at(truth.visibility, mask, pt.width, pt.height, x, y)) {
        ++r.interior;
        r.interior_wrong += std::abs(test[i] - tv) > 0.5f;
      }
    }
  return r;
}

std::string where(const StressPoint& pt, const std::string& algo) { return pt.axis + ":" + pt.label + " [" + algo + "]"; }

StressResult run_point(const StressPoint& pt, const shadows::PreparedScene& ps, const std::string& algo, int threads,
                       double time_limit_s, bool zpass_valid) {
  StressResult res;
  res.axis = pt.axis;
  res.label = pt.label;
  res.algo = algo;
  res.zpass_valid = zpass_valid;
  const bool limited = time_limit_s > 0.0;
  if (limited) watchdog().arm(where(pt, algo), std::max(4.0 * time_limit_s, 60.0));
  const auto start = Clock::now();
  const AlgoArgs a = args_for(pt, algo);
  Rendered base;
  try {
    base = render(pt, ps, a, threads);
  } catch (const std::exception& e) {
    res.failures.push_back(std::string("threw: ") + e.what());
    if (limited) watchdog().disarm();
    return res;
  }
  res.ms = base.ms;
  const Snapshot s = snapshot(base.fb);
  if (!dump_dir().empty()) {
    std::string name = pt.axis + "_" + pt.label + "_" + algo;
    for (char& ch : name) if (ch == '/' || ch == ' ' || ch == ':') ch = '_';
    const std::string stem = dump_dir() + "/" + name;
    write_png(stem + ".png", base.fb.color(0));
    shadows::write_stencil_png(stem + "_stencil.png", base.fb);
    write_grey_png(stem + "_vis.png", s.c1, pt.width, pt.height);
  }

  // finite and range
  std::size_t bad_c1 = 0, out_c1 = 0, bad_c2 = 0, bad_d = 0, out_d = 0;
  for (float v : s.c1) { bad_c1 += !std::isfinite(v); out_c1 += !(v >= 0.0f && v <= 1.0f); }
  for (float v : s.c2) bad_c2 += !std::isfinite(v);
  for (float v : s.depth) { bad_d += !std::isfinite(v); out_d += !(v >= 0.0f && v <= 1.0f); }
  if (bad_c1) res.failures.push_back("finite: " + std::to_string(bad_c1) + " non-finite visibility pixels");
  if (bad_c2) res.failures.push_back("finite: " + std::to_string(bad_c2) + " non-finite radiance floats");
  if (bad_d) res.failures.push_back("finite: " + std::to_string(bad_d) + " non-finite depth pixels");
  if (out_c1) res.failures.push_back("range: " + std::to_string(out_c1) + " visibility pixels outside [0,1]");
  if (out_d) res.failures.push_back("range: " + std::to_string(out_d) + " depth pixels outside [0,1]");

  // determinism across thread counts
  for (int t : {1, 2, 3}) {
    if (t == threads) continue;
    const std::string d = first_difference(s, snapshot(render(pt, ps, a, t).fb));
    if (!d.empty()) res.failures.push_back("determinism: " + std::to_string(threads) + " vs " + std::to_string(t) + " threads differ in " + d);
  }

  // CPU = GS extrusion
  if (has_extrusion(algo)) {
    AlgoArgs c = a;
    c.set("--extrude", std::string(a.text("--extrude") == "gs" ? "cpu" : "gs"));
    const std::string d = first_difference(s, snapshot(render(pt, ps, c, threads).fb));
    if (!d.empty()) res.failures.push_back("cpu=gs: extrusions differ in " + d);
  }

  // z-pass = z-fail where the camera is outside every volume
  if (algo == "sv-zpass") {
    AlgoArgs z = a;
    z.algo = "sv-zfail";
    const Rendered zf = render(pt, ps, z, threads);
    // Only surface pixels (camera_depth::is_surface): a background ray that ends inside a volume at infinity
    // stays counted by z-pass, which has no back cap to leave it by; nothing is lit there.
    std::size_t diff = 0, sky = 0;
    for (std::size_t i = 0; i < s.stencil.size(); ++i) {
      const bool d = (s.stencil[i] != 0) != (zf.fb.stencil_data()[i] != 0);
      if (shaders::camera_depth::is_surface(s.depth[i])) diff += d;
      else sky += d;
    }
    if (zpass_valid && diff && pt.depth_limit)
      res.notes.push_back("depth precision limit: z-pass off z-fail on " + std::to_string(diff) + " surface px");
    else if (zpass_valid && diff) res.failures.push_back("zpass=zfail: " + std::to_string(diff) + " stencil mask pixels differ on surfaces (camera outside the volumes)");
    if (!zpass_valid) res.notes.push_back("eye in a volume or near plane through one: z-pass off z-fail on " + std::to_string(diff) + " surface px (expected)");
    if (sky) res.notes.push_back("background: z-pass off z-fail on " + std::to_string(sky) + " px (rays ending in a volume at infinity, unlit either way)");
  }

  // error against the ray-traced truth
  if (pt.truth && algo != "none" && pt.scene.light.type != scene::LightType::Directional) {
    try {
      const TruthResult tr = compare_truth(pt, ps, base.fb, algo, threads);
      res.error = tr.m;
      if (!dump_dir().empty()) {
        std::string name = pt.axis + "_" + pt.label + "_" + algo;
        for (char& ch : name) if (ch == '/' || ch == ' ' || ch == ':') ch = '_';
        write_grey_png(dump_dir() + "/" + name + "_truth.png", tr.truth, pt.width, pt.height);
      }
      if (is_exact(algo) && (algo == "sv-zfail" || zpass_valid)) {
        const double tol = 0.02 * double(tr.interior) + 2.0;
        if (double(tr.interior_wrong) > tol)
          res.failures.push_back("truth: " + std::to_string(tr.interior_wrong) + " of " + std::to_string(tr.interior) +
                                 " pixels away from shadow edges disagree with the ray-traced point-light mask");
      } else if (!is_soft(algo)) {
        if (tr.lit_truth && tr.acne * 100 > tr.lit_truth)
          res.notes.push_back("acne: " + fmt("%.1f", 100.0 * double(tr.acne) / double(tr.lit_truth)) + " % of lit pixels shadowed");
        if (tr.dark_truth && tr.leak * 100 > tr.dark_truth)
          res.notes.push_back("leak: " + fmt("%.1f", 100.0 * double(tr.leak) / double(tr.dark_truth)) + " % of shadowed pixels lit");
      } else {
        res.penumbra_error = tr.region;
        if (auto f = penumbra_region_failure(algo, pt.label, tr.region)) res.failures.push_back(*f);
        if (tr.m.mae > 0.05) res.notes.push_back("mae " + fmt("%.3f", tr.m.mae) + " against the area-light truth");
      }
    } catch (const std::exception& e) {
      res.failures.push_back(std::string("truth threw: ") + e.what());
    }
  }
  for (const auto& [k, v] : base.stats.values)
    if (k == "wedges_clamped" && v > 0) res.notes.push_back(fmt("%g wedges clamped (light on an edge's line)", v));

  const double secs = ms_since(start) / 1000.0;
  if (limited && secs > time_limit_s)
    res.failures.push_back("time: " + fmt("%.1f", secs) + " s over the limit of " + fmt("%g", time_limit_s) + " s");
  if (limited) watchdog().disarm();
  return res;
}

// Counts, for a triangle list of homogeneous world positions, front faces +1 and back faces -1
// into a wrapping stencil (no depth test, no culling).
void count_signed(Pipeline& p, Framebuffer& fb, const std::vector<glm::vec4>& tris, const glm::mat4& vp, CullMode cull,
                  bool signed_count) {
  DrawState st;
  for (auto& m : st.color_mask) m = ColorMask::none();
  st.raster.cull = cull;
  st.stencil.test = true;
  st.stencil.front.dppass = StencilOp::IncrWrap;
  st.stencil.back.dppass = signed_count ? StencilOp::DecrWrap : StencilOp::IncrWrap;
  MeshView<glm::vec4> m;
  m.vertices = tris;
  p.draw(fb, st, m, shaders::HomogeneousVS{vp}, shaders::StencilOnlyFS{});
}

// hang_guard: arm the watchdog (120 s), as the command does when it has a time limit.
StressResult run_coverage(const StressPoint& pt, const shadows::PreparedScene& ps, int threads, bool hang_guard) {
  StressResult res;
  res.axis = pt.axis;
  res.label = pt.label;
  res.algo = "coverage";
  if (hang_guard) watchdog().arm(where(pt, "coverage"), 120.0);
  const auto t0 = Clock::now();
  Pipeline p(PipelineOptions{.threads = threads});
  FramebufferDesc d;
  d.width = pt.width;
  d.height = pt.height;
  Framebuffer fb(d);
  const shadows::CameraMatrices cam = shadows::camera_matrices_infinite(ps.camera, pt.width, pt.height);
  int checked = 0;
  for (std::size_t k = 0; k < ps.objects.size(); ++k) {
    const auto& o = ps.objects[k];
    if (!o.closed) continue;
    std::vector<glm::vec4> tris;
    bool in_front = true;
    for (std::size_t i = 0; i + 2 < o.indices.size(); i += 3)
      for (int c = 0; c < 3; ++c) {
        const glm::vec4 w = o.model * glm::vec4(o.vertices[o.indices[i + static_cast<std::size_t>(c)]].position, 1.0f);
        tris.push_back(w);
        const glm::vec4 v = cam.view * w;
        in_front = in_front && v.z < -1.01f * ps.camera.near;
      }
    if (!in_front) {
      res.notes.push_back("object " + std::to_string(k) + " crosses the near plane: watertight check skipped");
      continue;
    }
    fb.clear_stencil(0);
    count_signed(p, fb, tris, cam.view_projection, CullMode::None, true);
    std::size_t nz = 0;
    for (auto v : fb.stencil_data()) nz += v != 0;
    fb.clear_stencil(0);
    count_signed(p, fb, tris, cam.view_projection, CullMode::Back, false);
    std::size_t covered = 0;
    for (auto v : fb.stencil_data()) covered += v != 0;
    ++checked;
    if (nz) res.failures.push_back("watertight: closed object " + std::to_string(k) + ": " + std::to_string(nz) + " of " +
                                   std::to_string(covered) + " covered pixels have front - back != 0");
  }
  // Two fans of one convex 37-gon in NDC: each covers every pixel at most once, and both the
  // same pixels (shared interior edges by the top-left rule, the same boundary edges).
  {
    const int K = 37;
    std::vector<glm::vec2> ring;
    for (int i = 0; i < K; ++i) {
      const double a = 2.0 * std::numbers::pi * i / K + 0.1;
      ring.emplace_back(0.13 + 0.71 * std::cos(a), -0.07 + 0.69 * std::sin(a));
    }
    auto v4 = [](glm::vec2 q) { return glm::vec4(q, 0.5f, 1.0f); };
    std::vector<glm::vec4> fan_c, fan_0;
    const glm::vec2 centre(0.13f, -0.07f);
    for (int i = 0; i < K; ++i) fan_c.insert(fan_c.end(), {v4(centre), v4(ring[static_cast<std::size_t>(i)]), v4(ring[static_cast<std::size_t>((i + 1) % K)])});
    for (int i = 1; i + 1 < K; ++i) fan_0.insert(fan_0.end(), {v4(ring[0]), v4(ring[static_cast<std::size_t>(i)]), v4(ring[static_cast<std::size_t>(i + 1)])});
    fb.clear_stencil(0);
    count_signed(p, fb, fan_c, glm::mat4(1.0f), CullMode::None, false);
    const std::vector<std::uint8_t> a = fb.stencil_data();
    fb.clear_stencil(0);
    count_signed(p, fb, fan_0, glm::mat4(1.0f), CullMode::None, false);
    const std::vector<std::uint8_t>& b = fb.stencil_data();
    std::size_t twice = 0, differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      twice += (a[i] > 1) + (b[i] > 1);
      differ += a[i] != b[i];
    }
    if (twice) res.failures.push_back("watertight: " + std::to_string(twice) + " fan pixels covered twice");
    if (differ) res.failures.push_back("watertight: the two fans differ on " + std::to_string(differ) + " pixels");
  }
  res.ms = ms_since(t0);
  if (checked == 0) res.notes.push_back("no closed caster fully in front of the near plane");
  if (hang_guard) watchdog().disarm();
  return res;
}

std::vector<std::string> selected_algos(const StressOptions& o) {
  if (o.algos.empty()) return algorithm_names();
  const std::vector<std::string> names = algorithm_names();   // by value: one vector, one pair of iterators
  for (const auto& a : o.algos)
    if (std::find(names.begin(), names.end(), a) == names.end())
      throw std::invalid_argument("stress: unknown algorithm '" + a + "'");
  return o.algos;
}

// ---- studies ---------------------------------------------------------------------------------

scene::Scene study_base() {
  // The matrix's base scene: the first scale point at scale 1 is rebuilt here for independence.
  for (auto& p : stress_matrix(true))
    if (p.axis == "scale" && p.label == "1") return p.scene;
  return {};
}

void scale_scene(scene::Scene& s, float k) {
  const glm::mat4 t = glm::scale(glm::mat4(1.0f), glm::vec3(k));
  for (auto& o : s.objects) o.transform = t * o.transform;
  s.camera.eye *= k;
  s.camera.target *= k;
  s.camera.near *= k;
  s.camera.far *= k;
  s.light.position *= k;
  s.light.radius *= k;
}

StressPoint study_point(scene::Scene s, int w, int h, int shadow_res) {
  StressPoint p;
  p.axis = "study";
  p.scene = std::move(s);
  p.width = w;
  p.height = h;
  p.shadow_res = shadow_res;
  return p;
}

// Shadow-map acne and light leaking against scene scale, light elevation and polygon offset.
StressTable acne_study(bool quick, int threads) {
  StressTable t;
  t.title = "Shadow map (hard compare): acne and leaking against scale, light elevation and bias";
  t.note = "acne = lit pixels (point-light truth 1, surface facing the light) the shadow map shadows; leak = shadowed "
           "pixels (truth 0) it lights. Base scene, 2048 shadow map, " + std::string(quick ? "64x48" : "320x240") +
           "; bias = glPolygonOffset(factor, units) in the shadow-map pass.";
  t.header = {"scale", "elevation", "factor", "units", "acne %", "leak %"};
  const std::vector<float> scales = quick ? std::vector<float>{1e-3f, 1e4f} : std::vector<float>{1e-3f, 1e-1f, 1.0f, 1e2f, 1e4f};
  const std::vector<float> elevs = quick ? std::vector<float>{10.0f} : std::vector<float>{55.0f, 10.0f, 3.0f};
  const std::vector<std::pair<float, float>> biases = quick ? std::vector<std::pair<float, float>>{{0, 0}, {1.5f, 64}}
                                                            : std::vector<std::pair<float, float>>{{0, 0}, {0, 16}, {1.5f, 64}, {4, 512}};
  const int w = quick ? 64 : 320, h = quick ? 48 : 240;
  for (float e : elevs)
    for (float sc : scales) {
      scene::Scene s = study_base();
      const glm::vec3 c(0.0f, 1.5f, 0.0f);
      const float er = glm::radians(e), ar = glm::radians(35.0f);
      s.light.position = c + 8.0f * glm::vec3(std::cos(er) * std::cos(ar), std::sin(er), std::cos(er) * std::sin(ar));
      scale_scene(s, sc);
      StressPoint pt = study_point(std::move(s), w, h, 2048);
      const shadows::PreparedScene ps = shadows::prepare(pt.scene);
      for (const auto& [f, u] : biases) {
        AlgoArgs a = args_for(pt, "shadowmap");
        a.set("--offset-factor", f);
        a.set("--offset-units", u);
        const Rendered r = render(pt, ps, a, threads);
        const TruthResult tr = compare_truth(pt, ps, r.fb, "shadowmap", threads);
        t.rows.push_back({fmt("%g", sc), fmt("%g", e), fmt("%g", f), fmt("%g", u),
                          fmt("%.2f", tr.lit_truth ? 100.0 * double(tr.acne) / double(tr.lit_truth) : 0.0),
                          fmt("%.2f", tr.dark_truth ? 100.0 * double(tr.leak) / double(tr.dark_truth) : 0.0)});
      }
    }
  return t;
}

// One box under an overhead sphere light of growing radius: wedges (one silhouette, from the
// light centre) against the area-light truth, with PCSS and accumulation for comparison.
StressTable wedge_study(bool quick, int threads, const std::vector<std::string>& algos) {
  StressTable t;
  t.title = "Soft shadows against light size: one box, overhead sphere light";
  const int w = quick ? 64 : 256, h = quick ? 48 : 192;
  const int truth_samples = quick ? 64 : 256;
  t.note = "A 1.5 x 0.2 x 1.5 box 2 units over the floor, light 6 units above it; camera looking down. mae over the "
           "penumbra (truth or test in (0.02, 0.98)) and max error against the ray-traced truth (" +
           std::to_string(truth_samples) + " rays), " + std::to_string(w) + "x" + std::to_string(h) +
           ". accum: 64 samples. The wedges' error grows with the light because the silhouette is the light centre's "
           "only (report fig. 3.10).";
  t.header = {"light radius", "radius / caster distance"};
  std::vector<std::string> as;
  for (const char* a : {"wedges", "pcss", "accum"})
    if (std::find(algos.begin(), algos.end(), a) != algos.end()) as.push_back(a);
  for (const auto& a : as) { t.header.push_back(a + " penumbra mae"); t.header.push_back(a + " max"); }
  const std::vector<float> radii = quick ? std::vector<float>{0.1f, 0.8f, 2.4f}
                                         : std::vector<float>{0.05f, 0.1f, 0.2f, 0.4f, 0.8f, 1.2f, 1.6f, 2.4f, 3.2f};
  for (float r : radii) {
    scene::Scene s;
    s.name = "study-wedges";
    scene::Object fl;
    fl.mesh = scene::make_plane(16.0f, 4);
    fl.casts_shadow = false;
    s.objects.push_back(fl);
    scene::Object box;
    box.mesh = scene::make_box(glm::vec3(0.75f, 0.1f, 0.75f));
    box.transform = glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, 2.0f, 0.0f));
    s.objects.push_back(box);
    s.light.position = glm::vec3(0.1f, 8.0f, 0.05f);
    s.light.radius = r;
    s.camera.eye = glm::vec3(0.0f, 9.0f, 5.0f);
    s.camera.target = glm::vec3(0.0f, 0.0f, 0.0f);
    s.camera.near = 0.1f;
    StressPoint pt = study_point(std::move(s), w, h, 2048);
    pt.samples = 64;
    const shadows::PreparedScene ps = shadows::prepare(pt.scene);
    std::vector<std::string> row = {fmt("%g", r), fmt("%.3f", r / 6.0)};
    for (const auto& a : as) {
      const Rendered rr = render(pt, ps, args_for(pt, a), threads);
      const shadows::GroundTruth gt(ps);
      const shadows::AreaLight light = shadows::area_light_from(ps.light, shadows::caster_bounds(ps).centre());
      shadows::TraceOptions to;
      to.threads = threads;
      const shadows::VisibilityImage truth =
          gt.visibility(rr.fb, technique_camera(a, ps.camera, w, h), light, truth_samples, 1, to);
      const auto mask = shadows::receiver_mask(truth, true);
      const float* test = rr.fb.color(1).floats().data();
      double sum = 0.0, mx = 0.0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i]) continue;
        const float tv = truth.visibility[i];
        const double e = std::abs(double(test[i]) - double(tv));
        mx = std::max(mx, e);
        if ((tv > 0.02f && tv < 0.98f) || (test[i] > 0.02f && test[i] < 0.98f)) { sum += e; ++n; }
      }
      row.push_back(fmt("%.4f", n ? sum / double(n) : 0.0));
      row.push_back(fmt("%.3f", mx));
    }
    t.rows.push_back(row);
  }
  return t;
}

// The infinite far-plane projection's depth precision: the scene at distance d framed by a
// narrow field of view, near n. Under the camera's reversed Z (shaders/camera_depth.h) window
// depth of a point at eye distance z is n / z, infinity 0; a D32F buffer keeps float's relative
// precision there, so geometry at z resolves dz = 2^-24 z whatever n (under OpenGL's
// convention it was 2^-24 z^2 / n, and the scene merged with infinity where n / z < ~2^-24).
StressTable depth_study(bool quick, int threads, const std::vector<std::string>& algos) {
  StressTable t;
  t.title = "Infinite far plane: depth precision against camera distance / near";
  t.note = "Base scene, camera at distance d from its target with the field of view narrowed to keep the scene framed, "
           "near n. mask errors = pixels away from shadow edges whose stencil mask disagrees with the ray-traced "
           "point-light truth. Theory: reversed Z, window depth n/z, a D32F step of a relative 2^-24 = 6e-8, so depth "
           "resolves dz = 6e-8 z at any near plane (OpenGL's convention: 6e-8 z^2 / n, the scene merging with infinity "
           "when n/z < ~6e-8).";
  t.header = {"d", "near", "n/d", "depth step at d", "zfail mask errors %", "zpass mask errors %", "pcf acne %"};
  const std::vector<float> ds = quick ? std::vector<float>{12.0f, 1e5f} : std::vector<float>{12.0f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f};
  const std::vector<float> ns = quick ? std::vector<float>{1e-4f} : std::vector<float>{1e-4f, 1e-2f, 1.0f};
  const int w = quick ? 64 : 200, h = quick ? 48 : 150;
  for (float n : ns)
    for (float d : ds) {
      scene::Scene s = study_base();
      const glm::vec3 back = glm::normalize(s.camera.eye - s.camera.target);
      s.camera.eye = s.camera.target + d * back;
      s.camera.fov_y_degrees = float(2.0 * glm::degrees(std::atan(7.0 / double(d))));
      s.camera.near = n;
      s.camera.far = d + 40.0f;
      StressPoint pt = study_point(std::move(s), w, h, 1024);
      const shadows::PreparedScene ps = shadows::prepare(pt.scene);
      std::vector<std::string> row = {fmt("%g", d), fmt("%g", n), fmt("%.1e", double(n) / d),
                                      fmt("%.2e", std::ldexp(1.0, -24) * double(d))};
      for (const char* a : {"sv-zfail", "sv-zpass", "pcf"}) {
        if (std::find(algos.begin(), algos.end(), a) == algos.end()) { row.push_back("-"); continue; }
        const Rendered r = render(pt, ps, args_for(pt, a), threads);
        const TruthResult tr = compare_truth(pt, ps, r.fb, a, threads);
        if (std::string(a) == "pcf") row.push_back(fmt("%.2f", tr.lit_truth ? 100.0 * double(tr.acne) / double(tr.lit_truth) : 0.0));
        else row.push_back(fmt("%.2f", tr.interior ? 100.0 * double(tr.interior_wrong) / double(tr.interior) : 0.0));
      }
      t.rows.push_back(row);
    }
  return t;
}

}  // namespace

double penumbra_region_bound(const std::string& name, const std::string& point) {
  // The split wedges (wedges-split) run the wedges per part of the light: the wedges' bounds.
  const std::string algo = name == "wedges-split" ? "wedges" : name;
  // Where the truth itself is off, no bound: at near = 0.0001 (depth reconstruction) and scale
  // 0.001 (the shadow-ray offset) even 64-sample accumulation is off by 0.47 and 0.29 there.
  if (point == "near=0.0001" || point == "0.001") return -1.0;
  // The full and the quick matrix's largest region errors (2026-12-21, 64-ray truth) + 20 % +
  // 0.01, per technique, with the points that need more named: the wedges' T-junction box
  // (0.22: silhouette edges split at T-junctions), the light straight overhead (0.17); PCSS
  // at an edge of three triangles (0.47), the light near the casters (0.32), the camera close
  // (0.25) and the light overhead (0.24). A lost penumbra is off by 0.25 or more.
  struct Exception {
    const char* algo;
    const char* point;
    double bound;
  };
  static const Exception exceptions[] = {
      {"wedges", "zero-area", 0.27},     {"wedges", "t-junction-open", 0.27}, {"wedges", "elevation=90", 0.21},
      {"pcss", "three-triangle-edge", 0.57}, {"pcss", "distance=1.15", 0.40}, {"pcss", "close", 0.31},
      {"pcss", "elevation=90", 0.30},
  };
  for (const Exception& e : exceptions)
    if (algo == e.algo && point == e.point) return e.bound;
  if (algo == "wedges") return 0.15;
  if (algo == "pcss") return 0.27;
  if (algo == "accum") return 0.15;
  return -1.0;
}

std::optional<std::string> penumbra_region_failure(const std::string& algo, const std::string& point,
                                                   const shadows::ErrorMetrics& region) {
  const double bound = penumbra_region_bound(algo, point);
  if (bound < 0.0 || region.pixels < kMinPenumbraPixels || region.mae <= bound) return std::nullopt;   // NaN fails
  return "truth: penumbra-region mae " + fmt("%.3f", region.mae) + " over " + std::to_string(region.pixels) +
         " px is above the bound " + fmt("%.3f", bound);
}

struct VolumeProbe::Impl {
  shadows::PreparedScene scene;
  shadows::GroundTruth casters;
  explicit Impl(const scene::Scene& s) : scene(shadows::prepare(s)), casters(scene) {}
};

VolumeProbe::VolumeProbe(const scene::Scene& s) : impl_(std::make_unique<Impl>(s)) {}
VolumeProbe::~VolumeProbe() = default;

bool VolumeProbe::inside(const glm::dvec3& p) const {
  // In the prepared scene's frame (its origin moved to the scene, shadows::prepare).
  const glm::dvec3 q = p - impl_->scene.origin;
  const scene::Light& l = impl_->scene.light;
  if (l.type == scene::LightType::Directional) {
    const glm::vec4 lh = shadows::homogeneous_light(l);   // (-d, 0): towards the light
    return impl_->casters.occluded(glm::vec3(q), glm::vec3(lh), std::numeric_limits<float>::infinity());
  }
  return impl_->casters.occluded(glm::vec3(q), glm::vec3(glm::dvec3(l.position) - q), 1.0f);
}

bool in_shadow_volume(const scene::Scene& s, const glm::dvec3& p) { return VolumeProbe(s).inside(p); }

StressResult run_stress_point(const StressPoint& pt, const std::string& algo, int threads, double time_limit_s) {
  const shadows::PreparedScene ps = shadows::prepare(pt.scene);
  return run_point(pt, ps, algo, threads, time_limit_s, camera_outside_volumes(pt.scene, pt.width, pt.height));
}

StressResult run_coverage_point(const StressPoint& pt, int threads) {
  const shadows::PreparedScene ps = shadows::prepare(pt.scene);
  return run_coverage(pt, ps, threads, false);
}

std::vector<StressPoint> asset_points(const std::string& dir, std::vector<std::string>* refused) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw std::invalid_argument("stress --assets: '" + dir + "' is not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".gltf" || ext == ".glb") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<StressPoint> pts;
  for (const fs::path& f : files) {
    const std::string rel = fs::relative(f, dir).generic_string();
    StressPoint pt;
    try {
      pt.scene = scene::load_scene(f.string(), scene::SceneOptions{});
    } catch (const std::exception& e) {
      if (refused) refused->push_back(e.what());   // the loader's message names the file
      continue;
    }
    pt.axis = "asset";
    pt.label = rel;
    pt.width = 320;
    pt.height = 240;
    pt.truth = false;
    pt.depth_limit = true;
    pts.push_back(std::move(pt));
  }
  return pts;
}

StressReport run_stress(const StressOptions& o) {
  const auto start = Clock::now();
  const std::vector<std::string> algos = selected_algos(o);
  const double limit = o.time_limit_s ? *o.time_limit_s : (o.quick ? 30.0 : 120.0);
  if (!(limit >= 0.0) || !std::isfinite(limit))
    throw std::invalid_argument("stress: the time limit must be a finite number of seconds >= 0 (got " + fmt("%g", limit) + ")");
  StressReport rep;
  dump_dir() = o.dump_dir;
  if (!o.dump_dir.empty()) std::filesystem::create_directories(o.dump_dir);
  const std::vector<StressPoint> pts = o.assets.empty() ? stress_matrix(o.quick) : asset_points(o.assets, &rep.refused);
  rep.points = static_cast<int>(pts.size());
  for (const auto& pt : pts) {
    const auto t0 = Clock::now();
    const shadows::PreparedScene ps = shadows::prepare(pt.scene);
    const bool zv = camera_outside_volumes(pt.scene, pt.width, pt.height);
    rep.results.push_back(run_coverage(pt, ps, o.threads, limit > 0.0));
    // The limit grows with the pixels beyond 1001x733 (4096x4096: 23x).
    const double px = double(pt.width) * double(pt.height) / (1001.0 * 733.0);
    for (const auto& a : algos) rep.results.push_back(run_point(pt, ps, a, o.threads, limit * std::max(1.0, px), zv));  // 0 stays 0
    if (o.progress) {
      std::size_t f = 0;
      for (std::size_t i = rep.results.size() - algos.size() - 1; i < rep.results.size(); ++i) f += rep.results[i].failures.size();
      o.progress(pt.axis + ":" + pt.label + " " + std::to_string(pt.width) + "x" + std::to_string(pt.height) + ": " +
                 (f ? std::to_string(f) + " failures" : std::string("ok")) + " (" + fmt("%.1f", ms_since(t0) / 1000.0) + " s)");
    }
  }
  if (o.studies && o.assets.empty()) {
    if (limit > 0.0) watchdog().arm("studies", o.quick ? 120.0 : 900.0);
    auto has = [&](const char* a) { return std::find(algos.begin(), algos.end(), a) != algos.end(); };
    if (has("shadowmap")) rep.studies.push_back(acne_study(o.quick, o.threads));
    if (o.progress) o.progress("study: acne");
    if (has("wedges") || has("pcss") || has("accum")) rep.studies.push_back(wedge_study(o.quick, o.threads, algos));
    if (o.progress) o.progress("study: light size");
    if (has("sv-zfail") || has("sv-zpass") || has("pcf")) rep.studies.push_back(depth_study(o.quick, o.threads, algos));
    if (o.progress) o.progress("study: depth precision");
    if (limit > 0.0) watchdog().disarm();
  }
  rep.seconds = ms_since(start) / 1000.0;
  return rep;
}

// ---- output ----------------------------------------------------------------------------------

namespace {
std::string cell(const StressResult& r) {
  if (!r.ok()) {
    std::string s = "**FAIL** ";
    for (const auto& f : r.failures) s += f + "; ";
    return s;
  }
  std::string s = "ok";
  if (r.error) s += fmt(" mae %.3f", r.error->mae);
  for (const auto& n : r.notes) s += "; " + n;
  return s;
}

void md_table(std::ostringstream& o, const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  Table t(header);
  for (const auto& r : rows) t.add(r);
  o << t.markdown();
}
}  // namespace

std::string assets_markdown(const StressReport& r, const std::string& command) {
  std::ostringstream o;
  o << "# Real assets (issue 22)\n\n";
  o << "Made by `" << command << "`: " << r.points << " files loaded, " << r.refused.size() << " refused, " << r.results.size()
    << " (file, check) runs, " << r.failures() << " invariant failures, " << fmt("%.0f", r.seconds) << " s.\n\n";
  o << "Every glTF file that loads, at 320x240 with its own camera and light (a floor and a light added when it has none), "
       "through every algorithm (app/stress_command.h): no NaN/Inf in visibility, radiance and depth; visibility and depth "
       "in [0, 1]; all buffers byte-identical at 1, 2 and 3 threads; CPU = GS extrusion (sv-*, accum, wedges); closed "
       "casters watertight; a time limit per (file, algorithm). z-pass against z-fail is reported, not failed: real files' "
       "near planes make it the depth-precision limit of issue 22. Each cell: ok and the main render's time, the notes, or "
       "the failures.\n\n";
  std::vector<std::string> algos, files;
  std::map<std::pair<std::string, std::string>, const StressResult*> at;
  for (const auto& x : r.results) {
    if (std::find(files.begin(), files.end(), x.label) == files.end()) files.push_back(x.label);
    if (x.algo != "coverage" && std::find(algos.begin(), algos.end(), x.algo) == algos.end()) algos.push_back(x.algo);
    at[{x.label, x.algo}] = &x;
  }
  std::vector<std::string> header = {"file", "coverage"};
  header.insert(header.end(), algos.begin(), algos.end());
  std::vector<std::vector<std::string>> rows;
  for (const auto& f : files) {
    std::vector<std::string> row = {"`" + f + "`"};
    for (const std::string& a : std::vector<std::string>{"coverage"}) {
      const auto it = at.find({f, a});
      row.push_back(it == at.end() ? "" : cell(*it->second));
    }
    for (const auto& a : algos) {
      const auto it = at.find({f, a});
      if (it == at.end()) {
        row.emplace_back();
        continue;
      }
      const StressResult& x = *it->second;
      std::string c = x.ok() ? fmt("ok %.0f ms", x.ms) : cell(x);
      if (x.ok())
        for (const auto& n : x.notes) c += "; " + n;
      row.push_back(c);
    }
    rows.push_back(row);
  }
  md_table(o, header, rows);
  if (!r.refused.empty()) {
    o << "\n## Refused by the loader\n\n";
    for (const auto& f : r.refused) o << "- " << f << "\n";
  }
  return o.str();
}

std::string stress_markdown(const StressReport& r, const std::string& command) {
  std::ostringstream o;
  o << "# Numerical stress (issue 9)\n\n";
  o << "Made by `" << command << "`: " << r.points << " matrix points, " << r.results.size() << " (point, check) runs, "
    << r.failures() << " invariant failures, " << fmt("%.0f", r.seconds) << " s.\n\n";
  o << "Invariants (app/stress_command.h): no NaN/Inf in visibility, radiance and depth; visibility and depth in [0, 1]; "
       "all buffers byte-identical at 1, 2 and 3 threads; CPU = GS extrusion (sv-*, accum, wedges); z-pass = z-fail "
       "stencil masks where the eye and its near rectangle are outside every volume; closed casters watertight "
       "(front - back stencil count 0) and fans covering once; the exact algorithms (sv-*) against the ray-traced "
       "point-light mask at the points with truth; a time limit per point.\n\n";
  // Per algorithm: where it holds (ok without notes), degrades (notes), fails.
  std::map<std::string, std::array<int, 3>> per;
  std::vector<std::string> order;
  for (const auto& x : r.results) {
    if (!per.count(x.algo)) order.push_back(x.algo);
    auto& c = per[x.algo];
    if (!x.ok()) ++c[2];
    else if (!x.notes.empty() && x.algo != "coverage") ++c[1];
    else ++c[0];
  }
  o << "## Summary per algorithm\n\n";
  std::vector<std::vector<std::string>> rows;
  for (const auto& a : order) rows.push_back({a, std::to_string(per[a][0]), std::to_string(per[a][1]), std::to_string(per[a][2])});
  md_table(o, {"algorithm", "holds", "degrades (noted)", "fails"}, rows);
  o << "\n## Where each algorithm holds and where it degrades\n\n"
       "- **sv-zpass / sv-zfail** (exact): hold on every point with closed or open casters, T-junctions, zero-area "
       "and needle triangles, edges pointing at the light, three triangles on an edge, every resolution and scale "
       "1e-3 .. 1e4. z-pass breaks, as the algorithm must, with the eye in a volume or the near plane through one "
       "(noted per point). Limits: the infinite projection's depth precision (table below: mask errors pass 1 % where "
       "the depth step at the scene, under OpenGL's convention 6e-8 z^2 / n, reached ~5 units; reversed Z makes it 6e-8 z), "
       "and (as for every algorithm) the float geometry itself. Scenes far from the origin (coordinates near 1e6, "
       "float spacing 1/16) hold exactly since shadows::prepare moves the origin to the scene (a floating origin; "
       "before it, 4 % of the pixels were wrong there); depth ties between a front cap and the surface it lies on "
       "resolve behind the surface (shaders::kFrontCapDepthScale: 1 - 2^-20 of the cap's reversed-Z depth).\n"
       "- **shadowmap / pcf**: acne is scale-invariant (the light frustum is fitted, depth normalized): ~2 % of lit "
       "pixels without bias at every scale 1e-3 .. 1e4 and elevation 3 .. 55 degrees, gone (<= 0.2 %) with the "
       "default offset (1.5, 64). The leak at scale 1e-3 (2.4 .. 7 %) is the ground truth's absolute offset "
       "(1e-4 units, ground_truth.h) at a scene 0.02 units tall, not the shadow map.\n"
       "- **pcss**: an approximation everywhere (penumbra mae 0.05 .. 0.13 against the area-light truth); its error "
       "grows past radius / caster distance ~0.3.\n"
       "- **wedges**: the single silhouette from the light centre (report fig. 3.10): on one box the penumbra mae "
       "stays under 1.2 % up to radius / distance 0.53, but the largest pixel error passes 5 % at radius / distance "
       "~0.27 (0.066) and reaches 17 % at 0.53.\n"
       "- **accum**: converges to the truth within its sample count (16 samples in the matrix, 64 in the table).\n"
       "- Every algorithm: no NaN / Inf, visibility in [0, 1], byte-identical at 1, 2, 3 threads, CPU = GS, at every point.\n";
  o << "\n## The matrix\n\nEach cell: `ok`, the mean absolute error against the truth where measured (point light for "
       "hard algorithms, the area light with 64 rays for pcss/accum/wedges), and notes on graceful degradation.\n\n";
  std::vector<std::string> header = {"axis", "point"};
  std::vector<std::string> cols;
  for (const auto& a : order) cols.push_back(a);
  for (const auto& a : cols) header.push_back(a);
  rows.clear();
  std::map<std::pair<std::string, std::string>, std::size_t> index;
  for (const auto& x : r.results) {
    const auto key = std::make_pair(x.axis, x.label);
    if (!index.count(key)) {
      index[key] = rows.size();
      std::vector<std::string> row(header.size());
      row[0] = x.axis;
      row[1] = x.label;
      rows.push_back(row);
    }
    auto& row = rows[index[key]];
    const auto it = std::find(cols.begin(), cols.end(), x.algo);
    row[2 + static_cast<std::size_t>(it - cols.begin())] = cell(x);
  }
  md_table(o, header, rows);
  for (const auto& t : r.studies) {
    o << "\n## " << t.title << "\n\n" << t.note << "\n\n";
    md_table(o, t.header, t.rows);
  }
  return o.str();
}

std::string stress_text(const StressReport& r) {
  std::ostringstream o;
  for (const auto& x : r.results)
    for (const auto& f : x.failures) o << "FAIL " << x.axis << ":" << x.label << " [" << x.algo << "] " << f << "\n";
  o << "penumbra stress: " << r.points << " points, " << r.results.size() << " runs, " << r.failures() << " failures, "
    << fmt("%.1f", r.seconds) << " s\n";
  return o.str();
}

std::string stress_json(const StressReport& r) {
  std::ostringstream o;
  for (const auto& x : r.results) {
    nlohmann::ordered_json j;
    j["axis"] = x.axis;
    j["point"] = x.label;
    j["algo"] = x.algo;
    j["ok"] = x.ok();
    j["ms"] = x.ms;
    j["zpass_valid"] = x.zpass_valid;
    j["failures"] = x.failures;
    j["notes"] = x.notes;
    if (x.error) {
      j["mae"] = x.error->mae;
      j["max_err"] = x.error->max_err;
      j["pixels"] = x.error->pixels;
    }
    if (x.penumbra_error) {
      j["penumbra_mae"] = x.penumbra_error->mae;
      j["penumbra_pixels"] = x.penumbra_error->pixels;
    }
    o << j.dump() << "\n";
  }
  nlohmann::ordered_json s;
  s["points"] = r.points;
  s["runs"] = r.results.size();
  s["failures"] = r.failures();
  s["seconds"] = r.seconds;
  o << s.dump() << "\n";
  return o.str();
}

}  // namespace penumbra::app
