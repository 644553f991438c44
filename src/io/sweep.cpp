#include "io/sweep.hpp"

#include "io/summary_json.hpp"

#include "io/config_toml.hpp"
#include "io/files.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

namespace polydem {
namespace {

std::string trimmed(std::string_view s) {
  const std::size_t begin = s.find_first_not_of(" \t");
  if (begin == std::string_view::npos) return {};
  const std::size_t end = s.find_last_not_of(" \t");
  return std::string(s.substr(begin, end - begin + 1));
}

/// Splits at the commas that are outside brackets, braces and quotes.
std::vector<std::string> splitTopLevel(std::string_view text) {
  std::vector<std::string> parts;
  std::string current;
  int depth = 0;
  char quote = 0;
  for (const char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      parts.push_back(trimmed(current));
      current.clear();
      continue;
    }
    current += c;
  }
  parts.push_back(trimmed(current));
  return parts;
}

/// A value as a directory-name part: quotes dropped, anything but [A-Za-z0-9._+-] as '-'.
std::string safeName(const std::string& value) {
  std::string out;
  for (const char c : value) {
    if (c == '"' || c == '\'') continue;
    const bool safe =
        std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '_' || c == '+' || c == '-';
    out += safe && c != '_' ? c : '-';
  }
  return out.empty() ? std::string("-") : out;
}

}  // namespace

std::vector<std::string> SweepPoint::assignments(const std::vector<SweepAxis>& axes) const {
  std::vector<std::string> out;
  for (std::size_t a = 0; a < axes.size(); ++a) out.push_back(axes[a].key + "=" + values[a]);
  return out;
}

SweepAxis parseSweepAxis(std::string_view assignment, const std::string& option) {
  const std::string given(assignment);
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos)
    throw ConfigError(option + " " + given + ": expected KEY=VALUE or KEY=V1,V2,...");
  SweepAxis axis;
  axis.key = trimmed(assignment.substr(0, equals));
  const std::vector<std::string> known = configKeys();
  if (std::find(known.begin(), known.end(), axis.key) == known.end())
    throw ConfigError(option + " " + given + ": unknown key '" + axis.key + "'" +
                      didYouMean(axis.key, known));
  const std::string list = trimmed(assignment.substr(equals + 1));
  if (list.empty()) throw ConfigError(option + " " + given + ": empty list of values for '" + axis.key + "'");
  axis.values = splitTopLevel(list);
  std::set<std::string> seen;
  for (std::size_t i = 0; i < axis.values.size(); ++i) {
    if (axis.values[i].empty())
      throw ConfigError(option + " " + given + ": value " + std::to_string(i + 1) + " of the list is empty");
    if (!seen.insert(axis.values[i]).second)
      throw ConfigError(option + " " + given + ": value " + axis.values[i] + " is given twice");
  }
  return axis;
}

std::vector<SweepPoint> sweepPoints(std::vector<SweepAxis>& axes) {
  std::map<std::string, int> lastParts;
  std::set<std::string> keys;
  for (const SweepAxis& axis : axes) {
    if (!keys.insert(axis.key).second)
      throw ConfigError("--set " + axis.key + ": the key is given twice (one list per key)");
    ++lastParts[axis.key.substr(axis.key.rfind('.') + 1)];
  }
  for (SweepAxis& axis : axes) {
    const std::string last = axis.key.substr(axis.key.rfind('.') + 1);
    axis.shortName = lastParts[last] > 1 ? axis.key : last;
  }
  std::vector<SweepPoint> points(1);
  for (const SweepAxis& axis : axes) {
    std::vector<SweepPoint> grown;
    for (const SweepPoint& point : points)
      for (const std::string& value : axis.values) {
        SweepPoint next = point;
        next.values.push_back(value);
        next.name += (next.name.empty() ? "" : "_") + axis.shortName + "=" + safeName(value);
        grown.push_back(std::move(next));
      }
    points = std::move(grown);
  }
  std::map<std::string, std::size_t> names;
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].index = i;
    if (const auto [at, inserted] = names.emplace(points[i].name, i); !inserted)
      throw ConfigError("--set: two points of the sweep would share the run directory '" + points[i].name +
                        "' (values that differ only in characters a folder name cannot hold)");
  }
  return points;
}

SweepPart parseSweepPart(std::string_view text) {
  const std::string given(text);
  const std::size_t slash = text.find('/');
  auto number = [&](std::string_view digits, int& out) {
    const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    return error == std::errc{} && end == digits.data() + digits.size() && !digits.empty();
  };
  SweepPart part;
  if (slash == std::string_view::npos || !number(text.substr(0, slash), part.k) ||
      !number(text.substr(slash + 1), part.n))
    throw ConfigError("--part " + given +
                      ": expected K/N, two whole numbers (the K-th of N shares), e.g. 1/4");
  if (part.n < 1) throw ConfigError("--part " + given + ": N must be at least 1");
  if (part.k < 1 || part.k > part.n)
    throw ConfigError("--part " + given + ": K must be between 1 and N = " + std::to_string(part.n));
  return part;
}

// --- summary.json ------------------------------------------------------------------

namespace {

struct ResultColumn {
  const char* column;  ///< in sweep.csv
  const char* path;    ///< in summary.json
};

/// The results of one run that the paper's tables compare.
constexpr ResultColumn kResultColumns[] = {
    {"peak_force_N", "peak_force_N"},
    {"peak_dh_m", "peak_dh_m"},
    {"dh_1_to_2_m", "force_curve.phases.dh_1_to_2_m"},
    {"dh_2_to_3_m", "force_curve.phases.dh_2_to_3_m"},
    {"fit_slope_N_per_m", "force_curve.linear_fit.slope_N_per_m"},
    {"fit_slope_error_N_per_m", "force_curve.linear_fit.slope_error_N_per_m"},
    {"fit_intercept_N", "force_curve.linear_fit.intercept_N"},
    {"fit_intercept_error_N", "force_curve.linear_fit.intercept_error_N"},
    {"fit_points", "force_curve.linear_fit.points"},
    {"alpha_stable_deg", "alpha_stable_deg"},
    {"alpha_stable_std_deg", "alpha_stable_std_deg"},
    {"alpha_stable_sem_deg", "alpha_stable_sem_deg"},
};

/// Columns drawn with their error in the markdown: value, error column.
struct ValueWithError {
  const char* value;
  const char* error;  ///< nullptr: none
  const char* heading;
};
constexpr ValueWithError kMarkdownColumns[] = {
    {"peak_force_N", nullptr, "peak F (N)"},
    {"peak_dh_m", nullptr, "peak dh (m)"},
    {"dh_1_to_2_m", nullptr, "dh 1->2 (m)"},
    {"dh_2_to_3_m", nullptr, "dh 2->3 (m)"},
    {"fit_slope_N_per_m", "fit_slope_error_N_per_m", "phase 3: a (N/m)"},
    {"fit_intercept_N", "fit_intercept_error_N", "phase 3: b (N)"},
    // The stable angle with its standard error (not the records' spread, which is no
    // uncertainty of the mean); the runs' own spread is in "Across the runs".
    {"alpha_stable_deg", "alpha_stable_sem_deg", "alpha_stable (deg) +- s.e."},
};

std::string shortNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.5g", value);
  return text;
}

/// The column's value of a result, if it has a number there.
bool numberOf(const RunResult& r, const std::string& column, double& out) {
  const auto it = r.values.find(column);
  if (it == r.values.end()) return false;
  char* end = nullptr;
  out = std::strtod(it->second.c_str(), &end);
  return *end == '\0' && std::isfinite(out);
}

struct Spread {
  std::size_t count = 0;
  double mean = NAN, std = NAN, min = NAN, max = NAN;
};

Spread spreadOf(const std::vector<const RunResult*>& results, const std::string& column) {
  std::vector<double> xs;
  for (const RunResult* r : results) {
    double x = 0;
    if (r->status == RunResult::Status::Finished && numberOf(*r, column, x)) xs.push_back(x);
  }
  Spread s;
  s.count = xs.size();
  if (xs.empty()) return s;
  double sum = 0;
  for (double x : xs) sum += x;
  s.mean = sum / static_cast<double>(xs.size());
  s.min = *std::min_element(xs.begin(), xs.end());
  s.max = *std::max_element(xs.begin(), xs.end());
  if (xs.size() >= 2) {
    double squares = 0;
    for (double x : xs) squares += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(squares / static_cast<double>(xs.size() - 1));
  }
  return s;
}

std::string meanPlusMinus(const Spread& s) {
  if (s.count == 0) return "-";
  if (s.count == 1) return shortNumber(s.mean);
  return shortNumber(s.mean) + " +- " + shortNumber(s.std);
}

std::string markdownRow(const std::vector<std::string>& cells) {
  std::string row = "|";
  for (const std::string& c : cells) row += " " + c + " |";
  return row + "\n";
}

std::string markdownRule(std::size_t columns) {
  std::string row = "|";
  for (std::size_t i = 0; i < columns; ++i) row += "---|";
  return row + "\n";
}

}  // namespace

const char* statusName(RunResult::Status status) {
  switch (status) {
    case RunResult::Status::Finished:
      return "finished";
    case RunResult::Status::Stopped:
      return "stopped";
    case RunResult::Status::Pending:
      break;
  }
  return "pending";
}

RunResult readRunResult(const std::filesystem::path& runDirectory) {
  RunResult result;
  const std::map<std::string, std::string> json = readFlatSummary(runDirectory);
  if (json.empty()) return result;  // no summary.json yet: pending
  const auto finished = json.find("finished");
  result.status = finished != json.end() && finished->second == "true" ? RunResult::Status::Finished
                                                                       : RunResult::Status::Stopped;
  for (const ResultColumn& c : kResultColumns)
    if (const auto it = json.find(c.path); it != json.end() && it->second != "null")
      result.values[c.column] = it->second;
  return result;
}

std::vector<std::string> sweepResultColumns() {
  std::vector<std::string> names;
  for (const ResultColumn& c : kResultColumns) names.emplace_back(c.column);
  return names;
}

std::string sweepCsv(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points,
                     const std::vector<RunResult>& results) {
  std::string csv = "point";
  for (const SweepAxis& axis : axes) csv += "," + axis.key;
  csv += ",status";
  for (const ResultColumn& c : kResultColumns) csv += std::string(",") + c.column;
  csv += "\n";
  for (std::size_t i = 0; i < points.size(); ++i) {
    csv += points[i].name;
    // A value is TOML text; a string's quotes would need CSV quoting, so they go.
    for (const std::string& value : points[i].values) {
      std::string cell;
      for (const char c : value)
        if (c != '"' && c != '\'') cell += c;
      csv += cell.find(',') == std::string::npos ? "," + cell : ",\"" + cell + "\"";
    }
    csv += std::string(",") + statusName(results[i].status);
    for (const ResultColumn& c : kResultColumns) {
      const auto it = results[i].values.find(c.column);
      csv += "," + (it == results[i].values.end() ? std::string() : it->second);
    }
    csv += "\n";
  }
  return csv;
}

std::string sweepMarkdown(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points,
                          const std::vector<RunResult>& results) {
  std::ostringstream md;
  md << "# Sweep over ";
  for (std::size_t a = 0; a < axes.size(); ++a) {
    md << (a == 0 ? "" : " x ") << "`" << axes[a].key << "` (";
    for (std::size_t v = 0; v < axes[a].values.size(); ++v) md << (v == 0 ? "" : ", ") << axes[a].values[v];
    md << ")";
  }
  std::size_t finished = 0;
  for (const RunResult& r : results) finished += r.status == RunResult::Status::Finished ? 1 : 0;
  md << "\n\n"
     << finished << " of " << points.size()
     << " runs finished. Each row is one run directory, read from its summary.json: the peak "
        "force and its dh, the phase transitions of the force curve, the phase-3 linear fit "
        "F = a dh + b with its standard errors, and the stable cone angle with the standard "
        "error of its mean (batch means; not the spread of single records).\n\n";
  std::vector<std::string> header{"run"};
  for (const SweepAxis& axis : axes) header.push_back(axis.key);
  header.emplace_back("status");
  for (const ValueWithError& c : kMarkdownColumns) header.emplace_back(c.heading);
  md << markdownRow(header) << markdownRule(header.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<std::string> row{points[i].name};
    for (const std::string& value : points[i].values) row.push_back(value);
    row.emplace_back(statusName(results[i].status));
    for (const ValueWithError& c : kMarkdownColumns) {
      double value = 0, error = 0;
      if (!numberOf(results[i], c.value, value)) {
        row.emplace_back("-");
        continue;
      }
      std::string cell = shortNumber(value);
      if (c.error != nullptr && numberOf(results[i], c.error, error)) cell += " +- " + shortNumber(error);
      row.push_back(cell);
    }
    md << markdownRow(row);
  }

  std::vector<const RunResult*> all;
  for (const RunResult& r : results) all.push_back(&r);
  md << "\n## Across the runs\n\nMean +- spread over the finished runs, the spread being the sample "
        "standard deviation across them (the paper's +- across mu";
  md << (axes.size() > 1 ? " and the other axes" : "") << "), with the smallest and largest value.\n\n";
  md << markdownRow({"quantity", "mean +- spread", "min", "max", "runs"}) << markdownRule(5);
  for (const ValueWithError& c : kMarkdownColumns) {
    const Spread s = spreadOf(all, c.value);
    md << markdownRow({c.heading, meanPlusMinus(s), s.count > 0 ? shortNumber(s.min) : "-",
                       s.count > 0 ? shortNumber(s.max) : "-", std::to_string(s.count)});
  }

  // With seeds beside other axes: the spread across the seeds of each other point.
  std::size_t seedAxis = axes.size();
  for (std::size_t a = 0; a < axes.size(); ++a)
    if (axes[a].key == "run.seed") seedAxis = a;
  if (seedAxis < axes.size() && axes.size() > 1 && axes[seedAxis].values.size() > 1) {
    std::map<std::vector<std::string>, std::vector<const RunResult*>> groups;
    std::vector<std::vector<std::string>> order;
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::vector<std::string> others;
      for (std::size_t a = 0; a < axes.size(); ++a)
        if (a != seedAxis) others.push_back(points[i].values[a]);
      if (groups.find(others) == groups.end()) order.push_back(others);
      groups[others].push_back(&results[i]);
    }
    md << "\n## Across the seeds\n\nMean +- sample standard deviation over the finished runs of each "
          "setting's seeds.\n\n";
    std::vector<std::string> groupHeader;
    for (std::size_t a = 0; a < axes.size(); ++a)
      if (a != seedAxis) groupHeader.push_back(axes[a].key);
    groupHeader.emplace_back("runs");
    for (const ValueWithError& c : kMarkdownColumns) groupHeader.emplace_back(c.heading);
    md << markdownRow(groupHeader) << markdownRule(groupHeader.size());
    for (const std::vector<std::string>& key : order) {
      std::vector<std::string> row = key;
      std::size_t count = 0;
      for (const RunResult* r : groups[key]) count += r->status == RunResult::Status::Finished ? 1 : 0;
      row.push_back(std::to_string(count));
      for (const ValueWithError& c : kMarkdownColumns)
        row.push_back(meanPlusMinus(spreadOf(groups[key], c.value)));
      md << markdownRow(row);
    }
  }
  return md.str();
}

}  // namespace polydem
