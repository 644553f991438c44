#include "measure/field_steps.hpp"

#include "analysis/surface_shape.hpp"
#include "formats/csv_table.hpp"
#include "io/files.hpp"
#include "measure/sampling_boxes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <optional>

namespace polydem {

std::vector<std::pair<std::string, double>> fieldSteps(const RecordSettings& settings) {
  static const char* const kNumerals[] = {"I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X"};
  std::vector<double> dh = settings.analysis.fieldStepsDh;
  if (dh.empty()) {
    const double s = settings.plateWidth / 0.4;
    dh = {5e-4 * s, 1e-2 * s, 3e-2 * s, 7.5e-2 * s, 1.5e-1 * s};
  }
  std::vector<std::pair<std::string, double>> steps;
  for (std::size_t i = 0; i < dh.size(); ++i)
    steps.emplace_back(i < std::size(kNumerals) ? kNumerals[i] : std::to_string(i + 1), dh[i]);
  return steps;
}

PorosityField bedPorosity(const RecordSettings& settings, const World& world) {
  const double top = world.highestGrainCentre();
  std::vector<ConvexPolygon> driven;  // the plate: masked, neither grains nor pores
  for (std::uint32_t tag : world.tags())
    if (world.body(tag).motion == Motion::Driven) driven.push_back(world.worldShape(tag));
  // Cells of one mean radius, exact areas, then the window: single cells of a grain's
  // size swing between 0 and 1 with each grain in or out; the paper's field is smooth.
  const double cell = settings.meanRadius;
  const int nx = std::max(1, static_cast<int>(std::ceil(settings.boxWidth / cell)));
  const int ny = std::max(1, static_cast<int>(std::ceil((top + 2.0 * cell) / cell)));
  const PorosityField fine = porosityField(world, 0.0, 0.0, cell, nx, ny);
  const double width =
      settings.analysis.porosityWidth > 0.0 ? settings.analysis.porosityWidth : 6.0 * settings.meanRadius;
  const int halfCells = std::max(0, static_cast<int>(std::lround(0.5 * (width / cell - 1.0))));
  return coarseGrainedPorosity(fine, halfCells, cellsCoveredBy(fine, driven));
}

std::string boxForcesCsv(const RecordSettings& settings, const World& world, std::uint32_t plate,
                         double friction) {
  std::vector<BoxForceRow> rows;
  for (const auto& [name, box] : samplingBoxes(settings, world, plate))
    for (const Vec2& f : boxStatistics(box, world, friction).forceVectors) rows.push_back({name, f});
  return csvText(rows);
}

namespace {

std::string porosityCsv(const PorosityField& field) {
  std::vector<PorosityCellRow> rows;
  rows.reserve(static_cast<std::size_t>(field.nx) * static_cast<std::size_t>(field.ny));
  // NaN, an empty cell, for a masked cell with no open cell in its window.
  for (int iy = 0; iy < field.ny; ++iy)
    for (int ix = 0; ix < field.nx; ++ix) rows.push_back({field.cellCentre(ix, iy), field.cell(ix, iy)});
  return csvText(rows);
}

/// Per grain: position, v_y in units of `velocity` (itself where it is 0), rotation since
/// `reference` (empty for a grain it does not hold), contacts.
std::string grainsCsv(const World& world, const std::vector<ContactRecord>& contacts, double velocity,
                      const RotationReference* reference) {
  const std::vector<std::uint32_t> tags = world.tags();
  std::vector<std::int64_t> contactsOf(tags.empty() ? 0 : *std::max_element(tags.begin(), tags.end()) + 1, 0);
  for (const ContactRecord& c : contacts) ++contactsOf[c.tagA], ++contactsOf[c.tagB];
  std::vector<FieldGrainRow> rows;
  for (std::uint32_t tag : tags) {
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) continue;
    const std::optional<double> theta =
        reference != nullptr ? reference->rotation(tag, b.angle) : std::nullopt;
    rows.push_back({tag, b.position, velocity != 0.0 ? b.velocity.y / velocity : b.velocity.y,
                    theta.value_or(std::numeric_limits<double>::quiet_NaN()), contactsOf[tag]});
  }
  return csvText(rows);
}

/// Force chains: from each centre to the contact point; a wall's or the plate's end is
/// the contact point itself (their centroids are far from the contact).
std::string chainsCsv(const World& world, const std::vector<ContactRecord>& contacts) {
  std::vector<ForceChainRow> rows;
  rows.reserve(contacts.size());
  for (const ContactRecord& c : contacts) {
    const BodyState a = world.body(c.tagA);
    const BodyState b = world.body(c.tagB);
    rows.push_back({a.motion == Motion::Dynamic ? a.position : c.point, c.point,
                    b.motion == Motion::Dynamic ? b.position : c.point, c.normalForce});
  }
  return csvText(rows);
}

/// steps.csv with `step`'s row replacing one of the same name (a resumed run measures
/// again the records after its checkpoint).
void indexStep(const std::filesystem::path& index, const FieldStep& step) {
  std::string text = kStepsHeader + "\n";
  {
    std::ifstream in(index);
    std::string row;
    std::getline(in, row);  // the header
    while (std::getline(in, row))
      if (!row.empty() && !row.starts_with(step.name + ",")) text += row + "\n";
  }
  text +=
      csvRow(columnsOf<FieldStepRow>(), FieldStepRow{step.name, step.nominalDh, step.dh, step.time}) + "\n";
  writeFileAtomically(index, text);
}

Trigger triggerOf(const RecordSettings& settings, bool pullStart) {
  if (pullStart) return Trigger::pullStart();
  std::vector<TriggerMark> marks;
  for (const auto& [name, dh] : fieldSteps(settings)) marks.push_back({name, dh});
  return Trigger::dhCrossing(std::move(marks));
}

}  // namespace

FieldStepCompute::FieldStepCompute(const RecordSettings& settings, std::filesystem::path folder,
                                   bool pullStart)
    : settings_(settings),
      folder_(std::move(folder)),
      pullStart_(pullStart),
      trigger_(triggerOf(settings, pullStart)) {}

void FieldStepCompute::compute(const RecordContext& context, const TriggerMark& mark) {
  const World& world = context.world;
  std::filesystem::create_directories(folder_);
  const FieldStep step{pullStart_ ? std::string(kPullStartStep) : mark.name, mark.dh, context.record.dh,
                       context.record.time};
  const std::string prefix = "step-" + step.name + "-";
  const std::vector<ContactRecord> contacts = world.contacts();
  if (!pullStart_)
    writeFileAtomically(folder_ / (prefix + "porosity.csv"), porosityCsv(bedPorosity(settings_, world)));
  writeFileAtomically(folder_ / (prefix + "grains.csv"),
                      grainsCsv(world, contacts, context.bodyVelocity, context.rotation));
  if (!pullStart_) writeFileAtomically(folder_ / (prefix + "chains.csv"), chainsCsv(world, contacts));
  writeFileAtomically(folder_ / (prefix + "box-forces.csv"),
                      boxForcesCsv(settings_, world, context.body, context.friction));
  if (!pullStart_) indexStep(folder_ / "steps.csv", step);
  written_.push_back(step);
}

std::vector<FieldStep> FieldStepCompute::takeWritten() {
  std::vector<FieldStep> steps;
  steps.swap(written_);
  return steps;
}

namespace {

std::vector<std::pair<std::string, std::vector<Vec2>>> rosesOf(const CsvTable& table) {
  std::vector<std::pair<std::string, std::vector<Vec2>>> roses;
  if (table.names().size() != 3 || !table.has("box") || !table.has("fx_N") || !table.has("fy_N"))
    return roses;
  for (std::size_t r = 0; r < table.rowCount(); ++r) {
    const std::string_view box = table.cell(r, "box");
    const Vec2 f{table.number(r, "fx_N"), table.number(r, "fy_N")};
    if (box.empty() || std::isnan(f.x) || std::isnan(f.y)) continue;
    auto it = std::find_if(roses.begin(), roses.end(), [&](const auto& rose) { return rose.first == box; });
    if (it == roses.end()) {
      roses.emplace_back(std::string(box), std::vector<Vec2>{});
      it = roses.end() - 1;
    }
    it->second.push_back(f);
  }
  return roses;
}

}  // namespace

std::vector<std::pair<std::string, std::vector<Vec2>>> parseBoxForcesCsv(std::string_view text) {
  return rosesOf(CsvTable::parse(text));
}

std::vector<std::pair<std::string, std::vector<Vec2>>> readBoxForcesCsv(const std::filesystem::path& path) {
  return rosesOf(CsvTable::read(path));
}

double comovingSurfaceWidthAtStep(const std::filesystem::path& grainsCsv, double boxWidth,
                                  double meanRadius) {
  const CsvTable table = CsvTable::read(grainsCsv);
  std::vector<SurfaceGrain> grains;
  for (std::size_t r = 0; r < table.rowCount(); ++r) {
    SurfaceGrain g;
    g.x = table.number(r, "x_m");
    g.y = table.number(r, "y_m");
    g.vyRelative = table.number(r, "vy_relative");
    if (std::isnan(g.x) || std::isnan(g.y) || std::isnan(g.vyRelative)) continue;
    grains.push_back(g);
  }
  if (grains.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double diameter = 2.0 * meanRadius;
  return comovingSurfaceWidth(grains, 0.0, boxWidth, diameter, 2.0 * diameter);
}

}  // namespace polydem
