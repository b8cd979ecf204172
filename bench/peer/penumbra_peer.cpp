// penumbra_peer: penumbra's scene and shadow algorithms through OpenGL 3.3 core and GLSL on
// Mesa's llvmpipe (issue 8), so `penumbra bench --peer` can time both in one run. EGL's
// surfaceless platform (EGL_MESA_platform_surfaceless), a framebuffer object as the target,
// LP_NUM_THREADS set before EGL starts, glFinish closing every timed frame.
//
//   penumbra_peer --algo depth|shadowmap|pcf|pcss|sv-zfail --res WxH --threads N --frames F
//                 [--warmup W] [--scene NAME] [--out PATH.png] [--stencil PATH.png] [--sv-offset-units U]
//
// prints one JSON line {"algo","res","threads","frames","median_ms","min_ms","max_ms",...}.
// The settings are penumbra's defaults (app/render_algo.h): shadow map 2048^2 D32F with
// polygon offset (1.5, 64), 3x3 PCF, PCSS 6x6 blocker grid and 8x8 filter, z-fail two-sided
// wrapping stencil volumes extruded by a geometry shader with the infinite far plane. Every
// algorithm writes what penumbra's writes: RGBA8 image, R32F visibility, and for the volumes
// the RGBA32F radiance target resolved into the image.
#define GL_GLEXT_PROTOTYPES 1
#define EGL_EGLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/glcorearb.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstddef>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "bench/peer/peer_shaders.h"
#include "pipeline/image_io.h"
#include "scene/load.h"
#include "shadows/frame.h"
#include "shadows/light_space.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"

using namespace penumbra;
namespace glsl = penumbra::peer::glsl;

namespace {

[[noreturn]] void fail(const std::string& m) { throw std::runtime_error(m); }

struct Args {
  std::string algo;
  int width = 640, height = 480;
  int threads = 2;
  int frames = 20;
  int warmup = 3;
  std::string scene = "bunny";
  std::string out;
  std::string stencil;
  float sv_offset_units = 2.0f;
};

int parse_int(const std::string& opt, const std::string& v, int lo, int hi) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x < lo || x > hi)
    fail(opt + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + v + "'");
  return static_cast<int>(x);
}

Args parse(int argc, char** argv) {
  Args a;
  static const std::vector<std::string> algos = {"depth", "shadowmap", "pcf", "pcss", "sv-zfail"};
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    if (k == "--help" || k == "-h") {
      std::printf("usage: penumbra_peer --algo depth|shadowmap|pcf|pcss|sv-zfail [--res WxH] [--threads N] [--frames F]\n"
                  "                     [--warmup W] [--scene NAME] [--out PATH.png] [--stencil PATH.png]\n"
                  "                     [--sv-offset-units U]\n");
      std::exit(0);
    }
    if (i + 1 >= argc) fail(k + ": missing value (or unknown option)");
    const std::string v = argv[++i];
    if (k == "--algo") {
      if (std::find(algos.begin(), algos.end(), v) == algos.end())
        fail("--algo: '" + v + "' is not one of depth, shadowmap, pcf, pcss, sv-zfail");
      a.algo = v;
    } else if (k == "--res") {
      const auto x = v.find('x');
      if (x == std::string::npos) fail("--res: expected WxH, got '" + v + "'");
      a.width = parse_int("--res", v.substr(0, x), 1, 16384);
      a.height = parse_int("--res", v.substr(x + 1), 1, 16384);
    } else if (k == "--threads") {
      a.threads = parse_int(k, v, 1, 256);
    } else if (k == "--frames") {
      a.frames = parse_int(k, v, 1, 100000);
    } else if (k == "--warmup") {
      a.warmup = parse_int(k, v, 0, 100000);
    } else if (k == "--scene") {
      a.scene = v;
    } else if (k == "--out") {
      a.out = v;
    } else if (k == "--stencil") {
      a.stencil = v;
    } else if (k == "--sv-offset-units") {
      char* end = nullptr;
      a.sv_offset_units = std::strtof(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !std::isfinite(a.sv_offset_units) || std::abs(a.sv_offset_units) > 1e6f)
        fail("--sv-offset-units: expected a finite number, got '" + v + "'");
    } else {
      fail("unknown option '" + k + "'");
    }
  }
  if (a.algo.empty()) fail("--algo is required (depth, shadowmap, pcf, pcss, sv-zfail)");
  return a;
}

// --- EGL ---------------------------------------------------------------------------------

struct EglContext {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  ~EglContext() {
    if (display != EGL_NO_DISPLAY) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
      eglTerminate(display);
    }
  }
};

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

void init_egl(EglContext& e, int threads) {
  // llvmpipe reads these when the driver loads, i.e. at eglInitialize.
  setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
  setenv("GALLIUM_DRIVER", "llvmpipe", 1);
  setenv("LIBGL_ALWAYS_SOFTWARE", "1", 1);
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!has_extension(client, "EGL_MESA_platform_surfaceless"))
    fail("EGL: the client extension EGL_MESA_platform_surfaceless is missing (install Debian's libegl-mesa0)");
  e.display = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (e.display == EGL_NO_DISPLAY) fail("EGL: no surfaceless display");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(e.display, &major, &minor))
    fail("EGL: eglInitialize failed (0x" + std::to_string(eglGetError()) + "); is libgl1-mesa-dri installed?");
  const char* ext = eglQueryString(e.display, EGL_EXTENSIONS);
  if (!has_extension(ext, "EGL_KHR_surfaceless_context")) fail("EGL: EGL_KHR_surfaceless_context is missing");
  if (!has_extension(ext, "EGL_KHR_no_config_context")) fail("EGL: EGL_KHR_no_config_context is missing");
  if (!eglBindAPI(EGL_OPENGL_API)) fail("EGL: desktop OpenGL is not available");
  const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
                          EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  e.context = eglCreateContext(e.display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attrs);
  if (e.context == EGL_NO_CONTEXT) fail("EGL: cannot create an OpenGL 3.3 core context");
  if (!eglMakeCurrent(e.display, EGL_NO_SURFACE, EGL_NO_SURFACE, e.context)) fail("EGL: eglMakeCurrent failed");
}

// --- GL helpers --------------------------------------------------------------------------

void check_gl(const char* where) {
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%04x", err);
    fail(std::string("GL error ") + buf + " after " + where);
  }
}

GLuint compile(GLenum type, const char* src, const char* name) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    fail(std::string("GLSL: ") + name + " does not compile:\n" + log);
  }
  return s;
}

struct Program {
  GLuint id = 0;
  GLint loc(const char* n) const { return glGetUniformLocation(id, n); }
  void mat4(const char* n, const glm::mat4& m) const { glUniformMatrix4fv(loc(n), 1, GL_FALSE, glm::value_ptr(m)); }
  void mat3(const char* n, const glm::mat3& m) const { glUniformMatrix3fv(loc(n), 1, GL_FALSE, glm::value_ptr(m)); }
  void vec3(const char* n, const glm::vec3& v) const { glUniform3fv(loc(n), 1, glm::value_ptr(v)); }
  void vec4(const char* n, const glm::vec4& v) const { glUniform4fv(loc(n), 1, glm::value_ptr(v)); }
  void i1(const char* n, int v) const { glUniform1i(loc(n), v); }
  void f1(const char* n, float v) const { glUniform1f(loc(n), v); }
};

// `defines` go right after the #version line of the fragment stage.
Program link(const char* name, const char* vs, const char* fs, const char* gs = nullptr, const std::string& defines = "") {
  Program p;
  p.id = glCreateProgram();
  std::string fsrc = fs;
  if (!defines.empty()) fsrc.insert(fsrc.find('\n') + 1, defines);
  const GLuint v = compile(GL_VERTEX_SHADER, vs, name);
  const GLuint f = compile(GL_FRAGMENT_SHADER, fsrc.c_str(), name);
  glAttachShader(p.id, v);
  glAttachShader(p.id, f);
  GLuint g = 0;
  if (gs) {
    g = compile(GL_GEOMETRY_SHADER, gs, name);
    glAttachShader(p.id, g);
  }
  glLinkProgram(p.id);
  GLint ok = 0;
  glGetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(p.id, sizeof log, nullptr, log);
    fail(std::string("GLSL: ") + name + " does not link:\n" + log);
  }
  glDeleteShader(v);
  glDeleteShader(f);
  if (g) glDeleteShader(g);
  return p;
}

// One scene object on the GPU: interleaved MeshVertex (position, normal), triangle indices and
// the 6-index adjacency list.
struct GpuObject {
  GLuint vao = 0, vao_adj = 0, vbo = 0, ebo = 0, ebo_adj = 0;
  GLsizei count = 0, count_adj = 0;
};

GpuObject upload(const shadows::DrawableObject& o) {
  GpuObject g;
  glGenBuffers(1, &g.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(o.vertices.size() * sizeof(shaders::MeshVertex)), o.vertices.data(),
               GL_STATIC_DRAW);
  auto make_vao = [&](GLuint& vao, GLuint& ebo, const std::vector<std::uint32_t>& idx) {
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(shaders::MeshVertex), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(shaders::MeshVertex),
                          reinterpret_cast<const void*>(offsetof(shaders::MeshVertex, normal)));
    glGenBuffers(1, &ebo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(std::uint32_t)), idx.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
  };
  make_vao(g.vao, g.ebo, o.indices);
  g.count = static_cast<GLsizei>(o.indices.size());
  if (!o.adjacency.empty()) {
    make_vao(g.vao_adj, g.ebo_adj, o.adjacency);
    g.count_adj = static_cast<GLsizei>(o.adjacency.size());
  }
  check_gl("uploading the scene");
  return g;
}

GLuint make_texture(GLenum internal, GLenum format, GLenum type, int w, int h) {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexImage2D(GL_TEXTURE_2D, 0, static_cast<GLint>(internal), w, h, 0, format, type, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
  glBindTexture(GL_TEXTURE_2D, 0);
  return t;
}

void check_fbo(const char* name) {
  const GLenum s = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (s != GL_FRAMEBUFFER_COMPLETE) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%04x", s);
    fail(std::string("GL: framebuffer ") + name + " is incomplete (" + buf + ")");
  }
}

// --- The renderer ------------------------------------------------------------------------

class Peer {
 public:
  Peer(const Args& a, const scene::Scene& sc) : a_(a), ps_(shadows::prepare(sc)) {
    for (const auto& o : ps_.objects) objects_.push_back(upload(o));
    glGenVertexArrays(1, &empty_vao_);
    // The frame buffer: penumbra's make_frame_buffer (RGBA8, R32F, RGBA32F, D32F + S8).
    color_ = make_texture(GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE, a.width, a.height);
    visibility_ = make_texture(GL_R32F, GL_RED, GL_FLOAT, a.width, a.height);
    radiance_ = make_texture(GL_RGBA32F, GL_RGBA, GL_FLOAT, a.width, a.height);
    depth_ = make_texture(GL_DEPTH32F_STENCIL8, GL_DEPTH_STENCIL, GL_FLOAT_32_UNSIGNED_INT_24_8_REV, a.width, a.height);
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, visibility_, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, radiance_, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_TEXTURE_2D, depth_, 0);
    check_fbo("frame");
    // The resolve writes the image while sampling the radiance: its own FBO, no feedback loop.
    glGenFramebuffers(1, &resolve_fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color_, 0);
    check_fbo("resolve");

    if (a.algo == "shadowmap" || a.algo == "pcf" || a.algo == "pcss") init_shadow_map(sc);
    if (a.algo == "depth") depth_prog_ = link("depth", glsl::kDepthVS, glsl::kDepthFS);
    if (a.algo == "sv-zfail") {
      ambient_prog_ = link("ambient", glsl::kLitVS, glsl::kAmbientFS);
      volume_prog_ = link("volumes", glsl::kVolumeVS, glsl::kStencilFS, glsl::kVolumeGS);
      direct_prog_ = link("direct", glsl::kLitVS, glsl::kDirectFS);
      resolve_prog_ = link("resolve", glsl::kResolveVS, glsl::kResolveFS);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    check_gl("setting up");
  }

  void frame() {
    if (a_.algo == "depth") frame_depth();
    else if (a_.algo == "sv-zfail") frame_volumes();
    else frame_shadow_map();
    glFinish();
  }

  // The image as penumbra writes it: target 0 (for `depth`, the depth buffer as grey).
  // With `stencil`, the stencil buffer as penumbra's --stencil draws it (green 0, red non-zero).
  void write(const std::string& path, bool stencil = false) {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(a_.width) * static_cast<std::size_t>(a_.height) * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (a_.algo == "depth" && !stencil) {
      std::vector<float> d(static_cast<std::size_t>(a_.width) * static_cast<std::size_t>(a_.height));
      glReadPixels(0, 0, a_.width, a_.height, GL_DEPTH_COMPONENT, GL_FLOAT, d.data());
      for (std::size_t i = 0; i < d.size(); ++i) {
        const auto g = static_cast<std::uint8_t>(std::lround(255.0f * std::clamp((1.0f - d[i]) * 20.0f, 0.0f, 1.0f)));
        rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = g;
        rgba[4 * i + 3] = 255;
      }
    } else if (stencil) {
      std::vector<std::uint8_t> st(static_cast<std::size_t>(a_.width) * static_cast<std::size_t>(a_.height));
      glReadPixels(0, 0, a_.width, a_.height, GL_STENCIL_INDEX, GL_UNSIGNED_BYTE, st.data());
      for (std::size_t i = 0; i < st.size(); ++i) {
        rgba[4 * i] = st[i] == 0 ? 0 : 220;
        rgba[4 * i + 1] = st[i] == 0 ? 200 : 0;
        rgba[4 * i + 2] = 0;
        rgba[4 * i + 3] = 255;
      }
    } else {
      glReadBuffer(GL_COLOR_ATTACHMENT0);
      glReadPixels(0, 0, a_.width, a_.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    }
    check_gl("reading the image");
    write_png(path, rgba.data(), a_.width, a_.height);  // rows bottom-up, as GL returns them
  }

 private:
  void init_shadow_map(const scene::Scene& sc) {
    const scene::Bounds casters = shadows::caster_bounds(ps_);
    if (a_.algo != "pcss" && shadows::ShadowMapTechnique::needs_cube(ps_.light, casters))
      fail("scene '" + a_.scene + "': its light needs a cube shadow map, which the peer does not implement");
    light_ = shadows::fit_light_view(ps_.light, casters);
    map_ = make_texture(GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT, map_res_, map_res_);
    glGenFramebuffers(1, &map_fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, map_fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, map_, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    check_fbo("shadow map");
    // shaders::shadow_sampler: clamp to border, border depth 1 (no occluder), compare LEQUAL.
    const float border[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    const GLint filters[3] = {GL_NEAREST, GL_LINEAR, GL_NEAREST};
    for (int i = 0; i < 3; ++i) {
      glGenSamplers(1, &samplers_[static_cast<std::size_t>(i)]);
      const GLuint s = samplers_[static_cast<std::size_t>(i)];
      glSamplerParameteri(s, GL_TEXTURE_MIN_FILTER, filters[i]);
      glSamplerParameteri(s, GL_TEXTURE_MAG_FILTER, filters[i]);
      glSamplerParameteri(s, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
      glSamplerParameteri(s, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
      glSamplerParameterfv(s, GL_TEXTURE_BORDER_COLOR, border);
      glSamplerParameteri(s, GL_TEXTURE_COMPARE_MODE, i < 2 ? GL_COMPARE_REF_TO_TEXTURE : GL_NONE);
      glSamplerParameteri(s, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    }
    caster_prog_ = link("caster", glsl::kDepthVS, glsl::kDepthFS);
    // penumbra's defaults (app/render_algo.h): 3x3 PCF, 6x6 blocker grid, 8x8 filter grid.
    const int filter = a_.algo == "shadowmap" ? 0 : a_.algo == "pcf" ? 1 : 2;
    receiver_prog_ = link("receiver", glsl::kReceiverVS, glsl::kReceiverFS, nullptr,
                          "#define FILTER " + std::to_string(filter) + "\n#define PCF_N 3\n#define BLOCKER_GRID 6\n#define FILTER_GRID 8\n");
    const Program& r = receiver_prog_;
    glUseProgram(r.id);
    r.i1("u_nearest", 0);
    r.i1("u_linear", 1);
    r.i1("u_raw", 2);
    r.vec3("u_light_position", ps_.light.position);
    r.vec3("u_light_color", ps_.light.color * ps_.light.intensity);
    r.vec3("u_ambient", ps_.ambient);
    r.i1("u_perspective", light_.perspective ? 1 : 0);
    r.f1("u_near", light_.near);
    r.f1("u_far", light_.far);
    r.f1("u_extent", light_.extent);
    // As app/render_algo.cpp: the emitter's width.
    r.f1("u_light_size", sc.light.shape == scene::LightShape::Sphere ? 2.0f * sc.light.radius
                                                                      : std::max(sc.light.size.x, sc.light.size.y));
    glUseProgram(0);
  }

  void frame_depth() {
    const shadows::CameraMatrices cam = shadows::camera_matrices(ps_.camera, a_.width, a_.height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, a_.width, a_.height);
    glDrawBuffer(GL_NONE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glClearBufferfv(GL_DEPTH, 0, std::array<float, 1>{1.0f}.data());
    glUseProgram(depth_prog_.id);
    for (std::size_t i = 0; i < ps_.objects.size(); ++i) {
      depth_prog_.mat4("u_mvp", cam.view_projection * ps_.objects[i].model);
      glBindVertexArray(objects_[i].vao);
      glDrawElements(GL_TRIANGLES, objects_[i].count, GL_UNSIGNED_INT, nullptr);
    }
  }

  void frame_shadow_map() {
    // Pass "shadow_map": casters only, no culling, polygon offset (shadows/shadow_map.cpp).
    light_ = shadows::fit_light_view(ps_.light, shadows::caster_bounds(ps_));
    glBindFramebuffer(GL_FRAMEBUFFER, map_fbo_);
    glViewport(0, 0, map_res_, map_res_);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.5f, 64.0f);
    glClearBufferfv(GL_DEPTH, 0, std::array<float, 1>{1.0f}.data());
    glUseProgram(caster_prog_.id);
    for (std::size_t i = 0; i < ps_.objects.size(); ++i) {
      if (!ps_.objects[i].casts_shadow) continue;
      caster_prog_.mat4("u_mvp", light_.view_projection * ps_.objects[i].model);
      glBindVertexArray(objects_[i].vao);
      glDrawElements(GL_TRIANGLES, objects_[i].count, GL_UNSIGNED_INT, nullptr);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);

    // Pass "lit": receivers against the map.
    const shadows::CameraMatrices cam = shadows::camera_matrices(ps_.camera, a_.width, a_.height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, a_.width, a_.height);
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, bufs);
    clear_frame(false);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    for (GLuint u = 0; u < 3; ++u) {
      glActiveTexture(GL_TEXTURE0 + u);
      glBindTexture(GL_TEXTURE_2D, map_);
      glBindSampler(u, samplers_[u]);
    }
    const Program& r = receiver_prog_;
    glUseProgram(r.id);
    r.mat4("u_view_projection", cam.view_projection);
    r.mat4("u_light_view_projection", light_.view_projection);
    r.mat4("u_light_view", light_.view);
    for (std::size_t i = 0; i < ps_.objects.size(); ++i) {
      const auto& o = ps_.objects[i];
      r.mat4("u_model", o.model);
      r.mat3("u_normal_matrix", o.normal_matrix);
      r.vec3("u_albedo", o.albedo);
      glBindVertexArray(objects_[i].vao);
      glDrawElements(GL_TRIANGLES, objects_[i].count, GL_UNSIGNED_INT, nullptr);
    }
    for (GLuint u = 0; u < 3; ++u) {
      glActiveTexture(GL_TEXTURE0 + u);
      glBindTexture(GL_TEXTURE_2D, 0);
      glBindSampler(u, 0);
    }
  }

  void clear_frame(bool radiance) {
    const shadows::FrameOptions fo;
    glDepthMask(GL_TRUE);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glClearBufferfv(GL_COLOR, 0, glm::value_ptr(fo.clear_color));
    glClearBufferfv(GL_COLOR, 1, std::array<float, 4>{1.0f, 1.0f, 1.0f, 1.0f}.data());
    if (radiance) glClearBufferfv(GL_COLOR, 2, std::array<float, 4>{0.0f, 0.0f, 0.0f, 0.0f}.data());
    glClearBufferfv(GL_DEPTH, 0, std::array<float, 1>{1.0f}.data());   // the stencil: cleared by the volume pass
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
  }

  void draw_lit(const Program& p, const shadows::CameraMatrices& cam) {
    p.mat4("u_view_projection", cam.view_projection);
    for (std::size_t i = 0; i < ps_.objects.size(); ++i) {
      const auto& o = ps_.objects[i];
      p.mat4("u_model", o.model);
      p.mat3("u_normal_matrix", o.normal_matrix);
      p.vec3("u_albedo", o.albedo);
      glBindVertexArray(objects_[i].vao);
      glDrawElements(GL_TRIANGLES, objects_[i].count, GL_UNSIGNED_INT, nullptr);
    }
  }

  void frame_volumes() {
    // shadows/shadow_volume.cpp with z-fail, GS extrusion, the infinite far plane, one light.
    const shadows::CameraMatrices cam = shadows::camera_matrices_infinite(ps_.camera, a_.width, a_.height);
    const glm::vec4 lh = shadows::homogeneous_light(ps_.light);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, a_.width, a_.height);
    const GLenum bufs[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, bufs);
    clear_frame(true);
    // Pass "depth_prepass": depth and the ambient radiance.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glUseProgram(ambient_prog_.id);
    ambient_prog_.vec3("u_ambient", ps_.ambient);
    draw_lit(ambient_prog_, cam);

    // Pass "volumes": two-sided wrapping counts where the depth test fails (Carmack's reverse).
    glClearBufferiv(GL_STENCIL, 0, std::array<GLint, 1>{0}.data());
    glDepthMask(GL_FALSE);
    glDepthFunc(GL_LESS);
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glDisable(GL_CULL_FACE);
    glEnable(GL_STENCIL_TEST);
    glStencilFunc(GL_ALWAYS, 0, 0xff);
    glStencilMask(0xff);
    glStencilOpSeparate(GL_BACK, GL_KEEP, GL_INCR_WRAP, GL_KEEP);
    glStencilOpSeparate(GL_FRONT, GL_KEEP, GL_DECR_WRAP, GL_KEEP);
    // llvmpipe transforms geometry-shader output to the window in another code path than
    // vertex-shader output, so the front caps' depths are not bit-equal to the pre-pass's
    // (measured: +1 counts on patches of lit bunny surface, `invariant` does not help). A
    // push of a few float ulps of depth behind the surface restores the z-fail rule that a
    // cap lying on the surface is behind it; it moves the side quads by the same ulps.
    // Units 0 / 1 / 2 / 4 / 16 left 1534 / 71 / 34 / 59 / 167 stencil pixels of 307200
    // different from penumbra's on the bunny (--sv-offset-units; 2 by default).
    if (a_.sv_offset_units != 0.0f) {
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(0.0f, a_.sv_offset_units);
    }
    glUseProgram(volume_prog_.id);
    volume_prog_.mat4("u_view_projection", cam.view_projection);
    volume_prog_.vec4("u_light", lh);
    volume_prog_.i1("u_caps", 1);
    for (std::size_t i = 0; i < ps_.objects.size(); ++i) {
      const auto& o = ps_.objects[i];
      if (!o.casts_shadow || objects_[i].count_adj == 0) continue;
      volume_prog_.mat4("u_model", o.model);
      glBindVertexArray(objects_[i].vao_adj);
      glDrawElements(GL_TRIANGLES_ADJACENCY, objects_[i].count_adj, GL_UNSIGNED_INT, nullptr);
    }

    glDisable(GL_POLYGON_OFFSET_FILL);

    // Pass "lit": the direct term added where the count is 0.
    glStencilFunc(GL_EQUAL, 0, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    glDepthFunc(GL_LEQUAL);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glColorMaski(0, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glColorMaski(1, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glColorMaski(2, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glEnablei(GL_BLEND, 2);
    glBlendFunci(2, GL_ONE, GL_ONE);
    glUseProgram(direct_prog_.id);
    direct_prog_.vec3("u_light_position", ps_.light.position);
    direct_prog_.vec4("u_light_h", lh);
    direct_prog_.vec3("u_light_color", ps_.light.color * ps_.light.intensity);
    draw_lit(direct_prog_, cam);
    glDisablei(GL_BLEND, 2);
    glDisable(GL_STENCIL_TEST);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDepthMask(GL_TRUE);

    // resolve_display: radiance -> image where geometry was drawn.
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, radiance_);
    glUseProgram(resolve_prog_.id);
    resolve_prog_.i1("u_radiance", 0);
    glBindVertexArray(empty_vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindTexture(GL_TEXTURE_2D, 0);
  }

  Args a_;
  shadows::PreparedScene ps_;
  std::vector<GpuObject> objects_;
  GLuint empty_vao_ = 0;
  GLuint color_ = 0, visibility_ = 0, radiance_ = 0, depth_ = 0, fbo_ = 0, resolve_fbo_ = 0;
  // Shadow map.
  static constexpr int map_res_ = 2048;
  shadows::LightView light_;
  GLuint map_ = 0, map_fbo_ = 0;
  std::array<GLuint, 3> samplers_{};
  Program caster_prog_, receiver_prog_, depth_prog_, ambient_prog_, volume_prog_, direct_prog_, resolve_prog_;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) o += c;
  }
  return o + "\"";
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args a = parse(argc, argv);
    const scene::Scene sc = scene::load_scene(a.scene);
    EglContext egl;
    init_egl(egl, a.threads);
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string rend = renderer ? renderer : "?";
    if (rend.find("llvmpipe") == std::string::npos)
      std::fprintf(stderr, "penumbra_peer: warning: the GL renderer is '%s', not llvmpipe\n", rend.c_str());
    Peer peer(a, sc);
    for (int i = 0; i < a.warmup; ++i) peer.frame();   // shader JIT, allocations
    check_gl("the warm-up frames");
    std::vector<double> ms;
    ms.reserve(static_cast<std::size_t>(a.frames));
    for (int i = 0; i < a.frames; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      peer.frame();
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    check_gl("the timed frames");
    if (!a.out.empty()) peer.write(a.out);
    if (!a.stencil.empty()) peer.write(a.stencil, true);
    std::printf("{\"algo\":%s,\"res\":\"%dx%d\",\"threads\":%d,\"frames\":%d,\"median_ms\":%.4f,\"min_ms\":%.4f,\"max_ms\":%.4f,"
                "\"scene\":%s,\"renderer\":%s}\n",
                json_string(a.algo).c_str(), a.width, a.height, a.threads, a.frames, median(ms),
                *std::min_element(ms.begin(), ms.end()), *std::max_element(ms.begin(), ms.end()), json_string(a.scene).c_str(),
                json_string(rend).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "penumbra_peer: error: %s\n", e.what());
    return 1;
  }
}
