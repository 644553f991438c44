// Which checkpoint resume and analyze continue from (run/checkpoint_choice.hpp): always
// the newest; a damaged newest one is refused with a message naming it and what is
// wrong, and naming the intact older one with how to go on from it, and nothing on
// disk is changed.
#include "run/checkpoint_choice.hpp"
#include "run_test_support.hpp"
#include "world/byte_stream.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace polydem {
namespace {

/// A checkpoint's bytes in the tests' own format: "step N", else damaged.
std::vector<char> checkpointBytes(long step) {
  const std::string text = "step " + std::to_string(step);
  return {text.begin(), text.end()};
}

/// Reads the tests' format, keeping every call (step read, or -1, and `keep`).
struct Reader {
  struct Call {
    std::string bytes;
    bool keep;
  };
  std::vector<Call> calls;

  CheckpointReader reader() {
    return [this](const std::vector<char>& bytes, bool keep) {
      const std::string text(bytes.begin(), bytes.end());
      calls.push_back({text, keep});
      if (!text.starts_with("step ")) throw FormatError("not a checkpoint of the test");
      return std::stol(text.substr(5));
    };
  }
};

class CheckpointChoice : public ::testing::Test {
 protected:
  ScratchFolder scratch_;
  RunDirectory dir_ = RunDirectory::create(scratch_.path() / "run", false);
  Reader read_;

  std::filesystem::path checkpointFile(long step) const {
    char name[64];
    std::snprintf(name, sizeof(name), "checkpoint-%012ld.pdc", step);
    return dir_.root() / "checkpoints" / name;
  }
  void damage(long step) const { writeFileAtomically(checkpointFile(step), std::string("garbage")); }
  /// chooseNewestCheckpoint's FileError message ("" when it chose one).
  std::string refusal() {
    try {
      chooseNewestCheckpoint(dir_, read_.reader());
    } catch (const FileError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(CheckpointChoice, TheNewestIntactCheckpointIsChosenAndKept) {
  dir_.writeCheckpoint(100, checkpointBytes(100));
  dir_.writeCheckpoint(200, checkpointBytes(200));
  EXPECT_EQ(chooseNewestCheckpoint(dir_, read_.reader()), checkpointFile(200));
  // Only the newest is read, for keeps; the older one is not looked at.
  ASSERT_EQ(read_.calls.size(), 1u);
  EXPECT_EQ(read_.calls[0].bytes, "step 200");
  EXPECT_TRUE(read_.calls[0].keep);
}

TEST_F(CheckpointChoice, ADamagedNewestIsRefusedNamingItAndTheIntactOlderOne) {
  dir_.writeCheckpoint(100, checkpointBytes(100));
  dir_.writeCheckpoint(200, checkpointBytes(200));
  damage(200);
  const std::string message = refusal();
  const std::string newest = checkpointFile(200).string();
  EXPECT_TRUE(
      message.starts_with(newest + ": cannot continue from this checkpoint: not a checkpoint of the test."))
      << message;
  EXPECT_NE(message.find("The older checkpoint " + checkpointFile(100).string() + " (step 100) is intact"),
            std::string::npos)
      << message;
  EXPECT_NE(
      message.find("mv " + newest + " " + newest + ".damaged && polydem resume " + dir_.root().string()),
      std::string::npos)
      << message;
  // No fallback: the older one was only checked, and both files are as they were.
  ASSERT_EQ(read_.calls.size(), 2u);
  EXPECT_TRUE(read_.calls[0].keep);
  EXPECT_EQ(read_.calls[1].bytes, "step 100");
  EXPECT_FALSE(read_.calls[1].keep);
  EXPECT_EQ(dir_.checkpoints(),
            (std::vector<std::filesystem::path>{checkpointFile(100), checkpointFile(200)}));
  EXPECT_EQ(readText(checkpointFile(200)), "garbage");
  EXPECT_EQ(readText(checkpointFile(100)), "step 100");
}

TEST_F(CheckpointChoice, NoIntactCheckpointLeftSaysToStartAgain) {
  dir_.writeCheckpoint(100, checkpointBytes(100));
  dir_.writeCheckpoint(200, checkpointBytes(200));
  damage(100);
  damage(200);
  const std::string message = refusal();
  EXPECT_TRUE(message.starts_with(checkpointFile(200).string() + ": cannot continue")) << message;
  EXPECT_NE(message.find("The older checkpoint " + checkpointFile(100).string() +
                         " is not usable either: not a checkpoint of the test."),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("No intact checkpoint is left: the run has to be started again (polydem run " +
                         dir_.configPath().string() + " --out NEW_DIRECTORY)"),
            std::string::npos)
      << message;
}

TEST_F(CheckpointChoice, ANewestThatIsNotAFileIsNamedAsSuch) {
  dir_.writeCheckpoint(100, checkpointBytes(100));
  std::filesystem::create_directory(checkpointFile(200));
  const std::string message = refusal();
  EXPECT_TRUE(message.starts_with(checkpointFile(200).string() +
                                  ": cannot continue from this checkpoint: not a regular file."))
      << message;
  EXPECT_NE(message.find(checkpointFile(100).string() + " (step 100) is intact"), std::string::npos)
      << message;
}

TEST_F(CheckpointChoice, NoCheckpointAtAll) {
  const std::string message = refusal();
  EXPECT_EQ(message, dir_.root().string() + ": no checkpoint to resume from in checkpoints/");
  EXPECT_TRUE(read_.calls.empty());
}

}  // namespace
}  // namespace polydem
