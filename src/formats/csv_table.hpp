// CSV tables: rows written from a column table (formats/column_table.hpp), and a reader
// that gives a file's cells by column name.
//
// Writing: the header is the table's names in order (a Vector column as its two
// components), a row its cells in the same order without a newline, numbers as
// %.<digits>g (CsvStyle) and integers in full. Reading: the tables polydem writes
// (pullout.csv, boxes.csv, the fields of the steps) are read by the figures, the
// analysis and the HDF5 export through their headers, so that a column added, removed or
// moved breaks no reader; a row of another width than the header's (the unfinished row
// of a killed run) and an empty line are left out. Cells stay text until a reader asks
// for a number. Rejected: reading cells by position (row[6]: a new column silently
// shifts every reader after it), and a CSV library (polydem writes no quotes or escapes).
#pragma once

#include "formats/column_table.hpp"

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

/// Appends one cell of `type` in CSV to `out` (no separator).
void appendCsvCell(std::string& out, const ColumnValue& value, ColumnType type, CsvStyle style);

/// The header line of `table` (no newline): every column that CSV writes.
template <class Record>
std::string csvHeader(const ColumnTable<Record>& table) {
  std::string header;
  for (const Column<Record>& column : table) {
    if ((column.formats & kCsvColumn) == 0) continue;
    const bool vector = column.type == ColumnType::Vector;
    for (int c = 0; c < (vector ? 2 : 1); ++c) {
      if (!header.empty()) header += ',';
      header += vector ? column.components[c] : column.name;
    }
  }
  return header;
}

/// One row of `record` under csvHeader(table) (no newline).
template <class Record>
std::string csvRow(const ColumnTable<Record>& table, const Record& record) {
  std::string row;
  bool first = true;
  for (const Column<Record>& column : table) {
    if ((column.formats & kCsvColumn) == 0) continue;
    if (!first) row += ',';
    first = false;
    appendCsvCell(row, column.get(record), column.type, column.csv);
  }
  return row;
}

/// A whole CSV file of `rows`: columnsOf<Row>()'s header and one line per row.
template <class Row>
std::string csvText(const std::vector<Row>& rows) {
  const ColumnTable<Row>& table = columnsOf<Row>();
  std::string text = csvHeader(table) + "\n";
  for (const Row& row : rows) text += csvRow(table, row) + "\n";
  return text;
}

/// The cells of `record` in the columns `names` (comma-separated, each a column of
/// `table`, none a Vector), without a comma before the first or after the last.
template <class Record>
std::string csvCells(const ColumnTable<Record>& table, const Record& record, std::string_view names) {
  std::string cells;
  std::size_t start = 0;
  while (start <= names.size()) {
    const std::size_t comma = std::min(names.find(',', start), names.size());
    const std::string_view name = names.substr(start, comma - start);
    if (start > 0) cells += ',';
    for (const Column<Record>& column : table)
      if (column.name == name) appendCsvCell(cells, column.get(record), column.type, column.csv);
    start = comma + 1;
  }
  return cells;
}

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
  /// The cell of row `row` in the column at `index` (names()'s order).
  const std::string& cellAt(std::size_t row, std::size_t index) const { return rows_[row][index]; }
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
