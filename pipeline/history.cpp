// Fragment histories: the record's fragments per primitive, and for primitives that left no
// fragment the reason, recomputed with the rasterizer's own setup (pipeline/raster.h).
#include "pipeline/history.h"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "pipeline/raster.h"

namespace penumbra {

namespace {

std::string vec_string(const glm::vec4& v) {
  std::ostringstream s;
  s << "(" << v.x << ", " << v.y << ", " << v.z << ", " << v.w << ")";
  return s.str();
}

const char* cull_name(CullMode c) {
  switch (c) {
    case CullMode::None: return "None";
    case CullMode::Front: return "Front";
    case CullMode::Back: return "Back";
    case CullMode::FrontAndBack: return "FrontAndBack";
  }
  return "?";
}

const char* kind_name(PrimitiveKind k) {
  switch (k) {
    case PrimitiveKind::Point: return "point";
    case PrimitiveKind::Line: return "line";
    case PrimitiveKind::Triangle: return "triangle";
  }
  return "?";
}

// The rectangle a draw rasterizes into: viewport ∩ framebuffer ∩ scissor, as Pipeline::draw.
Rect raster_rect(const DrawState& st, int w, int h, Viewport& vp) {
  vp = st.viewport;
  if (vp.width == 0 && vp.height == 0) { vp.width = w; vp.height = h; }
  Rect r = intersect(Rect{vp.x, vp.y, vp.width, vp.height}, Rect{0, 0, w, h});
  if (st.raster.scissor_test) r = intersect(r, st.raster.scissor);
  return r;
}

bool inside(const Rect& r, glm::ivec2 p) { return p.x >= r.x && p.y >= r.y && p.x < r.x + r.width && p.y < r.y + r.height; }

// Why a post-clip triangle left no fragment at `pixel`.
std::string triangle_reason(const RecordedPrimitive& t, const DrawState& st, const Viewport& vp, glm::ivec2 pixel) {
  WindowVertex w[3];
  for (int k = 0; k < 3; ++k) {
    const glm::vec4 p = t.vertices[static_cast<std::size_t>(k)].position;
    if (!(p.w >= kMinW)) return "has a vertex with w below the clip minimum after clipping";
    w[k] = to_window(p, vp);
  }
  const std::int64_t area = signed_area2(w);
  const Rect one{pixel.x, pixel.y, 1, 1};
  RasterState no_cull = st.raster;
  no_cull.cull = CullMode::None;
  no_cull.scissor_test = false;
  TriangleSetup s;
  const SetupResult r = setup_triangle(w, area, no_cull, one, s);
  if (r == SetupResult::Degenerate) return "is degenerate (zero area after snapping to 1/256 pixel)";
  bool covers = false;
  if (r == SetupResult::Ok) {
    covers = true;
    for (int i = 0; i < 3; ++i)
      if (s.edge(i, centre_fixed(pixel.x), centre_fixed(pixel.y)) + s.bias[i] < 0) covers = false;
  }
  if (!covers) return "does not cover the pixel centre";
  TriangleSetup s2;
  if (setup_triangle(w, area, st.raster, one, s2) == SetupResult::Culled)
    return std::string("covers the pixel centre but was culled (") + (s.front_facing ? "front" : "back") +
           "-facing, cull mode " + cull_name(st.raster.cull) + ")";
  return "covers the pixel centre but left no fragment (hierarchical depth rejected its block: every fragment "
         "there failed the depth test)";
}

std::string fragment_line(const RecordedFragment& f, const DrawState& st, const PixelValue& before) {
  std::ostringstream s;
  s << "fragment depth " << f.depth << ", " << (f.front_facing ? "front" : "back") << "-facing: ";
  if (f.outcome == TestOutcome::StencilFail) {
    const StencilFaceState& face = f.front_facing ? st.stencil.front : st.stencil.back;
    s << "failed the stencil test (" << to_string(face.func) << " ref " << int(face.ref) << " mask " << int(face.read_mask);
    if (before.stencil) s << "; the buffer held " << int(*before.stencil) << " before this draw";
    s << ")";
  } else if (f.outcome == TestOutcome::DepthFail) {
    s << "failed the depth test (" << to_string(st.depth.func) << " against the buffer";
    if (before.depth) s << ", which held " << *before.depth << " before this draw";
    s << ")";
  } else if (f.discarded) {
    s << "discarded by the fragment shader";
  } else if (f.written) {
    s << "passed";
    if (f.shaded) s << ", shaded " << vec_string(f.color) << ", written";
    else s << " (no colour output), written";
  } else {
    s << "dropped: its depth was not finite (contract 3)";
  }
  return s.str();
}

}  // namespace

const char* to_string(CompareFunc f) {
  switch (f) {
    case CompareFunc::Never: return "Never";
    case CompareFunc::Less: return "Less";
    case CompareFunc::Equal: return "Equal";
    case CompareFunc::LEqual: return "LEqual";
    case CompareFunc::Greater: return "Greater";
    case CompareFunc::NotEqual: return "NotEqual";
    case CompareFunc::GEqual: return "GEqual";
    case CompareFunc::Always: return "Always";
  }
  return "?";
}

const char* to_string(TestOutcome o) {
  switch (o) {
    case TestOutcome::StencilFail: return "stencil fail";
    case TestOutcome::DepthFail: return "depth fail";
    case TestOutcome::Pass: return "pass";
  }
  return "?";
}

PixelValue pixel_value(const Framebuffer& fb, glm::ivec2 p) {
  PixelValue v;
  if (p.x < 0 || p.y < 0 || p.x >= fb.width() || p.y >= fb.height()) return v;
  for (int i = 0; i < kMaxColorTargets; ++i)
    if (fb.has_color(i)) v.color[static_cast<std::size_t>(i)] = fb.color(i).load(p.x, p.y);
  if (fb.has_depth()) v.depth = fb.depth(p.x, p.y);
  if (fb.has_stencil()) v.stencil = fb.stencil(p.x, p.y);
  return v;
}

std::string to_string(const PixelValue& v) {
  std::ostringstream s;
  const char* sep = "";
  for (int i = 0; i < kMaxColorTargets; ++i)
    if (v.color[static_cast<std::size_t>(i)]) {
      s << sep << "colour " << i << " " << vec_string(*v.color[static_cast<std::size_t>(i)]);
      sep = ", ";
    }
  if (v.depth) { s << sep << "depth " << *v.depth; sep = ", "; }
  if (v.stencil) s << sep << "stencil " << int(*v.stencil);
  return s.str();
}

std::string describe_draw(const DrawRecord& rec, const DrawState& st, int fb_w, int fb_h, glm::ivec2 pixel,
                          const PixelValue& before, std::size_t max_lines) {
  std::ostringstream s;
  if (!rec.pixel || *rec.pixel != pixel) {
    s << "    (the record did not watch this pixel)\n";
    return s.str();
  }
  Viewport vp;
  const Rect rect = raster_rect(st, fb_w, fb_h, vp);
  // Primitive ids in first-seen order, and what each stage kept of them.
  std::vector<std::uint32_t> order;
  std::set<std::uint32_t> seen, clipped_in;
  auto add = [&](std::uint32_t id) { if (seen.insert(id).second) order.push_back(id); };
  for (const auto& p : rec.post_geometry) add(p.primitive_id);
  for (const auto& p : rec.post_clip) { add(p.primitive_id); clipped_in.insert(p.primitive_id); }
  std::map<std::uint32_t, std::vector<const RecordedFragment*>> frags;
  for (const auto& f : rec.fragments) { add(f.primitive_id); frags[f.primitive_id].push_back(&f); }

  s << "    " << rec.post_geometry.size() << " primitive(s) after the geometry stage, " << rec.post_clip.size()
    << " after clipping, " << rec.fragments.size() << " fragment(s) at this pixel\n";
  if (!inside(rect, pixel)) {
    s << "    the pixel is outside the draw's viewport" << (st.raster.scissor_test ? " / scissor" : "") << " ["
      << rect.x << ", " << rect.y << ") + " << rect.width << "x" << rect.height << ": nothing can reach it\n";
    return s.str();
  }
  std::size_t listed = 0, not_covering = 0;
  for (std::uint32_t id : order) {
    auto it = frags.find(id);
    std::vector<std::string> lines;
    if (it != frags.end()) {
      for (const RecordedFragment* f : it->second) lines.push_back(fragment_line(*f, st, before));
    } else if (!clipped_in.count(id)) {
      lines.push_back("clipped away: entirely outside the clip volume");
    } else {
      // Every post-clip piece of the primitive.
      std::string why;
      bool covering = false;
      for (const auto& p : rec.post_clip) {
        if (p.primitive_id != id) continue;
        const std::string r = p.kind == PrimitiveKind::Triangle && p.vertices.size() == 3
                                  ? triangle_reason(p, st, vp, pixel)
                                  : std::string("(") + kind_name(p.kind) + ") does not reach the pixel";
        if (r != "does not cover the pixel centre" && r.find("does not reach") == std::string::npos) covering = true;
        if (why.empty() || covering) why = r;
        if (covering) break;
      }
      if (!covering) { ++not_covering; continue; }
      lines.push_back(why);
    }
    for (const auto& l : lines) {
      if (listed < max_lines) s << "    primitive " << id << ": " << l << "\n";
      ++listed;
    }
  }
  if (listed > max_lines) s << "    ... and " << (listed - max_lines) << " more\n";
  if (not_covering) s << "    " << not_covering << " other primitive(s) do not cover the pixel centre\n";
  return s.str();
}

std::string format_history(glm::ivec2 pixel, const std::vector<CommandHistory>& commands) {
  std::ostringstream s;
  s << "history of pixel (" << pixel.x << ", " << pixel.y << ") (GL window coordinates, y up), " << commands.size()
    << " command(s):\n";
  for (const auto& c : commands) {
    s << "  " << c.label << "\n";
    if (c.is_draw) s << describe_draw(c.record, c.state, c.fb_width, c.fb_height, pixel, c.before);
    s << "    after: " << to_string(c.after) << "\n";
  }
  return s.str();
}

}  // namespace penumbra
