// `polydem report DIR... [--out FILE.html] [--frames N] [--no-video]`: one self-contained
// HTML page (io/report_html) per run or sweep: the settings that matter, the summary
// table, every figure in reading order with a caption that says what it shows
// (runFigureOrder), and the pullout animated from the run's snapshots (the grains
// coloured by v_y / v_plate with the force chains, one frame per snapshot of the pull up to --frames,
// encoded as H.264 by ffmpeg; output.snapshot_interval = pull.record_interval gives one frame
// per record). `polydem run` writes DIR/report.html at the end of a job
// and `polydem analyze` again (output.report = false turns both off).
#include "commands.hpp"
#include "run_figures.hpp"

#include "figures/figures.hpp"
#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/report_html.hpp"
#include "io/run_directory.hpp"
#include "io/scene_toml.hpp"
#include "measure/field_steps.hpp"
#include "measure/sampling_boxes.hpp"
#include "version/version.hpp"
#include "world/world.hpp"

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace polydem::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string textOf(const fs::path& path) {
  const std::vector<char> bytes = readFile(path);
  return {bytes.begin(), bytes.end()};
}

std::string number(double value, const char* format = "%.4g") {
  if (!std::isfinite(value)) return "–";
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

/// summary.json's value at `path` ("force_curve/phases/dh_1_to_2_m"), or null.
const json* at(const json& root, const std::string& path) {
  const json* node = &root;
  std::size_t from = 0;
  while (from <= path.size()) {
    const std::size_t to = std::min(path.find('/', from), path.size());
    const std::string key = path.substr(from, to - from);
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &(*node)[key];
    from = to + 1;
  }
  return node;
}

std::string valueText(const json& root, const std::string& path, double scale = 1.0,
                      const char* format = "%.4g") {
  const json* v = at(root, path);
  if (v == nullptr || v->is_null()) return "–";
  if (v->is_boolean()) return v->get<bool>() ? "yes" : "no";
  if (v->is_number()) return number(v->get<double>() * scale, format);
  if (v->is_string()) return v->get<std::string>();
  return v->dump();
}

/// The headline numbers of a pullout run, as the paper reports them.
ReportTable summaryTable(const json& s) {
  ReportTable t;
  t.title = "Results";
  const std::string slope = valueText(s, "force_curve/linear_fit/slope_N_per_m") + " ± " +
                            valueText(s, "force_curve/linear_fit/slope_error_N_per_m");
  const std::string intercept = valueText(s, "force_curve/linear_fit/intercept_N") + " ± " +
                                valueText(s, "force_curve/linear_fit/intercept_error_N");
  t.rows = {
      {"peak force F_y (N)", valueText(s, "peak_force_N")},
      {"Δh at the peak (mm)", valueText(s, "peak_dh_m", 1e3)},
      {"smoothed peak force (N) at Δh (mm)", valueText(s, "force_curve/phases/smoothed_peak_force_N") +
                                                 " at " +
                                                 valueText(s, "force_curve/phases/smoothed_peak_dh_m", 1e3)},
      {"transition phase 1 → 2, Δh (mm)", valueText(s, "force_curve/phases/dh_1_to_2_m", 1e3)},
      {"transition phase 2 → 3, Δh (mm)", valueText(s, "force_curve/phases/dh_2_to_3_m", 1e3)},
      {"phase-3 fit: slope (N/m), errors: " + valueText(s, "force_curve/linear_fit/fit_error_method"), slope},
      {"phase-3 fit: intercept (N)", intercept},
      {"phase-3 fit range Δh (mm)", valueText(s, "force_curve/linear_fit/dh_lo_m", 1e3) + " – " +
                                        valueText(s, "force_curve/linear_fit/dh_hi_m", 1e3)},
      {"cone angle α_stable (°), ± standard error",
       valueText(s, "alpha_stable_deg") + " ± " + valueText(s, "alpha_stable_sem_deg")},
      {"spread of single records of α past the threshold (°)", valueText(s, "alpha_stable_std_deg")},
      {"α_stable, outermost-corner variant (°)", valueText(s, "alpha_edge_stable_deg")},
      {"bed height (m)", valueText(s, "bed_height_m")},
      {"plate depth below the surface (m)", valueText(s, "plate_depth_m")},
      {"packing fraction", valueText(s, "packing_fraction")},
      {"bed settled", valueText(s, "bed_settled")},
      {"grains", valueText(s, "grains", 1.0, "%.0f")},
      {"steps", valueText(s, "steps", 1.0, "%.0f")},
      {"wall time (s), threads", valueText(s, "wall_seconds", 1.0, "%.0f") + ", " + valueText(s, "threads")},
      {"speed (particle-steps/s)", valueText(s, "particle_steps_per_second", 1.0, "%.3g")},
      {"finished", valueText(s, "finished")},
  };
  return t;
}

ReportTable settingsTable(const PulloutConfig& c) {
  ReportTable t;
  t.title = "Settings";
  t.rows = {
      {"preset, seed", c.run.preset + ", " + std::to_string(c.run.seed)},
      {"grains below / above the plate",
       std::to_string(c.deposition.grainsBelow) + " / " + std::to_string(c.deposition.grainsAbove)},
      {"grain corners, mean radius (m)", std::to_string(c.grains.minCorners) + "–" +
                                             std::to_string(c.grains.maxCorners) + ", " +
                                             number(c.grains.meanRadius)},
      {"box width (m)", number(c.box.width)},
      {"plate width × thickness (m)", number(c.plate.width) + " × " + number(c.plate.thickness)},
      {"plate velocity (m/s)", number(c.plate.velocity)},
      {"friction μ (pull), μ (deposition)",
       number(c.contact.tangential.friction) + ", " + number(c.deposition.friction)},
      {"Young's modulus Y (N/m), damping γ",
       number(c.contact.normal.youngModulus) + ", " + number(c.contact.normal.damping)},
      {"time step (s)", number(c.time.dt)},
      {"pull duration (s), record interval (s)",
       number(c.pull.duration) + ", " + number(c.pull.recordInterval)},
  };
  return t;
}

/// A figure of the report: its file in figures/ and what it shows.
struct FigureCaption {
  std::string file;
  std::string caption;
  bool beforeVideos = false;  ///< before the animation: the force curve, the run's result
};

/// A run's figures in reading order: the force curve (before the animation of the pull)
/// and the plate's other measures, then the fields at the steps (porosity, velocity, the velocity with force
/// chains side by side, rotation; each at the steps in their order), then the sampling boxes (where they are,
/// then what was measured in them).
std::vector<FigureCaption> runFigureOrder(const PulloutConfig& config) {
  std::vector<FigureCaption> order{
      {"force_displacement.png",
       "Force on the plate against its displacement Δh, with the smoothed curve, the phases shaded, "
       "the linear fit of phase 3 (dashed) and the field steps marked.",
       true},
      {"alpha.png",
       "Cone side angle α of the grains moving with the plate against Δh, from the mean corners and "
       "from the outermost corners of the cone (positive: inward)."},
      {"d_force.png",
       "Force-weighted distance of the plate's contacts from its centre, in half plate widths, "
       "against Δh."},
  };
  std::vector<std::string> steps;
  for (const auto& [name, dh] : fieldSteps(recordSettingsOf(config))) steps.push_back(name);
  for (const std::string& step : steps)
    order.push_back(
        {"porosity_step_" + step + ".png",
         "Porosity of the bed at step " + step + ", per grain that of the cell its centre lies in."});
  for (const std::string& step : steps)
    order.push_back({"velocity_step_" + step + ".png",
                     "Vertical velocity v_y / v_plate of the grains at step " + step +
                         ", with the force chains (line width in proportion to the normal force)."});
  order.push_back(
      {"fields_steps.png",
       "Vertical velocity and force chains at every step side by side, on one colour and one force "
       "scale."});
  for (const std::string& step : steps)
    order.push_back(
        {"rotation_step_" + step + ".png", "Rotation of each grain since the pull started, at step " + step +
                                               " (counter-clockwise positive)."});
  order.push_back(
      {"box_locations.png",
       "The sampling boxes at the pull's start, each in the colour it has in every figure below."});
  order.push_back({"coordination.png", "Coordination number Z (contacts per grain) in each box against Δh."});
  order.push_back(
      {"mu_eff.png",
       "Effective friction μ_eff, the median of |F_T| / F_N over the contacts in each box divided "
       "by μ, against Δh."});
  order.push_back({"downflow.png",
                   "Down-flow of the grains moving down in each box but c against Δh: moving mean and one "
                   "moving standard deviation about it."});
  order.push_back({"direction_evolution.png",
                   "The force ellipse of each box against Δh: orientation φ of its long axis (unwrapped), "
                   "elongation (log scale) and length of the long axis."});
  for (const auto& [name, box] : samplingBoxes(recordSettingsOf(config), Vec2{0.0, 0.0}, Vec2{0.0, 0.0}))
    order.push_back({"rose_box_" + name + ".png",
                     "Normal contact forces F_N n in box " + name +
                         " at the pull's start and at each step, with their 95 % ellipse, all roses on one "
                         "scale."});
  return order;
}

/// A sweep's overlays (overlay_figures) in reading order.
std::vector<FigureCaption> sweepFigureOrder() {
  return {
      {"force_displacement.png",
       "Force on the plate against its displacement Δh for every run, with each run's linear fit of "
       "phase 3 (dashed)."},
      {"alpha.png", "Cone side angle α against Δh for every run (positive: inward)."},
      {"d_force.png",
       "Force-weighted distance of the plate's contacts from its centre against Δh for every run."},
      {"coordination_box_1.png", "Coordination number Z in box 1 against Δh for every run."},
      {"coordination_box_c.png", "Coordination number Z in box c against Δh for every run."},
      {"alpha_sides.png", "Cone side angle α on the left and on the right of the plate centre against Δh."},
      {"mu_eff_box_1.png", "Effective friction μ_eff in box 1 against Δh for every run."},
      {"mu_eff_box_c.png", "Effective friction μ_eff in box c against Δh for every run."},
      {"direction_evolution.png",
       "Force ellipse per box: orientation φ, elongation e and long axis, the median over the runs with "
       "the smallest to largest shaded."},
      {"coordination_steady.png",
       "Steady-state Z in boxes 1 and c (mean ± std from the phase-3 fit range on) against the swept "
       "setting."},
      {"velocity_steps_II_V.png",
       "v_y / v_plate and force chains at steps II and V, one row per run, on one colour and force scale."},
  };
}

/// The PNGs of `folder`: those of `order` first, in its order with its captions, then any
/// other by name, captioned with its file name (so that no figure is left out).
std::vector<ReportImage> imagesIn(const fs::path& folder, const std::vector<FigureCaption>& order) {
  std::vector<fs::path> files;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(folder, error))
    if (entry.path().extension() == ".png" && !isTemporaryFileName(entry.path().filename().string()))
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  std::vector<ReportImage> images;
  for (const FigureCaption& figure : order) {
    const auto found = std::find(files.begin(), files.end(), folder / figure.file);
    if (found == files.end()) continue;
    images.push_back({figure.caption, textOf(*found), figure.beforeVideos});
    files.erase(found);
  }
  for (const fs::path& file : files) images.push_back({file.filename().string(), textOf(file)});
  return images;
}

/// One frame: the grains coloured by v_y / v_plate, the force chains, walls cut at `ceiling`.
void drawFrame(const World& world, const PulloutConfig& config, double ceiling, const std::string& title,
               const fs::path& png) {
  GrainPicture p;
  p.widthPt = kSingleColumnPt;  // 1004 px at 300 dpi: a frame of a video, not a page figure
  double maxForce = 0.0;
  for (const ContactRecord& c : world.contacts()) maxForce = std::max(maxForce, c.normalForce);
  for (std::uint32_t tag : world.tags()) {
    const BodyState b = world.body(tag);
    std::vector<Vec2> shape = world.worldShape(tag).vertices;
    if (b.motion != Motion::Dynamic) {
      for (Vec2& v : shape) v.y = std::min(v.y, ceiling);
      p.solidPolygons.push_back(shape);
      continue;
    }
    p.polygons.push_back(shape);
    p.values.push_back(config.plate.velocity != 0.0 ? b.velocity.y / config.plate.velocity : b.velocity.y);
  }
  for (const ContactRecord& c : world.contacts()) {
    const BodyState a = world.body(c.tagA);
    const BodyState b = world.body(c.tagB);
    const double width = chainWidthPt(c.normalForce, maxForce);
    if (a.motion == Motion::Dynamic) p.segments.push_back({a.position, c.point, width});
    if (b.motion == Motion::Dynamic) p.segments.push_back({c.point, b.position, width});
  }
  p.title = title;
  useVelocityKey(p);
  drawGrains(p, png);
}

std::string shellQuoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// The pullout animated from the run's snapshots, or a note why not.
std::optional<ReportVideo> pulloutVideo(const fs::path& root, const PulloutConfig& config, int frames,
                                        std::vector<std::string>& notes) {
  std::vector<fs::path> states = snapshotStatesIn(root);
  if (states.size() < 2) {
    notes.push_back("No animation: the run has fewer than two snapshots.");
    return std::nullopt;
  }
  if (std::system("command -v ffmpeg >/dev/null 2>&1") != 0) {
    notes.push_back("No animation: ffmpeg is not installed.");
    return std::nullopt;
  }
  const std::map<long, SnapshotTime> times = readSnapshotTimes(root);
  // The pullout is the pull: the states of the deposition (loose rows falling from twice
  // the bed's height) are shown only when the pull has fewer than two.
  std::vector<fs::path> pulling;
  for (const fs::path& state : states) {
    const auto found = times.find(snapshotStateStep(state));
    if (found != times.end() && std::isfinite(found->second.dh)) pulling.push_back(state);
  }
  if (pulling.size() >= 2) states = pulling;
  if (static_cast<int>(states.size()) > frames) {  // evenly spaced, first and last kept
    std::vector<fs::path> chosen;
    for (int i = 0; i < frames; ++i)
      chosen.push_back(states[static_cast<std::size_t>(
          std::llround(static_cast<double>(i) * static_cast<double>(states.size() - 1) / (frames - 1)))]);
    states = chosen;
  }
  const fs::path work = fs::temp_directory_path() / ("polydem-report-" + std::to_string(::getpid()));
  fs::create_directories(work);
  ReportVideo video;
  video.framesPerSecond = 4.0;
  try {
    // One view for every frame: up to the highest grain centre of any, and a margin.
    double ceiling = 0.0;
    for (const fs::path& state : states) {
      const std::vector<char> bytes = readFile(state);
      const World world = World::deserialize(bytes.data(), bytes.size(), 1);
      for (std::uint32_t tag : world.tags())
        if (world.body(tag).motion == Motion::Dynamic)
          ceiling = std::max(ceiling, world.body(tag).position.y);
    }
    ceiling += 0.1 * config.box.width;
    for (std::size_t i = 0; i < states.size(); ++i) {
      const std::vector<char> bytes = readFile(states[i]);
      const World world = World::deserialize(bytes.data(), bytes.size(), 1);
      const auto found = times.find(snapshotStateStep(states[i]));
      const double t = found != times.end() ? found->second.time : world.time();
      const double dh = found != times.end() ? found->second.dh : std::nan("");
      std::string label = "t = " + number(t, "%.4f") + " s";
      label += std::isfinite(dh) ? ", Δh = " + number(1e3 * dh, "%.2f") + " mm" : " (before the pull)";
      video.frameLabels.push_back(label);
      char name[32];
      std::snprintf(name, sizeof(name), "frame-%04zu.png", i);
      drawFrame(world, config, ceiling, label, work / name);
    }
    const fs::path mp4 = work / "pullout.mp4";
    const std::string command = "ffmpeg -v error -y -framerate 4 -i " +
                                shellQuoted((work / "frame-%04d.png").string()) +
                                // White room below the frame, a sixth of its height, for the
                                // browser's controls, which would cover the x axis' label.
                                " -vf 'scale=trunc(iw/2)*2:trunc(ih/2)*2,pad=iw:ih+2*trunc(ih/12):0:0:white'"
                                " -c:v libx264 -pix_fmt yuv420p "
                                "-movflags +faststart " +
                                shellQuoted(mp4.string()) + " </dev/null";
    if (std::system(command.c_str()) != 0)
      throw FileError("ffmpeg could not encode the frames of " + root.string());
    video.mp4 = textOf(mp4);
  } catch (...) {
    std::error_code error;
    fs::remove_all(work, error);
    throw;
  }
  std::error_code error;
  fs::remove_all(work, error);
  return video;
}

std::vector<ReportSection> runSections(const fs::path& root, const ReportArguments& args) {
  // Not RunDirectory::open: `polydem run` writes the report while it holds the directory's lock.
  const fs::path configPath = root / "run.toml";
  const std::string tomlText = textOf(configPath);
  ReportSection section;
  section.title = "Run " + root.string();
  json summary;
  try {
    summary = json::parse(textOf(root / "summary.json"));
  } catch (const json::exception& e) {
    throw FileError((root / "summary.json").string() + ": not valid JSON: " + e.what());
  }
  if (isSceneText(tomlText, configPath.string())) {
    section.notes.push_back("A scene run: its tables are the CSV files of the run directory.");
    ReportTable t;
    t.title = "summary.json";
    for (const auto& [key, value] : summary.items()) t.rows.push_back({key, value.dump()});
    section.tables.push_back(t);
    return {section};
  }
  const PulloutConfig config = loadResolvedConfigFile(configPath.string());
  section.tables.push_back(settingsTable(config));
  section.tables.push_back(summaryTable(summary));
  if (!args.noVideo)
    if (std::optional<ReportVideo> video = pulloutVideo(root, config, args.frames, section.notes))
      section.videos.push_back(std::move(*video));
  section.images = imagesIn(root / "figures", runFigureOrder(config));
  if (section.images.empty()) section.notes.push_back("No figures yet: the run has not finished.");
  return {section};
}

std::vector<ReportSection> sweepSections(const fs::path& root) {
  ReportSection section;
  section.title = "Sweep " + root.string();
  ReportTable table;
  table.title = "The runs (sweep.csv)";
  std::stringstream csv(textOf(root / "sweep.csv"));
  std::string line;
  bool first = true;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    if (first)
      table.header = cells;
    else
      table.rows.push_back(cells);
    first = false;
  }
  section.tables.push_back(table);
  section.images = imagesIn(root / "figures", sweepFigureOrder());
  return {section};
}

}  // namespace

std::string writeReport(const std::vector<std::string>& directories, const std::string& out,
                        const ReportArguments& args) {
  std::vector<ReportSection> sections;
  for (const std::string& directory : directories) {
    std::error_code error;
    if (!fs::is_directory(directory, error))
      throw FileError(directory + ": not a directory (report takes run or sweep directories)");
    std::vector<ReportSection> more = fs::exists(fs::path(directory) / "sweep.csv")
                                          ? sweepSections(directory)
                                          : runSections(directory, args);
    for (ReportSection& s : more) sections.push_back(std::move(s));
  }
  const std::string title = directories.size() == 1
                                ? "polydem report: " + directories.front()
                                : "polydem report: " + std::to_string(directories.size()) + " runs";
  const fs::path path = out.empty() ? fs::path(directories.front()) / "report.html" : fs::path(out);
  writeFileAtomically(path, reportHtml(title, sections, "polydem " + polydemProvenance()));
  return path.string();
}

int reportCommand(const ReportArguments& args) {
  if (args.directories.size() > 1 && args.out.empty())
    throw ConfigError("report of several directories needs --out FILE.html");
  const std::string path = writeReport(args.directories, args.out, args);
  std::fprintf(stderr, "polydem: report written to %s\n", path.c_str());
  return kExitOk;
}

}  // namespace polydem::app
