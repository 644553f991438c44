// Local porosity on a grid and the statistics of the sampling boxes (the paper, "Results").
//
// Read-only analysis on plain data: grain outlines in world coordinates and contact
// records in, numbers out. The World overloads only gather that data.
//
// Porosity. n = 1 - A_s / A_cell, where A_s is the grain area inside the cell. A_s is
// computed exactly (to rounding): every grain polygon is clipped (Sutherland-Hodgman)
// against the four half-planes of each cell its bounding box touches, and the area of
// the clipped polygon is its shoelace sum. Clip and sum run in coordinates relative to
// the cell's lower-left corner (a local origin: the crossing points are rounded at the
// scale of the cell, not of the distance from the world origin). Neighbouring cells
// share their edge coordinates bit for bit (x_i = xMin + i * cellSize for both), so a
// grain's pieces add up to its area to ~1e-15 relative. Why exact areas rather than counting grain centres or
// sampling points: a grain is about the size of a cell, so centre counting gives porosities that jump by a
// whole grain, and point sampling adds noise that does not vanish with the data.
//
// Overlapping grains. DEM grains overlap slightly at their contacts (~1e-4 of their
// area). Those overlaps are NOT subtracted: each grain contributes its full clipped
// area, so the overlap counts twice and n is low by the overlap fraction. With strong
// overlaps n can in principle go below 0; the raw value is reported, never clamped,
// so the error stays visible and the field stays linear in the grain areas.
//
// Sampling boxes. A Box is the half-open rectangle [xMin, xMax) x [yMin, yMax):
// adjacent boxes never both claim a centroid or contact point on their common edge.
//   - Coordination number Z: the mean number of contacts per grain over the grains
//     whose CENTROID lies in the box and that have at least 2 contacts (grains
//     with 0 or 1 contacts are rattlers and carry no load). A grain's count includes ALL
//     its contacts in the contact list: with grains outside the box, with walls and with
//     the plate, since the box selects grains, not contacts; a contact between two
//     selected grains counts once for each. Every record given counts as a contact
//     (World::contacts() lists those with positive overlap, whatever F_N).
//   - Porosity: as above, with the box as the single cell (exact clipped areas of all
//     grains given; overlaps summed, raw value).
//   - Contact force vectors: F_N n for every contact whose contact POINT lies in the
//     box, whoever its bodies are (walls and plate included). A contact's normal n and
//     -n describe the same contact (the sign only says which body is A), so the
//     distribution is symmetrised: both +F_N n and -F_N n are listed (2 per contact).
//     Hence the mean is zero to rounding and the fit describes a centred ellipse.
//   - Gaussian fit of those vectors: the mean and the population covariance C (divided
//     by N, the maximum-likelihood estimate). Its eigenvalues lambda_max >= lambda_min;
//     phi, the orientation of the major axis, = 0.5 atan2(2 C_xy, C_xx - C_yy) in
//     degrees, mapped into [0, 180) from +x (counter-clockwise); elongation e =
//     sqrt(lambda_max / lambda_min), the ratio of the ellipse's axes (+infinity when
//     lambda_min = 0, e.g. all vectors along one line); the axis lengths (full lengths,
//     not semi-axes) of the 95 % probability contour, 2 sqrt(5.991 lambda), where 5.991
//     is the 95 % quantile of chi-square with 2 degrees of freedom. With C isotropic
//     (lambda_max = lambda_min) phi is 0 by this formula and e = 1.
//   - Effective friction (the paper's "Mobilization of friction"): over the same
//     contacts as the force vectors (point in the box) that carry F_N > 0, the median
//     of |F_T| / F_N (for an even count the mean of the two middle values), divided by
//     the friction coefficient mu: mu_eff = med(|F_T| / F_N) / mu. Cundall-Strack
//     caps |F_T| at mu F_N, so mu_eff is in [0, 1], and 1 means half the contacts or
//     more slide. NaN without such a contact, or for mu <= 0 (no friction to mobilise).
//     The median rather than the mean, as the paper does: a few contacts that just
//     closed (F_N near 0, ratio ill-conditioned) do not move it.
//   - Down-flow (the paper's "Particle flow", N_down |v_y < 0|): over the grains whose
//     centroid is in the box and that move down (v_y < 0, world frame), their number
//     times their mean |v_y|, i.e. the sum of their |v_y| (m/s); 0 when none moves down.
#pragma once

#include "geometry/convex_polygon.hpp"

#include <polydem/vec2.hpp>

#include <cstdint>
#include <limits>
#include <vector>

namespace polydem {

class World;

/// Porosity on a regular grid of square cells; cell (ix, iy) covers
/// [xMin + ix h, xMin + (ix+1) h) x [yMin + iy h, yMin + (iy+1) h), h = cellSize.
struct PorosityField {
  int nx = 0;
  int ny = 0;
  double cellSize = 0.0;  ///< h (m)
  double xMin = 0.0;      ///< origin: lower-left corner of cell (0, 0) (m)
  double yMin = 0.0;
  std::vector<double> porosity;   ///< n, row-major: index ix + nx * iy (rows along y)
  std::vector<double> solidArea;  ///< A_s (m^2), same layout; overlaps counted twice

  double cell(int ix, int iy) const { return porosity[index(ix, iy)]; }
  double solid(int ix, int iy) const { return solidArea[index(ix, iy)]; }
  Vec2 cellCentre(int ix, int iy) const {
    return {xMin + (ix + 0.5) * cellSize, yMin + (iy + 0.5) * cellSize};
  }
  std::size_t index(int ix, int iy) const {
    return static_cast<std::size_t>(ix) + static_cast<std::size_t>(nx) * static_cast<std::size_t>(iy);
  }
};

/// Porosity of every cell from the grains' world outlines (convex, counter-clockwise).
/// Throws std::invalid_argument for cellSize <= 0 (or not finite) or nx, ny < 0.
PorosityField porosityField(const std::vector<ConvexPolygon>& grainsWorld, double xMin, double yMin,
                            double cellSize, int nx, int ny);

/// The same over the dynamic grains of `world` (walls and the plate are not grains).
PorosityField porosityField(const World& world, double xMin, double yMin, double cellSize, int nx, int ny);

/// The field coarse-grained over a square window of (2 halfCells + 1) x (2 halfCells + 1)
/// cells centred on each cell: n = 1 - sum A_s / sum A_cell over the window's cells that
/// are not masked (a ratio of exact areas, so a homogeneous packing reads its own
/// porosity at any window, and the window's grains count by their area inside it).
/// Masked cells (those a body that is not a grain covers, e.g. the plate) take no part in
/// any window, so the plate does not read as solid grains or as pores around it; a masked
/// cell gets the value of its own window's unmasked cells, NaN when it has none. Cells
/// near the grid's edge use the part of their window inside the grid. `masked` is empty
/// (nothing masked) or one flag per cell in the field's layout; solidArea is summed the
/// same way. Throws std::invalid_argument for halfCells < 0 or a mask of the wrong size.
PorosityField coarseGrainedPorosity(const PorosityField& fine, int halfCells,
                                    const std::vector<bool>& masked);

/// One flag per cell of `field`'s grid: the cell overlaps one of `bodies` (world frame).
std::vector<bool> cellsCoveredBy(const PorosityField& field, const std::vector<ConvexPolygon>& bodies);

/// Area of `polygon` (convex, counter-clockwise) inside [lo.x, hi.x] x [lo.y, hi.y] (m^2),
/// exact to rounding; 0 when they do not overlap or the rectangle is empty.
double clippedArea(const ConvexPolygon& polygon, Vec2 lo, Vec2 hi);

/// Sampling box: the half-open rectangle [xMin, xMax) x [yMin, yMax) (m).
struct Box {
  double xMin = 0.0;
  double yMin = 0.0;
  double xMax = 0.0;
  double yMax = 0.0;

  bool contains(Vec2 p) const { return p.x >= xMin && p.x < xMax && p.y >= yMin && p.y < yMax; }
  double area() const { return (xMax - xMin) * (yMax - yMin); }
};

/// A grain as the box statistics need it.
struct GrainSample {
  std::uint32_t tag = 0;
  ConvexPolygon worldShape;  ///< corners in world coordinates, counter-clockwise
  Vec2 centroid;             ///< m (the centre of mass)
  Vec2 velocity{};           ///< m/s, of the centre of mass (for the down-flow)
};

/// A contact as the box statistics need it (World's ContactRecord carries more).
struct ContactSample {
  std::uint32_t tagA = 0;
  std::uint32_t tagB = 0;
  Vec2 point;                    ///< where the force acts (m)
  Vec2 normal;                   ///< unit
  double normalForce = 0.0;      ///< F_N (N)
  double tangentialForce = 0.0;  ///< F_T (N), signed along the contact's tangent (for mu_eff)
};

/// 2D Gaussian fitted to a set of vectors (see the header comment for definitions).
struct GaussianFit {
  std::size_t count = 0;  ///< vectors fitted; the fit is valid when count >= 1
  Vec2 mean;
  double covXX = 0.0, covXY = 0.0, covYY = 0.0;  ///< population covariance (N^2)
  double lambdaMax = 0.0, lambdaMin = 0.0;       ///< its eigenvalues (N^2)
  double orientationDeg = 0.0;                   ///< phi of the major axis, [0, 180) from +x
  double elongation = 1.0;       ///< e = sqrt(lambdaMax / lambdaMin); +inf when lambdaMin = 0 (to rounding)
  double majorAxisLength = 0.0;  ///< 2 sqrt(5.991 lambdaMax), full axis of the 95 % contour (N)
  double minorAxisLength = 0.0;  ///< 2 sqrt(5.991 lambdaMin) (N)
};

/// Gaussian fit of `vectors` (no symmetrisation here; an empty set gives count 0).
GaussianFit fitGaussian(const std::vector<Vec2>& vectors);

struct BoxStatistics {
  Box box;
  std::size_t grainsInBox = 0;        ///< grains whose centroid is in the box
  std::size_t grainsCounted = 0;      ///< of those, the ones with >= 2 contacts
  std::size_t contactsOfCounted = 0;  ///< sum of their contact counts
  double coordinationNumber = 0.0;    ///< Z = contactsOfCounted / grainsCounted; 0 when none
  double solidArea = 0.0;             ///< grain area inside the box (m^2), overlaps summed
  double porosity = 1.0;              ///< 1 - solidArea / box area (raw, may dip below 0)
  std::size_t contactsInBox = 0;      ///< contacts whose point is in the box
  std::vector<Vec2> forceVectors;     ///< +F_N n and -F_N n of each such contact (N)
  GaussianFit fit;                    ///< of forceVectors
  std::size_t loadedContacts = 0;     ///< contacts in the box with F_N > 0 (those of mu_eff)
  double medianFrictionRatio = std::numeric_limits<double>::quiet_NaN();  ///< med(|F_T| / F_N); NaN: none
  double effectiveFriction = std::numeric_limits<double>::quiet_NaN();    ///< mu_eff = that / mu
  std::size_t grainsMovingDown = 0;  ///< N_down: grains in the box with v_y < 0
  double downflow = 0.0;             ///< N_down * mean |v_y| of those = sum of their |v_y| (m/s)
};

/// Statistics of one sampling box. `grains` are the grains (for Z, porosity and the
/// down-flow); `contacts` is the full contact list, including contacts with walls and
/// the plate; `frictionCoefficient` is mu, which mu_eff is scaled by (NaN mu_eff for
/// mu <= 0 or NaN). Throws std::invalid_argument for a box with xMax <= xMin or yMax <= yMin.
BoxStatistics boxStatistics(const Box& box, const std::vector<GrainSample>& grains,
                            const std::vector<ContactSample>& contacts,
                            double frictionCoefficient = std::numeric_limits<double>::quiet_NaN());

/// The same from `world`: its dynamic bodies are the grains, World::contacts() the contacts.
BoxStatistics boxStatistics(const Box& box, const World& world,
                            double frictionCoefficient = std::numeric_limits<double>::quiet_NaN());

/// Moving mean and population standard deviation of `values` over a centred window of
/// 2 halfWindow + 1 entries, cut at the ends (so the first value's window is
/// halfWindow + 1 long); non-finite values are left out of every window, and a window
/// without a finite value gives NaN for both.
struct MovingStatistics {
  std::vector<double> mean;
  std::vector<double> std;
};
MovingStatistics movingMeanStd(const std::vector<double>& values, std::size_t halfWindow);

}  // namespace polydem
