// Shared pieces of the penumbra command line: option parsing helpers and error reporting.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace penumbra::app {

struct Resolution {
  int width = 640, height = 480;
};

// Parses "WxH" (e.g. 640x480); throws CLI::ValidationError naming the bad value.
Resolution parse_resolution(const std::string& s);

// A CLI11 validator for --res.
CLI::Validator resolution_validator();

// Parses "WxH" with positive finite decimal W and H (e.g. 1.5x0.5), for --light-size; throws
// CLI::ValidationError naming the bad value.
struct SizeWH {
  float width = 0.0f, height = 0.0f;
};
SizeWH parse_size(const std::string& s, const std::string& option);

// Writes a text file atomically: a temporary beside it, renamed into place when complete (no
// half-written report on a full disk); creates the folder; throws std::runtime_error naming the
// path, and leaves the old file and no temporary.
void write_text(const std::string& path, const std::string& text);

// printf-style formatting of one number ("%.2f", "%g wedges"), for the reports' tables.
std::string fmt(const char* format, double v);

// The 1, 5 and 15 minute load averages of /proc/loadavg ("unknown" where there is none), for
// the bench reports (read the ratios, not the absolute times, when the machine is loaded).
std::string load_average();

}  // namespace penumbra::app
