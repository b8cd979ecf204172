// The camera's depth convention, the same for every camera pass of every technique (issue 22):
// reversed Z with a float depth buffer and glClipControl's GL_ZERO_TO_ONE depth mode.
//
// The projection maps the near plane to window depth 1 and infinity (or a finite far plane)
// to 0 (shadows/frame.cpp camera_matrices, shadows/shadow_volume.cpp camera_matrices_infinite),
// and the clip volume is 0 <= z <= w, so window depth is z / w with no "+ 1" to round away the
// small depths of far points: a point at distance d has depth near / d (infinite far plane)
// with float's relative precision, about d 2^-24 in distance, at any d. Under OpenGL's
// default convention the step at d was d^2 / near 2^-24: at near = 0.05 and d = 1500, 3.4 units,
// and volume faces within a step of a receiver were ordered wrongly (2CylinderEngine,
// bench/RESULTS.md). Points at infinity (w = 0, the volumes' back caps) get depth 0 exactly,
// inside the clip volume without the epsilon the old infinite projection needed.
//
// Nearer is larger: the depth pre-pass keeps the largest depth (Greater), the lit passes
// re-draw the surface the pre-pass kept (GEqual), z-fail counts where Greater fails, a clear
// is 0 (nothing drawn: infinity), and a polygon offset that moves a primitive away from the
// camera is negative. Light-space depth (shadow maps) keeps OpenGL's convention: its near
// plane is fitted to the casters, not tiny.
#pragma once

#include "pipeline/state.h"

namespace penumbra::shaders::camera_depth {

inline constexpr ClipDepth kClip = ClipDepth::ZeroToOne;
// The window depth of nothing drawn (clear value) and of points at infinity.
inline constexpr float kClear = 0.0f;
// Passes when the incoming fragment is nearer than the stored depth.
inline constexpr CompareFunc kNearer = CompareFunc::Greater;
// Passes when the incoming fragment is as near or nearer: the lit passes over the pre-pass.
inline constexpr CompareFunc kNearerOrEqual = CompareFunc::GEqual;
// Passes where kNearer fails: as far or farther (z-fail counting, "behind the surface").
inline constexpr CompareFunc kFartherOrEqual = CompareFunc::LEqual;
// The sign of a polygon offset (units or factor) that moves a primitive away from the camera.
inline constexpr float kAway = -1.0f;

// Whether a stored window depth is a surface (something was drawn): depth > 0. NaN is not.
inline bool is_surface(float d) { return d > kClear; }

// The normalized device z of window depth d (glDepthRange(0, 1)): d itself under ZeroToOne.
inline float ndc_z(float d) { return d; }

// A draw state for a camera pass: the convention's clip mode and the nearer-wins depth test.
inline DrawState camera_state() {
  DrawState st;
  st.viewport.clip_depth = kClip;
  st.depth.func = kNearer;
  return st;
}

// A viewport of the whole w x h framebuffer in the convention (for to_window outside a draw).
inline Viewport camera_viewport(int w, int h) {
  Viewport vp;
  vp.width = w;
  vp.height = h;
  vp.clip_depth = kClip;
  return vp;
}

}  // namespace penumbra::shaders::camera_depth
