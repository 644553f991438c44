// Cone side angle alpha: the inclination of the co-moving structure above the plate.
//
// The paper's appendix ("Computing the inclination alpha of the failure surface"), on
// plain data (grains, contacts, plate) so that it is tested without the engine; a World
// overload builds that data from a running simulation.
//
// Algorithm, in the appendix's order:
//   1. drop grains below the plate: centroid y < plate top y;
//   2. drop grains moving slower than the plate: v_y < v_plate (- velocityTolerance,
//      default 0, i.e. exactly the paper's test);
//   3. keep only grains with a force path to the plate: breadth-first search over the
//      contacts (pairs carrying F_N > 0) among the grains left after 1-2, seeded with
//      those of them that touch the plate. A path never runs through a removed grain,
//      a wall or any other body;
//   4. the corners ("particle vertices") of the kept grains, binned by height above the
//      plate top in bins of binHeight (default 0.01 m, one mean grain diameter of the
//      paper's packing), separately for the left (x < plate centre) and right
//      (x > plate centre) side; a corner exactly on the centre line is on neither. Each
//      bin gives the MEAN x and mean y of its corners (mean y rather than the bin's
//      centre: the point then lies where the corners are, not where the grid is). A
//      corner slightly below the plate top (a grain whose centroid is above it) counts
//      in the lowest bin;
//   5. per side, the straight line from the lowest to the highest non-empty bin mean,
//      and its angle to the vertical, signed so that POSITIVE = leaning INWARD (towards
//      the plate centre going up), negative = outward, on both sides alike;
//   6. alpha = mean of the two sides, in degrees.
// A side with fewer than two non-empty bins has no line: the result is then not valid
// and alpha is NaN (that side's angle too; the other side's angle is still given).
//
// The mean of a filled structure's corners lies halfway to its surface, so alpha's line
// is about half as steep as the surface (tan alpha = tan(surface) / 2); the result also
// gives the surface's estimate (surfaceAlphaDeg). The edge variant (each bin's outermost
// corner), the main text's plate-corner reading and the stable mean with its standard
// error are defined in docs/measurements.md, "The cone angle".
#pragma once

#include "geometry/convex_polygon.hpp"

#include <polydem/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace polydem {

class World;

struct ConeGrain {
  std::uint32_t tag = 0;
  ConvexPolygon shape;  ///< corners in the world frame (m)
  Vec2 centroid;        ///< m
  Vec2 velocity;        ///< m/s
};

/// A contact that carries a force (F_N > 0): the caller filters; the World overload does.
struct ConeContact {
  std::uint32_t tagA = 0;
  std::uint32_t tagB = 0;
};

struct ConePlate {
  std::uint32_t tag = 0;   ///< the plate's tag as it appears in the contacts
  double centreX = 0.0;    ///< m, splits left from right
  double topY = 0.0;       ///< m, height origin of the bins and the "below" filter
  double halfWidth = 0.0;  ///< m; the plate's upper corners for the plate-corner reading (the
                           ///< appendix line runs between bin means and does not use it)
  double velocityY = 0.0;  ///< v_plate (m/s)
};

struct ConeAngleSettings {
  double binHeight = 0.01;         ///< m, height of a bin (default: one mean grain diameter)
  double velocityTolerance = 0.0;  ///< m/s: grains with v_y >= v_plate - tolerance are co-moving
};

/// One non-empty height bin of one side.
struct ConeProfilePoint {
  long bin = 0;             ///< floor((y - topY) / binHeight), lowest bin 0
  double meanX = 0.0;       ///< m, mean x of the side's corners in the bin
  double meanY = 0.0;       ///< m, mean y of the same corners
  std::size_t corners = 0;  ///< how many corners
};

/// One non-empty height bin of one side, by its outermost corner (the edge variant).
struct ConeEdgePoint {
  long bin = 0;    ///< as ConeProfilePoint::bin
  double x = 0.0;  ///< m, the outermost corner: smallest x on the left, largest on the right
  double y = 0.0;  ///< m, that corner's y (the lowest of equally outermost corners)
};

struct ConeAngleResult {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool valid = false;                   ///< both sides have >= 2 non-empty bins
  double alphaDeg = kNaN;               ///< mean of the two sides (paper's alpha), degrees
  double alphaLeftDeg = kNaN;           ///< left side, + inward
  double alphaRightDeg = kNaN;          ///< right side, + inward
  double surfaceAlphaDeg = kNaN;        ///< surface estimate 2 mean - c: mean of the two sides
  double surfaceAlphaLeftDeg = kNaN;    ///< atan(2 tan(alphaLeft))
  double surfaceAlphaRightDeg = kNaN;   ///< atan(2 tan(alphaRight))
  double edgeAlphaDeg = kNaN;           ///< outermost corner per bin: mean of the two sides
  double edgeAlphaLeftDeg = kNaN;       ///< left side by its outermost corners, + inward
  double edgeAlphaRightDeg = kNaN;      ///< right side by its outermost corners, + inward
  double plateAlphaDeg = kNaN;          ///< plate corner to the highest mean: mean of the two sides
  double plateAlphaLeftDeg = kNaN;      ///< left side from the plate's upper left corner, + inward
  double plateAlphaRightDeg = kNaN;     ///< right side from the plate's upper right corner, + inward
  std::size_t grainsAbovePlate = 0;     ///< after step 1
  std::size_t grainsCoMoving = 0;       ///< after steps 1-2
  std::size_t grainsKept = 0;           ///< after steps 1-3: the structure
  std::vector<std::uint32_t> keptTags;  ///< the structure's grains, ascending tags
  std::vector<ConeProfilePoint> left;   ///< non-empty bins, ascending height
  std::vector<ConeProfilePoint> right;  ///< non-empty bins, ascending height
  std::vector<ConeEdgePoint> leftEdge;  ///< the same bins by their outermost corner
  std::vector<ConeEdgePoint> rightEdge;
};

/// Mean, spread and standard error of the angles at dh >= dhMin.
///
/// stdDeg is the spread of single records; it is not an uncertainty of the mean.
/// semDeg is: successive records see the same structure and are strongly correlated, so
/// std / sqrt(n) would be far too small. It is the batch-means estimate (Flyvbjerg and
/// Petersen's blocking, at one block length): the finite angles, in record order, cut
/// into kStableAngleBatches consecutive batches of equal length (the last n mod B
/// dropped), and the standard error of the batch means, std(means) / sqrt(B). Batches
/// longer than the correlation time have independent means, so the estimate holds for
/// any correlation shorter than n / B records; it is NaN with fewer than 2 records per
/// batch.
struct StableAngle {
  std::size_t count = 0;                   ///< finite angles at dh >= dhMin (NaN angles are skipped)
  double meanDeg = ConeAngleResult::kNaN;  ///< NaN when count == 0
  double stdDeg = ConeAngleResult::kNaN;   ///< sample (n - 1) standard deviation; NaN when count < 2
  double semDeg = ConeAngleResult::kNaN;   ///< standard error of meanDeg by batch means
  std::size_t batches = 0;                 ///< batches behind semDeg (0 when it is NaN)
};
/// Batches of the standard error: 10 keeps the batch means' own scatter (a chi-square of
/// 9 degrees of freedom: +-24 % at one sigma) acceptable while each batch, a tenth of
/// the stable range, spans many correlation times of the paper's records.
inline constexpr std::size_t kStableAngleBatches = 10;
/// `dh` and `angleDeg` are parallel (the records' dh and alpha); throws
/// std::invalid_argument when their sizes differ.
StableAngle stableAngle(const std::vector<double>& dh, const std::vector<double>& angleDeg, double dhMin);

/// alpha from plain data. Throws std::invalid_argument for binHeight <= 0 or not finite,
/// a negative or non-finite tolerance, duplicate grain tags, a grain with the plate's
/// tag, or a non-finite corner among the kept grains.
ConeAngleResult computeConeAngle(const std::vector<ConeGrain>& grains,
                                 const std::vector<ConeContact>& contacts, const ConePlate& plate,
                                 const ConeAngleSettings& settings = {});

/// The plain inputs from a World: grains = the dynamic bodies (walls and driven bodies
/// are not grains), contacts = those with F_N > 0, plate = the body `plateTag`
/// (centre x and half width from its corners' x range, top = its highest corner,
/// v_plate = its velocity's y).
struct ConeInputs {
  std::vector<ConeGrain> grains;
  std::vector<ConeContact> contacts;
  ConePlate plate;
};
ConeInputs coneInputsFromWorld(const World& world, std::uint32_t plateTag);

/// computeConeAngle(coneInputsFromWorld(world, plateTag), settings).
ConeAngleResult computeConeAngle(const World& world, std::uint32_t plateTag,
                                 const ConeAngleSettings& settings = {});

/// The paper's dh from which alpha is stable, 0.05 m, scaled by plate width / 0.4 m (the
/// scale first, as for the boxes and steps I-V: a 0.2 m plate gives exactly 0.025 m).
inline double alphaStableFromDh(double plateWidth) { return 0.05 * (plateWidth / 0.4); }

}  // namespace polydem
