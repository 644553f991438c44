// libFuzzer target: the world state reader (snapshots/state-*.pdw, read by
// `polydem analyze`; also the world inside every checkpoint and cached bed).
//
// Any bytes must give a world or a FormatError: no crash, no sanitizer report, no
// other exception. Checksums are not enforced in this build (see fuzz_checkpoint.cpp).
// A world that loads is queried as analyze queries it, serialized back to the same
// bytes, and stepped.
#include "world/byte_stream.hpp"
#include "world/world.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    polydem::World world = polydem::World::deserialize(reinterpret_cast<const char*>(data), size, 1);
    for (std::uint32_t tag : world.tags()) {
      (void)world.body(tag);
      (void)world.worldShape(tag);
    }
    (void)world.contacts();
    (void)world.kineticEnergy();
    (void)world.findNumericalProblem(0.2);
    // All but the checksum, which this build does not check on the way in.
    const std::vector<char> bytes = world.serialize();
    if (bytes.size() != size || std::memcmp(bytes.data(), data, size - sizeof(std::uint64_t)) != 0)
      __builtin_trap();
    if (world.bodyCount() <= 32) world.advance(2);
  } catch (const polydem::FormatError&) {
  }
  return 0;
}
