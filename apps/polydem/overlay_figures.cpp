#include "overlay_figures.hpp"
#include "run_figures.hpp"

#include "figures/figures.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/run_directory.hpp"
#include "io/summary_json.hpp"
#include "io/sweep.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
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
  std::vector<double> dh, force, alpha, dForce, alphaLeft, alphaRight;
};

/// dh_m, force_y_N, alpha_deg and d_force columns of a pullout.csv, found by header name;
/// alpha_left_deg and alpha_right_deg too, NaN in a file without them (an older run's).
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
  auto optionalColumn = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t alphaLeft = optionalColumn("alpha_left_deg"),
                    alphaRight = optionalColumn("alpha_right_deg");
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
      const double nan = std::numeric_limits<double>::quiet_NaN();
      run.alphaLeft.push_back(alphaLeft < fields.size() ? number(fields[alphaLeft]) : nan);
      run.alphaRight.push_back(alphaRight < fields.size() ? number(fields[alphaRight]) : nan);
    } catch (const std::exception&) {
      throw FileError(path.string() + ":" + std::to_string(row) + ": not a number");
    }
  }
  return run;
}

/// The linear fit's `name` in a summary's keys; NaN when it is missing or null.
double fitValue(const std::map<std::string, std::string>& json, const char* name) {
  const auto it = json.find(std::string("force_curve.linear_fit.") + name);
  if (it == json.end() || it->second == "null") return std::numeric_limits<double>::quiet_NaN();
  return std::strtod(it->second.c_str(), nullptr);
}

/// The phase-3 fit of summary.json as a two-point line over its range cut at the
/// curve's end; empty when the run has no summary or no fit.
Series fitLine(const std::filesystem::path& directory, const RunCurves& curves, const std::string& label,
               Rgb colour) {
  Series line{label + ": fit", {}, {}, LineStyle::Dashed, colour};
  if (curves.dh.empty()) return line;
  const std::map<std::string, std::string> json = readFlatSummary(directory);
  auto value = [&](const char* name) { return fitValue(json, name); };
  const double slope = value("slope_N_per_m"), intercept = value("intercept_N");
  const double lo = value("dh_lo_m"), hi = std::min(value("dh_hi_m"), curves.dh.back());
  if (!std::isfinite(slope) || !std::isfinite(intercept) || !(hi > lo)) return line;
  line.x = {lo * kMm, hi * kMm};
  line.y = {intercept + slope * lo, intercept + slope * hi};
  return line;
}

/// The steps of the paper's cross-mu velocity figure.
const std::vector<std::string> kVelocitySteps{"II", "V"};

/// A run's state to draw its steps' grains from: the world, the grains' angles at the
/// pull's start and the dh of that world.
struct DrawnState {
  World world;
  RotationReference reference;
  double dh = 0.0;
};

/// The newest readable checkpoint of the run; else (a checkpoint of another version) its
/// newest snapshot, whose grains are then drawn as they are turned at that snapshot (the
/// turn since each step is unknown without the pull's start angles). None without either.
std::optional<DrawnState> newestState(const std::filesystem::path& directory, const PulloutConfig& config) {
  std::vector<std::filesystem::path> checkpoints;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(directory / "checkpoints", error))
    if (entry.path().extension() == ".pdc") checkpoints.push_back(entry.path());
  std::sort(checkpoints.rbegin(), checkpoints.rend());  // zero-padded steps: newest first
  for (const std::filesystem::path& path : checkpoints) {
    try {
      const std::vector<char> bytes = readFile(path);
      const Pullout run = Pullout::deserialize(config, bytes.data(), bytes.size(), 1);
      return DrawnState{run.world(), run.rotationReference(), run.pullDisplacement()};
    } catch (const std::exception&) {
      // Damaged or of another version: the one before, or a snapshot.
    }
  }
  const std::map<long, SnapshotTime> times = readSnapshotTimes(directory);
  std::vector<std::filesystem::path> snapshots = snapshotStatesIn(directory);
  for (auto it = snapshots.rbegin(); it != snapshots.rend(); ++it) {
    try {
      const auto time = times.find(snapshotStateStep(*it));
      if (time == times.end() || !std::isfinite(time->second.dh)) continue;  // before the pull
      const std::vector<char> bytes = readFile(*it);
      return DrawnState{World::deserialize(bytes.data(), bytes.size(), 1), {}, time->second.dh};
    } catch (const std::exception&) {
      // Damaged: the one before.
    }
  }
  return std::nullopt;
}

/// velocity_steps_II_V.png: per run a row of its steps II and V (fieldStepsFigure), every
/// row on the largest force of all; a step a run did not reach is a panel of its walls and
/// plate titled "not reached". False when no run could be drawn.
bool drawVelocityRows(const std::vector<OverlayRun>& runs, const std::filesystem::path& png) {
  struct Row {
    const OverlayRun* run;
    PulloutConfig config;
    DrawnState state;
  };
  std::vector<Row> rows;
  double maxForce = 0.0;
  for (const OverlayRun& run : runs) {
    std::error_code error;
    if (!std::filesystem::exists(run.directory / "run.toml", error)) continue;
    PulloutConfig config = loadResolvedConfigFile((run.directory / "run.toml").string());
    std::optional<DrawnState> state = newestState(run.directory, config);
    if (!state) {
      std::fprintf(stderr, "polydem: %s: no checkpoint or snapshot to draw its steps II and V from\n",
                   run.directory.c_str());
      continue;
    }
    maxForce = std::max(maxForce, largestChainForce(run.directory / "fields", kVelocitySteps));
    rows.push_back({&run, std::move(config), std::move(*state)});
  }
  if (rows.empty()) return false;
  GrainPanels figure;
  figure.title = "Vertical velocity v_{y} / v_{plate} and force chains at steps II and V, one row per run";
  figure.columns = static_cast<int>(kVelocitySteps.size());
  for (const Row& row : rows) {
    const World& world = row.state.world;
    const std::filesystem::path fields = row.run->directory / "fields";
    for (const std::string& step : kVelocitySteps) {
      GrainPanels one = fieldStepsFigure(world, recordSettingsOf(row.config), row.state.dh,
                                         row.state.reference, fields, {step}, maxForce);
      GrainPicture panel;
      if (!one.panels.empty()) {
        panel = std::move(one.panels.front());
      } else {
        useVelocityKey(panel);
        if (maxForce > 0.0) panel.segmentKey = chainKey(maxForce);
        panel.title = step + ": not reached";
        // Walls cut above the bed, as the steps' panels draw them.
        const double top = world.highestGrainCentre();
        for (std::uint32_t tag : world.tags()) {
          if (world.body(tag).motion == Motion::Dynamic) continue;
          std::vector<Vec2> shape = world.worldShape(tag).vertices;
          for (Vec2& v : shape) v.y = std::min(v.y, top + 0.1 * row.config.box.width);
          panel.solidPolygons.push_back(std::move(shape));
        }
      }
      panel.title = row.run->label + "; " + panel.title;
      figure.panels.push_back(std::move(panel));
    }
  }
  drawGrainPanels(figure, png);
  return true;
}

}  // namespace

AcrossRuns acrossRuns(const std::vector<RunCurve>& curves) {
  AcrossRuns spread;
  const RunCurve* longest = nullptr;
  for (const RunCurve& c : curves)
    if (longest == nullptr || c.dh.size() > longest->dh.size()) longest = &c;
  if (longest == nullptr) return spread;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto at = [nan](const RunCurve& c, double x) {
    const std::size_t n = std::min(c.dh.size(), c.values.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (c.dh[i] == x) return c.values[i];
      if (i + 1 < n && c.dh[i] < x && x < c.dh[i + 1]) {
        const double t = (x - c.dh[i]) / (c.dh[i + 1] - c.dh[i]);
        return c.values[i] + t * (c.values[i + 1] - c.values[i]);  // NaN next to a NaN
      }
    }
    return nan;
  };
  spread.dh = longest->dh;
  for (const double x : spread.dh) {
    std::vector<double> readings;
    for (const RunCurve& c : curves)
      if (const double v = at(c, x); std::isfinite(v)) readings.push_back(v);
    if (readings.empty()) {
      spread.median.push_back(nan);
      spread.low.push_back(nan);
      spread.high.push_back(nan);
      continue;
    }
    std::sort(readings.begin(), readings.end());
    const std::size_t m = readings.size();
    spread.median.push_back(m % 2 == 1 ? readings[m / 2] : 0.5 * (readings[m / 2 - 1] + readings[m / 2]));
    spread.low.push_back(readings.front());
    spread.high.push_back(readings.back());
  }
  return spread;
}

std::pair<double, double> steadyMean(const std::vector<double>& dh, const std::vector<double>& values,
                                     double from) {
  std::vector<double> steady;
  for (std::size_t i = 0; i < std::min(dh.size(), values.size()); ++i)
    if (dh[i] >= from && std::isfinite(values[i])) steady.push_back(values[i]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (steady.empty()) return {nan, nan};
  const auto n = static_cast<double>(steady.size());
  double mean = 0.0;
  for (double v : steady) mean += v;
  mean /= n;
  double squares = 0.0;
  for (double v : steady) squares += (v - mean) * (v - mean);
  return {mean, steady.size() > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0};
}

std::vector<std::string> drawOverlayFigures(const std::vector<OverlayRun>& runs,
                                            const std::filesystem::path& out, const std::string& valueLabel) {
  std::filesystem::create_directories(out);
  LinePlot force{"Pullout force, dashed: phase-3 linear fits", "Δh (mm)", "F_{y} (N)", {}, {}};
  LinePlot alpha{"Cone side angle (positive: inward)", "Δh (mm)", "α (°)", {}, {}};
  LinePlot alphaLeft{"a) Cone side angle, left of the plate centre", "Δh (mm)", "α_{left} (°)", {}, {}};
  LinePlot alphaRight{"b) Cone side angle, right of the plate centre", "Δh (mm)", "α_{right} (°)", {}, {}};
  LinePlot dForce{"Force-weighted distance of plate contacts from its centre",
                  "Δh (mm)",
                  "d_{force} (half plate widths)",
                  {},
                  {}};
  LinePlot z1{"Coordination number in box 1", "Δh (mm)", "Z (contacts per grain)", {}, {}};
  LinePlot zc{"Coordination number in box c", "Δh (mm)", "Z (contacts per grain)", {}, {}};
  const char* muLabel = "μ_{eff} = med(|F_{T}|/F_{N}) / μ";
  LinePlot mu1{"Effective friction in box 1", "Δh (mm)", muLabel, {}, {}};
  LinePlot muc{"Effective friction in box c", "Δh (mm)", muLabel, {}, {}};
  LinePlot zSteady{"Steady-state coordination number (mean ± std from the phase-3 fit range's start)",
                   valueLabel,
                   "Z (contacts per grain)",
                   {},
                   {}};
  Series z1Steady{"Z_{1}", {}, {}, LineStyle::Markers, boxColour("1")};
  Series zcSteady{"Z_{c}", {}, {}, LineStyle::Markers, boxColour("c")};
  // Per box, in the order boxes first appear: each run's phi (unwrapped), e and long axis.
  std::vector<std::string> boxNames;
  std::map<std::string, std::array<std::vector<RunCurve>, 3>> directions;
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
    alphaLeft.series.push_back({run.label, dhMm, curves.alphaLeft, LineStyle::Markers, colour});
    alphaRight.series.push_back({run.label, dhMm, curves.alphaRight, LineStyle::Markers, colour});
    dForce.series.push_back({run.label, dhMm, curves.dForce, LineStyle::Line, colour});
    // The steady state: from the start of the phase-3 fit range (summary.json's, the
    // paper's 0.08 m scaled by the plate width) to the run's end.
    const double steadyFrom = fitValue(readFlatSummary(run.directory), "dh_lo_m");
    for (const BoxSeries& box : readBoxesCsv(run.directory / "boxes.csv")) {
      if (box.box == "1" || box.box == "c") {
        LinePlot& z = box.box == "1" ? z1 : zc;
        LinePlot& mu = box.box == "1" ? mu1 : muc;
        z.series.push_back({run.label, inMm(box.dh), box.coordinationNumber, LineStyle::Line, colour});
        mu.series.push_back({run.label, inMm(box.dh), box.effectiveFriction, LineStyle::Line, colour});
        const auto [mean, std] = steadyMean(box.dh, box.coordinationNumber, steadyFrom);
        Series& steady = box.box == "1" ? z1Steady : zcSteady;
        if (std::isfinite(mean) && std::isfinite(run.value)) {
          steady.x.push_back(run.value);
          steady.y.push_back(mean);
          steady.bandLow.push_back(mean - std);
          steady.bandHigh.push_back(mean + std);
        }
      }
      if (!directions.contains(box.box)) boxNames.push_back(box.box);
      auto& curvesOfBox = directions[box.box];
      curvesOfBox[0].push_back({box.dh, unwrappedOrientationDeg(box.phiDeg)});
      curvesOfBox[1].push_back({box.dh, box.elongation});
      curvesOfBox[2].push_back({box.dh, box.majorAxis});
    }
  }
  for (Series& fit : fits) force.series.push_back(std::move(fit));
  // Points in order of the setting, so that the band between them reads as a trend.
  for (Series* steady : {&z1Steady, &zcSteady}) {
    std::vector<std::size_t> order(steady->x.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return steady->x[a] < steady->x[b]; });
    Series sorted{steady->name, {}, {}, LineStyle::Markers, steady->colour};
    for (std::size_t k : order) {
      sorted.x.push_back(steady->x[k]);
      sorted.y.push_back(steady->y[k]);
      sorted.bandLow.push_back(steady->bandLow[k]);
      sorted.bandHigh.push_back(steady->bandHigh[k]);
    }
    *steady = std::move(sorted);
  }
  zSteady.series = {z1Steady, zcSteady};

  std::vector<LinePlot> directionPanels = directionEvolutionAxes();
  // Shorter titles than one run's: the spread has to fit the column too.
  directionPanels[0].title = "a) Orientation φ (unwrapped): median of the runs, min–max shaded";
  directionPanels[1].title = "b) Elongation e (log scale): median of the runs, min–max shaded";
  directionPanels[2].title = "c) Long axis (95 % contour): median of the runs, min–max shaded";
  for (const std::string& box : boxNames)
    for (std::size_t k = 0; k < directionPanels.size(); ++k) {
      const AcrossRuns spread = acrossRuns(directions[box][k]);
      directionPanels[k].series.push_back({"box " + box, inMm(spread.dh), spread.median, LineStyle::Line,
                                           boxColour(box), spread.low, spread.high});
    }

  std::vector<std::string> written;
  auto draw = [&](const LinePlot& plot, const char* name) {
    if (plot.series.empty()) return;
    plotLines(plot, out / name);
    written.emplace_back(name);
  };
  draw(force, "force_displacement.png");
  draw(alpha, "alpha.png");
  if (!alphaLeft.series.empty()) {
    plotPanels({alphaLeft, alphaRight}, kSingleColumnPt, 340, out / "alpha_sides.png");
    written.emplace_back("alpha_sides.png");
  }
  draw(dForce, "d_force.png");
  draw(z1, "coordination_box_1.png");
  draw(zc, "coordination_box_c.png");
  draw(mu1, "mu_eff_box_1.png");
  draw(muc, "mu_eff_box_c.png");
  draw(zSteady, "coordination_steady.png");
  if (!boxNames.empty()) {
    plotPanels(directionPanels, kSingleColumnPt, kDirectionEvolutionHeightPt,
               out / "direction_evolution.png");
    written.emplace_back("direction_evolution.png");
  }
  if (drawVelocityRows(runs, out / "velocity_steps_II_V.png"))
    written.emplace_back("velocity_steps_II_V.png");
  return written;
}

}  // namespace polydem::app
