// libFuzzer target: the glTF loader and its validator (scene/gltf.h) on raw bytes, then mesh
// preparation (weld, adjacency) of whatever loaded. A SceneError is a refusal and fine; any
// other exception, a crash, a hang, a leak or a sanitizer report is a finding (bench/FUZZ.md).
//
// Input layout: byte 0 picks the container and options, the rest is the file.
//   bit 0 set:   the rest is written as in.glb (the loader sniffs the GLB magic itself).
//   bit 0 clear: the rest is in.gltf up to its first NUL byte; what follows the NUL, if there
//                is one, is the external buffer file b.bin beside it (seeds refer to "b.bin").
//   bits 1-2:    FloorMode (Auto, On, Off).
// The loader takes paths only, so both files go to a folder of this process under the temp
// directory, made and removed for every input. With FUZZ_GLTF_VERBOSE set, each input's outcome is
// printed (to check what a seed does: fuzz_gltf FILE...).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "scene/error.h"
#include "scene/gltf.h"
#include "scene/prepare.h"

namespace fs = std::filesystem;
using namespace penumbra::scene;

namespace {

const fs::path& work_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("penumbra-fuzz-gltf-" + std::to_string(::getpid()));
    return d;
  }();
  return dir;
}

void write_file(const fs::path& p, const std::uint8_t* data, std::size_t n) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(n));
  if (!out) std::abort();   // the harness itself failed, not the loader
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  const fs::path& dir = work_dir();
  // Made and removed for each input (libFuzzer may leave by _Exit, past any atexit handler).
  fs::create_directories(dir);
  struct Cleanup {
    const fs::path& d;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  } cleanup{dir};
  fs::path file;
  if (mode & 1u) {
    file = dir / "in.glb";
    write_file(file, data, size);
  } else {
    file = dir / "in.gltf";
    const void* nul = std::memchr(data, 0, size);
    const std::size_t json_bytes = nul ? static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - data) : size;
    write_file(file, data, json_bytes);
    if (nul) write_file(dir / "b.bin", data + json_bytes + 1, size - json_bytes - 1);
  }

  GltfOptions options;
  options.floor = static_cast<FloorMode>((mode >> 1) % 3u);
  // Smaller bounds than the defaults, so a file that stays within them cannot make one input
  // take seconds or gigabytes (libFuzzer's -rss_limit_mb is 2048); the checks are the same code.
  options.limits.max_file_bytes = 1u << 20;
  options.limits.max_buffer_bytes = 16u << 20;
  options.limits.max_triangles = 200'000;
  options.limits.max_vertices = 400'000;
  static const bool verbose = std::getenv("FUZZ_GLTF_VERBOSE") != nullptr;
  try {
    const Scene scene = load_gltf(file, options);
    if (verbose) std::fprintf(stderr, "fuzz_gltf: loaded, %zu objects\n", scene.objects.size());
    for (const Object& o : scene.objects) {
      const PreparedMesh pm = prepare_mesh(o.mesh);
      if (pm.adjacency.size() != 2 * pm.triangles.size()) std::abort();
      for (std::uint32_t a : pm.adjacency)
        if (a >= pm.positions.size()) std::abort();
    }
  } catch (const SceneError& e) {
    // A refusal with a message: what the loader promises for bad input.
    if (verbose) std::fprintf(stderr, "fuzz_gltf: refused: %s\n", e.what());
  } catch (const std::exception& e) {
    // Any other exception escaping the loader breaks design contract 5.
    std::fprintf(stderr, "fuzz_gltf: not a SceneError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
