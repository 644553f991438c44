// A CSV file read back by column name: the tables polydem writes (boxes.csv, the fields
// of the steps) are read by the figures and the analysis through their headers, so that
// a column added, removed or moved breaks no reader.
// Rejected: reading cells by position (row[6]): a new column silently shifts every
// reader after it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

class CsvTable {
 public:
  /// The header's column names and the rows after it that have as many cells (a row cut
  /// short by a killed run, or an empty line, is left out).
  static CsvTable parse(std::string_view text);
  /// The same from a file; a missing or unreadable file gives an empty table.
  static CsvTable read(const std::filesystem::path& path);

  const std::vector<std::string>& names() const { return names_; }
  std::size_t rowCount() const { return rows_.size(); }
  bool empty() const { return rows_.empty(); }
  /// The index of column `name`; nullopt when the header has none.
  std::optional<std::size_t> column(std::string_view name) const;
  bool has(std::string_view name) const { return column(name).has_value(); }
  /// The cell of row `row` in column `name`: "" when the column is missing.
  std::string_view cell(std::size_t row, std::string_view name) const;
  /// That cell as a number: NaN when the column is missing, the cell is empty or is not
  /// a number as a whole.
  double number(std::size_t row, std::string_view name) const;
  /// Every row's number in column `name` (NaN likewise).
  std::vector<double> numbers(std::string_view name) const;

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace polydem
