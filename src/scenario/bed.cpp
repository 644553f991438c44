#include "scenario/bed.hpp"

#include "world/byte_stream.hpp"
#include "world/fnv_hash.hpp"

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

namespace polydem {
namespace {

constexpr double kWallThickness = 0.05;  // m; thick enough that no grain tunnels through

std::uint64_t settingsKey(const BedSettings& s) {
  Fnv1a h;
  h.add(std::uint32_t{1});  // bump when the deposition protocol changes
  h.add(kEngineRevision);
  h.add(s.grains), h.add(s.seed), h.add(s.aspectRatio), h.add(s.packingFraction);
  h.add(s.shape.minCorners), h.add(s.shape.maxCorners), h.add(s.shape.meanRadius),
      h.add(s.shape.radiusSpread);
  h.add(static_cast<std::uint32_t>(s.shape.rule));
  h.add(s.density), h.add(s.world.timeStep), h.add(s.world.gravity), h.add(s.world.contact);
  h.add(s.world.verletSkin), h.add(s.depositionFriction);
  h.add(s.settle.kineticEnergyPerGrain), h.add(s.settle.maxSteps), h.add(s.settle.checkInterval);
  return h.value();
}

}  // namespace

Bed depositBed(const BedSettings& settings, int threads) {
  WorldSettings worldSettings = settings.world;
  worldSettings.threads = threads;
  const double grainArea = meanGrainArea(settings.shape, settings.seed);
  const double width =
      std::sqrt(settings.grains * grainArea / (settings.packingFraction * settings.aspectRatio));
  // The loose rows stand about twice as tall as the settled bed; the walls reach above.
  const double wallHeight = 3.0 * settings.aspectRatio * width + 0.1;
  Bed bed{World(worldSettings), {}, width};
  bed.walls = addBox(bed.world, width, wallHeight, kWallThickness);
  RowFillSettings fill;
  fill.grains = settings.grains;
  fill.shape = settings.shape;
  fill.density = settings.density;
  fill.seed = settings.seed;
  addGrainsInRows(bed.world, width, fill);
  const double friction = worldSettings.contact.tangential.friction;
  bed.world.setFriction(settings.depositionFriction);
  settle(bed.world, settings.settle);
  bed.world.setFriction(friction);
  return bed;
}

Bed replicateBed(const Bed& bed, int copies, int threads) {
  WorldSettings worldSettings = bed.world.settings();
  worldSettings.threads = threads;
  const double wallHeight = bed.world.body(bed.walls.left).position.y * 2.0 + kWallThickness;
  Bed result{World(worldSettings), {}, bed.width * copies};
  result.walls = addBox(result.world, result.width, wallHeight, kWallThickness);
  for (int copy = 0; copy < copies; ++copy) {
    const Vec2 shift{copy * bed.width, 0.0};
    for (std::uint32_t tag : bed.world.tags()) {
      const BodyState b = bed.world.body(tag);
      if (b.motion != Motion::Dynamic) continue;
      result.world.addGrain(bed.world.localShape(tag), b.position + shift, b.angle, b.mass / b.area,
                            b.velocity, b.angularVelocity);
    }
  }
  return result;
}

Bed loadOrDepositBed(const BedSettings& settings, const std::filesystem::path& cacheDirectory, int threads) {
  char name[64];
  std::snprintf(name, sizeof(name), "bed-%016llx.pdw",
                static_cast<unsigned long long>(settingsKey(settings)));
  const std::filesystem::path file = cacheDirectory / name;
  if (std::ifstream in{file, std::ios::binary}) {
    const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    try {
      ByteReader header(bytes.data(), bytes.size());
      BoxWalls walls{header.get<std::uint32_t>("walls"), header.get<std::uint32_t>("walls"),
                     header.get<std::uint32_t>("walls")};
      const double width = header.get<double>("width");
      const std::size_t offset = header.offset();
      return Bed{World::deserialize(bytes.data() + offset, bytes.size() - offset, threads), walls, width};
    } catch (const FormatError&) {
      // A damaged cache entry is not an error: deposit again and replace it.
    }
  }
  Bed bed = depositBed(settings, threads);
  ByteWriter header;
  header.put(bed.walls.left), header.put(bed.walls.bottom), header.put(bed.walls.right),
      header.put(bed.width);
  const std::vector<char> state = bed.world.serialize();
  std::filesystem::create_directories(cacheDirectory);
  // A temporary of this process's own: tests running side by side may cache the same bed.
  const std::filesystem::path temporary = file.string() + "." + std::to_string(::getpid()) + ".tmp";
  {
    std::ofstream out{temporary, std::ios::binary | std::ios::trunc};
    out.write(header.bytes().data(), static_cast<std::streamsize>(header.bytes().size()));
    out.write(state.data(), static_cast<std::streamsize>(state.size()));
    out.flush();
    if (!out) throw std::runtime_error("cannot write bed cache " + temporary.string());
  }
  std::filesystem::rename(temporary, file);
  return bed;
}

}  // namespace polydem
