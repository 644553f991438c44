// `polydem sweep CONFIG --set KEY=V1,V2,... [--seeds LIST] --out DIR [--part K/N]
// [--ranks-per-run K]`: the mu campaign. Each point of the grid (io/sweep.hpp) is an
// ordinary run directory DIR/<point>, started or continued by the caller's `polydem run`
// and `polydem resume` (nothing of the run is done here), so a point's runs share the
// deposited-bed cache of `polydem run`: a sweep over contact.mu deposits once per seed.
// Run again after a stop, the sweep skips the finished points and resumes the
// interrupted one from its checkpoint; the table and figures are then written again from
// every run directory on disk, so the last of several --part shares to finish writes the
// whole table.
//
// Every point's configuration is resolved and checked, and every existing point
// directory compared with it, before anything is written: bad input leaves nothing.
// Under mpirun with --ranks-per-run, this process runs its group's share of the points
// and rank 0 of mpirun writes the table once every group is done (run/sweep_groups.hpp).
#include "run/sweep_launch.hpp"

#include "io/config_toml.hpp"
#include "io/files.hpp"
#include "io/scene_toml.hpp"
#include "io/sweep.hpp"
#include "parallel/communicator.hpp"
#include "run/stop_signal.hpp"
#include "run/sweep_groups.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

namespace polydem {
namespace {

namespace fs = std::filesystem;

struct PlannedPoint {
  SweepPoint point;
  RunRequest run;  ///< as `polydem run` would get it for this point
};

/// What is in a point's folder already.
enum class PointState { Absent, Started, Resumable, Finished };

bool onlyTemporaries(const fs::path& folder) {
  std::error_code error;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(folder, error))
    if (entry.is_regular_file() && !isTemporaryFileName(entry.path().filename().string())) return false;
  return true;
}

/// The point's folder: absent (or holding nothing but temporaries), started without a
/// checkpoint to go on from, resumable, or finished. ConfigError when it holds a run
/// whose settings are not the point's (other than those a resume may change) or
/// something that is not a run directory.
PointState inspect(const fs::path& folder, const PulloutConfig& config) {
  std::error_code error;
  if (!fs::exists(folder, error)) return PointState::Absent;
  if (!fs::exists(folder / "run.toml", error)) {
    if (onlyTemporaries(folder)) return PointState::Absent;
    throw ConfigError("sweep: " + folder.string() +
                      " exists and is not a run directory (no run.toml); give another --out or move it away");
  }
  const PulloutConfig existing = loadResolvedConfigFile((folder / "run.toml").string());
  const auto ours = configValues(config);
  const auto theirs = configValues(existing);
  for (std::size_t i = 0; i < ours.size(); ++i)
    if (ours[i].second != theirs[i].second && !resumableKey(ours[i].first))
      throw ConfigError("sweep: " + folder.string() + " holds a run with other settings (" + ours[i].first +
                        " = " + theirs[i].second + " there, " + ours[i].second +
                        " for this sweep); give another --out or move it away");
  if (readRunResult(folder).status == RunResult::Status::Finished) return PointState::Finished;
  // open() also refuses a run directory another process is writing.
  return RunDirectory::open(folder).checkpoints().empty() ? PointState::Started : PointState::Resumable;
}

std::string legendOf(const std::vector<SweepAxis>& axes, const SweepPoint& point) {
  std::string label;
  for (std::size_t a = 0; a < axes.size(); ++a)
    label += (a == 0 ? "" : ", ") + axes[a].shortName + " = " + point.values[a];
  return label;
}

/// sweep.csv, sweep.md and figures/ from what every point's directory holds now.
void writeTable(const fs::path& out, const std::vector<SweepAxis>& axes,
                const std::vector<SweepPoint>& points, const SweepHooks& hooks) {
  std::vector<RunResult> results;
  std::vector<SweepRun> finished;
  for (const SweepPoint& point : points) {
    RunResult result;
    try {
      result = readRunResult(out / point.name);
    } catch (const FileError& e) {
      std::fprintf(stderr, "polydem: sweep: %s (taken as not finished)\n", e.what());
      result.status = RunResult::Status::Stopped;
    }
    if (result.status == RunResult::Status::Finished)
      finished.push_back({out / point.name, legendOf(axes, point)});
    results.push_back(std::move(result));
  }
  writeFileAtomically(out / "sweep.csv", sweepCsv(axes, points, results));
  writeFileAtomically(out / "sweep.md", sweepMarkdown(axes, points, results));
  if (!finished.empty() && hooks.overlay) hooks.overlay(finished, out / "figures");
  std::printf("sweep: %zu of %zu runs finished; table in %s and %s\n", finished.size(), points.size(),
              (out / "sweep.csv").c_str(), (out / "sweep.md").c_str());
}

/// The sweep's grid and the points this process runs, each checked against its folder.
struct SweepPlan {
  std::vector<SweepAxis> axes;
  std::vector<SweepPoint> points;  ///< the whole grid
  std::vector<PlannedPoint> planned;
  std::vector<PointState> states;  ///< of the planned points
  SweepPart part;
  fs::path out;
};

/// Every point's configuration resolved and checked; the points of this --part share and
/// `group` planned and their folders inspected (every point's folder on rank 0 of a
/// sweep over groups of ranks, which checks them all before any group starts). Writes
/// nothing.
SweepPlan planSweep(const SweepRequest& args, const SweepGroup& group) {
  if (!args.configFile.empty() && isSceneText(readConfigText(args.configFile), args.configFile))
    throw ConfigError("sweep: " + args.configFile +
                      " is a scene; a sweep runs pullouts (a preset or a pullout "
                      "configuration file)");
  SweepPlan plan;
  // Lists of two or more values are axes, single values go to every run (given again,
  // the later replaces the earlier, as in `polydem run`); --seeds is always an axis, the
  // innermost. A key is an axis at most once, and never both an axis and a single value.
  std::vector<SweepAxis>& axes = plan.axes;
  std::vector<std::string> everyRun;
  std::map<std::string, std::size_t> singles;  // key -> index in everyRun
  auto add = [&](SweepAxis axis, const std::string& given) {
    const bool single = axis.values.size() == 1 && given.starts_with("--set");
    const bool isAxis =
        std::any_of(axes.begin(), axes.end(), [&](const SweepAxis& a) { return a.key == axis.key; });
    if (isAxis || (!single && singles.contains(axis.key)))
      throw ConfigError("sweep " + given + ": '" + axis.key +
                        "' is given twice (a key is either one list of values or one value for every run)");
    const std::string assignment = axis.key + "=" + axis.values.front();
    if (!single)
      axes.push_back(std::move(axis));
    else if (const auto it = singles.find(axis.key); it != singles.end())
      everyRun[it->second] = assignment;
    else {
      singles[axis.key] = everyRun.size();
      everyRun.push_back(assignment);
    }
  };
  for (const std::string& set : args.sets) add(parseSweepAxis(set, "--set"), "--set " + set);
  if (args.seedsGiven) add(parseSweepAxis("run.seed=" + args.seeds, "--seeds"), "--seeds " + args.seeds);
  if (axes.empty())
    throw ConfigError(
        "sweep: nothing to sweep: give --set KEY=V1,V2,... with two or more values, or --seeds "
        "LIST (a single run is `polydem run`)");
  plan.points = sweepPoints(axes);
  if (args.out.empty())
    throw ConfigError("sweep --out DIR is required: the folder for the sweep's run directories and tables");
  plan.part = args.part.empty() ? SweepPart{} : parseSweepPart(args.part);
  plan.out = args.out;

  const bool checksAll = group.grouped && Communicator::world().isRoot();
  std::size_t inPart = 0;  // the points of the --part share so far: a group takes every count-th
  for (const SweepPoint& point : plan.points) {
    PlannedPoint p{
        point,
        {args.preset, args.configFile, everyRun, (plan.out / point.name).string(), args.threads, false}};
    for (const std::string& assignment : point.assignments(axes)) p.run.overrides.push_back(assignment);
    PulloutConfig config;
    try {
      config = resolveConfig(p.run);
    } catch (const ConfigError& e) {
      throw ConfigError("sweep point " + point.name + ": " + e.what());
    }
    if (!plan.part.holds(point)) continue;
    const bool ours =
        inPart++ % static_cast<std::size_t>(group.count) == static_cast<std::size_t>(group.index);
    if (!ours && !checksAll) continue;
    const PointState state = inspect(plan.out / point.name, config);
    if (!ours) continue;
    plan.states.push_back(state);
    plan.planned.push_back(std::move(p));
  }
  return plan;
}

/// "share 1/2, group 2 of 3" for the messages; empty for a whole sweep in one process.
std::string shareOf(const SweepPart& part, const SweepGroup& group) {
  std::string text;
  if (part.n > 1) text = "share " + std::to_string(part.k) + "/" + std::to_string(part.n);
  if (group.count > 1)
    text += (text.empty() ? "" : ", ") + std::string("group ") + std::to_string(group.index + 1) + " of " +
            std::to_string(group.count);
  return text;
}

}  // namespace

int sweepRequested(const SweepRequest& args, const SweepHooks& hooks) {
  const SweepGroup group = sweepGroupOf(args.ranksPerRun);
  SweepPlan plan;
  try {
    plan = planSweep(args, group);
  } catch (...) {
    if (group.grouped) meetPlanned(false);  // every group stops; this process says why
    throw;
  }
  if (group.grouped && !meetPlanned(true)) return kExitUserError;  // rank 0 of mpirun said why
  const std::vector<SweepPoint>& points = plan.points;
  const fs::path& out = plan.out;

  // Everything is checked: from here on DIR may change.
  fs::create_directories(out);
  installStopHandlers();  // a signal between two runs stops the sweep too
  int status = kExitOk;
  const std::string share = shareOf(plan.part, group);
  for (std::size_t i = 0; i < plan.planned.size(); ++i) {
    const PlannedPoint& p = plan.planned[i];
    std::printf("sweep: point %zu of %zu, %s%s%s%s", p.point.index + 1, points.size(), p.point.name.c_str(),
                share.empty() ? "" : " (", share.c_str(), share.empty() ? "" : ")");
    int rc = kExitOk;
    try {
      switch (plan.states[i]) {
        case PointState::Finished:
          std::printf(": finished already\n");
          continue;
        case PointState::Resumable:
          std::printf(": resuming\n");
          std::fflush(stdout);
          rc = hooks.resume({p.run.out, args.threads, {}});
          break;
        case PointState::Started:
        case PointState::Absent: {
          std::printf(": running\n");
          std::fflush(stdout);
          RunRequest run = p.run;
          run.force = plan.states[i] == PointState::Started;  // begun, but no checkpoint yet
          rc = hooks.run(run);
          break;
        }
      }
    } catch (const std::exception& e) {
      // A damaged checkpoint, a folder another process holds: that point fails, the
      // others go on.
      // (A RunFailure that leaves a run is a figure that could not be drawn.)
      if (dynamic_cast<const FileError*>(&e) == nullptr && dynamic_cast<const ConfigError*>(&e) == nullptr &&
          dynamic_cast<const RunFailure*>(&e) == nullptr)
        throw;
      std::fprintf(stderr, "polydem: error: sweep point %s: %s\n", p.point.name.c_str(), e.what());
      rc = kExitFailure;
    }
    if (rc == kExitOk && stopRequested() != 0) rc = 128 + stopRequested();  // after the run's end
    if (rc > 128) {  // stopped by a signal: the sweep stops with it, to be run again
      std::fprintf(stderr, "polydem: sweep stopped at point %s; run the same command again to go on\n",
                   p.point.name.c_str());
      status = rc;
      break;
    }
    if (rc != kExitOk) {
      std::fprintf(stderr,
                   "polydem: sweep point %s did not finish (exit status %d); going on with the others\n",
                   p.point.name.c_str(), rc);
      status = kExitFailure;
    }
  }
  if (plan.planned.empty())
    std::printf("sweep: %s holds none of the %zu points\n", share.c_str(), points.size());
  if (group.grouped) {
    // Every group's points are done (or stopped): rank 0 of mpirun writes the table once.
    status = meetFinished(status);
    if (!Communicator::world().isRoot()) return status;
  }
  writeTable(out, plan.axes, points, hooks);
  return status;
}

}  // namespace polydem
