#include "formats/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace polydem {

void appendCsvCell(std::string& out, const ColumnValue& value, ColumnType type, CsvStyle style) {
  char cell[64];
  const auto number = [&](double x) {
    if (style.emptyUnlessFinite && !std::isfinite(x)) return;
    std::snprintf(cell, sizeof(cell), "%.*g", style.digits, x);
    out += cell;
  };
  switch (type) {
    case ColumnType::Float64:
      number(std::get<double>(value));
      break;
    case ColumnType::Vector:
      number(std::get<Vec2>(value).x);
      out += ',';
      number(std::get<Vec2>(value).y);
      break;
    case ColumnType::Text: {
      // Quoted where it holds a comma, a quote or a line end (RFC 4180).
      const std::string& text = std::get<std::string>(value);
      if (text.find_first_of(",\"\n") == std::string::npos) {
        out += text;
        break;
      }
      out += '"';
      for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
      out += '"';
      break;
    }
    case ColumnType::Int64:
    case ColumnType::Int32:
    case ColumnType::UInt32:
      std::snprintf(cell, sizeof(cell), "%lld", static_cast<long long>(std::get<std::int64_t>(value)));
      out += cell;
      break;
  }
}

namespace {

std::vector<std::string> splitCommas(std::string_view line) {
  std::vector<std::string> cells;
  for (std::size_t begin = 0;;) {
    const std::size_t comma = line.find(',', begin);
    cells.emplace_back(
        line.substr(begin, comma == std::string_view::npos ? std::string_view::npos : comma - begin));
    if (comma == std::string_view::npos) return cells;
    begin = comma + 1;
  }
}

}  // namespace

CsvTable CsvTable::parse(std::string_view text) {
  CsvTable table;
  bool header = true;
  for (std::size_t begin = 0; begin < text.size();) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (header) {
      table.names_ = splitCommas(line);
      header = false;
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> cells = splitCommas(line);
    if (cells.size() == table.names_.size()) table.rows_.push_back(std::move(cells));
  }
  return table;
}

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str());
}

std::optional<std::size_t> CsvTable::column(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - names_.begin());
}

std::string_view CsvTable::cell(std::size_t row, std::string_view name) const {
  const std::optional<std::size_t> c = column(name);
  if (!c || row >= rows_.size()) return {};
  return rows_[row][*c];
}

double CsvTable::number(std::size_t row, std::string_view name) const {
  const std::string_view text = cell(row, name);
  double value = std::numeric_limits<double>::quiet_NaN();
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size())
    return std::numeric_limits<double>::quiet_NaN();
  return value;
}

std::vector<double> CsvTable::numbers(std::string_view name) const {
  std::vector<double> values;
  values.reserve(rows_.size());
  for (std::size_t r = 0; r < rows_.size(); ++r) values.push_back(number(r, name));
  return values;
}

}  // namespace polydem
