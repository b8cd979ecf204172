// The glTF validation pass: container, JSON, URIs, and a property-by-property structural check
// against the glTF 2.0 schema (the parts the loader and tinygltf read), with object paths.
#include "scene/gltf_validate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iterator>
#include <limits>
#include <numbers>
#include <system_error>

#include "scene/error.h"

namespace penumbra::scene::gltf_detail {

namespace fs = std::filesystem;

namespace {

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

std::string at(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string at(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string kind(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "an integer";
    case json::value_t::number_float: return "a number with a fraction or exponent";
    default: return "a binary value";
  }
}

// Numbers the loader converts to float must fit one (a cast out of range is undefined).
constexpr double kF = static_cast<double>(std::numeric_limits<float>::max());

std::string num(double d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", d);
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Check

void Check::fail(const std::string& path, const std::string& problem) const { throw SceneError(ctx_.file, path, problem); }

const json* Check::find(const json& o, const char* key) const {
  const auto it = o.find(key);
  return it == o.end() ? nullptr : &*it;
}
const json& Check::need(const json& o, const char* key, const std::string& path) const {
  const json* v = find(o, key);
  if (!v) fail(path, std::string("missing required property '") + key + "'");
  return *v;
}
void Check::object(const json& v, const std::string& path) const {
  if (!v.is_object()) fail(path, "expected an object, got " + kind(v));
}
void Check::array(const json& v, const std::string& path, bool nonempty) const {
  if (!v.is_array()) fail(path, "expected an array, got " + kind(v));
  if (nonempty && v.empty()) fail(path, "must not be empty");
}
std::int64_t Check::integer(const json& v, const std::string& path, std::int64_t lo, std::int64_t hi) const {
  if (!v.is_number_integer()) fail(path, "expected an integer, got " + kind(v));
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    fail(path, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + v.dump());
  const std::int64_t x = v.get<std::int64_t>();
  if (x < lo || x > hi)
    fail(path, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(x));
  return x;
}
double Check::number(const json& v, const std::string& path, double lo, double hi) const {
  if (!v.is_number()) fail(path, "expected a number, got " + kind(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(path, "must be finite");
  if (d < lo || d > hi) fail(path, "must be in [" + num(lo) + ", " + num(hi) + "], got " + num(d));
  return d;
}
const std::string& Check::string(const json& v, const std::string& path) const {
  if (!v.is_string()) fail(path, "expected a string, got " + kind(v));
  return v.get_ref<const std::string&>();
}
bool Check::boolean(const json& v, const std::string& path) const {
  if (!v.is_boolean()) fail(path, "expected a boolean, got " + kind(v));
  return v.get<bool>();
}
std::size_t Check::index(const json& v, const std::string& path, const char* what, std::size_t count) const {
  const std::int64_t i = integer(v, path, 0);
  if (static_cast<std::uint64_t>(i) >= count)
    fail(path, "refers to " + std::string(what) + "[" + std::to_string(i) + "], but there " +
                   (count == 1 ? "is 1 " : "are " + std::to_string(count) + " ") + what);
  return static_cast<std::size_t>(i);
}
std::vector<double> Check::numbers(const json& v, const std::string& path, std::size_t n, double lo, double hi) const {
  array(v, path);
  if (v.size() != n) fail(path, "expected " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(number(v[i], at(path, i), lo, hi));
  return out;
}
void Check::optional_string(const json& o, const char* key, const std::string& path) const {
  if (const json* v = find(o, key)) string(*v, at(path, key));
}
void Check::optional_object(const json& o, const char* key, const std::string& path) const {
  if (const json* v = find(o, key)) object(*v, at(path, key));
}
void Check::common(const json& o, const std::string& path) const {
  optional_string(o, "name", path);
  optional_object(o, "extensions", path);
}

namespace {

std::size_t size_of(const json& doc, const char* key) {
  const auto it = doc.find(key);
  return it != doc.end() && it->is_array() ? it->size() : 0;
}

// Extensions whose absence of support cannot change what Penumbra draws: geometry and lights are
// implemented; material and texture extensions only change appearance, which is not read.
bool supported_required_extension(const std::string& e) {
  if (e == "KHR_lights_punctual" || e == "KHR_mesh_quantization") return true;
  for (std::string_view prefix : {"KHR_materials_", "KHR_texture_", "EXT_texture_"})
    if (e.rfind(prefix, 0) == 0) return true;
  return false;
}

void check_area_light_extras(const Check& c, const json& owner, const std::string& path) {
  const json* extras = c.find(owner, "extras");
  if (!extras || !extras->is_object()) return;
  const json* a = c.find(*extras, "penumbra_area_light");
  if (!a) return;
  const std::string p = at(at(path, "extras"), "penumbra_area_light");
  c.object(*a, p);
  if (const json* s = c.find(*a, "shape")) {
    const std::string& shape = c.string(*s, at(p, "shape"));
    if (shape != "sphere" && shape != "rect") c.fail(at(p, "shape"), "must be \"sphere\" or \"rect\", got \"" + shape + "\"");
  }
  if (const json* r = c.find(*a, "radius")) {
    if (c.number(*r, at(p, "radius"), -kF, kF) <= 0.0) c.fail(at(p, "radius"), "must be positive");
  }
  if (const json* s = c.find(*a, "size")) {
    const auto v = c.numbers(*s, at(p, "size"), 2, -kF, kF);
    if (v[0] <= 0.0 || v[1] <= 0.0) c.fail(at(p, "size"), "width and height must be positive");
  }
}

void check_file_uri(const Check& c, const std::string& uri, const std::string& path, bool required, std::uint64_t expect_bytes,
                    bool exact) {
  const fs::path f = confine_uri(uri, c.ctx().root, c.ctx().file, path);
  std::error_code ec;
  const auto st = fs::status(f, ec);
  if (ec || !fs::exists(st)) {
    if (required) c.fail(path, "file '" + uri + "' not found in " + c.ctx().root.string());
    return;
  }
  if (!fs::is_regular_file(st)) c.fail(path, "'" + uri + "' is not a regular file");
  const std::uint64_t size = fs::file_size(f, ec);
  if (ec) c.fail(path, "cannot read '" + uri + "': " + ec.message());
  if (size > c.ctx().limits.max_file_bytes)
    c.fail(path, "'" + uri + "' is " + std::to_string(size) + " bytes, over the limit of " +
                     std::to_string(c.ctx().limits.max_file_bytes));
  if (size == 0) c.fail(path, "'" + uri + "' is empty");
  if (exact && size != expect_bytes)
    c.fail(path, "'" + uri + "' has " + std::to_string(size) + " bytes, but byteLength is " + std::to_string(expect_bytes));
}

// Decoded size of a base64 data URI payload, or -1 when it is not valid base64.
std::int64_t base64_size(std::string_view s) {
  std::size_t n = s.size();
  if (n % 4 != 0) return -1;
  std::size_t pad = 0;
  while (pad < 2 && n > pad && s[n - 1 - pad] == '=') ++pad;
  for (std::size_t i = 0; i + pad < n; ++i) {
    const char ch = s[i];
    if (!((ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '+' || ch == '/'))
      return -1;
  }
  return static_cast<std::int64_t>(n / 4 * 3 - pad);
}

// glTF 2.0 (Extensions): an `extensions` property is an object whose values are objects, wherever it
// appears (extras excepted: they are the application's own).
void check_extension_objects(const Check& c, const json& v, const std::string& path) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (it.key() == "extras") continue;
      const std::string p = at(path, it.key());
      if (it.key() == "extensions") {
        c.object(it.value(), p);
        for (auto e = it.value().begin(); e != it.value().end(); ++e) c.object(e.value(), at(p, e.key()));
      }
      check_extension_objects(c, it.value(), p);
    }
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) check_extension_objects(c, v[i], at(path, i));
  }
}

constexpr std::string_view kBufferDataPrefixes[] = {"data:application/octet-stream;base64,",
                                                    "data:application/gltf-buffer;base64,"};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Container and JSON

Container split_container(std::span<const std::uint8_t> b, const std::string& file) {
  Container c;
  if (b.size() < 4 || std::memcmp(b.data(), "glTF", 4) != 0) {
    c.json_text = std::string_view(reinterpret_cast<const char*>(b.data()), b.size());
    return c;
  }
  c.glb = true;
  auto fail = [&](const std::string& p) -> void { throw SceneError(file, "GLB", p); };
  if (b.size() < 20) fail("file is " + std::to_string(b.size()) + " bytes, shorter than the 20-byte GLB header and chunk header");
  const std::uint32_t version = le32(&b[4]), length = le32(&b[8]);
  if (version != 2) fail("version " + std::to_string(version) + " is not glTF 2.0's binary version 2");
  if (length > b.size()) fail("header says " + std::to_string(length) + " bytes, file has " + std::to_string(b.size()) + " (truncated)");
  if (length < 20) fail("header length " + std::to_string(length) + " is shorter than the headers");
  const std::uint64_t json_len = le32(&b[12]);
  if (le32(&b[16]) != 0x4E4F534Au) fail("first chunk is not JSON");
  if (json_len == 0) fail("JSON chunk is empty");
  if (20 + json_len > length) fail("JSON chunk of " + std::to_string(json_len) + " bytes runs past the end of the file");
  c.json_text = std::string_view(reinterpret_cast<const char*>(&b[20]), static_cast<std::size_t>(json_len));
  const std::uint64_t next = 20 + json_len;
  if (next < length) {
    if (next % 4 != 0) fail("JSON chunk length " + std::to_string(json_len) + " is not padded to a multiple of 4");
    if (next + 8 > length) fail("truncated chunk header after the JSON chunk");
    const std::uint64_t bin_len = le32(&b[next]);
    if (le32(&b[next + 4]) != 0x004E4942u) fail("second chunk is not BIN");
    if (next + 8 + bin_len > length) fail("BIN chunk of " + std::to_string(bin_len) + " bytes runs past the end of the file");
    if (bin_len == 0 || bin_len % 4 != 0) fail("BIN chunk length " + std::to_string(bin_len) + " is not a positive multiple of 4");
    c.bin = b.subspan(static_cast<std::size_t>(next + 8), static_cast<std::size_t>(bin_len));
    c.has_bin = true;
  }
  return c;
}

json parse_json(std::string_view text, const std::string& file, int max_depth) {
  try {
    return json::parse(text.begin(), text.end(), [&](int depth, json::parse_event_t, json&) {
      if (depth > max_depth)
        throw SceneError(file, "JSON", "nesting deeper than " + std::to_string(max_depth) + " levels");
      return true;
    });
  } catch (const json::exception& e) {
    // parse_error for bad syntax, out_of_range for a number past double ("1e430", fuzz finding).
    std::string what = e.what();
    const auto p = what.find("] ");
    if (p != std::string::npos) what = what.substr(p + 2);
    throw SceneError(file, "JSON", what);
  }
}

// ---------------------------------------------------------------------------------------------
// URIs

bool is_data_uri(std::string_view uri) { return uri.rfind("data:", 0) == 0; }

bool decode_uri(std::string_view uri, std::string& out) {
  out.clear();
  auto hex = [](char ch) -> int {
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < uri.size(); ++i) {
    char ch = uri[i];
    if (ch == '%') {
      if (i + 2 >= uri.size()) return false;
      const int h = hex(uri[i + 1]), l = hex(uri[i + 2]);
      if (h < 0 || l < 0) return false;
      ch = static_cast<char>(h * 16 + l);
      i += 2;
    } else if (ch == '+') {
      ch = ' ';  // as tinygltf's urldecode reads it
    }
    if (ch == '\0') return false;
    out += ch;
  }
  return true;
}

bool inside(const fs::path& p, const fs::path& root) {
  auto r = root.begin(), q = p.begin();
  for (; r != root.end(); ++r, ++q) {
    if (r->empty()) continue;  // a trailing separator of the root
    if (q == p.end() || *q != *r) return false;
  }
  return true;
}

fs::path confine_uri(const std::string& uri, const fs::path& root, const std::string& file, const std::string& path) {
  auto fail = [&](const std::string& p) { throw SceneError(file, path, p); };
  if (uri.empty()) fail("empty URI");
  // RFC 3986 scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":"
  const auto colon = uri.find(':');
  if (colon != std::string::npos && colon > 0) {
    bool scheme = std::isalpha(static_cast<unsigned char>(uri[0])) != 0;
    for (std::size_t i = 1; i < colon && scheme; ++i) {
      const char ch = uri[i];
      scheme = std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '+' || ch == '-' || ch == '.';
    }
    if (scheme) fail("'" + uri + "' is not a relative path: only data: URIs and files inside the glTF's folder are allowed");
  }
  std::string decoded;
  if (!decode_uri(uri, decoded)) fail("'" + uri + "' has a malformed percent escape or a NUL");
  if (decoded.front() == '/') fail("'" + uri + "' is an absolute path: only files inside the glTF's folder are allowed");
  std::size_t start = 0;
  while (start <= decoded.size()) {
    const auto end = std::min(decoded.find('/', start), decoded.size());
    if (decoded.compare(start, end - start, "..") == 0)
      fail("'" + uri + "' has a '..' segment: only files inside the glTF's folder are allowed");
    start = end + 1;
  }
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(root / fs::path(decoded), ec);
  if (ec) fail("cannot resolve '" + uri + "': " + ec.message());
  if (!inside(resolved, root)) fail("'" + uri + "' resolves to " + resolved.string() + ", outside the glTF's folder");
  return resolved;
}

// ---------------------------------------------------------------------------------------------
// Accessor layout

std::size_t component_size(int t) {
  switch (t) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
  }
}

int component_count(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

std::size_t element_size(int component_type, const std::string& type) {
  const std::size_t cs = component_size(component_type);
  // glTF 2.0 (Accessors, data alignment): matrix columns start on 4-byte boundaries.
  if (type == "MAT2" && cs == 1) return 8;
  if (type == "MAT3" && cs == 1) return 12;
  if (type == "MAT3" && cs == 2) return 24;
  return cs * static_cast<std::size_t>(component_count(type));
}

// ---------------------------------------------------------------------------------------------
// The document, one glTF concept at a time (in validate_document's order)

void validate_root(const Check& c, const json& doc) {
  if (!doc.is_object()) c.fail("(root)", "expected a JSON object, got " + kind(doc));

  if (const json* s = c.find(doc, "scene")) c.integer(*s, "scene", 0);
  check_extension_objects(c, doc, "");
  validate_asset(c, doc);
  validate_extension_lists(c, doc);

  // Every top-level array holds objects.
  for (const char* key : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials", "meshes",
                          "nodes", "samplers", "scenes", "skins", "textures"})
    if (const json* v = c.find(doc, key)) {
      c.array(*v, key);
      for (std::size_t i = 0; i < v->size(); ++i) {
        c.object((*v)[i], at(key, i));
        c.common((*v)[i], at(key, i));
      }
    }
  c.optional_object(doc, "extensions", "(root)");
}

void validate_asset(const Check& c, const json& doc) {
  const json& asset = c.need(doc, "asset", "(root)");
  c.object(asset, "asset");
  const std::string& version = c.string(c.need(asset, "version", "asset"), "asset.version");
  if (version.rfind("2.", 0) != 0) c.fail("asset.version", "glTF 2.x is needed, the file says \"" + version + "\"");
  if (const json* mv = c.find(asset, "minVersion")) {
    const std::string& m = c.string(*mv, "asset.minVersion");
    if (m != "2.0") c.fail("asset.minVersion", "the file needs glTF " + m + ", this loader reads 2.0");
  }
}

void validate_extension_lists(const Check& c, const json& doc) {
  for (const char* key : {"extensionsUsed", "extensionsRequired"})
    if (const json* v = c.find(doc, key)) {
      c.array(*v, key);
      for (std::size_t i = 0; i < v->size(); ++i) c.string((*v)[i], at(key, i));
    }
  if (const json* req = c.find(doc, "extensionsRequired"))
    for (std::size_t i = 0; i < req->size(); ++i) {
      const std::string& e = (*req)[i].get_ref<const std::string&>();
      if (!supported_required_extension(e)) c.fail(at("extensionsRequired", i), "unsupported required extension '" + e + "'");
    }
}

std::vector<std::uint64_t> validate_buffers(const Check& c, const json& doc, std::uint64_t& data_bytes) {
  const ValidateContext& ctx = c.ctx();
  const std::size_t n_buffers = size_of(doc, "buffers");
  std::vector<std::uint64_t> buffer_bytes(n_buffers);
  for (std::size_t i = 0; i < n_buffers; ++i) {
    const json& b = doc["buffers"][i];
    const std::string p = at("buffers", i);
    const std::uint64_t len = static_cast<std::uint64_t>(c.integer(c.need(b, "byteLength", p), at(p, "byteLength"), 1));
    buffer_bytes[i] = len;
    data_bytes += len;
    if (data_bytes > ctx.limits.max_buffer_bytes)
      c.fail(p, "buffers total " + std::to_string(data_bytes) + " bytes, over the limit of " +
                    std::to_string(ctx.limits.max_buffer_bytes));
    if (const json* u = c.find(b, "uri")) {
      const std::string& uri = c.string(*u, at(p, "uri"));
      if (is_data_uri(uri)) {
        std::string_view payload;
        for (auto prefix : kBufferDataPrefixes)
          if (uri.rfind(prefix, 0) == 0) payload = std::string_view(uri).substr(prefix.size());
        if (payload.data() == nullptr)
          c.fail(at(p, "uri"), "unsupported data URI: expected base64 data of type application/octet-stream or application/gltf-buffer");
        const std::int64_t n = base64_size(payload);
        if (n < 0) c.fail(at(p, "uri"), "data URI is not valid base64");
        if (static_cast<std::uint64_t>(n) != len)
          c.fail(at(p, "uri"), "data URI holds " + std::to_string(n) + " bytes, but byteLength is " + std::to_string(len));
      } else {
        check_file_uri(c, uri, at(p, "uri"), true, len, true);
      }
    } else {
      const Container& k = *ctx.container;
      if (!k.glb) c.fail(p, "has no uri (only a .glb's first buffer may live in its BIN chunk)");
      if (i != 0) c.fail(p, "has no uri, but only the first buffer of a .glb may use the BIN chunk");
      if (!k.has_bin) c.fail(p, "refers to the GLB BIN chunk, but the file has none");
      // glTF 2.0 (GLB file format, chunks): the BIN chunk may be up to 3 bytes longer (padding).
      if (len > k.bin.size() || k.bin.size() - len > 3)
        c.fail(at(p, "byteLength"), std::to_string(len) + " does not match the BIN chunk's " + std::to_string(k.bin.size()) + " bytes");
    }
  }
  return buffer_bytes;
}

std::vector<ViewLayout> validate_buffer_views(const Check& c, const json& doc, std::span<const std::uint64_t> buffer_bytes) {
  const std::size_t n_views = size_of(doc, "bufferViews");
  std::vector<ViewLayout> views(n_views);
  for (std::size_t i = 0; i < n_views; ++i) {
    const json& v = doc["bufferViews"][i];
    const std::string p = at("bufferViews", i);
    const std::size_t b = c.index(c.need(v, "buffer", p), at(p, "buffer"), "buffers", buffer_bytes.size());
    std::uint64_t off = 0;
    if (const json* o = c.find(v, "byteOffset")) off = static_cast<std::uint64_t>(c.integer(*o, at(p, "byteOffset"), 0));
    const std::uint64_t len = static_cast<std::uint64_t>(c.integer(c.need(v, "byteLength", p), at(p, "byteLength"), 1));
    if (off + len > buffer_bytes[b])
      c.fail(p, "byteOffset " + std::to_string(off) + " + byteLength " + std::to_string(len) + " runs past the end of buffers[" +
                    std::to_string(b) + "] (" + std::to_string(buffer_bytes[b]) + " bytes)");
    views[i].bytes = len;
    if (const json* s = c.find(v, "byteStride")) {
      views[i].stride = static_cast<std::uint64_t>(c.integer(*s, at(p, "byteStride"), 4, 252));
      if (views[i].stride % 4 != 0) c.fail(at(p, "byteStride"), "must be a multiple of 4, got " + std::to_string(views[i].stride));
    }
    if (const json* t = c.find(v, "target")) {
      const auto tv = c.integer(*t, at(p, "target"), 0);
      if (tv != 34962 && tv != 34963) c.fail(at(p, "target"), "must be 34962 or 34963, got " + std::to_string(tv));
    }
  }
  return views;
}

std::vector<AccessorLayout> validate_accessors(const Check& c, const json& doc, std::span<const ViewLayout> views,
                                               std::uint64_t& data_bytes) {
  const ValidateContext& ctx = c.ctx();
  const std::size_t n_accessors = size_of(doc, "accessors"), n_views = views.size();
  std::vector<AccessorLayout> acc(n_accessors);
  for (std::size_t i = 0; i < n_accessors; ++i) {
    const json& a = doc["accessors"][i];
    const std::string p = at("accessors", i);
    const int ct = static_cast<int>(c.integer(c.need(a, "componentType", p), at(p, "componentType"), 0));
    if (component_size(ct) == 0)
      c.fail(at(p, "componentType"), "must be one of 5120, 5121, 5122, 5123, 5125, 5126, got " + std::to_string(ct));
    const std::uint64_t count = static_cast<std::uint64_t>(c.integer(c.need(a, "count", p), at(p, "count"), 1));
    const std::string& type = c.string(c.need(a, "type", p), at(p, "type"));
    if (component_count(type) == 0)
      c.fail(at(p, "type"), "must be SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4, got \"" + type + "\"");
    if (const json* nz = c.find(a, "normalized")) c.boolean(*nz, at(p, "normalized"));
    for (const char* mm : {"min", "max"})
      if (const json* v = c.find(a, mm)) {
        c.array(*v, at(p, mm));
        for (std::size_t k = 0; k < v->size(); ++k) c.number((*v)[k], at(at(p, mm), k));
      }
    const std::uint64_t esize = element_size(ct, type);
    acc[i] = {static_cast<std::size_t>(count), ct, type};
    if (const json* bv = c.find(a, "bufferView")) {
      const std::size_t v = c.index(*bv, at(p, "bufferView"), "bufferViews", n_views);
      std::uint64_t off = 0;
      if (const json* o = c.find(a, "byteOffset")) off = static_cast<std::uint64_t>(c.integer(*o, at(p, "byteOffset"), 0));
      const std::uint64_t stride = views[v].stride ? views[v].stride : esize;
      if (views[v].stride && views[v].stride < esize)
        c.fail(p, "elements of " + std::to_string(esize) + " bytes do not fit bufferViews[" + std::to_string(v) +
                      "].byteStride " + std::to_string(views[v].stride));
      const std::uint64_t need = off + (count - 1) * stride + esize;
      if (need > views[v].bytes)
        c.fail(p, std::to_string(count) + " elements of " + std::to_string(esize) + " bytes (stride " + std::to_string(stride) +
                      ") from byteOffset " + std::to_string(off) + " need " + std::to_string(need) + " bytes, but bufferViews[" +
                      std::to_string(v) + "] has " + std::to_string(views[v].bytes));
    } else {
      if (c.find(a, "byteOffset")) c.fail(at(p, "byteOffset"), "given without a bufferView");
      // Zero-filled: these bytes get allocated too, so they count against the buffer limit.
      data_bytes += count * esize;
      if (data_bytes > ctx.limits.max_buffer_bytes)
        c.fail(p, std::to_string(count) + " zero-filled elements take the data over the limit of " +
                      std::to_string(ctx.limits.max_buffer_bytes) + " bytes");
    }
    if (const json* sp = c.find(a, "sparse")) {
      const std::string sp_path = at(p, "sparse");
      c.object(*sp, sp_path);
      const std::uint64_t sc = static_cast<std::uint64_t>(c.integer(c.need(*sp, "count", sp_path), at(sp_path, "count"), 1));
      if (sc > count) c.fail(at(sp_path, "count"), std::to_string(sc) + " is more than the accessor's count " + std::to_string(count));
      const json& ix = c.need(*sp, "indices", sp_path);
      const json& vals = c.need(*sp, "values", sp_path);
      for (auto [part, key] : {std::pair{&ix, "indices"}, std::pair{&vals, "values"}}) {
        const std::string pp = at(sp_path, key);
        c.object(*part, pp);
        const std::size_t v = c.index(c.need(*part, "bufferView", pp), at(pp, "bufferView"), "bufferViews", n_views);
        std::uint64_t off = 0;
        if (const json* o = c.find(*part, "byteOffset")) off = static_cast<std::uint64_t>(c.integer(*o, at(pp, "byteOffset"), 0));
        std::uint64_t each = esize;
        if (part == &ix) {
          const int ict = static_cast<int>(c.integer(c.need(ix, "componentType", pp), at(pp, "componentType"), 0));
          if (ict != 5121 && ict != 5123 && ict != 5125)
            c.fail(at(pp, "componentType"), "sparse indices must be 5121, 5123 or 5125, got " + std::to_string(ict));
          each = component_size(ict);
        }
        if (off + sc * each > views[v].bytes)
          c.fail(pp, std::to_string(sc) + " elements of " + std::to_string(each) + " bytes from byteOffset " + std::to_string(off) +
                         " run past the end of bufferViews[" + std::to_string(v) + "] (" + std::to_string(views[v].bytes) + " bytes)");
      }
    }
  }
  return acc;
}

void validate_meshes(const Check& c, const json& doc, std::span<const AccessorLayout> accessors) {
  const std::size_t n_accessors = accessors.size(), n_materials = size_of(doc, "materials"),
                    n_meshes = size_of(doc, "meshes");
  for (std::size_t m = 0; m < n_meshes; ++m) {
    const json& mesh = doc["meshes"][m];
    const std::string p = at("meshes", m);
    const json& prims = c.need(mesh, "primitives", p);
    c.array(prims, at(p, "primitives"), true);
    if (const json* w = c.find(mesh, "weights")) {
      c.array(*w, at(p, "weights"));
      for (std::size_t k = 0; k < w->size(); ++k) c.number((*w)[k], at(at(p, "weights"), k));
    }
    for (std::size_t j = 0; j < prims.size(); ++j) {
      const json& pr = prims[j];
      const std::string pp = at(at(p, "primitives"), j);
      c.object(pr, pp);
      c.optional_object(pr, "extensions", pp);
      const json& attrs = c.need(pr, "attributes", pp);
      c.object(attrs, at(pp, "attributes"));
      std::size_t vertex_count = 0;
      bool first = true;
      std::string first_name;
      for (auto it = attrs.begin(); it != attrs.end(); ++it) {
        const std::string ap = at(at(pp, "attributes"), it.key());
        const std::size_t ai = c.index(it.value(), ap, "accessors", n_accessors);
        const AccessorLayout& L = accessors[ai];
        if (first) { vertex_count = L.count; first_name = it.key(); first = false; }
        else if (L.count != vertex_count)
          c.fail(ap, "accessors[" + std::to_string(ai) + "] has " + std::to_string(L.count) + " elements, but " + first_name +
                         " has " + std::to_string(vertex_count) + " (all attributes must have the same count)");
        if (it.key() == "POSITION" || it.key() == "NORMAL") {
          if (L.type != "VEC3")
            c.fail(ap, "accessors[" + std::to_string(ai) + "] has type " + L.type + ", " + it.key() + " needs VEC3");
          if (L.component_type == 5125)
            c.fail(ap, "accessors[" + std::to_string(ai) + "]: componentType 5125 is not allowed for " + it.key());
        }
      }
      if (const json* ix = c.find(pr, "indices")) {
        const std::size_t ai = c.index(*ix, at(pp, "indices"), "accessors", n_accessors);
        const AccessorLayout& L = accessors[ai];
        if (L.type != "SCALAR") c.fail(at(pp, "indices"), "accessors[" + std::to_string(ai) + "] has type " + L.type + ", indices need SCALAR");
        if (L.component_type != 5121 && L.component_type != 5123 && L.component_type != 5125)
          c.fail(at(pp, "indices"), "accessors[" + std::to_string(ai) + "] has componentType " + std::to_string(L.component_type) +
                                        ", indices need 5121, 5123 or 5125");
      }
      if (const json* mo = c.find(pr, "mode")) c.integer(*mo, at(pp, "mode"), 0, 6);
      if (const json* ma = c.find(pr, "material")) c.index(*ma, at(pp, "material"), "materials", n_materials);
      if (const json* tg = c.find(pr, "targets")) {
        c.array(*tg, at(pp, "targets"));
        for (std::size_t t = 0; t < tg->size(); ++t) {
          const std::string tp = at(at(pp, "targets"), t);
          c.object((*tg)[t], tp);
          for (auto it = (*tg)[t].begin(); it != (*tg)[t].end(); ++it) c.index(it.value(), at(tp, it.key()), "accessors", n_accessors);
        }
      }
    }
  }
}

std::size_t validate_lights(const Check& c, const json& doc) {
  std::size_t n_lights = 0;
  if (const json* ext = c.find(doc, "extensions"))
    if (const json* lp = c.find(*ext, "KHR_lights_punctual")) {
      const std::string p = "extensions.KHR_lights_punctual";
      c.object(*lp, p);
      if (const json* lights = c.find(*lp, "lights")) {
        c.array(*lights, at(p, "lights"));
        n_lights = lights->size();
        for (std::size_t i = 0; i < n_lights; ++i) {
          const json& l = (*lights)[i];
          const std::string lpth = at(at(p, "lights"), i);
          c.object(l, lpth);
          c.common(l, lpth);
          const std::string& type = c.string(c.need(l, "type", lpth), at(lpth, "type"));
          if (type != "directional" && type != "point" && type != "spot")
            c.fail(at(lpth, "type"), "must be \"directional\", \"point\" or \"spot\", got \"" + type + "\"");
          if (const json* col = c.find(l, "color")) c.numbers(*col, at(lpth, "color"), 3, 0.0, kF);
          if (const json* in = c.find(l, "intensity")) c.number(*in, at(lpth, "intensity"), 0.0);
          if (const json* r = c.find(l, "range"))
            if (c.number(*r, at(lpth, "range"), 0.0, kF) <= 0.0) c.fail(at(lpth, "range"), "must be positive");
          if (const json* s = c.find(l, "spot")) {
            const std::string sp = at(lpth, "spot");
            c.object(*s, sp);
            const double half_pi = std::numbers::pi / 2;
            double inner = 0.0, outer = std::numbers::pi / 4;
            if (const json* v = c.find(*s, "innerConeAngle")) inner = c.number(*v, at(sp, "innerConeAngle"), 0.0, half_pi);
            if (const json* v = c.find(*s, "outerConeAngle")) outer = c.number(*v, at(sp, "outerConeAngle"), 0.0, half_pi);
            if (!(inner < outer)) c.fail(sp, "innerConeAngle must be smaller than outerConeAngle");
            if (!(outer > 0.0)) c.fail(at(sp, "outerConeAngle"), "must be positive");
          }
          check_area_light_extras(c, l, lpth);
        }
      }
    }
  return n_lights;
}

void validate_cameras(const Check& c, const json& doc) {
  const std::size_t n_cameras = size_of(doc, "cameras");
  for (std::size_t i = 0; i < n_cameras; ++i) {
    const json& cam = doc["cameras"][i];
    const std::string p = at("cameras", i);
    const std::string& type = c.string(c.need(cam, "type", p), at(p, "type"));
    if (type == "perspective") {
      const json& per = c.need(cam, "perspective", p);
      const std::string pp = at(p, "perspective");
      c.object(per, pp);
      const double yfov = c.number(c.need(per, "yfov", pp), at(pp, "yfov"), 0.0, std::numbers::pi);
      if (!(yfov > 0.0 && yfov < std::numbers::pi)) c.fail(at(pp, "yfov"), "must be in (0, pi), got " + num(yfov));
      const double znear = c.number(c.need(per, "znear", pp), at(pp, "znear"), 0.0, kF);
      if (!(znear > 0.0)) c.fail(at(pp, "znear"), "must be positive");
      if (const json* zf = c.find(per, "zfar"))
        if (!(c.number(*zf, at(pp, "zfar"), -kF, kF) > znear)) c.fail(at(pp, "zfar"), "must be greater than znear");
      if (const json* ar = c.find(per, "aspectRatio"))
        if (!(c.number(*ar, at(pp, "aspectRatio")) > 0.0)) c.fail(at(pp, "aspectRatio"), "must be positive");
    } else if (type == "orthographic") {
      const json& o = c.need(cam, "orthographic", p);
      const std::string op = at(p, "orthographic");
      c.object(o, op);
      for (const char* k : {"xmag", "ymag", "znear", "zfar"}) c.number(c.need(o, k, op), at(op, k));
    } else {
      c.fail(at(p, "type"), "must be \"perspective\" or \"orthographic\", got \"" + type + "\"");
    }
  }
}

// Only baseColorFactor is read, but tinygltf parses the rest.
void validate_materials(const Check& c, const json& doc) {
  const std::size_t n_materials = size_of(doc, "materials"), n_textures = size_of(doc, "textures");
  auto texture_info = [&](const json& owner, const char* key, const std::string& path) {
    const json* t = c.find(owner, key);
    if (!t) return;
    const std::string tp = at(path, key);
    c.object(*t, tp);
    c.index(c.need(*t, "index", tp), at(tp, "index"), "textures", n_textures);
    if (const json* v = c.find(*t, "texCoord")) c.integer(*v, at(tp, "texCoord"), 0);
    if (const json* v = c.find(*t, "scale")) c.number(*v, at(tp, "scale"));
    if (const json* v = c.find(*t, "strength")) c.number(*v, at(tp, "strength"));
    c.optional_object(*t, "extensions", tp);
  };
  for (std::size_t i = 0; i < n_materials; ++i) {
    const json& mat = doc["materials"][i];
    const std::string p = at("materials", i);
    if (const json* pbr = c.find(mat, "pbrMetallicRoughness")) {
      const std::string pp = at(p, "pbrMetallicRoughness");
      c.object(*pbr, pp);
      if (const json* f = c.find(*pbr, "baseColorFactor")) c.numbers(*f, at(pp, "baseColorFactor"), 4, 0.0, 1.0);
      for (const char* k : {"metallicFactor", "roughnessFactor"})
        if (const json* f = c.find(*pbr, k)) c.number(*f, at(pp, k), 0.0, 1.0);
      texture_info(*pbr, "baseColorTexture", pp);
      texture_info(*pbr, "metallicRoughnessTexture", pp);
    }
    for (const char* k : {"normalTexture", "occlusionTexture", "emissiveTexture"}) texture_info(mat, k, p);
    if (const json* f = c.find(mat, "emissiveFactor")) c.numbers(*f, at(p, "emissiveFactor"), 3, 0.0, 1.0);
    c.optional_string(mat, "alphaMode", p);
    if (const json* f = c.find(mat, "alphaCutoff")) c.number(*f, at(p, "alphaCutoff"), 0.0);
    if (const json* f = c.find(mat, "doubleSided")) c.boolean(*f, at(p, "doubleSided"));
  }
}

void validate_textures(const Check& c, const json& doc) {
  const std::size_t n_textures = size_of(doc, "textures"), n_images = size_of(doc, "images"),
                    n_samplers = size_of(doc, "samplers");
  for (std::size_t i = 0; i < n_textures; ++i) {
    const json& t = doc["textures"][i];
    const std::string p = at("textures", i);
    if (const json* v = c.find(t, "sampler")) c.index(*v, at(p, "sampler"), "samplers", n_samplers);
    if (const json* v = c.find(t, "source")) c.index(*v, at(p, "source"), "images", n_images);
  }
}

void validate_samplers(const Check& c, const json& doc) {
  const std::size_t n_samplers = size_of(doc, "samplers");
  for (std::size_t i = 0; i < n_samplers; ++i) {
    const json& s = doc["samplers"][i];
    const std::string p = at("samplers", i);
    for (const char* k : {"magFilter", "minFilter", "wrapS", "wrapT"})
      if (const json* v = c.find(s, k)) c.integer(*v, at(p, k), 0);
  }
}

void validate_skins(const Check& c, const json& doc) {
  const std::size_t n_skins = size_of(doc, "skins"), n_accessors = size_of(doc, "accessors");
  for (std::size_t i = 0; i < n_skins; ++i) {
    const json& s = doc["skins"][i];
    const std::string p = at("skins", i);
    const json& joints = c.need(s, "joints", p);
    c.array(joints, at(p, "joints"), true);
    for (std::size_t k = 0; k < joints.size(); ++k) c.index(joints[k], at(at(p, "joints"), k), "nodes", size_of(doc, "nodes"));
    if (const json* v = c.find(s, "inverseBindMatrices")) c.index(*v, at(p, "inverseBindMatrices"), "accessors", n_accessors);
    if (const json* v = c.find(s, "skeleton")) c.index(*v, at(p, "skeleton"), "nodes", size_of(doc, "nodes"));
  }
}

void validate_animations(const Check& c, const json& doc) {
  const std::size_t n_accessors = size_of(doc, "accessors");
  for (std::size_t i = 0; i < size_of(doc, "animations"); ++i) {
    const json& a = doc["animations"][i];
    const std::string p = at("animations", i);
    const json& samplers = c.need(a, "samplers", p);
    c.array(samplers, at(p, "samplers"), true);
    for (std::size_t k = 0; k < samplers.size(); ++k) {
      const std::string sp = at(at(p, "samplers"), k);
      c.object(samplers[k], sp);
      c.index(c.need(samplers[k], "input", sp), at(sp, "input"), "accessors", n_accessors);
      c.index(c.need(samplers[k], "output", sp), at(sp, "output"), "accessors", n_accessors);
      c.optional_string(samplers[k], "interpolation", sp);
    }
    const json& channels = c.need(a, "channels", p);
    c.array(channels, at(p, "channels"), true);
    for (std::size_t k = 0; k < channels.size(); ++k) {
      const std::string cp = at(at(p, "channels"), k);
      c.object(channels[k], cp);
      c.index(c.need(channels[k], "sampler", cp), at(cp, "sampler"), "samplers", samplers.size());
      const json& target = c.need(channels[k], "target", cp);
      c.object(target, at(cp, "target"));
      if (const json* v = c.find(target, "node")) c.index(*v, at(at(cp, "target"), "node"), "nodes", size_of(doc, "nodes"));
      c.string(c.need(target, "path", at(cp, "target")), at(at(cp, "target"), "path"));
    }
  }
}

// URIs are confined even though images are not read.
void validate_images(const Check& c, const json& doc) {
  const std::size_t n_views = size_of(doc, "bufferViews");
  for (std::size_t i = 0; i < size_of(doc, "images"); ++i) {
    const json& im = doc["images"][i];
    const std::string p = at("images", i);
    const json* u = c.find(im, "uri");
    const json* bv = c.find(im, "bufferView");
    if (u && bv) c.fail(p, "has both uri and bufferView");
    if (!u && !bv) c.fail(p, "needs a uri or a bufferView");
    if (bv) {
      c.index(*bv, at(p, "bufferView"), "bufferViews", n_views);
      c.string(c.need(im, "mimeType", p), at(p, "mimeType"));
    } else {
      const std::string& uri = c.string(*u, at(p, "uri"));
      if (!is_data_uri(uri)) check_file_uri(c, uri, at(p, "uri"), false, 0, false);
    }
  }
}

namespace {

// With at most one parent per node, a cycle is a parent chain that returns to itself.
void check_node_cycles(const Check& c, const json& doc, const std::vector<std::int64_t>& parent) {
  const std::size_t n_nodes = parent.size();
  std::vector<std::uint8_t> state(n_nodes, 0);  // 0 unseen, 1 on the current chain, 2 done
  std::vector<std::size_t> chain;
  for (std::size_t s = 0; s < n_nodes; ++s) {
    chain.clear();
    std::int64_t cur = static_cast<std::int64_t>(s);
    while (cur >= 0 && state[static_cast<std::size_t>(cur)] == 0) {
      state[static_cast<std::size_t>(cur)] = 1;
      chain.push_back(static_cast<std::size_t>(cur));
      cur = parent[static_cast<std::size_t>(cur)];
    }
    if (cur >= 0 && state[static_cast<std::size_t>(cur)] == 1) {
      // chain runs child -> parent; the cycle is from `cur` to the chain's end. Reported from
      // the parent whose children entry closes it, in parent -> child order.
      const auto from = std::find(chain.begin(), chain.end(), static_cast<std::size_t>(cur));
      std::vector<std::size_t> cyc(std::make_reverse_iterator(chain.end()), std::make_reverse_iterator(from));
      const std::size_t par = static_cast<std::size_t>(parent[static_cast<std::size_t>(cur)]);
      std::rotate(cyc.begin(), std::find(cyc.begin(), cyc.end(), par), cyc.end());
      std::string loop;
      for (std::size_t v : cyc) loop += "nodes[" + std::to_string(v) + "] -> ";
      loop += "nodes[" + std::to_string(par) + "]";
      const json& ch = doc["nodes"][par]["children"];
      std::size_t k = 0;
      while (k < ch.size() && ch[k].get<std::int64_t>() != cur) ++k;
      c.fail(at(at(at("nodes", par), "children"), k), "node graph has a cycle: " + loop);
    }
    for (std::size_t v : chain) state[v] = 2;
  }
}

}  // namespace

std::vector<std::int64_t> validate_nodes(const Check& c, const json& doc, std::size_t light_count) {
  const std::size_t n_nodes = size_of(doc, "nodes"), n_meshes = size_of(doc, "meshes"), n_cameras = size_of(doc, "cameras"),
                    n_skins = size_of(doc, "skins");
  std::vector<std::int64_t> parent(n_nodes, -1);
  for (std::size_t i = 0; i < n_nodes; ++i) {
    const json& n = doc["nodes"][i];
    const std::string p = at("nodes", i);
    if (const json* ch = c.find(n, "children")) {
      c.array(*ch, at(p, "children"));
      for (std::size_t k = 0; k < ch->size(); ++k) {
        const std::string cp = at(at(p, "children"), k);
        const std::size_t child = c.index((*ch)[k], cp, "nodes", n_nodes);
        if (child == i) c.fail(cp, "node graph has a cycle: nodes[" + std::to_string(i) + "] is its own child");
        if (parent[child] >= 0)
          c.fail(cp, "nodes[" + std::to_string(child) + "] already has the parent nodes[" + std::to_string(parent[child]) +
                         "] (glTF nodes form strict trees)");
        parent[child] = static_cast<std::int64_t>(i);
      }
    }
    if (const json* v = c.find(n, "mesh")) c.index(*v, at(p, "mesh"), "meshes", n_meshes);
    if (const json* v = c.find(n, "camera")) c.index(*v, at(p, "camera"), "cameras", n_cameras);
    if (const json* v = c.find(n, "skin")) c.index(*v, at(p, "skin"), "skins", n_skins);
    if (const json* w = c.find(n, "weights")) {
      c.array(*w, at(p, "weights"));
      for (std::size_t k = 0; k < w->size(); ++k) c.number((*w)[k], at(at(p, "weights"), k));
    }
    const json* mx = c.find(n, "matrix");
    if (mx) c.numbers(*mx, at(p, "matrix"), 16, -kF, kF);
    bool trs = false;
    if (const json* v = c.find(n, "translation")) { c.numbers(*v, at(p, "translation"), 3, -kF, kF); trs = true; }
    if (const json* v = c.find(n, "rotation")) {
      const auto q = c.numbers(*v, at(p, "rotation"), 4, -1.0, 1.0);
      if (!(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] > 1e-12)) c.fail(at(p, "rotation"), "is not a unit quaternion");
      trs = true;
    }
    if (const json* v = c.find(n, "scale")) { c.numbers(*v, at(p, "scale"), 3, -kF, kF); trs = true; }
    if (mx && trs) c.fail(p, "has both matrix and translation / rotation / scale");
    if (const json* ext = c.find(n, "extensions"))
      if (const json* lp = c.find(*ext, "KHR_lights_punctual")) {
        const std::string lp_path = at(at(p, "extensions"), "KHR_lights_punctual");
        c.object(*lp, lp_path);
        c.index(c.need(*lp, "light", lp_path), at(lp_path, "light"), "lights", light_count);
      }
    check_area_light_extras(c, n, p);
  }
  check_node_cycles(c, doc, parent);
  return parent;
}

void validate_scenes(const Check& c, const json& doc, std::span<const std::int64_t> parent) {
  const std::size_t n_nodes = parent.size(), n_scenes = size_of(doc, "scenes");
  for (std::size_t i = 0; i < n_scenes; ++i) {
    const json& s = doc["scenes"][i];
    const std::string p = at("scenes", i);
    if (const json* ns = c.find(s, "nodes")) {
      c.array(*ns, at(p, "nodes"));
      std::vector<bool> seen(n_nodes, false);
      for (std::size_t k = 0; k < ns->size(); ++k) {
        const std::string np = at(at(p, "nodes"), k);
        const std::size_t node = c.index((*ns)[k], np, "nodes", n_nodes);
        if (parent[node] >= 0)
          c.fail(np, "nodes[" + std::to_string(node) + "] is not a root node (its parent is nodes[" + std::to_string(parent[node]) + "])");
        if (seen[node]) c.fail(np, "nodes[" + std::to_string(node) + "] is listed twice");
        seen[node] = true;
      }
    }
  }
  if (const json* s = c.find(doc, "scene")) {
    if (n_scenes == 0) c.fail("scene", "refers to a scene, but the file has no scenes");
    c.index(*s, "scene", "scenes", n_scenes);
  }
}

void validate_document(const json& doc, const ValidateContext& ctx, std::vector<std::string>& warnings) {
  const Check c(ctx);
  validate_root(c, doc);
  std::uint64_t data_bytes = 0;
  const std::vector<std::uint64_t> buffer_bytes = validate_buffers(c, doc, data_bytes);
  const std::vector<ViewLayout> views = validate_buffer_views(c, doc, buffer_bytes);
  const std::vector<AccessorLayout> accessors = validate_accessors(c, doc, views, data_bytes);
  validate_meshes(c, doc, accessors);
  const std::size_t light_count = validate_lights(c, doc);
  validate_cameras(c, doc);
  validate_materials(c, doc);
  validate_textures(c, doc);
  validate_samplers(c, doc);
  validate_skins(c, doc);
  validate_animations(c, doc);
  validate_images(c, doc);
  const std::vector<std::int64_t> parent = validate_nodes(c, doc, light_count);
  validate_scenes(c, doc, parent);
  if (c.find(doc, "animations") && !doc["animations"].empty()) warnings.push_back(ctx.file + ": animations ignored (rest pose)");
}

}  // namespace penumbra::scene::gltf_detail
