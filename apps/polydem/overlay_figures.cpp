#include "overlay_figures.hpp"

#include "io/figures.hpp"
#include "io/files.hpp"
#include "io/pullout_measurements.hpp"
#include "io/sweep.hpp"

#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

namespace polydem::app {
namespace {

/// Millimetres per metre: dh is shown in mm, where its values need no exponent.
constexpr double kMm = 1000.0;

std::vector<double> inMm(std::vector<double> metres) {
  for (double& v : metres) v *= kMm;
  return metres;
}

struct RunCurves {
  std::vector<double> dh, force, alpha, dForce;
};

/// dh_m, force_y_N, alpha_deg and d_force columns of a pullout.csv, found by header name.
RunCurves readPullout(const std::filesystem::path& path) {
  const std::vector<char> bytes = readFile(path);
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::string line;
  if (!std::getline(in, line)) throw FileError(path.string() + ": empty");
  std::vector<std::string> header;
  {
    std::stringstream fields(line);
    std::string name;
    while (std::getline(fields, name, ',')) header.push_back(name);
  }
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw FileError(path.string() + ": no column " + name);
  };
  const std::size_t dh = column("dh_m"), force = column("force_y_N"), alpha = column("alpha_deg"),
                    dForce = column("d_force");
  auto number = [](const std::string& field) {
    return field.empty() ? std::numeric_limits<double>::quiet_NaN() : std::stod(field);
  };
  RunCurves run;
  long row = 1;
  while (std::getline(in, line)) {
    ++row;
    std::vector<std::string> fields;
    std::stringstream cells(line);
    std::string field;
    while (std::getline(cells, field, ',')) fields.push_back(field);
    if (line.ends_with(',')) fields.emplace_back();
    if (fields.size() != header.size())
      throw FileError(path.string() + ":" + std::to_string(row) + ": expected " +
                      std::to_string(header.size()) + " fields");
    try {
      run.dh.push_back(std::stod(fields[dh]));
      run.force.push_back(std::stod(fields[force]));
      run.alpha.push_back(number(fields[alpha]));
      run.dForce.push_back(number(fields[dForce]));
    } catch (const std::exception&) {
      throw FileError(path.string() + ":" + std::to_string(row) + ": not a number");
    }
  }
  return run;
}

/// The phase-3 fit of summary.json as a two-point line over its range cut at the
/// curve's end; empty when the run has no summary or no fit.
Series fitLine(const std::filesystem::path& directory, const RunCurves& curves, const std::string& label,
               Rgb colour) {
  Series line{label + ": fit", {}, {}, LineStyle::Dashed, colour};
  std::error_code error;
  const std::filesystem::path file = directory / "summary.json";
  if (!std::filesystem::exists(file, error) || curves.dh.empty()) return line;
  const std::vector<char> bytes = readFile(file);
  const std::map<std::string, std::string> json =
      flattenJson(std::string_view(bytes.data(), bytes.size()), file.string());
  auto value = [&](const char* name) {
    const auto it = json.find(std::string("force_curve.linear_fit.") + name);
    if (it == json.end() || it->second == "null") return std::numeric_limits<double>::quiet_NaN();
    return std::strtod(it->second.c_str(), nullptr);
  };
  const double slope = value("slope_N_per_m"), intercept = value("intercept_N");
  const double lo = value("dh_lo_m"), hi = std::min(value("dh_hi_m"), curves.dh.back());
  if (!std::isfinite(slope) || !std::isfinite(intercept) || !(hi > lo)) return line;
  line.x = {lo * kMm, hi * kMm};
  line.y = {intercept + slope * lo, intercept + slope * hi};
  return line;
}

}  // namespace

std::vector<std::string> drawOverlayFigures(const std::vector<OverlayRun>& runs,
                                            const std::filesystem::path& out) {
  std::filesystem::create_directories(out);
  LinePlot force{"Pullout force, dashed: phase-3 linear fits", "Δh (mm)", "F_{y} (N)", {}, {}};
  LinePlot alpha{"Cone side angle (positive: inward)", "Δh (mm)", "α (°)", {}, {}};
  LinePlot dForce{"Force-weighted distance of plate contacts from its centre",
                  "Δh (mm)",
                  "d_{force} (half plate widths)",
                  {},
                  {}};
  LinePlot z1{"Coordination number in box 1", "Δh (mm)", "Z (contacts per grain)", {}, {}};
  LinePlot zc{"Coordination number in box c", "Δh (mm)", "Z (contacts per grain)", {}, {}};
  std::vector<Series> fits;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const OverlayRun& run = runs[i];
    const RunCurves curves = readPullout(run.directory / "pullout.csv");
    const Rgb colour = paletteColour(i);
    const std::vector<double> dhMm = inMm(curves.dh);
    force.series.push_back({run.label, dhMm, curves.force, LineStyle::Line, colour});
    if (Series fit = fitLine(run.directory, curves, run.label, colour); !fit.x.empty())
      fits.push_back(std::move(fit));
    alpha.series.push_back({run.label, dhMm, curves.alpha, LineStyle::Markers, colour});
    dForce.series.push_back({run.label, dhMm, curves.dForce, LineStyle::Line, colour});
    for (const BoxSeries& box : readBoxesCsv(run.directory / "boxes.csv")) {
      if (box.box == "1")
        z1.series.push_back({run.label, inMm(box.dh), box.coordinationNumber, LineStyle::Line, colour});
      if (box.box == "c")
        zc.series.push_back({run.label, inMm(box.dh), box.coordinationNumber, LineStyle::Line, colour});
    }
  }
  for (Series& fit : fits) force.series.push_back(std::move(fit));
  std::vector<std::string> written;
  auto draw = [&](const LinePlot& plot, const char* name) {
    if (plot.series.empty()) return;
    plotLines(plot, out / name);
    written.emplace_back(name);
  };
  draw(force, "force_displacement.png");
  draw(alpha, "alpha.png");
  draw(dForce, "d_force.png");
  draw(z1, "coordination_box_1.png");
  draw(zc, "coordination_box_c.png");
  return written;
}

}  // namespace polydem::app
