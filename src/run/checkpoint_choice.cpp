#include "run/checkpoint_choice.hpp"

#include "io/files.hpp"
#include "world/byte_stream.hpp"

#include <sys/stat.h>

namespace polydem {
namespace {

/// The step of the state in `file`, or the reason it cannot be read (FileError or FormatError).
long readCheckpoint(const std::filesystem::path& file, const CheckpointReader& read, bool keep) {
  struct stat info {};
  if (::stat(file.c_str(), &info) == 0 && !S_ISREG(info.st_mode)) throw FileError("not a regular file");
  return read(readFile(file), keep);
}

/// readCheckpoint's reason, without the path that FileError messages start with.
std::string reasonOf(const std::exception& e, const std::filesystem::path& file) {
  std::string reason = e.what();
  const std::string prefix = file.string() + ": ";
  if (reason.starts_with(prefix)) reason.erase(0, prefix.size());
  return reason;
}

}  // namespace

std::filesystem::path chooseNewestCheckpoint(const RunDirectory& dir, const CheckpointReader& read) {
  const std::vector<std::filesystem::path> files = dir.checkpoints();
  if (files.empty()) throw FileError(dir.root().string() + ": no checkpoint to resume from in checkpoints/");
  const std::filesystem::path& newest = files.back();
  std::string reason;
  try {
    readCheckpoint(newest, read, true);
    return newest;
  } catch (const FileError& e) {
    reason = reasonOf(e, newest);
  } catch (const FormatError& e) {
    reason = e.what();
  }
  std::string message = newest.string() + ": cannot continue from this checkpoint: " + reason + ".";
  for (auto older = files.rbegin() + 1; older != files.rend(); ++older) {
    std::string olderReason;
    long olderStep = 0;
    try {
      olderStep = readCheckpoint(*older, read, false);
    } catch (const FileError& e) {
      olderReason = reasonOf(e, *older);
    } catch (const FormatError& e) {
      olderReason = e.what();
    }
    if (!olderReason.empty()) {
      message +=
          "\n  The older checkpoint " + older->string() + " is not usable either: " + olderReason + ".";
      continue;
    }
    message +=
        "\n  The older checkpoint " + older->string() + " (step " + std::to_string(olderStep) +
        ") is intact. To continue from it (the steps after it are computed again), move the damaged one "
        "away and resume again:\n    mv " +
        newest.string() + " " + newest.string() + ".damaged && polydem resume " + dir.root().string();
    throw FileError(message);
  }
  message += "\n  No intact checkpoint is left: the run has to be started again (polydem run " +
             dir.configPath().string() + " --out NEW_DIRECTORY).";
  throw FileError(message);
}

}  // namespace polydem
