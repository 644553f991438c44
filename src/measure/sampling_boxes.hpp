// The sampling boxes 1, 2, 3, c and b (the paper's "Results" and appendix) and their
// table, boxes.csv: where the boxes are, the compute that measures them at every record,
// the table's schema and its reader.
//
// Boxes, with s = plate width / 0.4 m scaling the paper's sizes and the plate's current
// position (boxes 1, 2, 3, c move with it; b stays at the bottom); analysis.box_side
// replaces s*0.1 when given:
//   1  s*0.1 x s*0.1, above the plate, outside its right edge
//   2  s*0.1 x s*0.1, above the plate, inside its right edge
//   3  s*0.1 x s*0.1, below the plate, outside its right edge
//   c  s*0.2 x s*0.1, centred above the plate
//   b  s*0.2 x s*0.1, fixed, centred on the bottom of the box
// The columns of boxes.csv are defined in docs/measurements.md, its table in
// formats/measurement_columns.hpp; every statistic of a
// row is over that row's `grains`, so a box under kFewGrainsInBox grains is flagged.
#pragma once

#include "analysis/fields.hpp"
#include "formats/csv_table.hpp"
#include "formats/measurement_columns.hpp"
#include "measure/record_compute.hpp"
#include "scenario/record_settings.hpp"

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace polydem {

/// The bounding box (lower-left, upper-right corner) of body `tag` as it is now.
std::pair<Vec2, Vec2> plateRectangle(const World& world, std::uint32_t tag);

/// The five boxes, in the order of their definition, for a plate whose rectangle is
/// [plateLo, plateHi].
std::vector<std::pair<std::string, Box>> samplingBoxes(const RecordSettings& settings, Vec2 plateLo,
                                                       Vec2 plateHi);
/// The five boxes around body `plate` of `world` as it is now.
std::vector<std::pair<std::string, Box>> samplingBoxes(const RecordSettings& settings, const World& world,
                                                       std::uint32_t plate);
inline constexpr int kBoxCount = 5;

/// The table's header: columnsOf<SamplingBoxRow>()'s names (formats/measurement_columns.hpp).
/// The mean force vector is not a column: the vectors are symmetrised (+F and -F per
/// contact), so it is zero by construction.
inline const std::string kBoxesHeader = csvHeader(columnsOf<SamplingBoxRow>());
/// One box's statistics at a record as a row of boxes.csv. The elongation is NaN (an
/// empty cell) where it is undefined (fewer than two contacts in the box, or all their
/// normals along one line); mu_eff likewise where it is NaN (no contact with F_N > 0).
SamplingBoxRow samplingBoxRow(double time, double dh, const std::string& box, const BoxStatistics& stats);
/// That row as a line of boxes.csv (no line end).
std::string formatBoxRow(double time, double dh, const std::string& box, const BoxStatistics& stats);

/// At every record: the statistics of each box (analysis/fields.hpp, boxStatistics with
/// the World's friction), queued as rows of boxes.csv.
class SamplingBoxCompute final : public RecordCompute {
 public:
  explicit SamplingBoxCompute(const RecordSettings& settings) : settings_(settings) {}
  std::string_view name() const override { return "sampling_boxes"; }
  const Trigger& trigger() const override { return trigger_; }
  void compute(const RecordContext& context, const TriggerMark& mark) override;
  /// The rows measured since the last call.
  std::vector<std::string> takeRows();

 private:
  RecordSettings settings_;
  Trigger trigger_ = Trigger::everyRecord();
  std::vector<std::string> rows_;
};

/// Fewer grain centres than this in a sampling box make its statistics (Z above all: a
/// mean over the grains with >= 2 contacts) averages over a handful of grains; such a
/// box is flagged in run.log and in the Z-per-box figure.
constexpr std::size_t kFewGrainsInBox = 20;

/// One box's rows of boxes.csv, in file order.
struct BoxSeries {
  std::string box;                         ///< "1", "2", "3", "c", "b"
  std::vector<double> dh;                  ///< m
  std::vector<double> coordinationNumber;  ///< Z
  std::vector<std::size_t> grains;         ///< grain centres in the box
  std::vector<double> effectiveFriction;   ///< mu_eff; NaN for an empty cell or no such column
  std::vector<double> downflow;            ///< downflow_m_s (m/s); NaN likewise
  std::vector<std::size_t> contacts;       ///< contacts (contact points in the box); 0 when missing
  std::vector<double> phiDeg;              ///< phi_deg; NaN where contacts < 2 (undefined) or missing
  std::vector<double> elongation;          ///< elongation; NaN for an empty cell (undefined) or missing
  std::vector<double> majorAxis;           ///< major_axis_N (N); NaN where contacts < 2 or missing
  std::size_t minGrains() const;           ///< 0 when there are no rows
  std::size_t maxGrains() const;
  bool fewGrains() const { return !grains.empty() && minGrains() < kFewGrainsInBox; }
  /// "box 1", with " (4-11 grains)" appended when fewGrains().
  std::string label() const;
};

/// The series of boxes.csv text, boxes in order of first appearance. Columns are found
/// by header name (dh_m, box, grains, coordination_number; the others NaN when absent);
/// rows that are cut short or do not parse are skipped (a run killed mid-row leaves
/// one; resume rewrites it). No header or a missing column: empty.
std::vector<BoxSeries> parseBoxesCsv(std::string_view text);
/// The same from a file; a missing file gives no series.
std::vector<BoxSeries> readBoxesCsv(const std::filesystem::path& path);

/// One line per box that ever held fewer than kFewGrainsInBox grains, naming the box
/// and its smallest and largest grain count; none when every box had enough.
std::vector<std::string> fewGrainWarnings(const std::vector<BoxSeries>& series);

}  // namespace polydem
