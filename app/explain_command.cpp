// `penumbra explain` (app/explain_command.h).
#include "app/explain_command.h"

#include <algorithm>
#include <charconv>
#include <map>
#include <sstream>
#include <stdexcept>

#include "app/bench_command.h"
#include "shadows/frame.h"
#include "shadows/shadow_map.h"
#include "shadows/technique.h"

namespace penumbra::app {

glm::ivec2 parse_pixel(const std::string& s) {
  const auto comma = s.find(',');
  auto whole = [&](std::string_view t, int& out) {
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), out);
    return ec == std::errc() && p == t.data() + t.size() && !t.empty();
  };
  glm::ivec2 px{0};
  if (comma == std::string::npos || !whole(std::string_view(s).substr(0, comma), px.x) ||
      !whole(std::string_view(s).substr(comma + 1), px.y))
    throw std::invalid_argument("--pixel: expected X,Y (whole numbers, 0,0 the bottom-left pixel), got '" + s + "'");
  return px;
}

ExplainResult explain_pixel(const scene::Scene& sc, const ExplainOptions& o) {
  const glm::ivec2 px = o.pixel;
  if (px.x < 0 || px.y < 0 || px.x >= o.width || px.y >= o.height)
    throw std::invalid_argument("--pixel " + std::to_string(px.x) + "," + std::to_string(px.y) + " is outside the " +
                                std::to_string(o.width) + "x" + std::to_string(o.height) +
                                " image (x from 0 to " + std::to_string(o.width - 1) + ", y from 0 to " + std::to_string(o.height - 1) +
                                ", 0,0 at the bottom left)");
  const shadows::TechniqueInfo* info = shadows::find_technique(o.algo.algo);
  if (!info) throw std::invalid_argument("unknown algorithm '" + o.algo.algo + "'");
  ExplainResult r;
  r.scene = shadows::prepare(sc);
  r.technique_summary = info->summary;
  r.passes = info->passes;
  Pipeline p(PipelineOptions{.threads = o.threads});
  Framebuffer fb = shadows::make_frame_buffer(o.width, o.height);
  shadows::FrameOptions fo;
  fo.width = o.width;
  fo.height = o.height;
  TechniqueState state;
  int object = o.object;
  if (o.primitive) {
    for (std::size_t i = 0; i < r.scene.objects.size() && object < 0; ++i)
      if (!r.scene.objects[i].adjacency.empty()) object = static_cast<int>(i);
    if (object < 0) throw std::invalid_argument("--primitive: the scene has no shadow caster with adjacency");
    r.primitive = shadows::adjacency_primitive(r.scene, object, *o.primitive);
  }
  {
    shadows::PixelWatch watch(p, fb, r.scene, px);
    if (o.primitive) watch.focus(object, *o.primitive);
    fo.observer = &watch;
    shadows::PassTimes t;
    FrameStats st;
    render_algorithm(p, fb, r.scene, sc, o.algo, fo, t, st, state);
    r.history = watch.history();
  }
  const shadows::Technique* tech = state.find(info->name);
  r.account = tech->account(r.history, r.scene);
  r.visibility = fb.has_color(1) ? fb.color(1).load(px.x, px.y).x : 1.0f;
  for (const auto& d : r.history.draws)
    if (!d.fragments.empty()) r.reached = true;
  if (o.truth) {
    const shadows::GroundTruth gt(r.scene);
    const shadows::AreaLight light = shadows::area_light_from(r.scene.light, shadows::caster_bounds(r.scene).centre());
    const shadows::CameraMatrices cam = technique_camera(o.algo.algo, r.scene.camera, o.width, o.height);
    shadows::TraceOptions to;
    to.threads = o.threads;
    r.truth = gt.trace_pixel(o.width, o.height, px.x, px.y, cam, light, o.truth_samples,
                             o.algo.get_as<std::uint32_t>("--seed"), to);
  }
  return r;
}

namespace {

// The primitives of a draw that covered the pixel and left no fragment there: culled,
// degenerate, behind the clip minimum (as pipeline/history.h words them).
std::vector<std::string> lost_primitives(const shadows::PixelDraw& d) {
  std::vector<std::string> lost;
  std::istringstream why(d.why);
  for (std::string line; std::getline(why, line);)
    if (line.find("covers the pixel centre but") != std::string::npos || line.find("degenerate") != std::string::npos ||
        line.find("clip minimum") != std::string::npos)
      lost.push_back(line.substr(line.find_first_not_of(' ')));
  return lost;
}

std::string fragment_text(const shadows::PixelDraw& d, const RecordedFragment& f, const shadows::PreparedScene& s) {
  std::ostringstream o;
  o << d.describe_primitive(f.primitive_id, s) << ", " << (f.front_facing ? "front" : "back") << " face, depth "
    << shadows::float_text(f.depth);
  if (f.tested) {
    o << " against " << shadows::float_text(f.stored_depth) << " (" << to_string(d.state.depth.func) << "): " << to_string(f.outcome);
    if (d.state.stencil.test) o << ", stencil " << int(f.stencil_before) << " -> " << int(f.stencil_after);
  }
  if (f.shaded) o << ", shaded";
  if (f.discarded) o << ", discarded";
  if (f.written) {
    o << ", written";
    for (int t = 0; t < kMaxColorTargets; ++t) {
      const std::size_t i = static_cast<std::size_t>(t);
      if (!d.state.color_mask[i].any() || !d.after.color[i]) continue;
      if (f.target_before[i] == f.target_after[i] && f.outputs[i] == glm::vec4(0.0f)) continue;
      o << "; target " << t << " " << shadows::vec_text(f.target_before[i]) << " -> " << shadows::vec_text(f.target_after[i])
        << (d.state.blend[i].enable ? " (blended, output " + shadows::vec_text(f.outputs[i]) + ")" : "");
    }
  } else if (f.shaded) {
    o << ", output 1 " << shadows::vec_text(f.outputs[1]);
  }
  return o.str();
}

// The truth's blocked rays grouped by occluder, most rays first (ties: object, then triangle).
struct Occluder {
  int object;
  std::uint32_t triangle;
  int rays;
};
std::vector<Occluder> occluders(const shadows::PixelTruth& t) {
  std::map<std::pair<int, std::uint32_t>, int> n;
  for (const auto& r : t.rays)
    if (!r.lit) ++n[{r.object, r.triangle}];
  std::vector<Occluder> v;
  for (const auto& [k, c] : n) v.push_back({k.first, k.second, c});
  std::stable_sort(v.begin(), v.end(), [](const Occluder& a, const Occluder& b) { return a.rays > b.rays; });
  return v;
}

std::string object_text(const shadows::PreparedScene& s, int object) {
  if (object < 0 || static_cast<std::size_t>(object) >= s.objects.size()) return "an occluder the nearest-hit query did not find";
  return "object " + std::to_string(object) + (s.objects[static_cast<std::size_t>(object)].casts_shadow ? "" : " (not a caster)");
}

std::string truth_text(const shadows::PixelTruth& t, const shadows::PreparedScene& s) {
  std::ostringstream out;
  out << "ray-traced truth (Embree, the pixel's own camera ray):\n";
  if (!t.surface) {
    out << "  the camera ray hits nothing: visibility 1, no rays\n";
    return out.str();
  }
  out << "  surface point " << shadows::vec_text(glm::vec4(glm::vec3(t.point), 1.0f)) << " on " << object_text(s, t.object)
      << " triangle " << t.triangle << ", rays start "
      << shadows::float_text(static_cast<float>(t.offset)) << " off it "
      << (t.have_normal ? "along the camera-facing normal " : "towards the camera (degenerate triangle) ")
      << shadows::vec_text(glm::vec4(glm::vec3(t.offset_dir), 0.0f)) << "\n";
  out << "  " << t.samples << " rays to stratified emitter points"
      << (t.rotation != glm::vec2(0.0f) ? ", rotated by " + shadows::float_text(t.rotation.x) + "," + shadows::float_text(t.rotation.y) : std::string())
      << (t.receives_light ? "" : "; the surface faces away from the whole light") << "\n";
  for (const Occluder& o : occluders(t))
    out << "  " << o.rays << " blocked by " << object_text(s, o.object)
        << (o.object >= 0 ? " triangle " + std::to_string(o.triangle) : std::string()) << "\n";
  out << "  " << t.lit << " of " << t.samples << " rays lit = " << shadows::float_text(t.visibility) << "\n";
  return out.str();
}

}  // namespace

std::string explain_text(const ExplainResult& r, const ExplainOptions& o) {
  std::ostringstream out;
  const auto& h = r.history;
  out << "pixel " << h.pixel.x << "," << h.pixel.y << " of " << h.width << "x" << h.height << ", " << o.algo.algo << ": "
      << r.technique_summary << "\n";
  if (!r.reached) out << "no primitive reached this pixel: it shows the clear values\n";
  for (const shadows::PassInfo& pass : r.passes) {
    out << "\npass " << pass.name << ": " << pass.what << (pass.report.empty() ? "" : " (report " + pass.report + ")") << "\n";
    for (const auto& [p, n] : h.other_draws)
      if (p == pass.name) out << "  " << n << " draws into the technique's own buffers (the shadow map, a reduced buffer)\n";
    std::size_t c = 0;
    for (std::size_t di = 0; di <= h.draws.size(); ++di) {
      for (; c < h.commands.size() && h.commands[c].draws_before <= di; ++c)
        if (h.commands[c].pass == pass.name) out << "  " << h.commands[c].what << "\n";
      if (di == h.draws.size()) break;
      const shadows::PixelDraw& d = h.draws[di];
      if (d.pass != pass.name) continue;
      const std::vector<std::string> lost = lost_primitives(d);
      if (d.fragments.empty() && lost.empty()) continue;
      out << "  draw " << d.index << " (" << to_string(d.source) << (d.object >= 0 ? " of object " + std::to_string(d.object) : std::string())
          << (d.info.geometry_shader ? ", geometry shader" : "") << "):\n";
      for (const RecordedFragment& f : d.fragments) out << "    " << fragment_text(d, f, r.scene) << "\n";
      for (const std::string& l : lost) out << "    " << l << "\n";
    }
  }
  if (r.primitive) {
    const shadows::AdjacencyPrimitive& a = *r.primitive;
    static const char* const kNames[6] = {"v0", "a01", "v1", "a12", "v2", "a20"};
    out << "\nprimitive " << a.triangle << " of object " << a.object << "'s triangles with adjacency"
        << (a.reversed_copy ? " (the reversed copy of a two-sided caster)" : "") << ":\n";
    for (int k = 0; k < 6; ++k)
      out << "  " << kNames[k] << " = vertex " << a.indices[static_cast<std::size_t>(k)] << " at " << shadows::vec_text(glm::vec4(a.world[static_cast<std::size_t>(k)], 1.0f)) << "\n";
    out << "  facing the light " << shadows::float_text(a.facing) << (a.facing > 0.0f ? " (faces it)" : " (does not face it: emits nothing)") << "\n";
    static const char* const kEdges[3] = {"v0-v1", "v1-v2", "v2-v0"};
    for (int e = 0; e < 3; ++e)
      out << "  edge " << kEdges[e] << ": neighbour's facing " << shadows::float_text(a.neighbour_facing[static_cast<std::size_t>(e)])
          << (a.silhouette[static_cast<std::size_t>(e)] ? ": a silhouette edge" : "") << "\n";
    for (const auto& em : h.emitted) {
      out << "  pass " << em.pass << ", draw " << em.draw << ": the geometry shader emitted " << em.primitives.size() << " primitives\n";
      for (const RecordedPrimitive& pr : em.primitives) {
        out << "    " << (pr.kind == PrimitiveKind::Triangle ? "triangle" : pr.kind == PrimitiveKind::Line ? "line" : "point");
        for (const auto& v : pr.vertices) out << " " << shadows::vec_text(v.position);
        out << "\n";
      }
    }
  }
  out << "\naccount:\n";
  for (const auto& l : r.account.lines) out << "  " << l << "\n";
  out << "visibility buffer: " << shadows::float_text(r.visibility)
      << (r.visibility == r.account.visibility ? " (the account adds up)" : " (the account says " + shadows::float_text(r.account.visibility) + ")")
      << "\n";
  if (r.truth)
    out << "\n" << truth_text(*r.truth, r.scene) << "error against the truth: " << shadows::float_text(r.visibility - r.truth->visibility) << "\n";
  return out.str();
}

nlohmann::ordered_json explain_json(const ExplainResult& r, const ExplainOptions& o) {
  using json = nlohmann::ordered_json;
  const auto& h = r.history;
  auto vec = [](const glm::vec4& v) { return json::array({v.x, v.y, v.z, v.w}); };
  json j;
  j["pixel"] = json::array({h.pixel.x, h.pixel.y});
  j["width"] = h.width;
  j["height"] = h.height;
  j["algo"] = o.algo.algo;
  j["visibility"] = r.visibility;
  j["reached"] = r.reached;
  json passes = json::array();
  for (const shadows::PassInfo& pass : r.passes) {
    json pj;
    pj["name"] = pass.name;
    pj["what"] = pass.what;
    pj["report"] = pass.report;
    json commands = json::array();
    for (const auto& c : h.commands)
      if (c.pass == pass.name) commands.push_back(c.what);
    pj["commands"] = commands;
    json draws = json::array();
    for (const shadows::PixelDraw& d : h.draws) {
      if (d.pass != pass.name) continue;
      const std::vector<std::string> lost = lost_primitives(d);
      if (d.fragments.empty() && lost.empty()) continue;
      json dj;
      dj["draw"] = d.index;
      dj["source"] = to_string(d.source);
      dj["object"] = d.object;
      dj["geometry_shader"] = d.info.geometry_shader;
      json frags = json::array();
      for (const RecordedFragment& f : d.fragments) {
        json fj;
        fj["primitive"] = f.primitive_id;
        fj["triangle"] = d.source_triangle(f.primitive_id, r.scene);
        fj["front_facing"] = f.front_facing;
        fj["depth"] = f.depth;
        if (f.tested) {
          fj["stored_depth"] = f.stored_depth;
          fj["outcome"] = to_string(f.outcome);
          if (d.state.stencil.test) {
            fj["stencil_before"] = f.stencil_before;
            fj["stencil_after"] = f.stencil_after;
          }
        }
        fj["shaded"] = f.shaded;
        fj["discarded"] = f.discarded;
        fj["written"] = f.written;
        if (f.shaded) {
          json outs = json::array();
          for (const auto& v : f.outputs) outs.push_back(vec(v));
          fj["outputs"] = outs;
        }
        if (f.written) {
          json before = json::array(), after = json::array();
          for (int t = 0; t < kMaxColorTargets; ++t) {
            before.push_back(vec(f.target_before[static_cast<std::size_t>(t)]));
            after.push_back(vec(f.target_after[static_cast<std::size_t>(t)]));
          }
          fj["targets_before"] = before;
          fj["targets_after"] = after;
        }
        frags.push_back(fj);
      }
      dj["fragments"] = frags;
      dj["no_fragment"] = lost;
      dj["why"] = d.why;
      draws.push_back(dj);
    }
    pj["draws"] = draws;
    passes.push_back(pj);
  }
  j["passes"] = passes;
  if (r.primitive) {
    const shadows::AdjacencyPrimitive& a = *r.primitive;
    json pj;
    pj["object"] = a.object;
    pj["triangle"] = a.triangle;
    pj["reversed_copy"] = a.reversed_copy;
    json verts = json::array();
    for (int k = 0; k < 6; ++k) {
      const glm::vec3& w = a.world[static_cast<std::size_t>(k)];
      verts.push_back({{"index", a.indices[static_cast<std::size_t>(k)]}, {"world", json::array({w.x, w.y, w.z})}});
    }
    pj["vertices"] = verts;
    pj["facing"] = a.facing;
    json edges = json::array();
    for (int e = 0; e < 3; ++e)
      edges.push_back({{"neighbour_facing", a.neighbour_facing[static_cast<std::size_t>(e)]}, {"silhouette", a.silhouette[static_cast<std::size_t>(e)]}});
    pj["edges"] = edges;
    json emitted = json::array();
    for (const auto& em : h.emitted) {
      json prims = json::array();
      for (const RecordedPrimitive& pr : em.primitives) {
        json vs = json::array();
        for (const auto& v : pr.vertices) vs.push_back(vec(v.position));
        prims.push_back({{"kind", pr.kind == PrimitiveKind::Triangle ? "triangle" : pr.kind == PrimitiveKind::Line ? "line" : "point"},
                         {"clip", vs}});
      }
      emitted.push_back({{"pass", em.pass}, {"draw", em.draw}, {"primitives", prims}});
    }
    pj["emitted"] = emitted;
    j["primitive"] = pj;
  }
  json acc;
  acc["lines"] = r.account.lines;
  acc["visibility"] = r.account.visibility;
  for (const auto& [k, v] : r.account.values) acc[k] = v;
  j["account"] = acc;
  if (r.truth) {
    const shadows::PixelTruth& t = *r.truth;
    json tj;
    tj["visibility"] = t.visibility;
    tj["surface"] = t.surface;
    tj["samples"] = t.samples;
    tj["lit"] = t.lit;
    if (t.surface) {
      tj["point"] = json::array({t.point.x, t.point.y, t.point.z});
      tj["object"] = t.object;
      tj["triangle"] = t.triangle;
      tj["origin"] = json::array({t.origin.x, t.origin.y, t.origin.z});
      tj["offset"] = t.offset;
      tj["offset_dir"] = json::array({t.offset_dir.x, t.offset_dir.y, t.offset_dir.z});
      tj["normal_found"] = t.have_normal;
      tj["receives_light"] = t.receives_light;
      tj["rotation"] = json::array({t.rotation.x, t.rotation.y});
      json occ = json::array();
      for (const Occluder& o : occluders(t)) occ.push_back({{"object", o.object}, {"triangle", o.triangle}, {"rays", o.rays}});
      tj["occluders"] = occ;
      json rays = json::array();
      for (const auto& ray : t.rays) {
        json rj;
        rj["u"] = json::array({ray.u.x, ray.u.y});
        rj["target"] = json::array({ray.target.x, ray.target.y, ray.target.z});
        rj["lit"] = ray.lit;
        if (!ray.lit) {
          rj["object"] = ray.object;
          rj["triangle"] = ray.triangle;
        }
        rays.push_back(rj);
      }
      tj["rays"] = rays;
    }
    j["truth"] = tj;
  }
  return j;
}

}  // namespace penumbra::app
