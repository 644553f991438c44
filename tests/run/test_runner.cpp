// The runner (run/runner.hpp) driving a scripted test double of an Experiment: the order
// of the calls after each chunk that run/experiment.hpp documents, and the exit status,
// checkpoints, summary and messages of each way a run ends.
#include "io/files.hpp"
#include "run/runner.hpp"
#include "run/stop_signal.hpp"
#include "run_test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <optional>
#include <string>
#include <vector>

namespace polydem {
namespace {

/// An experiment of an empty world that steps `totalSteps`, with an event every
/// `eventEvery` steps, a checkpoint due every `checkpointEvery`, and a hold or a blow-up
/// at a chosen step. Every call of the interface that the runner makes is recorded, and
/// its checkpoints hold the step they were taken at, as text.
class ScriptedExperiment : public Experiment {
 public:
  long totalSteps = 1000;
  long eventEvery = 100;
  long checkpointEvery = 300;
  bool checkpointAtBegin = false;
  std::optional<long> holdAtStep;
  std::optional<long> blowUpAtStep;
  std::optional<long> failWritingTablesAtStep;

  mutable std::vector<std::string> calls;
  int summaries = 0;
  int finishedSummaries = 0;
  int finishes = 0;

  const World& world() const override { return world_; }
  bool done() const override { return world_.stepCount() >= totalSteps; }
  std::string logPrefix() const override { return "[step " + std::to_string(world_.stepCount()) + "] "; }

  bool begin(RunDirectory& /*dir*/) override {
    calls.push_back("begin");
    return checkpointAtBegin;
  }
  long stepsToNextEvent() const override {
    const long step = world_.stepCount();
    return std::min(eventEvery - step % eventEvery, totalSteps - step);
  }
  void advance(long maxSteps) override {
    calls.push_back("advance " + std::to_string(maxSteps));
    for (long i = 0; i < maxSteps; ++i) world_.step();
  }
  std::vector<std::string> takeLog() override {
    calls.push_back("takeLog");
    std::vector<std::string> lines;
    if (world_.stepCount() == eventEvery) lines.push_back("first event");
    return lines;
  }
  std::string heldReason() const override {
    calls.push_back("heldReason");
    return holdAtStep && world_.stepCount() >= *holdAtStep ? "held for the test" : "";
  }
  std::vector<std::string> heldAdvice(const RunDirectory& /*dir*/) const override {
    return {"advice for the held test"};
  }
  void writeTables(RunDirectory& /*dir*/) override {
    calls.push_back("writeTables");
    if (failWritingTablesAtStep && world_.stepCount() >= *failWritingTablesAtStep)
      throw FileError("table.csv: No space left on device");
  }
  BlowUp findBlowUp() const override {
    calls.push_back("findBlowUp");
    BlowUp blowUp;
    if (blowUpAtStep && world_.stepCount() >= *blowUpAtStep) {
      blowUp.step = world_.stepCount();
      blowUp.what = "a grain flew off";
      blowUp.setting = "time.dt";
      blowUp.settingValue = "1e-05";
      blowUp.reason = "too large for the test";
      blowUp.suggestedValue = "5e-06";
    }
    return blowUp;
  }
  void writeSnapshots(RunDirectory& /*dir*/) override { calls.push_back("writeSnapshots"); }
  bool checkpointDue() const override {
    calls.push_back("checkpointDue");
    return world_.stepCount() % checkpointEvery == 0;
  }
  std::vector<char> checkpoint(double /*sessionSeconds*/) const override {
    calls.push_back("checkpoint");
    const std::string text = std::to_string(world_.stepCount());
    return {text.begin(), text.end()};
  }
  void writeSummary(RunDirectory& /*dir*/, const SessionClock& /*session*/, bool finished) const override {
    calls.push_back(finished ? "writeSummary finished" : "writeSummary unfinished");
  }
  FinishReport finish(RunDirectory& /*dir*/, const SessionClock& /*session*/) override {
    calls.push_back("finish");
    ++finishes;
    FinishReport report;
    report.warnings = {"a warning of the finished test"};
    report.logLine = "finished the test";
    return report;
  }
  RunProgress progress(const SessionClock& /*session*/) const override {
    calls.push_back("progress");
    RunProgress p;
    p.workDone = static_cast<double>(world_.stepCount());
    p.workTotal = static_cast<double>(totalSteps);
    return p;
  }

  std::size_t count(const std::string& call) const {
    return static_cast<std::size_t>(std::count(calls.begin(), calls.end(), call));
  }

 private:
  World world_{WorldSettings{}};
};

/// The display: lines said and progress updates kept; `onProgress` runs after each.
struct RecordingDisplay {
  std::vector<std::string> said;
  int progressCalls = 0;
  std::function<void(int)> onProgress = [](int) {};
  RunnerDisplay display() {
    RunnerDisplay d;
    d.say = [this](const std::string& line) { said.push_back(line); };
    d.progress = [this](const RunProgress&) { onProgress(++progressCalls); };
    return d;
  }
  bool saidContaining(const std::string& text) const {
    return std::any_of(said.begin(), said.end(),
                       [&](const std::string& line) { return line.find(text) != std::string::npos; });
  }
};

/// The steps of the checkpoints in `dir`, from their contents, oldest first.
std::vector<long> checkpointSteps(const RunDirectory& dir) {
  std::vector<long> steps;
  for (const auto& file : dir.checkpoints()) {
    const std::vector<char> bytes = readFile(file);
    steps.push_back(std::stol(std::string(bytes.begin(), bytes.end())));
  }
  return steps;
}

class Runner : public ::testing::Test {
 protected:
  void SetUp() override { clearStopRequest(); }
  void TearDown() override { clearStopRequest(); }

  ScratchFolder scratch_;
  RunDirectory dir_ = RunDirectory::create(scratch_.path() / "run", false);
  ScriptedExperiment job_;
  RecordingDisplay display_;
};

TEST_F(Runner, CallsTheExperimentInTheDocumentedOrderAfterEveryChunk) {
  job_.totalSteps = 250;
  job_.eventEvery = 100;
  job_.checkpointEvery = 100;
  ASSERT_EQ(runExperiment(job_, dir_, display_.display()), kExitOk);

  // The chunks end at the experiment's events: 100, 100, then the 50 steps left.
  std::vector<std::string> expected = {"begin", "progress", "takeLog"};
  for (const long steps : {100L, 100L, 50L}) {
    expected.push_back("advance " + std::to_string(steps));
    for (const char* call :
         {"takeLog", "heldReason", "writeTables", "findBlowUp", "writeSnapshots", "checkpointDue"})
      expected.push_back(call);
    if (steps == 100) expected.push_back("checkpoint");  // due at steps 100 and 200
    expected.push_back("progress");
  }
  expected.push_back("checkpoint");  // the final one
  expected.push_back("finish");
  EXPECT_EQ(job_.calls, expected);
}

TEST_F(Runner, NeverAdvancesMoreThanAChunkAtATime) {
  job_.totalSteps = 2 * kRunnerChunkSteps + 10;
  job_.eventEvery = 10 * kRunnerChunkSteps;
  job_.checkpointEvery = 10 * kRunnerChunkSteps;
  ASSERT_EQ(runExperiment(job_, dir_, display_.display()), kExitOk);
  const std::string chunk = "advance " + std::to_string(kRunnerChunkSteps);
  EXPECT_EQ(job_.count(chunk), 2u);
  EXPECT_EQ(job_.count("advance 10"), 1u);
}

TEST_F(Runner, AFinishedRunWritesItsFinalCheckpointAndFinishesOnce) {
  job_.totalSteps = 1000;
  job_.checkpointEvery = 300;
  ASSERT_EQ(runExperiment(job_, dir_, display_.display()), kExitOk);
  EXPECT_EQ(job_.finishes, 1);
  EXPECT_EQ(job_.world().stepCount(), 1000);
  // The newest two are kept (run/runner.hpp, io/run_directory): 900 and the last state.
  EXPECT_EQ(checkpointSteps(dir_), (std::vector<long>{900, 1000}));
  EXPECT_EQ(job_.calls.back(), "finish");
  // The summary is the experiment's finish to write; the runner writes no unfinished one.
  EXPECT_EQ(job_.count("writeSummary unfinished"), 0u);
  const std::string log = readText(dir_.root() / "run.log");
  EXPECT_NE(log.find("[step 100] first event"), std::string::npos) << log;
  EXPECT_NE(log.find("a warning of the finished test"), std::string::npos) << log;
  EXPECT_TRUE(log.ends_with("finished the test\n")) << log;
  EXPECT_TRUE(display_.saidContaining("polydem: a warning of the finished test"));
  EXPECT_TRUE(display_.saidContaining("polydem: finished; results in " + dir_.root().string()));
}

TEST_F(Runner, ACheckpointAtTheStartWhenTheExperimentAsksForOne) {
  job_.checkpointAtBegin = true;
  job_.totalSteps = 100;
  job_.checkpointEvery = 1000;
  ASSERT_EQ(runExperiment(job_, dir_, display_.display()), kExitOk);
  EXPECT_EQ(job_.calls[0], "begin");
  EXPECT_EQ(job_.calls[1], "checkpoint");
  EXPECT_EQ(checkpointSteps(dir_), (std::vector<long>{0, 100}));
}

TEST_F(Runner, ABlowUpStopsWithStatusOneAndKeepsTheLastGoodCheckpoint) {
  job_.totalSteps = 1000;
  job_.checkpointEvery = 200;
  job_.blowUpAtStep = 500;
  EXPECT_EQ(runExperiment(job_, dir_, display_.display()), kExitFailure);
  EXPECT_EQ(job_.world().stepCount(), 500);
  // No checkpoint of the blown-up state: the newest is the last good one.
  EXPECT_EQ(checkpointSteps(dir_), (std::vector<long>{200, 400}));
  // The chunk's tables were written before the check, its snapshots not.
  EXPECT_EQ(std::vector<std::string>(job_.calls.end() - 4, job_.calls.end()),
            (std::vector<std::string>{"heldReason", "writeTables", "findBlowUp", "writeSummary unfinished"}));
  EXPECT_EQ(job_.finishes, 0);
  const std::string report = display_.said.back();
  EXPECT_NE(report.find("numerical blow-up, run stopped at step 500"), std::string::npos) << report;
  EXPECT_NE(report.find("most likely at fault: time.dt = 1e-05"), std::string::npos) << report;
  EXPECT_NE(report.find("last good checkpoint, kept: " + dir_.checkpoints().back().string()),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("polydem resume " + dir_.root().string() + " --set time.dt=5e-06"), std::string::npos)
      << report;
  const std::string log = readText(dir_.root() / "run.log");
  EXPECT_NE(log.find("numerical blow-up: a grain flew off; most likely at fault: time.dt = 1e-05"),
            std::string::npos)
      << log;
}

TEST_F(Runner, ABlowUpOfASettingThatCannotChangeOnResumeAdvisesANewRun) {
  class Unchangeable : public ScriptedExperiment {
    BlowUp findBlowUp() const override {
      BlowUp b = ScriptedExperiment::findBlowUp();
      b.changeableOnResume = false;
      b.setting = "box.width";
      return b;
    }
  } job;
  job.blowUpAtStep = 100;
  EXPECT_EQ(runExperiment(job, dir_, display_.display()), kExitFailure);
  const std::string report = display_.said.back();
  EXPECT_NE(
      report.find("polydem run " + dir_.configPath().string() + " --set box.width=5e-06 --out NEW_DIRECTORY"),
      std::string::npos)
      << report;
  EXPECT_NE(report.find("last good checkpoint, kept: (none)"), std::string::npos) << report;
}

TEST_F(Runner, AHeldExperimentCheckpointsWritesItsSummaryAndStopsWithStatusOne) {
  job_.totalSteps = 1000;
  job_.checkpointEvery = 1000;
  job_.holdAtStep = 300;
  EXPECT_EQ(runExperiment(job_, dir_, display_.display()), kExitFailure);
  EXPECT_EQ(job_.world().stepCount(), 300);
  EXPECT_EQ(checkpointSteps(dir_), (std::vector<long>{300}));
  // Held right after the chunk's log: nothing else of that chunk is written.
  EXPECT_EQ(std::vector<std::string>(job_.calls.end() - 3, job_.calls.end()),
            (std::vector<std::string>{"heldReason", "checkpoint", "writeSummary unfinished"}));
  EXPECT_EQ(job_.finishes, 0);
  EXPECT_EQ(display_.said.back(), "advice for the held test");
  const std::string log = readText(dir_.root() / "run.log");
  EXPECT_TRUE(log.ends_with("held for the test\n")) << log;
}

TEST_F(Runner, AStopRequestCheckpointsAndReturns128PlusTheSignal) {
  job_.totalSteps = 1000;
  job_.checkpointEvery = 1000;
  // A signal raised in the process while the runner's handlers are installed is what
  // SIGTERM from outside does: the request is checked after the chunk's progress.
  display_.onProgress = [](int calls) {
    if (calls == 3) std::raise(SIGTERM);
  };
  EXPECT_EQ(runExperiment(job_, dir_, display_.display()), 128 + SIGTERM);
  EXPECT_EQ(job_.world().stepCount(), 300);
  EXPECT_EQ(checkpointSteps(dir_), (std::vector<long>{300}));
  EXPECT_EQ(std::vector<std::string>(job_.calls.end() - 3, job_.calls.end()),
            (std::vector<std::string>{"progress", "checkpoint", "writeSummary unfinished"}));
  EXPECT_EQ(job_.finishes, 0);
  EXPECT_EQ(display_.said.back(),
            "polydem: stopped by SIGTERM; checkpoint written. Continue with: polydem resume " +
                dir_.root().string());
  const std::string log = readText(dir_.root() / "run.log");
  EXPECT_TRUE(
      log.ends_with("stopped by signal " + std::to_string(SIGTERM) + " at step 300; checkpoint written\n"))
      << log;
}

TEST_F(Runner, AStopRequestMadeBeforeTheRunStopsItAtItsFirstCheck) {
  installStopHandlers();
  std::raise(SIGINT);
  ASSERT_EQ(stopRequested(), SIGINT);
  EXPECT_EQ(runExperiment(job_, dir_, display_.display()), 128 + SIGINT);
  EXPECT_EQ(job_.world().stepCount(), job_.eventEvery);
  EXPECT_EQ(job_.count("advance " + std::to_string(job_.eventEvery)), 1u);
}

TEST_F(Runner, AStopRequestInTheLastChunkLetsTheRunFinish) {
  job_.totalSteps = 300;
  display_.onProgress = [](int calls) {
    if (calls == 3) std::raise(SIGINT);
  };
  EXPECT_EQ(runExperiment(job_, dir_, display_.display()), kExitOk);
  EXPECT_EQ(job_.finishes, 1);
}

TEST_F(Runner, AFileThatCannotBeWrittenStopsWithStatusOneAndNamesTheIntactCheckpoint) {
  job_.totalSteps = 1000;
  job_.checkpointEvery = 200;
  job_.failWritingTablesAtStep = 500;
  EXPECT_EQ(runExperiment(job_, dir_, display_.display()), kExitFailure);
  EXPECT_EQ(checkpointSteps(dir_), (std::vector<long>{200, 400}));
  EXPECT_TRUE(display_.saidContaining("polydem: error: table.csv: No space left on device"));
  EXPECT_TRUE(
      display_.saidContaining("the last checkpoint is intact: " + dir_.checkpoints().back().string()));
  EXPECT_TRUE(display_.saidContaining("polydem resume " + dir_.root().string()));
  EXPECT_EQ(job_.finishes, 0);
}

}  // namespace
}  // namespace polydem
