// Provenance: which polydem wrote a file. The version is CMake's project(VERSION); the
// commit is `git describe --always --dirty` of the source tree when it was built
// ("unknown" for a build outside a git work tree, such as a release tarball).
//
// Both come from one generated source (build/.../generated/version.cpp, written by
// cmake/PolydemVersion.cmake at every build and rewritten only when the commit changes),
// not from a header or a compile definition: a new commit then recompiles one file and
// relinks, instead of rebuilding everything that includes the version.
//
// Written into: `polydem --version`, the first line of run.log, a comment line at the
// top of run.toml, summary.json ("polydem_version", "polydem_commit") and every PNG
// figure (a tEXt chunk "Software"). Never into pullout.csv or boxes.csv: their bytes are
// the golden tests' and must not depend on the build.
#pragma once

#include <string>

namespace polydem {

/// "0.1.0": the project version.
const char* polydemVersion();
/// "bcb6c8a", "v0.1.0-3-gbcb6c8a-dirty", or "unknown".
const char* polydemCommit();
/// "polydem 0.1.0 (commit bcb6c8a)": the one-line form every output uses.
inline std::string polydemProvenance() {
  return std::string("polydem ") + polydemVersion() + " (commit " + polydemCommit() + ")";
}

}  // namespace polydem
