// A Depth32F shadow map for shader tests: a smooth depth wave with holes (depth 1: no
// occluder), so filters see lit, shadowed and partly shadowed footprints.
#pragma once

#include <cmath>

#include <glm/vec4.hpp>

#include "pipeline/texture.h"

namespace penumbra::testing_support {

inline Texture2D wavy_shadow_map(int n) {
  Texture2D m(TextureFormat::Depth32F, n, n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float fx = static_cast<float>(x) / static_cast<float>(n), fy = static_cast<float>(y) / static_cast<float>(n);
      float d = 0.5f + 0.3f * std::sin(9.0f * fx) * std::cos(7.0f * fy);
      if ((x / 7 + y / 5) % 4 == 0) d = 1.0f;   // holes: no occluder
      m.set(x, y, glm::vec4(d));
    }
  return m;
}

}  // namespace penumbra::testing_support
