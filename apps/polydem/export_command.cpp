// `polydem export DIR --hdf5 [--out FILE.h5]`: a run directory as one HDF5 file
// (formats/hdf5_export.hpp has the layout). Reads the run, changes nothing in it but the
// output file.
//
// The writer is a program of its own, polydem-export-hdf5 (export_hdf5_main.cpp), built
// and installed next to polydem and run from the folder of this executable
// (/proc/self/exe), so that polydem itself does not link libhdf5: linked in, libhdf5
// and its dependencies (libcurl, libssl, krb5; 63 shared libraries against 33) were
// loaded by every start and doubled `polydem bench`'s baseline resident set. Its exit
// status and messages are polydem's (it maps errors as main.cpp does) and pass through.
//
// Rejected: a MODULE library loaded with dlopen. The writer reads world states and run
// directories, so the module would need either its own copy of the engine and io
// (compiled position-independent, with its own FileError and FormatError, so that no
// exception could cross the entry point) or polydem exporting all its symbols for the
// module to bind to. A process boundary needs neither: its interface is argv, the exit
// status and stderr.
#include "commands.hpp"

#include "io/config_error.hpp"

#include <polydem/error.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

extern char** environ;

namespace polydem::app {
namespace {

constexpr const char* kExporterName = "polydem-export-hdf5";

/// The exporter beside this executable, the same in the build tree and an installation.
std::filesystem::path exporterPath() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error)
    throw RunFailure(std::string("cannot find ") + kExporterName + ": /proc/self/exe cannot be read (" +
                     error.message() + ")");
  return self.parent_path() / kExporterName;
}

}  // namespace

int exportCommand(const ExportArguments& args) {
  if (!args.hdf5) throw ConfigError("export needs a format: --hdf5 (the only one so far)");
  // A missing exporter is an incomplete installation, not bad input: a run failure.
  const std::filesystem::path exporter = exporterPath();
  if (::access(exporter.c_str(), X_OK) != 0)
    throw RunFailure(exporter.string() + ": the HDF5 exporter is missing or not executable (" +
                     std::strerror(errno) + "); it is built and installed beside polydem");
  // The exporter opens the run directory itself (and holds its lock); an empty OUT
  // means DIR/run.h5.
  std::string program = exporter.string(), directory = args.directory, out = args.out;
  char* argv[] = {program.data(), directory.data(), out.data(), nullptr};
  pid_t pid = 0;
  const int spawnError = ::posix_spawn(&pid, program.c_str(), nullptr, nullptr, argv, environ);
  if (spawnError != 0)
    throw RunFailure(program + ": the HDF5 exporter cannot be started (" + std::strerror(spawnError) + ")");
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw RunFailure(program + ": lost the HDF5 exporter (" + std::strerror(errno) + ")");
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    // Its own statuses, with its message already on stderr.
    if (code == kExitOk || code == kExitFailure || code == kExitUserError) return code;
    // 127: the dynamic loader could not start it, and said why just above.
    throw RunFailure(
        program + " did not run (exit status " + std::to_string(code) + ")" +
        (code == 127 ? ": a shared library it needs, libhdf5 or one of its own, is missing" : ""));
  }
  throw RunFailure(program + " was killed by signal " + std::to_string(WTERMSIG(status)));
}

}  // namespace polydem::app
