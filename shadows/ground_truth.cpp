// Embree scene of a PreparedScene and the per-pixel occlusion estimate of area-light
// visibility (definitions, noise and epsilon in ground_truth.h).
#include "shadows/ground_truth.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

#include <embree3/rtcore.h>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

namespace penumbra::shadows {

namespace {

// Geometry masks: bit 0 every object (camera rays, and shadow rays when receivers occlude),
// bit 1 the shadow casters.
constexpr unsigned kMaskAll = 1u, kMaskCasters = 2u;
constexpr float kShadowTFar = 1.0f - 1e-5f;
constexpr double kRelativeEpsilon = 1e-4;
constexpr int kPacket = 16;

// The Embree scene and, per Embree geometry, the world-space triangles it was built from (the
// hits' points are recomputed from them in double) and the PreparedScene object.
struct GroundTruthScene {
  RTCScene scene = nullptr;
  struct Geometry {
    std::vector<glm::vec3> world;
    std::vector<std::uint32_t> indices;
    int object = -1;
  };
  std::vector<Geometry> geoms;   // by Embree geometry id
};

double max_abs(glm::dvec3 p) { return std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z), 1.0}); }

void error_callback(void* user, RTCError code, const char* message) {
  auto* log = static_cast<std::string*>(user);
  if (log->empty()) *log = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
}

// The intersection context of a shadow ray packet that leaves a surface: Embree calls
// `skip_origin_triangle` for every candidate hit (RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION) and
// it rejects the triangle the rays start on. A ray that leaves a plane cannot meet that plane
// again, but Embree's float test of a ray starting a few ulps off the triangle may (ground_truth.h).
struct ShadowContext {
  RTCIntersectContext ctx;
  unsigned geom = RTC_INVALID_GEOMETRY_ID, prim = RTC_INVALID_GEOMETRY_ID;
};

void skip_origin_triangle(const RTCFilterFunctionNArguments* a) {
  const auto* c = reinterpret_cast<const ShadowContext*>(a->context);
  for (unsigned i = 0; i < a->N; ++i)
    if (a->valid[i] == -1 && RTCHitN_geomID(a->hit, a->N, i) == c->geom && RTCHitN_primID(a->hit, a->N, i) == c->prim)
      a->valid[i] = 0;
}

void init_shadow_context(ShadowContext& c, unsigned geom, unsigned prim) {
  rtcInitIntersectContext(&c.ctx);
  c.ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  c.ctx.filter = geom == RTC_INVALID_GEOMETRY_ID ? nullptr : skip_origin_triangle;
  c.geom = geom;
  c.prim = prim;
}

// The intersection context of a camera ray: `skip_back_faces` rejects every triangle that
// does not face the ray (counter-clockwise normal cross(v1 - v0, v2 - v0) . dir >= 0), as the
// frame's depth pre-pass culls back faces (shadows/frame_skeleton.cpp), so the ray sees what
// the rasterizer sees where the near plane cuts a caster or the eye is inside one.
struct CameraContext {
  RTCIntersectContext ctx;
  const GroundTruthScene* g = nullptr;
};

void skip_back_faces(const RTCFilterFunctionNArguments* a) {
  const auto* c = reinterpret_cast<const CameraContext*>(a->context);
  for (unsigned i = 0; i < a->N; ++i) {
    if (a->valid[i] != -1) continue;
    const unsigned geom = RTCHitN_geomID(a->hit, a->N, i), prim = RTCHitN_primID(a->hit, a->N, i);
    if (geom >= c->g->geoms.size()) continue;
    const GroundTruthScene::Geometry& geo = c->g->geoms[geom];
    const std::uint32_t* t = geo.indices.data() + 3 * static_cast<std::size_t>(prim);
    const glm::dvec3 v0(geo.world[t[0]]), v1(geo.world[t[1]]), v2(geo.world[t[2]]);
    const glm::dvec3 d(RTCRayN_dir_x(a->ray, a->N, i), RTCRayN_dir_y(a->ray, a->N, i), RTCRayN_dir_z(a->ray, a->N, i));
    if (!(glm::dot(glm::cross(v1 - v0, v2 - v0), d) < 0.0)) a->valid[i] = 0;
  }
}

// Where a pixel's shadow rays start and which triangle they leave (none for a free point).
struct RayStart {
  glm::vec3 origin{0.0f};
  unsigned geom = RTC_INVALID_GEOMETRY_ID, prim = RTC_INVALID_GEOMETRY_ID;
  // The side of the surface the rays may leave by (zero: any): an emitter point not strictly
  // above the tangent plane on this side is blocked by the surface itself.
  glm::dvec3 normal{0.0};
  glm::dvec3 point{0.0};
  // Whether a ray to `target` leaves by that side (always, without a side).
  bool above(const glm::vec3& target) const {
    return normal == glm::dvec3(0.0) || glm::dot(normal, glm::dvec3(target) - point) > 0.0;
  }
};

// Rays from one origin to `n` emitter points; returns how many are unoccluded. With `lit`,
// lit[i] says whether ray i was (the same packets either way).
int count_unoccluded(RTCScene scene, const RayStart& start, const EmitterFrame& frame, const glm::vec2* u, int n,
                     glm::vec2 rotation, bool rotate, unsigned mask, std::uint8_t* lit_flags = nullptr) {
  ShadowContext sc;
  init_shadow_context(sc, start.geom, start.prim);
  RTCRay16 r;
  alignas(64) int valid[kPacket];
  bool above[kPacket];
  int lit = 0;
  const glm::vec3 origin = start.origin;
  for (int base = 0; base < n; base += kPacket) {
    const int m = std::min(kPacket, n - base);
    for (int k = 0; k < kPacket; ++k) {
      glm::vec3 d(0.0f, 1.0f, 0.0f);
      above[k] = k < m;
      if (k < m) {
        const glm::vec2 uk = rotate ? cranley_patterson(u[base + k], rotation) : u[base + k];
        const glm::vec3 target = frame.point(uk);
        d = target - origin;
        above[k] = start.above(target);
      }
      valid[k] = above[k] ? -1 : 0;
      r.org_x[k] = origin.x;
      r.org_y[k] = origin.y;
      r.org_z[k] = origin.z;
      r.tnear[k] = 0.0f;
      r.dir_x[k] = d.x;
      r.dir_y[k] = d.y;
      r.dir_z[k] = d.z;
      r.time[k] = 0.0f;
      r.tfar[k] = kShadowTFar;
      r.mask[k] = mask;
      r.id[k] = static_cast<unsigned>(k);
      r.flags[k] = 0;
    }
    rtcOccluded16(valid, scene, &sc.ctx, &r);
    for (int k = 0; k < m; ++k) {
      const bool l = above[k] && r.tfar[k] >= 0.0f;  // occluded rays get tfar = -inf
      lit += l ? 1 : 0;
      if (lit_flags) lit_flags[base + k] = l ? 1 : 0;
    }
  }
  return lit;
}

// Whether some emitter point lies strictly above the tangent plane (p, n) and, for a rect,
// p lies strictly on the emitting side.
bool receives_light(const AreaLight& light, glm::vec3 p, glm::vec3 n) {
  if (light.shape == LightShape::Rect) {
    if (!(glm::dot(p - light.centre, light.normal) > 0.0f)) return false;
    const glm::vec3 a = 0.5f * light.size.x * light.tangent, b = 0.5f * light.size.y * light.bitangent();
    const float c = glm::dot(n, light.centre - p);
    const float spread = std::fabs(glm::dot(n, a)) + std::fabs(glm::dot(n, b));  // the best corner
    return c + spread > 0.0f;
  }
  const glm::vec3 cp = light.centre - p;
  const float len = glm::length(cp);
  if (!(len > 0.0f)) return true;
  const float nw = glm::dot(n, cp) / len;
  return glm::dot(n, cp) + light.radius * std::sqrt(std::max(0.0f, 1.0f - nw * nw)) > 0.0f;
}

// Pixel (x, y)'s camera ray, its hit and where the shadow rays start (ground_truth.h: pixels
// and self-intersection).
struct PixelOrigin {
  bool surface = false;
  glm::dvec3 p{0.0};
  glm::vec3 pf{0.0f};
  RayStart start;
  glm::dvec3 offset_dir{0.0};
  bool have_normal = false, receives = false;
  double offset = 0.0;
  glm::vec2 rotation{0.0f};
  int object = -1;
};

// Rounds each component of the double point o to a float no nearer the plane through p with
// unit normal n than o (a component is moved one float along n's sign where rounding went
// back), so the float origin keeps at least o's distance from the plane.
glm::vec3 round_away(const glm::dvec3& o, const glm::dvec3& n) {
  glm::vec3 r(o);
  for (int i = 0; i < 3; ++i) {
    if (n[i] > 0.0 && static_cast<double>(r[i]) < o[i]) r[i] = std::nextafter(r[i], std::numeric_limits<float>::infinity());
    if (n[i] < 0.0 && static_cast<double>(r[i]) > o[i]) r[i] = std::nextafter(r[i], -std::numeric_limits<float>::infinity());
  }
  return r;
}

PixelOrigin pixel_origin(const GroundTruthScene& g, int width, int height, int x, int y, const glm::dmat4& inv,
                         const CameraMatrices& camera, const AreaLight& light, std::uint32_t seed,
                         const TraceOptions& options) {
  PixelOrigin po;
  const double nx = 2.0 * (x + 0.5) / width - 1.0, ny = 2.0 * (y + 0.5) / height - 1.0;
  const auto unproject = [&](double z) { return inv * glm::dvec4(nx, ny, z, 1.0); };
  // The camera ray: from the pixel centre on the near plane to the far plane, or, where the
  // far plane is at infinity (its unprojection has w <= 0), towards the point halfway between
  // the two planes in normalized device z, without end.
  const glm::dvec4 hn = unproject(camera.ndc_near_z), hf = unproject(camera.ndc_far_z);
  if (!(hn.w > 0.0)) return po;
  const glm::dvec3 a = glm::dvec3(hn) / hn.w;
  glm::dvec3 dir;
  float tfar = 1.0f;
  if (hf.w > 0.0 && std::isfinite(hf.x / hf.w) && std::isfinite(hf.y / hf.w) && std::isfinite(hf.z / hf.w)) {
    dir = glm::dvec3(hf) / hf.w - a;
  } else {
    const glm::dvec4 hm = unproject(0.5 * (static_cast<double>(camera.ndc_near_z) + camera.ndc_far_z));
    if (!(hm.w > 0.0)) return po;
    dir = glm::dvec3(hm) / hm.w - a;
    tfar = std::numeric_limits<float>::infinity();
  }
  if (!std::isfinite(a.x) || !std::isfinite(a.y) || !std::isfinite(a.z) || !std::isfinite(glm::length(dir)) ||
      !(glm::length(dir) > 0.0))
    return po;
  CameraContext cc;
  rtcInitIntersectContext(&cc.ctx);
  cc.ctx.filter = skip_back_faces;
  cc.g = &g;
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(a.x);
  rh.ray.org_y = static_cast<float>(a.y);
  rh.ray.org_z = static_cast<float>(a.z);
  rh.ray.tnear = 0.0f;
  rh.ray.dir_x = static_cast<float>(dir.x);
  rh.ray.dir_y = static_cast<float>(dir.y);
  rh.ray.dir_z = static_cast<float>(dir.z);
  rh.ray.time = 0.0f;
  rh.ray.tfar = tfar;
  rh.ray.mask = kMaskAll;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(g.scene, &cc.ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID || rh.hit.geomID >= g.geoms.size()) return po;  // background
  const GroundTruthScene::Geometry& geo = g.geoms[rh.hit.geomID];
  const std::uint32_t* t = geo.indices.data() + 3 * static_cast<std::size_t>(rh.hit.primID);
  const glm::dvec3 v0(geo.world[t[0]]), v1(geo.world[t[1]]), v2(geo.world[t[2]]);
  // The hit from its barycentrics, in double: any affine combination of the float vertices
  // lies on their plane to double rounding, whatever the error of Embree's u and v.
  const double bu = rh.hit.u, bv = rh.hit.v;
  const glm::dvec3 p = v0 + bu * (v1 - v0) + bv * (v2 - v0);
  glm::dvec3 n = glm::cross(v1 - v0, v2 - v0);
  const double nl = glm::length(n);
  const double dl = glm::length(dir);
  const bool have_normal = nl > 0.0 && std::isfinite(nl);
  if (have_normal) {
    n /= nl;
    if (glm::dot(n, dir) > 0.0) n = -n;  // the side the camera sees (the front: skip_back_faces)
  } else {
    n = -dir / dl;
  }
  // The offset (ground_truth.h): the float error bound of a ray-triangle test at this point,
  // 8 float ulps (2^-21) of the larger of the point's largest coordinate and the triangle's
  // longest edge; the float origin is then rounded away from the surface (round_away).
  const double longest = std::max({glm::length(v1 - v0), glm::length(v2 - v1), glm::length(v0 - v2)});
  const double offset = 0x1p-21 * std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z), longest});
  po.surface = true;
  po.p = p;
  po.pf = glm::vec3(p);
  po.offset = offset;
  po.offset_dir = n;
  po.have_normal = have_normal;
  po.object = geo.object;
  po.start.origin = round_away(p + offset * n, n);
  po.start.geom = rh.hit.geomID;
  po.start.prim = rh.hit.primID;
  po.start.normal = have_normal ? n : glm::dvec3(0.0);
  po.start.point = p;
  po.rotation = options.rotate_per_pixel
                    ? cranley_patterson_offset(seed, static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))
                    : glm::vec2(0.0f);
  po.receives = !have_normal || receives_light(light, po.pf, glm::vec3(n));
  return po;
}

}  // namespace

double noise_sigma(int samples) { return samples > 0 ? 0.5 / std::sqrt(static_cast<double>(samples)) : 0.5; }

std::vector<std::uint8_t> receiver_mask(const VisibilityImage& img, bool exclude_unlit) {
  std::vector<std::uint8_t> m(img.surface.size(), 0);
  for (std::size_t i = 0; i < m.size(); ++i)
    m[i] = static_cast<std::uint8_t>(img.surface[i] != 0 && (!exclude_unlit || img.receives_light[i] != 0));
  return m;
}

std::vector<std::uint8_t> penumbra_mask(const VisibilityImage& img, const float* depth) {
  const int w = img.width, h = img.height;
  std::vector<std::uint8_t> m = receiver_mask(img, true);
  if (m.empty()) return m;
  if (!depth) throw std::invalid_argument("penumbra_mask: no depth buffer");
  std::vector<std::uint8_t> out(m.size(), 0);
  const auto at = [&](int x, int y) { return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x); };
  const auto smooth = [](double a, double b, double c) {
    return std::abs(a - 2.0 * b + c) <= 0.25 * (std::abs(c - b) + std::abs(b - a)) + 1e-6;
  };
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const std::size_t i = at(x, y);
      const float v = img.visibility[i];
      if (!m[i] || !(v > 0.0f && v < 1.0f)) continue;
      bool ok = true;
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) ok = img.surface[at(x + dx, y + dy)] != 0;
      if (!ok) continue;
      if (!smooth(depth[at(x - 1, y)], depth[i], depth[at(x + 1, y)]) || !smooth(depth[at(x, y - 1)], depth[i], depth[at(x, y + 1)]))
        continue;
      out[i] = 1;
    }
  return out;
}

struct GroundTruth::Impl {
  RTCDevice device = nullptr;
  GroundTruthScene g;
  std::size_t triangles = 0;
  std::string error;  // the first message of Embree's error callback

  ~Impl() {
    if (g.scene) rtcReleaseScene(g.scene);
    if (device) rtcReleaseDevice(device);
  }
  void check(const char* what) const {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE || !error.empty())
      throw std::runtime_error(std::string("ground truth: ") + what + " failed: " +
                               (error.empty() ? "Embree error " + std::to_string(static_cast<int>(e)) : error));
  }
};

GroundTruth::GroundTruth(const PreparedScene& s) : impl_(std::make_unique<Impl>()) {
  // Validate everything before Embree sees it (contract 5: the message names the object).
  for (std::size_t oi = 0; oi < s.objects.size(); ++oi) {
    const DrawableObject& o = s.objects[oi];
    if (o.indices.size() % 3 != 0)
      throw std::invalid_argument("ground truth: object " + std::to_string(oi) + " has " +
                                  std::to_string(o.indices.size()) + " indices, not a multiple of 3");
    for (std::uint32_t i : o.indices)
      if (i >= o.vertices.size())
        throw std::invalid_argument("ground truth: object " + std::to_string(oi) + " index " + std::to_string(i) +
                                    " out of range (" + std::to_string(o.vertices.size()) + " vertices)");
  }
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    throw std::runtime_error("ground truth: rtcNewDevice failed: Embree error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(impl_->device, error_callback, &impl_->error);
  impl_->g.scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->g.scene, RTC_BUILD_QUALITY_HIGH);
  rtcSetSceneFlags(impl_->g.scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  impl_->check("rtcNewScene");
  for (std::size_t oi = 0; oi < s.objects.size(); ++oi) {
    const DrawableObject& o = s.objects[oi];
    if (o.indices.empty()) continue;
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const std::size_t nv = o.vertices.size(), nt = o.indices.size() / 3;
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    auto* idx = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
    if (!v || !idx) {
      rtcReleaseGeometry(g);
      impl_->check("rtcSetNewGeometryBuffer");
      throw std::runtime_error("ground truth: rtcSetNewGeometryBuffer returned no buffer");
    }
    GroundTruthScene::Geometry geo;
    geo.world.resize(nv);
    geo.indices = o.indices;
    geo.object = static_cast<int>(oi);
    for (std::size_t i = 0; i < nv; ++i) {
      const glm::vec4 w = o.model * glm::vec4(o.vertices[i].position, 1.0f);
      if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z)) {
        rtcReleaseGeometry(g);
        throw std::invalid_argument("ground truth: object " + std::to_string(oi) + " vertex " + std::to_string(i) +
                                    " is not finite in world space");
      }
      v[3 * i + 0] = w.x;
      v[3 * i + 1] = w.y;
      v[3 * i + 2] = w.z;
      geo.world[i] = glm::vec3(w);
    }
    std::copy(o.indices.begin(), o.indices.end(), idx);
    rtcSetGeometryMask(g, o.casts_shadow ? (kMaskAll | kMaskCasters) : kMaskAll);
    rtcCommitGeometry(g);
    const unsigned gid = rtcAttachGeometry(impl_->g.scene, g);
    if (impl_->g.geoms.size() <= gid) impl_->g.geoms.resize(gid + 1);
    impl_->g.geoms[gid] = std::move(geo);
    rtcReleaseGeometry(g);
    impl_->triangles += nt;
  }
  rtcCommitScene(impl_->g.scene);
  impl_->check("building the Embree scene");
}

GroundTruth::~GroundTruth() = default;
GroundTruth::GroundTruth(GroundTruth&&) noexcept = default;
GroundTruth& GroundTruth::operator=(GroundTruth&&) noexcept = default;

std::size_t GroundTruth::triangle_count() const { return impl_->triangles; }

bool GroundTruth::occluded(glm::vec3 origin, glm::vec3 direction, float tfar, bool casters_only) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = origin.x;
  r.org_y = origin.y;
  r.org_z = origin.z;
  r.tnear = 0.0f;
  r.dir_x = direction.x;
  r.dir_y = direction.y;
  r.dir_z = direction.z;
  r.time = 0.0f;
  r.tfar = tfar;
  r.mask = casters_only ? kMaskCasters : kMaskAll;
  r.id = 0;
  r.flags = 0;
  rtcOccluded1(impl_->g.scene, &ctx, &r);
  return r.tfar < 0.0f;   // an occluded ray gets tfar = -inf
}

float GroundTruth::visibility_at(glm::vec3 p, glm::vec3 normal, const AreaLight& light, int samples,
                                 std::uint32_t seed, glm::vec2 rotation, bool non_casters_occlude) const {
  if (samples < 1 || samples > kMaxSamples)
    throw std::invalid_argument("ground truth: samples must be in 1.." + std::to_string(kMaxSamples) + ", got " +
                                std::to_string(samples));
  const std::vector<glm::vec2> u = stratified_samples(samples, seed);
  const double eps = kRelativeEpsilon * max_abs(glm::dvec3(p));
  RayStart start;
  start.origin = glm::vec3(glm::dvec3(p) + eps * glm::dvec3(normal));
  const bool rotate = rotation.x != 0.0f || rotation.y != 0.0f;
  const int lit = count_unoccluded(impl_->g.scene, start, emitter_frame(light, p), u.data(), samples, rotation, rotate,
                                   non_casters_occlude ? kMaskAll : kMaskCasters);
  return static_cast<float>(lit) / static_cast<float>(samples);
}

PixelTruth GroundTruth::trace_pixel(int width, int height, int x, int y, const CameraMatrices& camera,
                                    const AreaLight& light, int samples, std::uint32_t seed, const TraceOptions& options) const {
  if (samples < 1 || samples > kMaxSamples)
    throw std::invalid_argument("ground truth: samples must be in 1.." + std::to_string(kMaxSamples) + ", got " +
                                std::to_string(samples));
  if (x < 0 || y < 0 || x >= width || y >= height)
    throw std::invalid_argument("ground truth: pixel " + std::to_string(x) + "," + std::to_string(y) + " is outside the " +
                                std::to_string(width) + "x" + std::to_string(height) + " image");
  PixelTruth t;
  t.samples = samples;
  const glm::dmat4 inv = glm::inverse(glm::dmat4(camera.view_projection));
  const PixelOrigin po = pixel_origin(impl_->g, width, height, x, y, inv, camera, light, seed, options);
  if (!po.surface) return t;
  t.surface = true;
  t.point = po.p;
  t.object = po.object;
  t.triangle = po.start.prim;
  t.origin = po.start.origin;
  t.offset_dir = po.offset_dir;
  t.have_normal = po.have_normal;
  t.offset = po.offset;
  t.receives_light = po.receives;
  t.rotation = po.rotation;
  const std::vector<glm::vec2> u = stratified_samples(samples, seed);
  const EmitterFrame frame = emitter_frame(light, po.pf);
  const unsigned mask = options.non_casters_occlude ? kMaskAll : kMaskCasters;
  std::vector<std::uint8_t> lit(static_cast<std::size_t>(samples), 0);
  t.lit = count_unoccluded(impl_->g.scene, po.start, frame, u.data(), samples, po.rotation, options.rotate_per_pixel, mask,
                           lit.data());
  t.visibility = static_cast<float>(t.lit) / static_cast<float>(samples);
  t.rays.resize(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    TruthRay& r = t.rays[static_cast<std::size_t>(k)];
    r.u = options.rotate_per_pixel ? cranley_patterson(u[static_cast<std::size_t>(k)], po.rotation) : u[static_cast<std::size_t>(k)];
    r.target = frame.point(r.u);
    r.lit = lit[static_cast<std::size_t>(k)] != 0;
    if (r.lit) continue;
    if (!po.start.above(r.target)) {
      // Not above the tangent plane: the surface's own triangle blocks it.
      r.object = po.object;
      r.triangle = po.start.prim;
      continue;
    }
    // The occluder: the nearest hit of the same ray (same origin, direction, range, mask and
    // origin triangle skipped).
    const glm::vec3 d = r.target - po.start.origin;
    ShadowContext sc;
    init_shadow_context(sc, po.start.geom, po.start.prim);
    RTCRayHit rh;
    rh.ray.org_x = po.start.origin.x;
    rh.ray.org_y = po.start.origin.y;
    rh.ray.org_z = po.start.origin.z;
    rh.ray.tnear = 0.0f;
    rh.ray.dir_x = d.x;
    rh.ray.dir_y = d.y;
    rh.ray.dir_z = d.z;
    rh.ray.time = 0.0f;
    rh.ray.tfar = kShadowTFar;
    rh.ray.mask = mask;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->g.scene, &sc.ctx, &rh);
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID && rh.hit.geomID < impl_->g.geoms.size()) {
      r.object = impl_->g.geoms[rh.hit.geomID].object;
      r.triangle = rh.hit.primID;
    }
  }
  return t;
}

VisibilityImage GroundTruth::visibility(const Framebuffer& fb, const CameraMatrices& camera, const AreaLight& light,
                                        int samples, std::uint32_t seed, const TraceOptions& options) const {
  return visibility(fb.width(), fb.height(), camera, light, samples, seed, options);
}

VisibilityImage GroundTruth::visibility(int width, int height, const CameraMatrices& camera, const AreaLight& light,
                                        int samples, std::uint32_t seed, const TraceOptions& options) const {
  if (samples < 1 || samples > kMaxSamples)
    throw std::invalid_argument("ground truth: samples must be in 1.." + std::to_string(kMaxSamples) + ", got " +
                                std::to_string(samples));
  if (width < 0 || height < 0) throw std::invalid_argument("ground truth: negative image size");
  VisibilityImage img;
  img.width = width;
  img.height = height;
  const std::size_t count = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  img.visibility.assign(count, 1.0f);
  img.surface.assign(count, 0);
  img.receives_light.assign(count, 0);
  if (count == 0) return img;

  const std::vector<glm::vec2> u = stratified_samples(samples, seed);
  const glm::dmat4 inv = glm::inverse(glm::dmat4(camera.view_projection));
  const unsigned shadow_mask = options.non_casters_occlude ? kMaskAll : kMaskCasters;
  auto shade_row = [&](int y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      const PixelOrigin po = pixel_origin(impl_->g, width, height, x, y, inv, camera, light, seed, options);
      if (!po.surface) continue;  // background: visibility 1, not a surface
      const int lit = count_unoccluded(impl_->g.scene, po.start, emitter_frame(light, po.pf), u.data(), samples, po.rotation,
                                       options.rotate_per_pixel, shadow_mask);
      img.visibility[i] = static_cast<float>(lit) / static_cast<float>(samples);
      img.surface[i] = 1;
      img.receives_light[i] = static_cast<std::uint8_t>(po.receives);
    }
  };

  int threads = options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency());
  threads = std::clamp(threads, 1, height);
  std::atomic<int> next{0};
  auto work = [&] {
    for (int y = next.fetch_add(1); y < height; y = next.fetch_add(1)) shade_row(y);
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) {
    try {
      pool.emplace_back(work);
    } catch (const std::system_error&) {
      break;  // fewer threads: the rows are shared out all the same, the image is identical
    }
  }
  work();
  for (auto& t : pool) t.join();
  return img;
}

}  // namespace penumbra::shadows
