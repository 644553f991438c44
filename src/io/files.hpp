// File helpers with the guarantees the run directory needs.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace polydem {

/// An I/O failure (disk full, permission, missing file), with the path in the message.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `bytes` to `path` so that `path` holds either its old content or all of the
/// new one, never a part: temporary file in the same folder, flush, fsync, rename.
void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes);
void writeFileAtomically(const std::filesystem::path& path, const std::vector<char>& bytes);

/// Where deposited beds are cached: $POLYDEM_CACHE, else $XDG_CACHE_HOME/polydem,
/// else ~/.cache/polydem, else out/cache.
std::filesystem::path cacheDirectory();

/// The whole file; FileError naming the path when it cannot be read.
std::vector<char> readFile(const std::filesystem::path& path);

}  // namespace polydem
