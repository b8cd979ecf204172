// glTF 2.0 scenes (.gltf and .glb) through tinygltf, behind a validation pass that refuses bad or
// hostile input with "FILE: OBJECT_PATH: problem" (design contract 5) instead of crashing.
#pragma once

#include <cstdint>
#include <filesystem>

#include "scene/scene.h"

namespace penumbra::scene {

// Bounds that keep a hostile file from exhausting memory. Exceeding one is a SceneError.
struct LoadLimits {
  std::uint64_t max_file_bytes = 512ull << 20;    // the .gltf / .glb, and each external file
  std::uint64_t max_buffer_bytes = 1ull << 30;    // all buffers' byteLength together, plus the
                                                  // zeros of accessors without a bufferView
  std::uint64_t max_triangles = 50'000'000;       // all mesh instances together
  std::uint64_t max_vertices = 100'000'000;       // all mesh vertices as loaded
  int max_json_depth = 64;                        // nesting of JSON arrays and objects
};

// Whether to add a floor (not a caster) under the scene's bounds. Auto adds one when the file
// brings no light, i.e. when the scene is staged with the default light, so its shadow shows.
enum class FloorMode { Auto, On, Off };

struct GltfOptions {
  LoadLimits limits;
  FloorMode floor = FloorMode::Auto;
};

// Loads the default scene of a glTF file (`scene`, else scenes[0], else every root node).
//
// What is read:
//  - Every mesh primitive with POSITION, in modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN
//    (POINTS and LINES* primitives are skipped with a warning). Indices of any allowed component
//    type (unsigned byte / short / int), or none. NORMAL when present; otherwise flat normals, as
//    the glTF spec requires (Meshes), so such primitives are un-indexed. Attributes may be float
//    or, as KHR_mesh_quantization allows, (normalized) integers; sparse accessors are applied.
//  - The triangle primitives of one glTF mesh that share a material become one scene::Mesh, so
//    adjacency sees across primitive boundaries within a material; each material's part is its
//    own Object (named "MESH [MATERIAL]" when a mesh has several), whose albedo is the material's
//    baseColorFactor (glTF's default material: white). Edges between parts of different
//    materials are boundary edges of each part, which the boundary policy of adjacency.h keeps
//    shadow volumes closed for. Textures are not read (image URIs are still checked).
//  - Node hierarchy with matrix or TRS transforms; Objects for each node that has a mesh, with its
//    world transform. The determinant of the world transform sets the winding (glTF spec,
//    Meshes): mirroring nodes (negative determinant) get their mesh's winding reversed, so front
//    faces stay counter-clockwise; singular transforms (zero scale) are skipped with a warning.
//    Skins and morph targets are ignored (bind pose, base shape).
//  - The first perspective camera and the first KHR_lights_punctual light met in depth-first node
//    order. Camera: eye, forward (-z) and up (+y) from the node; yfov, znear, zfar (a missing
//    zfar is set past the scene's bounds); the output's aspect ratio is used, not aspectRatio.
//    Light: position, direction (-z) and rect width axis (+x) from the node; colour; the glTF
//    intensity (candela / lux) is not used, since the Lambert model has no falloff: intensity 1.
//    Directional lights get a stand-in position 3 scene radii up the light from the centre.
//  - Without a camera: frame_camera() over the bounds; without a light: default_light().
//
// Area lights (glTF has none). The light's shape and size are, by increasing precedence, the
// scene default (sphere, radius 4% of the scene's bounding radius), the `extras` of the light
// definition in KHR_lights_punctual.lights[i], and the `extras` of the node carrying the light:
//     "extras": { "penumbra_area_light": { "shape": "sphere", "radius": 0.25 } }
//     "extras": { "penumbra_area_light": { "shape": "rect", "size": [1.0, 0.5] } }
// shape is "sphere" or "rect"; radius (sphere) and size [width, height] (rect) are positive
// numbers in scene units; each key is optional. The CLI's --light-* flags override all of these.
//
// What is refused (SceneError, non-zero exit in the CLI), each naming the glTF object path:
// JSON syntax or nesting deeper than max_json_depth; GLB container faults; wrong JSON types and
// missing required properties; references to objects that do not exist; accessors, sparse
// accessors and buffer views out of bounds; index values out of range; NaN or Inf in positions,
// normals, transforms, cameras, lights; buffers that are missing, unreadable, or whose size
// disagrees with byteLength; node graphs with cycles or nodes with two parents; unsupported
// extensionsRequired (supported: KHR_lights_punctual, KHR_mesh_quantization, and extensions that
// only touch materials or textures, which are not read); buffer and image URIs that are absolute,
// have a scheme other than data:, contain a ".." segment, or resolve (through symlinks) outside
// the glTF's own folder; anything over LoadLimits. Warnings (skipped primitives, cameras, nodes)
// go to Scene::warnings.
Scene load_gltf(const std::filesystem::path& file, const GltfOptions& options = {});

}  // namespace penumbra::scene
