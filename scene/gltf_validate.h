// The glTF loader's front line (internal to scene/): the GLB container, JSON parsing with a
// nesting bound, URI confinement, and a structural check of every property the loader or
// tinygltf reads, so that tinygltf only ever sees documents whose types, references and byte
// ranges are known good, and every fault is reported with its glTF object path.
#pragma once

#include <cstdint>
#include <filesystem>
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
// but ignored) are appended to `warnings`.
void validate_document(const json& doc, const ValidateContext& ctx, std::vector<std::string>& warnings);

// Accessor layout shared by the validator and the reader.
std::size_t component_size(int component_type);
int component_count(const std::string& type);
std::size_t element_size(int component_type, const std::string& type);  // with matrix column padding

}  // namespace penumbra::scene::gltf_detail
