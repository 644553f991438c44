// File helpers with the guarantees the run directory needs.
//
// Every file polydem writes whole goes through writeFileAtomically: a temporary file
// `<name>.<pid>.tmp` in the same folder, written, fsync'ed and renamed over `<name>`,
// then the folder fsync'ed. A reader (resume, analyze, ParaView) therefore sees the
// old file or the new one, never a part, even when the process is killed or the disk
// fills up mid-write. The pid in the temporary's name keeps two processes writing the
// same file (two runs caching the same deposited bed) from writing into one temporary.
// A process killed mid-write leaves its temporary behind; removeTemporaryFiles clears
// such leftovers, and nothing that lists files (newest checkpoint, snapshots) ever
// takes a temporary for a real file.
#pragma once

#include <polydem/error.hpp>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace polydem {

/// An I/O failure (disk full, permission, missing file), with the path in the message.
class FileError : public UserError {
 public:
  using UserError::UserError;
};

/// Writes `bytes` to `path` so that `path` holds either its old content or all of the
/// new one, never a part (see the header comment). On failure the temporary is removed
/// and FileError names `path` and the reason ("No space left on device", ...).
void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes);
void writeFileAtomically(const std::filesystem::path& path, const std::vector<char>& bytes);

/// True for the name of a temporary file of writeFileAtomically (`*.tmp`).
bool isTemporaryFileName(const std::string& fileName);

/// Removes the temporaries left in `folder` (not recursive) by writes that never
/// finished, only those whose name, less the temporary suffix, satisfies `owned`.
/// Returns how many were removed. Call it only while no other process writes there.
template <class Owned>
std::size_t removeTemporaryFiles(const std::filesystem::path& folder, Owned owned);

/// Where deposited beds are cached: $POLYDEM_CACHE, else $XDG_CACHE_HOME/polydem,
/// else ~/.cache/polydem, else out/cache.
std::filesystem::path cacheDirectory();

/// The whole file; FileError naming the path when it cannot be read.
std::vector<char> readFile(const std::filesystem::path& path);

/// The name `fileName` had before writeFileAtomically added its temporary suffix.
std::string nameBeforeTemporarySuffix(const std::string& fileName);

template <class Owned>
std::size_t removeTemporaryFiles(const std::filesystem::path& folder, Owned owned) {
  std::size_t removed = 0;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (!isTemporaryFileName(name) || !owned(nameBeforeTemporarySuffix(name))) continue;
    if (!entry.is_regular_file(error)) continue;
    if (std::filesystem::remove(entry.path(), error)) ++removed;
  }
  return removed;
}

}  // namespace polydem
