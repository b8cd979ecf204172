// Penumbra wedges with the area light split into K parts (issue 23 item 2, "several
// silhouettes"): the wedge technique's umbra and wedge passes run once per part with that part as
// the light (its own silhouette, from the part's centre, and its own wedges), and each part's
// visibility, clamped to [0, 1] and weighted by the part's share of the light, is summed into the
// visibility the lit pass reads, as accumulation (accumulation.h) sums hard shadows.
//
// Why it helps: the report's wedges take one silhouette from the light's centre and add
// overlapping penumbrae as if they never overlapped (report 3.2.5). Both errors grow with the
// light's size against the caster distance; a part of 1/n of the light's width has both errors
// of a light n times smaller, and the clamp per part bounds each part's over-count to that part.
//
// The parts. K must be a square, K = n x n with n = 1 .. 8 (1, 4, 9, 16, 25, 36, 49, 64): other
// values are refused (split_light, and the --split knob) with an error naming them.
//   - Rect light: an exact partition, the n x n grid of sub-rectangles of size (w / n, h / n),
//     each with the light's normal and tangent, centred at the cell centres
//     sample_point(light, ., ((i + 1/2) / n, (j + 1/2) / n)), weight 1 / K (its share of the area).
//     As K grows each part's approximations vanish and the sum converges to the rectangle's
//     visibility, the ray-traced truth's (ground_truth.h).
//   - Sphere light: the wedge coverage (shaders::WedgeLight) models the sphere as a disk facing
//     the receiving point p, centred at one fixed point, and can express no other piece of a
//     disk. So the parts are not an exact partition: part (i, j) is a disk of radius r / n
//     (1 / K of the area, weight 1 / K) facing p, centred at the centroid of the region that the
//     concentric map (area_light.h) takes the cell [i/n, (i+1)/n) x [j/n, (j+1)/n) to, on the
//     disk facing the casters' centre (the region accumulation's stratum (i, j) samples). The
//     parts overlap each other and leave gaps in the disk (four disks of r / 2 cannot cover a
//     disk of r), and their centres lie on the disk facing the casters' centre, not the disk
//     facing each p. As K grows each part shrinks towards its centroid, so the sum converges to
//     K-point accumulation at the centroids, i.e. to accumulation's emitter (the disk facing the
//     casters' centre), which differs from the truth's per-point disk by the disk's tilt off
//     that axis (second order in the angle, area_light.h; issue 23 measured it at large
//     lights). At small K the parts' shape error can outweigh what the split gains
//     (bench/RESULTS.md, "Wedges with the light split into K parts").
// K = 1 is the whole light with weight 1: the visibility of `--algo wedges` bit for bit.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "shadows/area_light.h"
#include "shadows/penumbra_wedge.h"
#include "shadows/settings.h"

namespace penumbra::shadows {

inline constexpr int kMaxSplit = 64;

struct WedgeSplitSettings {
  int split = 4;                    // K parts, a square n x n, 1 .. kMaxSplit
  PenumbraWedgeSettings wedges;     // every part's wedge passes
};

// Throws std::invalid_argument naming K unless it is a square in 1 .. kMaxSplit; returns n.
int split_side(int k);

// The knobs of WedgeSplitSettings: --split K (refused unless a square) and the wedges' own.
const KnobList<WedgeSplitSettings>& wedge_split_knobs();

// The K parts of `light` (see above), row by row (j, then i); `reference` is the point the
// sphere's disk of part centres faces (the casters' centre, as accumulation's reference).
std::vector<WedgeLightPart> split_light(const AreaLight& light, const glm::vec3& reference, int k);

// The registry's `--algo wedges-split`: the scene light as an area light aimed at the casters'
// centre (the emitter wedges, accum and the ground truth see), split into --split K parts.
TechniqueInfo wedge_split_technique();

}  // namespace penumbra::shadows
