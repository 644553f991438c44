// polydem-export-hdf5 DIRECTORY [OUT]: the HDF5 writer behind `polydem export DIR --hdf5
// [--out OUT]` (formats/hdf5_export.hpp has the layout), which runs it from the folder of its
// own executable (export_command.cpp). An empty or missing OUT means DIRECTORY/run.h5.
//
// A program of its own so that only it links libhdf5: linked into polydem, libhdf5 and
// what it pulls in (libcurl, libssl, krb5: 63 shared libraries against 33) were loaded by
// every start of polydem and doubled the resident set of `polydem bench` before it had
// done anything (6.7 MB to 12.9 MB).
//
// Errors map to the exit statuses of polydem/error.hpp, with polydem's own wording, so
// that `polydem export` can pass the status and the message on unchanged.
#include "formats/hdf5_export.hpp"
#include "io/run_directory.hpp"

#include <polydem/error.hpp>

#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>

int main(int argc, char** argv) {
  using polydem::kExitFailure, polydem::kExitOk, polydem::kExitUserError;
  // As polydem: a full disk is an error to report (EFBIG), not a signal that kills.
  std::signal(SIGXFSZ, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);
  if (argc < 2 || argc > 3 || argv[1][0] == '\0') {
    std::fprintf(stderr,
                 "usage: polydem-export-hdf5 DIRECTORY [OUT.h5]\n"
                 "  the HDF5 export of a run directory; run by `polydem export DIRECTORY --hdf5`\n");
    return kExitUserError;
  }
  return polydem::exitStatusOf([&] {
    // open() refuses a missing folder and one without run.toml, naming it, and holds the
    // run's lock so that a run still writing is not exported half-way.
    const polydem::RunDirectory dir = polydem::RunDirectory::open(argv[1]);
    const bool outGiven = argc == 3 && argv[2][0] != '\0';
    const std::filesystem::path out = outGiven ? std::filesystem::path(argv[2]) : dir.root() / "run.h5";
    const polydem::Hdf5ExportCounts counts = polydem::exportRunHdf5(dir.root(), out);
    std::printf("%s: %zu pullout rows, %zu box rows, %zu field tables, %zu snapshots\n", out.string().c_str(),
                counts.pulloutRows, counts.boxRows, counts.fieldTables, counts.snapshots);
    return kExitOk;
  });
}
