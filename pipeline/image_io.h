// Image files in and out (PNG, EXR and whatever else OpenImageIO reads), written atomically.
// OpenImageIO stays behind this header: only image_io.cpp includes it.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/framebuffer.h"

namespace penumbra {

// Every failure to read or write an image. The message names the file and the cause
// (contract 5), e.g. "cannot write PNG 'out/a.png': <OpenImageIO's error>".
class ImageError : public std::runtime_error {
 public:
  ImageError(const std::string& path, const std::string& message)
      : std::runtime_error(message), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// How any colour target becomes 8-bit RGBA, shared by write_png and the golden-image tests
// so both see the same bytes: RGBA8 as stored; float formats per channel as GL's float to
// unorm conversion, round(clamp(v, 0, 1) * 255) (GL 4.6 §2.3.5.1), NaN as 0; R32F first
// expands to (r, 0, 0, 1) as ColorTarget::load does (GL's RED to RGBA rule). Rows stay
// bottom-up, 4 bytes per pixel.
std::vector<std::uint8_t> to_rgba8(const ColorTarget& target);

// Writers. Every one writes a temporary file next to the destination ("x.tmp<pid>-<n>.png",
// the real extension last so OpenImageIO picks the format) and renames it into place only
// when the file is complete, so a failed or interrupted write never leaves a partial file
// and never touches an existing destination (contract 5). Missing parent folders are
// created. On failure they throw ImageError naming the path, after removing the temporary.
//
// Pixel rows are bottom-up (GL window coordinates, as Framebuffer stores them); the files
// are written upright, so the image's top row is the highest y.

// 8-bit RGBA PNG of the target, converted by to_rgba8. Alpha is written unassociated
// (straight), exactly as stored.
void write_png(const std::string& path, const ColorTarget& target);
// 8-bit RGBA PNG from width*height*4 bytes.
void write_png(const std::string& path, const std::uint8_t* rgba, int width, int height);
// 32-bit float EXR with the target's channels: 4 (R, G, B, A) for RGBA8 (as unorm floats)
// and RGBA32F, 1 (Y) for R32F.
void write_exr(const std::string& path, const ColorTarget& target);
// 32-bit float EXR from width*height*channels floats; channels 1..4 are named Y, (R, G),
// (R, G, B), (R, G, B, A).
void write_exr(const std::string& path, const float* data, int width, int height, int channels);

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width*height*channels, rows bottom-up like the framebuffer
};

// Reads the first subimage of any format OpenImageIO knows, converted to float (8-bit
// values become k/255). Alpha is returned as stored in the file: PNG alpha stays
// unassociated, as write_png wrote it. Throws ImageError naming the path when the file is
// missing, unreadable or corrupt.
Image read_image(const std::string& path);

}  // namespace penumbra
