// One pixel through a frame (shadows/explain.h).
#include "shadows/explain.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <sstream>

#include "shaders/shadow_volume_shaders.h"
#include "shadows/shadow_volume.h"

namespace penumbra::shadows {

const char* to_string(DrawSource s) {
  switch (s) {
    case DrawSource::Receiver: return "receiver";
    case DrawSource::Caster: return "caster";
    case DrawSource::Adjacency: return "adjacency";
    case DrawSource::Own: return "own";
  }
  return "?";
}

std::string float_text(float v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);   // the shortest text that reads back as v
  return std::string(b, r.ptr);
}

std::string vec_text(const glm::vec4& v) {
  return "(" + float_text(v.x) + ", " + float_text(v.y) + ", " + float_text(v.z) + ", " + float_text(v.w) + ")";
}

long PixelDraw::source_triangle(std::uint32_t id, const PreparedScene& s) const {
  if (object < 0 || object >= static_cast<int>(s.objects.size())) return -1;
  const DrawableObject& o = s.objects[static_cast<std::size_t>(object)];
  if (source == DrawSource::Adjacency) {
    const std::size_t n = o.two_sided ? o.silhouette_candidates / 2 : o.silhouette_candidates;
    return n ? static_cast<long>(id % n) : -1;
  }
  return static_cast<long>(id);
}

std::string PixelDraw::describe_primitive(std::uint32_t id, const PreparedScene& s) const {
  if (source == DrawSource::Own) return "the technique's own geometry, primitive " + std::to_string(id);
  std::string t = "object " + std::to_string(object) + " triangle " + std::to_string(source_triangle(id, s));
  if (source == DrawSource::Adjacency) {
    const DrawableObject& o = s.objects[static_cast<std::size_t>(object)];
    if (o.two_sided && id >= o.silhouette_candidates / 2) t += " (its reversed copy: two-sided caster)";
  }
  if (source == DrawSource::Caster && s.objects[static_cast<std::size_t>(object)].has_lod()) t += " of the shadow LOD";
  return t;
}

std::vector<PixelHistory::Step> PixelHistory::target_steps(int target, const PreparedScene& s) const {
  std::vector<Step> out;
  std::size_t c = 0;
  const std::string clear = "clear colour " + std::to_string(target) + " ";
  auto commands_until = [&](std::size_t draws_done) {
    for (; c < commands.size() && commands[c].draws_before <= draws_done; ++c) {
      const auto& v = commands[c].after.color[static_cast<std::size_t>(target)];
      const std::string& w = commands[c].what;
      if (v && (w.rfind(clear, 0) == 0 || (target == 0 && w.rfind("display resolve", 0) == 0)))
        out.push_back({commands[c].pass, w, v->x, nullptr, nullptr});
    }
  };
  for (std::size_t d = 0; d < draws.size(); ++d) {
    commands_until(d);
    const PixelDraw& pd = draws[d];
    for (const RecordedFragment& f : pd.fragments) {
      if (!f.written || !pd.state.color_mask[static_cast<std::size_t>(target)].any()) continue;
      std::string what = pd.describe_primitive(f.primitive_id, s) + (f.front_facing ? ", front face" : ", back face");
      const BlendState& b = pd.state.blend[static_cast<std::size_t>(target)];
      const float before = f.target_before[static_cast<std::size_t>(target)].x, after = f.target_after[static_cast<std::size_t>(target)].x;
      if (b.enable) what += ": " + float_text(before) + " + " + float_text(f.outputs[static_cast<std::size_t>(target)].x) + " = " + float_text(after);
      else what += ": writes " + float_text(after);
      out.push_back({pd.pass, what, after, &pd, &f});
    }
  }
  commands_until(draws.size());
  return out;
}

const RecordedFragment* last_written(const PixelHistory& h, const std::string& pass, const PixelDraw** draw) {
  const RecordedFragment* last = nullptr;
  for (const PixelDraw& d : h.draws) {
    if (d.pass != pass) continue;
    for (const RecordedFragment& f : d.fragments)
      if (f.written) {
        last = &f;
        if (draw) *draw = &d;
      }
  }
  return last;
}

AdjacencyPrimitive adjacency_primitive(const PreparedScene& s, int object, std::uint32_t triangle) {
  if (object < 0 || object >= static_cast<int>(s.objects.size()))
    throw std::invalid_argument("--object " + std::to_string(object) + ": the scene has " + std::to_string(s.objects.size()) + " objects");
  const DrawableObject& o = s.objects[static_cast<std::size_t>(object)];
  if (o.adjacency.empty())
    throw std::invalid_argument("--object " + std::to_string(object) + " casts no shadow: it has no triangles with adjacency");
  if (triangle >= o.silhouette_candidates)
    throw std::invalid_argument("--primitive " + std::to_string(triangle) + ": object " + std::to_string(object) + " has " +
                                std::to_string(o.silhouette_candidates) + " triangles with adjacency (0 to " +
                                std::to_string(o.silhouette_candidates - 1) + ")");
  AdjacencyPrimitive a;
  a.object = object;
  a.triangle = triangle;
  a.reversed_copy = o.two_sided && triangle >= o.silhouette_candidates / 2;
  const auto& verts = o.caster_vertices();
  for (std::size_t k = 0; k < 6; ++k) {
    a.indices[k] = o.adjacency[6 * static_cast<std::size_t>(triangle) + k];
    a.world[k] = glm::vec3(o.model * glm::vec4(verts[a.indices[k]].position, 1.0f));
  }
  // The light as the volume shaders take it (shadow_volume.h): (x, y, z, 1) or (-d, 0).
  const glm::vec4 light = homogeneous_light(s.light);
  a.facing = shaders::light_facing(a.world[0], a.world[2], a.world[4], light);
  for (int e = 0; e < 3; ++e) {
    const glm::vec3& e0 = a.world[static_cast<std::size_t>(2 * e)];
    const glm::vec3& adj = a.world[static_cast<std::size_t>(2 * e + 1)];
    const glm::vec3& e1 = a.world[static_cast<std::size_t>((2 * e + 2) % 6)];
    a.neighbour_facing[static_cast<std::size_t>(e)] = shaders::light_facing(e0, adj, e1, light);
    a.silhouette[static_cast<std::size_t>(e)] = shaders::faces_light(a.world[0], a.world[2], a.world[4], light) &&
                                                !shaders::faces_light(e0, adj, e1, light);
  }
  return a;
}

PixelAccount visibility_steps_account(const PixelHistory& h, const PreparedScene& s) {
  PixelAccount a;
  const std::vector<PixelHistory::Step> steps = h.target_steps(1, s);
  for (const auto& st : steps) a.lines.push_back(st.pass + ": " + st.what);
  a.visibility = steps.empty() ? 1.0f : steps.back().value;
  a.lines.push_back("visibility " + float_text(a.visibility) + " (the last value written to the visibility buffer)");
  return a;
}

std::vector<const PixelDraw*> draws_of(const PixelHistory& h, const std::string& pass) {
  std::vector<const PixelDraw*> out;
  for (const PixelDraw& d : h.draws)
    if (d.pass == pass) out.push_back(&d);
  return out;
}

std::vector<StencilStep> stencil_steps(const std::vector<const PixelDraw*>& draws) {
  std::vector<StencilStep> out;
  for (const PixelDraw* d : draws) {
    if (!d->state.stencil.test) continue;
    for (const RecordedFragment& f : d->fragments) {
      if (!f.tested) continue;
      const int delta = static_cast<std::int8_t>(static_cast<std::uint8_t>(f.stencil_after - f.stencil_before));
      out.push_back({d, &f, delta});
    }
  }
  return out;
}

std::string describe(const StencilStep& s, const PreparedScene& scene) {
  const RecordedFragment& f = *s.fragment;
  std::ostringstream o;
  o << s.draw->describe_primitive(f.primitive_id, scene)
    << (s.draw->info.geometry_shader ? " (extruded in the geometry shader)" : s.draw->source == DrawSource::Own ? " (extruded on the CPU)" : "")
    << ", " << (f.front_facing ? "front" : "back") << " face, depth " << float_text(f.depth) << " against "
    << float_text(f.stored_depth) << ": depth test " << (f.outcome == TestOutcome::DepthFail ? "fails" : f.outcome == TestOutcome::StencilFail ? "not reached (stencil fails)" : "passes")
    << ", stencil " << int(f.stencil_before) << " -> " << int(f.stencil_after);
  if (s.delta) o << " (" << (s.delta > 0 ? "+" : "") << s.delta << ")";
  else o << " (no change)";
  return o.str();
}

PixelAccount stencil_volume_account(const PixelHistory& h, const PreparedScene& s, bool zfail) {
  PixelAccount a;
  const std::vector<StencilStep> steps = stencil_steps(draws_of(h, "volumes"));
  a.lines.push_back(std::string(zfail ? "z-fail (report 2.3.2): back faces behind the point count +1, front faces behind it -1"
                                      : "z-pass (report 2.3): front faces in front of the point count +1, back faces -1"));
  int count = 0, crossed = 0;
  for (const StencilStep& st : steps) {
    a.lines.push_back("volumes: " + describe(st, s));
    count += st.delta;
    if (st.delta) ++crossed;
  }
  const int stencil = h.final_state.stencil ? int(*h.final_state.stencil) : 0;
  a.lines.push_back("count " + std::to_string(count) + " from " + std::to_string(crossed) + " volume faces (the stencil buffer holds " +
                    std::to_string(stencil) + ")");
  a.add("volume_faces", crossed);
  a.add("count", count);
  const PixelDraw* lit_draw = nullptr;
  const RecordedFragment* lit = last_written(h, "lit", &lit_draw);
  // The visibility the depth pre-pass left (0 on every surface): what stays where the lit pass's
  // stencil test fails.
  float pre = 1.0f;
  for (const auto& st : h.target_steps(1, s))
    if (st.pass == "depth_prepass") pre = st.value;
  if (static_cast<std::uint8_t>(count) == 0 && lit) {
    a.visibility = lit->outputs[1].x;
    a.lines.push_back("count 0: the lit pass's stencil test (EQUAL 0) passes and writes visibility " + float_text(a.visibility));
  } else {
    a.visibility = pre;
    a.lines.push_back(static_cast<std::uint8_t>(count) == 0 ? "count 0, but no lit fragment reached the pixel: visibility stays " + float_text(pre)
                                                             : "count " + std::to_string(count) + " != 0: in shadow, the lit pass's stencil test fails and the depth pre-pass's visibility " +
                                                                   float_text(pre) + " stays");
  }
  a.add("visibility", a.visibility);
  return a;
}

PixelWatch::PixelWatch(Pipeline& p, const Framebuffer& frame, const PreparedScene& s, glm::ivec2 pixel)
    : p_(p), frame_(frame), scene_(s), old_record_(p.record()), old_observer_(p.observer()) {
  h_.pixel = pixel;
  h_.width = frame.width();
  h_.height = frame.height();
  record_.pixel = pixel;
  p_.set_record(&record_);
  p_.set_observer(this);
}

PixelWatch::~PixelWatch() {
  p_.set_record(old_record_);
  p_.set_observer(old_observer_);
}

void PixelWatch::before_draw(const Framebuffer& fb, const DrawState&, const DrawInfo&) {
  if (&fb == &frame_) before_ = pixel_value(fb, h_.pixel);
}

void PixelWatch::after_draw(const Framebuffer& fb, const DrawState& st, const DrawInfo& d, const DrawStats& s) {
  const int index = draws_++;
  if (&fb != &frame_) {
    ++other_in_pass_;
    return;
  }
  PixelDraw pd;
  pd.index = index;
  pd.info = d;
  pd.state = st;
  pd.before = before_;
  pd.after = pixel_value(fb, h_.pixel);
  pd.stats = s;
  pd.fragments = record_.fragments;
  // Which object's mesh: its receiver triangles, its caster triangles or its adjacency.
  for (std::size_t i = 0; i < scene_.objects.size() && pd.object < 0; ++i) {
    const DrawableObject& o = scene_.objects[i];
    if (d.vertices == o.vertices.data() && d.topology != Topology::TrianglesAdjacency && d.index_count == o.indices.size()) {
      pd.object = static_cast<int>(i);
      pd.source = DrawSource::Receiver;
    } else if (d.vertices == o.caster_vertices().data() && d.topology == Topology::TrianglesAdjacency) {
      pd.object = static_cast<int>(i);
      pd.source = DrawSource::Adjacency;
    } else if (d.vertices == o.caster_vertices().data() && d.index_count == o.caster_indices().size()) {
      pd.object = static_cast<int>(i);
      pd.source = DrawSource::Caster;
    }
  }
  if (pd.object == focus_object_ && pd.source == DrawSource::Adjacency && d.geometry_shader) {
    EmittedPrimitives e;
    e.draw = index;
    for (const RecordedPrimitive& pr : record_.post_geometry)
      if (pr.primitive_id == focus_triangle_) e.primitives.push_back(pr);
    h_.emitted.push_back(std::move(e));
    emitted_in_pass_.push_back(h_.emitted.size() - 1);
  }
  std::set<std::uint32_t> ids;
  for (const RecordedFragment& f : pd.fragments) ids.insert(f.primitive_id);
  for (const RecordedPrimitive& pr : record_.post_clip)
    if (ids.count(pr.primitive_id)) pd.primitives.push_back(pr);
  pd.why = describe_draw(record_, st, fb.width(), fb.height(), h_.pixel, pd.before, 12);
  h_.draws.push_back(std::move(pd));
}

void PixelWatch::after_command(const Framebuffer* fb, const std::string& what) {
  if (fb != &frame_) return;
  h_.commands.push_back({"", what, h_.draws.size(), pixel_value(*fb, h_.pixel)});
}

void PixelWatch::after_pass(const std::string& pass, const Framebuffer&) {
  for (std::size_t i = pass_draws_; i < h_.draws.size(); ++i) h_.draws[i].pass = pass;
  for (std::size_t i = pass_commands_; i < h_.commands.size(); ++i) h_.commands[i].pass = pass;
  for (std::size_t i : emitted_in_pass_) h_.emitted[i].pass = pass;
  emitted_in_pass_.clear();
  pass_draws_ = h_.draws.size();
  pass_commands_ = h_.commands.size();
  if (other_in_pass_) h_.other_draws.emplace_back(pass, other_in_pass_);
  other_in_pass_ = 0;
}

PixelHistory PixelWatch::history() const {
  PixelHistory h = h_;
  h.final_state = pixel_value(frame_, h_.pixel);
  return h;
}

}  // namespace penumbra::shadows
