// One envelope for every binary state polydem writes (world states, checkpoints, cached
// beds): an 8-byte magic naming the kind, its format version, the payload, and an FNV-1a
// checksum of everything before it.
//
//   magic[8] | version (u32) | payload ... | checksum (u64)
//
// openSealedState is the one reader of the envelope, so that every kind says the same
// thing for the same damage: "truncated" for a file too short or cut inside its
// structure, "damaged" for a changed byte, "written by another version of polydem" for
// an intact file of another format version, and "not a <kind> but <what it is>" for
// another kind of polydem state. A file whose checksum does not match is never used.
#pragma once

#include "world/byte_stream.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace polydem {

struct StateKind {
  char magic[8];
  std::uint32_t version;
  const char* name;  ///< in messages: "not a polydem <name>", "<name> format version 3"
};

/// A writer holding the envelope's header of `kind`; put the payload, then sealState.
ByteWriter beginSealedState(const StateKind& kind);
/// The writer's bytes with the checksum appended.
std::vector<char> sealState(const ByteWriter& writer);

/// The envelope's checks before the payload is read: its reader placed after the
/// header, and whether the checksum matches.
struct OpenedEnvelope {
  ByteReader payload;
  bool intact;
};
/// FormatError for a file too short, of another kind (named when it is a known one), or
/// of another format version.
OpenedEnvelope openEnvelope(const char* data, std::size_t size, const StateKind& kind);

/// The payload of `data` read by `read(ByteReader&)`, which must throw FormatError for
/// anything it cannot use. A damaged file is refused even when `read` would accept it,
/// and the message tells a cut structure ("truncated or damaged: <where>") from a byte
/// changed inside an intact structure ("damaged: ...").
template <class Read>
auto openSealedState(const char* data, std::size_t size, const StateKind& kind, Read read) {
  OpenedEnvelope opened = openEnvelope(data, size, kind);
  if (!opened.intact) {
    try {
      (void)read(opened.payload);
    } catch (const FormatError& e) {
      throw FormatError(std::string("truncated or damaged: ") + e.what() +
                        ", and the checksum does not match");
    }
    throw FormatError("damaged: the checksum does not match (some byte was changed)");
  }
  return read(opened.payload);
}

}  // namespace polydem
