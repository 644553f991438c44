#include "io/files.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace polydem {
namespace {

constexpr const char* kTemporarySuffix = ".tmp";

/// Makes the rename itself durable: without it, a power cut after the rename may
/// bring back the old directory entry. Filesystems that cannot sync a folder are fine.
void syncFolder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

void writeAll(const std::filesystem::path& path, const char* data, std::size_t size) {
  const std::filesystem::path temporary =
      path.string() + "." + std::to_string(static_cast<long>(::getpid())) + kTemporarySuffix;
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw FileError(path.string() + ": cannot create " + temporary.filename().string() + ": " +
                    std::strerror(errno));
  auto fail = [&](const char* what, int error) {
    ::close(fd);
    ::unlink(temporary.c_str());
    throw FileError(path.string() + ": " + what + ": " + std::strerror(error) + " (the previous " +
                    path.filename().string() + ", if any, is unchanged)");
  };
  std::size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, data + written, size - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", errno);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("cannot write", errno);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw FileError(path.string() + ": cannot write: " + std::strerror(error));
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw FileError(path.string() + ": cannot replace: " + std::strerror(error));
  }
  syncFolder(path.parent_path());
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes) {
  writeAll(path, bytes.data(), bytes.size());
}

void writeFileAtomically(const std::filesystem::path& path, const std::vector<char>& bytes) {
  writeAll(path, bytes.data(), bytes.size());
}

bool isTemporaryFileName(const std::string& fileName) {
  return fileName.size() > std::strlen(kTemporarySuffix) && fileName.ends_with(kTemporarySuffix);
}

std::string nameBeforeTemporarySuffix(const std::string& fileName) {
  if (!isTemporaryFileName(fileName)) return fileName;
  std::string name = fileName.substr(0, fileName.size() - std::strlen(kTemporarySuffix));
  // "<name>.<pid>": drop the pid (a bare "<name>.tmp" has none).
  const std::size_t dot = name.rfind('.');
  if (dot != std::string::npos && dot + 1 < name.size() &&
      name.find_first_not_of("0123456789", dot + 1) == std::string::npos)
    name.resize(dot);
  return name;
}

std::filesystem::path cacheDirectory() {
  if (const char* env = std::getenv("POLYDEM_CACHE")) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME")) return std::filesystem::path(xdg) / "polydem";
  if (const char* home = std::getenv("HOME")) return std::filesystem::path(home) / ".cache" / "polydem";
  return std::filesystem::path("out") / "cache";
}

std::vector<char> readFile(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error))
    throw FileError(path.string() + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string() + ": cannot open: " + std::strerror(errno));
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(path.string() + ": cannot read");
  return bytes;
}

}  // namespace polydem
