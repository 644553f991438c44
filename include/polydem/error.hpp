// The two kinds of error polydem reports to its user, each with its exit status, mapped
// once (exitStatusOf, used by the command line's main and by polydem-export-hdf5's):
//
//   UserError   bad input: a configuration, scene, override, checkpoint or data file
//               that cannot be used as given. Nothing was run or overwritten; exit 2.
//   RunFailure  a run that could not go on (a figure that could not be drawn, a file
//               that could not be written mid-run). Its last checkpoint is kept; exit 1.
//
// Every error type of the layers derives from one of them (ConfigError, FileError,
// FormatError and AnalysisInputError are user errors; FigureError is a run failure), so
// a new type needs no new catch clause. A run that fails while writing a user's file
// (disk full) turns that FileError into a RunFailure where it happens (src/run/runner).
#pragma once

#include <cstdio>
#include <exception>
#include <stdexcept>

namespace polydem {

class UserError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit statuses of the command line.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    ///< RunFailure, or an unforeseen exception
inline constexpr int kExitUserError = 2;  ///< UserError: nothing was run or overwritten

/// Runs `command` (returning an exit status) and maps what it throws to the exit status
/// and message of its kind: "polydem: error: ..." (exit 2 or 1), "polydem: failed: ..."
/// for anything unforeseen (exit 1).
template <class Command>
int exitStatusOf(Command&& command) {
  try {
    return command();
  } catch (const UserError& e) {
    // Bad input (configuration, scene, override, file): nothing was run or overwritten.
    std::fprintf(stderr, "polydem: error: %s\n", e.what());
    return kExitUserError;
  } catch (const RunFailure& e) {
    std::fprintf(stderr, "polydem: error: %s\n", e.what());
    return kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "polydem: failed: %s\n", e.what());
    return kExitFailure;
  }
}

}  // namespace polydem
