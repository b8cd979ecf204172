// Accumulated hard shadows (report 2.3.3, jittered shadow volumes): N point lights placed on
// the area light by the shared stratified sample set (area_light.h), each one's hard shadow
// (stencil volumes, or a shadow map) adding 1/N into the visibility buffer. With N = 1024 this
// is the report's reference image.
#pragma once

#include <cstdint>

#include "shadows/area_light.h"
#include "shadows/frame.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"

namespace penumbra::shadows {

enum class AccumSource : std::uint8_t { ShadowVolumes, ShadowMaps };

struct AccumSettings {
  int samples = 64;                 // N point lights, 1 .. 4096
  std::uint32_t seed = 1;
  AccumSource source = AccumSource::ShadowVolumes;
  ShadowVolumeSettings volumes;     // source ShadowVolumes
  ShadowMapSettings maps;           // source ShadowMaps (hard compare per sample)
};

// The knobs of AccumSettings, with those of its volumes and shadow maps (a flag both have, such
// as --seed, sets both).
inline const KnobList<AccumSettings>& accumulation_knobs() {
  using S = AccumSettings;
  static const KnobList<S> k = concat(
      concat(KnobList<S>{int_knob<S>("--samples", &S::samples, 1, 4096, "accum: point lights sampled on the area light"),
                         choice_knob<S, AccumSource>("--accum-source", &S::source,
                                                     {{"volumes", AccumSource::ShadowVolumes}, {"maps", AccumSource::ShadowMaps}},
                                                     "accum: hard shadows from stencil volumes or shadow maps"),
                         seed_knob<S>(&S::seed)},
             nested_knobs(&S::volumes, shadow_volume_knobs())),
      nested_knobs(&S::maps, shadow_map_knobs()));
  return k;
}

// The N point lights: sample_point(light, reference, u_i) for u_i = stratified_samples(N, seed).
std::vector<glm::vec3> accumulation_lights(const AreaLight& light, const glm::vec3& reference, int samples,
                                           std::uint32_t seed);

class AccumulationTechnique {
 public:
  // Passes: "depth_prepass", "samples" (all N volume or shadow-map passes and their
  // visibility adds), "lit". Target 1 ends as the accumulated visibility in [0, 1].
  void render(Pipeline& p, Framebuffer& fb, const PreparedScene& s, const AreaLight& light, const AccumSettings& cfg,
              const FrameOptions& o, PassTimes& t);

  const ShadowVolumeStats& volume_stats() const { return volumes_.stats(); }

 private:
  ShadowVolumeTechnique volumes_;
  ShadowMapTechnique maps_;
  Texture2D vis_{TextureFormat::R32F, 1, 1};   // target 1 read back for the lit pass (storage kept)
};

// The registry's `--algo accum`: the scene light as an area light aimed at the casters' centre
// (the emitter the wedges and the ground truth see).
TechniqueInfo accumulation_technique();

}  // namespace penumbra::shadows
