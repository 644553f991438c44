// Everything that defines a pullout run, as plain structs with defaults and units.
//
// This tree is the one place the settings live: presets fill it, the TOML loader
// (io/config_toml) parses files into it and writes it back as run.toml, and the
// scenario code reads it. Physics code never sees a file. Defaults are the paper's
// (section "Setup" and its table of numerical parameters) except where a field says otherwise.
#pragma once

#include "contact/contact_law.hpp"
#include "geometry/convex_polygon.hpp"
#include "scenario/time_step.hpp"
#include "scenario/vtk_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace polydem {

/// The grains of the bed: the geometry layer's shape settings (corners, r_mean, spread
/// and the corner placement `rule`: "ellipse", the authors' rule and the default, or
/// "random-angles", kept for comparison) with their density. One struct of shape settings
/// for the pullout and a scene's [[deposit]] alike.
struct GrainConfig : GrainShapeSettings {
  double density = 5000.0;  ///< rho (kg/m^2)
};

/// The contact law's parameters, in the engine's own struct (the same vocabulary as a
/// scene's [[contact]]): contact.mu is `tangential.friction`, the friction of the pull;
/// deposition.friction replaces it while the bed is deposited.
using ContactConfig = ContactParams;

struct TimeConfig {
  double dt = 2.5e-6;  ///< time step (s)
};

struct BoxConfig {
  double width = 1.0;           ///< inner width (m)
  double height = 3.0;          ///< wall height (m); the loose grains must fit below it
  double wallThickness = 0.05;  ///< m
};

struct PlateConfig {
  double width = 0.4;       ///< m
  double thickness = 0.02;  ///< m
  double velocity = 0.01;   ///< v_plate (m/s), upwards
};

struct DepositionConfig {
  int grainsBelow = 3000;  ///< dropped first; the plate is laid on their surface
  int grainsAbove = 9000;  ///< dropped on top of the plate
  /// Settled when the kinetic energy per grain is below this fraction of m_mean g r_mean,
  /// the work of lifting a mean grain by its own mean radius: 1e-4 is "at rest" at the
  /// grains' scale (a mean speed of about 0.014 sqrt(g r_mean), 3 mm/s for the paper's grains).
  double settleEnergyRatio = 1e-4;
  double maxSettleTime = 3.0;  ///< give up settling a stage after this (s, simulated)
  /// Pull a bed that did not meet the settle criterion within max_settle_time; off, such
  /// a run stops before the pull with a message.
  bool allowUnsettled = false;
  double relaxTime = 0.05;  ///< after friction is switched on (s, simulated)
  double friction = 0.0;    ///< mu while depositing (the paper: frictionless)
  /// The plate while the grains above it are deposited and relaxed: held where it was
  /// laid (it carries their weight), or free, a rigid body of the grains' density under
  /// gravity and contacts that rests on the bed below; driven from the pull on either way.
  bool plateFree = false;
};

struct PullConfig {
  double duration = 20.0;        ///< s of pulling (dh = v_plate * duration)
  double recordInterval = 0.01;  ///< s between rows of pullout.csv
};

struct OutputConfig {
  double checkpointInterval = 0.5;          ///< s (simulated) between checkpoints
  double snapshotInterval = 0.5;            ///< s (simulated) between snapshots
  bool report = true;                       ///< report.html at the end of the run and of `analyze`
  VtkFormat vtkFormat = VtkFormat::Binary;  ///< encoding of the snapshots' .vtp files
};

struct RunInfo {
  std::string preset = "default";  ///< the preset the configuration started from
  std::int64_t seed = 1;           ///< grain shapes and placement
};

struct BroadPhaseConfig {
  double skin = 5e-4;  ///< Verlet skin (m)
};

struct HealthConfig {
  /// A contact overlapping more than this fraction of the smaller body's area stops
  /// the run as a numerical blow-up (settled beds overlap by ~1e-3).
  double maxOverlapFraction = 0.2;
};

struct AnalysisConfig {
  /// dh (m) of the field steps I, II, ...; empty: the paper's 5e-4, 1e-2, 3e-2, 7.5e-2,
  /// 1.5e-1 m scaled by plate width / 0.4 m.
  std::vector<double> fieldStepsDh;
  /// > 0: one window of the force-curve smoothing, as a fraction of the dh range; 0: the
  /// window that grows with dh (pulloutPhaseSettings in analysis/force_curve.hpp).
  double smoothingWindowFraction = 0.0;
  /// m, side of the sampling boxes 1, 2, 3 and height of c and b (c and b are twice as
  /// wide); 0: the paper's 0.1 m scaled by plate width / 0.4 m.
  double boxSide = 0.0;
  /// m, side of the square window over which the porosity field is coarse-grained
  /// (fields/step-*-porosity.csv and the porosity figures); 0: three mean grain diameters.
  double porosityWidth = 0.0;
};

/// The shape settings of the geometry layer for these grains.
inline const GrainShapeSettings& grainShapeOf(const GrainConfig& g) { return g; }

struct PulloutConfig {
  RunInfo run;
  BroadPhaseConfig broadphase;
  GrainConfig grains;
  ContactConfig contact;
  TimeConfig time;
  BoxConfig box;
  PlateConfig plate;
  DepositionConfig deposition;
  PullConfig pull;
  OutputConfig output;
  AnalysisConfig analysis;
  HealthConfig health;
};

}  // namespace polydem
