// A bed of grains as a LAMMPS data file for `atom_style body rounded/polygon`, so that
// LAMMPS's pair style body/rounded/polygon can be timed on exactly the bed polydem is
// timed on (bench/lammps_compare.sh).
//
// Units: the file is in mm, g and ms (LAMMPS `units lj` read as scaled SI: force 1 N,
// stiffness 1 N/mm, velocity 1 m/s). Plain SI is not an option: the 2021 LAMMPS body
// code has a fixed 1e-3 length tolerance, a millimetre in SI, which floods its
// four-entry contact buffer on a dense bed and aborts the run.
//
// Each grain becomes one body: its world-frame corners relative to the centre of
// mass (the body at its present orientation, as LAMMPS wants them), its mass, its
// inertia tensor in the box frame, its velocity and angular momentum. LAMMPS rounds
// every corner and edge by a radius r; so that the rounded outline is the grain's
// outline and not a fatter one, the corners written are those of the grain inset by r
// (insetForRounding), and by a few micrometres more (extraInset: the two laws carry a
// given overlap with very different forces). Walls are not bodies there: the grains' box [xlo, xhi] x
// [ylo, yhi] becomes the LAMMPS box, whose faces `fix wall/body/polygon` makes walls.
// Driven bodies (the plate) have no counterpart and are refused.
#pragma once

#include "geometry/convex_polygon.hpp"
#include "world/world.hpp"

#include <cstddef>
#include <ostream>

namespace polydem {

struct LammpsBox {
  double xlo = 0.0, xhi = 0.0;  ///< m: inner faces of the left and right walls
  double ylo = 0.0, yhi = 0.0;  ///< m: inner face of the bottom wall, and a lid above the grains
};

struct LammpsDataSettings {
  /// Rounding radius of a grain / its smallest centroid-to-edge distance. 0.05 as in
  /// the LAMMPS runs measured for the comparison (there 5 % of the circum-radius).
  double roundingFraction = 0.05;
  /// Extra inset of the rounded outline (m). polydem's force is in the overlap area,
  /// so its settled corner contacts reach micrometres deep (median sqrt(2 A) 22 um in
  /// the 2000-grain bed); LAMMPS's is linear in the depth, and at k_n = 1e8 N/m those
  /// depths carry 10 to 100 times polydem's forces. Measured on that bed, kinetic
  /// energy 100 steps after the start (it starts at 1.1 mJ): 959 mJ without an extra
  /// inset, 511 at 4 um, 201 at 5 um, 86 at 8 um, 1564 at 10 um (grains dropping
  /// into the gaps). 5 um: calm, and not at the edge where the gaps take over.
  double extraInset = 5e-6;
};

struct LammpsDataSummary {
  std::size_t bodies = 0;
  /// Grains whose exact inset lost an edge, written as the outline scaled about its
  /// centroid instead (see insetForRounding).
  std::size_t scaledInsets = 0;
};

/// Corners whose outline rounded by `radius` lies inside `outline` (corners relative to
/// the centroid, counter-clockwise), with as many corners. The exact inset (every edge
/// moved inwards by `radius`) when no edge vanishes, which gives the outline back with
/// rounded corners; otherwise the outline scaled about the origin by 1 - radius / d_min
/// (d_min: smallest distance of an edge line from the origin), which keeps every edge
/// at least `radius` inside. `exact` (optional) tells which.
ConvexPolygon insetForRounding(const ConvexPolygon& outline, double radius, bool* exact = nullptr);

/// Smallest distance from the origin to the line of an edge of `polygon` (m).
double smallestEdgeDistance(const ConvexPolygon& polygon);

/// Writes the dynamic bodies of `world` as a data file (atom ids 1..N in tag order).
/// Throws std::invalid_argument when the world holds a driven body or a grain's centre
/// lies outside `box`.
LammpsDataSummary writeLammpsBodyData(std::ostream& out, const World& world, const LammpsBox& box,
                                      const LammpsDataSettings& settings = {});

}  // namespace polydem
