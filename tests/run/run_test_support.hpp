// What the tests of the run layer share: a scratch folder of their own, removed at the
// end, and files read back whole.
#pragma once

#include "io/files.hpp"

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace polydem {

/// A new empty folder under the system's temporary folder, removed with everything in it
/// when this goes out of scope; tests running side by side each get their own.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "polydem-run-test.XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw FileError(pattern + ": cannot create a scratch folder");
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The whole file as text; FileError when it cannot be read.
inline std::string readText(const std::filesystem::path& file) {
  const std::vector<char> bytes = readFile(file);
  return {bytes.begin(), bytes.end()};
}

}  // namespace polydem
