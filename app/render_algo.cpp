// Algorithm options -> technique settings -> one frame.
#include "app/render_algo.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "shadows/accumulation.h"
#include "shadows/area_light.h"
#include "shadows/penumbra_wedge.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"

namespace penumbra::app {

const std::vector<std::string>& algorithm_names() {
  static const std::vector<std::string> names = {"none", "shadowmap", "pcf", "pcss", "sv-zpass", "sv-zfail", "accum", "wedges"};
  return names;
}

void add_algo_options(CLI::App* cmd, AlgoArgs& a) {
  cmd->add_option("--algo", a.algo, "Shadow algorithm")->check(CLI::IsMember(algorithm_names()))->capture_default_str();
  cmd->add_option("--shadow-res", a.shadow_res, "Shadow map resolution (256..8192)")->check(CLI::Range(256, 8192))->capture_default_str();
  cmd->add_option("--pcf", a.pcf, "PCF kernel size N (N x N compares)")->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_flag("--pcf-bilinear", a.pcf_bilinear, "Each PCF tap is a bilinear compare");
  cmd->add_option("--blocker-grid", a.blocker_grid, "PCSS blocker search grid N (N x N)")->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_option("--filter-grid", a.filter_grid, "PCSS filter grid N (N x N)")->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_flag("--poisson", a.poisson, "PCSS: Poisson-disk taps rotated per pixel");
  cmd->add_flag("--adaptive", a.adaptive, "PCSS: adaptive filter size");
  cmd->add_flag("--no-early-out", a.no_early_out, "PCSS: disable the (exact) lit / umbra early outs");
  cmd->add_option("--offset-factor", a.offset_factor, "Shadow map polygon offset factor")->capture_default_str();
  cmd->add_option("--offset-units", a.offset_units, "Shadow map polygon offset units")->capture_default_str();
  cmd->add_option("--shadow-projection", a.shadow_projection, "Shadow map projection: auto, frustum, or cube (omni)")
      ->check(CLI::IsMember({"auto", "frustum", "cube"}))->capture_default_str();
  cmd->add_option("--extrude", a.extrude, "Shadow volume extrusion: cpu or gs (geometry shader)")
      ->check(CLI::IsMember({"cpu", "gs"}))->capture_default_str();
  cmd->add_option("--sv-far", a.sv_far, "Volumes at infinity: infinite far plane or depth clamp")
      ->check(CLI::IsMember({"infinite", "clamp"}))->capture_default_str();
  cmd->add_option("--samples", a.samples, "accum: point lights sampled on the area light")->check(CLI::Range(1, 4096))->capture_default_str();
  cmd->add_option("--accum-source", a.accum_source, "accum: hard shadows from stencil volumes or shadow maps")
      ->check(CLI::IsMember({"volumes", "maps"}))->capture_default_str();
  cmd->add_option("--coverage", a.coverage, "wedges: light coverage by exact clipping or the report's lookup table")
      ->check(CLI::IsMember({"exact", "lut"}))->capture_default_str();
  cmd->add_option("--visibility-scale", a.visibility_scale, "wedges: visibility buffer resolution / frame, in (0, 1]")
      ->check(CLI::Range(0.0625f, 1.0f))->capture_default_str();
  cmd->add_flag("--no-wedge-plane-rejection", a.no_wedge_plane_rejection,
                "wedges: run the coverage for every wedge fragment (the skip's image is identical)");
  cmd->add_flag("--no-light-facing-rejection", a.no_light_facing_rejection,
                "Shadow maps: look up the map also for fragments facing away from the light (the skip's image is identical)");
  cmd->add_flag("--no-touched-clears", a.no_touched_clears,
                "Clear every tile of every buffer, also those no draw touched since the last clear (the skip's image is identical)");
  cmd->add_flag("--no-caster-culling", a.no_caster_culling,
                "Draw every caster: shadow volumes that cannot reach the view, shadow-map casters whose texels no visible "
                "fragment reads, wedges that cannot reach the view (the skip's image is identical)");
  cmd->add_option("--seed", a.seed, "Seed of every sampling pattern")->capture_default_str();
}

AlgoArgs parse_algo_args(const std::string& algo, const std::vector<std::string>& knobs, const std::string& context) {
  CLI::App cli{context};
  AlgoArgs a;
  add_algo_options(&cli, a);
  std::vector<std::string> args = {"--algo", algo};
  args.insert(args.end(), knobs.begin(), knobs.end());
  std::string text = "--algo " + algo;
  for (const auto& k : knobs) text += " " + k;
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments reversed
  try {
    cli.parse(args);
  } catch (const CLI::ParseError& e) {
    throw std::invalid_argument(context + ": cannot apply '" + text + "': " + e.what());
  }
  return a;
}

namespace {

shadows::ShadowMapSettings map_settings(const AlgoArgs& a, const scene::Light& l) {
  shadows::ShadowMapSettings s;
  s.resolution = a.shadow_res;
  s.pcf = a.pcf;
  s.pcf_bilinear = a.pcf_bilinear;
  s.offset_factor = a.offset_factor;
  s.offset_units = a.offset_units;
  s.blocker_grid = a.blocker_grid;
  s.filter_grid = a.filter_grid;
  s.poisson = a.poisson;
  s.adaptive = a.adaptive;
  s.early_outs = !a.no_early_out;
  s.light_facing_rejection = !a.no_light_facing_rejection;
  s.seed = a.seed;
  s.cull_casters = !a.no_caster_culling;
  // The emitter's width: the sphere's diameter, or the rectangle's larger side.
  s.light_size = l.shape == scene::LightShape::Sphere ? 2.0f * l.radius : std::max(l.size.x, l.size.y);
  s.projection = a.shadow_projection == "cube" ? shadows::ShadowProjection::Cube
                 : a.shadow_projection == "frustum" ? shadows::ShadowProjection::Frustum
                                                    : shadows::ShadowProjection::Auto;
  if (a.algo == "shadowmap") s.filter = shadows::ShadowFilter::Hard;
  else if (a.algo == "pcss") s.filter = shadows::ShadowFilter::Pcss;
  else s.filter = a.pcf_bilinear && a.pcf == 1 ? shadows::ShadowFilter::Bilinear : shadows::ShadowFilter::Pcf;
  return s;
}

shadows::ShadowVolumeSettings volume_settings(const AlgoArgs& a) {
  shadows::ShadowVolumeSettings s;
  s.counting = a.algo == "sv-zpass" ? shadows::VolumeCounting::ZPass : shadows::VolumeCounting::ZFail;
  s.extrusion = a.extrude == "cpu" ? shadows::Extrusion::Cpu : shadows::Extrusion::Gs;
  s.far = a.sv_far == "clamp" ? shadows::VolumeFar::DepthClamp : shadows::VolumeFar::Infinite;
  s.cull_casters = !a.no_caster_culling;
  return s;
}

void add_volume_stats(FrameStats& st, const shadows::ShadowVolumeStats& v) {
  st.values.emplace_back("silhouette_edges", static_cast<double>(v.silhouette_edges));
  st.values.emplace_back("volume_triangles", static_cast<double>(v.volume_triangles));
  st.values.emplace_back("stencil_fragments", static_cast<double>(v.stencil_fragments));
  st.values.emplace_back("culled_casters", static_cast<double>(v.culled_casters));
}

}  // namespace

struct TechniqueState::Impl {
  std::optional<shadows::ShadowMapTechnique> map;
  std::optional<shadows::ShadowVolumeTechnique> volumes;
  std::optional<shadows::AccumulationTechnique> accum;
  std::optional<shadows::PenumbraWedgeTechnique> wedges;
};

TechniqueState::TechniqueState() : impl_(std::make_unique<Impl>()) {}
TechniqueState::~TechniqueState() = default;

namespace {
template <class T>
T& made(std::optional<T>& o) {
  if (!o) o.emplace();
  return *o;
}
}  // namespace

void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                      const AlgoArgs& a, const shadows::FrameOptions& frame, shadows::PassTimes& t, FrameStats& stats) {
  static thread_local TechniqueState state;
  render_algorithm(p, fb, ps, sc, a, frame, t, stats, state);
}

void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& /*sc*/,
                      const AlgoArgs& a, const shadows::FrameOptions& frame, shadows::PassTimes& t, FrameStats& stats,
                      TechniqueState& state) {
  TechniqueState::Impl& st = state.impl();
  shadows::FrameOptions o = frame;
  o.clear_touched_only = frame.clear_touched_only && !a.no_touched_clears;
  if (a.algo == "none") {
    shadows::render_unshadowed(p, fb, ps, o, t);
  } else if (a.algo == "shadowmap" || a.algo == "pcf" || a.algo == "pcss") {
    shadows::ShadowMapTechnique& tech = made(st.map);
    tech.render(p, fb, ps, map_settings(a, ps.light), o, t);
    stats.values.emplace_back("culled_casters", static_cast<double>(tech.culled_casters()));
  } else if (a.algo == "sv-zpass" || a.algo == "sv-zfail") {
    shadows::ShadowVolumeTechnique& tech = made(st.volumes);
    const scene::Light lights[1] = {ps.light};
    tech.render(p, fb, ps, lights, volume_settings(a), o, t);
    add_volume_stats(stats, tech.stats());
  } else if (a.algo == "accum") {
    shadows::AccumulationTechnique& tech = made(st.accum);
    shadows::AccumSettings s;
    s.samples = a.samples;
    s.seed = a.seed;
    s.source = a.accum_source == "maps" ? shadows::AccumSource::ShadowMaps : shadows::AccumSource::ShadowVolumes;
    s.volumes = volume_settings(a);
    s.volumes.counting = shadows::VolumeCounting::ZFail;
    s.maps = map_settings(a, ps.light);
    const shadows::AreaLight light = shadows::area_light_from(ps.light, shadows::caster_bounds(ps).centre());
    tech.render(p, fb, ps, light, s, o, t);
    stats.values.emplace_back("samples", static_cast<double>(a.samples));
  } else if (a.algo == "wedges") {
    shadows::PenumbraWedgeTechnique& tech = made(st.wedges);
    shadows::PenumbraWedgeSettings s;
    s.extrusion = a.extrude == "cpu" ? shadows::Extrusion::Cpu : shadows::Extrusion::Gs;
    s.coverage = a.coverage == "lut" ? shadows::WedgeCoverage::Lut : shadows::WedgeCoverage::Exact;
    s.visibility_scale = a.visibility_scale;
    s.wedge_plane_rejection = !a.no_wedge_plane_rejection;
    s.cull_casters = !a.no_caster_culling;
    // The scene's light (with --light-shape / --light-radius / --light-size applied), aimed at the
    // casters as for accum and the ground truth: all three see the same emitter.
    const shadows::AreaLight light = shadows::area_light_from(ps.light, shadows::caster_bounds(ps).centre());
    tech.render(p, fb, ps, light, s, o, t);
    const shadows::PenumbraWedgeStats& w = tech.stats();
    stats.values.emplace_back("silhouette_edges", static_cast<double>(w.silhouette_edges));
    stats.values.emplace_back("wedges", static_cast<double>(w.wedges));
    stats.values.emplace_back("wedges_near_eye", static_cast<double>(w.wedges_near_eye));
    stats.values.emplace_back("wedges_clamped", static_cast<double>(w.wedges_clamped));
    stats.values.emplace_back("wedge_triangles", static_cast<double>(w.wedge_triangles));
    stats.values.emplace_back("wedge_fragments", static_cast<double>(w.wedge_fragments));
    stats.values.emplace_back("wedge_fragments_shaded", static_cast<double>(w.wedge_fragments_shaded));
    stats.values.emplace_back("culled_casters", static_cast<double>(w.culled_casters));
  } else {
    throw std::invalid_argument("unknown algorithm '" + a.algo + "'");
  }
}

std::string stats_json(const std::string& algo, const shadows::PassTimes& t, const FrameStats& s, const std::string& extra) {
  nlohmann::ordered_json j;
  j["algo"] = algo;
  j["total_ms"] = t.total();
  for (const auto& [name, ms] : t.ms) j[name + "_ms"] = ms;
  for (const auto& [k, v] : s.values) j[k] = v;
  std::string out = j.dump();
  if (!extra.empty() && out.size() > 1) out = out.substr(0, out.size() - 1) + "," + extra + "}";
  return out;
}

}  // namespace penumbra::app
