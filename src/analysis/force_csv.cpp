// A measured force curve from a CSV file (`polydem analyze --force-csv`): the columns
// found by name and unit, the delimiter and the decimal mark told apart, and every
// problem named by file, line and column (AnalysisInputError). The curve's analysis is
// force_curve.cpp's; this file only reads.
#include "analysis/force_curve.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// A finite number filling the whole field (a leading '+' is allowed).
bool parseNumber(std::string_view field, double& value) {
  field = trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  const auto [ptr, error] = std::from_chars(field.data(), end, value);
  return error == std::errc() && ptr == end && std::isfinite(value);
}

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

struct Unit {
  const char* name;
  double toSi;
};
constexpr Unit kDhUnits[] = {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}};
constexpr Unit kForceUnits[] = {{"N", 1.0}, {"kN", 1e3}, {"mN", 1e-3}};

/// "1 column", "3 columns".
std::string counted(std::size_t n, const std::string& noun) {
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

/// "dh_m, dh_cm, dh_mm or dh_um": the units' names, each after `prefix`.
std::string unitChoices(std::span<const Unit> units, const std::string& prefix) {
  std::string text;
  for (std::size_t i = 0; i < units.size(); ++i)
    text += (i == 0 ? "" : i + 1 == units.size() ? " or " : ", ") + prefix + units[i].name;
  return text;
}

/// "time_s, dh_mm, force_kN": a header's names, for messages.
std::string listed(const std::vector<std::string_view>& names) {
  std::string text;
  for (std::string_view name : names)
    text += (text.empty() ? "" : ", ") + (name.empty() ? std::string("(empty)") : std::string(name));
  return text;
}

/// What separates the fields: the header's first of ';', tab and ',' in that order (a
/// semicolon file may write decimal commas, a tab file commas in its names), else runs of
/// blanks.
enum class Delimiter { semicolon, tab, comma, blanks };

Delimiter delimiterOf(std::string_view header) {
  if (header.find(';') != std::string_view::npos) return Delimiter::semicolon;
  if (header.find('\t') != std::string_view::npos) return Delimiter::tab;
  if (header.find(',') != std::string_view::npos) return Delimiter::comma;
  return Delimiter::blanks;
}

/// Fields of one line: split at every delimiter (fields trimmed, empty ones kept), or at
/// runs of blanks.
std::vector<std::string_view> splitFields(std::string_view line, Delimiter delimiter) {
  std::vector<std::string_view> fields;
  if (delimiter == Delimiter::blanks) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t begin = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > begin) fields.push_back(line.substr(begin, i - begin));
    }
    return fields;
  }
  const char separator = delimiter == Delimiter::semicolon ? ';' : delimiter == Delimiter::tab ? '\t' : ',';
  std::size_t begin = 0;
  for (;;) {
    const std::size_t at = line.find(separator, begin);
    fields.push_back(
        trim(line.substr(begin, at == std::string_view::npos ? std::string_view::npos : at - begin)));
    if (at == std::string_view::npos) break;
    begin = at + 1;
  }
  return fields;
}

/// `field` with its one comma made a decimal point, when that makes it a number ("0,5"
/// gives "0.5"); else "".
std::string decimalPointFor(std::string_view field) {
  std::string fixed(trim(field));
  const std::size_t comma = fixed.find(',');
  if (comma == std::string::npos || fixed.find(',', comma + 1) != std::string::npos) return "";
  fixed[comma] = '.';
  double ignored = 0.0;
  return parseNumber(fixed, ignored) ? fixed : "";
}

bool looksNumeric(std::string_view field) {
  double ignored = 0.0;
  return parseNumber(field, ignored) || !decimalPointFor(field).empty();
}

/// A header the file's delimiter would read, for the message that asks for one.
std::string exampleHeader(Delimiter delimiter) {
  switch (delimiter) {
    case Delimiter::semicolon:
      return "dh_mm;force_kN";
    case Delimiter::tab:
      return "dh_mm<tab>force_kN";
    case Delimiter::blanks:
      return "dh_mm force_kN";
    case Delimiter::comma:
      break;
  }
  return "dh_mm,force_kN";
}

/// Refuses a first row with a number in it: without a header the units would be a guess
/// (a curve in mm and kN read as m and N gives a plausible but wrong answer).
void requireHeader(const std::vector<std::string_view>& fields, Delimiter delimiter,
                   const std::string& where) {
  if (std::none_of(fields.begin(), fields.end(), looksNumeric)) return;
  throw AnalysisInputError(where +
                           "no header: the first row holds numbers; write a header naming the columns "
                           "with their units, e.g. " +
                           exampleHeader(delimiter) + " (" + forceCsvUnits() + ")" +
                           (fields.size() > 2 ? ", and pick dh and force with --columns DH,FORCE" : ""));
}

/// The unit a header name gives: in trailing brackets ("dh [mm]") or after its last '_'
/// ("dh_mm"); "" for none.
std::string unitOf(std::string_view name) {
  if (name.ends_with(']')) {
    const std::size_t open = name.rfind('[');
    if (open != std::string_view::npos)
      return std::string(trim(name.substr(open + 1, name.size() - open - 2)));
  }
  const std::size_t underscore = name.rfind('_');
  return underscore == std::string_view::npos ? "" : std::string(name.substr(underscore + 1));
}

/// One column read: where it is, its name and its unit.
struct Column {
  std::size_t index = 0;
  std::string name;
  std::string unit;
  double toSi = 0.0;
};

Column unitColumn(const std::vector<std::string_view>& fields, std::size_t index, const std::string& quantity,
                  std::span<const Unit> units, const std::string& where) {
  Column column{index, std::string(fields[index]), unitOf(fields[index]), 0.0};
  for (const Unit& unit : units)
    if (column.unit == unit.name) column.toSi = unit.toSi;
  if (column.toSi > 0.0) return column;
  const std::string choices = unitChoices(units, quantity + "_");
  if (column.unit.empty())
    throw AnalysisInputError(where + "the " + quantity + " column '" + column.name +
                             "' names no unit; name it " + choices + " (or '" + quantity +
                             " [mm]' and the like)");
  throw AnalysisInputError(where + "the " + quantity + " column '" + column.name + "' is in '" + column.unit +
                           "', a unit polydem does not know; name it " + choices);
}

/// The indices of the dh and force columns among the header's `fields` (parseForceCsv's rules).
std::pair<std::size_t, std::size_t> chooseColumns(const std::vector<std::string_view>& fields,
                                                  const ForceCsvColumns& requested,
                                                  const std::string& where) {
  auto find = [&](std::string_view name) {
    return static_cast<std::size_t>(std::find(fields.begin(), fields.end(), name) - fields.begin());
  };
  if (!requested.dh.empty() || !requested.force.empty()) {
    for (const std::string& name : {requested.dh, requested.force})
      if (find(name) == fields.size())
        throw AnalysisInputError(where + "--columns names '" + name +
                                 "', which the header does not have; its " +
                                 counted(fields.size(), "column") + ": " + listed(fields));
    return {find(requested.dh), find(requested.force)};
  }
  // polydem's own pullout.csv, whatever else it holds.
  if (find("dh_m") < fields.size() && find("force_y_N") < fields.size())
    return {find("dh_m"), find("force_y_N")};
  if (fields.size() == 2) return {0, 1};
  throw AnalysisInputError(
      where + "the header has " + counted(fields.size(), "column") + " (" + listed(fields) + "); " +
      (fields.size() < 2 ? "a force curve needs two, dh and force, separated by ',', ';', a "
                           "tab or blanks"
                         : "pick dh and force with --columns DH,FORCE"));
}

/// "; if "0,5" is ..." when a comma file's row has more fields than the header because
/// its numbers are written with decimal commas.
std::string decimalCommaHint(const std::vector<std::string_view>& fields, std::size_t columns,
                             Delimiter delimiter) {
  if (delimiter != Delimiter::comma || fields.size() <= columns || fields.size() < 2 || fields[1].empty() ||
      !std::all_of(fields[1].begin(), fields[1].end(), [](char c) { return c >= '0' && c <= '9'; }))
    return "";
  const std::string joined = std::string(fields[0]) + "," + std::string(fields[1]);
  const std::string fixed = decimalPointFor(joined);
  if (fixed.empty()) return "";
  return "; if " + quoted(std::string_view(joined)) + " is one number with a decimal comma, write " + fixed +
         " (or separate the columns with ';')";
}

/// The value of a field in SI, or the reason it is none (a decimal comma named as such).
double valueOf(std::string_view field, const Column& column, const std::string& where) {
  double value = 0.0;
  if (parseNumber(field, value)) return value * column.toSi;
  const std::string fixed = decimalPointFor(field);
  if (!fixed.empty())
    throw AnalysisInputError(where + column.name + " " + quoted(field) +
                             " has a decimal comma; polydem reads decimal points: write " + fixed);
  throw AnalysisInputError(where + column.name + " is not a finite number: " + quoted(field));
}

}  // namespace

std::string forceCsvUnits() {
  return "dh in " + unitChoices(kDhUnits, "") + "; force in " + unitChoices(kForceUnits, "");
}

ForceCurve parseForceCsv(std::string_view text, const std::string& source, const ForceCsvColumns& requested) {
  ForceCurve curve;
  auto where = [&](std::size_t line) { return source + ":" + std::to_string(line) + ": "; };
  bool started = false;
  Delimiter delimiter = Delimiter::comma;
  std::size_t columns = 0;
  Column dh, force;
  std::string previousDh;  // as the file writes it, for the message of an unsorted file
  std::size_t previousLine = 0;
  std::size_t lineNumber = 0;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    ++lineNumber;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::string_view content = trim(line);
    if (content.empty() || content.front() == '#') continue;

    if (!started) {
      started = true;
      delimiter = delimiterOf(content);
      const std::vector<std::string_view> header = splitFields(content, delimiter);
      requireHeader(header, delimiter, where(lineNumber));
      const auto [dhAt, forceAt] = chooseColumns(header, requested, where(lineNumber));
      dh = unitColumn(header, dhAt, "dh", kDhUnits, where(lineNumber));
      force = unitColumn(header, forceAt, "force", kForceUnits, where(lineNumber));
      columns = header.size();
      continue;
    }

    const std::vector<std::string_view> fields = splitFields(content, delimiter);
    if (fields.size() != columns)
      throw AnalysisInputError(where(lineNumber) + counted(fields.size(), "field") + ", expected " +
                               std::to_string(columns) + decimalCommaHint(fields, columns, delimiter));
    const double dhValue = valueOf(fields[dh.index], dh, where(lineNumber));
    const double forceValue = valueOf(fields[force.index], force, where(lineNumber));
    if (!curve.dh.empty() && dhValue < curve.dh.back())
      throw AnalysisInputError(where(lineNumber) + dh.name + " = " + std::string(fields[dh.index]) +
                               " is smaller than " + previousDh + " on line " + std::to_string(previousLine) +
                               "; the curve must be sorted by dh");
    curve.dh.push_back(dhValue);
    curve.force.push_back(forceValue);
    previousDh = fields[dh.index];
    previousLine = lineNumber;
  }
  if (curve.dh.empty()) throw AnalysisInputError(source + ": no data rows");
  curve.dhColumn = dh.name;
  curve.forceColumn = force.name;
  curve.dhUnit = dh.unit;
  curve.forceUnit = force.unit;
  curve.dhToMetres = dh.toSi;
  curve.forceToNewtons = force.toSi;
  return curve;
}

ForceCurve readForceCsv(const std::filesystem::path& path, const ForceCsvColumns& columns) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw AnalysisInputError(path.string() + ": is a directory, not a force curve");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw AnalysisInputError(path.string() + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw AnalysisInputError(path.string() + ": cannot read");
  return parseForceCsv(text.str(), path.string(), columns);
}

}  // namespace polydem
