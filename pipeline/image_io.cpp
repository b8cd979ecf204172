// Image file input and output through OpenImageIO, with temp-file-then-rename writes.
#include "pipeline/image_io.h"

#include <unistd.h>

#include <atomic>
#include <cstring>
#include <exception>
#include <filesystem>
#include <memory>
#include <system_error>
#include <utility>

#include <OpenImageIO/imageio.h>

namespace penumbra {

namespace fs = std::filesystem;

namespace {

void check_dimensions(const std::string& path, const char* what, int width, int height, int channels,
                      const void* data) {
  if (width < 1 || height < 1 || channels < 1 || channels > 4)
    throw ImageError(path, std::string("cannot write ") + what + " '" + path + "': bad image shape " +
                               std::to_string(width) + "x" + std::to_string(height) + "x" +
                               std::to_string(channels) + " (need width, height >= 1 and 1..4 channels)");
  if (data == nullptr)
    throw ImageError(path, std::string("cannot write ") + what + " '" + path + "': no pixel data");
}

// "dir/name.ext" -> "dir/name.tmp<pid>-<n>.ext". The pid keeps two processes apart, the
// counter two threads of one process; the extension stays last for tools that look at it.
fs::path temp_path_for(const fs::path& dest) {
  static std::atomic<unsigned> counter{0};
  const unsigned n = counter.fetch_add(1, std::memory_order_relaxed);
  std::string name = dest.stem().string() + ".tmp" + std::to_string(static_cast<long>(::getpid())) + "-" +
                     std::to_string(n) + dest.extension().string();
  return dest.parent_path() / name;
}

// Removes the temporary file unless the write was committed (renamed into place).
class TempFile {
 public:
  explicit TempFile(fs::path p) : path_(std::move(p)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (!committed_) {
      std::error_code ec;
      fs::remove(path_, ec);  // best effort; nothing useful to do if it fails
    }
  }
  const fs::path& path() const { return path_; }
  void commit() { committed_ = true; }

 private:
  fs::path path_;
  bool committed_ = false;
};

// OIIO reports errors per object and, for failed create/open, globally; take whichever
// has the message, and clear both so OIIO does not print them again on destruction.
std::string oiio_error(const OIIO::ImageOutput* out) {
  std::string msg = out ? out->geterror() : std::string();
  const std::string global = OIIO::geterror();
  if (msg.empty()) msg = global;
  return msg.empty() ? std::string("unknown OpenImageIO error") : msg;
}

std::string oiio_error(const OIIO::ImageInput* in) {
  std::string msg = in ? in->geterror() : std::string();
  const std::string global = OIIO::geterror();
  if (msg.empty()) msg = global;
  return msg.empty() ? std::string("unknown OpenImageIO error") : msg;
}

// Writes top-down pixels in `format` (an OIIO format name, so the file's content does not
// depend on the destination's extension) to a temporary next to path, then renames it over
// path. Contract 5.
void write_atomically(const std::string& path, const char* format, const char* what, const OIIO::ImageSpec& spec,
                      OIIO::TypeDesc type, const void* pixels) {
  const std::string prefix = std::string("cannot write ") + what + " '" + path + "': ";
  const fs::path dest(path);
  if (dest.filename().empty() || dest.filename() == "." || dest.filename() == "..")
    throw ImageError(path, prefix + "the path does not name a file");

  const fs::path dir = dest.parent_path();
  if (!dir.empty()) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw ImageError(path, prefix + "cannot create folder '" + dir.string() + "': " + ec.message());
  }

  TempFile tmp(temp_path_for(dest));
  try {
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(format);
    if (!out) throw ImageError(path, prefix + oiio_error(static_cast<const OIIO::ImageOutput*>(nullptr)));
    if (!out->open(tmp.path().string(), spec))
      throw ImageError(path, prefix + oiio_error(out.get()));
    if (!out->write_image(type, pixels)) {
      const std::string err = oiio_error(out.get());
      out->close();
      throw ImageError(path, prefix + err);
    }
    if (!out->close()) throw ImageError(path, prefix + oiio_error(out.get()));
  } catch (const ImageError&) {
    throw;
  } catch (const std::exception& e) {
    throw ImageError(path, prefix + e.what());
  }

  // rename(2) replaces an existing file atomically: readers see the old file or the new
  // one, never a mix. It fails (and the temporary is removed) if path is a folder.
  std::error_code ec;
  fs::rename(tmp.path(), dest, ec);
  if (ec)
    throw ImageError(path, prefix + "cannot move '" + tmp.path().string() + "' into place: " + ec.message());
  tmp.commit();
}

}  // namespace

// Float -> unorm8 is penumbra::to_unorm8 (framebuffer.h), the arithmetic ColorTarget::store
// uses, so a float target saved as PNG has the bytes an RGBA8 target would have stored.
std::vector<std::uint8_t> to_rgba8(const ColorTarget& target) {
  if (target.format() == ColorFormat::RGBA8) return target.rgba8();
  const std::size_t n = static_cast<std::size_t>(target.width()) * static_cast<std::size_t>(target.height());
  std::vector<std::uint8_t> out(n * 4);
  switch (target.format()) {
    case ColorFormat::RGBA8:
      break;
    case ColorFormat::RGBA32F: {
      const std::vector<float>& src = target.floats();
      for (std::size_t i = 0; i < n * 4; ++i) out[i] = to_unorm8(src[i]);
      break;
    }
    case ColorFormat::R32F: {
      const std::vector<float>& src = target.floats();
      for (std::size_t i = 0; i < n; ++i) {
        out[i * 4 + 0] = to_unorm8(src[i]);
        out[i * 4 + 1] = 0;
        out[i * 4 + 2] = 0;
        out[i * 4 + 3] = 255;
      }
      break;
    }
  }
  return out;
}

void write_png(const std::string& path, const std::uint8_t* rgba, int width, int height) {
  check_dimensions(path, "PNG", width, height, 4, rgba);
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  const auto h = static_cast<std::size_t>(height);
  // Flip: file row 0 is the top of the picture, buffer row 0 the bottom.
  std::vector<std::uint8_t> upright(row * h);
  for (std::size_t y = 0; y < h; ++y) std::memcpy(&upright[y * row], rgba + (h - 1 - y) * row, row);

  OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::UINT8);
  // Without this OIIO assumes associated alpha and divides colour by alpha on the way out,
  // changing every pixel whose alpha is not 255.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  write_atomically(path, "png", "PNG", spec, OIIO::TypeDesc::UINT8, upright.data());
}

void write_png(const std::string& path, const ColorTarget& target) {
  if (target.width() < 1 || target.height() < 1)
    throw ImageError(path, "cannot write PNG '" + path + "': the colour target is empty");
  const std::vector<std::uint8_t> rgba = to_rgba8(target);
  write_png(path, rgba.data(), target.width(), target.height());
}

void write_exr(const std::string& path, const float* data, int width, int height, int channels) {
  check_dimensions(path, "EXR", width, height, channels, data);
  const std::size_t row = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
  const auto h = static_cast<std::size_t>(height);
  std::vector<float> upright(row * h);
  for (std::size_t y = 0; y < h; ++y)
    std::memcpy(&upright[y * row], data + (h - 1 - y) * row, row * sizeof(float));

  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::FLOAT);
  static const char* const kNames[4][4] = {{"Y"}, {"R", "G"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
  spec.channelnames.clear();
  for (int c = 0; c < channels; ++c) spec.channelnames.emplace_back(kNames[channels - 1][c]);
  spec.alpha_channel = channels == 4 ? 3 : -1;
  spec.attribute("compression", "zip");  // lossless, and fixed so the bytes do not depend on defaults
  write_atomically(path, "openexr", "EXR", spec, OIIO::TypeDesc::FLOAT, upright.data());
}

void write_exr(const std::string& path, const ColorTarget& target) {
  if (target.width() < 1 || target.height() < 1)
    throw ImageError(path, "cannot write EXR '" + path + "': the colour target is empty");
  if (target.format() == ColorFormat::RGBA8) {
    const std::vector<std::uint8_t>& src = target.rgba8();
    std::vector<float> f(src.size());
    for (std::size_t i = 0; i < src.size(); ++i) f[i] = static_cast<float>(src[i]) * (1.0f / 255.0f);
    write_exr(path, f.data(), target.width(), target.height(), 4);
  } else {
    write_exr(path, target.floats().data(), target.width(), target.height(), target.channels());
  }
}

Image read_image(const std::string& path) {
  const std::string prefix = "cannot read image '" + path + "': ";
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw ImageError(path, prefix + "no such file");
  if (fs::is_directory(st)) throw ImageError(path, prefix + "it is a folder");

  // Keep PNG alpha as stored; by default OIIO premultiplies it on read.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  std::unique_ptr<OIIO::ImageInput> in;
  try {
    in = OIIO::ImageInput::open(path, &config);
  } catch (const std::exception& e) {
    throw ImageError(path, prefix + e.what());
  }
  if (!in) throw ImageError(path, prefix + oiio_error(static_cast<const OIIO::ImageInput*>(nullptr)));

  const OIIO::ImageSpec spec = in->spec();
  if (spec.width < 1 || spec.height < 1 || spec.nchannels < 1 || spec.depth > 1) {
    in->close();
    throw ImageError(path, prefix + "unsupported image shape " + std::to_string(spec.width) + "x" +
                               std::to_string(spec.height) + "x" + std::to_string(spec.depth) + " with " +
                               std::to_string(spec.nchannels) + " channels");
  }
  Image img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.nchannels;
  const std::size_t row = static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.channels);
  const auto h = static_cast<std::size_t>(img.height);
  std::vector<float> top_down(row * h);
  bool ok = false;
  try {
    ok = in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, top_down.data());
  } catch (const std::exception& e) {
    throw ImageError(path, prefix + e.what());
  }
  if (!ok) {
    const std::string err = oiio_error(in.get());
    in->close();
    throw ImageError(path, prefix + err);
  }
  in->close();

  img.pixels.resize(row * h);
  for (std::size_t y = 0; y < h; ++y)
    std::memcpy(&img.pixels[y * row], &top_down[(h - 1 - y) * row], row * sizeof(float));
  return img;
}

}  // namespace penumbra
