// The mu campaign, `polydem sweep`: a grid of ordinary runs over lists of values of
// configuration keys, and the table of their results (sweep.csv, sweep.md).
//
// An axis is one key with its list of values ("contact.mu=0.1,0.25,0.5,1.0"), each value
// in TOML syntax as `--set` takes it; the points are the Cartesian product of the axes,
// the first axis outermost, in the order the axes were given. A point is one run
// directory below the sweep's folder, named by its values: "mu=0.25_seed=1" (each axis
// by the last part of its key, or by the whole key where two axes would share that
// name; characters other than letters, digits and ._+- in a value become '-'), readable
// and safe on any file system.
//
// `--part K/N` takes point i (counted from 0) when i mod N = K - 1. Round-robin keeps
// the shares' sizes within one of each other and spreads every axis over them, so that
// a late or lost share leaves scattered holes, not one missing mu. Rejected: contiguous
// blocks (a lost share is then a whole mu value, and the shares' costs differ more,
// since the runs' cost follows the axis values).
//
// The table is read from each run's summary.json, never recomputed: the numbers are the
// text the run wrote, so a sweep stopped and resumed writes the same bytes as one never
// stopped. The spread across the runs is the sample standard deviation (the paper's
// "+-" across mu), with the minimum and maximum beside it.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

struct SweepAxis {
  std::string key;                  ///< "contact.mu"
  std::vector<std::string> values;  ///< as given (TOML syntax), in order
  std::string shortName;            ///< its name in directory names ("mu"); set by sweepPoints
};

struct SweepPoint {
  std::size_t index = 0;            ///< in the whole grid, from 0
  std::string name;                 ///< its run directory's name, "mu=0.25_seed=1"
  std::vector<std::string> values;  ///< one per axis
  /// "key=value" per axis, for applyOverride.
  std::vector<std::string> assignments(const std::vector<SweepAxis>& axes) const;
};

/// "KEY=V1,V2,..." as an axis: a known key, one or more non-empty values, none twice
/// (commas inside brackets or quotes do not split). ConfigError naming `option` and
/// what is wrong.
SweepAxis parseSweepAxis(std::string_view assignment, const std::string& option);

/// The grid of `axes` (which get their shortName), or ConfigError when two points
/// would get the same directory name or a key is an axis twice.
std::vector<SweepPoint> sweepPoints(std::vector<SweepAxis>& axes);

struct SweepPart {
  int k = 1;  ///< this share, 1..n
  int n = 1;  ///< shares
  bool holds(const SweepPoint& point) const {
    return point.index % static_cast<std::size_t>(n) == static_cast<std::size_t>(k - 1);
  }
};
/// "K/N" with 1 <= K <= N; ConfigError naming --part otherwise.
SweepPart parseSweepPart(std::string_view text);

/// What one run's summary.json says, as the text it wrote.
struct RunResult {
  enum class Status { Pending, Stopped, Finished };
  Status status = Status::Pending;            ///< Pending: no summary.json yet; Stopped: not finished
  std::map<std::string, std::string> values;  ///< sweep.csv column -> number text; absent when null
};
const char* statusName(RunResult::Status status);

/// summary.json of `runDirectory` (Pending when there is none). FileError when it cannot
/// be read or is not JSON.
RunResult readRunResult(const std::filesystem::path& runDirectory);

/// The result columns of sweep.csv, after point, one per axis and status.
std::vector<std::string> sweepResultColumns();

/// sweep.csv: a header row, then one row per point in grid order.
std::string sweepCsv(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points,
                     const std::vector<RunResult>& results);
/// sweep.md: the runs' table and the mean +- spread across the finished runs (and, with
/// a run.seed axis beside others, across the seeds of each other point).
std::string sweepMarkdown(const std::vector<SweepAxis>& axes, const std::vector<SweepPoint>& points,
                          const std::vector<RunResult>& results);

}  // namespace polydem
