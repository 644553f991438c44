// A saved state is refused, with a FormatError naming what is wrong, when it is
// truncated, corrupted, from another format version, or not a state at all.
#include "world/byte_stream.hpp"
#include "world/fnv_hash.hpp"
#include "world_fixtures.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace polydem {
namespace {

std::vector<char> smallState() {
  WorldSettings settings;
  World world(settings);
  addBox(world, 0.05, 0.1, 0.01);
  DepositSettings fill;
  fill.grains = 12;
  fill.right = 0.05;
  addGrainsInRows(world, fill, 5000.0);
  world.advance(200);
  return world.serialize();
}

std::string errorOf(const std::vector<char>& bytes) {
  try {
    World::deserialize(bytes.data(), bytes.size(), 1);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(Serialization, RoundTripKeepsTheHash) {
  const std::vector<char> bytes = smallState();
  World world = World::deserialize(bytes.data(), bytes.size(), 1);
  EXPECT_EQ(world.serialize(), bytes);
}

TEST(Serialization, TruncationAtAnyLengthIsRefused) {
  const std::vector<char> bytes = smallState();
  for (std::size_t length = 0; length < bytes.size(); length += 1 + length / 16) {
    const std::vector<char> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(length));
    EXPECT_NE(errorOf(cut), "") << "truncated to " << length << " bytes";
  }
}

TEST(Serialization, AnyFlippedByteIsRefused) {
  const std::vector<char> bytes = smallState();
  for (std::size_t offset = 0; offset < bytes.size(); offset += 7) {
    std::vector<char> damaged = bytes;
    damaged[offset] = static_cast<char>(damaged[offset] ^ 0x10);
    EXPECT_NE(errorOf(damaged), "") << "flipped byte " << offset;
  }
}

TEST(Serialization, OtherVersionAndForeignFilesAreNamed) {
  std::vector<char> bytes = smallState();
  bytes[8] = 9;  // format version field
  EXPECT_NE(errorOf(bytes).find("version"), std::string::npos);
  // An intact file of format 1 (before the overlap cache, materials and the energy
  // ledger): the checksum over the changed bytes made anew, as that polydem wrote it.
  bytes[8] = 1;
  Fnv1a checksum;
  checksum.add(bytes.data(), bytes.size() - sizeof(std::uint64_t));
  const std::uint64_t value = checksum.value();
  std::memcpy(bytes.data() + bytes.size() - sizeof(value), &value, sizeof(value));
  EXPECT_NE(errorOf(bytes).find("state format version 1, this polydem reads version 3"), std::string::npos);
  EXPECT_NE(errorOf(bytes).find("older polydem"), std::string::npos);
  const std::string text = "[contact]\nmu = 0.5\n this is a configuration file, not a state";
  EXPECT_NE(errorOf(std::vector<char>(text.begin(), text.end())).find("not a polydem world state"),
            std::string::npos);
}

TEST(Serialization, EnergyLedgerFlagOtherThanZeroOrOneIsRefused) {
  // The flag stands before the energy totals and the (here empty) pair-energy array; any
  // byte other than 0 or 1 would
  // load as "on" and be written back as 1, so the state would not be what the file says
  // (found by the snapshot fuzzer).
  std::vector<char> bytes = smallState();
  const std::size_t flag =
      bytes.size() - sizeof(std::uint64_t) - sizeof(std::uint64_t) - sizeof(EnergyTotals) - 1;
  ASSERT_EQ(bytes[flag], 0);
  bytes[flag] = 0x1c;
  Fnv1a checksum;
  checksum.add(bytes.data(), bytes.size() - sizeof(std::uint64_t));
  const std::uint64_t value = checksum.value();
  std::memcpy(bytes.data() + bytes.size() - sizeof(value), &value, sizeof(value));
  EXPECT_NE(errorOf(bytes).find("invalid energy ledger flag"), std::string::npos) << errorOf(bytes);
}

}  // namespace
}  // namespace polydem
