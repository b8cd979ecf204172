// Penumbra wedges over a split light: the parts, the knob and the registry entry; the passes are
// the wedge technique's own (PenumbraWedgeTechnique::render_parts).
#include "shadows/wedges_split.h"

#include <stdexcept>
#include <string>

#include "shadows/frame.h"
#include "shadows/shadow_map.h"
#include "shadows/technique.h"

namespace penumbra::shadows {

int split_side(int k) {
  for (int n = 1; n * n <= kMaxSplit; ++n)
    if (n * n == k) return n;
  throw std::invalid_argument("--split: " + std::to_string(k) +
                              " is not a square: the light splits into an n x n grid, K = 1, 4, 9, 16, 25, 36, 49 or 64");
}

const KnobList<WedgeSplitSettings>& wedge_split_knobs() {
  using S = WedgeSplitSettings;
  static const KnobList<S> k = [] {
    Knob<S> split = int_knob<S>("--split", &S::split, 1, kMaxSplit,
                                "wedges-split: the area light splits into K = n x n parts (1, 4, 9, ..., 64), each with its "
                                "own silhouette and wedges");
    split.set = [set = split.set](S& s, const KnobValue& v) {
      set(s, v);
      split_side(s.split);
    };
    return concat(KnobList<S>{std::move(split)}, nested_knobs(&S::wedges, penumbra_wedge_knobs()));
  }();
  return k;
}

std::vector<WedgeLightPart> split_light(const AreaLight& light, const glm::vec3& reference, int k) {
  const int n = split_side(k);
  const float fn = static_cast<float>(n);
  const float weight = 1.0f / static_cast<float>(k);
  std::vector<WedgeLightPart> parts;
  parts.reserve(static_cast<std::size_t>(k));
  // The part centres are points of the light's own emitter map over the n x n grid of [0,1)^2
  // (for the sphere on the disk facing `reference`, as accumulation's points). Rect: the cell
  // centres, the centres of the sub-rectangles. Sphere (n > 1): the centroid of the cell's image
  // on the disk, the mean of a 16 x 16 midpoint grid of the cell mapped by the concentric map
  // (uniform by area, so the mean of its images is the region's centroid). The cell centre's
  // image lies nearer the middle than the centroid (for n = 2 at 0.5 r instead of 0.6 r), and
  // disks of r / n there make an emitter too narrow: its second moment 0.375 r^2 against the
  // disk's 0.5 r^2, at the centroids 0.485 r^2.
  const EmitterFrame frame = emitter_frame(light, reference);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      WedgeLightPart part{light, weight};
      if (light.shape == LightShape::Rect || n == 1) {
        part.light.centre = frame.point(glm::vec2((static_cast<float>(i) + 0.5f) / fn, (static_cast<float>(j) + 0.5f) / fn));
      } else {
        constexpr int m = 16;
        double sx = 0.0, sy = 0.0;
        for (int b = 0; b < m; ++b)
          for (int a = 0; a < m; ++a) {
            const glm::vec2 d = concentric_disk(glm::vec2((static_cast<float>(i) + (static_cast<float>(a) + 0.5f) / m) / fn,
                                                          (static_cast<float>(j) + (static_cast<float>(b) + 0.5f) / m) / fn));
            sx += d.x;
            sy += d.y;
          }
        const float cx = static_cast<float>(sx / (m * m)), cy = static_cast<float>(sy / (m * m));
        part.light.centre = frame.centre + cx * frame.a + cy * frame.b;
      }
      if (light.shape == LightShape::Rect) part.light.size = light.size / fn;
      else part.light.radius = light.radius / fn;
      parts.push_back(part);
    }
  return parts;
}

namespace {

// `--algo wedges-split`.
class WedgeSplitTechnique final : public TechniqueWith<WedgeSplitSettings> {
 public:
  WedgeSplitTechnique() : TechniqueWith(knobs()) {}
  static const KnobList<WedgeSplitSettings>& knobs() { return wedge_split_knobs(); }
  void prepare(const PreparedScene& s) override {
    reference_ = caster_bounds(s).centre();
    light_ = area_light_from(s.light, reference_);
  }
  void render(TechniqueFrame& f) override {
    parts_ = split_light(light_, reference_, settings().split);
    tech_.render_parts(f.pipeline, f.fb, f.scene, light_, parts_, settings().wedges, f.options, f.times);
    f.stats.add("parts", static_cast<double>(parts_.size()));
    add_wedge_stats(f.stats, tech_.stats());
  }
  // Per part the umbra's count and the wedges' coverages as for wedges, then its clamp times its
  // weight, and the sum in part order.
  PixelAccount account(const PixelHistory& h, const PreparedScene& s) const override {
    const std::vector<WedgeLightPart> parts = split_light(light_, reference_, settings().split);
    return wedge_account(h, s, settings().wedges.visibility_scale, parts);
  }

 private:
  PenumbraWedgeTechnique tech_;
  AreaLight light_;
  glm::vec3 reference_{0.0f};
  std::vector<WedgeLightPart> parts_;
};

}  // namespace

TechniqueInfo wedge_split_technique() {
  SweepGrid sweep;
  sweep.quality = {"--split"};
  for (int k : {1, 4, 16, 64}) sweep.full.push_back({{"--split", k}});
  sweep.quick.push_back({{"--split", 4}});
  return describe<WedgeSplitTechnique>(
      "wedges-split", "penumbra wedges per part of the area light split into K = n x n parts, clamped, weighted and summed (beyond the report: issue 23)",
      {.soft = true, .extrusion = true, .writes = kColor | kVisibility | kRadiance | kDepth},
      {{"depth_prepass", "depth only (also into the reduced visibility buffer)", "3.2.4"},
       {"umbra", "per part of the light: the part centre's z-fail volumes counted into the visibility, V = 1 - count", "3.2, 2.3.2"},
       {"wedges", "per part: per silhouette edge of the part's silhouette a wedge adding the signed coverage of the part; then the part's visibility clamped, times its share, added to the sum", "3.2.2 to 3.2.4; 4.5 (GS)"},
       {"lit", "the summed visibility clamped to [0, 1], lighting from the light's centre, display resolve", "3.2"}},
      sweep);
}

}  // namespace penumbra::shadows
