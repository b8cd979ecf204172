// GLSL 3.30 core programs of the llvmpipe peer: the same shaders as penumbra's C++ ones
// (shaders/basic.h, shaders/shadow_map_shaders.h, shaders/pcss_shaders.h, shaders/shadow_volume_shaders.h and the
// fragment stages of shadows/shadow_volume.cpp), line for line where GLSL allows.
#pragma once

namespace penumbra::peer::glsl {

// Depth-only: shaders::DepthVS + DepthOnlyFS (also the shadow-map caster pass, ShadowCasterVS).
inline constexpr const char* kDepthVS = R"(#version 330 core
layout(location = 0) in vec3 a_position;
uniform mat4 u_mvp;
void main() { gl_Position = u_mvp * vec4(a_position, 1.0); }
)";

inline constexpr const char* kDepthFS = R"(#version 330 core
void main() {}
)";

// shaders::ShadowReceiverVS.
inline constexpr const char* kReceiverVS = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat4 u_view_projection;
uniform mat3 u_normal_matrix;
uniform mat4 u_light_view_projection;
uniform mat4 u_light_view;
out vec3 v_world;
out vec3 v_normal;
out vec4 v_light_clip;
out float v_light_depth;
void main() {
  vec4 w = u_model * vec4(a_position, 1.0);
  v_world = w.xyz;
  v_normal = u_normal_matrix * a_normal;
  v_light_clip = u_light_view_projection * w;
  v_light_depth = -(u_light_view * w).z;
  gl_Position = u_view_projection * w;
}
)";

// shaders::ShadowedLambertFS<HardShadow | PcfShadow> and PcssFS: shadow_coord() with the
// receiver-plane depth gradient from screen derivatives, one of three visibility functions
// chosen by u_filter, Lambert, sqrt display encoding, and the visibility term in output 1.
// Samplers (one depth texture, three sampler objects): u_nearest = sampler2DShadow GL_NEAREST,
// u_linear = sampler2DShadow GL_LINEAR (bilinear compare), u_raw = the depths (blocker search);
// all GL_CLAMP_TO_BORDER with border depth 1, compare GL_LEQUAL.
inline constexpr const char* kReceiverFS = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec4 v_light_clip;
in float v_light_depth;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_visibility;
uniform sampler2DShadow u_nearest;
uniform sampler2DShadow u_linear;
uniform sampler2D u_raw;
// FILTER (0 hard, 1 PCF, 2 PCSS), PCF_N, BLOCKER_GRID and FILTER_GRID are #defines the peer
// puts after the #version line: constant loop bounds, as a GL application would compile them.
const int u_filter = FILTER;
const int u_pcf = PCF_N;
uniform vec3 u_light_position;
uniform vec3 u_light_color;
uniform vec3 u_albedo;
uniform vec3 u_ambient;
// PCSS (shaders::PcssShadow).
uniform bool u_perspective;
uniform float u_near;
uniform float u_far;
uniform float u_extent;
uniform float u_light_size;
const int u_blocker_grid = BLOCKER_GRID;
const int u_filter_grid = FILTER_GRID;

vec3 encode_display(vec3 c) { return sqrt(clamp(c, 0.0, 1.0)); }

vec3 lambert(vec3 p, vec3 n, float visibility) {
  vec3 to_light = u_light_position - p;
  float d2 = dot(to_light, to_light);
  float nl2 = dot(n, n);
  float ndotl = 0.0;
  if (d2 > 0.0 && nl2 > 0.0) ndotl = dot(n, to_light) / sqrt(d2 * nl2);
  return u_albedo * (u_ambient + u_light_color * (visibility * max(ndotl, 0.0)));
}

vec2 g_uv;
float g_ref;
vec2 g_dref;
bool g_inside;

void shadow_coord() {
  vec3 p = v_light_clip.xyz / v_light_clip.w * 0.5 + 0.5;
  // Derivatives before any branch (they are undefined in non-uniform control flow).
  vec3 dx = dFdx(p), dy = dFdy(p);
  g_inside = v_light_clip.w > 1e-20 && all(greaterThanEqual(p.xy, vec2(0.0))) && all(lessThanEqual(p.xy, vec2(1.0)));
  g_uv = p.xy;
  g_ref = clamp(p.z, 0.0, 1.0);
  g_dref = vec2(0.0);
  float det = dx.x * dy.y - dx.y * dy.x;
  if (abs(det) > 1e-20) {
    float gu = (dx.z * dy.y - dy.z * dx.y) / det;
    float gv = (dy.z * dx.x - dx.z * dy.x) / det;
    if (!isinf(gu) && !isinf(gv) && !isnan(gu) && !isnan(gv)) g_dref = clamp(vec2(gu, gv), -64.0, 64.0);
  }
}

float hard_shadow() { return texture(u_nearest, vec3(g_uv, g_ref)); }

float pcf_shadow() {
  vec2 size = vec2(textureSize(u_nearest, 0));
  vec2 texel = 1.0 / size;
  float half_n = 0.5 * float(u_pcf - 1);
  vec2 base = floor(g_uv * size - half_n);
  float sum = 0.0;
  for (int j = 0; j < u_pcf; ++j) {
    float oy = (float(j) - half_n) * texel.y;
    for (int i = 0; i < u_pcf; ++i) {
      float ox = (float(i) - half_n) * texel.x;
      float ref = clamp(g_ref + g_dref.x * ox + g_dref.y * oy, 0.0, 1.0);
      sum += texture(u_nearest, vec3((base + vec2(i, j) + 0.5) * texel, ref));
    }
  }
  return sum / float(u_pcf * u_pcf);
}

float linear_depth(float d) {
  float dd = clamp(d, 0.0, 1.0);
  if (!u_perspective) return u_near + dd * (u_far - u_near);
  float zn = 2.0 * dd - 1.0;
  return 2.0 * u_far * u_near / (u_far + u_near - zn * (u_far - u_near));
}
float uv_world(float z) { return u_perspective ? 2.0 * u_extent * z : 2.0 * u_extent; }
vec2 grid_tap(int k, int g, float w) {
  int i = k % g, j = k / g;
  return ((vec2(float(i), float(j)) + 0.5) / float(g) - 0.5) * w;
}

float pcss_shadow() {
  float d_r = max(v_light_depth, u_near);
  ivec2 size = textureSize(u_raw, 0);
  float search_w = u_perspective ? u_light_size * (d_r - u_near) / d_r / uv_world(u_near)
                                 : u_light_size * (d_r - u_near) / uv_world(u_near);
  int G = max(1, u_blocker_grid);
  int taps = G * G;
  float blocker_sum = 0.0;
  int blockers = 0;
  for (int k = 0; k < taps; ++k) {
    vec2 off = grid_tap(k, G, search_w);
    vec2 uv = g_uv + off;
    int x = clamp(int(floor(uv.x * float(size.x))), -1, size.x);
    int y = clamp(int(floor(uv.y * float(size.y))), -1, size.y);
    if (x < 0 || y < 0 || x >= size.x || y >= size.y) continue;
    float d = texelFetch(u_raw, ivec2(x, y), 0).r;
    if (d < g_ref + dot(g_dref, off)) {
      blocker_sum += linear_depth(d);
      ++blockers;
    }
  }
  if (blockers == 0) return 1.0;
  if (blockers == taps) return 0.0;
  float d_b = max(blocker_sum / float(blockers), 1e-6);
  float w_penumbra = max(d_r - d_b, 0.0) * u_light_size / d_b;
  float filter_w = w_penumbra / uv_world(d_r);
  float texel = 1.0 / float(min(size.x, size.y));
  filter_w = clamp(filter_w, texel, 0.25);
  int F = max(1, u_filter_grid);
  int ftaps = F * F;
  float lit = 0.0;
  for (int k = 0; k < ftaps; ++k) {
    vec2 off = grid_tap(k, F, filter_w);
    // penumbra's sampler rule clamps the reference to [0, 1]; GL clamps it only for
    // fixed-point depth formats (GL 4.6 8.23.1), so clamp it here as penumbra does.
    lit += texture(u_linear, vec3(g_uv + off, clamp(g_ref + dot(g_dref, off), 0.0, 1.0)));
  }
  return lit / float(ftaps);
}

void main() {
  shadow_coord();
  float vis = 1.0;
  if (g_inside) vis = u_filter == 0 ? hard_shadow() : u_filter == 1 ? pcf_shadow() : pcss_shadow();
  vis = clamp(vis, 0.0, 1.0);
  vec3 n = gl_FrontFacing ? v_normal : -v_normal;
  o_color = vec4(encode_display(lambert(v_world, n, vis)), 1.0);
  o_visibility = vec4(vis, 0.0, 0.0, 1.0);
}
)";

// shaders::LitVS.
// `invariant gl_Position` in this stage, kVolumeVS and kVolumeGS: the pre-pass, the volumes'
// caps and the lit pass must produce bit-identical depths (z-fail counts the front cap as
// behind the surface it lies on only when the depth test Less fails on equality); llvmpipe
// would otherwise be free to fuse multiply-adds differently per program.
inline constexpr const char* kLitVS = R"(#version 330 core
invariant gl_Position;
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat4 u_view_projection;
uniform mat3 u_normal_matrix;
out vec3 v_world;
out vec3 v_normal;
void main() {
  vec4 w = u_model * vec4(a_position, 1.0);
  v_world = w.xyz;
  v_normal = u_normal_matrix * a_normal;
  gl_Position = u_view_projection * w;
}
)";

// AmbientFS of the volume technique's depth pre-pass: output 0 untouched in value (0), output 1
// (visibility) 0, output 2 the linear ambient radiance with alpha 1.
inline constexpr const char* kAmbientFS = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_visibility;
layout(location = 2) out vec4 o_radiance;
uniform vec3 u_albedo;
uniform vec3 u_ambient;
void main() {
  o_color = vec4(0.0);
  o_visibility = vec4(0.0);
  o_radiance = vec4(u_albedo * u_ambient, 1.0);
}
)";

// DirectLightFS: the direct term added (blend ONE, ONE on output 2) where the stencil is 0.
inline constexpr const char* kDirectFS = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;
layout(location = 1) out vec4 o_visibility;
layout(location = 2) out vec4 o_radiance;
uniform vec3 u_light_position;
uniform vec4 u_light_h;
uniform vec3 u_light_color;
uniform vec3 u_albedo;
void main() {
  vec3 n = gl_FrontFacing ? v_normal : -v_normal;
  vec3 lp = u_light_h.w != 0.0 ? u_light_position : v_world + u_light_h.xyz * 1e6;
  vec3 to_light = lp - v_world;
  float d2 = dot(to_light, to_light);
  float nl2 = dot(n, n);
  float ndotl = 0.0;
  if (d2 > 0.0 && nl2 > 0.0) ndotl = dot(n, to_light) / sqrt(d2 * nl2);
  o_color = vec4(0.0);
  o_visibility = vec4(1.0);
  o_radiance = vec4(u_albedo * (u_light_color * max(ndotl, 0.0)), 0.0);
}
)";

// shaders::VolumeVS: world positions kept for the geometry stage.
inline constexpr const char* kVolumeVS = R"(#version 330 core
invariant gl_Position;
layout(location = 0) in vec3 a_position;
uniform mat4 u_model;
uniform mat4 u_view_projection;
out vec4 g_world;
void main() {
  vec4 w = u_model * vec4(a_position, 1.0);
  g_world = w;
  gl_Position = u_view_projection * w;   // the same expression as kLitVS: the caps' depths
}
)";

// shaders::ShadowVolumeGS / extrude_triangle (report listings 4.2, 4.3): nothing unless the
// triangle faces the light; front cap, one quad per silhouette edge, back cap at infinity.
inline constexpr const char* kVolumeGS = R"(#version 330 core
layout(triangles_adjacency) in;
layout(triangle_strip, max_vertices = 18) out;
invariant gl_Position;
in vec4 g_world[];
uniform mat4 u_view_projection;
uniform vec4 u_light;
uniform bool u_caps;
bool faces_light(vec3 a, vec3 b, vec3 c) {
  vec3 n = cross(b - a, c - a);
  vec3 to_light = u_light.xyz - a * u_light.w;
  return dot(n, to_light) > 0.0;
}
vec4 extrude(vec3 p) { return vec4(p * u_light.w - u_light.xyz, 0.0); }
void put(vec4 p) { gl_Position = u_view_projection * p; EmitVertex(); }
// Mesh vertices keep the vertex stage's clip position (bit-equal to the pre-pass's).
void put_mesh(int i) { gl_Position = gl_in[i].gl_Position; EmitVertex(); }
void main() {
  vec3 w[6];
  for (int i = 0; i < 6; ++i) w[i] = g_world[i].xyz;
  if (!faces_light(w[0], w[2], w[4])) return;
  if (u_caps) { put_mesh(0); put_mesh(2); put_mesh(4); EndPrimitive(); }
  for (int e = 0; e < 3; ++e) {
    int i0 = 2 * e, i1 = (2 * e + 2) % 6;
    if (faces_light(w[i0], w[2 * e + 1], w[i1])) continue;
    put_mesh(i0); put(extrude(w[i0])); put_mesh(i1); put(extrude(w[i1]));
    EndPrimitive();
  }
  if (u_caps) { put(extrude(w[0])); put(extrude(w[4])); put(extrude(w[2])); EndPrimitive(); }
}
)";

inline constexpr const char* kStencilFS = R"(#version 330 core
void main() {}
)";

// shadows::resolve_display: radiance (target 2) -> display encoding in target 0 where its
// alpha is non-zero; a full-screen triangle.
inline constexpr const char* kResolveVS = R"(#version 330 core
void main() {
  vec2 p = vec2(float((gl_VertexID & 1) * 4 - 1), float((gl_VertexID & 2) * 2 - 1));
  gl_Position = vec4(p, 0.0, 1.0);
}
)";

inline constexpr const char* kResolveFS = R"(#version 330 core
uniform sampler2D u_radiance;
layout(location = 0) out vec4 o_color;
void main() {
  vec4 c = texelFetch(u_radiance, ivec2(gl_FragCoord.xy), 0);
  if (!(c.a > 0.0)) discard;
  o_color = vec4(sqrt(clamp(c.rgb, 0.0, 1.0)), 1.0);
}
)";

}  // namespace penumbra::peer::glsl
