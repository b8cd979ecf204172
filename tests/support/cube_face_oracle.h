// GL 4.6 table 8.19 written out in double, for tests that check cube-map lookups against an
// oracle of their own: the face and (s, t) in [0, 1] of a direction (ties to X, then Y).
#pragma once

#include <cmath>

#include <glm/vec3.hpp>

namespace penumbra::testing_support {

struct FaceST {
  int face;
  double s, t;
};

inline FaceST face_of(glm::dvec3 d) {
  const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
  if (ax >= ay && ax >= az) return d.x >= 0 ? FaceST{0, 0.5 * (-d.z / ax + 1), 0.5 * (-d.y / ax + 1)} : FaceST{1, 0.5 * (d.z / ax + 1), 0.5 * (-d.y / ax + 1)};
  if (ay >= az) return d.y >= 0 ? FaceST{2, 0.5 * (d.x / ay + 1), 0.5 * (d.z / ay + 1)} : FaceST{3, 0.5 * (d.x / ay + 1), 0.5 * (-d.z / ay + 1)};
  return d.z >= 0 ? FaceST{4, 0.5 * (d.x / az + 1), 0.5 * (-d.y / az + 1)} : FaceST{5, 0.5 * (-d.x / az + 1), 0.5 * (-d.y / az + 1)};
}

}  // namespace penumbra::testing_support
