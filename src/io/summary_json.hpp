// summary.json, the one file that says what a run gave, for a pullout and a scene alike:
// built as one JSON tree (nlohmann's ordered_json keeps the keys in the order added),
// written atomically, and read back flattened by every reader (sweep, compare, report).
//
// Numbers are rounded to ten significant digits: a results table, not the state (the
// checkpoints hold that bit for bit). Non-finite values are null.
#pragma once

#include "analysis/force_curve.hpp"
#include "scenario/scenario_run.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

using Json = nlohmann::ordered_json;

/// `value` to ten significant digits; null when not finite.
Json jsonNumber(double value);

/// What every summary begins with: its kind ("pullout", "scene"), which polydem wrote
/// it, whether the run has finished, and the MPI ranks that ran it (`mpi_ranks`, 1
/// without mpirun).
Json summaryHeader(const char* kind, bool finished);

/// The deposited bed's keys (bed_height_m ... settle_energy_ratio), added to `summary`.
void addBedReport(Json& summary, const BedReport& bed);

/// What a summary says of a run's body records, added to `summary`: alpha where it is
/// stable (from alphaStableFromDh(plateWidth)), the peak force and its dh (null without
/// records), and with `report` the force curve's phases and fit ("force_curve").
void addRecordResults(Json& summary, const std::vector<DrivenBodyRecord>& records, double plateWidth,
                      const ForceCurveReport* report);

/// The force curve's phases and fit as a JSON object.
Json forceCurveJson(const ForceCurveReport& report);

/// Writes `summary` as root/summary.json (two-space indent, atomically).
void writeSummaryFile(const std::filesystem::path& root, const Json& summary);

/// A summary's values by flattened key ("force_curve.linear_fit.slope_N_per_m",
/// "settle_seconds.0"): numbers as ten significant digits, true/false/null as words,
/// strings as they are. FileError naming `source` for text that is not JSON.
std::map<std::string, std::string> flattenJson(std::string_view text, const std::string& source);

/// The summary.json of `runDirectory`, flattened; empty when the run wrote none yet.
std::map<std::string, std::string> readFlatSummary(const std::filesystem::path& runDirectory);

}  // namespace polydem
