// libFuzzer target: the pullout checkpoint reader (what `polydem resume` and
// `polydem analyze` read from checkpoints/).
//
// Any bytes must give a run or a FormatError: no crash, no sanitizer report, no other
// exception. This build does not enforce checksums (FUZZING_BUILD_MODE_UNSAFE_FOR_
// PRODUCTION), so that inputs reach the structural checks behind them. A run that
// loads is used as resume uses it: queried, serialized and read back, and stepped.
#include "io/presets.hpp"
#include "scenario/pullout.hpp"
#include "world/byte_stream.hpp"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const polydem::PulloutConfig config = *polydem::presetConfig("tiny");
  try {
    polydem::Pullout run =
        polydem::Pullout::deserialize(config, reinterpret_cast<const char*>(data), size, 1);
    (void)run.progress();
    (void)run.pullDisplacement();
    (void)run.grainCount();
    (void)run.findBlowUp();
    (void)run.world().contacts();
    (void)run.world().stateHash();
    const std::vector<char> bytes = run.serialize();
    (void)polydem::Pullout::deserialize(config, bytes.data(), bytes.size(), 1);
    // Stepping a loaded state must be safe as well; small worlds only, to keep the
    // executions fast.
    if (run.world().bodyCount() <= 32) run.advance(2);
  } catch (const polydem::FormatError&) {
  }
  return 0;
}
