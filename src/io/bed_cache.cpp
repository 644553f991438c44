#include "io/bed_cache.hpp"

#include "io/files.hpp"
#include "world/sealed_state.hpp"

#include <cstdio>

namespace polydem {
namespace {

constexpr StateKind kBedEntry{{'P', 'O', 'L', 'Y', 'B', 'E', 'D', 'S'}, 1, "cached bed"};

std::uint64_t testBedKey(const BedSettings& s) {
  // The fields in the order and the types the key has always had, so that the cached
  // beds are found again.
  const DepositSettings& d = s.deposit;
  Fnv1a h = bedKeySeed();
  h.add(d.grains), h.add(static_cast<std::uint64_t>(d.seed)), h.add(s.aspectRatio), h.add(s.packingFraction);
  h.add(d.shape.minCorners), h.add(d.shape.maxCorners), h.add(d.shape.meanRadius),
      h.add(d.shape.radiusSpread);
  h.add(static_cast<std::uint32_t>(d.shape.rule));
  h.add(s.density), h.add(s.world.timeStep), h.add(s.world.gravity), h.add(s.world.contact);
  h.add(s.world.verletSkin), h.add(s.depositionFriction);
  h.add(d.settleThreshold), h.add(s.settleMaxSteps), h.add(s.settleCheckInterval);
  return h.value();
}

}  // namespace

Fnv1a bedKeySeed() {
  Fnv1a h;
  h.add(kEngineRevision);
  h.add(kBedProtocolRevision);
  return h;
}

BedCache::BedCache(std::filesystem::path folder) : folder_(std::move(folder)) {}
BedCache::BedCache() : folder_(cacheDirectory() / "beds") {}

std::filesystem::path BedCache::pathOf(const std::string& kind, std::uint64_t key) const {
  char name[96];
  std::snprintf(name, sizeof(name), "%s-%016llx.pdc", kind.c_str(), static_cast<unsigned long long>(key));
  return folder_ / name;
}

std::optional<std::vector<char>> BedCache::load(const std::string& kind, std::uint64_t key) const {
  const std::filesystem::path path = pathOf(kind, key);
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return std::nullopt;
  return readFile(path);
}

void BedCache::store(const std::string& kind, std::uint64_t key, const std::vector<char>& bytes) const {
  const std::filesystem::path path = pathOf(kind, key);
  std::error_code error;
  std::filesystem::create_directories(folder_, error);
  if (error) throw FileError(folder_.string() + ": cannot create the bed cache folder: " + error.message());
  writeFileAtomically(path, bytes);
}

void BedCache::remove(const std::string& kind, std::uint64_t key) const {
  std::error_code error;
  std::filesystem::remove(pathOf(kind, key), error);
}

Bed loadOrDepositBed(const BedSettings& settings, const BedCache& cache, int threads) {
  const std::uint64_t key = testBedKey(settings);
  try {
    if (const std::optional<std::vector<char>> bytes = cache.load("bed", key)) {
      return openSealedState(bytes->data(), bytes->size(), kBedEntry, [threads](ByteReader& r) {
        BoxWalls walls;
        walls.left = r.get<std::uint32_t>("walls");
        walls.bottom = r.get<std::uint32_t>("walls");
        walls.right = r.get<std::uint32_t>("walls");
        const double width = r.get<double>("width");
        const std::vector<char> world = r.getArray<char>("world");
        if (r.remaining() != 0) throw FormatError("trailing bytes in the cached bed");
        return Bed{World::deserialize(world.data(), world.size(), threads), walls, width};
      });
    }
  } catch (const UserError&) {
    // A damaged or unreadable entry is not an error: deposit again and replace it.
    cache.remove("bed", key);
  }
  Bed bed = depositBed(settings, threads);
  ByteWriter w = beginSealedState(kBedEntry);
  w.put(bed.walls.left), w.put(bed.walls.bottom), w.put(bed.walls.right), w.put(bed.width);
  w.putArray(bed.world.serialize());
  cache.store("bed", key, sealState(w));
  return bed;
}

}  // namespace polydem
