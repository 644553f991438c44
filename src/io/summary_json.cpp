#include "io/summary_json.hpp"

#include "analysis/cone_angle.hpp"
#include "io/files.hpp"
#include "parallel/communicator.hpp"
#include "version/version.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace polydem {

Json jsonNumber(double value) {
  if (!std::isfinite(value)) return nullptr;
  char text[40];
  std::snprintf(text, sizeof(text), "%.10g", value);
  return std::strtod(text, nullptr);
}

Json summaryHeader(const char* kind, bool finished) {
  Json summary = Json::object();
  summary["kind"] = kind;
  summary["polydem_version"] = polydemVersion();
  summary["polydem_commit"] = polydemCommit();
  summary["finished"] = finished;
  summary["mpi_ranks"] = Communicator::instance().size();
  return summary;
}

void addBedReport(Json& summary, const BedReport& bed) {
  if (!bed.measured()) return;
  summary["bed_height_m"] = jsonNumber(bed.bedHeight);
  summary["plate_depth_m"] = jsonNumber(bed.plateDepth);
  summary["plate_height_fraction"] = jsonNumber(bed.plateHeightFraction);
  summary["packing_fraction"] = jsonNumber(bed.packingFraction);
  summary["bed_grains"] = bed.grains;
  summary["bed_settled"] = bed.settled();
  summary["settle_seconds"] = {jsonNumber(bed.settleSecondsBelow), jsonNumber(bed.settleSecondsAbove)};
  summary["settle_energy_ratio"] = {jsonNumber(bed.energyRatioBelow), jsonNumber(bed.energyRatioAbove)};
}

Json forceCurveJson(const ForceCurveReport& r) {
  const PhaseAnalysis& p = r.phases;
  Json phases = Json::object();
  phases["peak_found"] = p.peakFound;
  phases["smoothed_peak_force_N"] = jsonNumber(p.smoothedPeakForce);
  phases["smoothed_peak_dh_m"] = jsonNumber(p.smoothedPeakDh);
  phases["dh_1_to_2_m"] = p.found12 ? jsonNumber(p.dh12) : Json(nullptr);
  phases["dh_2_to_3_m"] = p.found23 ? jsonNumber(p.dh23) : Json(nullptr);
  phases["smoothing_window_m"] = jsonNumber(p.window);
  phases["smoothing_window_max_m"] = jsonNumber(p.maxWindow);
  phases["smoothing_window_growth"] = jsonNumber(p.windowGrowth);
  phases["noise_std_N"] = jsonNumber(p.noiseStd);
  phases["noise_lag1_autocorrelation"] = jsonNumber(p.noiseLag1Autocorrelation);
  phases["noise_correlation_factor"] = jsonNumber(p.noiseCorrelationFactor);
  phases["note"] = p.note;
  Json fit = Json::object();
  fit["dh_lo_m"] = jsonNumber(r.fitRange.lo);
  fit["dh_hi_m"] = jsonNumber(r.fitRange.hi);
  fit["points"] = r.fit.points;
  fit["slope_N_per_m"] = jsonNumber(r.fit.slope);
  fit["slope_error_N_per_m"] = jsonNumber(r.fit.slopeError);
  fit["intercept_N"] = jsonNumber(r.fit.intercept);
  fit["intercept_error_N"] = jsonNumber(r.fit.interceptError);
  fit["fit_error_method"] = fitErrorMethod(r.fit);
  fit["slope_error_ols_N_per_m"] = jsonNumber(r.fit.olsSlopeError);
  fit["intercept_error_ols_N"] = jsonNumber(r.fit.olsInterceptError);
  fit["residual_lag1_autocorrelation"] = jsonNumber(r.fit.residualLag1Autocorrelation);
  fit["effective_samples"] = jsonNumber(r.fit.effectiveSamples);
  Json curve = Json::object();
  curve["phases"] = std::move(phases);
  curve["linear_fit"] = std::move(fit);
  return curve;
}

void addRecordResults(Json& summary, const std::vector<DrivenBodyRecord>& records, double plateWidth,
                      const ForceCurveReport* report) {
  summary["records"] = records.size();
  std::vector<double> dh, alpha, alphaEdge, alphaPlate;
  for (const DrivenBodyRecord& r : records) {
    dh.push_back(r.dh);
    alpha.push_back(r.alphaDeg);
    alphaEdge.push_back(r.alphaEdgeDeg);
    alphaPlate.push_back(r.alphaPlateDeg);
  }
  const double from = alphaStableFromDh(plateWidth);
  const StableAngle stable = stableAngle(dh, alpha, from);
  const StableAngle stableEdge = stableAngle(dh, alphaEdge, from);
  const StableAngle stablePlate = stableAngle(dh, alphaPlate, from);
  summary["alpha_stable_from_dh_m"] = jsonNumber(from);
  summary["alpha_stable_deg"] = jsonNumber(stable.meanDeg);
  summary["alpha_stable_std_deg"] = jsonNumber(stable.stdDeg);
  summary["alpha_stable_sem_deg"] = jsonNumber(stable.semDeg);
  summary["alpha_stable_sem_batches"] = stable.batches;
  summary["alpha_stable_records"] = stable.count;
  summary["alpha_edge_stable_deg"] = jsonNumber(stableEdge.meanDeg);
  summary["alpha_plate_stable_deg"] = jsonNumber(stablePlate.meanDeg);
  summary["alpha_plate_stable_sem_deg"] = jsonNumber(stablePlate.semDeg);
  const DrivenBodyRecord* peak = nullptr;
  for (const DrivenBodyRecord& r : records)
    if (peak == nullptr || r.forceY > peak->forceY) peak = &r;
  summary["peak_force_N"] = peak != nullptr ? jsonNumber(peak->forceY) : Json(nullptr);
  summary["peak_dh_m"] = peak != nullptr ? jsonNumber(peak->dh) : Json(nullptr);
  if (report != nullptr) summary["force_curve"] = forceCurveJson(*report);
}

void writeSummaryFile(const std::filesystem::path& root, const Json& summary) {
  writeFileAtomically(root / "summary.json", summary.dump(2) + "\n");
}

namespace {

void flattenInto(const Json& value, const std::string& path, std::map<std::string, std::string>& out) {
  auto join = [&](const std::string& name) { return path.empty() ? name : path + "." + name; };
  if (value.is_object()) {
    for (const auto& [name, member] : value.items()) flattenInto(member, join(name), out);
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) flattenInto(value[i], join(std::to_string(i)), out);
  } else if (value.is_string()) {
    out[path] = value.get<std::string>();
  } else if (value.is_number_float()) {
    char text[40];
    std::snprintf(text, sizeof(text), "%.10g", value.get<double>());
    out[path] = text;
  } else {
    out[path] = value.dump();  // integers, true, false, null
  }
}

}  // namespace

std::map<std::string, std::string> flattenJson(std::string_view text, const std::string& source) {
  Json value;
  try {
    value = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw FileError(source + ": not JSON (" + e.what() + ")");
  }
  std::map<std::string, std::string> out;
  flattenInto(value, "", out);
  return out;
}

std::map<std::string, std::string> readFlatSummary(const std::filesystem::path& runDirectory) {
  const std::filesystem::path file = runDirectory / "summary.json";
  std::error_code error;
  if (!std::filesystem::exists(file, error)) return {};
  const std::vector<char> bytes = readFile(file);
  return flattenJson(std::string_view(bytes.data(), bytes.size()), file.string());
}

}  // namespace polydem
