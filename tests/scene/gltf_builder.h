// Test helper (not a test): builds small glTF 2.0 documents in memory and writes them as .gltf
// with an external .bin, .gltf with a data URI, or .glb, into a scratch folder per test.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

namespace penumbra::testing {

using json = nlohmann::json;

// A folder under the system temp directory, unique to the running test, removed afterwards.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("penumbra_scene_") + info->test_suite_name() + "_" + info->name();
    for (char& ch : name)
      if (ch == '/') ch = '_';
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

// "prefix" + k + "suffix", built by appending (GCC 12 warns falsely, -Wrestrict, on
// "literal" + std::string).
inline std::string numbered(const char* prefix, int k, const char* suffix = "") {
  std::string s(prefix);
  s += std::to_string(k);
  s += suffix;
  return s;
}

inline void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& b) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

inline void write_text(const std::filesystem::path& p, const std::string& s) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << s;
}

inline std::string base64(const std::vector<std::uint8_t>& b) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < b.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t(b[i]) << 16) | (std::uint32_t(b[i + 1]) << 8) | b[i + 2];
    for (int k = 3; k >= 0; --k) out += t[(v >> (6 * k)) & 63];
  }
  if (i + 1 == b.size()) {
    const std::uint32_t v = std::uint32_t(b[i]) << 16;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == b.size()) {
    const std::uint32_t v = (std::uint32_t(b[i]) << 16) | (std::uint32_t(b[i + 1]) << 8);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

// A glTF document with one binary buffer (buffers[0]) that accessors are appended to.
struct GltfBuilder {
  json doc = {{"asset", {{"version", "2.0"}}}};
  std::vector<std::uint8_t> bin;

  std::size_t append(const void* data, std::size_t n) {
    while (bin.size() % 4) bin.push_back(0);
    const std::size_t off = bin.size();
    const auto* p = static_cast<const std::uint8_t*>(data);
    bin.insert(bin.end(), p, p + n);
    return off;
  }
  int push(const char* array, json value) {
    doc[array].push_back(std::move(value));
    return static_cast<int>(doc[array].size()) - 1;
  }
  int view(std::size_t offset, std::size_t length, int stride = 0) {
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
    if (stride) v["byteStride"] = stride;
    return push("bufferViews", v);
  }
  int accessor(int view_index, int component_type, std::size_t count, const char* type, std::size_t byte_offset = 0) {
    json a = {{"bufferView", view_index}, {"componentType", component_type}, {"count", count}, {"type", type}};
    if (byte_offset) a["byteOffset"] = byte_offset;
    return push("accessors", a);
  }
  int vec3s(const std::vector<glm::vec3>& v) {
    const std::size_t off = append(v.data(), v.size() * sizeof(glm::vec3));
    return accessor(view(off, v.size() * sizeof(glm::vec3)), 5126, v.size(), "VEC3");
  }
  template <typename T>
  int indices(const std::vector<T>& v) {
    static_assert(sizeof(T) == 1 || sizeof(T) == 2 || sizeof(T) == 4);
    const int ct = sizeof(T) == 1 ? 5121 : sizeof(T) == 2 ? 5123 : 5125;
    const std::size_t off = append(v.data(), v.size() * sizeof(T));
    return accessor(view(off, v.size() * sizeof(T)), ct, v.size(), "SCALAR");
  }
  // A mesh with one primitive; indices < 0 means none.
  int mesh(int positions, int indices_accessor = -1, int normals = -1, int mode = -1, int material = -1) {
    json prim = {{"attributes", {{"POSITION", positions}}}};
    if (normals >= 0) prim["attributes"]["NORMAL"] = normals;
    if (indices_accessor >= 0) prim["indices"] = indices_accessor;
    if (mode >= 0) prim["mode"] = mode;
    if (material >= 0) prim["material"] = material;
    return push("meshes", {{"primitives", json::array({prim})}});
  }
  int node(json n) { return push("nodes", std::move(n)); }
  void scene(std::vector<int> roots) {
    doc["scenes"] = json::array({{{"nodes", roots}}});
    doc["scene"] = 0;
  }

  // The buffer entry, pointing at `uri` (empty: no uri, for .glb).
  void set_buffer(const std::string& uri) {
    while (bin.size() % 4) bin.push_back(0);
    json b = {{"byteLength", bin.size()}};
    if (!uri.empty()) b["uri"] = uri;
    doc["buffers"] = json::array({b});
  }

  // name.gltf + name.bin in `dir`; returns the .gltf path.
  std::filesystem::path write_gltf(const std::filesystem::path& dir, const std::string& name) {
    set_buffer(name + ".bin");
    write_bytes(dir / (name + ".bin"), bin);
    write_text(dir / (name + ".gltf"), doc.dump(1));
    return dir / (name + ".gltf");
  }
  // name.gltf with the buffer as a base64 data URI.
  std::filesystem::path write_embedded(const std::filesystem::path& dir, const std::string& name) {
    set_buffer("");
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
    write_text(dir / (name + ".gltf"), doc.dump());
    return dir / (name + ".gltf");
  }
  // name.glb with the buffer in the BIN chunk.
  std::vector<std::uint8_t> glb_bytes() {
    set_buffer("");
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    const std::size_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
    std::vector<std::uint8_t> out;
    out.reserve(total);
    auto u32 = [&](std::uint32_t v) {
      for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
    };
    u32(0x46546C67u);  // "glTF"
    u32(2);
    u32(static_cast<std::uint32_t>(total));
    u32(static_cast<std::uint32_t>(text.size()));
    u32(0x4E4F534Au);  // "JSON"
    for (char ch : text) out.push_back(static_cast<std::uint8_t>(ch));
    if (!bin.empty()) {
      u32(static_cast<std::uint32_t>(bin.size()));
      u32(0x004E4942u);  // "BIN\0"
      for (std::uint8_t b : bin) out.push_back(b);
    }
    return out;
  }
  std::filesystem::path write_glb(const std::filesystem::path& dir, const std::string& name) {
    write_bytes(dir / (name + ".glb"), glb_bytes());
    return dir / (name + ".glb");
  }
};

// The unit square in z = 0 as two counter-clockwise triangles (seen from +z).
inline std::vector<glm::vec3> quad_positions() { return {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}; }
inline std::vector<std::uint16_t> quad_indices() { return {0, 1, 2, 0, 2, 3}; }

// A builder holding one quad mesh on one node in one scene: the smallest valid file.
inline GltfBuilder quad_file() {
  GltfBuilder g;
  const int pos = g.vec3s(quad_positions());
  const int idx = g.indices(quad_indices());
  g.mesh(pos, idx);
  g.node({{"mesh", 0}});
  g.scene({0});
  return g;
}

}  // namespace penumbra::testing
