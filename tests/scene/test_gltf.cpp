// glTF 2.0 loading (scene/gltf.h) on files the tests write themselves: the three containers,
// index types, primitive modes (glTF 2.0, Meshes), flat normals, node transforms (Nodes),
// cameras, KHR_lights_punctual with the area-light extras, sparse and quantized accessors,
// material parts, scene selection, floors and the default staging.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/error.h"
#include "scene/gltf.h"
#include "scene/load.h"
#include "scene/prepare.h"
#include "tests/scene/gltf_builder.h"

using namespace penumbra::scene;
using namespace penumbra::testing;
using Idx = std::vector<std::uint32_t>;

namespace {

GltfOptions no_floor() {
  GltfOptions o;
  o.floor = FloorMode::Off;
  return o;
}

bool has_warning(const Scene& s, const std::string& part) {
  for (const auto& w : s.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

glm::vec3 apply(const glm::mat4& m, glm::vec3 p) { return glm::vec3(m * glm::vec4(p, 1.0f)); }

void expect_near(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

// The quad with explicit +z normals, so that vertices stay indexed as written.
GltfBuilder lit_quad(int index_bytes = 2, int mode = -1) {
  GltfBuilder g;
  const int pos = g.vec3s(quad_positions());
  const int nrm = g.vec3s(std::vector<glm::vec3>(4, glm::vec3(0, 0, 1)));
  int idx;
  if (index_bytes == 1) idx = g.indices(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3});
  else if (index_bytes == 4) idx = g.indices(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3});
  else idx = g.indices(quad_indices());
  g.mesh(pos, idx, nrm, mode);
  g.node({{"mesh", 0}});
  g.scene({0});
  return g;
}

}  // namespace

TEST(Gltf, QuadWithExternalBuffer) {
  ScratchDir dir;
  const Scene s = load_gltf(lit_quad().write_gltf(dir.path(), "quad"), no_floor());
  EXPECT_EQ(s.name, "quad");
  ASSERT_EQ(s.objects.size(), 1u);
  const Mesh& m = s.objects[0].mesh;
  EXPECT_EQ(m.positions, quad_positions());
  EXPECT_EQ(m.indices, (Idx{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(m.normals, std::vector<glm::vec3>(4, glm::vec3(0, 0, 1)));
  EXPECT_EQ(m.name, "meshes[0]");
  EXPECT_EQ(s.objects[0].albedo, glm::vec3(1.0f));  // glTF's default material is white
  EXPECT_TRUE(s.objects[0].casts_shadow);
}

TEST(Gltf, EmbeddedAndBinaryContainersLoadTheSameMesh) {
  ScratchDir dir;
  const Scene a = load_gltf(lit_quad().write_gltf(dir.path(), "a"), no_floor());
  const Scene b = load_gltf(lit_quad().write_embedded(dir.path(), "b"), no_floor());
  const Scene c = load_gltf(lit_quad().write_glb(dir.path(), "c"), no_floor());
  for (const Scene* s : {&b, &c}) {
    ASSERT_EQ(s->objects.size(), 1u);
    EXPECT_EQ(s->objects[0].mesh.positions, a.objects[0].mesh.positions);
    EXPECT_EQ(s->objects[0].mesh.indices, a.objects[0].mesh.indices);
    EXPECT_EQ(s->objects[0].mesh.normals, a.objects[0].mesh.normals);
  }
}

TEST(Gltf, GlbSniffedByMagicWhateverTheExtension) {
  ScratchDir dir;
  write_bytes(dir / "binary.gltf", lit_quad().glb_bytes());
  EXPECT_EQ(load_gltf(dir / "binary.gltf", no_floor()).objects.size(), 1u);
}

TEST(Gltf, EveryIndexComponentTypeAndNoIndices) {
  ScratchDir dir;
  for (int bytes : {1, 2, 4}) {
    const Scene s = load_gltf(lit_quad(bytes).write_gltf(dir.path(), numbered("q", bytes)), no_floor());
    EXPECT_EQ(s.objects.at(0).mesh.indices, (Idx{0, 1, 2, 0, 2, 3})) << bytes;
  }
  GltfBuilder g;
  const int pos = g.vec3s({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  const int nrm = g.vec3s(std::vector<glm::vec3>(3, glm::vec3(0, 0, 1)));
  g.mesh(pos, -1, nrm);
  g.node({{"mesh", 0}});
  g.scene({0});
  EXPECT_EQ(load_gltf(g.write_gltf(dir.path(), "plain"), no_floor()).objects.at(0).mesh.indices, (Idx{0, 1, 2}));
}

TEST(Gltf, StripsAndFansFollowTheSpecsVertexOrder) {
  // glTF 2.0, Meshes (primitive topologies): strip triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2});
  // fan triangle i = (v_{i+1}, v_{i+2}, v_0).
  ScratchDir dir;
  const std::vector<glm::vec3> five = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}};
  for (int mode : {5, 6}) {
    GltfBuilder g;
    const int pos = g.vec3s(five);
    const int nrm = g.vec3s(std::vector<glm::vec3>(5, glm::vec3(0, 0, 1)));
    g.mesh(pos, g.indices(std::vector<std::uint16_t>{0, 1, 2, 3, 4}), nrm, mode);
    g.node({{"mesh", 0}});
    g.scene({0});
    const Mesh m = load_gltf(g.write_gltf(dir.path(), numbered("m", mode)), no_floor()).objects.at(0).mesh;
    if (mode == 5) EXPECT_EQ(m.indices, (Idx{0, 1, 2, 1, 3, 2, 2, 3, 4}));
    else EXPECT_EQ(m.indices, (Idx{1, 2, 0, 2, 3, 0, 3, 4, 0}));
  }
}

TEST(Gltf, PointsAndLinesAreReportedAndSkipped) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  json lines = {{"attributes", {{"POSITION", 0}}}, {"mode", 1}};
  json points = {{"attributes", {{"POSITION", 0}}}, {"mode", 0}};
  g.doc["meshes"][0]["primitives"].push_back(lines);
  g.doc["meshes"][0]["primitives"].push_back(points);
  const Scene s = load_gltf(g.write_gltf(dir.path(), "mixed"), no_floor());
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].mesh.triangle_count(), 2u);
  EXPECT_TRUE(has_warning(s, "meshes[0].primitives[1]: mode 1 (lines) skipped"));
  EXPECT_TRUE(has_warning(s, "meshes[0].primitives[2]: mode 0 (points) skipped"));
}

TEST(Gltf, MissingNormalsGiveFlatNormals) {
  // glTF 2.0, Meshes: without NORMAL, flat normals; the corners are split per triangle.
  ScratchDir dir;
  GltfBuilder g;
  const int pos = g.vec3s({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  g.mesh(pos, g.indices(std::vector<std::uint16_t>{0, 2, 1, 0, 1, 3}));
  g.node({{"mesh", 0}});
  g.scene({0});
  const Mesh m = load_gltf(g.write_gltf(dir.path(), "flat"), no_floor()).objects.at(0).mesh;
  ASSERT_EQ(m.positions.size(), 6u);
  EXPECT_EQ(m.indices, (Idx{0, 1, 2, 3, 4, 5}));
  for (int k = 0; k < 3; ++k) expect_near(m.normals[static_cast<std::size_t>(k)], {0, 0, -1});
  for (int k = 3; k < 6; ++k) expect_near(m.normals[static_cast<std::size_t>(k)], {0, -1, 0});
  // Welding sees through the split: 4 vertices, one shared edge.
  const PreparedMesh p = prepare_mesh(m);
  EXPECT_EQ(p.positions.size(), 4u);
  EXPECT_EQ(p.edges.manifold_edges, 1u);
}

TEST(Gltf, SeamSplitCubeWeldsToEightAndCloses) {
  ScratchDir dir;
  GltfBuilder g;
  const Mesh cube = [] {
    Mesh c;
    const glm::vec3 n[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    // Each face: 4 corners of its own (24 vertices, as exporters write cubes with normals).
    const std::uint32_t faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    for (int f = 0; f < 6; ++f) {
      const auto base = static_cast<std::uint32_t>(c.positions.size());
      for (std::uint32_t k : faces[f]) {
        c.positions.emplace_back((k & 1) ? 1.0f : -1.0f, (k & 2) ? 1.0f : -1.0f, (k & 4) ? 1.0f : -1.0f);
        c.normals.push_back(n[f]);
      }
      c.indices.insert(c.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    return c;
  }();
  const int pos = g.vec3s(cube.positions), nrm = g.vec3s(cube.normals);
  g.mesh(pos, g.indices(cube.indices), nrm);
  g.node({{"mesh", 0}});
  g.scene({0});
  const Scene s = load_gltf(g.write_glb(dir.path(), "cube"), no_floor());
  const MeshInfo info = describe(s.objects.at(0));
  EXPECT_EQ(info.vertices, 24u);
  EXPECT_EQ(info.welded_vertices, 8u);
  EXPECT_EQ(info.edges.boundary_edges, 0u);
  EXPECT_TRUE(info.closed());
}

TEST(Gltf, NodeHierarchyWithTrsAndMatrix) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  const double s45 = std::sqrt(0.5);
  // Parent: translate (1,2,3) * rotate 90 degrees about +y * scale 2. Child: matrix translating by +x.
  g.doc["nodes"] = json::array();
  g.node({{"translation", {1, 2, 3}}, {"rotation", {0, s45, 0, s45}}, {"scale", {2, 2, 2}}, {"children", {1}}});
  g.node({{"mesh", 0}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 1}}});
  g.scene({0});
  const Scene s = load_gltf(g.write_gltf(dir.path(), "tree"), no_floor());
  ASSERT_EQ(s.objects.size(), 1u);
  const glm::mat4& w = s.objects[0].transform;
  // Origin of the child: R_y(90) maps +x to -z, so (1,0,0) * 2 -> (0,0,-2), plus (1,2,3).
  expect_near(apply(w, {0, 0, 0}), {1, 2, 1});
  // The quad's (1,1,0) corner: child (2,1,0) -> scaled (4,2,0) -> rotated (0,2,-4) -> (1,4,-1).
  expect_near(apply(w, {1, 1, 0}), {1, 4, -1});
  EXPECT_EQ(s.objects[0].mesh.indices, (Idx{0, 1, 2, 0, 2, 3}));  // det > 0: winding kept
}

TEST(Gltf, MirroringNodeReversesWindingAndSingularNodeIsSkipped) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["nodes"] = json::array();
  g.node({{"mesh", 0}, {"scale", {-1, 1, 1}}});
  g.node({{"mesh", 0}, {"scale", {0, 1, 1}}});
  g.node({{"mesh", 0}});
  g.scene({0, 1, 2});
  const Scene s = load_gltf(g.write_gltf(dir.path(), "mirror"), no_floor());
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].mesh.indices, (Idx{0, 2, 1, 0, 3, 2}));
  EXPECT_EQ(s.objects[1].mesh.indices, (Idx{0, 1, 2, 0, 2, 3}));
  EXPECT_TRUE(has_warning(s, "nodes[1]: singular transform"));
  // The mirror (x -> -x) alone would make the triangle clockwise seen from +z, the side its
  // normal (still +z through the inverse transpose) faces; reversed, it is counter-clockwise.
  const Mesh& m = s.objects[0].mesh;
  const glm::vec3 a = apply(s.objects[0].transform, m.positions[m.indices[0]]), b = apply(s.objects[0].transform, m.positions[m.indices[1]]),
                  c = apply(s.objects[0].transform, m.positions[m.indices[2]]);
  EXPECT_GT(glm::cross(b - a, c - a).z, 0.0f);
}

TEST(Gltf, SameMeshOnTwoNodesIsTwoObjects) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["nodes"] = json::array();
  g.node({{"mesh", 0}, {"name", "left"}});
  g.node({{"mesh", 0}, {"translation", {5, 0, 0}}, {"name", "right"}});
  g.scene({0, 1});
  const Scene s = load_gltf(g.write_gltf(dir.path(), "inst"), no_floor());
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].mesh.name, "left");  // unnamed meshes take the node's name
  EXPECT_EQ(s.objects[1].mesh.name, "right");
  expect_near(apply(s.objects[1].transform, {0, 0, 0}), {5, 0, 0});
}

TEST(Gltf, PerspectiveCameraFromItsNode) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 50.0}}}}});
  g.doc["nodes"].push_back({{"camera", 0}, {"translation", {0.5, 0.5, 4}}});
  g.scene({0, 1});
  const Camera c = load_gltf(g.write_gltf(dir.path(), "cam"), no_floor()).camera;
  expect_near(c.eye, {0.5f, 0.5f, 4.0f});
  expect_near(glm::normalize(c.target - c.eye), {0, 0, -1});
  expect_near(c.up, {0, 1, 0});
  EXPECT_NEAR(c.fov_y_degrees, 0.8 * 180.0 / std::numbers::pi, 1e-4);
  EXPECT_FLOAT_EQ(c.near, 0.1f);
  EXPECT_FLOAT_EQ(c.far, 50.0f);
}

TEST(Gltf, CameraWithoutZfarGetsAFarPlanePastTheScene) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}}});
  g.doc["nodes"].push_back({{"camera", 0}, {"translation", {0, 0, 30}}});
  g.scene({0, 1});
  const Camera c = load_gltf(g.write_gltf(dir.path(), "cam"), no_floor()).camera;
  EXPECT_GT(c.far, 31.0f);
}

TEST(Gltf, OrthographicCameraIsReportedAndTheSceneFramed) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["cameras"] = json::array({{{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 10}}}}});
  g.doc["nodes"].push_back({{"camera", 0}});
  g.scene({0, 1});
  const Scene s = load_gltf(g.write_gltf(dir.path(), "ortho"), no_floor());
  EXPECT_TRUE(has_warning(s, "orthographic"));
  expect_near(s.camera.target, {0.5f, 0.5f, 0.0f});  // frames the quad's bounds
}

TEST(Gltf, PunctualLightWithAreaExtras) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  g.doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array(
      {{{"type", "point"}, {"color", {1.0, 0.5, 0.25}}, {"intensity", 800}, {"extras", {{"penumbra_area_light", {{"shape", "sphere"}, {"radius", 0.7}}}}}}});
  // The node's extras override the light definition's shape, and leave its radius alone.
  g.doc["nodes"].push_back({{"translation", {2, 3, 4}},
                            {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}},
                            {"extras", {{"penumbra_area_light", {{"shape", "rect"}, {"size", {1.0, 0.5}}}}}}});
  g.scene({0, 1});
  const auto path = g.write_gltf(dir.path(), "light");
  GltfOptions auto_floor;  // FloorMode::Auto: the file has a light, so no floor
  const Scene s = load_gltf(path, auto_floor);
  EXPECT_EQ(s.objects.size(), 1u);
  const Light& l = s.light;
  EXPECT_EQ(l.type, LightType::Point);
  expect_near(l.position, {2, 3, 4});
  expect_near(l.direction, {0, 0, -1});
  expect_near(l.right, {1, 0, 0});
  EXPECT_EQ(l.color, glm::vec3(1.0f, 0.5f, 0.25f));
  EXPECT_EQ(l.intensity, 1.0f);  // photometric intensity is not used
  EXPECT_EQ(l.shape, LightShape::Rect);
  EXPECT_EQ(l.size, glm::vec2(1.0f, 0.5f));
  EXPECT_FLOAT_EQ(l.radius, 0.7f);
  // Command-line flags beat both extras.
  SceneOptions o;
  o.light.shape = LightShape::Sphere;
  o.light.radius = 2.0f;
  const Scene t = load_scene(path.string(), o);
  EXPECT_EQ(t.light.shape, LightShape::Sphere);
  EXPECT_EQ(t.light.radius, 2.0f);
  EXPECT_EQ(t.light.size, glm::vec2(1.0f, 0.5f));
}

TEST(Gltf, DirectionalAndSpotLights) {
  ScratchDir dir;
  for (const std::string type : {"directional", "spot"}) {
    GltfBuilder g = lit_quad();
    json light = {{"type", type}};
    if (type == "spot") light["spot"] = {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}};
    g.doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array({light});
    // Rotated -90 degrees about x: the light's -z points down (-y).
    const double s45 = std::sqrt(0.5);
    g.doc["nodes"].push_back({{"rotation", {-s45, 0, 0, s45}}, {"translation", {0, 10, 0}},
                              {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    g.scene({0, 1});
    const Scene s = load_gltf(g.write_gltf(dir.path(), type), no_floor());
    expect_near(s.light.direction, {0, -1, 0});
    if (type == "directional") {
      EXPECT_EQ(s.light.type, LightType::Directional);
      // Stand-in position: up the light from the bounds' centre (0.5, 0.5, 0).
      const glm::vec3 up = s.light.position - glm::vec3(0.5f, 0.5f, 0.0f);
      expect_near(glm::normalize(up), {0, 1, 0});
      EXPECT_EQ(s.light.shape, LightShape::Sphere);  // the scene default
      EXPECT_NEAR(s.light.radius, 0.04f * 0.5f * std::sqrt(2.0f), 1e-6f);
    } else {
      EXPECT_EQ(s.light.type, LightType::Spot);
      expect_near(s.light.position, {0, 10, 0});
      EXPECT_NEAR(s.light.inner_cone_degrees, 0.2 * 180 / std::numbers::pi, 1e-4);
      EXPECT_NEAR(s.light.outer_cone_degrees, 0.6 * 180 / std::numbers::pi, 1e-4);
    }
  }
}

TEST(Gltf, SparseAccessorReplacesElements) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  // Replace vertex 2 of POSITION (accessor 0) with (5, 5, 5).
  const std::uint16_t which = 2;
  const glm::vec3 value(5.0f);
  const std::size_t io = g.append(&which, 2), vo = g.append(&value, 12);
  const int iv = g.view(io, 2), vv = g.view(vo, 12);
  g.doc["accessors"][0]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", 5123}}}, {"values", {{"bufferView", vv}}}};
  const Mesh m = load_gltf(g.write_gltf(dir.path(), "sparse"), no_floor()).objects.at(0).mesh;
  EXPECT_EQ(m.positions[2], glm::vec3(5.0f));
  EXPECT_EQ(m.positions[1], glm::vec3(1, 0, 0));
}

TEST(Gltf, SparseIndexAccessor) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  // Index accessor 2 (0,1,2, 0,2,3): element 4 becomes 1, giving triangle (0, 1, 3).
  const std::uint8_t which = 4;
  const std::uint16_t value = 1;
  const std::size_t io = g.append(&which, 1), vo = g.append(&value, 2);
  g.doc["accessors"][2]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", g.view(io, 1)}, {"componentType", 5121}}},
                                     {"values", {{"bufferView", g.view(vo, 2)}}}};
  EXPECT_EQ(load_gltf(g.write_gltf(dir.path(), "si"), no_floor()).objects.at(0).mesh.indices, (Idx{0, 1, 2, 0, 1, 3}));
}

TEST(Gltf, QuantizedPositionsWithKhrMeshQuantization) {
  ScratchDir dir;
  GltfBuilder g;
  const std::int16_t q[12] = {0, 0, 0, 32767, 0, 0, 32767, 32767, 0, -32767, -32768, 0};
  const std::size_t off = g.append(q, sizeof q);
  const int pos = g.accessor(g.view(off, sizeof q), 5122, 4, "VEC3");
  g.doc["accessors"][pos]["normalized"] = true;
  const int nrm = g.vec3s(std::vector<glm::vec3>(4, glm::vec3(0, 0, 1)));
  g.mesh(pos, g.indices(quad_indices()), nrm);
  g.node({{"mesh", 0}});
  g.scene({0});
  g.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
  g.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
  const Mesh m = load_gltf(g.write_gltf(dir.path(), "quant"), no_floor()).objects.at(0).mesh;
  EXPECT_EQ(m.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(m.positions[2], glm::vec3(1, 1, 0));
  EXPECT_EQ(m.positions[3], glm::vec3(-1, -1, 0));  // -32768 clamps to -1 (glTF 2.0's normalized-integer rule)
}

TEST(Gltf, PrimitivesMergePerMaterial) {
  ScratchDir dir;
  GltfBuilder g;
  const int pos = g.vec3s(quad_positions());
  const int nrm = g.vec3s(std::vector<glm::vec3>(4, glm::vec3(0, 0, 1)));
  const int t0 = g.indices(std::vector<std::uint16_t>{0, 1, 2}), t1 = g.indices(std::vector<std::uint16_t>{0, 2, 3});
  g.doc["materials"] = json::array({{{"name", "red"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 0, 0, 1}}}}},
                                    {{"name", "blue"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0, 0, 1, 1}}}}}});
  auto prim = [&](int idx, int mat) { return json{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", idx}, {"material", mat}}; };
  g.push("meshes", {{"name", "same"}, {"primitives", {prim(t0, 0), prim(t1, 0)}}});
  g.push("meshes", {{"name", "two"}, {"primitives", {prim(t0, 0), prim(t1, 1)}}});
  g.node({{"mesh", 0}});
  g.node({{"mesh", 1}});
  g.scene({0, 1});
  const Scene s = load_gltf(g.write_gltf(dir.path(), "mats"), no_floor());
  ASSERT_EQ(s.objects.size(), 3u);
  // One material: one mesh, and adjacency sees the diagonal the two primitives share.
  EXPECT_EQ(s.objects[0].mesh.name, "same");
  EXPECT_EQ(s.objects[0].mesh.triangle_count(), 2u);
  EXPECT_EQ(prepare_mesh(s.objects[0].mesh).edges.manifold_edges, 1u);
  EXPECT_EQ(s.objects[0].albedo, glm::vec3(1, 0, 0));
  EXPECT_EQ(s.objects[1].mesh.name, "two [red]");
  EXPECT_EQ(s.objects[2].mesh.name, "two [blue]");
  EXPECT_EQ(s.objects[2].albedo, glm::vec3(0, 0, 1));
}

TEST(Gltf, DefaultSceneSelectionAndRootNodesWithoutScenes) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.node({{"mesh", 0}, {"translation", {7, 0, 0}}});
  g.doc["scenes"] = json::array({{{"nodes", {0}}}, {{"nodes", {1}}}});
  g.doc["scene"] = 1;
  const Scene s = load_gltf(g.write_gltf(dir.path(), "two"), no_floor());
  ASSERT_EQ(s.objects.size(), 1u);
  expect_near(apply(s.objects[0].transform, {0, 0, 0}), {7, 0, 0});
  g.doc.erase("scene");
  g.doc.erase("scenes");
  const Scene r = load_gltf(g.write_gltf(dir.path(), "none"), no_floor());
  EXPECT_EQ(r.objects.size(), 2u);
  EXPECT_TRUE(has_warning(r, "no scenes"));
}

TEST(Gltf, DefaultStagingFramesTheSceneAndAddsAFloor) {
  ScratchDir dir;
  const auto path = lit_quad().write_gltf(dir.path(), "staged");
  const Scene s = load_gltf(path);  // Auto, no light in the file
  ASSERT_EQ(s.objects.size(), 2u);
  const Object& floor = s.objects[1];
  EXPECT_FALSE(floor.casts_shadow);
  EXPECT_EQ(bounds_of(floor.mesh, floor.transform).min.y, 0.0f);  // at the quad's lowest y
  expect_near(s.camera.target, {0.5f, 0.5f, 0.0f});
  EXPECT_GT(s.light.position.y, 1.0f);  // above the quad
  const glm::mat4 vp = glm::perspective(glm::radians(s.camera.fov_y_degrees), 4.0f / 3.0f, s.camera.near, s.camera.far) *
                       glm::lookAt(s.camera.eye, s.camera.target, s.camera.up);
  for (const auto& p : quad_positions()) {
    const glm::vec4 q = vp * glm::vec4(p, 1.0f);
    EXPECT_LT(std::abs(q.x), q.w);
    EXPECT_LT(std::abs(q.y), q.w);
    EXPECT_LT(std::abs(q.z), q.w);
  }
  GltfOptions on;
  on.floor = FloorMode::On;
  EXPECT_EQ(load_gltf(path, on).objects.size(), 2u);
  EXPECT_EQ(load_gltf(path, no_floor()).objects.size(), 1u);
}

TEST(Gltf, AcceptedExtensionsAndPercentEncodedUris) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["extensionsUsed"] = {"KHR_materials_unlit", "KHR_texture_transform"};
  g.doc["extensionsRequired"] = {"KHR_materials_unlit", "KHR_texture_transform"};
  g.set_buffer("my%20buffer.bin");
  write_bytes(dir / "my buffer.bin", g.bin);
  write_text(dir / "ext.gltf", g.doc.dump());
  EXPECT_EQ(load_gltf(dir / "ext.gltf", no_floor()).objects.size(), 1u);
}

TEST(Gltf, ImagesAreNotReadButTheirUrisAreChecked) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.doc["images"] = json::array({{{"uri", "textures/missing.png"}}});
  const Scene s = load_gltf(g.write_gltf(dir.path(), "img"), no_floor());
  EXPECT_EQ(s.objects.size(), 1u);
}

TEST(Gltf, SubfolderBuffersAreInside) {
  ScratchDir dir;
  GltfBuilder g = lit_quad();
  g.set_buffer("data/q.bin");
  write_bytes(dir / "data" / "q.bin", g.bin);
  write_text(dir / "sub.gltf", g.doc.dump());
  EXPECT_EQ(load_gltf(dir / "sub.gltf", no_floor()).objects.size(), 1u);
}
