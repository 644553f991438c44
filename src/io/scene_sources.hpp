// Grains from outside a scene file: a CSV of corners, or the saved state of another run.
//
// CSV: a header naming the columns tag, x and y (any order, other columns ignored), then
// one row per corner in world coordinates (m); the corners of a grain are the rows with
// its tag, in order, either way round (clockwise outlines are turned round). Grains keep
// the order in which their tags first appear.
//
// States: a World state (snapshots/state-*.pdw), a pullout checkpoint or a scene
// checkpoint (checkpoints/checkpoint-*.pdc), named as a file or as a run directory
// (its newest checkpoint, or its newest snapshot). Only the grains are taken (walls,
// the plate and driven bodies are not), with their shapes, positions, angles and
// velocities, in tag order.
//
// Every problem is a ConfigError naming the file (and for a CSV the line).
#pragma once

#include "geometry/convex_polygon.hpp"

#include <polydem/vec2.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace polydem {

struct CsvGrain {
  ConvexPolygon worldShape;  ///< counter-clockwise
  std::string tag;           ///< the tag as the file writes it
  int line = 0;              ///< line of its first corner
};

std::vector<CsvGrain> readGrainsCsv(const std::filesystem::path& path, const std::string& displayName);

struct StateGrain {
  ConvexPolygon localShape;  ///< body frame, centroid at the origin
  Vec2 position;
  double angle = 0.0;
  Vec2 velocity;
  double angularVelocity = 0.0;
  std::uint32_t tag = 0;  ///< tag in that state
};

enum class RunState { NewestCheckpoint, NewestSnapshot };

/// The grains of the state file `path`, or of a run directory's newest checkpoint or
/// snapshot.
std::vector<StateGrain> readGrainsFromState(const std::filesystem::path& path, RunState which,
                                            const std::string& displayName);

}  // namespace polydem
