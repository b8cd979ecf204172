// Every refusal of the glTF loader (scene/gltf.h, issue item 2): bad or hostile files, written
// by the tests, each must give a SceneError "FILE: OBJECT_PATH: problem" — never a crash, a hang
// or another exception — including URIs that try to leave the glTF's folder and size bombs.
// Ends with mutation sweeps over a valid file: every outcome is a load or a SceneError.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "scene/error.h"
#include "scene/gltf.h"
#include "tests/scene/gltf_builder.h"

using namespace penumbra::scene;
using namespace penumbra::testing;
namespace fs = std::filesystem;

namespace {

std::string outcome(const fs::path& file, const GltfOptions& o = {}) {
  try {
    load_gltf(file, o);
  } catch (const SceneError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("NOT A SceneError: ") + e.what();
  }
  return "loaded";
}

// The message starts with the file and the object path and names the problem.
void expect_refused(const fs::path& file, const std::string& object_path, const std::string& problem, const GltfOptions& o = {}) {
  const std::string msg = outcome(file, o);
  const std::string head = file.string() + ": " + object_path + ": ";
  EXPECT_EQ(msg.rfind(head, 0), 0u) << "message: " << msg << "\nexpected start: " << head;
  EXPECT_NE(msg.find(problem), std::string::npos) << "message: " << msg << "\nexpected problem: " << problem;
}

fs::path write(GltfBuilder g, const ScratchDir& dir, const std::string& name = "bad") { return g.write_gltf(dir.path(), name); }

}  // namespace

// ---- Out of bounds and out of range

TEST(GltfRefusal, AccessorPastItsBufferView) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["accessors"][0]["count"] = 5;  // 5 vec3 = 60 bytes in a 48-byte view
  expect_refused(write(g, dir), "accessors[0]", "need 60 bytes, but bufferViews[0] has 48");
}

TEST(GltfRefusal, AccessorOffsetPastItsBufferView) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["accessors"][1]["byteOffset"] = 4;  // 6 indices of 2 bytes from byte 4 of a 12-byte view
  expect_refused(write(g, dir), "accessors[1]", "from byteOffset 4 need 16 bytes");
}

TEST(GltfRefusal, StrideTooSmallForTheElement) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["bufferViews"][0]["byteStride"] = 8;
  expect_refused(write(g, dir), "accessors[0]", "elements of 12 bytes do not fit bufferViews[0].byteStride 8");
}

TEST(GltfRefusal, BufferViewPastItsBuffer) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["bufferViews"][1]["byteLength"] = 400;
  expect_refused(write(g, dir), "bufferViews[1]", "runs past the end of buffers[0]");
}

TEST(GltfRefusal, SparseAccessorPastItsBufferView) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["accessors"][0]["sparse"] = {{"count", 4}, {"indices", {{"bufferView", 1}, {"componentType", 5125}}}, {"values", {{"bufferView", 1}}}};
  expect_refused(write(g, dir), "accessors[0].sparse.indices", "4 elements of 4 bytes from byteOffset 0 run past the end of bufferViews[1]");
}

TEST(GltfRefusal, IndexOutOfRange) {
  ScratchDir dir;
  GltfBuilder g;
  const int pos = g.vec3s(quad_positions());
  g.mesh(pos, g.indices(std::vector<std::uint16_t>{0, 1, 7}));
  g.node({{"mesh", 0}});
  g.scene({0});
  expect_refused(write(g, dir), "meshes[0].primitives[0].indices", "element 2 is 7, out of range for 4 vertices");
}

TEST(GltfRefusal, SparseIndexOutOfRange) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  const std::uint32_t which = 9;
  const glm::vec3 v(1.0f);
  const int iv = g.view(g.append(&which, 4), 4), vv = g.view(g.append(&v, 12), 12);
  g.doc["accessors"][0]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", 5125}}}, {"values", {{"bufferView", vv}}}};
  expect_refused(write(g, dir), "accessors[0].sparse.indices", "element 0 is 9, past the accessor's count 4");
}

TEST(GltfRefusal, ReferenceToAMissingObject) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["nodes"][0]["mesh"] = 3;
  expect_refused(write(g, dir), "nodes[0].mesh", "refers to meshes[3], but there is 1 meshes");
  g = quad_file();
  g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 12;
  expect_refused(write(g, dir, "b2"), "meshes[0].primitives[0].attributes.POSITION", "refers to accessors[12], but there are 2 accessors");
  g = quad_file();
  g.doc["nodes"][0]["extensions"] = {{"KHR_lights_punctual", {{"light", 0}}}};
  expect_refused(write(g, dir, "b3"), "nodes[0].extensions.KHR_lights_punctual.light", "refers to lights[0], but there are 0 lights");
}

// ---- Non-finite values

TEST(GltfRefusal, NanAndInfPositions) {
  ScratchDir dir;
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()}) {
    GltfBuilder g;
    std::vector<glm::vec3> p = quad_positions();
    p[1].y = bad;
    g.mesh(g.vec3s(p), g.indices(quad_indices()));
    g.node({{"mesh", 0}});
    g.scene({0});
    expect_refused(write(g, dir), "meshes[0].primitives[0].attributes.POSITION", "vertex 1 is not finite");
  }
}

TEST(GltfRefusal, NanNormal) {
  ScratchDir dir;
  GltfBuilder g;
  std::vector<glm::vec3> n(4, glm::vec3(0, 0, 1));
  n[3].x = std::numeric_limits<float>::quiet_NaN();
  const int pos = g.vec3s(quad_positions()), nrm = g.vec3s(n);
  g.mesh(pos, g.indices(quad_indices()), nrm);
  g.node({{"mesh", 0}});
  g.scene({0});
  expect_refused(write(g, dir), "meshes[0].primitives[0].attributes.NORMAL", "normal 3 is not finite");
}

TEST(GltfRefusal, TransformOverflowingToInfinity) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["nodes"] = json::array({{{"scale", {1e30, 1e30, 1e30}}, {"children", {1}}}, {{"mesh", 0}, {"scale", {1e30, 1e30, 1e30}}}});
  expect_refused(write(g, dir), "nodes[1]", "world transform is not finite");
}

// ---- Buffers

TEST(GltfRefusal, MissingBufferFile) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  const fs::path p = write(g, dir);
  fs::remove(dir / "bad.bin");
  expect_refused(p, "buffers[0].uri", "file 'bad.bin' not found");
}

TEST(GltfRefusal, UnreadableBuffer) {
  // A directory where the buffer file should be (unreadable as a file even as root).
  ScratchDir dir;
  GltfBuilder g = quad_file();
  const fs::path p = write(g, dir);
  fs::remove(dir / "bad.bin");
  fs::create_directory(dir / "bad.bin");
  expect_refused(p, "buffers[0].uri", "'bad.bin' is not a regular file");
}

TEST(GltfRefusal, BufferFileOfTheWrongSize) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  const fs::path p = write(g, dir);
  write_bytes(dir / "bad.bin", std::vector<std::uint8_t>(10, 0));
  expect_refused(p, "buffers[0].uri", "'bad.bin' has 10 bytes, but byteLength is 60");
}

TEST(GltfRefusal, BadDataUris) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.write_embedded(dir.path(), "x");
  const std::string good = g.doc["buffers"][0]["uri"];
  g.doc["buffers"][0]["uri"] = good.substr(0, good.size() - 8);  // too short for byteLength
  write_text(dir / "short.gltf", g.doc.dump());
  expect_refused(dir / "short.gltf", "buffers[0].uri", "data URI holds 54 bytes, but byteLength is 60");
  g.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@";
  write_text(dir / "junk.gltf", g.doc.dump());
  expect_refused(dir / "junk.gltf", "buffers[0].uri", "not valid base64");
  g.doc["buffers"][0]["uri"] = "data:text/html,hello";
  write_text(dir / "mime.gltf", g.doc.dump());
  expect_refused(dir / "mime.gltf", "buffers[0].uri", "unsupported data URI");
}

TEST(GltfRefusal, BufferWithoutUriOutsideAGlb) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  const fs::path p = g.write_gltf(dir.path(), "bad");
  g.doc["buffers"][0].erase("uri");
  write_text(p, g.doc.dump());
  expect_refused(p, "buffers[0]", "has no uri");
}

TEST(GltfRefusal, GlbBufferLargerThanItsBinChunk) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  std::vector<std::uint8_t> b = g.glb_bytes();
  // Rewrite buffers[0].byteLength in the JSON chunk to a larger number of the same width.
  std::string s(b.begin(), b.end());
  const auto at = s.find("\"byteLength\":60}");
  ASSERT_NE(at, std::string::npos);
  s.replace(at, 16, "\"byteLength\":96}");
  write_bytes(dir / "big.glb", std::vector<std::uint8_t>(s.begin(), s.end()));
  expect_refused(dir / "big.glb", "buffers[0].byteLength", "96 does not match the BIN chunk's 60 bytes");
}

// ---- Node graphs

TEST(GltfRefusal, CyclicNodeGraphs) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {2}}}, {{"children", {0}}}});
  expect_refused(write(g, dir, "loop3"), "nodes[2].children[0]", "node graph has a cycle: nodes[2] -> nodes[0] -> nodes[1] -> nodes[2]");
  g.doc["nodes"] = json::array({{{"mesh", 0}, {"children", {0}}}});
  expect_refused(write(g, dir, "self"), "nodes[0].children[0]", "is its own child");
  // A cycle not reachable from the scene is still refused.
  g.doc["nodes"] = json::array({{{"mesh", 0}}, {{"children", {2}}}, {{"children", {1}}}});
  expect_refused(write(g, dir, "island"), "nodes[2].children[0]", "cycle");
}

TEST(GltfRefusal, NodeWithTwoParents) {
  // A DAG would not hang, but could multiply instances exponentially: glTF requires trees.
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["nodes"] = json::array({{{"children", {1, 2}}}, {{"children", {3}}}, {{"children", {3}}}, {{"mesh", 0}}});
  expect_refused(write(g, dir), "nodes[2].children[0]", "nodes[3] already has the parent nodes[1]");
}

TEST(GltfRefusal, SceneListsAChildNode) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["nodes"] = json::array({{{"children", {1}}}, {{"mesh", 0}}});
  g.scene({0, 1});
  expect_refused(write(g, dir), "scenes[0].nodes[1]", "nodes[1] is not a root node");
}

// ---- Wrong JSON types and missing properties

TEST(GltfRefusal, WrongJsonTypes) {
  struct Case {
    const char* pointer;  // JSON pointer into the document
    json value;
    const char* object_path;
    const char* problem;
  };
  const Case cases[] = {
      {"/meshes/0/primitives/0/indices", "1", "meshes[0].primitives[0].indices", "expected an integer, got a string"},
      {"/accessors/0/count", 4.5, "accessors[0].count", "expected an integer, got a number with a fraction"},
      {"/accessors/0/count", -4, "accessors[0].count", "must be in 1..2147483647, got -4"},
      {"/accessors/0/type", "VEC5", "accessors[0].type", "must be SCALAR, VEC2"},
      {"/accessors/0/type", "VEC2", "meshes[0].primitives[0].attributes.POSITION", "has type VEC2, POSITION needs VEC3"},
      {"/accessors/0/componentType", 5124, "accessors[0].componentType", "must be one of 5120"},
      {"/accessors/1/componentType", 5120, "meshes[0].primitives[0].indices", "indices need 5121, 5123 or 5125"},
      {"/nodes", json::object(), "nodes", "expected an array, got an object"},
      {"/nodes/0", 7, "nodes[0]", "expected an object, got an integer"},
      {"/nodes/0/matrix", json::array({1, 2, 3}), "nodes[0].matrix", "expected 16 numbers, got 3"},
      {"/nodes/0/translation", json::array({1, "x", 3}), "nodes[0].translation[1]", "expected a number, got a string"},
      {"/nodes/0/children", 1, "nodes[0].children", "expected an array, got an integer"},
      {"/meshes/0/primitives", json::object(), "meshes[0].primitives", "expected an array, got an object"},
      {"/meshes/0/primitives", json::array(), "meshes[0].primitives", "must not be empty"},
      {"/meshes/0/primitives/0/mode", 9, "meshes[0].primitives[0].mode", "must be in 0..6, got 9"},
      {"/meshes/0/primitives/0/attributes", json::array(), "meshes[0].primitives[0].attributes", "expected an object, got an array"},
      {"/bufferViews/0/byteLength", nullptr, "bufferViews[0].byteLength", "expected an integer, got null"},
      {"/bufferViews/0/byteStride", 13, "bufferViews[0].byteStride", "must be a multiple of 4"},
      {"/asset/version", 2, "asset.version", "expected a string, got an integer"},
      {"/asset/version", "1.0", "asset.version", "glTF 2.x is needed"},
      {"/scene", "0", "scene", "expected an integer, got a string"},
      {"/scenes/0/nodes/0", true, "scenes[0].nodes[0]", "expected an integer, got a boolean"},
      {"/cameras", json::array({{{"type", "perspective"}, {"perspective", {{"yfov", -1}, {"znear", 0.1}}}}}),
       "cameras[0].perspective.yfov", "must be in [0, 3.14159265]"},
      {"/cameras", json::array({{{"type", "fisheye"}}}), "cameras[0].type", "must be \"perspective\" or \"orthographic\""},
      {"/materials", json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0}}}}}}),
       "materials[0].pbrMetallicRoughness.baseColorFactor", "expected 4 numbers, got 3"},
      {"/extensions", json::object({{"KHR_lights_punctual", {{"lights", {{{"type", "laser"}}}}}}}),
       "extensions.KHR_lights_punctual.lights[0].type", "must be \"directional\", \"point\" or \"spot\""},
      {"/extensions", json::object({{"KHR_lights_punctual", "on"}}), "extensions.KHR_lights_punctual", "expected an object, got a string"},
      {"/nodes/0/extras", json::object({{"penumbra_area_light", {{"shape", "disc"}}}}), "nodes[0].extras.penumbra_area_light.shape",
       "must be \"sphere\" or \"rect\""},
      {"/nodes/0/extras", json::object({{"penumbra_area_light", {{"radius", 0}}}}), "nodes[0].extras.penumbra_area_light.radius",
       "must be positive"},
      {"/nodes/0/extras", json::object({{"penumbra_area_light", {{"size", {1, -2}}}}}), "nodes[0].extras.penumbra_area_light.size",
       "width and height must be positive"},
  };
  ScratchDir dir;
  int k = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.pointer) + " = " + c.value.dump());
    GltfBuilder g = quad_file();
    g.set_buffer("case.bin");
    g.doc[json::json_pointer(c.pointer)] = c.value;
    write_bytes(dir / "case.bin", g.bin);
    const fs::path p = dir / numbered("case", k++, ".gltf");
    write_text(p, g.doc.dump());
    expect_refused(p, c.object_path, c.problem);
  }
}

TEST(GltfRefusal, MissingRequiredProperties) {
  ScratchDir dir;
  const std::pair<const char*, const char*> cases[] = {
      {"/accessors/0/count", "accessors[0]"}, {"/accessors/0/componentType", "accessors[0]"},
      {"/bufferViews/0/buffer", "bufferViews[0]"}, {"/buffers/0/byteLength", "buffers[0]"},
      {"/meshes/0/primitives/0/attributes", "meshes[0].primitives[0]"}, {"/asset", "(root)"}};
  int k = 0;
  for (auto [pointer, object] : cases) {
    SCOPED_TRACE(pointer);
    GltfBuilder g = quad_file();
    g.set_buffer("case.bin");
    write_bytes(dir / "case.bin", g.bin);
    const json::json_pointer ptr(pointer);
    g.doc[ptr.parent_pointer()].erase(ptr.back());
    const fs::path p = dir / numbered("m", k++, ".gltf");
    write_text(p, g.doc.dump());
    expect_refused(p, object, "missing required property");
  }
}

TEST(GltfRefusal, MatrixTogetherWithTrs) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  g.doc["nodes"][0]["scale"] = {1, 2, 1};
  expect_refused(write(g, dir), "nodes[0]", "has both matrix and translation / rotation / scale");
}

TEST(GltfRefusal, NotJsonAtAll) {
  ScratchDir dir;
  write_text(dir / "syntax.gltf", "{\"asset\": {\"version\": \"2.0\"},}");
  expect_refused(dir / "syntax.gltf", "JSON", "parse error at line 1");
  write_text(dir / "empty.gltf", "");
  expect_refused(dir / "empty.gltf", "JSON", "parse error");
  write_text(dir / "array.gltf", "[1, 2]");
  expect_refused(dir / "array.gltf", "(root)", "expected a JSON object, got an array");
  write_bytes(dir / "binary.gltf", {0xFF, 0xFE, 0x00, 0x7B, 0x80});
  expect_refused(dir / "binary.gltf", "JSON", "parse error");
}

TEST(GltfRefusal, MissingOrNonRegularFile) {
  ScratchDir dir;
  EXPECT_EQ(outcome(dir / "nothing.gltf"), (dir / "nothing.gltf").string() + ": cannot open: no such file");
  fs::create_directory(dir / "folder.gltf");
  EXPECT_EQ(outcome(dir / "folder.gltf"), (dir / "folder.gltf").string() + ": cannot open: not a regular file");
}

// ---- Extensions

TEST(GltfRefusal, UnsupportedRequiredExtensions) {
  ScratchDir dir;
  for (const char* e : {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "EXT_mesh_gpu_instancing", "KHR_technique_webgl"}) {
    GltfBuilder g = quad_file();
    g.doc["extensionsUsed"] = {"KHR_lights_punctual", e};
    g.doc["extensionsRequired"] = {"KHR_lights_punctual", e};
    expect_refused(write(g, dir), "extensionsRequired[1]", std::string("unsupported required extension '") + e + "'");
  }
  // Used but not required: the file has a fallback, so it loads.
  GltfBuilder g = quad_file();
  g.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  EXPECT_EQ(outcome(write(g, dir, "used")), "loaded");
}

// ---- URIs must stay inside the glTF's folder

TEST(GltfRefusal, BufferUrisEscapingTheFolder) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  // The escape targets exist (so a loader that followed them would succeed): the refusal is the
  // path rule, not a missing file.
  write_bytes(dir / "outside.bin", g.bin);
  fs::create_directories(dir / "model" / "sub");
  const struct {
    std::string uri;
    std::string problem;
  } cases[] = {
      {"../outside.bin", "has a '..' segment"},
      {"sub/../../outside.bin", "has a '..' segment"},
      {"%2E%2E/outside.bin", "has a '..' segment"},
      {"..", "has a '..' segment"},
      {(dir / "outside.bin").string(), "is an absolute path"},
      {"/etc/hostname", "is an absolute path"},
      {"file:///etc/hostname", "is not a relative path"},
      {"https://example.com/a.bin", "is not a relative path"},
      {"C:/windows/a.bin", "is not a relative path"},
      {"%zz.bin", "malformed percent escape"},
      {"a%00.bin", "malformed percent escape or a NUL"},
  };
  int k = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.uri);
    g.set_buffer(c.uri);
    const fs::path p = dir / "model" / numbered("esc", k++, ".gltf");
    write_text(p, g.doc.dump());
    expect_refused(p, "buffers[0].uri", c.problem);
  }
}

TEST(GltfRefusal, SymlinksOutOfTheFolder) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  write_bytes(dir / "outside.bin", g.bin);
  fs::create_directories(dir / "model");
  fs::create_symlink(dir / "outside.bin", dir / "model" / "link.bin");
  fs::create_directory_symlink(dir.path(), dir / "model" / "up");
  for (const std::string uri : {"link.bin", "up/outside.bin"}) {
    SCOPED_TRACE(uri);
    g.set_buffer(uri);
    write_text(dir / "model" / "s.gltf", g.doc.dump());
    expect_refused(dir / "model" / "s.gltf", "buffers[0].uri", "outside the glTF's folder");
  }
  // A symlink that stays inside is fine.
  write_bytes(dir / "model" / "real.bin", g.bin);
  fs::create_symlink(dir / "model" / "real.bin", dir / "model" / "inside.bin");
  g.set_buffer("inside.bin");
  write_text(dir / "model" / "s.gltf", g.doc.dump());
  EXPECT_EQ(outcome(dir / "model" / "s.gltf"), "loaded");
}

TEST(GltfRefusal, ImageUrisEscapingTheFolder) {
  ScratchDir dir;
  write_bytes(dir / "tex.png", {1, 2, 3, 4});
  GltfBuilder g = quad_file();
  fs::create_directories(dir / "model");
  g.doc["images"] = json::array({{{"uri", "../tex.png"}}});
  expect_refused(g.write_gltf(dir / "model", "img"), "images[0].uri", "has a '..' segment");
  g.doc["images"] = json::array({{{"uri", (dir / "tex.png").string()}}});
  expect_refused(g.write_gltf(dir / "model", "img2"), "images[0].uri", "is an absolute path");
  g.doc["images"] = json::array({{{"uri", "data:image/png;base64,AAAA"}}});  // data URIs are fine
  EXPECT_EQ(outcome(g.write_gltf(dir / "model", "img3")), "loaded");
}

// ---- Size bounds

TEST(GltfRefusal, FileLargerThanTheLimit) {
  ScratchDir dir;
  const fs::path p = write(quad_file(), dir);
  GltfOptions o;
  o.limits.max_file_bytes = 64;
  const std::string msg = outcome(p, o);
  EXPECT_EQ(msg.rfind(p.string() + ": file is ", 0), 0u) << msg;
  EXPECT_NE(msg.find("bytes, over the limit of 64"), std::string::npos) << msg;
}

TEST(GltfRefusal, ExternalBufferLargerThanTheFileLimit) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.bin.resize(4096, 0);
  const fs::path p = write(g, dir);
  GltfOptions o;
  o.limits.max_file_bytes = 2048;
  expect_refused(p, "buffers[0].uri", "'bad.bin' is 4096 bytes, over the limit of 2048", o);
}

TEST(GltfRefusal, DeclaredBuffersOverTheLimit) {
  // byteLength claims 2 GiB: refused before anything is read or allocated.
  ScratchDir dir;
  GltfBuilder g = quad_file();
  const fs::path p = write(g, dir);
  g.doc["buffers"][0]["byteLength"] = 2147483647;
  write_text(p, g.doc.dump());
  expect_refused(p, "buffers[0]", "over the limit of 1073741824");
}

TEST(GltfRefusal, ZeroFilledAccessorBomb) {
  // An accessor without bufferView is all zeros: a huge count would allocate without any data.
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["accessors"].push_back({{"componentType", 5126}, {"count", 2147483647}, {"type", "MAT4"}});
  expect_refused(write(g, dir), "accessors[2]", "zero-filled elements take the data over the limit");
}

TEST(GltfRefusal, TooManyTrianglesOrVertices) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  g.doc["nodes"] = json::array({{{"mesh", 0}}, {{"mesh", 0}}, {{"mesh", 0}}});
  g.scene({0, 1, 2});
  const fs::path p = write(g, dir);
  GltfOptions o;
  o.limits.max_triangles = 5;  // 3 instances of 2 triangles
  expect_refused(p, "nodes[2]", "mesh instances total 6 triangles, over the limit of 5", o);
  o = GltfOptions{};
  o.limits.max_vertices = 5;  // the quad without normals: 6 flat-shaded corners
  expect_refused(p, "meshes[0].primitives[0]", "exceed the limit of 5 vertices", o);
}

TEST(GltfRefusal, JsonNestedTooDeep) {
  ScratchDir dir;
  GltfBuilder g = quad_file();
  json deep = json::array();
  for (int i = 0; i < 100; ++i) deep = json::array({deep});
  g.doc["nodes"][0]["extras"] = deep;
  expect_refused(write(g, dir), "JSON", "nesting deeper than 64 levels");
  // 100000 levels: refused, no stack overflow in parsing or destruction.
  std::string text = "{\"asset\":{\"version\":\"2.0\"},\"extras\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
  write_text(dir / "bomb.gltf", text);
  expect_refused(dir / "bomb.gltf", "JSON", "nesting deeper");
}

TEST(GltfRefusal, JsonNumberPastDoubleRange) {
  // nlohmann's parser throws out_of_range, not parse_error, for a number no double holds: a fuzz
  // finding (bench/FUZZ.md) that escaped the loader as a bare exception. Anywhere in the file.
  ScratchDir dir;
  for (const char* where : {"\"extras\":1e430", "\"extras\":[-1e430]", "\"scene\":1e999"}) {
    const std::string text = std::string("{\"asset\":{\"version\":\"2.0\"},") + where + "}";
    write_text(dir / "big.gltf", text);
    expect_refused(dir / "big.gltf", "JSON", "number overflow parsing");
  }
}

// ---- The GLB container

TEST(GltfRefusal, GlbContainerFaults) {
  ScratchDir dir;
  const std::vector<std::uint8_t> good = quad_file().glb_bytes();
  ASSERT_EQ(outcome(quad_file().write_glb(dir.path(), "good")), "loaded");
  auto with = [&](std::size_t at, std::uint32_t v) {
    std::vector<std::uint8_t> b = good;
    for (int k = 0; k < 4; ++k) b[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
    return b;
  };
  const std::uint32_t json_len = good[12] | (good[13] << 8) | (good[14] << 16) | (static_cast<std::uint32_t>(good[15]) << 24);
  const std::size_t bin_header = 20 + json_len;
  const struct {
    std::vector<std::uint8_t> bytes;
    std::string problem;
  } cases[] = {
      {with(4, 1), "version 1 is not glTF 2.0's binary version 2"},
      {with(8, static_cast<std::uint32_t>(good.size() + 4)), "(truncated)"},
      {std::vector<std::uint8_t>(good.begin(), good.end() - 9), "(truncated)"},
      {with(12, 0x7FFFFFFF), "runs past the end of the file"},
      {with(12, 0), "JSON chunk is empty"},
      {with(16, 0x4E4942), "first chunk is not JSON"},
      {with(bin_header, 0x7FFFFFF0), "BIN chunk of 2147483632 bytes runs past the end"},
      {with(bin_header + 4, 0x12345678), "second chunk is not BIN"},
      {std::vector<std::uint8_t>(good.begin(), good.begin() + 16), "shorter than the 20-byte GLB header"},
  };
  int k = 0;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.problem);
    const fs::path p = dir / numbered("g", k++, ".glb");
    std::vector<std::uint8_t> b = c.bytes;
    write_bytes(p, b);
    expect_refused(p, "GLB", c.problem);
  }
}

// ---- Mutation sweeps: whatever the damage, a load or a SceneError.

TEST(GltfRefusal, EveryJsonLeafMutationIsLoadedOrRefused) {
  ScratchDir dir;
  // A file touching most of what the loader reads: hierarchy, camera, light, sparse, materials.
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
  g.doc["nodes"] = json::array({{{"children", {1, 2}}, {"translation", {0, 1, 0}}},
                                {{"mesh", 0}, {"rotation", {0, 0, 0, 1}}, {"scale", {1, 2, 1}}},
                                {{"camera", 0}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}},
                                 {"extras", {{"penumbra_area_light", {{"shape", "rect"}, {"size", {1, 1}}}}}}}});
  g.scene({0});
  g.set_buffer("m.bin");
  write_bytes(dir / "m.bin", g.bin);
  write_text(dir / "base.gltf", g.doc.dump());
  ASSERT_EQ(outcome(dir / "base.gltf"), "loaded");

  const std::vector<json> replacements = {-1, 0, 1, 3, 2147483647, 4294967296LL, 1.5, -1e308, "x", nullptr, json::array(), json::object(), true};
  std::vector<json::json_pointer> leaves;
  const json flat = g.doc.flatten();
  for (auto it = flat.begin(); it != flat.end(); ++it) leaves.emplace_back(it.key());
  int n = 0, refused = 0;
  for (const auto& leaf : leaves) {
    if (leaf.to_string() == "/buffers/0/uri") continue;  // covered by the URI tests
    for (const json& r : replacements) {
      json d = g.doc;
      d[leaf] = r;
      const fs::path p = dir / "mut.gltf";
      write_text(p, d.dump());
      const std::string o = outcome(p);
      ASSERT_TRUE(o == "loaded" || o.rfind(p.string() + ": ", 0) == 0) << leaf.to_string() << " = " << r.dump() << ": " << o;
      ++n;
      refused += o != "loaded";
    }
    json d = g.doc;  // and the leaf removed
    json& parent = d[leaf.parent_pointer()];
    if (parent.is_array()) parent.erase(static_cast<std::size_t>(std::stoul(leaf.back())));
    else parent.erase(leaf.back());
    write_text(dir / "mut.gltf", d.dump());
    const std::string o = outcome(dir / "mut.gltf");
    ASSERT_TRUE(o == "loaded" || o.rfind((dir / "mut.gltf").string() + ": ", 0) == 0) << leaf.to_string() << " removed: " << o;
  }
  EXPECT_GT(n, 500);
  EXPECT_GT(refused, n / 2);
}

TEST(GltfRefusal, EveryGlbByteMutationIsLoadedOrRefused) {
  ScratchDir dir;
  const std::vector<std::uint8_t> good = quad_file().glb_bytes();
  const fs::path p = dir / "mut.glb";
  auto check = [&](const std::vector<std::uint8_t>& b, const std::string& what) {
    write_bytes(p, b);
    const std::string o = outcome(p);
    ASSERT_TRUE(o == "loaded" || o.rfind(p.string() + ": ", 0) == 0) << what << ": " << o;
  };
  for (std::size_t len = 0; len < good.size(); len += 5)
    check(std::vector<std::uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(len)), "truncated to " + std::to_string(len));
  // Every byte of the container headers, and every third byte elsewhere (the JSON leaves have
  // their own sweep above), each set to four values.
  const std::size_t bin_header = 20 + (good[12] | (good[13] << 8) | (good[14] << 16) | (static_cast<std::size_t>(good[15]) << 24));
  for (std::size_t i = 0; i < good.size(); ++i) {
    if (i >= 20 && (i < bin_header || i >= bin_header + 8) && i % 3 != 0) continue;
    for (std::uint8_t x : {std::uint8_t{0x00}, std::uint8_t{0xFF}, std::uint8_t{0x7F}, std::uint8_t{'9'}}) {
      std::vector<std::uint8_t> b = good;
      if (b[i] == x) continue;
      b[i] = x;
      check(b, "byte " + std::to_string(i) + " = " + std::to_string(x));
    }
  }
}
