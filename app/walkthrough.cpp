// `penumbra walkthrough` (app/walkthrough.h).
#include "app/walkthrough.h"
#include "shaders/camera_depth.h"

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/cli_common.h"
#include "app/explain_command.h"
#include "app/pass_dump.h"
#include "app/plot.h"
#include "app/render_algo.h"
#include "pipeline/image_io.h"
#include "pipeline/raster.h"
#include "scene/load.h"
#include "shadows/explain.h"
#include "shadows/frame.h"
#include "shadows/technique.h"

namespace penumbra::app {

namespace {

namespace fs = std::filesystem;
using shadows::float_text;
using shadows::vec_text;

constexpr const char* kScene = "bunny";
constexpr const char* kAlgo = "sv-zfail";

// Every draw into the frame of one object's triangle: its vertices after the vertex stage, what
// the geometry stage and clipping made of it, under the pass it ran in. Attached like PixelWatch
// (a record of every draw, no pixel); the frame's bytes do not change.
class TriangleWatch final : public DrawObserver, public shadows::PassObserver {
 public:
  struct Draw {
    std::string pass;
    int index = 0;
    DrawInfo info;
    DrawState state;
    bool adjacency = false;                      // the caster's triangles with adjacency (else the receiver mesh)
    std::vector<RecordedVertex> vertices;        // the triangle's vertices after the vertex stage (ascending id)
    std::vector<RecordedPrimitive> geometry;     // after the geometry stage (GS draws)
    std::vector<RecordedPrimitive> clipped;      // after clipping
  };

  TriangleWatch(Pipeline& p, const Framebuffer& frame, const shadows::PreparedScene& s, int object, std::uint32_t triangle)
      : p_(p), frame_(frame), scene_(s), object_(object), triangle_(triangle) {
    p_.set_record(&record_);
    p_.set_observer(this);
  }
  ~TriangleWatch() override {
    p_.set_record(nullptr);
    p_.set_observer(nullptr);
  }
  TriangleWatch(const TriangleWatch&) = delete;
  TriangleWatch& operator=(const TriangleWatch&) = delete;

  void after_draw(const Framebuffer& fb, const DrawState& st, const DrawInfo& d, const DrawStats&) override {
    const int index = draws_++;
    if (&fb != &frame_) return;
    const shadows::DrawableObject& o = scene_.objects[static_cast<std::size_t>(object_)];
    const bool receiver = d.vertices == o.vertices.data() && d.topology != Topology::TrianglesAdjacency && d.index_count == o.indices.size();
    const bool adjacency = d.vertices == o.caster_vertices().data() && d.topology == Topology::TrianglesAdjacency;
    if (!receiver && !adjacency) return;
    Draw w;
    w.index = index;
    w.info = d;
    w.state = st;
    w.adjacency = adjacency;
    std::set<std::uint32_t> ids;
    for (int k = 0; k < (adjacency ? 6 : 3); ++k)
      ids.insert(adjacency ? o.adjacency[6 * triangle_ + static_cast<std::uint32_t>(k)] : o.indices[3 * triangle_ + static_cast<std::uint32_t>(k)]);
    for (const RecordedVertex& v : record_.post_vertex)
      if (ids.count(v.vertex_id)) w.vertices.push_back(v);
    for (const RecordedPrimitive& pr : record_.post_geometry)
      if (pr.primitive_id == triangle_) w.geometry.push_back(pr);
    for (const RecordedPrimitive& pr : record_.post_clip)
      if (pr.primitive_id == triangle_) w.clipped.push_back(pr);
    pending_.push_back(std::move(w));
  }
  void after_pass(const std::string& pass, const Framebuffer&) override {
    for (Draw& d : pending_) {
      d.pass = pass;
      done_.push_back(std::move(d));
    }
    pending_.clear();
  }
  const std::vector<Draw>& draws() const { return done_; }

 private:
  Pipeline& p_;
  const Framebuffer& frame_;
  const shadows::PreparedScene& scene_;
  int object_;
  std::uint32_t triangle_;
  DrawRecord record_;
  int draws_ = 0;
  std::vector<Draw> pending_, done_;
};

struct Frame {
  Framebuffer fb;
  std::vector<float> visibility;
};

Frame render(const scene::Scene& sc, const shadows::PreparedScene& ps, const std::string& algo, const WalkthroughOptions& o,
             shadows::PassObserver* observer = nullptr, Pipeline* pipeline = nullptr) {
  Frame f{shadows::make_frame_buffer(o.width, o.height), {}};
  Pipeline own(PipelineOptions{.threads = o.threads});
  Pipeline& p = pipeline ? *pipeline : own;
  AlgoArgs a;
  a.algo = algo;
  shadows::FrameOptions fo;
  fo.width = o.width;
  fo.height = o.height;
  fo.observer = observer;
  shadows::PassTimes t;
  FrameStats st;
  TechniqueState state;
  render_algorithm(p, f.fb, ps, sc, a, fo, t, st, state);
  const auto& v = f.fb.color(1).floats();
  f.visibility.assign(v.begin(), v.end());
  return f;
}

std::string window_text(const glm::vec4& clip, const Viewport& vp) {
  const WindowVertex w = to_window(clip, vp);
  std::ostringstream s;
  s << "(" << float_text(static_cast<float>(w.x)) << ", " << float_text(static_cast<float>(w.y)) << ", " << float_text(w.z) << ")";
  return s.str();
}

std::string kind_text(PrimitiveKind k) {
  return k == PrimitiveKind::Triangle ? "triangle" : k == PrimitiveKind::Line ? "line" : "point";
}

// A fenced block of text.
std::string block(const std::string& text) { return "```text\n" + text + (text.empty() || text.back() == '\n' ? "" : "\n") + "```\n"; }

// Markdown table cells must not hold a bar.
std::string cell(std::string s) {
  for (char& c : s)
    if (c == '|') c = '/';
  return s;
}

// The frame dimmed, the pixels each primitive of `tris` covers tinted (front faces cyan, back
// faces orange, the lit pass's own triangle yellow), with the primitives' edges to draw over it.
struct Tinted {
  std::array<glm::vec4, 3> clip;
  RasterState raster;
  bool own = false;   // the triangle itself (not its volume)
};
struct TintedFrame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;                  // rows bottom-up
  std::vector<std::array<glm::vec2, 2>> edges;     // window coordinates
};
TintedFrame tint(const Framebuffer& fb, const std::vector<Tinted>& tris) {
  TintedFrame out;
  const int w = out.width = fb.width(), h = out.height = fb.height();
  out.rgba = to_rgba8(fb.color(0));
  std::vector<float> r(static_cast<std::size_t>(w) * h), g(r.size()), b(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    r[i] = 0.35f * out.rgba[4 * i] / 255.0f;
    g[i] = 0.35f * out.rgba[4 * i + 1] / 255.0f;
    b[i] = 0.35f * out.rgba[4 * i + 2] / 255.0f;
  }
  const Viewport vp = shaders::camera_depth::camera_viewport(w, h);
  for (const Tinted& t : tris) {
    for (const RasterFragment& f : rasterize_triangle(t.clip, vp, t.raster)) {
      const std::size_t i = static_cast<std::size_t>(f.y) * w + f.x;
      const glm::vec3 c = t.own ? glm::vec3(0.5f, 0.45f, 0.0f) : f.front_facing ? glm::vec3(0.0f, 0.3f, 0.36f) : glm::vec3(0.4f, 0.18f, 0.0f);
      r[i] = std::min(1.0f, r[i] + c.x);
      g[i] = std::min(1.0f, g[i] + c.y);
      b[i] = std::min(1.0f, b[i] + c.z);
    }
    for (int k = 0; k < 3; ++k) {
      const WindowVertex p0 = to_window(t.clip[static_cast<std::size_t>(k)], vp), p1 = to_window(t.clip[static_cast<std::size_t>((k + 1) % 3)], vp);
      out.edges.push_back({glm::vec2(static_cast<float>(p0.x), static_cast<float>(p0.y)), glm::vec2(static_cast<float>(p1.x), static_cast<float>(p1.y))});
    }
  }
  for (std::size_t i = 0; i < r.size(); ++i) {
    out.rgba[4 * i] = static_cast<std::uint8_t>(std::lround(r[i] * 255.0f));
    out.rgba[4 * i + 1] = static_cast<std::uint8_t>(std::lround(g[i] * 255.0f));
    out.rgba[4 * i + 2] = static_cast<std::uint8_t>(std::lround(b[i] * 255.0f));
  }
  return out;
}

// A red square ring, the rectangle [x0, x1] x [y0, y1] of picture p (rows bottom-up).
void ring(Rgba8Picture& p, int x0, int y0, int x1, int y1) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      if (x != x0 && x != x1 && y != y0 && y != y1) continue;
      if (x < 0 || y < 0 || x >= p.width || y >= p.height) continue;
      std::uint8_t* o = &p.rgba[(static_cast<std::size_t>(y) * p.width + x) * 4];
      o[0] = 255;
      o[1] = 40;
      o[2] = 40;
    }
}

// The whole frame, edges drawn one pixel wide, the pixel ringed.
Rgba8Picture whole(const TintedFrame& f, glm::ivec2 px) {
  const float white[4] = {0.85f, 0.85f, 0.85f, 1.0f};
  Rgba8Picture p = lines_over(f.rgba, f.width, f.height, f.edges, white, 1.0f);
  ring(p, px.x - 2, px.y - 2, px.x + 2, px.y + 2);
  return p;
}

// The region [x0, x0 + cw) x [y0, y0 + ch) magnified `s` times (each pixel an s x s square, a
// dark line between pixels), the edges drawn at the magnified positions, pixel px ringed.
Rgba8Picture zoom(const TintedFrame& f, int x0, int y0, int cw, int ch, int s, glm::ivec2 px) {
  const int w = cw * s, h = ch * s;
  std::vector<std::uint8_t> z(static_cast<std::size_t>(w) * h * 4, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int fx = std::clamp(x0 + x / s, 0, f.width - 1), fy = std::clamp(y0 + y / s, 0, f.height - 1);
      const std::uint8_t* in = &f.rgba[(static_cast<std::size_t>(fy) * f.width + fx) * 4];
      std::uint8_t* o = &z[(static_cast<std::size_t>(y) * w + x) * 4];
      const bool grid = x % s == 0 || y % s == 0;
      for (int c = 0; c < 3; ++c) o[c] = grid ? static_cast<std::uint8_t>(in[c] / 2) : in[c];
      o[3] = 255;
    }
  std::vector<std::array<glm::vec2, 2>> edges;
  for (const auto& e : f.edges)
    edges.push_back({(e[0] - glm::vec2(x0, y0)) * static_cast<float>(s), (e[1] - glm::vec2(x0, y0)) * static_cast<float>(s)});
  const float white[4] = {0.9f, 0.9f, 0.9f, 1.0f};
  Rgba8Picture p = lines_over(z, w, h, edges, white, 1.0f);
  for (int k = 1; k <= 2; ++k) ring(p, (px.x - x0) * s - k, (px.y - y0) * s - k, (px.x - x0 + 1) * s + k - 1, (px.y - y0 + 1) * s + k - 1);
  return p;
}

}  // namespace

std::vector<std::string> write_walkthrough(const WalkthroughOptions& o) {
  const scene::Scene sc = scene::load_scene(kScene, scene::SceneOptions{});
  const shadows::PreparedScene ps = shadows::prepare(sc);
  const fs::path dir = fs::path(o.out), pics = dir / "walkthrough";
  std::error_code ec;
  fs::remove_all(pics, ec);
  fs::create_directories(pics / "passes", ec);
  if (ec) throw std::runtime_error("walkthrough: cannot create '" + (pics / "passes").string() + "': " + ec.message());
  std::vector<std::string> files;
  const int W = o.width, H = o.height;

  // The pixel: on the floor (the lowest third of the image), in the hard shadow of the volumes
  // and halfway into the wedges' penumbra, the first in scan order (rows from the bottom).
  const Frame volumes = render(sc, ps, kAlgo, o);
  const Frame wedges = render(sc, ps, "wedges", o);
  glm::ivec2 px{-1};
  for (int y = 2; y < H / 3 && px.x < 0; ++y)
    for (int x = 2; x < W - 2 && px.x < 0; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      if (volumes.visibility[i] == 0.0f && wedges.visibility[i] > 0.25f && wedges.visibility[i] < 0.75f) px = {x, y};
    }
  if (px.x < 0) throw std::runtime_error("walkthrough: no floor pixel in the volumes' shadow and the wedges' penumbra");

  ExplainOptions eo;
  eo.algo.algo = kAlgo;
  eo.width = W;
  eo.height = H;
  eo.threads = o.threads;
  eo.pixel = px;
  eo.truth = true;
  const ExplainResult first = explain_pixel(sc, eo);
  // The triangle: the caster triangle whose volume face first changed the pixel's stencil.
  const shadows::StencilStep* step = nullptr;
  const std::vector<shadows::StencilStep> steps = shadows::stencil_steps(shadows::draws_of(first.history, "volumes"));
  for (const auto& s : steps)
    if (s.delta != 0 && s.draw->source == shadows::DrawSource::Adjacency) {
      step = &s;
      break;
    }
  if (!step) throw std::runtime_error("walkthrough: no geometry-shader volume face changed the pixel's stencil");
  const int object = step->draw->object;
  const std::uint32_t prim = step->fragment->primitive_id;
  const long mesh_triangle = step->draw->source_triangle(prim, ps);
  eo.primitive = prim;
  eo.object = object;
  const ExplainResult r = explain_pixel(sc, eo);
  const shadows::AdjacencyPrimitive& a = *r.primitive;
  const shadows::DrawableObject& obj = ps.objects[static_cast<std::size_t>(object)];

  // The triangle through every draw of the frame.
  std::vector<TriangleWatch::Draw> tdraws;
  {
    Pipeline p(PipelineOptions{.threads = o.threads});
    Framebuffer probe = shadows::make_frame_buffer(W, H);
    AlgoArgs args;
    args.algo = kAlgo;
    shadows::FrameOptions fo;
    fo.width = W;
    fo.height = H;
    TriangleWatch watch(p, probe, ps, object, static_cast<std::uint32_t>(mesh_triangle));
    fo.observer = &watch;
    shadows::PassTimes t;
    FrameStats st;
    TechniqueState state;
    render_algorithm(p, probe, ps, sc, args, fo, t, st, state);
    tdraws = watch.draws();
  }

  // Every pass's pictures (render --dump-passes).
  std::vector<PassPicture> pass_pictures;
  {
    Pipeline p(PipelineOptions{.threads = o.threads});
    Framebuffer fb = shadows::make_frame_buffer(W, H);
    PassDump dump((pics / "passes").string(), fb, plot::kDefaultFont);
    dump.attach(p, ps);
    AlgoArgs args;
    args.algo = kAlgo;
    shadows::FrameOptions fo;
    fo.width = W;
    fo.height = H;
    fo.observer = &dump;
    shadows::PassTimes t;
    FrameStats st;
    TechniqueState state;
    render_algorithm(p, fb, ps, sc, args, fo, t, st, state);
    const std::vector<std::string> written = dump.finish(fb, *shadows::find_technique(kAlgo), std::string("scene ") + kScene + ", " + std::to_string(W) + "x" + std::to_string(H));
    files.insert(files.end(), written.begin(), written.end());
    pass_pictures = dump.pictures();
    for (const auto& w : dump.warnings()) throw std::runtime_error("walkthrough: " + w);
  }

  // The triangle and its volume over the frame.
  std::vector<Tinted> tinted;
  for (const auto& d : tdraws) {
    if (d.pass != "lit" && d.pass != "volumes") continue;
    for (const RecordedPrimitive& pr : d.clipped) {
      if (pr.kind != PrimitiveKind::Triangle || pr.vertices.size() != 3) continue;
      RasterState rs = d.state.raster;
      rs.scissor_test = false;
      tinted.push_back({{pr.vertices[0].position, pr.vertices[1].position, pr.vertices[2].position}, rs, !d.adjacency});
    }
  }
  const TintedFrame tinted_frame = tint(volumes.fb, tinted);
  const Rgba8Picture tp = whole(tinted_frame, px);
  const std::string triangle_png = (pics / "triangle.png").string();
  write_png(triangle_png, tp.rgba.data(), tp.width, tp.height);
  files.push_back(triangle_png);
  // The magnified region: the triangle's own window bounds and the pixel, with a margin.
  glm::vec2 lo(static_cast<float>(px.x), static_cast<float>(px.y)), hi = lo;
  for (const auto& d : tdraws)
    if (d.pass == "lit")
      for (const RecordedPrimitive& pr : d.clipped)
        for (const auto& v : pr.vertices) {
          const WindowVertex wv = to_window(v.position, shaders::camera_depth::camera_viewport(W, H));
          lo = glm::min(lo, glm::vec2(static_cast<float>(wv.x), static_cast<float>(wv.y)));
          hi = glm::max(hi, glm::vec2(static_cast<float>(wv.x), static_cast<float>(wv.y)));
        }
  constexpr int kZoomW = 48, kZoomH = 36, kZoom = 6;
  const int zx = std::clamp(static_cast<int>((lo.x + hi.x) / 2.0f) - kZoomW / 2, 0, W - kZoomW);
  const int zy = std::clamp(static_cast<int>((lo.y + hi.y) / 2.0f) - kZoomH / 2, 0, H - kZoomH);
  const Rgba8Picture zp = zoom(tinted_frame, zx, zy, kZoomW, kZoomH, kZoom, px);
  const std::string zoom_png = (pics / "triangle_zoom.png").string();
  write_png(zoom_png, zp.rgba.data(), zp.width, zp.height);
  files.push_back(zoom_png);

  const shadows::TechniqueInfo* info = shadows::find_technique(kAlgo);
  const Viewport vp = shaders::camera_depth::camera_viewport(W, H);
  std::ostringstream md;
  md << "# Walkthrough: one triangle and one pixel through the pipeline\n\n"
     << "<!-- Generated by `penumbra walkthrough --out docs` from this tree's own output; CI regenerates it and fails when this copy is stale. Do not edit. -->\n\n"
     << "The built-in `" << kScene << "` scene at " << W << "x" << H << ", drawn with `" << kAlgo << "`: " << info->summary << "\n\n"
     << "We follow **triangle " << mesh_triangle << " of object " << object << "** (the bunny, a shadow caster) through every stage, "
     << "and **pixel " << px.x << "," << px.y << "** on the floor (0,0 is the bottom-left pixel) through every pass. "
     << "The pixel is the first floor pixel, in scan order from the bottom row, that the volumes put in shadow and the soft "
     << "penumbra wedges put halfway into a penumbra; the triangle is the caster triangle whose shadow-volume face was the first "
     << "to change that pixel's stencil count. Every number below is what the pipeline computed; the commands that show the "
     << "same for any pixel, triangle or scene are `penumbra explain` and `penumbra render --dump-passes`.\n\n"
     << "![The triangle (yellow where the lit pass drew it), its shadow volume's faces (cyan front, orange back) and the pixel (red ring)](walkthrough/triangle.png)\n\n"
     << "*The frame dimmed; the triangle's own pixels in the lit pass yellow (none where it faces away from the camera), its shadow volume's "
     << "faces after clipping cyan (front-facing) and orange (back-facing) with their edges, the followed pixel ringed in red.*\n\n"
     << "![The same, magnified](walkthrough/triangle_zoom.png)\n\n"
     << "*Pixels " << zx << " to " << zx + kZoomW - 1 << " by " << zy << " to " << zy + kZoomH - 1 << " magnified " << kZoom
     << " times, one square per pixel: a pixel is tinted when its centre lies inside the triangle (the top-left rule decides "
        "centres on an edge). The red square is pixel " << px.x << "," << px.y << ".*\n\n";

  // 1. Input.
  md << "## 1. Input: the vertex buffer and the index buffer with adjacency\n\n"
     << "A caster is drawn twice from the same vertex buffer: as a list of triangles (`GL_TRIANGLES`) for the camera, and as "
     << "triangles with adjacency (`GL_TRIANGLES_ADJACENCY`, six indices per triangle: each corner followed by the far vertex of "
     << "the neighbour across the next edge) for the volumes. Triangle " << mesh_triangle << ":\n\n"
     << "| slot | index | object-space position | normal |\n|---|---|---|---|\n";
  static const char* const kSlots[6] = {"v0", "a01", "v1", "a12", "v2", "a20"};
  for (int k = 0; k < 6; ++k) {
    const std::uint32_t id = a.indices[static_cast<std::size_t>(k)];
    const shaders::MeshVertex& v = obj.caster_vertices()[id];
    md << "| " << kSlots[k] << " | " << id << " | " << vec_text(glm::vec4(v.position, 1.0f)) << " | "
       << (k % 2 == 0 ? vec_text(glm::vec4(v.normal, 0.0f)) : std::string("(adjacent vertex)")) << " |\n";
  }
  md << "\n";

  // 2. The vertex stage.
  md << "## 2. Vertex stage\n\n"
     << "Each draw runs its vertex shader once per distinct vertex it references (the post-vertex record), giving the clip-space "
     << "position; the viewport transform then gives window coordinates (x, y in pixels, depth in [0, 1]).\n\n"
     << "| pass | draw | vertex | clip position | window (x, y, depth) |\n|---|---|---|---|---|\n";
  for (const auto& d : tdraws)
    for (const RecordedVertex& v : d.vertices) {
      const bool corner = d.adjacency ? (v.vertex_id == a.indices[0] || v.vertex_id == a.indices[2] || v.vertex_id == a.indices[4]) : true;
      md << "| " << d.pass << " | " << d.index << (d.adjacency ? " (adjacency)" : "") << " | " << v.vertex_id << (corner ? "" : " (adjacent)")
         << " | " << vec_text(v.position) << " | " << (v.position.w > 0.0f ? window_text(v.position, vp) : std::string("behind the eye")) << " |\n";
    }
  md << "\n";

  // 3. Primitive assembly and the geometry stage.
  md << "## 3. Primitive assembly with adjacency, and the geometry shader's silhouette test\n\n"
     << "The volumes pass assembles the six vertices into one `TrianglesAdjacency` primitive (id " << prim << ") and hands it to the "
     << "geometry shader, which asks whether the triangle faces the light and, per edge, whether the neighbour does (report 2.3, 4.4):\n\n";
  static const char* const kEdges[3] = {"v0-v1", "v1-v2", "v2-v0"};
  md << "- facing the light: " << float_text(a.facing) << (a.facing > 0.0f ? " (faces it)" : " (faces away)") << "\n";
  int silhouettes = 0;
  for (int e = 0; e < 3; ++e) {
    const bool s = a.silhouette[static_cast<std::size_t>(e)];
    silhouettes += s ? 1 : 0;
    md << "- edge " << kEdges[e] << ": the neighbour's facing " << float_text(a.neighbour_facing[static_cast<std::size_t>(e)])
       << (s ? ": **a silhouette edge**, extruded into a quad" : ": not a silhouette edge") << "\n";
  }
  md << "\n";
  for (const auto& em : r.history.emitted) {
    md << "In pass `" << em.pass << "`, draw " << em.draw << ", it emitted " << em.primitives.size()
       << " primitives (EmitVertex / EndPrimitive). z-fail closes the volume: the triangle itself as the front cap (its depth "
          "pushed back: its clip z scaled by 1 - 2^-20, so that it never lies in front of the lit surface; the camera's depth is "
          "reversed Z, nearer is larger: compare its z with the vertex stage's), the triangle pushed to infinity (w = 0, clip "
          "z = 0: depth 0) as the back cap, and two triangles per silhouette edge, from the edge to the edge at infinity:\n\n"
       << "| # | kind | clip-space vertices |\n|---|---|---|\n";
    for (std::size_t i = 0; i < em.primitives.size(); ++i) {
      const RecordedPrimitive& pr = em.primitives[i];
      md << "| " << i << " | " << kind_text(pr.kind) << " | ";
      for (std::size_t k = 0; k < pr.vertices.size(); ++k) md << (k ? ", " : "") << vec_text(pr.vertices[k].position);
      md << " |\n";
    }
    md << "\n";
  }

  // 4. Clipping and rasterization.
  md << "## 4. Clipping and rasterization\n\n"
     << "Clipping cuts each primitive against the view volume (points at infinity, w = 0, meet the clip minimum and the near "
        "plane; the far plane is infinite here). The rasterizer then snaps the vertices to 1/256 pixel and covers the pixel "
        "centres inside all three edges (the top-left rule). Each triangle that came out of clipping, with the pixels it covers "
        "(the pipeline's `rasterize_triangle`, under the draw's own cull state):\n\n"
     << "| pass | draw | primitive after clipping | window vertices | pixels covered | covers pixel " << px.x << "," << px.y << " |\n|---|---|---|---|---|---|\n";
  int row = 0;
  for (const auto& d : tdraws)
    for (const RecordedPrimitive& pr : d.clipped) {
      if (pr.kind != PrimitiveKind::Triangle || pr.vertices.size() != 3) continue;
      const std::array<glm::vec4, 3> clip = {pr.vertices[0].position, pr.vertices[1].position, pr.vertices[2].position};
      RasterState rs = d.state.raster;
      rs.scissor_test = false;
      const std::vector<RasterFragment> frags = rasterize_triangle(clip, vp, rs);
      const bool hits = std::any_of(frags.begin(), frags.end(), [&](const RasterFragment& f) { return f.x == px.x && f.y == px.y; });
      md << "| " << d.pass << " | " << d.index << " | " << row++ << " | ";
      for (int k = 0; k < 3; ++k) md << (k ? ", " : "") << window_text(clip[static_cast<std::size_t>(k)], vp);
      md << " | " << frags.size();
      if (frags.empty()) {
        RasterState none = rs;
        none.cull = CullMode::None;
        md << (rasterize_triangle(clip, vp, none).empty() ? " (no pixel centre inside)" : " (culled: it faces away)");
      } else {
        md << (frags.front().front_facing ? ", front-facing" : ", back-facing");
      }
      md << " | " << (hits ? "**yes**" : "no") << " |\n";
    }
  md << "\n";
  for (const auto& d : tdraws)
    if (d.clipped.empty())
      md << "In pass `" << d.pass << "` (draw " << d.index << ") nothing of the triangle survived clipping and setup.\n\n";

  // 5. The pixel through every pass.
  md << "## 5. Pixel " << px.x << "," << px.y << " through every pass\n\n"
     << "`penumbra explain --scene " << kScene << " --algo " << kAlgo << " --res " << W << "x" << H << " --pixel " << px.x << "," << px.y
     << " --truth` prints the pixel's history: every draw that reached it, each fragment's depth and stencil tests with the "
        "stencil before and after, what was blended and written, then the technique's own account, which adds up to the value "
        "in the visibility buffer, and the ray-traced truth's rays:\n\n";
  ExplainOptions shown = eo;
  shown.primitive.reset();
  ExplainResult plain = first;
  md << block(explain_text(plain, shown)) << "\n";

  md << "### What each pass wrote\n\n"
     << "The pictures `penumbra render --dump-passes` makes after each pass (the contact sheet: [walkthrough/passes/index.html](walkthrough/passes/index.html)):\n\n";
  std::map<std::string, std::string> what, report;
  for (const auto& p : info->passes) {
    what[p.name] = p.what;
    report[p.name] = p.report;
  }
  std::string last_pass;
  for (const PassPicture& p : pass_pictures) {
    if (p.pass != last_pass) {
      md << "#### Pass `" << p.pass << "`";
      if (what.count(p.pass)) md << ": " << what[p.pass] << (report[p.pass].empty() ? "" : " (report " + report[p.pass] + ")");
      md << "\n\n";
      last_pass = p.pass;
    }
    md << "![" << cell(p.pass + ": " + p.buffer) << "](walkthrough/passes/" << p.file << ")\n\n*" << p.caption << "*\n\n";
  }

  // 6. Every technique at the pixel.
  md << "## 6. Every technique at this pixel\n\n"
     << "Each technique's own account at pixel " << px.x << "," << px.y << " (`penumbra explain --algo A`), with default knobs: "
        "its numbers, and its last line, which names the visibility its buffer holds. A hard shadow sees the light as a point; "
        "PCF filters the hard edge; PCSS, accumulation and the wedges estimate the fraction of the area light the point sees, "
        "which the ray-traced truth counts with its rays.\n\n"
     << "| technique | visibility | the account's numbers | its last line |\n|---|---|---|---|\n";
  for (const auto& t : shadows::techniques()) {
    if (t.name == "none") continue;
    ExplainOptions to = eo;
    to.algo = AlgoArgs{};
    to.algo.algo = t.name;
    to.truth = false;
    to.primitive.reset();
    const ExplainResult tr = explain_pixel(sc, to);
    std::string numbers;
    for (const auto& [k, v] : tr.account.values) numbers += (numbers.empty() ? "" : ", ") + k + " " + float_text(static_cast<float>(v));
    md << "| `" << t.name << "` | " << float_text(tr.visibility) << " | " << cell(numbers) << " | "
       << cell(tr.account.lines.empty() ? std::string() : tr.account.lines.back()) << " |\n";
  }
  if (first.truth)
    md << "| ray-traced truth | " << float_text(first.truth->visibility) << " | lit " << first.truth->lit << ", samples "
       << first.truth->samples << " | " << first.truth->lit << " of " << first.truth->samples << " rays to the light unblocked |\n";
  md << "\n";

  const std::string md_path = (dir / "walkthrough.md").string();
  write_text(md_path, md.str());
  files.push_back(md_path);
  return files;
}

}  // namespace penumbra::app
