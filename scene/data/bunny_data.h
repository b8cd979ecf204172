// The Stanford bunny's vertices and triangles as shipped by the npm package `bunny` 1.0.1
// (Stanford 3D Scanning Repository), embedded by scene/bunny.cpp. Generated data: see
// bunny_to_cpp.js beside this file.
#pragma once

#include <cstddef>
#include <cstdint>

namespace penumbra::scene::data {

inline constexpr std::size_t bunny_vertex_count = 1839;
inline constexpr std::size_t bunny_triangle_count = 3674;
extern const float bunny_positions[bunny_vertex_count * 3];        // x, y, z; y up
extern const std::uint16_t bunny_triangles[bunny_triangle_count * 3];  // counter-clockwise outside

}  // namespace penumbra::scene::data
