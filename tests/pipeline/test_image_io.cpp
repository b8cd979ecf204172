// Tests for pipeline/image_io.h: PNG and EXR round trips, row orientation, float to 8-bit
// conversion, atomic writes (no temporary and no partial file left on failure) and read errors.
#include "pipeline/image_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "testing/golden.h"

namespace penumbra {
namespace {

namespace fs = std::filesystem;

// A fresh folder for the running test under the test output folder.
fs::path test_dir() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testkit::output_path("image_io")) / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> temp_files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path().string());
  return out;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

std::uint8_t hash8(std::uint32_t i) {
  i ^= i >> 16;
  i *= 0x7feb352dU;
  i ^= i >> 15;
  i *= 0x846ca68bU;
  i ^= i >> 16;
  return static_cast<std::uint8_t>(i & 0xFF);
}

std::uint8_t to_byte(float v) { return static_cast<std::uint8_t>(std::lround(v * 255.0f)); }

// ---- A minimal PNG encoder (stored deflate blocks), independent of OpenImageIO, so the
// reader's row orientation is checked against a file whose layout the test controls.

std::uint32_t crc32(const std::uint8_t* d, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= d[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320U & (0U - (c & 1U)));
  }
  return c ^ 0xFFFFFFFFU;
}

void put_be32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>(x >> s));
}

void put_chunk(std::vector<std::uint8_t>& png, const char* type, const std::vector<std::uint8_t>& data) {
  put_be32(png, static_cast<std::uint32_t>(data.size()));
  std::vector<std::uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png.insert(png.end(), body.begin(), body.end());
  put_be32(png, crc32(body.data(), body.size()));
}

// rows_top_down: height rows of width*4 bytes, the first row is the top of the picture.
// Buffers are sized up front and filled by index (GCC 12 misreads push_back after insert
// as an overflow at -O3).
std::vector<std::uint8_t> encode_png(int width, int height, const std::vector<std::uint8_t>& rows_top_down) {
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  const auto h = static_cast<std::size_t>(height);
  std::vector<std::uint8_t> raw((row + 1) * h, 0);  // each row: filter byte 0 (none), pixels
  for (std::size_t y = 0; y < h; ++y)
    std::copy_n(rows_top_down.begin() + static_cast<std::ptrdiff_t>(y * row), row,
                raw.begin() + static_cast<std::ptrdiff_t>(y * (row + 1) + 1));

  // zlib stream of stored (uncompressed) deflate blocks of at most 65535 bytes.
  const std::size_t blocks = std::max<std::size_t>(1, (raw.size() + 65534) / 65535);
  std::vector<std::uint8_t> z(2 + blocks * 5 + raw.size() + 4);
  std::size_t o = 0;
  z[o++] = 0x78;
  z[o++] = 0x01;
  for (std::size_t b = 0, pos = 0; b < blocks; ++b) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    z[o++] = b + 1 == blocks ? 1 : 0;
    z[o++] = static_cast<std::uint8_t>(n & 0xFF);
    z[o++] = static_cast<std::uint8_t>(n >> 8);
    z[o++] = static_cast<std::uint8_t>(~n & 0xFF);
    z[o++] = static_cast<std::uint8_t>((~n >> 8) & 0xFF);
    std::copy_n(raw.begin() + static_cast<std::ptrdiff_t>(pos), n, z.begin() + static_cast<std::ptrdiff_t>(o));
    o += n;
    pos += n;
  }
  std::uint32_t a = 1, b = 0;
  for (std::uint8_t c : raw) {
    a = (a + c) % 65521U;
    b = (b + a) % 65521U;
  }
  const std::uint32_t adler = (b << 16) | a;
  for (int sh = 24; sh >= 0; sh -= 8) z[o++] = static_cast<std::uint8_t>(adler >> sh);

  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<std::uint8_t> ihdr;
  put_be32(ihdr, static_cast<std::uint32_t>(width));
  put_be32(ihdr, static_cast<std::uint32_t>(height));
  for (std::uint8_t v : std::initializer_list<std::uint8_t>{8, 6, 0, 0, 0}) ihdr.push_back(v);  // 8-bit RGBA, deflate, no interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", z);
  put_chunk(png, "IEND", {});
  return png;
}

void write_file(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  write_bytes(p, std::string(bytes.begin(), bytes.end()));
}

// ---- Reading ------------------------------------------------------------------------------

TEST(ReadImage, ReturnsRowsBottomUp) {
  const fs::path dir = test_dir();
  // Top row red, middle green, bottom blue; alpha differs per row.
  const std::vector<std::uint8_t> top_down = {
      255, 0, 0, 255, 255, 0, 0, 255,  //
      0, 255, 0, 128, 0, 255, 0, 128,  //
      0, 0, 255, 10,  0, 0, 255, 10,
  };
  write_file(dir / "rows.png", encode_png(2, 3, top_down));
  const Image img = read_image((dir / "rows.png").string());
  ASSERT_EQ(img.width, 2);
  ASSERT_EQ(img.height, 3);
  ASSERT_EQ(img.channels, 4);
  ASSERT_EQ(img.pixels.size(), 24u);
  // Row 0 is the bottom (blue), row 2 the top (red). Alpha is not premultiplied.
  EXPECT_EQ(to_byte(img.pixels[2]), 255);
  EXPECT_EQ(to_byte(img.pixels[0]), 0);
  EXPECT_EQ(to_byte(img.pixels[3]), 10);
  EXPECT_EQ(to_byte(img.pixels[8 + 1]), 255);
  EXPECT_EQ(to_byte(img.pixels[8 + 3]), 128);
  EXPECT_EQ(to_byte(img.pixels[16 + 0]), 255);
  EXPECT_EQ(to_byte(img.pixels[16 + 2]), 0);
}

TEST(ReadImage, MissingFileThrowsNamingThePath) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "does_not_exist.png").string();
  try {
    (void)read_image(path);
    FAIL() << "expected ImageError";
  } catch (const ImageError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_EQ(e.path(), path);
  }
  EXPECT_THROW((void)read_image(dir.string()), ImageError);  // a folder
}

TEST(ReadImage, CorruptFilesThrowNamingThePath) {
  const fs::path dir = test_dir();
  std::vector<std::uint8_t> pixels(16 * 16 * 4);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = hash8(static_cast<std::uint32_t>(i));
  const std::vector<std::uint8_t> good = encode_png(16, 16, pixels);
  write_file(dir / "good.png", good);
  ASSERT_NO_THROW((void)read_image((dir / "good.png").string()));

  const std::vector<std::uint8_t> truncated(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2));
  write_file(dir / "truncated.png", truncated);
  write_bytes(dir / "garbage.png", "this is not an image at all, just text");
  write_bytes(dir / "empty.exr", "");
  write_bytes(dir / "garbage.exr", std::string("\x76\x2f\x31\x01") + " not really an OpenEXR file");
  std::vector<float> floats(32 * 32 * 4);
  for (std::size_t i = 0; i < floats.size(); ++i) floats[i] = static_cast<float>(hash8(static_cast<std::uint32_t>(i)));
  write_exr((dir / "truncated.exr").string(), floats.data(), 32, 32, 4);
  fs::resize_file(dir / "truncated.exr", fs::file_size(dir / "truncated.exr") * 2 / 3);
  for (const char* name : {"truncated.png", "garbage.png", "empty.exr", "garbage.exr", "truncated.exr"}) {
    const std::string path = (dir / name).string();
    try {
      (void)read_image(path);
      ADD_FAILURE() << "expected ImageError for " << name;
    } catch (const ImageError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

// ---- PNG ----------------------------------------------------------------------------------

TEST(WritePng, Rgba8RoundTripIsExactIncludingAlpha) {
  const fs::path dir = test_dir();
  ColorTarget t(ColorFormat::RGBA8, 7, 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) {
      const auto i = static_cast<std::uint32_t>(4 * (y * 7 + x));
      t.store(x, y, glm::vec4(hash8(i), hash8(i + 1), hash8(i + 2), hash8(i + 3)) / 255.0f);
    }
  t.store(0, 0, glm::vec4(0.8f, 0.4f, 0.2f, 0.0f));  // colour under zero alpha survives
  const std::string path = (dir / "rt.png").string();
  write_png(path, t);
  const Image img = read_image(path);
  ASSERT_EQ(img.width, 7);
  ASSERT_EQ(img.height, 5);
  ASSERT_EQ(img.channels, 4);
  const std::vector<std::uint8_t>& bytes = t.rgba8();
  for (std::size_t i = 0; i < bytes.size(); ++i) ASSERT_EQ(to_byte(img.pixels[i]), bytes[i]) << i;
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(WritePng, FileIsUprightTopRowIsHighestY) {
  // Round trip alone cannot see a flip that write and read both make; compare the written
  // file with a hand-made upright PNG instead, both decoded the same way.
  const fs::path dir = test_dir();
  ColorTarget t(ColorFormat::RGBA8, 2, 3);
  for (int x = 0; x < 2; ++x) {
    t.store(x, 0, glm::vec4(0, 0, 1, 1));  // bottom: blue
    t.store(x, 1, glm::vec4(0, 1, 0, 1));
    t.store(x, 2, glm::vec4(1, 0, 0, 1));  // top: red
  }
  write_png((dir / "ours.png").string(), t);
  const std::vector<std::uint8_t> upright = {
      255, 0, 0, 255, 255, 0, 0, 255,  //
      0, 255, 0, 255, 0, 255, 0, 255,  //
      0, 0, 255, 255, 0, 0, 255, 255,
  };
  write_file(dir / "reference.png", encode_png(2, 3, upright));
  EXPECT_EQ(read_image((dir / "ours.png").string()).pixels, read_image((dir / "reference.png").string()).pixels);
}

TEST(WritePng, FloatTargetsAreClampedAndRounded) {
  ColorTarget f(ColorFormat::RGBA32F, 2, 1);
  f.store(0, 0, glm::vec4(0.5f, 1.2f, -1.0f, 0.2f));
  f.store(1, 0, glm::vec4(0.002f, 3.0f / 510.0f - 1e-6f, 0.999f, 1.0f));
  // round(clamp(v) * 255): 127.5 -> 128, 255, 0, 51; 0.51 -> 1, 1.4997 -> 1, 254.7 -> 255, 255.
  const std::vector<std::uint8_t> expected = {128, 255, 0, 51, 1, 1, 255, 255};
  EXPECT_EQ(to_rgba8(f), expected);
  ColorTarget r(ColorFormat::R32F, 2, 1);
  r.store(0, 0, glm::vec4(0.6f));
  r.store(1, 0, glm::vec4(7.0f));
  const std::vector<std::uint8_t> expected_r = {153, 0, 0, 255, 255, 0, 0, 255};
  EXPECT_EQ(to_rgba8(r), expected_r);

  const fs::path dir = test_dir();
  write_png((dir / "f.png").string(), f);
  const Image img = read_image((dir / "f.png").string());
  ASSERT_EQ(img.pixels.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(to_byte(img.pixels[i]), expected[i]) << i;
}

TEST(WritePng, RawBufferOverloadAndParentFolders) {
  const fs::path dir = test_dir();
  std::vector<std::uint8_t> rgba(3 * 2 * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = static_cast<std::uint8_t>(i * 10);
  const std::string path = (dir / "a" / "b" / "c" / "raw.png").string();
  write_png(path, rgba.data(), 3, 2);
  const Image img = read_image(path);
  ASSERT_EQ(img.width, 3);
  ASSERT_EQ(img.height, 2);
  for (std::size_t i = 0; i < rgba.size(); ++i) EXPECT_EQ(to_byte(img.pixels[i]), rgba[i]) << i;
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(WritePng, OverwritesAnExistingFile) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "x.png").string();
  std::vector<std::uint8_t> a(4, 10), b(4, 200);
  write_png(path, a.data(), 1, 1);
  write_png(path, b.data(), 1, 1);
  EXPECT_EQ(to_byte(read_image(path).pixels[0]), 200);
  EXPECT_TRUE(temp_files_in(dir).empty());
}

// ---- EXR ----------------------------------------------------------------------------------

TEST(WriteExr, FloatTargetsRoundTripExactly) {
  const fs::path dir = test_dir();
  ColorTarget t(ColorFormat::RGBA32F, 4, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x)
      t.store(x, y, glm::vec4(static_cast<float>(x) * 0.1f - 0.15f, static_cast<float>(y) * 1e3f, 1e-7f * static_cast<float>(x + 1),
                              static_cast<float>(x + 4 * y)));
  const std::string path = (dir / "rgba.exr").string();
  write_exr(path, t);
  const Image img = read_image(path);
  ASSERT_EQ(img.width, 4);
  ASSERT_EQ(img.height, 3);
  ASSERT_EQ(img.channels, 4);
  EXPECT_EQ(img.pixels, t.floats());  // bit-exact, rows bottom-up

  ColorTarget r(ColorFormat::R32F, 3, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) r.store(x, y, glm::vec4(static_cast<float>(x) - 10.5f * static_cast<float>(y)));
  write_exr((dir / "r.exr").string(), r);
  const Image ri = read_image((dir / "r.exr").string());
  EXPECT_EQ(ri.channels, 1);
  EXPECT_EQ(ri.pixels, r.floats());
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(WriteExr, Rgba8TargetsBecomeUnormFloats) {
  const fs::path dir = test_dir();
  ColorTarget t(ColorFormat::RGBA8, 1, 2);
  t.store(0, 0, glm::vec4(1.0f, 0.0f, 128.0f / 255.0f, 1.0f));
  t.store(0, 1, glm::vec4(0.0f, 1.0f, 0.0f, 0.5f));
  write_exr((dir / "u.exr").string(), t);
  const Image img = read_image((dir / "u.exr").string());
  ASSERT_EQ(img.channels, 4);
  for (int y = 0; y < 2; ++y)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(img.pixels[static_cast<std::size_t>(y * 4 + c)], t.load(0, y)[c]) << y << " " << c;
}

TEST(WriteExr, RawBufferKeepsRowOrderAndChannelCount) {
  const fs::path dir = test_dir();
  for (int channels = 1; channels <= 4; ++channels) {
    const int w = 3, h = 2;
    std::vector<float> data(static_cast<std::size_t>(w * h * channels));
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<float>(i) * 0.25f - 1.0f;
    std::string name = "c";
    name += std::to_string(channels);
    name += ".exr";
    const std::string path = (dir / name).string();
    write_exr(path, data.data(), w, h, channels);
    const Image img = read_image(path);
    EXPECT_EQ(img.channels, channels);
    EXPECT_EQ(img.pixels, data) << channels;
  }
}

TEST(WriteExr, BadShapesThrowNamingThePath) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "bad.exr").string();
  const float one[8] = {};
  for (auto [w, h, c] : {std::array<int, 3>{1, 1, 5}, std::array<int, 3>{0, 1, 1}, std::array<int, 3>{1, -2, 4},
                         std::array<int, 3>{1, 1, 0}}) {
    try {
      write_exr(path, one, w, h, c);
      ADD_FAILURE() << "expected ImageError";
    } catch (const ImageError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(write_exr(path, nullptr, 1, 1, 1), ImageError);
  EXPECT_THROW(write_png(path, ColorTarget{}), ImageError);
  EXPECT_FALSE(fs::exists(path));
}

// ---- Atomic writes ------------------------------------------------------------------------

TEST(AtomicWrite, ParentIsAFileThrowsAndLeavesNothing) {
  const fs::path dir = test_dir();
  write_bytes(dir / "blocker", "a file where a folder should be");
  const std::string path = (dir / "blocker" / "sub" / "x.png").string();
  std::vector<std::uint8_t> px(4, 1);
  try {
    write_png(path, px.data(), 1, 1);
    FAIL() << "expected ImageError";
  } catch (const ImageError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_bytes(dir / "blocker"), "a file where a folder should be");
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(AtomicWrite, DestinationFolderIsUntouchedAndTheTemporaryRemoved) {
  // The temporary is written completely, then the rename onto a (non-empty) folder fails.
  const fs::path dir = test_dir();
  const fs::path dest = dir / "taken.exr";
  fs::create_directories(dest);
  write_bytes(dest / "keep.txt", "keep me");
  const float px[4] = {1, 2, 3, 4};
  try {
    write_exr(dest.string(), px, 1, 1, 4);
    FAIL() << "expected ImageError";
  } catch (const ImageError& e) {
    EXPECT_NE(std::string(e.what()).find(dest.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(dest));
  EXPECT_EQ(read_bytes(dest / "keep.txt"), "keep me");
  EXPECT_TRUE(temp_files_in(dir).empty()) << temp_files_in(dir).front();
}

TEST(AtomicWrite, FailureInsideTheEncoderLeavesTheOldFileAndNoTemporary) {
  // libpng refuses widths over 1,000,000 (PNG_USER_WIDTH_MAX) after OpenImageIO has created
  // the temporary file: the error path runs with a half-made file on disk.
  const fs::path dir = test_dir();
  const std::string path = (dir / "existing.png").string();
  std::vector<std::uint8_t> old(4 * 4, 77);
  write_png(path, old.data(), 2, 2);
  const std::string before = read_bytes(path);
  const int too_wide = 1000001;
  std::vector<std::uint8_t> wide(static_cast<std::size_t>(too_wide) * 4, 5);
  try {
    write_png(path, wide.data(), too_wide, 1);
    FAIL() << "expected ImageError";
  } catch (const ImageError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("IHDR"), std::string::npos) << "the OpenImageIO/libpng error is passed on: " << msg;
  }
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_TRUE(temp_files_in(dir).empty());
  // A failed write of a new file leaves no destination at all.
  const std::string fresh = (dir / "fresh.png").string();
  EXPECT_THROW(write_png(fresh, wide.data(), too_wide, 1), ImageError);
  EXPECT_FALSE(fs::exists(fresh));
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(AtomicWrite, BadArgumentsLeaveAnExistingFileUntouched) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "existing.exr").string();
  const float v[4] = {0.5f, 0.25f, 0.125f, 1.0f};
  write_exr(path, v, 1, 1, 4);
  const std::string before = read_bytes(path);
  EXPECT_THROW(write_exr(path, v, 1, 1, 7), ImageError);
  EXPECT_THROW(write_exr(path, v, 0, 1, 4), ImageError);
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_TRUE(temp_files_in(dir).empty());
}

// The temporary cannot be created (the path the encoder opens fails), for root too: a
// destination name of 250 bytes is valid, its temporary ("<stem>.tmp<pid>-<n>.png") is over
// NAME_MAX (255). This replaces a read-only-folder test that root (CI) skipped.
TEST(AtomicWrite, TemporaryThatCannotBeCreatedThrowsAndKeepsTheOldFile) {
  const fs::path dir = test_dir();
  const fs::path dest = dir / (std::string(246, 'x') + ".png");
  ASSERT_EQ(dest.filename().string().size(), 250u);
  // The old file is written directly: write_png cannot make a file of this name either.
  write_bytes(dest, "the old file");
  std::vector<std::uint8_t> px(4 * 4, 1);
  try {
    write_png(dest.string(), px.data(), 2, 2);
    FAIL() << "expected ImageError";
  } catch (const ImageError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot write PNG '" + dest.string() + "': ", 0), 0u) << e.what();
  }
  EXPECT_EQ(read_bytes(dest), "the old file");
  EXPECT_TRUE(temp_files_in(dir).empty());
  // The same for a new file: nothing at all is left.
  const fs::path fresh = dir / (std::string(246, 'y') + ".png");
  EXPECT_THROW(write_png(fresh.string(), px.data(), 2, 2), ImageError);
  EXPECT_FALSE(fs::exists(fresh));
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(AtomicWrite, PathThatNamesNoFileThrows) {
  const fs::path dir = test_dir();
  std::vector<std::uint8_t> px(4, 1);
  EXPECT_THROW(write_png((dir / "").string(), px.data(), 1, 1), ImageError);
  EXPECT_TRUE(temp_files_in(dir).empty());
}

}  // namespace
}  // namespace penumbra
