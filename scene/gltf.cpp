// glTF loading: bounded file read, validation (gltf_validate.h), tinygltf with file access
// confined to the glTF's folder, then conversion of the tinygltf model into a scene::Scene.
#include "scene/gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <system_error>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

#include "scene/error.h"
#include "scene/framing.h"
#include "scene/gltf_validate.h"

namespace penumbra::scene {

namespace fs = std::filesystem;
using namespace gltf_detail;

namespace {

std::vector<std::uint8_t> read_bounded(const fs::path& p, std::uint64_t max_bytes, const std::string& file) {
  std::error_code ec;
  const auto st = fs::status(p, ec);
  if (ec || !fs::exists(st)) throw SceneError(file, "", "cannot open: no such file");
  if (!fs::is_regular_file(st)) throw SceneError(file, "", "cannot open: not a regular file");
  const std::uint64_t size = fs::file_size(p, ec);
  if (ec) throw SceneError(file, "", "cannot read: " + ec.message());
  if (size > max_bytes)
    throw SceneError(file, "", "file is " + std::to_string(size) + " bytes, over the limit of " + std::to_string(max_bytes));
  std::ifstream in(p, std::ios::binary);
  if (!in) throw SceneError(file, "", "cannot open for reading");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw SceneError(file, "", "read error");
  return bytes;
}

// ---- tinygltf file access, confined to the glTF's folder (defence in depth: the validator has
// already confined every URI; these callbacks make sure tinygltf cannot open anything else).
struct FsGuard {
  fs::path root;
  std::uint64_t max_bytes = 0;
};

bool guarded(const std::string& path, void* user, fs::path& resolved) {
  const auto* g = static_cast<const FsGuard*>(user);
  std::error_code ec;
  resolved = fs::weakly_canonical(fs::path(path), ec);
  return !ec && inside(resolved, g->root);
}

bool fs_exists(const std::string& path, void* user) {
  fs::path r;
  std::error_code ec;
  return guarded(path, user, r) && fs::is_regular_file(r, ec);
}

std::string fs_expand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion

bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  fs::path r;
  if (!guarded(path, user, r)) {
    if (err) *err += "refused: outside the glTF's folder";
    return false;
  }
  std::error_code ec;
  const std::uint64_t size = fs::file_size(r, ec);
  if (ec || size > static_cast<const FsGuard*>(user)->max_bytes) {
    if (err) *err += ec ? ec.message() : "over the size limit";
    return false;
  }
  std::ifstream in(r, std::ios::binary);
  out->resize(static_cast<std::size_t>(size));
  if (!in || (size > 0 && !in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size)))) {
    if (err) *err += "read error";
    return false;
  }
  return true;
}

bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled";
  return false;
}

// Images are not used by Penumbra's shaders: accept them undecoded.
bool no_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

std::string at(const std::string& p, std::string_view k) { return p + "." + std::string(k); }
std::string at(const std::string& p, std::size_t i) { return p + "[" + std::to_string(i) + "]"; }
std::string idx(const char* what, std::size_t i) { return std::string(what) + "[" + std::to_string(i) + "]"; }

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

std::string vec_str(glm::vec3 v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%g, %g, %g)", double(v.x), double(v.y), double(v.z));
  return buf;
}

bool finite(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// ---- The model -> scene conversion.
class Converter {
 public:
  Converter(const tinygltf::Model& m, const std::string& file, const LoadLimits& limits, Scene& scene)
      : m_(m), file_(file), limits_(limits), scene_(scene), meshes_(m.meshes.size()) {}

  void run(const GltfOptions& options);

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& problem) const { throw SceneError(file_, path, problem); }
  void warn(const std::string& w) { scene_.warnings.push_back(file_ + ": " + w); }

  // Bytes [offset, offset + need) of bufferViews[v], checked against the buffer as loaded.
  const std::uint8_t* view_bytes(int v, std::uint64_t offset, std::uint64_t need, const std::string& path) const;
  // Every element of an accessor as floats, `comps` per element (normalized integers mapped to
  // [0, 1] / [-1, 1] as glTF 2.0's accessor rules say), with sparse substitution.
  std::vector<float> read_floats(int accessor, int comps, const std::string& path) const;
  std::vector<std::uint32_t> read_indices(int accessor) const;
  struct Part {
    Mesh mesh;
    int material = -1;
  };
  // The triangle primitives of meshes[index], merged per material (in order of first use).
  const std::vector<Part>& mesh(int index);
  void append_primitive(Mesh& out, const tinygltf::Primitive& pr, const std::string& path);
  glm::mat4 local_transform(const tinygltf::Node& n) const;
  void area_light_extras(const tinygltf::Value& extras, Light& l) const;

  const tinygltf::Model& m_;
  const std::string& file_;
  const LoadLimits& limits_;
  Scene& scene_;
  std::vector<std::optional<std::vector<Part>>> meshes_;
  std::uint64_t total_vertices_ = 0;
};

const std::uint8_t* Converter::view_bytes(int v, std::uint64_t offset, std::uint64_t need, const std::string& path) const {
  if (v < 0 || static_cast<std::size_t>(v) >= m_.bufferViews.size()) fail(path, "bufferView " + std::to_string(v) + " does not exist");
  const tinygltf::BufferView& bv = m_.bufferViews[static_cast<std::size_t>(v)];
  if (bv.buffer < 0 || static_cast<std::size_t>(bv.buffer) >= m_.buffers.size())
    fail(idx("bufferViews", static_cast<std::size_t>(v)), "buffer does not exist");
  const auto& data = m_.buffers[static_cast<std::size_t>(bv.buffer)].data;
  if (offset + need > bv.byteLength || bv.byteOffset + bv.byteLength > data.size())
    fail(path, "reads past the end of " + idx("bufferViews", static_cast<std::size_t>(v)));
  return data.data() + bv.byteOffset + offset;
}

float component(const std::uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(static_cast<float>(v) / 127.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? static_cast<float>(p[0]) / 255.0f : static_cast<float>(p[0]);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(static_cast<float>(v) / 32767.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? static_cast<float>(v) / 65535.0f : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return static_cast<float>(v);
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

std::uint32_t unsigned_value(const std::uint8_t* p, int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return p[0];
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

int type_code(const std::string& t) {
  const int n = component_count(t);
  return t.rfind("MAT", 0) == 0 ? 32 + (n == 4 ? 2 : n == 9 ? 3 : 4) : (n == 1 ? 64 + 1 : n);
}

std::vector<float> Converter::read_floats(int ai, int comps, const std::string& path) const {
  const tinygltf::Accessor& a = m_.accessors.at(static_cast<std::size_t>(ai));
  const std::string ap = idx("accessors", static_cast<std::size_t>(ai));
  if (a.type != type_code(comps == 3 ? "VEC3" : comps == 2 ? "VEC2" : comps == 4 ? "VEC4" : "SCALAR"))
    fail(path, ap + " has the wrong type");
  const std::size_t cs = component_size(a.componentType);
  const std::size_t esize = cs * static_cast<std::size_t>(comps);
  std::vector<float> out(a.count * static_cast<std::size_t>(comps), 0.0f);
  if (a.bufferView >= 0) {
    const auto& bv = m_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    const std::size_t stride = bv.byteStride ? bv.byteStride : esize;
    const std::uint8_t* base = view_bytes(a.bufferView, a.byteOffset, (a.count - 1) * stride + esize, ap);
    for (std::size_t i = 0; i < a.count; ++i)
      for (std::size_t k = 0; k < static_cast<std::size_t>(comps); ++k)
        out[i * static_cast<std::size_t>(comps) + k] = component(base + i * stride + k * cs, a.componentType, a.normalized);
  }
  if (a.sparse.isSparse) {
    const std::size_t n = static_cast<std::size_t>(a.sparse.count);
    const std::string sp = at(ap, "sparse");
    const std::size_t ics = component_size(a.sparse.indices.componentType);
    const std::uint8_t* ib = view_bytes(a.sparse.indices.bufferView, static_cast<std::uint64_t>(a.sparse.indices.byteOffset), n * ics, at(sp, "indices"));
    const std::uint8_t* vb = view_bytes(a.sparse.values.bufferView, static_cast<std::uint64_t>(a.sparse.values.byteOffset), n * esize, at(sp, "values"));
    for (std::size_t s = 0; s < n; ++s) {
      const std::uint32_t target = unsigned_value(ib + s * ics, a.sparse.indices.componentType);
      if (target >= a.count)
        fail(at(sp, "indices"), "element " + std::to_string(s) + " is " + std::to_string(target) + ", past the accessor's count " +
                                    std::to_string(a.count));
      for (std::size_t k = 0; k < static_cast<std::size_t>(comps); ++k)
        out[target * static_cast<std::size_t>(comps) + k] = component(vb + s * esize + k * cs, a.componentType, a.normalized);
    }
  }
  return out;
}

std::vector<std::uint32_t> Converter::read_indices(int ai) const {
  const tinygltf::Accessor& a = m_.accessors.at(static_cast<std::size_t>(ai));
  const std::string ap = idx("accessors", static_cast<std::size_t>(ai));
  const std::size_t cs = component_size(a.componentType);
  std::vector<std::uint32_t> out(a.count, 0);
  if (a.bufferView >= 0) {
    const auto& bv = m_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    const std::size_t stride = bv.byteStride ? bv.byteStride : cs;
    const std::uint8_t* base = view_bytes(a.bufferView, a.byteOffset, (a.count - 1) * stride + cs, ap);
    for (std::size_t i = 0; i < a.count; ++i) out[i] = unsigned_value(base + i * stride, a.componentType);
  }
  if (a.sparse.isSparse) {
    const std::size_t n = static_cast<std::size_t>(a.sparse.count);
    const std::string sp = at(ap, "sparse");
    const std::size_t ics = component_size(a.sparse.indices.componentType);
    const std::uint8_t* ib = view_bytes(a.sparse.indices.bufferView, static_cast<std::uint64_t>(a.sparse.indices.byteOffset), n * ics, at(sp, "indices"));
    const std::uint8_t* vb = view_bytes(a.sparse.values.bufferView, static_cast<std::uint64_t>(a.sparse.values.byteOffset), n * cs, at(sp, "values"));
    for (std::size_t s = 0; s < n; ++s) {
      const std::uint32_t target = unsigned_value(ib + s * ics, a.sparse.indices.componentType);
      if (target >= a.count)
        fail(at(sp, "indices"), "element " + std::to_string(s) + " is " + std::to_string(target) + ", past the accessor's count " +
                                    std::to_string(a.count));
      out[target] = unsigned_value(vb + s * cs, a.componentType);
    }
  }
  return out;
}

void Converter::append_primitive(Mesh& out, const tinygltf::Primitive& pr, const std::string& path) {
  const int mode = pr.mode < 0 ? TINYGLTF_MODE_TRIANGLES : pr.mode;
  static const char* kModes[] = {"points", "lines", "line loop", "line strip", "triangles", "triangle strip", "triangle fan"};
  if (mode < TINYGLTF_MODE_TRIANGLES) {
    warn(path + ": mode " + std::to_string(mode) + " (" + kModes[mode] + ") skipped: only triangles are drawn");
    return;
  }
  const auto pos_it = pr.attributes.find("POSITION");
  if (pos_it == pr.attributes.end()) {
    warn(path + ": no POSITION attribute, skipped");
    return;
  }
  const std::string pos_path = at(at(path, "attributes"), "POSITION");
  const std::vector<float> pos = read_floats(pos_it->second, 3, pos_path);
  const std::size_t nv = pos.size() / 3;
  for (std::size_t i = 0; i < nv; ++i) {
    const glm::vec3 p(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]);
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      fail(pos_path, "vertex " + std::to_string(i) + " is not finite " + vec_str(p));
  }
  std::vector<float> nrm;
  if (const auto it = pr.attributes.find("NORMAL"); it != pr.attributes.end()) {
    const std::string np = at(at(path, "attributes"), "NORMAL");
    nrm = read_floats(it->second, 3, np);
    if (nrm.size() != pos.size()) fail(np, "count differs from POSITION's");
    for (std::size_t i = 0; i < nv; ++i)
      if (!std::isfinite(nrm[i * 3]) || !std::isfinite(nrm[i * 3 + 1]) || !std::isfinite(nrm[i * 3 + 2]))
        fail(np, "normal " + std::to_string(i) + " is not finite " + vec_str({nrm[i * 3], nrm[i * 3 + 1], nrm[i * 3 + 2]}));
  }

  // Vertex sequence, then triangles by mode (glTF 2.0, Meshes: primitive topologies).
  std::vector<std::uint32_t> seq;
  if (pr.indices >= 0) {
    const std::string ip = at(path, "indices");
    seq = read_indices(pr.indices);
    for (std::size_t i = 0; i < seq.size(); ++i)
      if (seq[i] >= nv)
        fail(ip, "element " + std::to_string(i) + " is " + std::to_string(seq[i]) + ", out of range for " + std::to_string(nv) +
                     " vertices");
  } else {
    seq.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) seq[i] = static_cast<std::uint32_t>(i);
  }
  std::vector<std::uint32_t> tri;
  const std::size_t n = seq.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (n % 3 != 0) warn(path + ": " + std::to_string(n) + " indices is not a multiple of 3; the rest is ignored");
    tri.assign(seq.begin(), seq.begin() + static_cast<std::ptrdiff_t>(n - n % 3));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 0; i + 2 < n; ++i) {
      if (i % 2 == 0) tri.insert(tri.end(), {seq[i], seq[i + 1], seq[i + 2]});
      else tri.insert(tri.end(), {seq[i], seq[i + 2], seq[i + 1]});
    }
  } else {
    for (std::size_t i = 1; i + 1 < n; ++i) tri.insert(tri.end(), {seq[i], seq[i + 1], seq[0]});
  }

  const std::uint64_t add = nrm.empty() ? tri.size() : nv;
  total_vertices_ += add;
  if (total_vertices_ > limits_.max_vertices || out.indices.size() + tri.size() > limits_.max_triangles * 3)
    fail(path, "the scene's meshes exceed the limit of " + std::to_string(limits_.max_vertices) + " vertices / " +
                   std::to_string(limits_.max_triangles) + " triangles");
  const auto base = static_cast<std::uint32_t>(out.positions.size());
  if (!nrm.empty()) {
    for (std::size_t i = 0; i < nv; ++i) {
      out.positions.emplace_back(pos[i * 3], pos[i * 3 + 1], pos[i * 3 + 2]);
      out.normals.emplace_back(nrm[i * 3], nrm[i * 3 + 1], nrm[i * 3 + 2]);
    }
    for (std::uint32_t i : tri) out.indices.push_back(base + i);
  } else {
    // No normals: flat normals (glTF 2.0, Meshes), so every triangle gets its own corners.
    for (std::size_t t = 0; t + 2 < tri.size(); t += 3) {
      glm::vec3 c[3];
      for (int k = 0; k < 3; ++k) {
        const std::size_t v = tri[t + static_cast<std::size_t>(k)];
        c[k] = glm::vec3(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2]);
      }
      const glm::vec3 cr = glm::cross(c[1] - c[0], c[2] - c[0]);
      const float len = glm::length(cr);
      const glm::vec3 fn = len > 0.0f && std::isfinite(len) ? cr / len : glm::vec3(0.0f, 1.0f, 0.0f);
      for (int k = 0; k < 3; ++k) {
        out.indices.push_back(static_cast<std::uint32_t>(out.positions.size()));
        out.positions.push_back(c[k]);
        out.normals.push_back(fn);
      }
    }
  }
}

const std::vector<Converter::Part>& Converter::mesh(int index) {
  auto& slot = meshes_[static_cast<std::size_t>(index)];
  if (slot) return *slot;
  const tinygltf::Mesh& gm = m_.meshes[static_cast<std::size_t>(index)];
  const std::string path = idx("meshes", static_cast<std::size_t>(index));
  std::vector<Part> parts;
  for (std::size_t j = 0; j < gm.primitives.size(); ++j) {
    const int mat = gm.primitives[j].material;
    auto it = std::find_if(parts.begin(), parts.end(), [&](const Part& p) { return p.material == mat; });
    if (it == parts.end()) {
      parts.push_back({Mesh{}, mat});
      it = parts.end() - 1;
    }
    append_primitive(it->mesh, gm.primitives[j], at(at(path, "primitives"), j));
  }
  std::erase_if(parts, [](const Part& p) { return p.mesh.indices.empty(); });
  const std::string base = gm.name.empty() ? path : gm.name;
  for (Part& p : parts) {
    p.mesh.name = base;
    if (parts.size() > 1) {
      const std::string mname = p.material < 0 ? "default material" : m_.materials[static_cast<std::size_t>(p.material)].name;
      p.mesh.name += " [" + (mname.empty() ? idx("materials", static_cast<std::size_t>(p.material)) : mname) + "]";
    }
  }
  slot = std::move(parts);
  return *slot;
}

glm::mat4 Converter::local_transform(const tinygltf::Node& n) const {
  if (n.matrix.size() == 16) {
    glm::mat4 m;
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = static_cast<float>(n.matrix[static_cast<std::size_t>(i)]);  // column-major
    return m;
  }
  glm::mat4 t(1.0f);
  if (n.translation.size() == 3)
    t = glm::translate(t, glm::vec3(static_cast<float>(n.translation[0]), static_cast<float>(n.translation[1]), static_cast<float>(n.translation[2])));
  if (n.rotation.size() == 4) {
    // glTF stores (x, y, z, w); glm::quat's constructor takes (w, x, y, z).
    const glm::quat q = glm::normalize(glm::quat(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                                                 static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2])));
    t = t * glm::mat4_cast(q);
  }
  if (n.scale.size() == 3)
    t = glm::scale(t, glm::vec3(static_cast<float>(n.scale[0]), static_cast<float>(n.scale[1]), static_cast<float>(n.scale[2])));
  return t;
}

void Converter::area_light_extras(const tinygltf::Value& extras, Light& l) const {
  if (!extras.IsObject() || !extras.Has("penumbra_area_light")) return;
  const tinygltf::Value& a = extras.Get("penumbra_area_light");  // types checked by the validator
  if (a.Has("shape")) l.shape = a.Get("shape").Get<std::string>() == "rect" ? LightShape::Rect : LightShape::Sphere;
  if (a.Has("radius")) l.radius = static_cast<float>(a.Get("radius").GetNumberAsDouble());
  if (a.Has("size"))
    l.size = glm::vec2(static_cast<float>(a.Get("size").Get(0).GetNumberAsDouble()),
                       static_cast<float>(a.Get("size").Get(1).GetNumberAsDouble()));
}

void Converter::run(const GltfOptions& options) {
  // Which nodes are drawn: the default scene, else scenes[0], else every root node.
  std::vector<int> roots;
  if (!m_.scenes.empty()) {
    const std::size_t s = m_.defaultScene >= 0 ? static_cast<std::size_t>(m_.defaultScene) : 0;
    roots = m_.scenes[s].nodes;
  } else {
    std::vector<bool> child(m_.nodes.size(), false);
    for (const auto& n : m_.nodes)
      for (int c : n.children) child[static_cast<std::size_t>(c)] = true;
    for (std::size_t i = 0; i < m_.nodes.size(); ++i)
      if (!child[i]) roots.push_back(static_cast<int>(i));
    if (!m_.nodes.empty()) warn("no scenes: drawing every root node");
  }

  struct Item {
    int node;
    glm::mat4 parent;
  };
  std::vector<Item> stack;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, glm::mat4(1.0f)});
  std::optional<std::pair<int, glm::mat4>> camera_node, light_node;
  bool ortho_seen = false, skin_seen = false;
  std::uint64_t total_triangles = 0;
  // Depth-first, children in order; the validator proved the graph is a forest, so this ends.
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const tinygltf::Node& n = m_.nodes[static_cast<std::size_t>(item.node)];
    const std::string np = idx("nodes", static_cast<std::size_t>(item.node));
    const glm::mat4 world = item.parent * local_transform(n);
    if (!finite(world)) fail(np, "world transform is not finite");
    for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back({*it, world});

    if (n.camera >= 0 && !camera_node) {
      if (m_.cameras[static_cast<std::size_t>(n.camera)].type == "perspective") camera_node = {{item.node, world}};
      else ortho_seen = true;
    }
    if (const auto e = n.extensions.find("KHR_lights_punctual"); e != n.extensions.end() && !light_node)
      light_node = {{item.node, world}};
    if (n.mesh < 0) continue;
    if (n.skin >= 0) skin_seen = true;
    const float det = glm::determinant(glm::mat3(world));
    if (!(std::fabs(det) > 1e-30f)) {
      warn(np + ": singular transform (zero scale), mesh skipped");
      continue;
    }
    for (const Part& part : mesh(n.mesh)) {
      total_triangles += part.mesh.triangle_count();
      if (total_triangles > limits_.max_triangles)
        fail(np, "mesh instances total " + std::to_string(total_triangles) + " triangles, over the limit of " +
                     std::to_string(limits_.max_triangles));
      Object o;
      o.mesh = part.mesh;
      if (!n.name.empty() && o.mesh.name.rfind("meshes[", 0) == 0) o.mesh.name = n.name + o.mesh.name.substr(o.mesh.name.find(']') + 1);
      if (det < 0.0f)  // mirrored: reverse the winding so front faces stay counter-clockwise
        for (std::size_t t = 0; t + 2 < o.mesh.indices.size(); t += 3) std::swap(o.mesh.indices[t + 1], o.mesh.indices[t + 2]);
      o.transform = world;
      o.albedo = glm::vec3(1.0f);  // glTF's default material
      if (part.material >= 0) {
        const auto& f = m_.materials[static_cast<std::size_t>(part.material)].pbrMetallicRoughness.baseColorFactor;
        if (f.size() == 4) o.albedo = glm::vec3(static_cast<float>(f[0]), static_cast<float>(f[1]), static_cast<float>(f[2]));
      }
      o.casts_shadow = true;
      scene_.objects.push_back(std::move(o));
    }
  }
  if (ortho_seen && !camera_node) warn("orthographic cameras are not supported; the camera frames the scene instead");
  if (skin_seen) warn("skins ignored: meshes drawn in their bind pose");
  if (scene_.objects.empty()) warn("no triangle meshes to draw");

  const Bounds b = scene_bounds(scene_, true);
  if (!std::isfinite(b.min.x) || !std::isfinite(b.min.y) || !std::isfinite(b.min.z) || !std::isfinite(b.max.x) ||
      !std::isfinite(b.max.y) || !std::isfinite(b.max.z))
    fail("nodes", "transformed vertex positions overflow to infinity");
  const float radius = std::max(0.5f * glm::length(b.extent()), 1e-3f);

  // Light: file, else default; area shape from defaults, then extras.
  const bool file_light = light_node.has_value();
  scene_.light = default_light(b);
  if (light_node) {
    const tinygltf::Node& n = m_.nodes[static_cast<std::size_t>(light_node->first)];
    const glm::mat4& w = light_node->second;
    const int li = n.extensions.at("KHR_lights_punctual").Get("light").GetNumberAsInt();
    const tinygltf::Light& gl = m_.lights[static_cast<std::size_t>(li)];
    Light& l = scene_.light;
    l.type = gl.type == "directional" ? LightType::Directional : gl.type == "spot" ? LightType::Spot : LightType::Point;
    l.position = glm::vec3(w[3]);
    const glm::vec3 dir = glm::mat3(w) * glm::vec3(0.0f, 0.0f, -1.0f), right = glm::mat3(w) * glm::vec3(1.0f, 0.0f, 0.0f);
    // A singular light node (zero scale) has a position but no direction: aim at the scene.
    if (glm::length(dir) > 0.0f) l.direction = glm::normalize(dir);
    else if (glm::length(b.centre() - l.position) > 0.0f) l.direction = glm::normalize(b.centre() - l.position);
    else l.direction = glm::vec3(0.0f, -1.0f, 0.0f);
    // The rect's width axis: the node's +x, made perpendicular to the direction (shear).
    const glm::vec3 r = right - l.direction * glm::dot(right, l.direction);
    const float rl = glm::length(r);
    l.right = rl > 1e-6f * glm::length(right) && std::isfinite(rl) ? r / rl : perpendicular_right(l.direction);
    if (gl.color.size() == 3)
      l.color = glm::vec3(static_cast<float>(gl.color[0]), static_cast<float>(gl.color[1]), static_cast<float>(gl.color[2]));
    l.intensity = 1.0f;
    l.range = static_cast<float>(gl.range);
    l.inner_cone_degrees = static_cast<float>(gl.spot.innerConeAngle * 180.0 / 3.14159265358979323846);
    l.outer_cone_degrees = static_cast<float>(gl.spot.outerConeAngle * 180.0 / 3.14159265358979323846);
    if (l.type == LightType::Directional) l.position = b.centre() - l.direction * (3.0f * radius);
    area_light_extras(gl.extras, l);
    area_light_extras(n.extras, l);
  }

  // Floor.
  const bool floor = options.floor == FloorMode::On || (options.floor == FloorMode::Auto && !file_light);
  if (floor) scene_.objects.push_back(make_floor(b));
  const float reach = floor ? 6.0f * radius : radius;

  // Camera: file, else framed.
  scene_.camera = frame_camera(b, 45.0f, reach);
  if (camera_node) {
    const tinygltf::Node& n = m_.nodes[static_cast<std::size_t>(camera_node->first)];
    const glm::mat4& w = camera_node->second;
    const auto& per = m_.cameras[static_cast<std::size_t>(n.camera)].perspective;
    const glm::vec3 eye = glm::vec3(w[3]);
    const glm::vec3 fwd = glm::mat3(w) * glm::vec3(0.0f, 0.0f, -1.0f), up = glm::mat3(w) * glm::vec3(0.0f, 1.0f, 0.0f);
    if (glm::length(fwd) > 0.0f && glm::length(up) > 0.0f && glm::length(glm::cross(fwd, up)) > 1e-6f * glm::length(fwd) * glm::length(up)) {
      Camera& c = scene_.camera;
      c.eye = eye;
      c.target = eye + glm::normalize(fwd) * std::max(glm::length(b.centre() - eye), 1e-3f);
      c.up = glm::normalize(up);
      c.fov_y_degrees = static_cast<float>(per.yfov * 180.0 / 3.14159265358979323846);
      c.near = static_cast<float>(per.znear);
      // No zfar means an infinite projection; a finite one past everything in view serves here.
      c.far = per.zfar > 0.0 ? static_cast<float>(per.zfar)
                             : std::max(c.near * 10.0f, 2.0f * (glm::length(b.centre() - eye) + reach));
    } else {
      warn(idx("nodes", static_cast<std::size_t>(camera_node->first)) + ": camera transform is degenerate; the camera frames the scene instead");
    }
  }
}

}  // namespace

Scene load_gltf(const fs::path& path, const GltfOptions& options) {
  const std::string file = path.string();
  const LoadLimits& limits = options.limits;
  const std::vector<std::uint8_t> bytes = read_bounded(path, limits.max_file_bytes, file);
  const Container container = split_container(bytes, file);
  const json doc = parse_json(container.json_text, file, limits.max_json_depth);

  std::error_code ec;
  fs::path root = fs::weakly_canonical(fs::absolute(path, ec).parent_path(), ec);
  if (ec) throw SceneError(file, "", "cannot resolve the file's folder: " + ec.message());

  Scene scene;
  scene.name = path.stem().string();
  ValidateContext ctx;
  ctx.file = file;
  ctx.root = root;
  ctx.container = &container;
  ctx.limits = limits;
  validate_document(doc, ctx, scene.warnings);

  FsGuard guard{root, limits.max_file_bytes};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, &guard});
  loader.SetImageLoader(&no_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool ok =
      container.glb
          ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), static_cast<unsigned int>(bytes.size()), root.string())
          : loader.LoadASCIIFromString(&model, &err, &warn, container.json_text.data(),
                                       static_cast<unsigned int>(container.json_text.size()), root.string());
  if (!ok) {
    const auto l = lines(err.empty() ? warn : err);
    throw SceneError(file, "tinygltf", l.empty() ? "load failed" : l.front());
  }
  for (const auto& l : lines(warn)) scene.warnings.push_back(file + ": tinygltf: " + l);
  for (std::size_t i = 0; i < model.buffers.size(); ++i) {
    const std::uint64_t want = static_cast<std::uint64_t>(doc["buffers"][i]["byteLength"].get<std::int64_t>());
    if (model.buffers[i].data.size() < want)
      throw SceneError(file, idx("buffers", i), "holds " + std::to_string(model.buffers[i].data.size()) + " bytes, byteLength is " +
                                                    std::to_string(want));
  }
  Converter(model, file, limits, scene).run(options);
  return scene;
}

}  // namespace penumbra::scene
