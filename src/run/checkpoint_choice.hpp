// Which checkpoint `polydem resume` and `polydem analyze` read, and what they say when
// it is damaged, for every kind of run.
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

#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

namespace polydem {

/// Reads a checkpoint's bytes (FormatError when they are not a usable state) and returns
/// its step; `keep` is true for the checkpoint the command goes on from (the reader keeps
/// what it read), false for an older one only checked for the message.
using CheckpointReader = std::function<long(const std::vector<char>& bytes, bool keep)>;

/// The newest checkpoint of `dir`, read by `read`; FileError as described above.
std::filesystem::path chooseNewestCheckpoint(const RunDirectory& dir, const CheckpointReader& read);

/// A run read from the newest checkpoint of its directory, and that checkpoint's file.
template <class Run>
struct LoadedRun {
  Run run;
  std::filesystem::path file;
};

/// The run (a Pullout, a Scene: Run::deserialize(config, data, size, threads)) in the
/// newest checkpoint of `dir`, going on with `config`; FileError as described above.
template <class Run, class Config>
LoadedRun<Run> loadNewestRun(const RunDirectory& dir, const Config& config, int threads) {
  std::optional<Run> loaded;
  std::filesystem::path file = chooseNewestCheckpoint(dir, [&](const std::vector<char>& bytes, bool keep) {
    Run run = Run::deserialize(config, bytes.data(), bytes.size(), keep ? threads : 1);
    const long step = run.world().stepCount();
    if (keep) loaded.emplace(std::move(run));
    return step;
  });
  return {std::move(*loaded), std::move(file)};
}

}  // namespace polydem
