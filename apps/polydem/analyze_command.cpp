// `polydem analyze`: the force-curve analysis, on a run directory (a pullout's, or a
// scene's with body records) or on a measured force-displacement record (a load cell's),
// by the same code.
#include "commands.hpp"
#include "run_figures.hpp"

#include "analysis/force_curve.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/scene_toml.hpp"
#include "io/summary_json.hpp"
#include "measure/record_measurements.hpp"
#include "run/checkpoint_choice.hpp"
#include "run/scenario_job.hpp"
#include "world/byte_stream.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include <cstdio>

namespace polydem::app {

namespace {

/// A run whose body records analyze reads, a pullout's or a scene's: its state at the
/// newest checkpoint, the recorded body and the settings its records were measured with.
struct RecordedRun {
  const ScenarioRun& run;
  std::uint32_t body;  ///< tag of the recorded driven body (the pullout's plate)
  RecordSettings settings;
  bool writeReport = false;  ///< report.html after the figures (a pullout's output.report)
};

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

/// Removes what an earlier re-analysis wrote into reanalysis/fields and
/// reanalysis/figures (step fields, their index, step figures, the roses and the box
/// locations), and nothing else: a
/// step that this analysis does not reach (other analysis.field_steps_dh, fewer
/// snapshots) must not leave the files of an earlier one behind. Returns the count.
std::size_t removeOldStepOutputs(const std::filesystem::path& out) {
  auto isStepField = [](const std::string& name) {
    if (name == "steps.csv") return true;
    if (!name.starts_with("step-")) return false;
    for (const char* kind : {"-porosity.csv", "-grains.csv", "-chains.csv", "-box-forces.csv"})
      if (name.ends_with(kind)) return true;
    return false;
  };
  auto isStepFigure = [](const std::string& name) {
    // Each figure is a PNG with its PDF and SVG (figures/figures.hpp): all three go.
    if (!name.ends_with(".png") && !name.ends_with(".pdf") && !name.ends_with(".svg")) return false;
    if (name.starts_with("box_locations.") || name.starts_with("rose_box_") ||
        name.starts_with("fields_steps."))
      return true;
    for (const char* kind : {"porosity_step_", "velocity_step_", "rotation_step_"})
      if (name.starts_with(kind)) return true;
    return false;
  };
  std::size_t removed = 0;
  std::error_code error;
  for (const auto& [folder, owned] :
       {std::pair{out / "fields", +isStepField}, std::pair{out / "figures", +isStepFigure}}) {
    if (!std::filesystem::is_directory(folder, error)) continue;
    std::vector<std::filesystem::path> old;
    for (const auto& entry : std::filesystem::directory_iterator(folder, error))
      if (entry.is_regular_file(error) && owned(entry.path().filename().string()))
        old.push_back(entry.path());
    for (const std::filesystem::path& path : old) {
      if (!std::filesystem::remove(path, error) && error)
        throw FileError(path.string() +
                        ": cannot remove the file of an earlier analysis: " + error.message());
      ++removed;
    }
  }
  return removed;
}

/// Cone angle, boxes and the step fields again from the world states in snapshots/,
/// into reanalysis/ (the run's own fields/ and boxes.csv were measured at the exact
/// record times and stay as they are). Snapshots before the pull (the records' start)
/// are skipped. Times and dh are those of each state, on the pull's clock; rotations are
/// measured from the grains' angles at the start of the pull, which the checkpoint holds.
std::size_t reanalyseSnapshots(const RecordedRun& recorded, const std::vector<std::filesystem::path>& states,
                               const std::filesystem::path& out) {
  const RecordSettings& settings = recorded.settings;
  const ScenarioRun& run = recorded.run;
  const std::uint32_t plate = recorded.body;
  const double plateStartY = run.recordStartHeight();
  std::filesystem::create_directories(out);
  RecordMeasurements measurements(settings, out / "fields");
  measurements.setRotationReference(&run.rotationReference());
  std::string alpha = std::string("time_s,dh_m,") + kAlphaColumns + "\n";
  std::string boxes = std::string(kBoxesHeader) + "\n";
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
    if (p.motion != Motion::Driven) continue;                 // not this run's plate
    if (!(world->time() >= run.recordStartTime())) continue;  // deposition or relaxation
    DrivenBodyRecord record;
    record.dh = p.position.y - plateStartY;
    record.time = world->time() - run.recordStartTime();
    measurements.measure(*world, plate, record, run.recordedBodyVelocity(record.time));
    char line[96];
    std::snprintf(line, sizeof(line), "%.9g,%.9g,", record.time, record.dh);
    alpha += line + formatAlphaCells(record) + "\n";
    for (const std::string& row : measurements.takeBoxRows()) boxes += row + "\n";
    // The figures of the steps this state reached, from their files, as the run draws them.
    for (const FieldStep& step : measurements.takeFieldSteps()) {
      const StepFigureInput input{
          *world, plate, settings, step, record.dh, run.rotationReference(), out / "fields", out / "figures"};
      if (step.name == kPullStartStep)
        drawPullStartFigures(input);
      else
        drawStepFigures(input);
    }
    ++used;
  }
  writeFileAtomically(out / "alpha.csv", alpha);
  writeFileAtomically(out / "boxes.csv", boxes);
  return used;
}

/// A warning on stderr when the linear fit rests on few samples: its errors are then
/// unreliable, or it has none.
void warnAboutFewFitPoints(const ForceCurveReport& report) {
  if (report.fit.points >= kFewFitPoints) return;
  std::fprintf(stderr,
               "polydem analyze: warning: the linear fit over dh in [%g, %g] m rests on %zu samples (fewer "
               "than %zu); its slope and errors are unreliable%s\n",
               report.fitRange.lo, report.fitRange.hi, report.fit.points, kFewFitPoints,
               report.fit.points < 3 ? " (no errors with fewer than 3)" : "");
}

/// The force curve's phases and fit into summary.json (by `writeSummary`, given the
/// report), figures/ from the records and reanalysis/ from `states`: the analysis of a
/// run's body records, the same for a pullout and a scene. Everything is read and checked
/// before: this writes.
int analyseRecordedRun(RunDirectory& dir, const RecordedRun& recorded,
                       const std::vector<std::filesystem::path>& states,
                       const std::function<void(const ForceCurveReport&)>& writeSummary) {
  const RecordSettings& settings = recorded.settings;
  const std::vector<DrivenBodyRecord>& records = recorded.run.records();
  const ForceCurveReport report =
      analyseRecords(records, settings.plateWidth, settings.analysis.smoothingWindowFraction);
  warnAboutFewFitPoints(report);
  writeSummary(report);
  drawRunFigures(records, report, settings, dir.root() / "boxes.csv", dir.root() / "fields",
                 dir.root() / "figures");
  // run.log has these from the run itself; here they go to the terminal only.
  for (const std::string& line : fewGrainWarnings(readBoxesCsv(dir.root() / "boxes.csv")))
    std::fprintf(stderr, "polydem analyze: %s\n", line.c_str());
  const std::filesystem::path out = dir.root() / "reanalysis";
  const std::size_t removed = removeOldStepOutputs(out);
  const std::size_t used = reanalyseSnapshots(recorded, states, out);
  drawRoseFigures(settings, out / "fields", out / "figures");
  dir.log("polydem analyze: summary.json and figures/ recomputed; " + std::to_string(used) +
          " snapshots of the pull re-analysed into reanalysis/ (" + std::to_string(removed) +
          " step files of an earlier analysis removed)");
  if (recorded.writeReport) writeReportOrWarn(dir.root());
  std::fprintf(stderr, "polydem analyze: %zu snapshots of the pull re-analysed into %s\n", used, out.c_str());
  std::printf("%s\n", forceCurveJson(report).dump(2).c_str());
  return kExitOk;
}

/// `polydem analyze DIR` of a scene's run: its body records as a pullout's are, with the
/// settings they were measured with (bodyRecordSettings); `overrides` change [analysis].
int analyzeScene(RunDirectory& dir, const std::string& directory, const std::vector<std::string>& overrides) {
  const std::string path = dir.configPath().string();
  for (const std::string& assignment : overrides)
    if (!assignment.starts_with("analysis."))
      throw ConfigError("analyze --set " + assignment + ": only analysis.* keys can change after the run");
  const SceneConfig config = loadSceneFile(path, overrides);
  if (!config.protocol.bodyRecords)
    throw ConfigError(directory +
                      " is a scene's run without body records: analyze reads the force on a recorded driven "
                      "body (pullout.csv), which a scene makes with a [[record]] of kind \"body\" "
                      "(docs/scenes.md)");
  // Everything read and checked first: a damaged file changes nothing.
  const LoadedRun<Scene> loaded = loadNewestRun<Scene>(dir, config, 1);
  const Scene& scene = loaded.run;
  if (scene.records().size() < 2)
    throw FileError(directory + ": the body records have not started; nothing to analyse");
  const std::vector<std::filesystem::path> states = checkedSnapshotStates(dir);
  // The changed analysis settings go into run.toml, as for a pullout.
  if (const std::string configAfter = writeScene(config);
      !overrides.empty() && configAfter != readConfigText(path)) {
    dir.writeConfig(configAfter);
    for (const std::string& assignment : overrides)
      dir.log("polydem analyze --set " + assignment + ": run.toml updated");
  }
  const std::uint32_t body = scene.drivenTags()[config.protocol.bodyRecords->driven];
  return analyseRecordedRun(dir, {scene.scenarioRun(), body, bodyRecordSettings(config)}, states,
                            [&](const ForceCurveReport& report) {
                              writeSceneSummary(dir.root(), scene, 1, scene.wallSeconds(), scene.done(),
                                                &report);
                            });
}

}  // namespace

int analyzeCommand(const std::string& directory, const std::vector<std::string>& overrides) {
  RunDirectory dir = RunDirectory::open(directory);
  if (isSceneText(readConfigText(dir.configPath().string()), dir.configPath().string()))
    return analyzeScene(dir, directory, overrides);
  PulloutConfig config = loadResolvedConfigFile(dir.configPath().string());
  const std::string configBefore = writeConfig(config);
  for (const std::string& assignment : overrides) {
    if (!assignment.starts_with("analysis."))
      throw ConfigError("analyze --set " + assignment + ": only analysis.* keys can change after the run");
    applyOverride(config, assignment);
  }
  validateConfig(config);
  // Everything read and checked first: a damaged file changes nothing.
  const LoadedRun<Pullout> loaded = loadNewestRun<Pullout>(dir, config, 1);
  const Pullout& run = loaded.run;
  if (run.records().size() < 2) throw FileError(directory + ": the pull has not started; nothing to analyse");
  const std::vector<std::filesystem::path> states = checkedSnapshotStates(dir);
  // Everything is read and checked: from here on the run directory may change. The
  // changed analysis settings go into run.toml, so that its results and its settings
  // agree (and a resume continues with them).
  if (const std::string configAfter = writeConfig(config); configAfter != configBefore) {
    dir.writeConfig(configAfter);
    for (const std::string& assignment : overrides)
      dir.log("polydem analyze --set " + assignment + ": run.toml updated");
  }
  return analyseRecordedRun(
      dir, {run.scenarioRun(), run.plateTag(), recordSettingsOf(config), config.output.report}, states,
      [&](const ForceCurveReport& report) {
        dir.writeSummary(pulloutSummary(run, 1, dir.root()), run.records(), &report);
      });
}

DhRange parseFitRange(const std::string& text) {
  const std::size_t colon = text.find(':');
  auto number = [&](const std::string& part, const char* which) {
    const std::optional<double> value = wholeNumber(part);
    if (!value || !std::isfinite(*value))
      throw ConfigError("--fit-range " + text + ": " + which + " '" + part +
                        "' is not a number; give LO:HI in metres, e.g. --fit-range 0.08:0.2");
    return *value;
  };
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos)
    throw ConfigError("--fit-range " + text + ": give LO:HI in metres, e.g. --fit-range 0.08:0.2");
  const DhRange range{number(text.substr(0, colon), "LO"), number(text.substr(colon + 1), "HI")};
  if (!(range.lo < range.hi))
    throw ConfigError("--fit-range " + text + ": LO must be smaller than HI (metres)");
  return range;
}

ForceCsvColumns parseColumns(const std::string& text) {
  const std::size_t comma = text.find(',');
  const ForceCsvColumns columns{text.substr(0, comma),
                                comma == std::string::npos ? std::string() : text.substr(comma + 1)};
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos || columns.dh.empty() ||
      columns.force.empty())
    throw ConfigError("--columns " + text +
                      ": give the header names of the dh and the force column, DH,FORCE, e.g. --columns "
                      "dh_mm,force_kN");
  if (columns.dh == columns.force)
    throw ConfigError("--columns " + text + ": dh and force must be two different columns");
  return columns;
}

int analyzeForceCsvCommand(const ForceCsvArguments& args) {
  // Options first, so that a mistake costs nothing: only what applies to a force curve.
  PulloutConfig config;
  for (const std::string& assignment : args.overrides) {
    if (!assignment.starts_with("analysis.smoothing_window_fraction"))
      throw ConfigError("analyze --force-csv --set " + assignment +
                        ": only analysis.smoothing_window_fraction applies to a force curve (the other keys "
                        "shape a run, or its snapshots' fields)");
    applyOverride(config, assignment);
  }
  validateConfig(config);
  if (!args.fitRange.empty() && args.plateWidthGiven)
    throw ConfigError("give either --fit-range or --plate-width (which scales the paper's range), not both");
  const DhRange range =
      args.fitRange.empty() ? paperLinearFitRange(args.plateWidth) : parseFitRange(args.fitRange);
  const ForceCsvColumns columns = args.columns.empty() ? ForceCsvColumns{} : parseColumns(args.columns);
  ForceCurve curve;
  try {
    curve = readForceCsv(args.file, columns);
  } catch (const AnalysisInputError& e) {
    throw FileError(e.what());
  }
  if (curve.dh.size() < 2) throw FileError(args.file + ": fewer than two samples");
  const ForceCurveReport report =
      analyseForceCurve(curve.dh, curve.force, range,
                        pulloutPhaseSettings(args.plateWidth, config.analysis.smoothingWindowFraction));
  warnAboutFewFitPoints(report);
  const std::filesystem::path folder =
      args.out.empty() ? std::filesystem::absolute(args.file).parent_path() : std::filesystem::path(args.out);
  std::error_code error;
  std::filesystem::create_directories(folder, error);
  if (error)
    throw FileError(folder.string() + ": cannot create the folder for the figure: " + error.message());
  const std::filesystem::path png = folder / "force_displacement.png";
  // The paper's steps I-V, scaled by the plate width (the default: the paper's 0.4 m).
  PulloutConfig geometry = config;
  geometry.plate.width = args.plateWidth;
  drawForceDisplacement(curve.dh, curve.force, report, png, fieldSteps(recordSettingsOf(geometry)));
  // The peak in the file's own units: a unit read wrongly shows at once.
  std::fprintf(stderr, "polydem analyze: %zu samples of %s and %s; peak %.6g %s at dh = %.6g %s; figure %s\n",
               curve.dh.size(), curve.dhColumn.c_str(), curve.forceColumn.c_str(),
               report.phases.peakForce / curve.forceToNewtons, curve.forceUnit.c_str(),
               report.phases.peakDh / curve.dhToMetres, curve.dhUnit.c_str(), png.c_str());
  std::printf("%s\n", forceCurveJson(report).dump(2).c_str());
  return kExitOk;
}

}  // namespace polydem::app
