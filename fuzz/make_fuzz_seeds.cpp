// Writes the seed corpus of the fuzz targets: checkpoints and world states of a very
// small pullout at each stage, and configuration files. Regenerate after a change of
// a file format (then commit fuzz/corpus/):
//   cmake --preset fuzz && cmake --build --preset fuzz --target make_fuzz_seeds
//   build/fuzz/fuzz/make_fuzz_seeds fuzz/corpus
// The seeds are kept small (kilobytes): a handful of grains, a few records.
#include "io/config_toml.hpp"
#include "io/presets.hpp"
#include "scenario/pullout.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

void write(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void write(const std::filesystem::path& path, const std::vector<char>& bytes) {
  write(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_FOLDER\n", argv[0]);
    return 2;
  }
  const std::filesystem::path corpus = argv[1];
  using namespace polydem;

  for (const char* name : {"tiny", "default", "paper"})
    write(corpus / "config_toml" / (std::string(name) + ".toml"), writeConfig(*presetConfig(name)));
  write(corpus / "config_toml" / "job.toml",
        "# a job file\n[run]\npreset = \"tiny\"\nseed = 7\n\n[contact]\nmu = 0.25\n\n[analysis]\n"
        "field_steps_dh = [0.001, 2e-3]\n");
  write(corpus / "config_toml" / "override.toml", "contact.mu=0.3\n");
  write(corpus / "config_toml" / "inline.toml",
        "time = { dt = 1e-6 }\nplate.velocity = -0.01\n'box'.width = 0.5\n");

  PulloutConfig c = *presetConfig("tiny");
  c.deposition.grainsBelow = 6;
  c.deposition.grainsAbove = 4;
  c.deposition.maxSettleTime = 0.01;
  c.deposition.allowUnsettled = true;  // a seed of every stage, not a settled bed
  c.deposition.relaxTime = 0.0005;
  c.pull.duration = 0.0015;
  c.pull.recordInterval = 0.0005;
  validateConfig(c);
  Pullout run(c, 1);
  int index = 0;
  auto save = [&](const char* what) {
    const std::string name = std::to_string(index++) + "-" + what;
    write(corpus / "checkpoint" / (name + ".pdc"), run.serialize());
    write(corpus / "snapshot" / (name + ".pdw"), run.world().serialize());
  };
  save("start");
  run.advance(300);
  save("falling");
  for (PulloutStage stage :
       {PulloutStage::DepositAbove, PulloutStage::Relax, PulloutStage::Pull, PulloutStage::Done}) {
    while (run.stage() != stage) run.advance(1000);
    save(stageName(stage));
  }
  std::printf("seeds written into %s\n", corpus.c_str());
  return 0;
}
