#include "world/sealed_state.hpp"

#include "world/fnv_hash.hpp"

#include <cstring>

namespace polydem {
namespace {

/// Every kind polydem writes, so that a file of one kind given for another is named.
struct KnownKind {
  char magic[8];
  const char* description;
};
constexpr KnownKind kKnownKinds[] = {
    {{'P', 'O', 'L', 'Y', 'D', 'E', 'M', 'W'}, "a world state (a snapshot state-*.pdw)"},
    {{'P', 'O', 'L', 'Y', 'R', 'U', 'N', 'S'}, "a run checkpoint"},
    {{'P', 'O', 'L', 'Y', 'P', 'U', 'L', 'L'},
     "a pullout checkpoint of an older polydem, which this one no longer reads"},
    {{'P', 'O', 'L', 'Y', 'S', 'C', 'E', 'N'},
     "a scene checkpoint of an older polydem, which this one no longer reads"},
    {{'P', 'O', 'L', 'Y', 'B', 'E', 'D', 'S'}, "a cached test bed"},
};

}  // namespace

ByteWriter beginSealedState(const StateKind& kind) {
  ByteWriter w;
  w.put(kind.magic);
  w.put(kind.version);
  return w;
}

std::vector<char> sealState(const ByteWriter& writer) {
  Fnv1a checksum;
  checksum.add(writer.bytes().data(), writer.bytes().size());
  ByteWriter sealed = writer;
  sealed.put(checksum.value());
  return sealed.bytes();
}

OpenedEnvelope openEnvelope(const char* data, std::size_t size, const StateKind& kind) {
  constexpr std::size_t kHeaderAndChecksum =
      sizeof(kind.magic) + sizeof(kind.version) + sizeof(std::uint64_t);
  if (size < kHeaderAndChecksum)
    throw FormatError("truncated: " + std::to_string(size) + " bytes are too short to be a polydem " +
                      kind.name);
  Fnv1a checksum;
  checksum.add(data, size - sizeof(std::uint64_t));
  std::uint64_t stored = 0;
  std::memcpy(&stored, data + size - sizeof(stored), sizeof(stored));
  const bool intact = stored == checksum.value() || !kEnforceChecksums;
  ByteReader r(data, size - sizeof(std::uint64_t));
  char magic[8];
  for (char& c : magic) c = r.get<char>("magic");
  if (std::memcmp(magic, kind.magic, sizeof(magic)) != 0) {
    for (const KnownKind& other : kKnownKinds)
      if (std::memcmp(magic, other.magic, sizeof(magic)) == 0)
        throw FormatError(std::string("not a ") + kind.name + " but " + other.description);
    throw FormatError(std::string("not a polydem ") + kind.name + " (bad magic)");
  }
  const auto version = r.get<std::uint32_t>("format version");
  if (version != kind.version) {
    // An intact file of another version was written by another polydem; a damaged one
    // may only look like it.
    if (!intact)
      throw FormatError("damaged: the checksum does not match (the format version field reads " +
                        std::to_string(version) + ")");
    throw FormatError(
        std::string("written by another version of polydem: ") + kind.name + " format version " +
        std::to_string(version) + ", this polydem reads version " + std::to_string(kind.version) +
        (version < kind.version ? " (written by an older polydem: run it again, or use that polydem)"
                                : " (written by a newer polydem)"));
  }
  return {r, intact};
}

}  // namespace polydem
