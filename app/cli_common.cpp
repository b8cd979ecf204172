// Option parsing helpers for the penumbra command line.
#include "app/cli_common.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace penumbra::app {

Resolution parse_resolution(const std::string& s) {
  const auto x = s.find_first_of("xX");
  auto bad = [&] { return CLI::ValidationError("--res", "expected WxH with W and H in 1..16384, got '" + s + "'"); };
  if (x == std::string::npos || x == 0 || x + 1 >= s.size()) throw bad();
  Resolution r;
  const char* b = s.data();
  auto [p1, e1] = std::from_chars(b, b + x, r.width);
  auto [p2, e2] = std::from_chars(b + x + 1, b + s.size(), r.height);
  if (e1 != std::errc() || e2 != std::errc() || p1 != b + x || p2 != b + s.size()) throw bad();
  if (r.width < 1 || r.height < 1 || r.width > 16384 || r.height > 16384) throw bad();
  return r;
}

CLI::Validator resolution_validator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        try {
          parse_resolution(s);
        } catch (const CLI::ValidationError& e) {
          return "expected WxH with W and H in 1..16384";
        }
        return {};
      },
      "WxH");
}

SizeWH parse_size(const std::string& s, const std::string& option) {
  auto bad = [&] { return CLI::ValidationError(option, "expected WxH with positive numbers W and H, got '" + s + "'"); };
  const auto x = s.find_first_of("xX");
  if (x == std::string::npos || x == 0 || x + 1 >= s.size()) throw bad();
  SizeWH r;
  const char* b = s.data();
  auto [p1, e1] = std::from_chars(b, b + x, r.width);
  auto [p2, e2] = std::from_chars(b + x + 1, b + s.size(), r.height);
  if (e1 != std::errc() || e2 != std::errc() || p1 != b + x || p2 != b + s.size()) throw bad();
  if (!(std::isfinite(r.width) && std::isfinite(r.height) && r.width > 0.0f && r.height > 0.0f)) throw bad();
  return r;
}

void write_text(const std::string& path, const std::string& text) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) {
    // Named like the image writer's error (design contract 5: the message names the file).
    std::error_code ec;
    std::filesystem::create_directories(p.parent_path(), ec);
    if (ec)
      throw std::runtime_error("cannot write '" + path + "': cannot create folder '" + p.parent_path().string() + "': " +
                               ec.message());
  }
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.close();
    if (!f) {
      const int err = errno;   // before remove() can change it
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write '" + path + "': " + std::strerror(err));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot move '" + tmp + "' to '" + path + "': " + ec.message());
  }
}

std::string load_average() {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return "unknown";
  return a + " " + b + " " + c;
}

std::string fmt(const char* format, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace penumbra::app
