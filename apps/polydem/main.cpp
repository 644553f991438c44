// polydem command line. Only argument handling lives here; everything else is in the library.
#include <CLI/CLI.hpp>

#include <cstdio>

int main(int argc, char** argv) {
  CLI::App app{"polydem: two-dimensional polygonal discrete element simulator"};
  app.set_version_flag("--version", "polydem 0.1.0");
  app.require_subcommand(0, 1);
  CLI11_PARSE(app, argc, argv);
  if (app.get_subcommands().empty()) {
    std::fputs(app.help().c_str(), stdout);
  }
  return 0;
}
