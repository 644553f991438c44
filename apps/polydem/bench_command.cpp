// `polydem bench`: particle-steps per second of the full step on a dense settled bed
// with the plate moving through it, as one CSV row on stdout.
//
// The bed: a 2000-grain bed deposited with the paper's grains and contact law (cached
// on disk after the first run, see cacheDirectory()), repeated side
// by side to reach about the requested size (as LAMMPS's reference benchmark does),
// friction 0.5. A plate 0.4 of the width wide replaces the grains where it lies, at a
// quarter of the height, moving up at 0.01 m/s.
#include "commands.hpp"

#include "geometry/convex_polygon.hpp"
#include "io/files.hpp"
#include "scenario/bed.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace polydem::app {

int benchCommand(const BenchArguments& args) {
  const int threads = args.threads > 0 ? args.threads : defaultThreads();
  constexpr int kBaseGrains = 2000;
  BedSettings settings;
  settings.grains = kBaseGrains;
  std::fprintf(stderr, "polydem bench: loading or depositing the %d-grain bed (cache %s)\n", kBaseGrains,
               (cacheDirectory() / "beds").c_str());
  Bed base = loadOrDepositBed(settings, cacheDirectory() / "beds", threads);
  const int copies = std::max(1, static_cast<int>(std::lround(static_cast<double>(args.grains) / kBaseGrains)));
  Bed bed = copies == 1 ? std::move(base) : replicateBed(base, copies, threads);
  World& world = bed.world;
  world.setFriction(0.5);

  // The plate: grains whose bounding circle meets its rectangle make room for it.
  double top = 0.0;
  for (std::uint32_t tag : world.tags())
    if (world.body(tag).motion == Motion::Dynamic) top = std::max(top, world.body(tag).position.y);
  const Vec2 lo{0.3 * bed.width, 0.25 * top};
  const Vec2 hi{0.7 * bed.width, 0.25 * top + 0.02};
  world.removeBodiesIf([&](std::uint32_t tag) {
    const BodyState b = world.body(tag);
    if (b.motion != Motion::Dynamic) return false;
    const double dx = std::max({lo.x - b.position.x, 0.0, b.position.x - hi.x});
    const double dy = std::max({lo.y - b.position.y, 0.0, b.position.y - hi.y});
    return dx * dx + dy * dy < b.boundingRadius * b.boundingRadius;
  });
  world.addDrivenBody(rectangle(lo, hi), {0.0, 0.01});
  const std::size_t grains = world.bodyCount() - 4;
  world.advance(100);  // warm-up: candidate list, first contacts, caches

  const auto start = std::chrono::steady_clock::now();
  world.advance(args.steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("grains,threads,steps,contacts_per_grain,wall_s,particle_steps_per_s\n");
  std::printf("%zu,%d,%ld,%.4f,%.4f,%.6g\n", grains, threads, args.steps,
              2.0 * static_cast<double>(world.contactCount()) / static_cast<double>(grains), wall,
              static_cast<double>(grains) * static_cast<double>(args.steps) / wall);
  return kExitOk;
}

}  // namespace polydem::app
