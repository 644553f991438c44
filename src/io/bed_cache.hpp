// The one cache of deposited beds, for every command and test that deposits one.
//
// Depositing is the slow, shared part of many jobs (a sweep over mu or plate.velocity
// deposits the same bed for each point), so a deposited state is kept under a key of
// every setting that shapes it, and the next job with that key starts from it. Entries
// live in cacheDirectory()/beds as <kind>-<key in hex>.pdc, written atomically
// (writeFileAtomically: never half a file, even for two processes caching the same
// bed), and hold a sealed state (world/sealed_state) whose reader refuses any damage.
// The cache is an optimisation, never a source of truth: a damaged or foreign entry is
// removed and the bed deposited again.
//
// Every key starts with bedKeySeed(): the engine's revision (world/world.hpp) and
// kBedProtocolRevision, so that a bed deposited by other code is never taken for the
// bed this code would deposit.
#pragma once

#include "scenario/bed.hpp"
#include "world/fnv_hash.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace polydem {

/// Bump when a deposition protocol changes (rows, flattening, the settle rule), so that
/// no cached bed of the old protocol is used.
// (4: the bed is a ScenarioRun state.)
inline constexpr std::uint32_t kBedProtocolRevision = 4;

/// A hash holding the engine and protocol revisions: the start of every bed key.
Fnv1a bedKeySeed();

class BedCache {
 public:
  /// The cache in `folder` (default: cacheDirectory() / "beds"); nothing is created yet.
  explicit BedCache(std::filesystem::path folder);
  BedCache();

  /// The entry's file, e.g. beds/pullout-0123456789abcdef.pdc.
  std::filesystem::path pathOf(const std::string& kind, std::uint64_t key) const;
  /// The entry's bytes, or none when there is no entry (FileError if one is unreadable).
  std::optional<std::vector<char>> load(const std::string& kind, std::uint64_t key) const;
  /// Stores the entry atomically (FileError when it cannot be written).
  void store(const std::string& kind, std::uint64_t key, const std::vector<char>& bytes) const;
  /// Removes an entry that turned out damaged or foreign (no error if it is gone).
  void remove(const std::string& kind, std::uint64_t key) const;

 private:
  std::filesystem::path folder_;
};

/// The test and benchmark bed of `settings` from `cache`, else deposited (depositBed) and
/// stored there.
Bed loadOrDepositBed(const BedSettings& settings, const BedCache& cache, int threads);

}  // namespace polydem
