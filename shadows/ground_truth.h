// Ray-traced ground truth for the visibility term: the visible fraction of an area light at
// each pixel's surface point, by Embree occlusion rays to stratified points of the emitter.
//
// Definition (SEED-NOTES.md, area_light.h): visibility(p) = fraction of the emitter, sampled
// uniformly by area, visible from p. The estimate is the unoccluded fraction of rays from p to
// sample_point(light, p, u_i), u_i = stratified_samples(samples, seed), optionally shifted by
// a per-pixel Cranley-Patterson rotation (default on: the error becomes noise that does not
// correlate between pixels; off: every pixel uses the very points accumulated hard shadows
// use, so their difference is only rasterization and bias).
//
// Noise. For N independent samples the standard error is sqrt(V(1-V)/N) <= 0.5/sqrt(N):
// 0.0156 at the default N = 1024. noise_sigma() returns that bound. The jittered grid (N
// square; Cranley-Patterson-rotated or not) never does worse than independent samples
// (stratified sampling with equal strata, for any visibility function) and far better across
// a penumbra: a straight occluder edge over a rect light is a straight line in u, which meets
// at most 2 sqrt(N) + 3 of the N (shifted) strata, so sigma <= sqrt(2 sqrt(N) + 3) / (2N) =
// 0.0040 at N = 1024. Measured over 400 rotations at straight edges, rect and disk lights,
// V = 0.5 .. 0.9: sigma = 0.0068 (N = 256), 0.0031 .. 0.0034 (N = 1024), 0.0011 (N = 4096).
// The errors the ground truth is there to measure are penumbra-sized (PCSS, wedges: 0.05 ..
// 0.5 in the penumbra), so 1024 samples (the report's own reference, 2.3.3) keep the noise
// over 3x under the smallest of them even at the worst-case bound and ~15x in practice; the
// threshold fraction frac_over_001 (error_metrics.h) is the one figure noise can still touch.
//
// Pixels. Each pixel traces its own camera ray (Embree, every object): from the pixel centre
// on the near plane, p_near = inverse(view_projection) * (2 (x + 1/2) / w - 1, 2 (y + 1/2) / h
// - 1, ndc_near_z, 1) in double, to the far plane (ndc_far_z), or without end where the far
// plane is at infinity (CameraMatrices names the projection's depth convention). No hit is
// background: visibility 1, surface flag 0. Camera rays see front faces only (counter-clockwise
// seen from the camera), as the frame's depth pre-pass culls back faces: where the near plane
// cuts a caster the ray sees what the rasterizer sees. The surface point p is the hit recomputed in double
// from its barycentrics and the triangle's float world vertices, so it lies on the triangle's
// plane whatever the rounding of Embree's t, u and v; n is the triangle's unit geometric normal
// turned to the camera. The truth does not read the rasterizer's depth buffer: a pixel's truth
// is that of the surface the pixel centre's ray sees (at a silhouette the rasterizer and the ray
// tracer may see different surfaces; penumbra_mask leaves those pixels out).
//
// Self-intersection. The shadow rays start at p + offset n, offset = 2^-21 max(max_i |p_i|,
// longest edge of the hit triangle), the origin rounded to floats away from the surface. That
// is the hit's own floating-point error bound: 8 float ulps of the magnitudes a float
// ray-triangle test works with (the vertices minus the origin, rounded to half an ulp, then
// products of them), so neither the hit triangle nor a neighbour through the same point can be
// met again by rounding. It depends on the hit only, not on the camera: about 1e-3 units at
// 1500 units from the origin, where the old offset from the depth buffer's steps (1e-4 max|p|
// + 4 depth steps; at a near plane of 0.05 13.7 units) leaked light past nearby occluders
// (issue 22). Rays also skip the triangle they start on (an Embree context filter): a ray
// leaving a plane cannot meet it again. Light leaking at contacts is bounded by the offset.
//
// Surfaces facing away from the light: a point sees an emitter point only strictly above its
// tangent plane on the side the camera sees; a ray to an emitter point on or below that plane
// counts as blocked by the surface itself. So a surface facing away from the whole light has
// visibility 0, as the shadow maps' light-facing rejection gives it (the volumes count it by
// their stencil, which open casters leave at 0 there: not yet one convention, issue 22). Shadow rays
// run over t in [0, 1 - 1e-5] of origin -> emitter point, so geometry behind the emitter is
// ignored.
//
// Occluders. Every object occludes by default, casters or not: a receiver is opaque too (a
// floor shadows what is under it, a wall between light and point blocks it whatever its
// casts_shadow says). TraceOptions::non_casters_occlude = false restricts occluders to the
// objects with casts_shadow, matching techniques that only render casters into their
// shadow data. Camera rays always see every object.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "pipeline/framebuffer.h"
#include "shadows/area_light.h"
#include "shadows/frame.h"

namespace penumbra::shadows {

inline constexpr int kDefaultGroundTruthSamples = 1024;

// 0.5 / sqrt(samples): the standard error bound of the visibility estimate (see above).
double noise_sigma(int samples);

struct TraceOptions {
  bool rotate_per_pixel = true;     // per-pixel Cranley-Patterson rotation of the sample set
  bool non_casters_occlude = true;  // false: only casts_shadow objects occlude
  int threads = 0;                  // rows in parallel; <= 0: std::thread::hardware_concurrency()
};

struct VisibilityImage {
  int width = 0, height = 0;
  std::vector<float> visibility;      // width*height, rows bottom-up like the framebuffer; 1 = lit
  std::vector<std::uint8_t> surface;  // 1: the camera ray hit a triangle, 0: background
  // 1: a surface point whose direct light from the emitter is not identically zero: some
  // emitter point lies strictly above the surface's tangent plane (n . (s - p) > 0 with the
  // camera-facing geometric normal) and, for a rect, p lies strictly on the emitting side.
  // Where no normal was found (see above) the flag is 1. Background: 0.
  std::vector<std::uint8_t> receives_light;
};

// The pixels error metrics count: surface pixels, and with exclude_unlit those that receive
// light (see VisibilityImage). One byte per pixel, 1 = counted.
std::vector<std::uint8_t> receiver_mask(const VisibilityImage& img, bool exclude_unlit = false);

// The penumbra region, where a soft shadow's accuracy is measured (a whole-image figure is
// diluted by lit floor): the receiving pixels (receiver_mask with exclude_unlit) whose truth is
// strictly between 0 and 1, away from geometric edges. Away from an edge: the pixel and its 8
// neighbours are surface pixels, and the window depth `depth` (img.width * img.height, the
// buffer the truth was traced from) is smooth across the pixel in x and in y:
//   |d[-1] - 2 d[0] + d[+1]| <= 0.25 (|d[+1] - d[0]| + |d[0] - d[-1]|) + 1e-6.
// Window depth is affine in the pixel coordinates on a plane, so a plane passes up to rounding;
// a silhouette, a contact crease or a depth jump fails, and a band of one pixel around each is
// left out (there the rasterizer and the ray tracer may see different surfaces).
std::vector<std::uint8_t> penumbra_mask(const VisibilityImage& img, const float* depth);

// One pixel of GroundTruth::visibility with every ray it traced: what `penumbra explain
// --truth` shows. trace_pixel runs the very computation of the image (the same point, offset,
// rotation and ray packets), so `visibility` is the image's value at that pixel to the last bit.
struct TruthRay {
  glm::vec2 u{0.0f};           // the (rotated) sample in [0, 1)^2 of the emitter's parameter square
  glm::vec3 target{0.0f};      // the emitter point it goes to
  bool lit = true;
  // An occluded ray's first hit (Embree's nearest-hit query along the same ray), the
  // PreparedScene object and its triangle; object -1 when that query found none.
  int object = -1;
  std::uint32_t triangle = 0;
};
struct PixelTruth {
  bool surface = false;          // false: the camera ray hit nothing (background): visibility 1, no rays
  glm::dvec3 point{0.0};         // the camera ray's hit, from its barycentrics in double
  int object = -1;               // the PreparedScene object and triangle the camera ray hit
  std::uint32_t triangle = 0;
  glm::vec3 origin{0.0f};        // the shadow rays' origin, moved off the surface
  glm::dvec3 offset_dir{0.0};    // the unit direction it moved along: the camera-facing geometric normal
  bool have_normal = false;      // the hit triangle has a normal (false only for a degenerate one: offset_dir points at the camera)
  double offset = 0.0;           // the rounding-bound offset (ground_truth.h's self-intersection rule)
  bool receives_light = false;
  glm::vec2 rotation{0.0f};      // the pixel's Cranley-Patterson offset (zero without rotate_per_pixel)
  int samples = 0, lit = 0;
  float visibility = 1.0f;       // lit / samples
  std::vector<TruthRay> rays;
};

class GroundTruth {
 public:
  // Builds the Embree scene (world-space triangles of every object, BVH build quality high,
  // robust traversal). Throws std::invalid_argument for out-of-range indices or non-finite
  // vertices (naming the object), std::runtime_error when Embree fails.
  explicit GroundTruth(const PreparedScene& scene);
  ~GroundTruth();
  GroundTruth(GroundTruth&&) noexcept;
  GroundTruth& operator=(GroundTruth&&) noexcept;
  GroundTruth(const GroundTruth&) = delete;
  GroundTruth& operator=(const GroundTruth&) = delete;

  // The visibility image of a width x height frame seen through `camera` (rows bottom-up like
  // the framebuffer). Throws std::invalid_argument for a negative size, samples outside
  // 1..kMaxSamples.
  VisibilityImage visibility(int width, int height, const CameraMatrices& camera, const AreaLight& light,
                             int samples = kDefaultGroundTruthSamples, std::uint32_t seed = 1,
                             const TraceOptions& options = {}) const;
  // The same at fb's size (its buffers are not read).
  VisibilityImage visibility(const Framebuffer& fb, const CameraMatrices& camera, const AreaLight& light,
                             int samples = kDefaultGroundTruthSamples, std::uint32_t seed = 1,
                             const TraceOptions& options = {}) const;

  // Pixel (x, y) of visibility(width, height, ...) with each ray (see PixelTruth). Throws
  // std::invalid_argument for a pixel outside the image and as visibility() does.
  PixelTruth trace_pixel(int width, int height, int x, int y, const CameraMatrices& camera, const AreaLight& light,
                         int samples = kDefaultGroundTruthSamples, std::uint32_t seed = 1,
                         const TraceOptions& options = {}) const;

  // Visibility at one world point p with surface normal `normal` (unit or zero; zero: no
  // offset along it, only for points in free space). The origin moves by 1e-4 max(1, max|p_i|)
  // along the normal. `rotation` is the Cranley-Patterson offset applied to every sample
  // (zero: the plain stratified set).
  float visibility_at(glm::vec3 p, glm::vec3 normal, const AreaLight& light, int samples = kDefaultGroundTruthSamples,
                      std::uint32_t seed = 1, glm::vec2 rotation = glm::vec2(0.0f),
                      bool non_casters_occlude = true) const;

  // Whether the ray origin + t direction, t in (0, tfar), hits a triangle: of a shadow caster
  // only, or of any object. tfar may be infinite (a ray to a directional light). One ray,
  // Embree's robust traversal, as every ray here.
  bool occluded(glm::vec3 origin, glm::vec3 direction, float tfar, bool casters_only = true) const;

  std::size_t triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace penumbra::shadows
