// `polydem export DIR --hdf5 [--out FILE.h5]`: a run directory as one HDF5 file
// (io/hdf5_export.hpp has the layout). Reads the run, changes nothing in it but the
// output file.
#include "commands.hpp"

#include "io/config_error.hpp"
#include "io/files.hpp"
#include "io/hdf5_export.hpp"

#include <cstdio>

namespace polydem::app {

int exportCommand(const ExportArguments& args) {
  if (!args.hdf5) throw ConfigError("export needs a format: --hdf5 (the only one so far)");
  // open() refuses a missing folder and one without run.toml, naming it, and holds the
  // run's lock so that a run still writing is not exported half-way.
  RunDirectory dir = RunDirectory::open(args.directory);
  const std::filesystem::path out =
      args.out.empty() ? dir.root() / "run.h5" : std::filesystem::path(args.out);
  const Hdf5ExportCounts counts = exportRunHdf5(dir, out);
  std::printf("%s: %zu pullout rows, %zu box rows, %zu field tables, %zu snapshots\n", out.string().c_str(),
              counts.pulloutRows, counts.boxRows, counts.fieldTables, counts.snapshots);
  return kExitOk;
}

}  // namespace polydem::app
