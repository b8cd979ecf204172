// The frame skeleton and the one depth pre-pass.
#include "shadows/frame_skeleton.h"

#include <stdexcept>

#include "shaders/camera_depth.h"
#include "shaders/basic.h"
#include "shadows/shadow_volume.h"

namespace penumbra::shadows {

namespace {

// Depth only, by LitVS's transform (see depth_prepass).
struct SceneDepthVS {
  glm::mat4 model{1.0f};
  glm::mat4 view_projection{1.0f};
  shaders::PositionVaryings operator()(const shaders::MeshVertex& v) const {
    const glm::vec4 world = model * glm::vec4(v.position, 1.0f);
    return {view_projection * world};
  }
};

// The ambient term into target 2; target 1 = 0 (not yet known to be lit).
struct AmbientFS {
  glm::vec3 albedo{0.8f};
  glm::vec3 ambient{0.1f};
  template <int N>
  std::array<lanes::Vec4<N>, kMaxColorTargets> shade(const FragmentLanes<shaders::LitVaryings, N>&) const {
    return {lanes::Vec4<N>(glm::vec4(0.0f)), lanes::Vec4<N>(glm::vec4(0.0f)), lanes::Vec4<N>(glm::vec4(albedo * ambient, 1.0f)),
            lanes::Vec4<N>(glm::vec4(0.0f))};
  }
  FragmentOutput operator()(const shaders::LitVaryings&, const FragCoord&) const {
    FragmentOutput o;
    o.color[1] = glm::vec4(0.0f);
    o.color[2] = glm::vec4(albedo * ambient, 1.0f);
    return o;
  }
};

}  // namespace

void depth_prepass(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const CameraMatrices& cam, Prepass what) {
  DrawState st = shaders::camera_depth::camera_state();
  st.depth.test = true;
  st.raster.cull = CullMode::Back;
  if (what == Prepass::DepthOnly) {
    for (auto& m : st.color_mask) m = ColorMask::none();
    for (const auto& obj : s.objects) p.draw(fb, st, obj.view(), SceneDepthVS{obj.model, cam.view_projection}, shaders::DepthOnlyFS{});
    return;
  }
  for (const auto& obj : s.objects)
    p.draw(fb, st, obj.view(), shaders::LitVS{obj.model, cam.view_projection, obj.normal_matrix}, AmbientFS{obj.albedo, s.ambient});
}

FrameSkeleton::FrameSkeleton(Pipeline& p, Framebuffer& fb, const FrameOptions& o, PassTimes& t, unsigned needs,
                             const std::string& who, bool same_size)
    : p_(p), fb_(fb), o_(o), times_(t) {
  std::string missing;
  auto need = [&](unsigned bit, bool has, const char* what) {
    if ((needs & bit) && !has) missing += missing.empty() ? what : std::string(", ") + what;
  };
  need(kColor, fb.has_color(0), "the RGBA8 colour target 0");
  need(kVisibility, fb.has_color(1), "the R32F visibility target 1");
  need(kRadiance, fb.has_color(2), "the RGBA32F radiance target 2");
  need(kDepth, fb.has_depth(), "a depth buffer");
  need(kStencil, fb.has_stencil(), "a stencil buffer");
  if (!missing.empty()) throw std::invalid_argument(who + " needs " + missing + " (make_frame_buffer has them)");
  if (same_size && (fb.width() != o.width || fb.height() != o.height))
    throw std::invalid_argument(who + ": frame buffer is " + std::to_string(fb.width()) + "x" + std::to_string(fb.height()) +
                                " but the frame options say " + std::to_string(o.width) + "x" + std::to_string(o.height));
  begin_frame(fb, o);
}

CameraMatrices FrameSkeleton::camera(const scene::Camera& c, bool infinite_far) const {
  return infinite_far ? camera_matrices_infinite(c, o_.width, o_.height) : camera_matrices(c, o_.width, o_.height);
}

void FrameSkeleton::clear(unsigned targets) {
  if (targets & kColor) p_.clear_color(fb_, 0, o_.clear_color);
  if ((targets & kVisibility) && fb_.has_color(1)) p_.clear_color(fb_, 1, glm::vec4(1.0f));
  if (targets & kRadiance) p_.clear_color(fb_, 2, glm::vec4(0.0f));
  if (targets & kDepth) p_.clear_depth(fb_, shaders::camera_depth::kClear);
  if (targets & kStencil) p_.clear_stencil(fb_, 0);
}

}  // namespace penumbra::shadows
