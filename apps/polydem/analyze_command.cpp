// `polydem analyze`: the force-curve analysis, on a run directory or on a measured
// force-displacement record (a load cell's), by the same code.
#include "checkpoint_choice.hpp"
#include "commands.hpp"
#include "run_figures.hpp"

#include "analysis/force_curve.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/pullout_measurements.hpp"
#include "world/byte_stream.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <cstdio>

namespace polydem::app {

namespace {

/// Every snapshot world state in snapshots/, read and checked before anything is
/// written: a damaged one refuses the whole analysis (FileError naming it), so that
/// nothing of the run directory changes. Returns them in order, as files.
std::vector<std::filesystem::path> checkedSnapshotStates(const RunDirectory& dir) {
  const std::vector<std::filesystem::path> states = dir.snapshotStates();
  for (const std::filesystem::path& path : states) {
    const std::vector<char> bytes = readFile(path);
    try {
      (void)World::deserialize(bytes.data(), bytes.size(), 1);
    } catch (const FormatError& e) {
      throw FileError(path.string() + ": cannot analyse this snapshot: " + e.what() +
                      ". Move it out of snapshots/ to analyse the others.");
    }
  }
  return states;
}

/// Cone angle, boxes and the step fields again from the world states in snapshots/,
/// into reanalysis/ (the run's own fields/ and boxes.csv were measured at the exact
/// record times and stay as they are). Snapshots before the pull are skipped.
void reanalyseSnapshots(const RunDirectory& dir, const RunConfig& config, const Pullout& run,
                        const std::vector<std::filesystem::path>& states) {
  const std::uint32_t plate = run.plateTag();
  const double plateStartY = run.world().body(plate).position.y - run.pullDisplacement();
  const std::filesystem::path out = dir.root() / "reanalysis";
  std::filesystem::create_directories(out);
  PulloutMeasurements measurements(config, out / "fields");
  measurements.setFieldStepHook(
      [&config, &out](const World& world, std::uint32_t plateTag, const std::string& step, double dh) {
        drawStepFigures(world, plateTag, config, step, dh, out / "figures");
      });
  std::string alpha = "time_s,dh_m,alpha_deg\n";
  std::string boxes = std::string(PulloutMeasurements::kBoxesHeader) + "\n";
  std::size_t used = 0;
  for (const std::filesystem::path& path : states) {
    const std::vector<char> bytes = readFile(path);
    std::optional<World> world;
    try {
      world.emplace(World::deserialize(bytes.data(), bytes.size(), 1));
    } catch (const FormatError& e) {
      throw FileError(path.string() + ": " + e.what());  // changed since it was checked
    }
    const std::vector<std::uint32_t> tags = world->tags();
    if (std::find(tags.begin(), tags.end(), plate) == tags.end()) continue;  // before the plate was laid
    const BodyState p = world->body(plate);
    if (p.motion != Motion::Driven) continue;  // not this run's plate
    PulloutRecord record;
    record.dh = p.position.y - plateStartY;
    if (p.velocity.y == 0.0 && !(record.dh > 0.0)) continue;  // deposition or relaxation
    record.time = config.plate.velocity != 0.0 ? record.dh / config.plate.velocity : 0.0;
    measurements.measure(*world, plate, record);
    char line[96];
    std::snprintf(line, sizeof(line), "%.9g,%.9g,", record.time, record.dh);
    alpha += line;
    if (std::isfinite(record.alphaDeg)) {
      std::snprintf(line, sizeof(line), "%.6g", record.alphaDeg);
      alpha += line;
    }
    alpha += "\n";
    for (const std::string& row : measurements.takeBoxRows()) boxes += row + "\n";
    ++used;
  }
  writeFileAtomically(out / "alpha.csv", alpha);
  writeFileAtomically(out / "boxes.csv", boxes);
  std::fprintf(stderr, "polydem analyze: %zu snapshots of the pull re-analysed into %s\n", used, out.c_str());
}

}  // namespace

int analyzeCommand(const std::string& directory, const std::vector<std::string>& overrides) {
  RunDirectory dir = RunDirectory::open(directory);
  RunConfig config = loadRunConfig(dir);
  for (const std::string& assignment : overrides) {
    if (!assignment.starts_with("analysis."))
      throw ConfigError("analyze --set " + assignment + ": only analysis.* keys can change after the run");
    applyOverride(config, assignment);
  }
  validateConfig(config);
  // Everything read and checked first: a damaged file changes nothing.
  LoadedCheckpoint loaded = loadNewestCheckpoint(dir, config, 1);
  const Pullout& run = loaded.run;
  if (run.records().size() < 2) throw FileError(directory + ": the pull has not started; nothing to analyse");
  const std::vector<std::filesystem::path> states = checkedSnapshotStates(dir);
  const ForceCurveReport report =
      analyseRecords(run.records(), config.plate.width, config.analysis.smoothingWindowFraction);
  dir.writeSummary(finishedSummary(run, config, 1), run.records(), &report);
  drawRunFigures(run.records(), report, dir.root() / "boxes.csv", dir.root() / "figures");
  // run.log has these from the run itself; here they go to the terminal only.
  for (const std::string& line : fewGrainWarnings(readBoxesCsv(dir.root() / "boxes.csv")))
    std::fprintf(stderr, "polydem analyze: %s\n", line.c_str());
  reanalyseSnapshots(dir, config, run, states);
  std::printf("%s\n", forceCurveJson(report, 0).c_str());
  return kExitOk;
}

int analyzeForceCsvCommand(const std::string& file, double plateWidth) {
  ForceCurve curve;
  try {
    curve = readForceCsv(file);
  } catch (const AnalysisInputError& e) {
    throw FileError(e.what());
  }
  if (curve.dh.size() < 2) throw FileError(file + ": fewer than two samples");
  const ForceCurveReport report = analyseForceCurve(curve.dh, curve.force, paperLinearFitRange(plateWidth));
  std::printf("%s\n", forceCurveJson(report, 0).c_str());
  return kExitOk;
}

}  // namespace polydem::app
