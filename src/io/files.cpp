#include "io/files.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <unistd.h>

namespace polydem {
namespace {

void writeAll(const std::filesystem::path& path, const char* data, std::size_t size) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(temporary.string() + ": cannot create: " + std::strerror(errno));
  std::size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd, data + written, size - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      ::unlink(temporary.c_str());
      throw FileError(path.string() + ": cannot write: " + std::strerror(error));
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw FileError(path.string() + ": cannot write: " + std::strerror(error));
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary.c_str());
    throw FileError(path.string() + ": cannot replace: " + std::strerror(error));
  }
}

}  // namespace

void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes) {
  writeAll(path, bytes.data(), bytes.size());
}

void writeFileAtomically(const std::filesystem::path& path, const std::vector<char>& bytes) {
  writeAll(path, bytes.data(), bytes.size());
}

std::filesystem::path cacheDirectory() {
  if (const char* env = std::getenv("POLYDEM_CACHE")) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME")) return std::filesystem::path(xdg) / "polydem";
  if (const char* home = std::getenv("HOME")) return std::filesystem::path(home) / ".cache" / "polydem";
  return std::filesystem::path("out") / "cache";
}

std::vector<char> readFile(const std::filesystem::path& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw FileError(path.string() + ": is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string() + ": cannot open: " + std::strerror(errno));
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw FileError(path.string() + ": cannot read");
  return bytes;
}

}  // namespace polydem
