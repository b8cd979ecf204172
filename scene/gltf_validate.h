// The glTF loader's front line (internal to scene/): the GLB container, JSON parsing with a
// nesting bound, URI confinement, and a structural check of every property the loader or
// tinygltf reads, so that tinygltf only ever sees documents whose types, references and byte
// ranges are known good, and every fault is reported with its glTF object path.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/gltf.h"

namespace penumbra::scene::gltf_detail {

using json = nlohmann::json;

// The two parts of a file: JSON text, and the GLB BIN chunk when there is one.
struct Container {
  bool glb = false;
  std::string_view json_text;
  std::span<const std::uint8_t> bin;  // empty when absent
  bool has_bin = false;
};

// Splits a .glb (sniffed by its magic, whatever the extension) or takes a .gltf as JSON text.
Container split_container(std::span<const std::uint8_t> bytes, const std::string& file);

// Parses JSON, refusing syntax errors (with the byte offset) and nesting deeper than max_depth.
json parse_json(std::string_view text, const std::string& file, int max_depth);

// Percent-decodes a URI the way tinygltf does before opening it ('+' is a space), but strictly:
// a malformed escape or a decoded NUL is an error (returned as false).
bool decode_uri(std::string_view uri, std::string& out);

// Confines a relative file URI to `root` (a canonical folder). Returns the canonical path, or
// throws SceneError naming `object_path` when the URI is absolute, has a scheme, contains "..",
// or resolves (through symlinks) outside the folder.
std::filesystem::path confine_uri(const std::string& uri, const std::filesystem::path& root, const std::string& file,
                                  const std::string& object_path);

// True when `p` (canonical) lies inside `root` (canonical).
bool inside(const std::filesystem::path& p, const std::filesystem::path& root);

bool is_data_uri(std::string_view uri);

struct ValidateContext {
  std::string file;                 // for messages: the path as the user gave it
  std::filesystem::path root;       // canonical folder of the file
  const Container* container = nullptr;
  LoadLimits limits;
};

// Checks the document; throws SceneError at the first fault. Warnings (things that are valid
// but ignored) are appended to `warnings`. It runs the validate_* parts below in the order they
// are declared (validate_root runs the two after it itself), so the first fault in that order is
// the one reported.
void validate_document(const json& doc, const ValidateContext& ctx, std::vector<std::string>& warnings);

// The checks every part shares, so that the same fault is worded the same wherever it occurs.
// fail() throws SceneError(ctx.file, object path, problem); the others check one JSON value's
// type (and range) and fail naming `path` when it is wrong. Holds a reference: `ctx` must
// outlive it.
class Check {
 public:
  explicit Check(const ValidateContext& ctx) : ctx_(ctx) {}

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const;

  // o[key], or null when `o` has no such member (or is not an object).
  const json* find(const json& o, const char* key) const;
  // o[key]; fails at `path` (the object's) when it is missing.
  const json& need(const json& o, const char* key, const std::string& path) const;
  void object(const json& v, const std::string& path) const;
  void array(const json& v, const std::string& path, bool nonempty = false) const;
  std::int64_t integer(const json& v, const std::string& path, std::int64_t lo,
                       std::int64_t hi = std::numeric_limits<std::int32_t>::max()) const;
  // A finite number in [lo, hi].
  double number(const json& v, const std::string& path, double lo = -std::numeric_limits<double>::max(),
                double hi = std::numeric_limits<double>::max()) const;
  const std::string& string(const json& v, const std::string& path) const;
  bool boolean(const json& v, const std::string& path) const;
  // An index into the top-level array `what` of `count` elements.
  std::size_t index(const json& v, const std::string& path, const char* what, std::size_t count) const;
  // An array of exactly `n` numbers, each in [lo, hi].
  std::vector<double> numbers(const json& v, const std::string& path, std::size_t n,
                              double lo = -std::numeric_limits<double>::max(),
                              double hi = std::numeric_limits<double>::max()) const;
  void optional_string(const json& o, const char* key, const std::string& path) const;
  void optional_object(const json& o, const char* key, const std::string& path) const;
  // `name` and `extensions`, which tinygltf reads on every object.
  void common(const json& o, const std::string& path) const;

  const ValidateContext& ctx() const { return ctx_; }

 private:
  const ValidateContext& ctx_;
};

// The parts of validate_document, one glTF concept each. Each one assumes the parts declared
// before it passed on the same document (validate_root, for one, has made sure every top-level
// array holds objects), and takes what the earlier parts found that it checks against as
// parameters (their sizes are the counts references to them are checked against); a test can
// build those by hand. Each throws SceneError at its first fault.

// The document's frame: a JSON object, the type of `scene`, every `extensions` property an object
// of objects, the asset, the extension lists, and every top-level array an array of objects.
void validate_root(const Check& c, const json& doc);
// asset.version is 2.x and asset.minVersion, if given, is 2.0.
void validate_asset(const Check& c, const json& doc);
// extensionsUsed and extensionsRequired are arrays of strings, and every required one is supported.
void validate_extension_lists(const Check& c, const json& doc);

// Returns each buffer's byteLength. Checks that each buffer's data exists with that length (a data
// URI, a file inside ctx.root, or the GLB BIN chunk of *ctx.container, which must be set).
// `data_bytes` counts the bytes of buffer data the loader will allocate: each buffer is added and
// the total refused past ctx.limits.max_buffer_bytes.
std::vector<std::uint64_t> validate_buffers(const Check& c, const json& doc, std::uint64_t& data_bytes);

struct ViewLayout {
  std::uint64_t bytes = 0;   // byteLength
  std::uint64_t stride = 0;  // byteStride, 0 when absent (tightly packed)
};
// Checks each bufferView lies inside its buffer (`buffer_bytes` from validate_buffers) and returns
// its length and stride.
std::vector<ViewLayout> validate_buffer_views(const Check& c, const json& doc, std::span<const std::uint64_t> buffer_bytes);

struct AccessorLayout {
  std::size_t count = 0;
  int component_type = 0;
  std::string type;
};
// Checks each accessor (and its sparse part) fits its bufferViews (`views` from
// validate_buffer_views) and returns its layout. Accessors without a bufferView are zero-filled by
// the loader: they are added to `data_bytes` (see validate_buffers) against the same limit.
std::vector<AccessorLayout> validate_accessors(const Check& c, const json& doc, std::span<const ViewLayout> views,
                                               std::uint64_t& data_bytes);

// Meshes and their primitives: attributes (same count, POSITION and NORMAL as VEC3), indices,
// mode, material and morph targets, against `accessors` from validate_accessors.
void validate_meshes(const Check& c, const json& doc, std::span<const AccessorLayout> accessors);

// KHR_lights_punctual's lights, with their penumbra_area_light extras; returns how many there are.
std::size_t validate_lights(const Check& c, const json& doc);

void validate_cameras(const Check& c, const json& doc);

// Materials and their texture references: only baseColorFactor is read, but tinygltf parses the rest.
void validate_materials(const Check& c, const json& doc);
void validate_textures(const Check& c, const json& doc);
void validate_samplers(const Check& c, const json& doc);
void validate_skins(const Check& c, const json& doc);
void validate_animations(const Check& c, const json& doc);
// Images: a uri (confined to ctx.root, like buffers, though images are not read) or a bufferView.
void validate_images(const Check& c, const json& doc);

// Nodes: references (`light_count` from validate_lights), transforms, area-light extras, and the
// hierarchy: every node has at most one parent and the graph has no cycle. Returns each node's
// parent, -1 for a root.
std::vector<std::int64_t> validate_nodes(const Check& c, const json& doc, std::size_t light_count);

// Scenes list distinct root nodes (`parent` from validate_nodes); `scene` names one of them.
void validate_scenes(const Check& c, const json& doc, std::span<const std::int64_t> parent);

// Accessor layout shared by the validator and the reader.
std::size_t component_size(int component_type);
int component_count(const std::string& type);
std::size_t element_size(int component_type, const std::string& type);  // with matrix column padding

}  // namespace penumbra::scene::gltf_detail
