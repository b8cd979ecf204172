// Writes the seed corpus of fuzz_gltf (tests/fuzz/corpus/gltf/) from the files the scene tests
// build (tests/scene/gltf_builder.h, test_gltf_refusals.cpp): valid files and refused ones,
// each prefixed with fuzz_gltf's mode byte (bit 0: GLB; else .gltf, then NUL, then b.bin).
// Not part of any build; regenerate with
//   g++ -std=c++20 -I. tests/fuzz/make_gltf_seeds.cpp -o /tmp/make_gltf_seeds && /tmp/make_gltf_seeds tests/fuzz/corpus/gltf
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "tests/scene/gltf_builder.h"

using namespace penumbra::testing;
namespace fs = std::filesystem;

namespace {

fs::path out_dir;

void seed(const std::string& name, std::uint8_t mode, const std::vector<std::uint8_t>& body) {
  std::vector<std::uint8_t> b{mode};
  b.insert(b.end(), body.begin(), body.end());
  write_bytes(out_dir / name, b);
}
std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

// .gltf text, NUL, b.bin: the buffer refers to "b.bin".
void gltf_seed(const std::string& name, GltfBuilder g, std::uint8_t floor = 0) {
  g.set_buffer("b.bin");
  std::vector<std::uint8_t> body = bytes(g.doc.dump());
  body.push_back(0);
  body.insert(body.end(), g.bin.begin(), g.bin.end());
  seed(name + ".gltf-bin", static_cast<std::uint8_t>(floor << 1), body);
}
void doc_seed(const std::string& name, const json& doc, const std::vector<std::uint8_t>& bin) {
  std::vector<std::uint8_t> body = bytes(doc.dump());
  body.push_back(0);
  body.insert(body.end(), bin.begin(), bin.end());
  seed(name + ".gltf-bin", 0, body);
}
void glb_seed(const std::string& name, GltfBuilder g) { seed(name + ".glb", 1, g.glb_bytes()); }
void embedded_seed(const std::string& name, GltfBuilder g) {
  g.set_buffer("");
  g.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(g.bin);
  seed(name + ".gltf", 0, bytes(g.doc.dump()));
}

// The leaf-mutation sweep's base file: hierarchy, camera, light, sparse, materials.
GltfBuilder rich_file() {
  GltfBuilder g = quad_file();
  const std::uint16_t which = 1;
  const glm::vec3 v(0.5f);
  const int iv = g.view(g.append(&which, 2), 2), vv = g.view(g.append(&v, 12), 12);
  g.doc["accessors"][0]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", 5123}}}, {"values", {{"bufferView", vv}}}};
  g.doc["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0.5, 0.5, 1}}}}}});
  g.doc["meshes"][0]["primitives"][0]["material"] = 0;
  g.doc["meshes"][0]["primitives"][0]["mode"] = 4;
  g.doc["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.1}, {"zfar", 100}}}}});
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array({{{"type", "spot"}, {"spot", {{"outerConeAngle", 0.5}}}}});
  g.doc["extensionsUsed"] = json::array({"KHR_lights_punctual"});
  g.doc["nodes"] = json::array({{{"children", {1, 2}}, {"translation", {0, 1, 0}}},
                                {{"mesh", 0}, {"rotation", {0, 0, 0, 1}}, {"scale", {1, 2, 1}}},
                                {{"camera", 0}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}},
                                 {"extras", {{"penumbra_area_light", {{"shape", "rect"}, {"size", {1, 1}}}}}}}});
  g.scene({0});
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  out_dir = argv[1];
  fs::create_directories(out_dir);

  // Valid files.
  gltf_seed("quad", quad_file());
  gltf_seed("quad-floor-on", quad_file(), 1);
  gltf_seed("quad-floor-off", quad_file(), 2);
  glb_seed("quad", quad_file());
  embedded_seed("quad", quad_file());
  gltf_seed("rich", rich_file());
  glb_seed("rich", rich_file());
  {
    GltfBuilder g;   // a strip and a fan, byte indices, normals, a mirroring node
    const std::vector<glm::vec3> n(4, glm::vec3(0, 0, 1));
    const int pos = g.vec3s(quad_positions()), nrm = g.vec3s(n);
    g.mesh(pos, g.indices(std::vector<std::uint8_t>{0, 1, 3, 2}), nrm, 5);
    g.mesh(pos, g.indices(std::vector<std::uint32_t>{0, 1, 2, 3}), -1, 6);
    g.node({{"mesh", 0}, {"scale", {-1, 1, 1}}});
    g.node({{"mesh", 1}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2, 0, 0, 1}}});
    g.scene({0, 1});
    gltf_seed("strip-fan", g);
  }
  {
    GltfBuilder g;   // a closed tetrahedron, unindexed points and lines skipped
    const std::vector<glm::vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const int pos = g.vec3s(p);
    g.mesh(pos, g.indices(std::vector<std::uint16_t>{0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3}));
    g.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", pos}}}, {"mode", 0}});
    g.doc["meshes"][0]["primitives"].push_back({{"attributes", {{"POSITION", pos}}}, {"mode", 1}});
    g.node({{"mesh", 0}});
    g.scene({0});
    gltf_seed("tetra-points-lines", g);
  }

  // Refused files (test_gltf_refusals.cpp).
  {
    GltfBuilder g = quad_file();
    g.doc["accessors"][0]["count"] = 5;
    gltf_seed("refused-accessor-past-view", g);
  }
  {
    GltfBuilder g;
    g.mesh(g.vec3s(quad_positions()), g.indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 9}));
    g.node({{"mesh", 0}});
    g.scene({0});
    gltf_seed("refused-index-out-of-range", g);
  }
  {
    GltfBuilder g;
    std::vector<glm::vec3> p = quad_positions();
    p[1].y = std::numeric_limits<float>::quiet_NaN();
    g.mesh(g.vec3s(p), g.indices(quad_indices()));
    g.node({{"mesh", 0}});
    g.scene({0});
    glb_seed("refused-nan-position", g);
  }
  {
    GltfBuilder g = quad_file();
    g.doc["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {2}}}, {{"children", {0}}}});
    gltf_seed("refused-cycle", g);
    g.doc["nodes"] = json::array({{{"children", {1, 2}}}, {{"children", {3}}}, {{"children", {3}}}, {{"mesh", 0}}});
    gltf_seed("refused-two-parents", g);
    g = quad_file();
    g.doc["nodes"] = json::array({{{"scale", {1e30, 1e30, 1e30}}, {"children", {1}}}, {{"mesh", 0}, {"scale", {1e30, 1e30, 1e30}}}});
    gltf_seed("refused-transform-inf", g);
    g = quad_file();
    g.doc["extensionsRequired"] = json::array({"KHR_draco_mesh_compression"});
    gltf_seed("refused-required-extension", g);
  }
  {
    GltfBuilder g = quad_file();
    g.set_buffer("../b.bin");
    doc_seed("refused-uri-escapes", g.doc, g.bin);
    g.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@";
    seed("refused-bad-data-uri.gltf", 0, bytes(g.doc.dump()));
    g.doc["buffers"][0]["uri"] = "b.bin";
    g.doc["buffers"][0]["byteLength"] = 64;   // the file has 60 bytes
    doc_seed("refused-buffer-size", g.doc, g.bin);
    g.doc["buffers"][0]["byteLength"] = 60;
    g.doc["accessors"][0]["count"] = 4000000000LL;
    doc_seed("refused-huge-count", g.doc, g.bin);
  }
  {
    std::string deep = "{\"asset\":{\"version\":\"2.0\"},\"extras\":";
    for (int i = 0; i < 80; ++i) deep += "[";
    for (int i = 0; i < 80; ++i) deep += "]";
    deep += "}";
    seed("refused-json-deep.gltf", 0, bytes(deep));
    seed("refused-not-json.gltf", 0, bytes("{\"asset\": {\"version\": \"2.0\"}, oops"));
    // A number past double's range: nlohmann throws out_of_range there (bench/FUZZ.md, finding 5).
    seed("refused-number-overflow.gltf", 0, bytes("{\"asset\": {\"version\": \"2.0\"}, \"extras\": [1e430]}"));
  }
  {
    std::vector<std::uint8_t> b = quad_file().glb_bytes();
    b[4] = 1;   // version 1
    seed("refused-glb-version.glb", 1, b);
    b = quad_file().glb_bytes();
    b.resize(b.size() - 9);
    seed("refused-glb-truncated.glb", 1, b);
  }
  return 0;
}
