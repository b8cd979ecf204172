// The built-in scenes (scene/builtin.h, scene/bunny.h): the bunny's data and exact 5.0 scale,
// resolution-to-triangle-count formulas, and that every scene's camera sees its casters and the
// shadow its light throws on the floor.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/builtin.h"
#include "scene/bunny.h"
#include "scene/error.h"
#include "scene/load.h"
#include "scene/prepare.h"

using namespace penumbra::scene;

namespace {

const Object& caster(const Scene& s) {
  for (const auto& o : s.objects)
    if (o.casts_shadow) return o;
  throw std::runtime_error("no caster");
}

std::size_t caster_triangles(const Scene& s) {
  std::size_t n = 0;
  for (const auto& o : s.objects)
    if (o.casts_shadow) n += o.mesh.triangle_count();
  return n;
}

// Inside the view frustum (aspect 4:3, as the CLI's default resolution).
bool in_view(const Camera& c, glm::vec3 p) {
  const glm::mat4 vp = glm::perspective(glm::radians(c.fov_y_degrees), 4.0f / 3.0f, c.near, c.far) * glm::lookAt(c.eye, c.target, c.up);
  const glm::vec4 q = vp * glm::vec4(p, 1.0f);
  return q.w > 0.0f && std::abs(q.x) <= q.w && std::abs(q.y) <= q.w && q.z >= -q.w && q.z <= q.w;
}

}  // namespace

TEST(Bunny, DataIsTheNpmPackagesMesh) {
  const Mesh b = make_bunny_mesh();
  EXPECT_EQ(b.positions.size(), 1839u);
  EXPECT_EQ(b.triangle_count(), 3674u);
  EXPECT_EQ(b.normals.size(), 1839u);
  const PreparedMesh p = prepare_mesh(b);
  EXPECT_EQ(p.positions.size(), 1839u);  // no duplicate positions
  EXPECT_EQ(p.degenerate_triangles, 0u);
  EXPECT_TRUE(p.edges.closed());  // the package's bunny is closed: 5511 edges, genus 0
  EXPECT_EQ(p.edges.edges, 5511u);
}

TEST(Bunny, BoundingBoxIsExactlyFiveTallOnTheFloor) {
  const Bounds b = bounds_of(make_bunny_mesh());
  EXPECT_EQ(b.max.y - b.min.y, 5.0f);
  EXPECT_EQ(b.min.y, 0.0f);
  EXPECT_EQ(b.max.y, bunny_height);
  // Centred on x and z; the package's aspect (9.907 wide, 9.658 tall, 7.540 deep) kept.
  EXPECT_NEAR(b.min.x + b.max.x, 0.0f, 1e-5f);
  EXPECT_NEAR(b.min.z + b.max.z, 0.0f, 1e-5f);
  EXPECT_NEAR(b.extent().x, 5.0 * 9.907325 / 9.657897, 1e-4);
  EXPECT_NEAR(b.extent().z, 5.0 * 7.540472 / 9.657897, 1e-4);
}

TEST(Bunny, SceneIsTheDefaultOfTheCommandLine) {
  const Scene s = make_builtin_scene("bunny");
  EXPECT_EQ(s.name, "bunny");
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_FALSE(s.objects[0].casts_shadow);  // the floor
  EXPECT_EQ(s.objects[1].mesh.name, "bunny");
  EXPECT_EQ(bounds_of(s.objects[1].mesh, s.objects[1].transform).min.y, 0.0f);  // rests on y = 0
  EXPECT_EQ(load_scene("bunny").objects[1].mesh.positions, s.objects[1].mesh.positions);
}

TEST(Builtin, ResolutionGivesTheDocumentedTriangleCounts) {
  EXPECT_EQ(caster_triangles(make_builtin_scene("torus", 16)), 1024u);
  EXPECT_EQ(caster_triangles(make_builtin_scene("torus", 5)), 100u);
  EXPECT_EQ(caster_triangles(make_builtin_scene("torus")), 4u * 32 * 32);
  EXPECT_EQ(caster_triangles(make_builtin_scene("knot", 8)), 1024u);
  EXPECT_EQ(caster_triangles(make_builtin_scene("knot", 3)), 144u);
  EXPECT_EQ(caster_triangles(make_builtin_scene("sphere", 10)), 4u * 10 * 9);
  EXPECT_EQ(caster_triangles(make_builtin_scene("fence", 8)), 12u * (8 + 2));
  EXPECT_EQ(caster_triangles(make_builtin_scene("fence", 20)), 12u * (20 + 5));
  EXPECT_EQ(caster_triangles(make_builtin_scene("boxes")), 12u);
}

TEST(Builtin, EveryScenesCastersAreClosedAndItsShadowIsInView) {
  for (std::string_view name : builtin_scene_names()) {
    SCOPED_TRACE(std::string(name));
    const Scene s = make_builtin_scene(name);
    EXPECT_EQ(s.name, name == "shapes" ? "shapes" : std::string(name));
    ASSERT_GE(s.objects.size(), 2u);
    bool shadow_seen = false, caster_seen = false;
    for (const auto& o : s.objects) {
      if (!o.casts_shadow) {
        EXPECT_EQ(bounds_of(o.mesh, o.transform).max.y, 0.0f);  // the floor is y = 0
        continue;
      }
      EXPECT_TRUE(describe(o).closed()) << o.mesh.name;  // welded: faceted boxes close too
      for (const auto& p : o.mesh.positions) {
        const glm::vec3 w = glm::vec3(o.transform * glm::vec4(p, 1.0f));
        // Above the floor (the shapes scene, kept as the frame golden test draws it, lets its
        // torus dip through).
        if (name != "shapes") {
          EXPECT_GE(w.y, -1e-5f);
        }
        caster_seen = caster_seen || in_view(s.camera, w);
        // Where the ray from the light through this vertex meets the floor: the shadow.
        const glm::vec3 L = s.light.position;
        if (L.y > w.y + 1e-3f) {
          const glm::vec3 hit = L + (w - L) * (L.y / (L.y - w.y));
          shadow_seen = shadow_seen || in_view(s.camera, hit);
        }
      }
    }
    EXPECT_TRUE(caster_seen);
    EXPECT_TRUE(shadow_seen);
    EXPECT_GT(s.light.position.y, 0.0f);
    EXPECT_GT(s.light.radius, 0.0f);
    EXPECT_NEAR(glm::length(s.light.direction), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(s.light.direction, s.light.right), 0.0f, 1e-5f);
  }
}

TEST(Builtin, BoxesLayoutDescribesTheScene) {
  const Scene s = make_builtin_scene("boxes");
  const Object& box = caster(s);
  const Bounds b = bounds_of(box.mesh, box.transform);
  EXPECT_EQ(b.min, BoxesLayout::centre - BoxesLayout::half);
  EXPECT_EQ(b.max, BoxesLayout::centre + BoxesLayout::half);
  EXPECT_EQ(s.light.position, BoxesLayout::light_position);
  EXPECT_EQ(s.light.radius, BoxesLayout::light_radius);
  EXPECT_EQ(s.light.position.x, BoxesLayout::centre.x);  // straight above the box
  EXPECT_EQ(s.light.position.z, BoxesLayout::centre.z);
}

// The slabs scene (issue 23): two slabs as SlabsLayout says, and, seen from the light's centre,
// the two +x edges (at the slabs' mid-planes; the slabs are 0.1 thick) meet the floor on one
// line while the slabs are offset in z: the penumbrae lie one inside the other there.
TEST(Builtin, SlabsLayoutDescribesTheScene) {
  const Scene s = make_builtin_scene("slabs");
  std::vector<Bounds> slabs;
  for (const auto& o : s.objects)
    if (o.casts_shadow) slabs.push_back(bounds_of(o.mesh, o.transform));
  ASSERT_EQ(slabs.size(), 2u);
  EXPECT_EQ(slabs[0].min, SlabsLayout::upper_centre - SlabsLayout::half);
  EXPECT_EQ(slabs[0].max, SlabsLayout::upper_centre + SlabsLayout::half);
  EXPECT_EQ(slabs[1].min, SlabsLayout::lower_centre - SlabsLayout::half);
  EXPECT_EQ(slabs[1].max, SlabsLayout::lower_centre + SlabsLayout::half);
  EXPECT_GT(slabs[0].min.y, slabs[1].max.y);   // one above the other
  EXPECT_EQ(s.light.position, SlabsLayout::light_position);
  EXPECT_EQ(s.light.radius, SlabsLayout::light_radius);
  const glm::vec3 L = s.light.position;
  auto floor_x = [&](float x, float y) { return L.x + (x - L.x) * L.y / (L.y - y); };
  EXPECT_NEAR(floor_x(SlabsLayout::upper_centre.x + SlabsLayout::half.x, SlabsLayout::upper_centre.y),
              floor_x(SlabsLayout::lower_centre.x + SlabsLayout::half.x, SlabsLayout::lower_centre.y), 1e-5f);
  // Offset in z: each slab covers z the other does not.
  EXPECT_LT(slabs[0].min.z, slabs[1].min.z);
  EXPECT_LT(slabs[0].max.z, slabs[1].max.z);
}

TEST(Builtin, ShapesIsTheDefaultScene) {
  const Scene a = make_builtin_scene("shapes"), b = make_default_scene();
  EXPECT_EQ(b.name, "default");
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) EXPECT_EQ(a.objects[i].mesh.positions, b.objects[i].mesh.positions);
}

TEST(Builtin, RefusesUnknownNamesAndBadResolutions) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { make_builtin_scene("teapot"); }).find("unknown scene"), std::string::npos);
  EXPECT_NE(message([] { make_builtin_scene("torus", 2); }).find("resolution must be in 3..2048, got 2"), std::string::npos);
  EXPECT_NE(message([] { make_builtin_scene("torus", 5000); }).find("3..2048"), std::string::npos);
  EXPECT_NE(message([] { make_builtin_scene("bunny", 4); }).find("must be in 64..3674"), std::string::npos);
  EXPECT_NE(message([] { make_builtin_scene("bunny", 5000); }).find("must be in 64..3674"), std::string::npos);
  EXPECT_NE(message([] { make_builtin_scene("boxes", 4); }).find("no resolution"), std::string::npos);
  EXPECT_NE(message([] { make_builtin_scene("slabs", 4); }).find("no resolution"), std::string::npos);
  EXPECT_NE(message([] { load_scene("teapot"); }).find("teapot: unknown scene: expected bunny|"), std::string::npos);
  EXPECT_NE(message([] { load_scene("model.obj"); }).find("PATH.gltf|PATH.glb"), std::string::npos);
}

// The bunny's second mesh resolution (report table 5.2): meshoptimizer toward the asked triangle
// count, still closed (its shadow volumes stay exact) and the same 5.0 units tall. It is the
// shadow-only LOD (report 1.3): the object's own mesh, which receives, stays the full bunny.
TEST(Builtin, SimplifiedBunnyIsClosedAndKeepsItsSize) {
  const Scene full = make_builtin_scene("bunny");
  const Scene s = make_builtin_scene("bunny", 1000);
  ASSERT_EQ(s.objects.size(), full.objects.size());
  EXPECT_FALSE(full.objects.back().shadow_mesh.has_value());
  ASSERT_TRUE(s.objects.back().shadow_mesh.has_value());
  EXPECT_EQ(s.objects.back().mesh.positions, full.objects.back().mesh.positions);
  EXPECT_EQ(s.objects.back().mesh.indices, full.objects.back().mesh.indices);
  Object lod = s.objects.back();
  lod.mesh = *lod.shadow_mesh;
  const MeshInfo m = describe(lod);
  EXPECT_LE(m.triangles, 1000u);
  EXPECT_GE(m.triangles, 900u);
  EXPECT_TRUE(m.closed());
  const MeshInfo f = describe(full.objects.back());
  EXPECT_NEAR(m.bounds.max.y - m.bounds.min.y, f.bounds.max.y - f.bounds.min.y, 0.05f);
}

TEST(Builtin, LightOverridesApply) {
  SceneOptions o;
  o.light.shape = LightShape::Rect;
  o.light.size = glm::vec2(2.0f, 0.5f);
  const Scene s = load_scene("boxes", o);
  EXPECT_EQ(s.light.shape, LightShape::Rect);
  EXPECT_EQ(s.light.size, glm::vec2(2.0f, 0.5f));
  EXPECT_EQ(s.light.radius, BoxesLayout::light_radius);  // untouched
  o = SceneOptions{};
  o.light.radius = 1.25f;
  EXPECT_EQ(load_scene("bunny", o).light.radius, 1.25f);
  o.light.radius = -1.0f;
  EXPECT_THROW(load_scene("bunny", o), SceneError);
}
