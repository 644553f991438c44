// Which checkpoint `polydem resume` and `polydem analyze` read, and what they say when
// it is damaged.
//
// The newest checkpoint, always. When it cannot be read (truncated, a byte changed,
// another format version, not a checkpoint at all), the command is refused with exit
// status 2 and a message naming the file and what is wrong; if an older checkpoint is
// intact, the message names it and says how to continue from it (move the damaged
// file away and resume again). Rejected: falling back to the older checkpoint on our
// own. A damaged newest checkpoint is a sign of disk trouble or of a foreign file the
// user should know about, and the fallback silently recomputes the steps between the
// two; the user decides, and nothing is changed until then.
#pragma once

#include "io/run_directory.hpp"
#include "scenario/pullout.hpp"
#include "scenario/pullout_config.hpp"

#include <filesystem>

namespace polydem::app {

struct LoadedCheckpoint {
  Pullout run;
  std::filesystem::path file;
};

/// The run in the newest checkpoint of `dir`, or FileError as described above.
LoadedCheckpoint loadNewestCheckpoint(const RunDirectory& dir, const RunConfig& config, int threads);

/// run.toml of `dir`: complete and valid, or ConfigError naming the file.
RunConfig loadRunConfig(const RunDirectory& dir);

}  // namespace polydem::app
