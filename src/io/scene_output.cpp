#include "io/scene_output.hpp"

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
const char* const kTableHeaders[] = {kTrajectoriesHeader, kContactsHeader, kEnergyHeader, kDrivenHeader};

bool due(long step, long interval, bool last) { return last || step % interval == 0; }

void flushOrThrow(std::ofstream& out, const fs::path& path) {
  out.flush();
  if (!out) throw FileError(path.string() + ": cannot write (disk full?)");
}

/// A CSV field: quoted when it holds a comma or a quote.
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

SceneOutputs SceneOutputs::create(const fs::path& root) {
  for (std::size_t k = 0; k < 4; ++k)
    writeFileAtomically(root / kTableNames[k], std::string(kTableHeaders[k]) + "\n");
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
  char row[512];
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());

  if (due(step, intervals.trajectory, last)) {
    for (std::uint32_t tag : tags) {
      const BodyState b = world.body(tag);
      if (b.motion != Motion::Dynamic) continue;
      std::snprintf(row, sizeof(row), "%.12g,%u,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", t, tag, b.position.x,
                    b.position.y, b.angle, b.velocity.x, b.velocity.y, b.angularVelocity);
      trajectories_ << row;
    }
    flushOrThrow(trajectories_, root_ / kTableNames[0]);
  }
  if (due(step, intervals.contact, last)) {
    for (const ContactRecord& c : world.contacts()) {
      std::snprintf(row, sizeof(row), "%.12g,%u,%u,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", t, c.tagA,
                    c.tagB, c.area, c.point.x, c.point.y, c.normal.x, c.normal.y, c.normalForce,
                    c.tangentialForce);
      contacts_ << row;
    }
    flushOrThrow(contacts_, root_ / kTableNames[1]);
  }
  if (due(step, intervals.energy, last)) {
    const EnergyBalance e = world.energyBalance();
    std::snprintf(row, sizeof(row), "%.12g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g,%.15g\n", t,
                  e.kineticTranslational, e.kineticRotational, e.elasticStored, e.workGravity, e.workDriven,
                  e.dissipatedDamping, e.dissipatedFriction, e.elasticUnreturned, e.balance());
    energy_ << row;
    flushOrThrow(energy_, root_ / kTableNames[2]);
  }
  if (due(step, intervals.driven, last) && !scene.drivenTags().empty()) {
    for (std::size_t k = 0; k < scene.drivenTags().size(); ++k) {
      const BodyState b = world.body(scene.drivenTags()[k]);
      // The prescribed velocity at this time (the world holds the one of the last step's middle).
      const DrivenVelocity prescribed = scene.drivenVelocity(k);
      const Vec2 v = prescribed.velocity;
      const double w = prescribed.angular;
      std::snprintf(row, sizeof(row), "%.12g,%u,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", t,
                    b.tag, b.position.x, b.position.y, b.angle, v.x, v.y, w, b.force.x, b.force.y, b.torque);
      driven_ << row;
    }
    flushOrThrow(driven_, root_ / kTableNames[3]);
  }
}

void SceneOutputs::writeBodies(const Scene& scene) const {
  const World& world = scene.world();
  std::vector<std::uint32_t> tags = world.tags();
  std::sort(tags.begin(), tags.end());
  std::string text = std::string(kBodiesHeader) + "\n";
  char row[256];
  for (std::uint32_t tag : tags) {
    const BodyState b = world.body(tag);
    const char* kind = b.motion == Motion::Dynamic ? "grain" : b.motion == Motion::Fixed ? "wall" : "driven";
    const std::string& material = scene.config().materials[world.material(tag)].name;
    std::snprintf(row, sizeof(row), "%u,%s,", tag, kind);
    text += row;
    text += csvField(material);
    if (b.motion == Motion::Dynamic) {
      std::snprintf(row, sizeof(row), ",%.12g,%.12g,%.12g,", b.mass, b.momentOfInertia, b.area);
    } else {
      std::snprintf(row, sizeof(row), ",inf,inf,%.12g,", b.area);
    }
    text += row;
    text += csvField(scene.sourceOf(tag)) + "\n";
  }
  writeFileAtomically(root_ / "bodies.csv", text);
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
