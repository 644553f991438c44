// Fault injection for the command-line tests, loaded with LD_PRELOAD into polydem; no
// part of polydem itself. It wraps write(2): when a process writes to a file whose path
// contains $POLYDEM_FAULT_PATH, after $POLYDEM_FAULT_SKIP such writes have gone
// through, it does $POLYDEM_FAULT_ACTION:
//   signal:N  writes half of the bytes, raises signal N (the handler runs mid-write),
//             and returns the short count, so the caller writes the rest (once)
//   kill      writes half of the bytes and dies by SIGKILL: a half-written file (once)
//   stop      writes half of the bytes and stops itself (SIGSTOP) until SIGCONT (once)
//   enospc    fails with ENOSPC, this write and every later matching one: a full disk
// Paths are read from /proc/self/fd, so it sees every way a file is opened.
#include <dlfcn.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using WriteFunction = ssize_t (*)(int, const void*, size_t);

WriteFunction realWrite() {
  static const auto real = reinterpret_cast<WriteFunction>(dlsym(RTLD_NEXT, "write"));
  return real;
}

bool writesToMatchingFile(int fd, const char* pattern) {
  char link[64];
  std::snprintf(link, sizeof(link), "/proc/self/fd/%d", fd);
  char path[4096];
  const ssize_t n = readlink(link, path, sizeof(path) - 1);
  if (n <= 0) return false;
  path[n] = '\0';
  return std::strstr(path, pattern) != nullptr;
}

long matchingWrites = 0;
bool fired = false;

}  // namespace

extern "C" ssize_t write(int fd, const void* buffer, size_t count) {
  const char* pattern = std::getenv("POLYDEM_FAULT_PATH");
  const char* action = std::getenv("POLYDEM_FAULT_ACTION");
  if (pattern == nullptr || action == nullptr || fd <= 2 || !writesToMatchingFile(fd, pattern))
    return realWrite()(fd, buffer, count);
  const char* skip = std::getenv("POLYDEM_FAULT_SKIP");
  if (matchingWrites++ < (skip ? std::atol(skip) : 0)) return realWrite()(fd, buffer, count);
  if (std::strcmp(action, "enospc") == 0) {
    errno = ENOSPC;
    return -1;
  }
  if (fired || count < 2) return realWrite()(fd, buffer, count);
  fired = true;
  const ssize_t half = realWrite()(fd, buffer, count / 2);
  if (std::strcmp(action, "kill") == 0) raise(SIGKILL);
  if (std::strcmp(action, "stop") == 0) raise(SIGSTOP);
  if (std::strncmp(action, "signal:", 7) == 0) raise(std::atoi(action + 7));
  return half;
}
