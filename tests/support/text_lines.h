// Reading the bench's text outputs in tests: a file's lines, and a line's fields (CSV).
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace penumbra::testing_support {

// The fields of `s` between `sep`s; a trailing separator gives a last, empty field.
inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

// The lines of the file at `path` (none when it cannot be read).
inline std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}

}  // namespace penumbra::testing_support
