// Golden-image comparison with OpenImageIO's ImageBufAlgo (compare, absdiff, nonzero_region,
// maxchan, color_map), update mode, failure folders and the list of rewritten goldens.
#include "testing/golden.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <system_error>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "pipeline/image_io.h"

namespace penumbra::testkit {

namespace fs = std::filesystem;
namespace IBA = OIIO::ImageBufAlgo;
using OIIO::ImageBuf;
using OIIO::ImageSpec;
using OIIO::ROI;
using OIIO::TypeDesc;

namespace {

struct Dirs {
  std::string golden, output;                   // set_*_dir
  std::string default_golden, default_output;   // the macros a test target compiled in
  std::vector<std::string> updated;
};

Dirs& dirs() {
  static Dirs d;
  return d;
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

bool update_requested() { return env("PENUMBRA_UPDATE_GOLDENS") == "1"; }

bool in_ci() {
  const std::string v = env("CI");
  return !v.empty() && v != "0" && v != "false" && v != "FALSE";
}

// Prints the goldens this process wrote once the tests are done (one process may run many
// golden tests); ctest runs one process per test, so they are also appended to a file.
class UpdatedGoldensListing : public ::testing::Environment {
 public:
  void TearDown() override {
    const auto& u = dirs().updated;
    if (u.empty()) return;
    std::cout << "[  GOLDEN  ] " << u.size() << " golden" << (u.size() == 1 ? "" : "s")
              << " written by this run (review before committing):\n";
    for (const auto& p : u) std::cout << "[  GOLDEN  ]   " << p << "\n";
  }
};
[[maybe_unused]] const bool listing_registered = (::testing::AddGlobalTestEnvironment(new UpdatedGoldensListing), true);

void note_updated(const std::string& path, const char* what) {
  dirs().updated.push_back(path);
  std::cout << "[  GOLDEN  ] " << what << " " << path << "\n";
  std::error_code ec;
  fs::create_directories(output_dir(), ec);
  std::ofstream(fs::path(output_dir()) / "updated_goldens.txt", std::ios::app) << what << " " << path << "\n";
}

std::string fmt(double v) {
  std::ostringstream s;
  if (v == std::floor(v) && std::abs(v) < 1e9) s << static_cast<long long>(v);
  else s << std::setprecision(4) << v;
  return s.str();
}

std::string channels_string(const std::array<double, 4>& c) {
  std::ostringstream s;
  s << "(" << fmt(c[0]) << ", " << fmt(c[1]) << ", " << fmt(c[2]) << ", " << fmt(c[3]) << ")";
  return s.str();
}

// Expands 1..3 channels to RGBA the way viewers show them (grey -> RGB, alpha 1) and drops
// channels past 4.
ImageBuf to_rgba(const ImageBuf& src) {
  const int n = src.nchannels();
  if (n == 4) return src;
  static const int grey[4] = {0, 0, 0, -1}, grey_a[4] = {0, 0, 0, 1}, rgb[4] = {0, 1, 2, -1}, rgba[4] = {0, 1, 2, 3};
  static const float one_alpha[4] = {0, 0, 0, 1};
  const int* order = n == 1 ? grey : n == 2 ? grey_a : n == 3 ? rgb : rgba;
  return IBA::channels(src, 4, OIIO::cspan<int>(order, 4), OIIO::cspan<float>(one_alpha, 4));
}

// RGBA8 rows bottom-up (the framebuffer's order) as an upright image, as the PNG stores it.
ImageBuf from_rgba8(const std::uint8_t* rgba, int w, int h) {
  ImageBuf b(ImageSpec(w, h, 4, TypeDesc::UINT8));
  b.set_pixels(ROI(0, w, 0, h, 0, 1, 0, 4), TypeDesc::UINT8, rgba);
  return IBA::flip(b);
}

// Reads the first subimage; the error names the file.
bool read_image_buf(const std::string& path, ImageBuf& out, std::string& error) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    error = "image '" + path + "' does not exist";
    return false;
  }
  // Alpha as stored: PNG alpha is unassociated (write_png writes it so); without this hint
  // OIIO would multiply colour by alpha on the way in.
  ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  ImageBuf b(path, 0, 0, nullptr, &config);
  if (!b.read(0, 0, true)) {
    error = "cannot read image '" + path + "': " + b.geterror();
    return false;
  }
  if (b.spec().width < 1 || b.spec().height < 1 || b.nchannels() < 1) {
    error = "image '" + path + "' is empty";
    return false;
  }
  out = to_rgba(b);
  return true;
}

// Non-finite values of an image, as "N NaN and M Inf values" or empty.
std::string non_finite(const ImageBuf& b) {
  const OIIO::ImageBufAlgo::PixelStats st = IBA::computePixelStats(b);
  unsigned long long nan = 0, inf = 0;
  for (auto v : st.nancount) nan += v;
  for (auto v : st.infcount) inf += v;
  if (nan == 0 && inf == 0) return {};
  return std::to_string(nan) + " NaN and " + std::to_string(inf) + " Inf channel values";
}

// Writes a temporary file next to `path` and renames it into place (contract 5).
bool write_atomic(ImageBuf b, const std::string& path, std::string& error) {
  b.specmod().attribute("oiio:UnassociatedAlpha", 1);   // write alpha as stored, colour undivided
  static std::atomic<unsigned> counter{0};
  const fs::path p(path);
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  const fs::path tmp = p.parent_path() / (p.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                                          std::to_string(counter++) + p.extension().string());
  if (!b.write(tmp.string(), TypeDesc::UINT8)) {
    error = "cannot write '" + path + "': " + b.geterror();
    fs::remove(tmp, ec);
    return false;
  }
  fs::rename(tmp, p, ec);
  if (ec) {
    error = "cannot move '" + tmp.string() + "' to '" + path + "': " + ec.message();
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

DiffPixel pixel_at(const ImageBuf& e, const ImageBuf& a, int x, int row) {
  DiffPixel p;
  p.x = x;
  p.row = row;
  p.y = e.spec().height - 1 - row;
  float ev[4] = {0, 0, 0, 0}, av[4] = {0, 0, 0, 0};
  e.getpixel(x, row, ev, 4);
  a.getpixel(x, row, av, 4);
  for (int c = 0; c < 4; ++c) {
    p.expected[static_cast<std::size_t>(c)] = std::round(static_cast<double>(ev[c]) * 255.0 * 1e4) / 1e4;
    p.actual[static_cast<std::size_t>(c)] = std::round(static_cast<double>(av[c]) * 255.0 * 1e4) / 1e4;
  }
  return p;
}

std::string pixel_string(const DiffPixel& p) {
  std::ostringstream s;
  s << "(" << p.x << ", " << p.y << ") (GL window coordinates, y up; row " << p.row
    << " from the top of the image): expected " << channels_string(p.expected) << ", actual " << channels_string(p.actual);
  return s.str();
}

// The metrics of two RGBA images of the same size. compare() gives the maximum, its pixel,
// the RMS error and the count of pixels with a channel differing by more than 0 (its failure
// threshold); nonzero_region() of the absolute difference finds the first differing row and,
// within it, the first pixel.
DiffStats measure(const ImageBuf& e, const ImageBuf& a) {
  DiffStats s;
  s.width = e.spec().width;
  s.height = e.spec().height;
  s.total = static_cast<std::int64_t>(s.width) * s.height;
  const IBA::CompareResults r = IBA::compare(e, a, 0.0f, 0.0f);
  // In 8-bit levels, rounded to 1e-4 so that one level is 1 and not 1.0000001.
  auto levels = [](double v) { return std::round(v * 255.0 * 1e4) / 1e4; };
  s.max_channel = levels(r.maxerror);
  s.pixels = static_cast<std::int64_t>(r.nfail);
  s.percent = s.total ? 100.0 * static_cast<double>(s.pixels) / static_cast<double>(s.total) : 0.0;
  s.rmse = levels(r.rms_error);
  if (s.pixels > 0) {
    s.worst = pixel_at(e, a, r.maxx, r.maxy);
    const ImageBuf d = IBA::absdiff(e, a);
    const ROI nz = IBA::nonzero_region(d);
    const ROI row(nz.xbegin, nz.xend, nz.ybegin, nz.ybegin + 1, 0, 1, 0, 4);
    const ROI first = IBA::nonzero_region(d, row);
    s.first = pixel_at(e, a, first.xbegin, first.ybegin);
  }
  return s;
}

// Checks each set metric against its bounds; appends failures and loose-bound notes.
bool within(const Tolerance& tol, const DiffStats& s, std::vector<std::string>& failures,
            std::vector<std::string>& notes) {
  bool ok = true;
  auto check = [&](const std::optional<Bound>& b, const char* what, double observed, double slack) {
    if (!b) return;
    std::ostringstream line;
    if (observed > b->hi) {
      line << what << " " << fmt(observed) << " is above the tolerance " << fmt(b->hi);
      failures.push_back(line.str());
      ok = false;
    } else if (observed < b->lo) {
      line << what << " " << fmt(observed) << " is below the lower bound " << fmt(b->lo)
           << ": the images are closer than this test expects; tighten the tolerance";
      failures.push_back(line.str());
      ok = false;
    } else if (b->hi > tol.loose_factor * observed && b->hi - observed > slack) {
      line << "tolerance on " << what << " (" << fmt(b->hi) << ") is much looser than the observed " << fmt(observed)
           << "; consider tightening it";
      notes.push_back(line.str());
    }
  };
  check(tol.max_channel, "max channel difference", s.max_channel, 1.0);
  check(tol.pixels, "differing pixels", static_cast<double>(s.pixels), 1.0);
  check(tol.percent, "differing pixels (%)", s.percent, 0.01);
  check(tol.rmse, "rmse", s.rmse, 0.1);
  return ok;
}

std::string stats_lines(const DiffStats& s) {
  std::ostringstream m;
  m << "  " << s.pixels << " of " << s.total << " pixels differ (" << fmt(s.percent) << " %), max channel difference "
    << fmt(s.max_channel) << ", rmse " << fmt(s.rmse) << " (8-bit units)\n";
  if (s.first.valid()) m << "  first differing pixel " << pixel_string(s.first) << "\n";
  if (s.worst.valid()) m << "  worst differing pixel " << pixel_string(s.worst) << "\n";
  return m.str();
}

// Writes expected, actual, amplified diff and heat map (when the sizes agree) into `dir`.
void write_failure_images(const ImageBuf* e, const ImageBuf& a, const DiffStats* s, const std::string& dir,
                          GoldenReport& rep, std::ostringstream& m) {
  if (dir.empty()) return;
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  rep.failure_dir = dir;
  m << "  wrote to " << dir << "/:\n";
  auto put = [&](const ImageBuf& b, const char* file, const char* label, const std::string& what) {
    const std::string path = (fs::path(dir) / file).string();
    std::string err;
    if (write_atomic(b, path, err)) {
      rep.files.push_back(path);
      m << "    " << label << path << what << "\n";
    } else {
      m << "    (" << err << ")\n";
    }
  };
  if (e) put(*e, "expected.png", "expected: ", "");
  put(a, "actual.png", "actual:   ", "");
  if (e && s && s->pixels > 0) {
    const double gain = s->max_channel > 0 ? 255.0 / s->max_channel : 1.0;
    const ImageBuf d = IBA::absdiff(*e, a);
    static const int rgb[4] = {0, 1, 2, -1};
    static const float one_alpha[4] = {0, 0, 0, 1};
    const ImageBuf amplified =
        IBA::channels(IBA::mul(d, static_cast<float>(gain)), 4, OIIO::cspan<int>(rgb, 4), OIIO::cspan<float>(one_alpha, 4));
    put(amplified, "diff.png", "diff:     ", " (|expected - actual| per channel x " + fmt(gain) + ")");
    const ImageBuf heat = IBA::color_map(IBA::mul(IBA::maxchan(d), static_cast<float>(gain)), 0, "inferno");
    put(heat, "heatmap.png", "heat map: ", " (largest channel difference x " + fmt(gain) + ", inferno: black = equal)");
  }
}

}  // namespace

const char* to_string(GoldenStatus s) {
  switch (s) {
    case GoldenStatus::Match: return "match";
    case GoldenStatus::WithinTolerance: return "within tolerance";
    case GoldenStatus::Differs: return "differs";
    case GoldenStatus::Missing: return "missing";
    case GoldenStatus::Created: return "created";
    case GoldenStatus::Updated: return "updated";
    case GoldenStatus::Error: return "error";
  }
  return "?";
}

namespace detail {
bool register_default_dirs(const char* golden, const char* output) {
  if (golden) dirs().default_golden = golden;
  if (output) dirs().default_output = output;
  return true;
}
}  // namespace detail

std::string golden_dir() {
  if (!dirs().golden.empty()) return dirs().golden;
  if (const std::string e = env("PENUMBRA_GOLDEN_DIR"); !e.empty()) return e;
  return dirs().default_golden;
}

std::string output_dir() {
  if (!dirs().output.empty()) return dirs().output;
  if (const std::string e = env("PENUMBRA_TEST_OUTPUT_DIR"); !e.empty()) return e;
  if (!dirs().default_output.empty()) return dirs().default_output;
  return (fs::current_path() / "penumbra-test-output").string();
}

void set_golden_dir(const std::string& dir) { dirs().golden = dir; }
void set_output_dir(const std::string& dir) { dirs().output = dir; }

std::string golden_path(const std::string& name) { return (fs::path(golden_dir()) / (name + ".png")).string(); }

std::string output_path(const std::string& file) {
  const fs::path p = fs::path(output_dir()) / file;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);  // a later write reports the real error
  return p.string();
}

std::string failure_dir(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path p(output_dir());
  if (info) p /= std::string(info->test_suite_name()) + "." + info->name();
  return (p / name).string();
}

const std::vector<std::string>& updated_goldens() { return dirs().updated; }

GoldenReport compare_golden(const std::string& name, const ColorTarget& target, const Tolerance& tol,
                            const GoldenOptions& options) {
  if (target.width() < 1 || target.height() < 1) {
    GoldenReport r;
    r.message = "golden '" + name + "': the colour target is empty (" + std::to_string(target.width()) + "x" +
                std::to_string(target.height()) + ")";
    return r;
  }
  return compare_golden(name, to_rgba8(target), target.width(), target.height(), tol, options);
}

GoldenReport compare_golden(const std::string& name, const std::vector<std::uint8_t>& rgba8, int w, int h,
                            const Tolerance& tol, const GoldenOptions& options) {
  GoldenReport rep;
  if (name.empty() || name.front() == '/' || name.find("..") != std::string::npos) {
    rep.message = "golden name '" + name + "' must be a non-empty relative path without '..'";
    return rep;
  }
  if (w < 1 || h < 1 || rgba8.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4) {
    rep.message = "golden '" + name + "': " + std::to_string(rgba8.size()) + " bytes are not a " + std::to_string(w) +
                  "x" + std::to_string(h) + " RGBA8 image";
    return rep;
  }
  const std::string gdir = options.golden_dir.empty() ? golden_dir() : options.golden_dir;
  if (gdir.empty()) {
    rep.message = "golden '" + name +
                  "': no golden folder: set PENUMBRA_GOLDEN_DIR (environment or compile definition) or call "
                  "testkit::set_golden_dir()";
    return rep;
  }
  if (env("PENUMBRA_UPDATE_GOLDEN") == "1" && !update_requested()) {
    rep.message = "PENUMBRA_UPDATE_GOLDEN is not read any more: the update switch is PENUMBRA_UPDATE_GOLDENS=1";
    return rep;
  }
  rep.golden = (fs::path(gdir) / (name + ".png")).string();
  const std::string out = options.output_dir.empty()
                              ? failure_dir(name)
                              : (fs::path(options.output_dir) / name).string();
  const ImageBuf actual = from_rgba8(rgba8.data(), w, h);
  const bool update = update_requested();
  std::ostringstream m;

  auto write_golden = [&](GoldenStatus status, const char* what) {
    try {
      write_png(rep.golden, rgba8.data(), w, h);
    } catch (const ImageError& e) {
      rep.status = GoldenStatus::Error;
      rep.message = std::string("cannot write golden: ") + e.what();
      return;
    }
    rep.status = status;
    note_updated(rep.golden, what);
    rep.notes.push_back(std::string(what) + " golden " + rep.golden + " (review it before committing)");
    rep.message = rep.notes.back();
    std::error_code ec;
    fs::remove_all(out, ec);  // no stale failure folder for a golden that now matches
  };

  std::error_code ec;
  if (!fs::exists(rep.golden, ec)) {
    if (update || !in_ci()) {
      write_golden(GoldenStatus::Created, "created");
      return rep;
    }
    rep.status = GoldenStatus::Missing;
    m << "golden image " << rep.golden << " does not exist (CI is set, so it is not created).\n";
    write_failure_images(nullptr, actual, nullptr, out, rep, m);
    m << "  Review the actual image, then run the test with PENUMBRA_UPDATE_GOLDENS=1 (or outside CI) to create it.";
    rep.message = m.str();
    return rep;
  }

  ImageBuf expected;
  std::string err;
  if (!read_image_buf(rep.golden, expected, err)) {
    if (update) {
      write_golden(GoldenStatus::Updated, "rewrote unreadable");
      return rep;
    }
    rep.status = GoldenStatus::Error;
    m << "golden " << err << "\n";
    write_failure_images(nullptr, actual, nullptr, out, rep, m);
    m << "  Fix it, or rewrite it with PENUMBRA_UPDATE_GOLDENS=1.";
    rep.message = m.str();
    return rep;
  }
  // 8-bit like the actual image: a 16-bit or float golden is compared as it would be shown.
  if (expected.spec().format != TypeDesc::UINT8) {
    ImageBuf e8;
    e8.copy(expected, TypeDesc::UINT8);
    expected = e8;
  }

  if (expected.spec().width != w || expected.spec().height != h) {
    if (update) {
      write_golden(GoldenStatus::Updated, "updated");
      return rep;
    }
    rep.status = GoldenStatus::Differs;
    m << "image differs from golden " << rep.golden << "\n  size: actual " << w << "x" << h << ", golden "
      << expected.spec().width << "x" << expected.spec().height << "\n";
    write_failure_images(&expected, actual, nullptr, out, rep, m);
    m << "  If the change is intended, rerun with PENUMBRA_UPDATE_GOLDENS=1 and review the new golden.";
    rep.message = m.str();
    return rep;
  }

  const DiffStats s = measure(expected, actual);
  rep.stats = s;
  if (s.pixels == 0) {
    rep.status = GoldenStatus::Match;
    if (!tol.exact()) rep.notes.push_back("golden " + rep.golden + " matches byte for byte; the tolerance is unused");
    fs::remove_all(out, ec);
    return rep;
  }
  std::vector<std::string> failures;
  if (!tol.exact() && within(tol, s, failures, rep.notes)) {
    rep.status = GoldenStatus::WithinTolerance;
    fs::remove_all(out, ec);
    return rep;
  }
  if (update) {
    write_golden(GoldenStatus::Updated, "updated");
    return rep;
  }
  rep.status = GoldenStatus::Differs;
  m << "image differs from golden " << rep.golden << (tol.exact() ? " (exact comparison)" : "") << "\n" << stats_lines(s);
  for (const auto& f : failures) m << "  " << f << "\n";
  write_failure_images(&expected, actual, &s, out, rep, m);
  m << "  If the change is intended, rerun with PENUMBRA_UPDATE_GOLDENS=1 and review the new golden.";
  rep.message = m.str();
  std::ofstream(fs::path(out) / "report.txt") << rep.message << "\n";
  return rep;
}

::testing::AssertionResult matches_golden(const std::string& name, const ColorTarget& target, const Tolerance& tol,
                                          const GoldenOptions& options) {
  const GoldenReport r = compare_golden(name, target, tol, options);
  for (const auto& n : r.notes) std::cout << "[   NOTE   ] " << n << "\n";
  if (r.passed()) return ::testing::AssertionSuccess() << r.golden << ": " << to_string(r.status);
  return ::testing::AssertionFailure() << r.message;
}

GoldenReport compare_image_files(const std::string& expected_path, const std::string& actual_path,
                                 const Tolerance& tol, const std::string& out) {
  GoldenReport rep;
  rep.golden = expected_path;
  ImageBuf e, a;
  std::string err;
  if (!read_image_buf(expected_path, e, err) || !read_image_buf(actual_path, a, err)) {
    rep.message = err;
    return rep;
  }
  for (const auto* p : {&expected_path, &actual_path}) {
    const std::string nf = non_finite(p == &expected_path ? e : a);
    if (!nf.empty()) {
      rep.message = "image '" + *p + "' holds " + nf + ": images with NaN or Inf cannot be compared";
      return rep;
    }
  }
  std::ostringstream m;
  if (e.spec().width != a.spec().width || e.spec().height != a.spec().height) {
    rep.status = GoldenStatus::Differs;
    m << "image '" << actual_path << "' (" << a.spec().width << "x" << a.spec().height << ") and '" << expected_path
      << "' (" << e.spec().width << "x" << e.spec().height << ") differ in size\n";
    write_failure_images(&e, a, nullptr, out, rep, m);
    rep.message = m.str();
    return rep;
  }
  const DiffStats s = measure(e, a);
  rep.stats = s;
  std::vector<std::string> failures;
  if (s.pixels == 0) {
    rep.status = GoldenStatus::Match;
    return rep;
  }
  if (!tol.exact() && within(tol, s, failures, rep.notes)) {
    rep.status = GoldenStatus::WithinTolerance;
    return rep;
  }
  rep.status = GoldenStatus::Differs;
  m << "image '" << actual_path << "' differs from '" << expected_path << "'\n" << stats_lines(s);
  for (const auto& f : failures) m << "  " << f << "\n";
  write_failure_images(&e, a, &s, out, rep, m);
  rep.message = m.str();
  return rep;
}

}  // namespace penumbra::testkit
