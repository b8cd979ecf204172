// The table writer: Markdown and CSV from the same rows.
#include "app/table.h"

#include <sstream>
#include <stdexcept>

namespace penumbra::app {

namespace {

std::string md_cell(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  return out;
}

void md_row(std::string& out, const std::vector<std::string>& cells) {
  out += '|';
  for (const std::string& c : cells) {
    out += ' ';
    out += md_cell(c);
    out += " |";
  }
  out += '\n';
}

const char* rule(Align a) {
  switch (a) {
    case Align::Left: return ":---|";
    case Align::Right: return "---:|";
    case Align::Center: return ":---:|";
    case Align::None: break;
  }
  return "---|";
}

}  // namespace

Table::Table(std::vector<std::string> header, std::vector<Align> align) : header_(std::move(header)), align_(std::move(align)) {
  if (header_.empty()) throw std::invalid_argument("Table: a table needs at least one column");
  if (align_.empty()) align_.assign(header_.size(), Align::None);
  if (align_.size() != header_.size())
    throw std::invalid_argument("Table: " + std::to_string(align_.size()) + " alignments for " + std::to_string(header_.size()) +
                                " columns");
}

void Table::add(std::vector<std::string> cells) {
  if (cells.size() != header_.size())
    throw std::invalid_argument("Table: a row of " + std::to_string(cells.size()) + " cells in a table of " +
                                std::to_string(header_.size()) + " columns (first column '" + header_[0] + "')");
  rows_.push_back(std::move(cells));
}

std::string Table::markdown() const {
  std::string out;
  md_row(out, header_);
  out += '|';
  for (Align a : align_) out += rule(a);
  out += '\n';
  for (const auto& r : rows_) md_row(out, r);
  return out;
}

std::string Table::csv() const {
  std::string out = csv_line(header_) + "\n";
  for (const auto& r : rows_) out += csv_line(r) + "\n";
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) out += ',';
    out += csv_field(fields[i]);
  }
  return out;
}

std::string stream_number(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace penumbra::app
