#include "io/scene_output.hpp"

#include "formats/csv_table.hpp"
#include "formats/scene_columns.hpp"
#include "io/files.hpp"
#include "io/run_directory.hpp"
#include "io/summary_json.hpp"
#include "version/version.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace polydem {
namespace fs = std::filesystem;
namespace {

const char* const kTableNames[] = {"trajectories.csv", "contacts.csv", "energy.csv", "driven.csv"};

bool due(long step, long interval, bool last) { return last || step % interval == 0; }

void flushOrThrow(std::ofstream& out, const fs::path& path) {
  out.flush();
  if (!out) throw FileError(path.string() + ": cannot write (disk full?)");
}

/// One line of the table of `Row` (formats/scene_columns) appended to `out`.
template <class Row>
void appendRow(std::string& out, const Row& row) {
  out += csvRow(columnsOf<Row>(), row);
  out += '\n';
}

}  // namespace

SceneOutputs SceneOutputs::create(const fs::path& root) {
  const std::string headers[] = {csvHeader(columnsOf<TrajectoryRow>()),
                                 csvHeader(columnsOf<SceneContactRow>()), csvHeader(columnsOf<EnergyRow>()),
                                 csvHeader(columnsOf<DrivenRow>())};
  for (std::size_t k = 0; k < 4; ++k) writeFileAtomically(root / kTableNames[k], headers[k] + "\n");
  SceneOutputs outputs(root);
  outputs.open(false);
  return outputs;
}

SceneOutputs SceneOutputs::resume(const fs::path& root, const std::vector<std::uint64_t>& marks,
                                  long sceneStepsAtMarks) {
  if (marks.size() != 4)
    throw FileError(root.string() + ": the checkpoint does not record the output tables");
  for (std::size_t k = 0; k < 4; ++k) {
    const fs::path path = root / kTableNames[k];
    std::error_code error;
    const std::uintmax_t size = fs::file_size(path, error);
    if (error || size < marks[k])
      throw FileError(path.string() +
                      ": shorter than when the checkpoint was written; the run directory is damaged");
    fs::resize_file(path, marks[k], error);
    if (error) throw FileError(path.string() + ": cannot cut back to the checkpoint: " + error.message());
  }
  SceneOutputs outputs(root);
  outputs.open(false);
  outputs.lastStep_ = sceneStepsAtMarks;
  return outputs;
}

void SceneOutputs::open(bool truncate) {
  const auto mode = std::ios::binary | (truncate ? std::ios::trunc : std::ios::app);
  std::ofstream* files[] = {&trajectories_, &contacts_, &energy_, &driven_};
  for (std::size_t k = 0; k < 4; ++k) {
    files[k]->open(root_ / kTableNames[k], mode);
    if (!*files[k]) throw FileError((root_ / kTableNames[k]).string() + ": cannot open for appending");
  }
}

std::vector<std::uint64_t> SceneOutputs::marks() const {
  std::vector<std::uint64_t> sizes;
  for (const char* name : kTableNames) {
    std::error_code error;
    const std::uintmax_t size = fs::file_size(root_ / name, error);
    if (error) throw FileError((root_ / name).string() + ": cannot read its size: " + error.message());
    sizes.push_back(static_cast<std::uint64_t>(size));
  }
  return sizes;
}

void SceneOutputs::writeDue(const Scene& scene) {
  if (scene.stage() == SceneStage::Deposit) return;
  const long step = scene.clockStepsDone();
  if (step == lastStep_) return;
  lastStep_ = step;
  const bool last = step >= scene.clockStepsTotal();
  const SceneOutputSteps intervals = scene.config().outputSteps();
  const World& world = scene.world();
  const double t = scene.sceneTime();
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  std::string rows;

  if (due(step, intervals.trajectory, last)) {
    for (std::uint32_t tag : tags) {
      const BodyState b = world.body(tag);
      if (b.motion == Motion::Dynamic) appendRow(rows, TrajectoryRow{t, b});
    }
    trajectories_ << rows;
    flushOrThrow(trajectories_, root_ / kTableNames[0]);
  }
  if (due(step, intervals.contact, last)) {
    rows.clear();
    for (const ContactRecord& c : world.contacts()) appendRow(rows, SceneContactRow{t, c});
    contacts_ << rows;
    flushOrThrow(contacts_, root_ / kTableNames[1]);
  }
  if (due(step, intervals.energy, last)) {
    rows.clear();
    appendRow(rows, EnergyRow{t, world.energyBalance()});
    energy_ << rows;
    flushOrThrow(energy_, root_ / kTableNames[2]);
  }
  if (due(step, intervals.driven, last) && !scene.drivenTags().empty()) {
    rows.clear();
    // The prescribed velocity at this time (the world holds the one of the last step's middle).
    for (std::size_t k = 0; k < scene.drivenTags().size(); ++k)
      appendRow(rows, DrivenRow{t, world.body(scene.drivenTags()[k]), scene.drivenVelocity(k)});
    driven_ << rows;
    flushOrThrow(driven_, root_ / kTableNames[3]);
  }
}

void SceneOutputs::writeBodies(const Scene& scene) const {
  const World& world = scene.world();
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  std::vector<BodyListRow> rows;
  rows.reserve(tags.size());
  for (std::uint32_t tag : tags)
    rows.push_back(
        {world.body(tag), scene.config().materials[world.material(tag)].name, scene.sourceOf(tag)});
  writeFileAtomically(root_ / "bodies.csv", csvText(rows));
}

void writeSceneSummary(const fs::path& root, const Scene& scene, int threads, double wallSeconds,
                       bool finished, const ForceCurveReport* report) {
  const EnergyBalance e = scene.world().energyBalance();
  // The scale of the balance: all the energy that went through the scene.
  const double scale = std::max({std::abs(e.initial), std::abs(e.workGravity), std::abs(e.workDriven),
                                 std::abs(e.dissipatedDamping) + std::abs(e.dissipatedFriction), e.total()});
  Json summary = summaryHeader("scene", finished);
  summary["name"] = scene.config().name;
  summary["grains"] = scene.grainCount();
  summary["bodies"] = scene.world().bodyCount();
  summary["steps"] = scene.world().stepCount();
  summary["scene_steps"] = scene.clockStepsDone();
  summary["scene_seconds"] = jsonNumber(scene.sceneTime());
  summary["wall_seconds"] = jsonNumber(wallSeconds);
  summary["threads"] = threads;
  summary["threads_per_rank"] = threads;
  Json energy = Json::object();
  energy["initial"] = jsonNumber(e.initial);
  energy["kinetic_translational"] = jsonNumber(e.kineticTranslational);
  energy["kinetic_rotational"] = jsonNumber(e.kineticRotational);
  energy["elastic_stored"] = jsonNumber(e.elasticStored);
  energy["work_gravity"] = jsonNumber(e.workGravity);
  energy["work_driven"] = jsonNumber(e.workDriven);
  energy["dissipated_damping"] = jsonNumber(e.dissipatedDamping);
  energy["dissipated_friction"] = jsonNumber(e.dissipatedFriction);
  energy["elastic_unreturned"] = jsonNumber(e.elasticUnreturned);
  energy["balance"] = jsonNumber(e.balance());
  energy["balance_relative"] = jsonNumber(scale > 0.0 ? e.balance() / scale : 0.0);
  summary["energy_J"] = std::move(energy);
  // A scene that records a driven body: what the pullout's summary says of its records.
  if (scene.config().protocol.bodyRecords)
    addRecordResults(summary, scene.records(), bodyRecordSettings(scene.config()).plateWidth, report);
  writeSummaryFile(root, summary);
}

}  // namespace polydem
