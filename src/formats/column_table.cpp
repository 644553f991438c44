#include "formats/column_table.hpp"

#include <utility>

namespace polydem {

std::vector<std::string> tableNames(const ColumnValues& column) {
  if (column.type == ColumnType::Vector) return {column.components[0], column.components[1]};
  return {column.name};
}

const char* csvColumnUnits(std::string_view column) {
  // Longest suffixes first: downflow_m_s is a speed, not metres.
  static constexpr std::pair<std::string_view, const char*> kSuffixes[] = {
      {"_m_s", "m/s"}, {"_rad_s", "rad/s"}, {"_deg", "deg"}, {"_rad", "rad"},
      {"_N", "N"},     {"_m", "m"},         {"_s", "s"},
  };
  for (const auto& [suffix, units] : kSuffixes)
    if (column.ends_with(suffix)) return units;
  return "1";
}

}  // namespace polydem
