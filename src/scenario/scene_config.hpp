// Everything that defines a scene, as plain structs with units: any grains, walls and
// driven bodies, materials with contact parameters per pair, gravity, time and output.
//
// This is the resolved form: io/scene_toml parses a scene file into it (reading grains
// from CSV files and from other runs' states on the way) and writes it back as the
// run.toml that reproduces the scene; the scenario code (scenario/scene) only reads
// it. Shapes are already convex and counter-clockwise here, materials are indices.
#pragma once

#include "contact/contact_law.hpp"
#include "geometry/convex_polygon.hpp"
#include "scenario/piecewise_table.hpp"
#include "scenario/protocol.hpp"
#include "scenario/pullout_config.hpp"
#include "scenario/time_step.hpp"
#include "scenario/vtk_format.hpp"

#include <polydem/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace polydem {

struct SceneMaterial {
  std::string name;
  double density = 5000.0;  ///< kg/m^2 (areal: the model is two-dimensional)
};

/// Parameters of one pair of materials (by index), overriding the default.
struct SceneContactPair {
  std::uint32_t materialA = 0;
  std::uint32_t materialB = 0;
  ContactParams params;
};

struct SceneGrain {
  ConvexPolygon shape;           ///< any frame: its centroid is moved to `position`, then turned by `angle`
  Vec2 position;                 ///< centre of mass (m)
  double angle = 0.0;            ///< rad
  Vec2 velocity;                 ///< m/s
  double angularVelocity = 0.0;  ///< rad/s
  std::uint32_t material = 0;
  std::string source;  ///< where it came from, for bodies.csv and messages
};

struct SceneWall {
  ConvexPolygon shape;  ///< world coordinates
  std::uint32_t material = 0;
  std::string source;
};

struct SceneDriven {
  ConvexPolygon shape;                     ///< world coordinates at t = 0
  PiecewiseTable<Vec2> velocity;           ///< m/s of the centroid
  PiecewiseTable<double> angularVelocity;  ///< rad/s about the centroid
  std::uint32_t material = 0;
  std::string source;
};

/// Time between rows of each table, in seconds of scene time as the pullout's output
/// intervals are (counted in whole steps of dt, at least one: SceneConfig::stepsOf).
struct SceneOutput {
  double trajectoryPeriod = 1e-4;           ///< s between rows of trajectories.csv
  double contactPeriod = 1e-4;              ///< s between rows of contacts.csv
  double energyPeriod = 1e-4;               ///< s between rows of energy.csv
  double drivenPeriod = 1e-4;               ///< s between rows of driven.csv
  double snapshotPeriod = 1e-3;             ///< s between VTK snapshots
  double checkpointPeriod = 1e-3;           ///< s (simulated, deposits included) between checkpoints
  VtkFormat vtkFormat = VtkFormat::Binary;  ///< encoding of the snapshots' .vtp files
};

/// SceneOutput in whole steps of the scene's dt.
struct SceneOutputSteps {
  long trajectory = 1, contact = 1, energy = 1, driven = 1, snapshot = 1, checkpoint = 1;
};

/// The names a scene file gives its stages, driven bodies and deposits ("" where it gives
/// none), each unique within its kind. A file refers to a stage or a driven body by its
/// name or by its position; the run goes by position, the names are for the run.toml
/// written back and for messages.
struct SceneNames {
  std::vector<std::string> stages;  ///< one per stage of protocol.stages
  std::vector<std::string>
      driven;  ///< one per driven body: the [[driven]] ones, then one per level_and_place
  std::vector<std::string> deposits;  ///< one per [[deposit]]

  /// names[index], or "" when there is none.
  static std::string of(const std::vector<std::string>& names, std::size_t index) {
    return index < names.size() ? names[index] : std::string();
  }
};

struct SceneConfig {
  std::string name;
  double duration = 0.01;           ///< s of scene time (after any deposits)
  double dt = 1e-6;                 ///< s
  Vec2 gravity{0.0, -9.81};         ///< m/s^2
  double skin = 5e-4;               ///< Verlet skin (m)
  double maxOverlapFraction = 0.2;  ///< overlap / smaller area that stops the run as a blow-up
  std::vector<SceneMaterial> materials{{"default", 5000.0}};
  ContactParams defaultContact;
  std::vector<SceneContactPair> contactPairs;
  std::vector<SceneGrain> grains;
  std::vector<SceneWall> walls;
  std::vector<SceneDriven> driven;
  /// The [[deposit]] list: dropped in rows from `bottom` up and settled under gravity,
  /// before the scene's clock starts, by the kinetic energy per grain (J), going on
  /// unsettled after max_settle_time (scenario/scene: sceneProtocol).
  std::vector<DepositSettings> deposits;
  /// The scene file's [[stage]] list and what it records; empty stages: the deposits,
  /// then one drive for `duration` (scenario/scene: sceneProtocol).
  Protocol protocol;
  /// How the body records are measured (the boxes, the field steps): [analysis], read
  /// only with a [[record]] of kind "body".
  AnalysisConfig analysis;
  SceneOutput output;
  SceneNames names;

  long durationSteps() const { return stepsFor(duration, dt); }
  /// Whole steps of an interval of scene time (s), at least one.
  long stepsOf(double seconds) const { return stepsFor(seconds, dt); }
  SceneOutputSteps outputSteps() const {
    return {stepsOf(output.trajectoryPeriod), stepsOf(output.contactPeriod),
            stepsOf(output.energyPeriod),     stepsOf(output.drivenPeriod),
            stepsOf(output.snapshotPeriod),   stepsOf(output.checkpointPeriod)};
  }
  /// The largest Young's modulus of any pair of materials (N/m): the stable time step's.
  double stiffestYoungModulus() const {
    double stiffest = 0.0;
    for (const ContactParams& p : contactTable()) stiffest = std::max(stiffest, p.normal.youngModulus);
    return stiffest;
  }
  /// The materialCount^2 table, row-major: the default with the pairs laid over it.
  std::vector<ContactParams> contactTable() const {
    const std::size_t n = materials.size();
    std::vector<ContactParams> table(n * n, defaultContact);
    for (const SceneContactPair& p : contactPairs) {
      table[p.materialA * n + p.materialB] = p.params;
      table[p.materialB * n + p.materialA] = p.params;
    }
    return table;
  }
};

}  // namespace polydem
