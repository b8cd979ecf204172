// Bunny mesh from the embedded data: uniform scale and placement computed in double, so that the
// float results land exactly on y = 0 and y = bunny_height.
#include "scene/bunny.h"

#include <algorithm>

#include "scene/data/bunny_data.h"

namespace penumbra::scene {

Mesh make_bunny_mesh() {
  using namespace data;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < bunny_vertex_count; ++i)
    for (std::size_t k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], double(bunny_positions[i * 3 + k]));
      hi[k] = std::max(hi[k], double(bunny_positions[i * 3 + k]));
    }
  // (hi - lo) * s is within an ulp of 5 in double, far below half a float ulp: it rounds to 5.0f.
  const double s = double(bunny_height) / (hi[1] - lo[1]);
  const double origin[3] = {0.5 * (lo[0] + hi[0]), lo[1], 0.5 * (lo[2] + hi[2])};
  Mesh m;
  m.name = "bunny";
  m.positions.reserve(bunny_vertex_count);
  for (std::size_t i = 0; i < bunny_vertex_count; ++i) {
    float p[3];
    for (std::size_t k = 0; k < 3; ++k) p[k] = static_cast<float>((double(bunny_positions[i * 3 + k]) - origin[k]) * s);
    m.positions.emplace_back(p[0], p[1], p[2]);
  }
  m.indices.assign(bunny_triangles, bunny_triangles + bunny_triangle_count * 3);
  compute_normals(m);
  return m;
}

}  // namespace penumbra::scene
