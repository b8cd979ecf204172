// The glTF validator's parts (scene/gltf_validate.h), each called on its own on a small
// hand-built document: a valid piece passes, and a fault in it is refused with its exact object
// path and problem. The refusals through load_gltf are in test_gltf_refusals.cpp; these pin the
// wording of each part and the order validate_document runs them in.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "scene/error.h"
#include "scene/gltf_validate.h"
#include "tests/scene/gltf_builder.h"

using namespace penumbra::scene;
using namespace penumbra::scene::gltf_detail;
using penumbra::testing::base64;
using penumbra::testing::GltfBuilder;
using penumbra::testing::quad_file;

namespace {

// A context as load_gltf makes one for a .gltf file in the temp folder (no file is read unless a
// test names one).
struct Part {
  Container container;
  ValidateContext ctx{"doc.gltf", std::filesystem::canonical(std::filesystem::temp_directory_path()), &container, {}};
  Check c{ctx};
};

// "passed", or the refusal as "OBJECT_PATH | problem" (anything else thrown fails the test).
std::string outcome(const std::function<void()>& run) {
  try {
    run();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "doc.gltf");
    return e.object_path() + " | " + e.problem();
  }
  return "passed";
}

// The smallest valid document, with its buffer in a data URI so that nothing is read from disk.
json quad_doc() {
  GltfBuilder g = quad_file();
  g.set_buffer("");
  g.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(g.bin);
  return g.doc;
}

const json kAsset = {{"version", "2.0"}};

}  // namespace

// ---- Root: the frame, the asset, the extension lists

TEST(GltfValidatePart, Root) {
  Part t;
  EXPECT_EQ(outcome([&] { validate_root(t.c, quad_doc()); }), "passed");
  EXPECT_EQ(outcome([&] { validate_root(t.c, json::array({1, 2})); }), "(root) | expected a JSON object, got an array");
  EXPECT_EQ(outcome([&] { validate_root(t.c, {{"asset", kAsset}, {"meshes", {3}}}); }), "meshes[0] | expected an object, got an integer");
  EXPECT_EQ(outcome([&] { validate_root(t.c, {{"asset", kAsset}, {"nodes", {{{"name", 5}}}}}); }),
            "nodes[0].name | expected a string, got an integer");
  // Extension objects are checked before the asset, anywhere in the document.
  EXPECT_EQ(outcome([&] { validate_root(t.c, {{"nodes", {{{"extensions", {{"EXT_x", 1}}}}}}}); }),
            "nodes[0].extensions.EXT_x | expected an object, got an integer");
  EXPECT_EQ(outcome([&] { validate_root(t.c, {{"nodes", json::array()}}); }), "(root) | missing required property 'asset'");
}

TEST(GltfValidatePart, Asset) {
  Part t;
  EXPECT_EQ(outcome([&] { validate_asset(t.c, {{"asset", {{"version", "2.1"}, {"minVersion", "2.0"}}}}); }), "passed");
  EXPECT_EQ(outcome([&] { validate_asset(t.c, {{"asset", {{"version", "1.0"}}}}); }),
            "asset.version | glTF 2.x is needed, the file says \"1.0\"");
  EXPECT_EQ(outcome([&] { validate_asset(t.c, {{"asset", {{"version", "2.0"}, {"minVersion", "2.1"}}}}); }),
            "asset.minVersion | the file needs glTF 2.1, this loader reads 2.0");
}

TEST(GltfValidatePart, ExtensionLists) {
  Part t;
  const json supported = {{"extensionsRequired", {"KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_texture_transform"}}};
  EXPECT_EQ(outcome([&] { validate_extension_lists(t.c, supported); }), "passed");
  EXPECT_EQ(outcome([&] { validate_extension_lists(t.c, {{"extensionsRequired", {"KHR_draco_mesh_compression"}}}); }),
            "extensionsRequired[0] | unsupported required extension 'KHR_draco_mesh_compression'");
  EXPECT_EQ(outcome([&] { validate_extension_lists(t.c, {{"extensionsUsed", {"KHR_x", 1}}}); }),
            "extensionsUsed[1] | expected a string, got an integer");
}

// ---- Buffers, bufferViews, accessors

TEST(GltfValidatePart, Buffers) {
  Part t;
  std::uint64_t data_bytes = 0;
  std::vector<std::uint64_t> bytes;
  EXPECT_EQ(outcome([&] { bytes = validate_buffers(t.c, quad_doc(), data_bytes); }), "passed");
  EXPECT_EQ(bytes, std::vector<std::uint64_t>{60});
  EXPECT_EQ(data_bytes, 60u);

  const json zero = {{"buffers", {{{"byteLength", 0}}}}};
  EXPECT_EQ(outcome([&] { validate_buffers(t.c, zero, data_bytes); }), "buffers[0].byteLength | must be in 1..2147483647, got 0");
  const json short_uri = {{"buffers", {{{"byteLength", 4}, {"uri", "data:application/octet-stream;base64,AAA="}}}}};
  EXPECT_EQ(outcome([&] { validate_buffers(t.c, short_uri, data_bytes); }),
            "buffers[0].uri | data URI holds 2 bytes, but byteLength is 4");

  // The limit counts what came before (data_bytes) too.
  t.ctx.limits.max_buffer_bytes = 100;
  data_bytes = 50;
  EXPECT_EQ(outcome([&] { validate_buffers(t.c, quad_doc(), data_bytes); }), "buffers[0] | buffers total 110 bytes, over the limit of 100");
}

TEST(GltfValidatePart, BuffersInAGlbBinChunk) {
  Part t;
  const std::vector<std::uint8_t> bin(12, 0);
  const json doc = {{"buffers", {{{"byteLength", 12}}}}};
  std::uint64_t data_bytes = 0;
  EXPECT_EQ(outcome([&] { validate_buffers(t.c, doc, data_bytes); }),
            "buffers[0] | has no uri (only a .glb's first buffer may live in its BIN chunk)");
  t.container.glb = true;
  EXPECT_EQ(outcome([&] { validate_buffers(t.c, doc, data_bytes); }), "buffers[0] | refers to the GLB BIN chunk, but the file has none");
  t.container.has_bin = true;
  t.container.bin = bin;
  EXPECT_EQ(outcome([&] { validate_buffers(t.c, doc, data_bytes); }), "passed");
  const json longer = {{"buffers", {{{"byteLength", 16}}}}};
  EXPECT_EQ(outcome([&] { validate_buffers(t.c, longer, data_bytes); }),
            "buffers[0].byteLength | 16 does not match the BIN chunk's 12 bytes");
}

TEST(GltfValidatePart, BufferViews) {
  Part t;
  const json doc = {{"bufferViews", {{{"buffer", 0}, {"byteOffset", 4}, {"byteLength", 12}, {"byteStride", 12}, {"target", 34962}}}}};
  const std::vector<std::uint64_t> buffer_bytes = {16};
  std::vector<ViewLayout> views;
  EXPECT_EQ(outcome([&] { views = validate_buffer_views(t.c, doc, buffer_bytes); }), "passed");
  ASSERT_EQ(views.size(), 1u);
  EXPECT_EQ(views[0].bytes, 12u);
  EXPECT_EQ(views[0].stride, 12u);

  const std::vector<std::uint64_t> smaller = {15};
  EXPECT_EQ(outcome([&] { validate_buffer_views(t.c, doc, smaller); }),
            "bufferViews[0] | byteOffset 4 + byteLength 12 runs past the end of buffers[0] (15 bytes)");
  EXPECT_EQ(outcome([&] { validate_buffer_views(t.c, doc, {}); }), "bufferViews[0].buffer | refers to buffers[0], but there are 0 buffers");
  const json odd_stride = {{"bufferViews", {{{"buffer", 0}, {"byteLength", 12}, {"byteStride", 6}}}}};
  EXPECT_EQ(outcome([&] { validate_buffer_views(t.c, odd_stride, buffer_bytes); }), "bufferViews[0].byteStride | must be a multiple of 4, got 6");
}

TEST(GltfValidatePart, Accessors) {
  Part t;
  const std::vector<ViewLayout> views = {{48, 0}};
  const json doc = {{"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}}}}};
  std::uint64_t data_bytes = 0;
  std::vector<AccessorLayout> acc;
  EXPECT_EQ(outcome([&] { acc = validate_accessors(t.c, doc, views, data_bytes); }), "passed");
  ASSERT_EQ(acc.size(), 1u);
  EXPECT_EQ(acc[0].count, 4u);
  EXPECT_EQ(acc[0].component_type, 5126);
  EXPECT_EQ(acc[0].type, "VEC3");
  EXPECT_EQ(data_bytes, 0u);  // the bytes are the buffer's, counted there

  json bad = doc;
  bad["accessors"][0]["count"] = 0;
  EXPECT_EQ(outcome([&] { validate_accessors(t.c, bad, views, data_bytes); }), "accessors[0].count | must be in 1..2147483647, got 0");
  bad["accessors"][0]["count"] = 5;
  EXPECT_EQ(outcome([&] { validate_accessors(t.c, bad, views, data_bytes); }),
            "accessors[0] | 5 elements of 12 bytes (stride 12) from byteOffset 0 need 60 bytes, but bufferViews[0] has 48");
}

TEST(GltfValidatePart, ZeroFilledAccessorsCountAgainstTheBufferLimit) {
  Part t;
  t.ctx.limits.max_buffer_bytes = 100;
  const json doc = {{"accessors", {{{"componentType", 5126}, {"count", 4}, {"type", "VEC3"}}}}};
  std::uint64_t data_bytes = 52;
  EXPECT_EQ(outcome([&] { validate_accessors(t.c, doc, {}, data_bytes); }), "passed");
  EXPECT_EQ(data_bytes, 100u);
  EXPECT_EQ(outcome([&] { validate_accessors(t.c, doc, {}, data_bytes); }),
            "accessors[0] | 4 zero-filled elements take the data over the limit of 100 bytes");
}

TEST(GltfValidatePart, SparseAccessors) {
  Part t;
  const std::vector<ViewLayout> views = {{48, 0}, {4, 0}};
  json doc = {{"accessors",
               {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
                 {"sparse", {{"count", 1}, {"indices", {{"bufferView", 1}, {"componentType", 5125}}}, {"values", {{"bufferView", 0}}}}}}}}};
  std::uint64_t data_bytes = 0;
  EXPECT_EQ(outcome([&] { validate_accessors(t.c, doc, views, data_bytes); }), "passed");
  doc["accessors"][0]["sparse"]["count"] = 2;
  EXPECT_EQ(outcome([&] { validate_accessors(t.c, doc, views, data_bytes); }),
            "accessors[0].sparse.indices | 2 elements of 4 bytes from byteOffset 0 run past the end of bufferViews[1] (4 bytes)");
}

// ---- Meshes

TEST(GltfValidatePart, Meshes) {
  Part t;
  const std::vector<AccessorLayout> acc = {{4, 5126, "VEC3"}, {6, 5123, "SCALAR"}, {3, 5126, "VEC3"}, {4, 5126, "VEC2"}};
  auto mesh = [](json primitive) { return json{{"meshes", {{{"primitives", {primitive}}}}}}; };
  const json good = {{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 3}}}, {"indices", 1}, {"mode", 4}, {"targets", {{{"POSITION", 0}}}}};
  EXPECT_EQ(outcome([&] { validate_meshes(t.c, mesh(good), acc); }), "passed");

  EXPECT_EQ(outcome([&] { validate_meshes(t.c, mesh({{"attributes", {{"POSITION", 3}}}}), acc); }),
            "meshes[0].primitives[0].attributes.POSITION | accessors[3] has type VEC2, POSITION needs VEC3");
  EXPECT_EQ(outcome([&] { validate_meshes(t.c, mesh({{"attributes", {{"NORMAL", 2}, {"POSITION", 0}}}}), acc); }),
            "meshes[0].primitives[0].attributes.POSITION | accessors[0] has 4 elements, but NORMAL has 3 (all attributes must have the same "
            "count)");
  EXPECT_EQ(outcome([&] { validate_meshes(t.c, mesh({{"attributes", {{"POSITION", 0}}}, {"indices", 0}}), acc); }),
            "meshes[0].primitives[0].indices | accessors[0] has type VEC3, indices need SCALAR");
  EXPECT_EQ(outcome([&] { validate_meshes(t.c, mesh({{"attributes", {{"POSITION", 0}}}, {"targets", {{{"POSITION", 9}}}}}), acc); }),
            "meshes[0].primitives[0].targets[0].POSITION | refers to accessors[9], but there are 4 accessors");
  EXPECT_EQ(outcome([&] { validate_meshes(t.c, mesh({{"attributes", {{"POSITION", 0}}}, {"material", 0}}), acc); }),
            "meshes[0].primitives[0].material | refers to materials[0], but there are 0 materials");
  EXPECT_EQ(outcome([&] { validate_meshes(t.c, {{"meshes", {{{"primitives", json::array()}}}}}, acc); }),
            "meshes[0].primitives | must not be empty");
}

// ---- Lights and cameras

TEST(GltfValidatePart, Lights) {
  Part t;
  auto lights = [](json list) { return json{{"extensions", {{"KHR_lights_punctual", {{"lights", list}}}}}}; };
  std::size_t n = 7;
  EXPECT_EQ(outcome([&] { n = validate_lights(t.c, {{"asset", kAsset}}); }), "passed");
  EXPECT_EQ(n, 0u);
  const json good = lights({{{"type", "point"}, {"color", {1, 0.5, 0}}, {"intensity", 10}, {"range", 5}},
                            {{"type", "spot"}, {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}},
                            {{"type", "point"}, {"extras", {{"penumbra_area_light", {{"shape", "sphere"}, {"radius", 0.2}}}}}}});
  EXPECT_EQ(outcome([&] { n = validate_lights(t.c, good); }), "passed");
  EXPECT_EQ(n, 3u);

  EXPECT_EQ(outcome([&] { validate_lights(t.c, lights({{{"type", "spot"}, {"spot", {{"innerConeAngle", 0.6}, {"outerConeAngle", 0.5}}}}})); }),
            "extensions.KHR_lights_punctual.lights[0].spot | innerConeAngle must be smaller than outerConeAngle");
  EXPECT_EQ(outcome([&] { validate_lights(t.c, lights({{{"type", "point"}, {"range", 0}}})); }),
            "extensions.KHR_lights_punctual.lights[0].range | must be positive");
  EXPECT_EQ(outcome([&] { validate_lights(t.c, lights({{{"type", "point"}, {"extras", {{"penumbra_area_light", {{"size", {1, 0}}}}}}}})); }),
            "extensions.KHR_lights_punctual.lights[0].extras.penumbra_area_light.size | width and height must be positive");
}

TEST(GltfValidatePart, Cameras) {
  Part t;
  const json good = {{"cameras",
                      {{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100}, {"aspectRatio", 1.5}}}},
                       {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}}}}}}};
  EXPECT_EQ(outcome([&] { validate_cameras(t.c, good); }), "passed");
  json bad = good;
  bad["cameras"][0]["perspective"]["zfar"] = 0.05;
  EXPECT_EQ(outcome([&] { validate_cameras(t.c, bad); }), "cameras[0].perspective.zfar | must be greater than znear");
  bad = good;
  bad["cameras"][1]["orthographic"].erase("ymag");
  EXPECT_EQ(outcome([&] { validate_cameras(t.c, bad); }), "cameras[1].orthographic | missing required property 'ymag'");
}

// ---- Materials, textures, samplers, skins, animations, images

TEST(GltfValidatePart, Materials) {
  Part t;
  json doc = {{"materials",
               {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0.5, 0.5, 1}}, {"baseColorTexture", {{"index", 0}}}}},
                 {"normalTexture", {{"index", 0}, {"scale", 2}}},
                 {"alphaMode", "MASK"},
                 {"doubleSided", true}}}},
              {"textures", {json::object()}}};
  EXPECT_EQ(outcome([&] { validate_materials(t.c, doc); }), "passed");
  doc["materials"][0]["occlusionTexture"] = {{"index", 1}};
  EXPECT_EQ(outcome([&] { validate_materials(t.c, doc); }), "materials[0].occlusionTexture.index | refers to textures[1], but there is 1 textures");
  doc["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 1.5;
  EXPECT_EQ(outcome([&] { validate_materials(t.c, doc); }),
            "materials[0].pbrMetallicRoughness.metallicFactor | must be in [0, 1], got 1.5");
}

TEST(GltfValidatePart, TexturesAndSamplers) {
  Part t;
  const json doc = {{"textures", {{{"sampler", 0}, {"source", 0}}}},
                    {"samplers", {{{"magFilter", 9729}, {"wrapS", 10497}}}},
                    {"images", {{{"uri", "data:image/png;base64,AAAA"}}}}};
  EXPECT_EQ(outcome([&] { validate_textures(t.c, doc); }), "passed");
  EXPECT_EQ(outcome([&] { validate_samplers(t.c, doc); }), "passed");
  EXPECT_EQ(outcome([&] { validate_textures(t.c, {{"textures", {{{"source", 0}}}}}); }), "textures[0].source | refers to images[0], but there are 0 images");
  EXPECT_EQ(outcome([&] { validate_samplers(t.c, {{"samplers", {{{"minFilter", -1}}}}}); }),
            "samplers[0].minFilter | must be in 0..2147483647, got -1");
}

TEST(GltfValidatePart, SkinsAndAnimations) {
  Part t;
  json doc = {{"nodes", {json::object(), json::object()}},
              {"accessors", {json::object(), json::object()}},
              {"skins", {{{"joints", {0, 1}}, {"inverseBindMatrices", 0}, {"skeleton", 0}}}},
              {"animations",
               {{{"samplers", {{{"input", 0}, {"output", 1}, {"interpolation", "LINEAR"}}}},
                 {"channels", {{{"sampler", 0}, {"target", {{"node", 1}, {"path", "rotation"}}}}}}}}}};
  EXPECT_EQ(outcome([&] { validate_skins(t.c, doc); }), "passed");
  EXPECT_EQ(outcome([&] { validate_animations(t.c, doc); }), "passed");
  doc["skins"][0]["joints"] = json::array();
  EXPECT_EQ(outcome([&] { validate_skins(t.c, doc); }), "skins[0].joints | must not be empty");
  doc["animations"][0]["channels"][0]["sampler"] = 1;
  EXPECT_EQ(outcome([&] { validate_animations(t.c, doc); }),
            "animations[0].channels[0].sampler | refers to samplers[1], but there is 1 samplers");
}

TEST(GltfValidatePart, Images) {
  Part t;
  const json good = {{"bufferViews", {json::object()}},
                     {"images", {{{"bufferView", 0}, {"mimeType", "image/png"}}, {{"uri", "data:image/png;base64,AAAA"}}}}};
  EXPECT_EQ(outcome([&] { validate_images(t.c, good); }), "passed");
  EXPECT_EQ(outcome([&] { validate_images(t.c, {{"images", {{{"uri", "a.png"}, {"bufferView", 0}}}}}); }),
            "images[0] | has both uri and bufferView");
  EXPECT_EQ(outcome([&] { validate_images(t.c, {{"images", {{{"bufferView", 0}}}}}); }),
            "images[0].bufferView | refers to bufferViews[0], but there are 0 bufferViews");
  // Not read, but confined all the same.
  EXPECT_EQ(outcome([&] { validate_images(t.c, {{"images", {{{"uri", "../secret.png"}}}}}); }),
            "images[0].uri | '../secret.png' has a '..' segment: only files inside the glTF's folder are allowed");
}

// ---- Nodes and scenes

TEST(GltfValidatePart, Nodes) {
  Part t;
  const json good = {{"nodes",
                      {{{"children", {1, 2}}, {"translation", {0, 1, 0}}},
                       {{"rotation", {0, 0, 0, 1}}},
                       {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}},
                        {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}}}};
  std::vector<std::int64_t> parent;
  EXPECT_EQ(outcome([&] { parent = validate_nodes(t.c, good, 1); }), "passed");
  EXPECT_EQ(parent, (std::vector<std::int64_t>{-1, 0, 0}));

  EXPECT_EQ(outcome([&] { validate_nodes(t.c, good, 0); }),
            "nodes[2].extensions.KHR_lights_punctual.light | refers to lights[0], but there are 0 lights");
  const json cycle = {{"nodes", {{{"children", {1}}}, {{"children", {2}}}, {{"children", {0}}}}}};
  EXPECT_EQ(outcome([&] { validate_nodes(t.c, cycle, 0); }),
            "nodes[2].children[0] | node graph has a cycle: nodes[2] -> nodes[0] -> nodes[1] -> nodes[2]");
  const json two_parents = {{"nodes", {{{"children", {1, 2}}}, {{"children", {3}}}, {{"children", {3}}}, json::object()}}};
  EXPECT_EQ(outcome([&] { validate_nodes(t.c, two_parents, 0); }),
            "nodes[2].children[0] | nodes[3] already has the parent nodes[1] (glTF nodes form strict trees)");
  const json zero_rotation = {{"nodes", {{{"rotation", {0, 0, 0, 0}}}}}};
  EXPECT_EQ(outcome([&] { validate_nodes(t.c, zero_rotation, 0); }), "nodes[0].rotation | is not a unit quaternion");
}

TEST(GltfValidatePart, Scenes) {
  Part t;
  const std::vector<std::int64_t> parent = {-1, 0, -1};
  EXPECT_EQ(outcome([&] { validate_scenes(t.c, {{"scenes", {{{"nodes", {0, 2}}}}}, {"scene", 0}}, parent); }), "passed");
  EXPECT_EQ(outcome([&] { validate_scenes(t.c, {{"scenes", {{{"nodes", {0, 1}}}}}}, parent); }),
            "scenes[0].nodes[1] | nodes[1] is not a root node (its parent is nodes[0])");
  EXPECT_EQ(outcome([&] { validate_scenes(t.c, {{"scenes", {{{"nodes", {2, 2}}}}}}, parent); }),
            "scenes[0].nodes[1] | nodes[2] is listed twice");
  EXPECT_EQ(outcome([&] { validate_scenes(t.c, {{"scene", 0}}, parent); }), "scene | refers to a scene, but the file has no scenes");
}

// ---- The whole: the parts in order, the first fault in that order wins

TEST(GltfValidatePart, DocumentRunsThePartsInOrder) {
  Part t;
  std::vector<std::string> warnings;
  EXPECT_EQ(outcome([&] { validate_document(quad_doc(), t.ctx, warnings); }), "passed");
  EXPECT_TRUE(warnings.empty());

  // The parts by hand, feeding each what the earlier ones found, agree with the whole.
  const json doc = quad_doc();
  EXPECT_EQ(outcome([&] {
              validate_root(t.c, doc);
              std::uint64_t data_bytes = 0;
              const auto buffer_bytes = validate_buffers(t.c, doc, data_bytes);
              const auto views = validate_buffer_views(t.c, doc, buffer_bytes);
              validate_meshes(t.c, doc, validate_accessors(t.c, doc, views, data_bytes));
              validate_scenes(t.c, doc, validate_nodes(t.c, doc, validate_lights(t.c, doc)));
            }),
            "passed");

  // A node fault and an accessor fault: accessors are checked first, whatever the JSON order.
  json two = quad_doc();
  two["nodes"][0]["mesh"] = 4;
  two["accessors"][1]["count"] = -1;
  EXPECT_EQ(outcome([&] { validate_document(two, t.ctx, warnings); }), "accessors[1].count | must be in 1..2147483647, got -1");
  two["accessors"][1]["count"] = 6;
  EXPECT_EQ(outcome([&] { validate_document(two, t.ctx, warnings); }), "nodes[0].mesh | refers to meshes[4], but there is 1 meshes");

  json animated = quad_doc();
  animated["animations"] = {{{"samplers", {{{"input", 0}, {"output", 0}}}}, {"channels", {{{"sampler", 0}, {"target", {{"path", "scale"}}}}}}}};
  EXPECT_EQ(outcome([&] { validate_document(animated, t.ctx, warnings); }), "passed");
  EXPECT_EQ(warnings, std::vector<std::string>{"doc.gltf: animations ignored (rest pose)"});
}
