// meshoptimizer's simplifier on the welded, degenerate-free mesh, then a compacted vertex buffer.
#include "scene/simplify.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <meshoptimizer.h>

#include "scene/prepare.h"

namespace penumbra::scene {

SimplifiedCaster simplify_caster(const Mesh& m, float ratio, float max_relative_error) {
  if (!(ratio > 0.0f && ratio <= 1.0f))
    throw std::invalid_argument("simplify_caster: ratio must be in (0, 1], got " + std::to_string(ratio));
  if (!(max_relative_error >= 0.0f && std::isfinite(max_relative_error)))
    throw std::invalid_argument("simplify_caster: max_relative_error must be finite and >= 0");
  const PreparedMesh p = prepare_mesh(m);
  SimplifiedCaster out;
  out.mesh.name = m.name + "_simplified";
  if (p.triangles.empty()) return out;

  const std::size_t target_triangles =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(static_cast<double>(ratio) * static_cast<double>(p.triangle_count()))));
  std::vector<std::uint32_t> idx(p.triangles.size());
  float rel_error = 0.0f;
  const std::size_t count = meshopt_simplify(idx.data(), p.triangles.data(), p.triangles.size(), &p.positions[0].x,
                                             p.positions.size(), sizeof(glm::vec3), target_triangles * 3,
                                             max_relative_error, 0, &rel_error);
  idx.resize(count);

  // Compact: keep only the vertices the simplified triangles use, in order of first use.
  std::vector<std::uint32_t> map(p.positions.size(), 0xFFFFFFFFu);
  for (std::uint32_t& i : idx) {
    if (map[i] == 0xFFFFFFFFu) {
      map[i] = static_cast<std::uint32_t>(out.mesh.positions.size());
      out.mesh.positions.push_back(p.positions[i]);
    }
    i = map[i];
  }
  out.mesh.indices = std::move(idx);
  compute_normals(out.mesh);
  out.error = rel_error * meshopt_simplifyScale(&p.positions[0].x, p.positions.size(), sizeof(glm::vec3));
  return out;
}

}  // namespace penumbra::scene
