// polydem command line. Only argument handling lives here; everything else is in the
// library. User errors (bad configuration, missing files) exit with status 2 and a
// message naming the key or file; nothing is run or overwritten.
#include "commands.hpp"
#include "ranks.hpp"

#include "figures/figures.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "parallel/communicator.hpp"
#include "version/version.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace {

/// A whole number of at least `least`, refused with the option's own range (CLI11's
/// NonNegativeNumber writes its upper end as the largest double, 309 digits).
CLI::Validator atLeast(long long least, const std::string& meaning) {
  return CLI::Validator(
      [least, meaning](std::string& text) -> std::string {
        long long value = 0;
        std::size_t used = 0;
        try {
          value = std::stoll(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != text.size() || value < least)
          return "'" + text + "' is not a whole number >= " + std::to_string(least) + meaning;
        return {};
      },
      "INT>=" + std::to_string(least));
}

/// A number above zero (CLI11's PositiveNumber writes its range with the largest double).
CLI::Validator aboveZero() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<double> value = polydem::app::wholeNumber(text);
        if (!value || !(*value > 0.0)) return "'" + text + "' is not a number > 0";
        return {};
      },
      "NUMBER>0");
}

/// The command's usage on stderr and the user-error status: what a bare command gets.
int usage(const CLI::App& command, const char* missing) {
  std::fputs(command.help().c_str(), stderr);
  if (missing != nullptr) std::fprintf(stderr, "\npolydem: error: %s\n", missing);
  return polydem::kExitUserError;
}

/// A number as a help text quotes it ("%g").
std::string helpNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

/// --plate-width's help, built from the constants the analysis uses, so that it cannot
/// drift from them.
std::string plateWidthHelp() {
  using namespace polydem;
  return "with --force-csv: plate width w (m, default " + helpNumber(kPaperPlateWidth) +
         ", the paper's) that scales the fit range [" + helpNumber(kPaperFitLo) + ", " +
         helpNumber(kPaperFitHi) + "] m x w/" + helpNumber(kPaperPlateWidth) + " and the smoothing window (" +
         helpNumber(kPulloutWindowGrowth) + " dh within [w/" + helpNumber(kPulloutMinWindowDivisor) + ", w/" +
         helpNumber(kPulloutMaxWindowDivisor) + "])";
}

}  // namespace

namespace {

/// The command line proper, on the ranks that run the command (ranks.hpp).
int commandLine(int argc, char** argv) {
  using namespace polydem::app;
  using polydem::kExitUserError;
  CLI::App app{"polydem: two-dimensional polygonal discrete element simulator (plate pullout and more)"};
  app.set_version_flag("--version", polydem::polydemProvenance(),
                       "print the version and the commit polydem was built from");
  app.require_subcommand(0, 1);

  RunArguments runArgs;
  CLI::App* run = app.add_subcommand("run", "run a pullout job or a scene into a run directory");
  run->add_option(
      "config", runArgs.configFile,
      "configuration file (TOML; may name its preset in [run] preset), or a scene file (a [scene] "
      "table, docs/scenes.md)");
  run->add_option("--preset", runArgs.preset, "start from a preset (see `polydem presets`)");
  run->add_option("--set", runArgs.overrides, "override one key, e.g. --set contact.mu=0.25 (repeatable)")
      ->allow_extra_args(false);
  run->add_option("--out", runArgs.out, "run directory (default out/<preset>, for a scene out/<file name>)");
  run->add_option("--threads", runArgs.threads, "threads (default: all cores)")
      ->check(atLeast(0, " (0: all cores)"));
  run->add_flag("--force", runArgs.force, "overwrite an existing run directory");

  ResumeArguments resumeArgs;
  CLI::App* resume = app.add_subcommand("resume", "continue a stopped run from its newest checkpoint");
  resume->add_option("directory", resumeArgs.directory, "run directory");
  resume->add_option("--threads", resumeArgs.threads, "threads (default: all cores)")
      ->check(atLeast(0, " (0: all cores)"));
  resume
      ->add_option("--set", resumeArgs.overrides,
                   "change a key of run.toml and continue with it, e.g. --set time.dt=1e-6 after a blow-up "
                   "(time.*, contact.*, health.*, output.*, analysis.*; repeatable)")
      ->allow_extra_args(false);

  CLI::App* presets = app.add_subcommand("presets", "list the presets, or show what one sets");
  std::string presetToShow;
  presets->add_option("--show", presetToShow, "print the keys NAME sets on the defaults, as TOML");
  std::string configPreset;
  std::vector<std::string> configOverrides;
  bool configReferenceWanted = false;
  CLI::App* config = app.add_subcommand(
      "config", "print a preset with every key resolved (as run.toml), or the reference of every key");
  config->add_option("--preset", configPreset, "the preset to print (default: default)");
  config->add_option("--set", configOverrides, "override a key, KEY=VALUE (repeatable)");
  config->add_flag("--reference", configReferenceWanted,
                   "every key with unit, allowed values, default, meaning (Markdown)");

  std::string scenePreset;
  std::vector<std::string> sceneOverrides;
  CLI::App* scene = app.add_subcommand(
      "scene", "print a preset's pullout as a scene file (bodies, protocol, records); `polydem run` runs it");
  scene->add_option("--preset", scenePreset, "the preset (default: default)");
  scene->add_option("--set", sceneOverrides,
                    "override a key of the pullout's configuration, KEY=VALUE (repeatable)");

  std::string analyzeDirectory;
  ForceCsvArguments forceCsvArgs;
  CLI::App* analyze =
      app.add_subcommand("analyze", "force-curve phases and linear fit of a run, or of a measured curve");
  analyze->add_option("directory", analyzeDirectory, "run directory: results go into its summary.json");
  analyze->add_option("--force-csv", forceCsvArgs.file,
                      "a measured force-displacement CSV (or a pullout.csv) whose header names the columns "
                      "with their units, e.g. dh_mm,force_kN (" +
                          polydem::forceCsvUnits() + "); delimited by ',', ';', tabs or blanks");
  std::vector<std::string> analyzeOverrides;
  analyze
      ->add_option("--set", analyzeOverrides,
                   "override an analysis key (recorded in a run directory's run.toml), "
                   "e.g. --set analysis.smoothing_window_fraction=0.2")
      ->allow_extra_args(false);
  CLI::Option* plateWidthOption =
      analyze->add_option("--plate-width", forceCsvArgs.plateWidth, plateWidthHelp())->check(aboveZero());
  CLI::Option* fitRangeOption = analyze->add_option(
      "--fit-range", forceCsvArgs.fitRange, "with --force-csv: the linear fit's dh range LO:HI in metres");
  CLI::Option* columnsOption = analyze->add_option(
      "--columns", forceCsvArgs.columns,
      "with --force-csv: the header names of the dh and the force column of a wider file, DH,FORCE "
      "(e.g. dh_mm,force_kN)");
  CLI::Option* analyzeOutOption =
      analyze->add_option("--out", forceCsvArgs.out,
                          "with --force-csv: folder for force_displacement.png (default: the file's folder)");

  ReportArguments reportArgs;
  CLI::App* report = app.add_subcommand(
      "report",
      "one self-contained HTML page of runs or sweeps: settings, results, figures, the pullout animated");
  report->add_option("directories", reportArgs.directories, "run or sweep directories")->required();
  report->add_option("--out", reportArgs.out, "the page (default DIR/report.html for one directory)");
  report->add_option("--frames", reportArgs.frames, "at most this many frames of the animation (default 40)")
      ->check(CLI::Range(2, 100000));
  report->add_flag("--no-video", reportArgs.noVideo, "no animation (faster)");

  std::vector<std::string> compareDirectories;
  std::string compareOut = "compare";
  CLI::App* compare =
      app.add_subcommand("compare", "overlay the force curves and cone angles of several runs");
  compare->add_option("directories", compareDirectories, "run directories")->required();
  compare->add_option("--out", compareOut, "folder for the figures (default compare)");
  std::vector<std::string> compareLabels;
  compare
      ->add_option(
          "--label", compareLabels,
          "a key whose value per run the legend shows, e.g. --label contact.mu (repeatable; default: "
          "the settings that differ)")
      ->allow_extra_args(false);

  SweepArguments sweepArgs;
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "a grid of runs over lists of values (e.g. contact.mu), one run directory each, with sweep.csv, "
      "sweep.md and overlay figures; resumes after a stop");
  sweep->add_option("config", sweepArgs.configFile, "configuration file (TOML), as for `polydem run`");
  sweep->add_option("--preset", sweepArgs.preset, "start from a preset (see `polydem presets`)");
  sweep
      ->add_option(
          "--set", sweepArgs.sets,
          "KEY=V1,V2,... a list of values to sweep (several lists make a grid), or KEY=VALUE for every "
          "run (repeatable)")
      ->allow_extra_args(false);
  CLI::Option* seedsOption = sweep->add_option("--seeds", sweepArgs.seeds,
                                               "a list of run.seed values, e.g. 1,2,3 (the innermost axis)");
  sweep->add_option(
      "--out", sweepArgs.out,
      "the sweep's folder (required): a run directory per point, sweep.csv, sweep.md, figures/");
  sweep->add_option(
      "--part", sweepArgs.part,
      "K/N: run only the K-th of N shares of the points (point i when i mod N = K-1), e.g. for a job "
      "array");
  sweep->add_option("--threads", sweepArgs.threads, "threads per run (default: all cores)")
      ->check(atLeast(0, " (0: all cores)"));
  sweep
      ->add_option("--ranks-per-run", sweepArgs.ranksPerRun,
                   "K: under mpirun -np N, N/K groups of K ranks, each running its share of the points "
                   "(point i in group i mod N/K) with each point's steps shared out over its K ranks")
      ->check(atLeast(1, ""));

  BenchArguments benchArgs;
  CLI::App* bench = app.add_subcommand(
      "bench", "time the step on a dense deposited bed, or with --preset the job a user runs; prints CSV");
  CLI::Option* benchGrains =
      bench->add_option("--grains", benchArgs.grains, "grains in the bed")->check(atLeast(1, ""));
  bench->add_option("--threads", benchArgs.threads, "threads (default: all cores)")
      ->check(atLeast(0, " (0: all cores)"));
  CLI::Option* benchSteps = bench
                                ->add_option("--steps", benchArgs.steps,
                                             "timed steps (default 200; of the pull with --preset, 20000)")
                                ->check(atLeast(1, ""));
  CLI::Option* benchSeconds =
      bench
          ->add_option("--seconds", benchArgs.seconds,
                       "instead of --steps: as many steps as last about this long at the warm-up's pace")
          ->check(aboveZero())
          ->excludes(benchSteps);
  CLI::Option* benchWarmup =
      bench->add_option("--warmup", benchArgs.warmup, "untimed steps before the timed ones (default 100)")
          ->check(atLeast(0, ""));
  bench->add_flag("--profile", benchArgs.profile,
                  "wall time per stage of the step (ns per particle-step); with --preset also list builds");
  CLI::Option* benchNoPlate =
      bench->add_flag("!--no-plate", benchArgs.plate, "the bed alone, without the moving plate");
  CLI::Option* benchBase = bench
                               ->add_option("--base-grains", benchArgs.baseGrains,
                                            "grains of the deposited bed that is replicated")
                               ->check(CLI::Range(2, 1000000));
  CLI::Option* benchLammps = bench->add_option(
      "--write-lammps", benchArgs.lammpsFile,
      "write the bed as a LAMMPS data file (atom_style body rounded/polygon, mm-g-ms); needs --no-plate");
  CLI::Option* benchState = bench->add_option(
      "--write-state", benchArgs.stateFile,
      "after the timed steps, write the bed's world state to FILE (as snapshots' state files)");
  CLI::Option* benchPreset = bench->add_option(
      "--preset", benchArgs.preset,
      "time that preset's job instead: from its cached bed (deposited first when missing), with its records, "
      "tables, figures, snapshots and checkpoints, the pull cut to --steps; where the time went on stderr");
  for (CLI::Option* bedOnly :
       {benchGrains, benchSeconds, benchWarmup, benchNoPlate, benchBase, benchLammps, benchState})
    benchPreset->excludes(bedOnly);
  bench
      ->add_option("--out", benchArgs.out,
                   "with --preset: keep the run directory here (default: a temporary one)")
      ->needs(benchPreset);

  ExportArguments exportArgs;
  CLI::App* exportRun = app.add_subcommand(
      "export", "write a run directory as one HDF5 file (pullout, boxes, fields, snapshots; docs/export.md)");
  exportRun->add_option("directory", exportArgs.directory, "run directory")->required();
  exportRun->add_flag("--hdf5", exportArgs.hdf5, "HDF5 (the only format; required)");
  exportRun->add_option("--out", exportArgs.out,
                        "output file (default DIR/run.h5; an existing one is replaced)");

  // A full disk or a file-size limit must be an error polydem reports (write fails
  // with EFBIG), not a signal that kills the run; likewise a closed pipe on stderr.
  std::signal(SIGXFSZ, SIG_IGN);
  std::signal(SIGPIPE, SIG_IGN);
  // A bare `polydem` prints its usage, as every tool of the field does, and an unknown
  // command is named with the commands there are (CLI11 would say only that one is
  // required, or that the word was not expected).
  if (argc < 2) return usage(app, "give a command; `polydem COMMAND --help` tells more");
  if (argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* command : app.get_subcommands({})) {
      known = known || command->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + command->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "polydem: error: unknown command '%s'; the commands are: %s\n", argv[1],
                   names.c_str());
      return kExitUserError;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::fprintf(stderr, "polydem: error: %s\n(`polydem COMMAND --help` lists a command's options)\n",
                 e.what());
    return kExitUserError;
  }
  return polydem::exitStatusOf([&]() -> int {
    if (run->parsed()) {
      if (runArgs.configFile.empty() && runArgs.preset.empty())
        return usage(*run, "run needs what to run: --preset NAME (`polydem presets` lists them) or a file");
      return runCommand(runArgs);
    }
    if (resume->parsed()) {
      if (resumeArgs.directory.empty()) return usage(*resume, "resume needs the run directory to continue");
      return resumeCommand(resumeArgs);
    }
    if (presets->parsed()) return presetsCommand(presetToShow);
    if (config->parsed()) return configCommand(configPreset, configOverrides, configReferenceWanted);
    if (scene->parsed()) return sceneCommand(scenePreset, sceneOverrides);
    if (analyze->parsed()) {
      if (analyzeDirectory.empty() == forceCsvArgs.file.empty()) {
        std::fprintf(stderr, "polydem: error: analyze needs either a run directory or --force-csv FILE\n");
        return kExitUserError;
      }
      if (forceCsvArgs.file.empty()) {
        // A run directory's plate width, fit range and folders come from its run.toml.
        for (const CLI::Option* option : {plateWidthOption, fitRangeOption, columnsOption, analyzeOutOption})
          if (option->count() > 0) {
            std::fprintf(stderr,
                         "polydem: error: analyze %s applies only with --force-csv; a run directory's "
                         "analysis follows its run.toml (change analysis.* keys with --set)\n",
                         option->get_name().c_str());
            return kExitUserError;
          }
        return analyzeCommand(analyzeDirectory, analyzeOverrides);
      }
      forceCsvArgs.overrides = analyzeOverrides;
      forceCsvArgs.plateWidthGiven = plateWidthOption->count() > 0;
      return analyzeForceCsvCommand(forceCsvArgs);
    }
    if (bench->parsed())
      return benchArgs.preset.empty() ? benchCommand(benchArgs) : benchPresetCommand(benchArgs);
    if (exportRun->parsed()) return exportCommand(exportArgs);
    if (compare->parsed()) return compareCommand(compareDirectories, compareOut, compareLabels);
    if (report->parsed()) return reportCommand(reportArgs);
    if (sweep->parsed()) {
      sweepArgs.seedsGiven = seedsOption->count() > 0;
      return sweepCommand(sweepArgs);
    }
    return usage(app, "give a command; `polydem COMMAND --help` tells more");
  });
}

}  // namespace

int main(int argc, char** argv) {
  // Under mpirun, which ranks run the command and which only take their share of its
  // steps (apps/polydem/ranks.hpp).
  polydem::Communicator::initialize(argc, argv);
  const int status = polydem::app::runRanks(argc, argv, [&] { return commandLine(argc, argv); });
  polydem::Communicator::finalize();
  return status;
}
