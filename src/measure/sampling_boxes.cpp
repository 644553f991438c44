#include "measure/sampling_boxes.hpp"

#include "formats/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <limits>

namespace polydem {

std::pair<Vec2, Vec2> plateRectangle(const World& world, std::uint32_t tag) {
  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi{-lo.x, -lo.y};
  for (const Vec2& v : world.worldShape(tag).vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
  }
  return {lo, hi};
}

std::vector<std::pair<std::string, Box>> samplingBoxes(const RecordSettings& settings, Vec2 lo, Vec2 hi) {
  const double side =
      settings.analysis.boxSide > 0.0 ? settings.analysis.boxSide : 0.1 * (settings.plateWidth / 0.4);
  const double middle = 0.5 * settings.boxWidth;
  // Box c spans the plate's top between box 2 and its mirror image, so that c and 2 are
  // adjacent as in the paper (there c is half the plate, 0.2 m, and 2 is 0.1 m) whatever
  // the box side; at the paper's side (plate width / 4) c is the plate's middle half.
  const double cLeft = std::min(lo.x + side, 0.5 * (lo.x + hi.x));
  const double cRight = std::max(hi.x - side, 0.5 * (lo.x + hi.x));
  return {
      {"1", {hi.x, hi.y, hi.x + side, hi.y + side}},    {"2", {hi.x - side, hi.y, hi.x, hi.y + side}},
      {"3", {hi.x, lo.y - side, hi.x + side, lo.y}},    {"c", {cLeft, hi.y, cRight, hi.y + side}},
      {"b", {middle - side, 0.0, middle + side, side}},
  };
}

std::vector<std::pair<std::string, Box>> samplingBoxes(const RecordSettings& settings, const World& world,
                                                       std::uint32_t plate) {
  const auto [lo, hi] = plateRectangle(world, plate);
  return samplingBoxes(settings, lo, hi);
}

SamplingBoxRow samplingBoxRow(double time, double dh, const std::string& box, const BoxStatistics& b) {
  SamplingBoxRow row;
  row.time = time;
  row.dh = dh;
  row.box = box;
  row.grains = static_cast<std::int64_t>(b.grainsInBox);
  row.grainsCounted = static_cast<std::int64_t>(b.grainsCounted);
  row.coordinationNumber = b.coordinationNumber;
  row.porosity = b.porosity;
  row.contacts = static_cast<std::int64_t>(b.contactsInBox);
  row.phiDeg = b.fit.orientationDeg;
  // A fit of fewer than two contacts has no shape; NaN is the table's empty cell.
  row.elongation = b.contactsInBox >= 2 ? b.fit.elongation : std::numeric_limits<double>::quiet_NaN();
  row.majorAxis = b.fit.majorAxisLength;
  row.effectiveFriction = b.effectiveFriction;
  row.downflow = b.downflow;
  return row;
}

std::string formatBoxRow(double time, double dh, const std::string& box, const BoxStatistics& b) {
  return csvRow(columnsOf<SamplingBoxRow>(), samplingBoxRow(time, dh, box, b));
}

void SamplingBoxCompute::compute(const RecordContext& context, const TriggerMark& /*mark*/) {
  for (const auto& [name, box] : samplingBoxes(settings_, context.world, context.body))
    rows_.push_back(formatBoxRow(context.record.time, context.record.dh, name,
                                 boxStatistics(box, context.world, context.friction)));
}

std::vector<std::string> SamplingBoxCompute::takeRows() {
  std::vector<std::string> rows;
  rows.swap(rows_);
  return rows;
}

std::size_t BoxSeries::minGrains() const {
  return grains.empty() ? 0 : *std::min_element(grains.begin(), grains.end());
}

std::size_t BoxSeries::maxGrains() const {
  return grains.empty() ? 0 : *std::max_element(grains.begin(), grains.end());
}

std::string BoxSeries::label() const {
  std::string text = "box " + box;
  if (fewGrains())
    text += " (" + std::to_string(minGrains()) + "-" + std::to_string(maxGrains()) + " grains)";
  return text;
}

namespace {

template <typename Number>
bool parseWhole(std::string_view cell, Number& value) {
  const auto [end, error] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  return !cell.empty() && error == std::errc() && end == cell.data() + cell.size();
}

std::vector<BoxSeries> boxSeriesOf(const CsvTable& table) {
  std::vector<BoxSeries> series;
  for (const char* required : {"dh_m", "box", "grains", "coordination_number"})
    if (!table.has(required)) return series;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t r = 0; r < table.rowCount(); ++r) {
    double dh = 0.0, z = 0.0;
    std::size_t grains = 0;
    const std::string_view box = table.cell(r, "box");
    if (!parseWhole(table.cell(r, "dh_m"), dh) || !parseWhole(table.cell(r, "coordination_number"), z) ||
        !parseWhole(table.cell(r, "grains"), grains) || box.empty())
      continue;
    auto it = std::find_if(series.begin(), series.end(), [&](const BoxSeries& s) { return s.box == box; });
    if (it == series.end()) {
      series.push_back({});
      it = series.end() - 1;
      it->box = std::string(box);
    }
    it->dh.push_back(dh);
    it->coordinationNumber.push_back(z);
    it->grains.push_back(grains);
    it->effectiveFriction.push_back(table.number(r, "mu_eff"));
    it->downflow.push_back(table.number(r, "downflow_m_s"));
    std::size_t contacts = 0;
    if (!parseWhole(table.cell(r, "contacts"), contacts)) contacts = 0;
    it->contacts.push_back(contacts);
    it->phiDeg.push_back(contacts >= 2 ? table.number(r, "phi_deg") : nan);
    it->elongation.push_back(table.number(r, "elongation"));
    it->majorAxis.push_back(contacts >= 2 ? table.number(r, "major_axis_N") : nan);
  }
  return series;
}

}  // namespace

std::vector<BoxSeries> parseBoxesCsv(std::string_view text) { return boxSeriesOf(CsvTable::parse(text)); }

std::vector<BoxSeries> readBoxesCsv(const std::filesystem::path& path) {
  return boxSeriesOf(CsvTable::read(path));
}

std::vector<std::string> fewGrainWarnings(const std::vector<BoxSeries>& series) {
  std::vector<std::string> lines;
  for (const BoxSeries& s : series)
    if (s.fewGrains())
      lines.push_back("warning: sampling box " + s.box + " held only " + std::to_string(s.minGrains()) +
                      " to " + std::to_string(s.maxGrains()) + " grains (fewer than " +
                      std::to_string(kFewGrainsInBox) +
                      "): its Z, porosity and force ellipse are averages over a handful of grains");
  return lines;
}

}  // namespace polydem
