// glTF files from elsewhere: the Khronos samples and the malformed files that Debian's
// assimp-testmodels package ships (apt-get install assimp-testmodels). Valid ones must load with
// the expected geometry, the malformed ones must be refused for the right reason, and none may
// crash. Skipped when the package is not installed.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scene/error.h"
#include "scene/gltf.h"
#include "scene/prepare.h"

using namespace penumbra::scene;
namespace fs = std::filesystem;

namespace {

const fs::path kRoot = "/usr/share/assimp/models/glTF2";

#define REQUIRE_MODELS()                                                                  \
  if (!fs::is_directory(kRoot)) GTEST_SKIP() << kRoot << " absent (apt-get install assimp-testmodels)"

std::string refusal(const fs::path& f) {
  try {
    load_gltf(f);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "loaded";
}

std::size_t triangles(const Scene& s) {
  std::size_t n = 0;
  for (const auto& o : s.objects)
    if (o.casts_shadow) n += o.mesh.triangle_count();
  return n;
}

}  // namespace

TEST(GltfRealFiles, KhronosBoxInEveryContainer) {
  REQUIRE_MODELS();
  for (const char* f : {"BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
                        "BoxTextured-glTF-Embedded/BoxTextured.gltf"}) {
    SCOPED_TRACE(f);
    GltfOptions o;
    o.floor = FloorMode::Off;
    const Scene s = load_gltf(kRoot / f, o);
    ASSERT_EQ(s.objects.size(), 1u);
    const MeshInfo m = describe(s.objects[0]);
    // The sample cube: 24 vertices split at normal/UV seams, 8 corners, closed.
    EXPECT_EQ(m.triangles, 12u);
    EXPECT_EQ(m.vertices, 24u);
    EXPECT_EQ(m.welded_vertices, 8u);
    EXPECT_TRUE(m.closed());
    EXPECT_EQ(m.bounds.extent(), glm::vec3(1.0f));
  }
}

TEST(GltfRealFiles, EngineAndOtherSamplesLoad) {
  REQUIRE_MODELS();
  const Scene engine = load_gltf(kRoot / "2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
  EXPECT_EQ(triangles(engine), 121496u);
  EXPECT_EQ(load_gltf(kRoot / "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf").objects.size(), 2u);  // + floor
  const Scene cams = load_gltf(kRoot / "cameras/Cameras.gltf");
  EXPECT_EQ(triangles(cams), 2u);
}

TEST(GltfRealFiles, MalformedSamplesAreRefusedForTheirFault) {
  REQUIRE_MODELS();
  const std::pair<const char*, const char*> cases[] = {
      {"IndexOutOfRange/IndexOutOfRange.gltf", "meshes[0].primitives[0].indices: element 0 is 255, out of range for 24 vertices"},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", "meshes[0].primitives[0].indices: element 0 is 65535, out of range"},
      {"RecursiveNodes/RecursiveNodes.gltf", "node graph has a cycle"},
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "meshes[0].primitives[0].attributes.POSITION: vertex 0 is not finite"},
      {"MissingBin/BoxTextured.gltf", "buffers[0].uri: file 'BoxTextured0.bin' not found"},
      {"SchemaFailures/sceneWrongType.gltf", "scene: expected an integer, got a string"},
      {"wrongTypes/badArray.gltf", "meshes[0].primitives: expected an array, got an object"},
      {"wrongTypes/badString.gltf", "scenes[0].name: expected a string, got an integer"},
      {"wrongTypes/badUint.gltf", "baseColorTexture.index: must be in 0..2147483647, got -1"},
      {"wrongTypes/badObject.gltf", "materials[0].pbrMetallicRoughness: expected an object, got an array"},
      {"wrongTypes/badExtension.gltf", "extensions.KHR_texture_transform: expected an object, got a string"},
      {"wrongTypes/badNumber.gltf", "materials[0].normalTexture"},
      {"draco/2CylinderEngine.gltf", "extensionsRequired[0]: unsupported required extension 'KHR_draco_mesh_compression'"},
      {"IncorrectVertexArrays/Cube.gltf", "bufferViews[2]: byteOffset 504 + byteLength 432 runs past the end of buffers[0]"},
  };
  for (auto [file, problem] : cases) {
    SCOPED_TRACE(file);
    const std::string msg = refusal(kRoot / file);
    EXPECT_EQ(msg.rfind((kRoot / file).string() + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(problem), std::string::npos) << msg;
  }
}

TEST(GltfRealFiles, NoFileCrashesTheLoader) {
  REQUIRE_MODELS();
  int seen = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path("/usr/share/assimp/models"))) {
    const std::string ext = e.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    ++seen;
    const std::string msg = refusal(e.path());  // a SceneError or a load; anything else fails the test
    EXPECT_TRUE(msg == "loaded" || msg.rfind(e.path().string() + ": ", 0) == 0) << msg;
  }
  EXPECT_GT(seen, 40);
}
