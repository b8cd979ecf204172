// One table, two renderings: rows of text cells written as a GitHub Markdown table or as CSV
// (RFC 4180 quoting), so a report's Markdown and CSV cannot drift apart and no caller joins
// cells by hand. Cells are text: the caller formats each number as its report wants it.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace penumbra::app {

enum class Align { None, Left, Right, Center };

class Table {
 public:
  // The column names; `align` is empty (every column Align::None) or one entry per column.
  explicit Table(std::vector<std::string> header, std::vector<Align> align = {});

  // Appends a row; throws std::invalid_argument unless it has one cell per column.
  void add(std::vector<std::string> cells);

  std::size_t columns() const { return header_.size(); }
  std::size_t size() const { return rows_.size(); }
  bool empty() const { return rows_.empty(); }

  // "| a | b |\n|---|---|\n| 1 | 2 |\n": every cell as " text |", '|' in a cell escaped as "\|",
  // a line break as a space (a Markdown row is one line).
  std::string markdown() const;
  // The header line and one line per row, each ending in "\n".
  std::string csv() const;

 private:
  std::vector<std::string> header_;
  std::vector<Align> align_;
  std::vector<std::vector<std::string>> rows_;
};

// A CSV field: as given, or in double quotes (inner quotes doubled) when it holds a comma, a
// quote or a line break.
std::string csv_field(const std::string& s);
// Fields joined by commas, without a line end.
std::string csv_line(const std::vector<std::string>& fields);
// A number as `std::ostream << v` writes it (6 significant digits), the CSVs' spelling.
std::string stream_number(double v);

}  // namespace penumbra::app
