// The pullout and scene jobs through `polydem run` and `polydem resume` as functions
// (run/launch.hpp): a run stopped part-way and resumed writes the same tables, byte for
// byte, and ends in the same state as one that ran through; `resume --set` of a key
// that shapes the checkpointed state is refused before anything is written.
#include "io/config_toml.hpp"
#include "io/scene_toml.hpp"
#include "run/checkpoint_choice.hpp"
#include "run/launch.hpp"
#include "run/stop_signal.hpp"
#include "run_test_support.hpp"
#include "scenario/pullout.hpp"
#include "scenario/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace polydem {
namespace {

namespace fs = std::filesystem;

/// The tiny preset cut to 20 + 40 grains, 0.05 s per deposition stage (unsettled,
/// allowed: these tests are about the files), 0.02 s of pull (9 records) and a
/// checkpoint every 1000 steps: 26000 steps of 60 grains, a few seconds.
const std::vector<std::string> kShortTiny = {
    "deposition.grains_below=20",      "deposition.grains_above=40", "deposition.max_settle_time=0.05",
    "deposition.allow_unsettled=true", "pull.duration=0.02",         "output.checkpoint_interval=0.005",
};

const std::string kImpactScene = std::string(POLYDEM_EXAMPLES_DIR) + "/two_grain_impact.toml";

/// Every file below `root` (its path relative to `root`) with its bytes.
std::map<std::string, std::string> treeOf(const fs::path& root) {
  std::map<std::string, std::string> tree;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string name = fs::relative(entry.path(), root).string();
    tree[name] = entry.is_regular_file() ? readText(entry.path()) : std::string("(folder)");
  }
  return tree;
}

/// A display that keeps what is said and raises SIGTERM the first time `stopWhen` is true of
/// a chunk's progress, as a signal from outside would arrive between two chunks.
struct StoppingDisplay {
  std::function<bool(const RunProgress&)> stopWhen = [](const RunProgress&) { return false; };
  bool raised = false;
  std::vector<std::string> said;
  RunnerDisplay display() {
    RunnerDisplay d;
    d.say = [this](const std::string& line) { said.push_back(line); };
    d.progress = [this](const RunProgress& p) {
      if (!raised && stopWhen(p)) {
        raised = true;
        std::raise(SIGTERM);
      }
    };
    return d;
  }
};

class Jobs : public ::testing::Test {
 protected:
  void SetUp() override {
    clearStopRequest();
    // Each test its own bed cache: none of the user's, none of another test's.
    useCache("cache");
  }
  void TearDown() override {
    clearStopRequest();
    ::unsetenv("POLYDEM_CACHE");
  }

  void useCache(const std::string& name) const {
    ::setenv("POLYDEM_CACHE", (scratch_.path() / name).c_str(), 1);
  }
  std::string out(const std::string& name) const { return (scratch_.path() / name).string(); }

  int runTiny(const std::string& name, StoppingDisplay& display) const {
    RunRequest request;
    request.preset = "tiny";
    request.overrides = kShortTiny;
    request.out = out(name);
    request.threads = 1;
    return runRequested(request, {}, display.display());
  }
  int runScene(const std::string& name, StoppingDisplay& display) const {
    RunRequest request;
    request.configFile = kImpactScene;
    request.out = out(name);
    request.threads = 1;
    return runRequested(request, {}, display.display());
  }
  int resume(const std::string& name, const std::vector<std::string>& overrides = {}) const {
    clearStopRequest();
    ResumeRequest request;
    request.directory = out(name);
    request.threads = 1;
    request.overrides = overrides;
    StoppingDisplay quiet;
    return resumeRequested(request, {}, quiet.display());
  }
  /// Removes the newest checkpoint (the one a stop wrote), so that a resume goes on from
  /// the one before and must cut the tables back to it.
  void dropNewestCheckpoint(const std::string& name) const {
    const RunDirectory dir = RunDirectory::open(out(name));
    const std::vector<fs::path> files = dir.checkpoints();
    ASSERT_EQ(files.size(), 2u);
    fs::remove(files.back());
  }

  std::uint64_t pulloutStateHash(const std::string& name) const {
    const RunDirectory dir = RunDirectory::open(out(name));
    const PulloutConfig config = loadResolvedConfigFile(dir.configPath().string());
    const LoadedRun<Pullout> loaded = loadNewestRun<Pullout>(dir, config, 1);
    EXPECT_TRUE(loaded.run.done());
    return loaded.run.world().stateHash();
  }
  std::uint64_t sceneStateHash(const std::string& name) const {
    const RunDirectory dir = RunDirectory::open(out(name));
    const SceneConfig config = loadSceneFile(dir.configPath().string());
    const LoadedRun<Scene> loaded = loadNewestRun<Scene>(dir, config, 1);
    EXPECT_TRUE(loaded.run.done());
    return loaded.run.world().stateHash();
  }

  void expectSameFile(const std::string& a, const std::string& b, const std::string& file) const {
    const fs::path pa = fs::path(out(a)) / file, pb = fs::path(out(b)) / file;
    ASSERT_TRUE(fs::exists(pa)) << pa;
    ASSERT_TRUE(fs::exists(pb)) << pb;
    EXPECT_EQ(readText(pa), readText(pb)) << file << " of " << a << " and " << b << " differ";
  }

  ScratchFolder scratch_;
};

TEST_F(Jobs, APulloutStoppedInTheDepositionAndResumedMatchesAWholeRun) {
  StoppingDisplay whole;
  ASSERT_EQ(runTiny("whole", whole), kExitOk);

  // A cache of its own: the stopped run deposits its bed itself, across the stop.
  useCache("cache-stopped");
  StoppingDisplay stopping;
  stopping.stopWhen = [](const RunProgress& p) { return p.stage == "deposit" && p.simulatedSeconds > 0.03; };
  ASSERT_EQ(runTiny("stopped", stopping), 128 + SIGTERM);
  ASSERT_TRUE(stopping.raised);
  // Stopped before the pull: pullout.csv holds its header only.
  const std::string stoppedCsv = readText(fs::path(out("stopped")) / "pullout.csv");
  EXPECT_EQ(std::count(stoppedCsv.begin(), stoppedCsv.end(), '\n'), 1) << stoppedCsv;
  ASSERT_EQ(resume("stopped"), kExitOk);

  for (const char* file : {"pullout.csv", "boxes.csv"}) expectSameFile("whole", "stopped", file);
  EXPECT_EQ(pulloutStateHash("whole"), pulloutStateHash("stopped"));
  // Nine records of the pull, 0.0025 s apart.
  const std::string csv = readText(fs::path(out("whole")) / "pullout.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 9);
}

TEST_F(Jobs, APulloutStoppedInThePullAndResumedFromAnOlderCheckpointMatchesAWholeRun) {
  StoppingDisplay whole;
  ASSERT_EQ(runTiny("whole", whole), kExitOk);

  // From the cached bed this time; stopped half-way through the pull, and resumed from the
  // checkpoint before the stop's: pullout.csv and boxes.csv are cut back to its records.
  StoppingDisplay stopping;
  stopping.stopWhen = [](const RunProgress& p) { return p.stage == "pull" && p.dh > 2.5e-4; };
  ASSERT_EQ(runTiny("stopped", stopping), 128 + SIGTERM);
  ASSERT_TRUE(stopping.raised);
  dropNewestCheckpoint("stopped");
  ASSERT_EQ(resume("stopped"), kExitOk);
  EXPECT_NE(readText(fs::path(out("stopped")) / "run.log").find("deposited bed loaded from the cache"),
            std::string::npos);

  for (const char* file : {"pullout.csv", "boxes.csv"}) expectSameFile("whole", "stopped", file);
  EXPECT_EQ(pulloutStateHash("whole"), pulloutStateHash("stopped"));
}

TEST_F(Jobs, AHeldPulloutResumedWithAllowUnsettledMatchesARunThatAllowedItFromTheStart) {
  StoppingDisplay whole;
  ASSERT_EQ(runTiny("whole", whole), kExitOk);

  useCache("cache-held");
  RunRequest request;
  request.preset = "tiny";
  request.overrides = kShortTiny;
  request.overrides.push_back("deposition.allow_unsettled=false");
  request.out = out("held");
  request.threads = 1;
  StoppingDisplay held;
  ASSERT_EQ(runRequested(request, {}, held.display()), kExitFailure);
  EXPECT_NE(readText(fs::path(out("held")) / "run.log").find("stopped before the pull"), std::string::npos);
  ASSERT_EQ(resume("held", {"deposition.allow_unsettled=true"}), kExitOk);

  for (const char* file : {"pullout.csv", "boxes.csv"}) expectSameFile("whole", "held", file);
  EXPECT_EQ(pulloutStateHash("whole"), pulloutStateHash("held"));
}

TEST_F(Jobs, ASceneStoppedAndResumedFromAnOlderCheckpointMatchesAWholeRun) {
  StoppingDisplay whole;
  ASSERT_EQ(runScene("whole", whole), kExitOk);

  // Stopped at 1.5 ms of its 2 ms; resumed from the checkpoint at 1 ms, before the stop's.
  StoppingDisplay stopping;
  stopping.stopWhen = [](const RunProgress& p) { return p.simulatedSeconds >= 1.5e-3; };
  ASSERT_EQ(runScene("stopped", stopping), 128 + SIGTERM);
  dropNewestCheckpoint("stopped");
  ASSERT_EQ(resume("stopped"), kExitOk);

  // Every table the scene writes, the snapshots' index and run.toml.
  std::vector<std::string> tables;
  for (const auto& entry : fs::directory_iterator(out("whole")))
    if (entry.path().extension() == ".csv") tables.push_back(entry.path().filename().string());
  EXPECT_GE(tables.size(), 3u);
  for (const std::string& file : tables) expectSameFile("whole", "stopped", file);
  expectSameFile("whole", "stopped", "run.toml");
  expectSameFile("whole", "stopped", "snapshots/times.csv");
  EXPECT_EQ(sceneStateHash("whole"), sceneStateHash("stopped"));
}

TEST_F(Jobs, ResumeRefusesAPulloutKeyThatShapesTheCheckpointedStateBeforeWritingAnything) {
  StoppingDisplay stopping;
  stopping.stopWhen = [](const RunProgress& p) { return p.simulatedSeconds > 0.01; };
  ASSERT_EQ(runTiny("stopped", stopping), 128 + SIGTERM);
  const auto before = treeOf(out("stopped"));

  for (const std::string assignment : {"deposition.grains_above=50", "box.width=0.1", "plate.width=0.04"}) {
    try {
      resume("stopped", {assignment});
      ADD_FAILURE() << "resume --set " << assignment << " was not refused";
    } catch (const ConfigError& e) {
      const std::string key = assignment.substr(0, assignment.find('='));
      EXPECT_NE(std::string(e.what()).find("'" + key + "' shapes the state already in the checkpoint"),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(treeOf(out("stopped")), before) << assignment;
  }
  // The key table's answer for the keys that may change, and for those that may not.
  for (const char* key : {"time.dt", "contact.mu", "deposition.max_settle_time", "deposition.allow_unsettled",
                          "output.checkpoint_interval", "health.max_overlap_fraction"})
    EXPECT_TRUE(resumableKey(key)) << key;
  for (const char* key :
       {"deposition.grains_above", "box.width", "plate.width", "pull.duration", "nonsense.key"})
    EXPECT_FALSE(resumableKey(key)) << key;

  // A key that may change is taken, and the run goes on to its end.
  ASSERT_EQ(resume("stopped", {"output.snapshot_interval=0.01"}), kExitOk);
  EXPECT_NE(readText(fs::path(out("stopped")) / "run.log")
                .find("polydem resume --set output.snapshot_interval=0.01: run.toml updated"),
            std::string::npos);
}

TEST_F(Jobs, ResumeRefusesASceneKeyThatShapesTheCheckpointedStateBeforeWritingAnything) {
  StoppingDisplay stopping;
  stopping.stopWhen = [](const RunProgress& p) { return p.simulatedSeconds >= 5e-4; };
  ASSERT_EQ(runScene("stopped", stopping), 128 + SIGTERM);
  const auto before = treeOf(out("stopped"));

  for (const std::string assignment : {"scene.duration=0.003", "scene.gravity=[0.0, -1.0]"}) {
    try {
      resume("stopped", {assignment});
      ADD_FAILURE() << "resume --set " << assignment << " was not refused";
    } catch (const ConfigError& e) {
      const std::string key = assignment.substr(0, assignment.find('='));
      EXPECT_NE(std::string(e.what()).find("'" + key + "' shapes the state already in the checkpoint"),
                std::string::npos)
          << e.what();
    }
    EXPECT_EQ(treeOf(out("stopped")), before) << assignment;
  }
  ASSERT_EQ(resume("stopped", {"scene.dt=1e-06"}), kExitOk);
}

TEST_F(Jobs, ARecordWatcherSeesEveryRecordFilledAndChangesNoByte) {
  StoppingDisplay plain;
  ASSERT_EQ(runTiny("plain", plain), kExitOk);

  std::vector<std::size_t> indices;
  std::vector<double> dh;
  RunWatchers watchers;
  watchers.record = [&](const World& world, std::uint32_t tag, const DrivenBodyRecord& record,
                        std::size_t index) {
    EXPECT_EQ(world.body(tag).motion, Motion::Driven);
    EXPECT_TRUE(std::isfinite(record.surfaceMean)) << "filled by the job's own measurements first";
    indices.push_back(index);
    dh.push_back(record.dh);
  };
  RunRequest request;
  request.preset = "tiny";
  request.overrides = kShortTiny;
  request.out = out("watched");
  request.threads = 1;
  StoppingDisplay display;
  ASSERT_EQ(runRequested(request, {}, display.display(), watchers), kExitOk);

  for (const char* file : {"pullout.csv", "boxes.csv"}) expectSameFile("plain", "watched", file);
  EXPECT_EQ(pulloutStateHash("plain"), pulloutStateHash("watched"));
  EXPECT_EQ(indices, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(dh.front(), 0.0);
}

TEST_F(Jobs, AStopAskedForByAWatcherComesAtItsRecordAndTheResumeGoesOn) {
  StoppingDisplay plain;
  ASSERT_EQ(runTiny("plain", plain), kExitOk);

  RunWatchers stopAtThird;
  stopAtThird.record = [](const World&, std::uint32_t, const DrivenBodyRecord&, std::size_t index) {
    if (index == 2) std::raise(SIGTERM);
  };
  RunRequest request;
  request.preset = "tiny";
  request.overrides = kShortTiny;
  request.out = out("stopped");
  request.threads = 1;
  StoppingDisplay display;
  ASSERT_EQ(runRequested(request, {}, display.display(), stopAtThird), 128 + SIGTERM);
  // The chunk ended at that record: its checkpoint holds records 0, 1 and 2.
  const std::string csv = readText(fs::path(out("stopped")) / "pullout.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3) << csv;

  clearStopRequest();
  std::vector<std::size_t> indices;
  RunWatchers counting;
  counting.record = [&](const World&, std::uint32_t, const DrivenBodyRecord&, std::size_t index) {
    indices.push_back(index);
  };
  ResumeRequest again;
  again.directory = out("stopped");
  again.threads = 1;
  StoppingDisplay quiet;
  ASSERT_EQ(resumeRequested(again, {}, quiet.display(), counting), kExitOk);
  EXPECT_EQ(indices, (std::vector<std::size_t>{3, 4, 5, 6, 7, 8}));
  for (const char* file : {"pullout.csv", "boxes.csv"}) expectSameFile("plain", "stopped", file);
}

TEST_F(Jobs, TheDisplayGetsTheDiagnosisOfABlowUp) {
  RunRequest request;
  request.preset = "tiny";
  request.overrides = kShortTiny;
  request.overrides.push_back("health.max_overlap_fraction=1e-5");
  request.out = out("limit");
  request.threads = 1;
  StoppingDisplay display;
  RunnerDisplay d = display.display();
  std::vector<BlowUp> diagnoses;
  d.blowUp = [&](const BlowUp& b) { diagnoses.push_back(b); };
  ASSERT_EQ(runRequested(request, {}, d), kExitFailure);
  ASSERT_EQ(diagnoses.size(), 1u);
  EXPECT_EQ(diagnoses[0].setting, "health.max_overlap_fraction");
  EXPECT_EQ(diagnoses[0].suggestedValue, "0.2");
  EXPECT_GT(diagnoses[0].step, 0);
}

}  // namespace
}  // namespace polydem
