// Porosity field and sampling-box statistics on inputs whose answers are known by
// construction: square lattices (porosity by hand), a rotated square cut by four cells
// (the pieces add up to its area), hand-built contact lists (Z, box selection) and
// symmetric synthetic force vectors (Gaussian orientation and elongation).
#include "analysis/fields.hpp"

#include "geometry/convex_polygon.hpp"
#include "geometry/overlap.hpp"
#include "world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace polydem {
namespace {

constexpr double kPi = std::numbers::pi;

/// Squares of side s on a square lattice of pitch p, centres at ((i + 1/2) p, (j + 1/2) p).
std::vector<ConvexPolygon> squareLattice(int count, double side, double pitch) {
  std::vector<ConvexPolygon> squares;
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < count; ++i) {
      const Vec2 c{(i + 0.5) * pitch, (j + 0.5) * pitch};
      squares.push_back(rectangle(c - Vec2{0.5 * side, 0.5 * side}, c + Vec2{0.5 * side, 0.5 * side}));
    }
  }
  return squares;
}

/// Area of `polygon` inside the rectangle by the engine's own overlap kernel (an
/// independent implementation of the same clip).
double referenceArea(const ConvexPolygon& polygon, Vec2 lo, Vec2 hi) {
  const ConvexPolygon cell = rectangle(lo, hi);
  std::vector<double> ax, ay, bx, by;
  for (const Vec2 v : polygon.vertices) {
    ax.push_back(v.x);
    ay.push_back(v.y);
  }
  for (const Vec2 v : cell.vertices) {
    bx.push_back(v.x);
    by.push_back(v.y);
  }
  const PolygonView a{ax.data(), ay.data(), static_cast<int>(ax.size())};
  const PolygonView b{bx.data(), by.data(), static_cast<int>(bx.size())};
  Overlap overlap;
  if (!convexOverlapFullClip(a, massProperties(polygon).centroid, b, 0.5 * (lo + hi), overlap)) {
    return 0.0;
  }
  return overlap.area;
}

TEST(PorosityField, LatticeWithPitchSizedCells) {
  const double pitch = 0.01;
  const double side = 0.006;
  const auto squares = squareLattice(10, side, pitch);
  const double expected = 1.0 - side * side / (pitch * pitch);  // 0.64
  // Cells of one and two pitches, aligned with the lattice.
  for (const int multiple : {1, 2}) {
    const int n = 10 / multiple;
    const PorosityField f = porosityField(squares, 0.0, 0.0, multiple * pitch, n, n);
    ASSERT_EQ(f.porosity.size(), static_cast<std::size_t>(n * n));
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        EXPECT_NEAR(f.cell(ix, iy), expected, 1e-13) << multiple << " " << ix << " " << iy;
      }
    }
  }
  // Offset by half a pitch: each cell holds a quarter of four squares, again s^2.
  const PorosityField shifted = porosityField(squares, 0.5 * pitch, 0.5 * pitch, pitch, 9, 9);
  for (int iy = 0; iy < 9; ++iy) {
    for (int ix = 0; ix < 9; ++ix) {
      EXPECT_NEAR(shifted.cell(ix, iy), expected, 1e-13);
    }
  }
}

// A field of known porosity: a square lattice (fraction (s/p)^2 solid) on cells of a
// third of the pitch. Single cells read anything from 0 to 1; every window of 3 x 3
// cells is one whole pitch and reads the lattice's porosity exactly, wherever it sits.
TEST(CoarseGrainedPorosity, AWindowOfOnePitchReadsTheLatticesPorosityEverywhere) {
  const double pitch = 0.009;
  const double side = 0.006;
  const auto squares = squareLattice(12, side, pitch);
  const double expected = 1.0 - side * side / (pitch * pitch);
  const int n = 36;
  const PorosityField fine = porosityField(squares, 0.0, 0.0, pitch / 3.0, n, n);
  double lowest = 1.0, highest = 0.0;
  for (const double v : fine.porosity) lowest = std::min(lowest, v), highest = std::max(highest, v);
  EXPECT_LT(lowest, 1e-9);  // cells inside a square
  EXPECT_GT(highest, 0.5);  // cells in a gap
  const PorosityField coarse = coarseGrainedPorosity(fine, 1, {});
  for (int iy = 1; iy < n - 1; ++iy)
    for (int ix = 1; ix < n - 1; ++ix) EXPECT_NEAR(coarse.cell(ix, iy), expected, 1e-9) << ix << " " << iy;
  // A window of zero half width is the fine field itself.
  const PorosityField same = coarseGrainedPorosity(fine, 0, {});
  for (std::size_t k = 0; k < fine.porosity.size(); ++k)
    EXPECT_NEAR(same.porosity[k], fine.porosity[k], 1e-12);
  EXPECT_THROW(coarseGrainedPorosity(fine, -1, {}), std::invalid_argument);
  EXPECT_THROW(coarseGrainedPorosity(fine, 1, std::vector<bool>(3, false)), std::invalid_argument);
}

// The plate is masked: cells it covers count neither as solid nor as room, so a bed of
// uniform porosity reads uniform up to the plate and across it, where without the mask
// the plate reads as solid grains.
TEST(CoarseGrainedPorosity, MaskedCellsOfThePlateTakeNoPartInAnyWindow) {
  PorosityField field;
  field.nx = 20;
  field.ny = 20;
  field.cellSize = 0.01;
  const double cellArea = field.cellSize * field.cellSize;
  field.solidArea.assign(400, 0.4 * cellArea);
  field.porosity.assign(400, 0.6);
  const ConvexPolygon plate = rectangle({0.05, 0.08}, {0.15, 0.1});  // 10 x 2 cells
  const std::vector<bool> masked = cellsCoveredBy(field, {plate});
  std::size_t count = 0;
  for (int iy = 0; iy < 20; ++iy)
    for (int ix = 0; ix < 20; ++ix) {
      const bool inside = ix >= 5 && ix < 15 && iy >= 8 && iy < 10;
      EXPECT_EQ(masked[field.index(ix, iy)], inside) << ix << " " << iy;
      count += masked[field.index(ix, iy)] ? 1 : 0;
      if (inside) field.solidArea[field.index(ix, iy)] = cellArea;  // the plate, were it counted
    }
  EXPECT_EQ(count, 20u);
  const PorosityField with = coarseGrainedPorosity(field, 2, masked);
  for (const double v : with.porosity) EXPECT_NEAR(v, 0.6, 1e-12);
  const PorosityField without = coarseGrainedPorosity(field, 2, {});
  EXPECT_LT(without.cell(10, 7), 0.55);  // next to the plate, its "solid" leaks in
}

TEST(PorosityField, HalfPitchCellsOffsetByAQuarterPitch) {
  // p = 1 cm, s = 0.6 cm; cells of p/2 starting at p/4. Along each axis a square covers
  // [0.2, 0.8] p (mod p); cells alternate between [0.25, 0.75] p (all 0.5 p of it
  // solid, type A) and [0.75, 1.25] p (0.05 p on each side solid: 0.1 p, type B).
  // Hence n(A,A) = 1 - 0.5^2/0.5^2 = 0, n(A,B) = 1 - 0.5*0.1/0.25 = 0.8,
  // n(B,B) = 1 - 0.1^2/0.25 = 0.96.
  const double pitch = 0.01;
  const auto squares = squareLattice(6, 0.006, pitch);
  const PorosityField f = porosityField(squares, 0.25 * pitch, 0.25 * pitch, 0.5 * pitch, 10, 10);
  for (int iy = 0; iy < 10; ++iy) {
    for (int ix = 0; ix < 10; ++ix) {
      const bool a = ix % 2 == 0;
      const bool b = iy % 2 == 0;
      const double expected = a && b ? 0.0 : (a || b ? 0.8 : 0.96);
      EXPECT_NEAR(f.cell(ix, iy), expected, 1e-12) << ix << " " << iy;
    }
  }
  // The cell centres are where the accessor says.
  EXPECT_NEAR(f.cellCentre(0, 0).x, 0.5 * pitch, 1e-18);
  EXPECT_NEAR(f.cellCentre(3, 1).y, 1.0 * pitch, 1e-18);
}

TEST(PorosityField, RotatedSquareOverFourCellsAddsUpToItsArea) {
  const double h = 0.01;
  const double xMin = 2.31, yMin = -1.77;  // away from the origin on purpose
  const Vec2 corner{xMin + 5 * h, yMin + 5 * h};
  for (const double angle : {0.1, 0.4, kPi / 4.0, 1.3}) {
    const double side = 0.009;  // half diagonal 0.0064 < h: four cells at most
    const ConvexPolygon square = transformed(rectangle({-0.5 * side, -0.5 * side}, {0.5 * side, 0.5 * side}),
                                             angle, corner + Vec2{3e-4, -2e-4});
    const double area = massProperties(square).area;
    const PorosityField f = porosityField({square}, xMin, yMin, h, 10, 10);
    double sum = 0.0;
    for (int iy = 0; iy < 10; ++iy) {
      for (int ix = 0; ix < 10; ++ix) {
        const double piece = f.solid(ix, iy);
        sum += piece;
        const bool straddled = (ix == 4 || ix == 5) && (iy == 4 || iy == 5);
        if (straddled) {
          EXPECT_GT(piece, 0.0);
          const Vec2 lo{xMin + ix * h, yMin + iy * h};
          EXPECT_NEAR(piece, referenceArea(square, lo, lo + Vec2{h, h}), 1e-12 * area);
          EXPECT_DOUBLE_EQ(f.cell(ix, iy), 1.0 - piece / (h * h));
        } else {
          EXPECT_EQ(piece, 0.0);
          EXPECT_EQ(f.cell(ix, iy), 1.0);
        }
      }
    }
    EXPECT_NEAR(sum, area, 1e-14 * area) << angle;
  }
}

TEST(PorosityField, RandomGrainsPiecesMatchReferenceAndAddUp) {
  GrainShapeSettings settings;
  const double h = 0.012;
  std::vector<ConvexPolygon> grains;
  double totalArea = 0.0;
  for (std::uint64_t tag = 0; tag < 40; ++tag) {
    const ConvexPolygon local = randomGrain(settings, 7, tag);
    const double x = 0.01 + 0.011 * static_cast<double>(tag % 8);
    const double y = 0.01 + 0.013 * static_cast<double>(tag / 8);
    grains.push_back(transformed(local, 0.37 * static_cast<double>(tag), {x, y}));
    totalArea += massProperties(grains.back()).area;
  }
  const PorosityField f = porosityField(grains, 0.0, 0.0, h, 10, 10);  // covers [0, 0.12]^2
  double sum = 0.0;
  for (int iy = 0; iy < 10; ++iy) {
    for (int ix = 0; ix < 10; ++ix) {
      sum += f.solid(ix, iy);
      const Vec2 lo{ix * h, iy * h};
      double reference = 0.0;
      for (const ConvexPolygon& g : grains) {
        reference += referenceArea(g, lo, lo + Vec2{h, h});
      }
      EXPECT_NEAR(f.solid(ix, iy), reference, 1e-12 * h * h);
    }
  }
  EXPECT_NEAR(sum, totalArea, 1e-13 * totalArea);
}

TEST(PorosityField, EmptyOutsideAndPartlyOutside) {
  const PorosityField empty = porosityField({}, 0.0, 0.0, 0.1, 3, 4);
  EXPECT_EQ(empty.nx, 3);
  EXPECT_EQ(empty.ny, 4);
  ASSERT_EQ(empty.porosity.size(), 12u);
  for (const double n : empty.porosity) EXPECT_EQ(n, 1.0);

  // One square far outside, one half outside the left edge of the grid [0, 0.3] x [0, 0.4].
  const ConvexPolygon outside = rectangle({5.0, 5.0}, {5.05, 5.05});
  const ConvexPolygon half = rectangle({-0.05, 0.02}, {0.05, 0.08});
  const PorosityField f = porosityField({outside, half}, 0.0, 0.0, 0.1, 3, 4);
  EXPECT_NEAR(f.cell(0, 0), 1.0 - 0.05 * 0.06 / 0.01, 1e-14);
  for (int iy = 0; iy < 4; ++iy) {
    for (int ix = 0; ix < 3; ++ix) {
      if (ix != 0 || iy != 0) {
        EXPECT_EQ(f.cell(ix, iy), 1.0);
      }
    }
  }
  // Row-major with rows along y.
  EXPECT_EQ(f.index(2, 3), 11u);
}

TEST(PorosityField, OverlappingGrainsAreSummedAndMayGoNegative) {
  // Two identical squares, each 3/4 of the cell: solid area 1.5 cells, n = -0.5 (raw).
  const ConvexPolygon a = rectangle({0.0, 0.0}, {1.0, 0.75});
  const PorosityField f = porosityField({a, a}, 0.0, 0.0, 1.0, 1, 1);
  EXPECT_NEAR(f.cell(0, 0), -0.5, 1e-15);
  EXPECT_NEAR(f.solid(0, 0), 1.5, 1e-15);
}

TEST(PorosityField, RejectsBadGrids) {
  EXPECT_THROW(porosityField({}, 0.0, 0.0, 0.0, 1, 1), std::invalid_argument);
  EXPECT_THROW(porosityField({}, 0.0, 0.0, -1.0, 1, 1), std::invalid_argument);
  EXPECT_THROW(porosityField({}, 0.0, 0.0, std::nan(""), 1, 1), std::invalid_argument);
  EXPECT_THROW(porosityField({}, 0.0, 0.0, 1.0, -1, 1), std::invalid_argument);
  EXPECT_NO_THROW(porosityField({}, 0.0, 0.0, 1.0, 0, 0));
}

TEST(ClippedArea, EdgeOnCellEdgeAndDisjoint) {
  const ConvexPolygon unit = rectangle({0.0, 0.0}, {1.0, 1.0});
  EXPECT_DOUBLE_EQ(clippedArea(unit, {0.0, 0.0}, {1.0, 1.0}), 1.0);  // coincident edges
  EXPECT_DOUBLE_EQ(clippedArea(unit, {-1.0, -1.0}, {2.0, 2.0}), 1.0);
  EXPECT_DOUBLE_EQ(clippedArea(unit, {0.5, 0.25}, {3.0, 3.0}), 0.375);
  EXPECT_EQ(clippedArea(unit, {1.0, 0.0}, {2.0, 1.0}), 0.0);  // touching only
  EXPECT_EQ(clippedArea(unit, {3.0, 3.0}, {4.0, 4.0}), 0.0);
  EXPECT_EQ(clippedArea(unit, {0.5, 0.5}, {0.5, 0.8}), 0.0);  // empty rectangle
  // Triangle (0,0), (2,0), (0,2): it covers all of [0,1]^2 (x + y <= 2 there); inside
  // [0.5,2]^2 it leaves the triangle (0.5,0.5), (1.5,0.5), (0.5,1.5) of area 1/2.
  const ConvexPolygon triangle{{{0.0, 0.0}, {2.0, 0.0}, {0.0, 2.0}}};
  EXPECT_DOUBLE_EQ(clippedArea(triangle, {0.0, 0.0}, {1.0, 1.0}), 1.0);
  EXPECT_DOUBLE_EQ(clippedArea(triangle, {0.5, 0.5}, {2.0, 2.0}), 0.5 * 1.0 * 1.0);
}

// --- Gaussian fit --------------------------------------------------------------------

std::vector<Vec2> symmetrised(const std::vector<Vec2>& vectors) {
  std::vector<Vec2> out;
  for (const Vec2 v : vectors) {
    out.push_back(v);
    out.push_back(-v);
  }
  return out;
}

Vec2 rotated(Vec2 v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

TEST(GaussianFit, VectorsAlongYGiveNinetyDegreesAndHugeElongation) {
  const GaussianFit exact = fitGaussian(symmetrised({{0.0, 1.0}, {0.0, 2.0}, {0.0, 3.5}}));
  EXPECT_EQ(exact.count, 6u);
  EXPECT_DOUBLE_EQ(exact.orientationDeg, 90.0);
  EXPECT_TRUE(std::isinf(exact.elongation));
  EXPECT_EQ(exact.lambdaMin, 0.0);
  EXPECT_NEAR(exact.mean.x, 0.0, 1e-15);
  EXPECT_NEAR(exact.mean.y, 0.0, 1e-15);
  const double lambda = (1.0 + 4.0 + 12.25) / 3.0;
  EXPECT_NEAR(exact.lambdaMax, lambda, 1e-14);
  EXPECT_NEAR(exact.majorAxisLength, 2.0 * std::sqrt(5.991 * lambda), 1e-13);

  // Nearly along y, slightly tilted both ways: still 90 degrees, e >> 1.
  const GaussianFit nearly = fitGaussian(symmetrised({{1e-3, 1.0}, {-1e-3, 2.0}, {0.0, 3.0}}));
  EXPECT_NEAR(nearly.orientationDeg, 90.0, 0.1);
  EXPECT_GT(nearly.elongation, 100.0);
}

TEST(GaussianFit, OneContactAtAnyAngleHasNoMinorAxis) {
  // +F and -F of a single contact lie on one line: lambdaMin is exactly 0, not the
  // lambdaMin ~ eps lambdaMax of a rounded eigenvalue difference (an elongation of about 1e8).
  for (int i = 0; i < 90; ++i) {
    const double angle = 0.0173 + i * kPi / 90.0;
    const GaussianFit fit = fitGaussian(symmetrised({{3.7 * std::cos(angle), 3.7 * std::sin(angle)}}));
    EXPECT_EQ(fit.lambdaMin, 0.0) << angle;
    EXPECT_TRUE(std::isinf(fit.elongation)) << angle << ": " << fit.elongation;
  }
}

TEST(GaussianFit, KnownEllipseAtAnyOrientation) {
  // (+-a, 0) and (0, +-b) give C = diag(a^2, b^2) / 2: e = a/b, major axis along x.
  const double a = 3.0, b = 1.0;
  for (const double deg : {0.0, 30.0, 45.0, 90.0, 120.0, 179.0}) {
    const double t = deg * kPi / 180.0;
    const GaussianFit fit = fitGaussian(symmetrised({rotated({a, 0.0}, t), rotated({0.0, b}, t)}));
    EXPECT_NEAR(fit.orientationDeg, deg, 1e-10) << deg;
    EXPECT_NEAR(fit.elongation, a / b, 1e-12) << deg;
    EXPECT_NEAR(fit.lambdaMax, 0.5 * a * a, 1e-13);
    EXPECT_NEAR(fit.lambdaMin, 0.5 * b * b, 1e-13);
    EXPECT_NEAR(fit.majorAxisLength, 2.0 * std::sqrt(5.991 * 0.5 * a * a), 1e-12);
    EXPECT_NEAR(fit.minorAxisLength, 2.0 * std::sqrt(5.991 * 0.5 * b * b), 1e-12);
    EXPECT_GE(fit.orientationDeg, 0.0);
    EXPECT_LT(fit.orientationDeg, 180.0);
  }
  // -30 degrees is the same axis as 150.
  const double t = -30.0 * kPi / 180.0;
  EXPECT_NEAR(fitGaussian(symmetrised({rotated({a, 0.0}, t), rotated({0.0, b}, t)})).orientationDeg, 150.0,
              1e-10);
}

TEST(GaussianFit, IsotropicAndEmpty) {
  std::vector<Vec2> star;
  for (int k = 0; k < 8; ++k) star.push_back(rotated({2.0, 0.0}, k * kPi / 8.0));
  const GaussianFit iso = fitGaussian(symmetrised(star));
  EXPECT_NEAR(iso.elongation, 1.0, 1e-12);
  EXPECT_NEAR(iso.lambdaMax, 2.0, 1e-13);

  const GaussianFit none = fitGaussian({});
  EXPECT_EQ(none.count, 0u);
  EXPECT_EQ(none.majorAxisLength, 0.0);
}

// --- Box statistics ------------------------------------------------------------------

GrainSample grainAt(std::uint32_t tag, Vec2 centre, double half = 0.01) {
  return {tag, rectangle(centre - Vec2{half, half}, centre + Vec2{half, half}), centre};
}

ContactSample contact(std::uint32_t a, std::uint32_t b, Vec2 point, Vec2 normal = {0.0, 1.0},
                      double force = 1.0) {
  return {a, b, point, normal, force};
}

TEST(BoxStatistics, CoordinationNumberCountsAllContactsOfGrainsInTheBox) {
  const Box box{0.0, 0.0, 0.1, 0.1};
  // Grains 1-4 have their centroids in the box, 5 is outside, 100 is a wall (not a grain).
  const std::vector<GrainSample> grains{grainAt(1, {0.02, 0.02}), grainAt(2, {0.05, 0.02}),
                                        grainAt(3, {0.05, 0.05}), grainAt(4, {0.09, 0.09}),
                                        grainAt(5, {0.15, 0.05})};
  const std::vector<ContactSample> contacts{contact(1, 2, {0.035, 0.02}), contact(1, 3, {0.035, 0.035}),
                                            contact(1, 100, {0.02, 0.0}), contact(2, 3, {0.05, 0.035}),
                                            contact(3, 5, {0.1, 0.05}),   contact(4, 5, {0.12, 0.07})};
  // Counts: 1 -> 3 (one with the wall), 2 -> 2, 3 -> 3 (one with grain 5 outside),
  // 4 -> 1 (a rattler, excluded). Z = (3 + 2 + 3) / 3.
  const BoxStatistics s = boxStatistics(box, grains, contacts);
  EXPECT_EQ(s.grainsInBox, 4u);
  EXPECT_EQ(s.grainsCounted, 3u);
  EXPECT_EQ(s.contactsOfCounted, 8u);
  EXPECT_DOUBLE_EQ(s.coordinationNumber, 8.0 / 3.0);

  // No grain with two contacts: Z = 0.
  const BoxStatistics lonely = boxStatistics(box, grains, {contact(4, 5, {0.12, 0.07})});
  EXPECT_EQ(lonely.grainsCounted, 0u);
  EXPECT_EQ(lonely.coordinationNumber, 0.0);
}

TEST(BoxStatistics, ForceVectorsFromContactPointsInTheHalfOpenBox) {
  const Box box{0.0, 0.0, 0.1, 0.1};
  const Vec2 n{0.6, 0.8};
  const std::vector<ContactSample> contacts{
      contact(1, 2, {0.05, 0.05}, n, 2.0),           // inside
      contact(1, 3, {0.0, 0.0}, n, 1.0),             // on the lower-left edges: inside
      contact(2, 3, {0.1, 0.05}, n, 5.0),            // on the right edge: outside
      contact(2, 4, {0.05, 0.1}, n, 5.0),            // on the top edge: outside
      contact(7, 8, {0.05, 0.05}, {0.0, 1.0}, 3.0),  // inside, bodies not in the box at all
      contact(7, 9, {-0.01, 0.05}, n, 9.0)};         // outside
  const BoxStatistics s = boxStatistics(box, {}, contacts);
  EXPECT_EQ(s.contactsInBox, 3u);
  ASSERT_EQ(s.forceVectors.size(), 6u);
  EXPECT_DOUBLE_EQ(s.forceVectors[0].x, 1.2);
  EXPECT_DOUBLE_EQ(s.forceVectors[0].y, 1.6);
  EXPECT_DOUBLE_EQ(s.forceVectors[1].x, -1.2);
  EXPECT_DOUBLE_EQ(s.forceVectors[1].y, -1.6);
  EXPECT_DOUBLE_EQ(s.forceVectors[4].y, 3.0);
  EXPECT_DOUBLE_EQ(s.forceVectors[5].y, -3.0);
  EXPECT_EQ(s.fit.count, 6u);
  EXPECT_NEAR(s.fit.mean.x, 0.0, 1e-15);
  EXPECT_NEAR(s.fit.mean.y, 0.0, 1e-15);
  // The grain list is empty: porosity 1, Z 0.
  EXPECT_EQ(s.porosity, 1.0);
  EXPECT_EQ(s.coordinationNumber, 0.0);
}

TEST(BoxStatistics, PorosityOfTheBoxFromExactAreas) {
  // A 0.2 x 0.1 box; a square of side 0.02 inside, one half inside the right edge, one
  // with its centroid outside but a quarter inside the corner.
  const Box box{0.0, 0.0, 0.2, 0.1};
  const std::vector<GrainSample> grains{grainAt(1, {0.05, 0.05}), grainAt(2, {0.2, 0.05}),
                                        grainAt(3, {0.2, 0.1})};
  const BoxStatistics s = boxStatistics(box, grains, {});
  const double solid = 4e-4 + 2e-4 + 1e-4;
  EXPECT_NEAR(s.solidArea, solid, 1e-14 * solid);  // corners rounded on input
  EXPECT_NEAR(s.porosity, 1.0 - solid / 0.02, 1e-14);
  EXPECT_EQ(s.grainsInBox, 1u);  // 2 and 3 sit on the excluded right / top edges

  EXPECT_THROW(boxStatistics(Box{0.0, 0.0, 0.0, 1.0}, grains, {}), std::invalid_argument);
  EXPECT_THROW(boxStatistics(Box{0.0, 1.0, 1.0, 0.5}, grains, {}), std::invalid_argument);
}

TEST(BoxStatistics, WorldOverloadsUseDynamicGrainsAndAllContacts) {
  WorldSettings settings;
  settings.gravity = {0.0, 0.0};
  World world(settings);
  const std::uint32_t wall = world.addWall(rectangle({-0.1, -0.02}, {0.2, 0.0}));
  const ConvexPolygon square = rectangle({-0.005, -0.005}, {0.005, 0.005});
  // Two grains pressed slightly into the wall and into each other.
  const std::uint32_t g1 = world.addGrain(square, {0.02, 0.0049}, 0.0, 1000.0);
  const std::uint32_t g2 = world.addGrain(square, {0.0299, 0.0049}, 0.0, 1000.0);
  const std::uint32_t g3 = world.addGrain(square, {0.06, 0.03}, 0.0, 1000.0);  // free
  world.step();
  ASSERT_GE(world.contacts().size(), 3u);

  std::vector<GrainSample> grains;
  for (const std::uint32_t tag : {g1, g2, g3}) {
    grains.push_back({tag, world.worldShape(tag), world.body(tag).position});
  }
  std::vector<ContactSample> contacts;
  for (const ContactRecord& r : world.contacts()) {
    contacts.push_back({r.tagA, r.tagB, r.point, r.normal, r.normalForce});
  }
  const Box box{0.0, -0.01, 0.1, 0.05};
  const BoxStatistics fromWorld = boxStatistics(box, world);
  const BoxStatistics fromData = boxStatistics(box, grains, contacts);
  EXPECT_EQ(fromWorld.grainsInBox, 3u);
  EXPECT_EQ(fromWorld.grainsCounted, 2u);  // g1, g2: each with the wall and the other
  EXPECT_DOUBLE_EQ(fromWorld.coordinationNumber, 2.0);
  EXPECT_EQ(fromWorld.porosity, fromData.porosity);  // the wall's area is not counted
  EXPECT_EQ(fromWorld.coordinationNumber, fromData.coordinationNumber);
  EXPECT_EQ(fromWorld.forceVectors.size(), fromData.forceVectors.size());
  EXPECT_EQ(fromWorld.fit.orientationDeg, fromData.fit.orientationDeg);
  (void)wall;

  std::vector<ConvexPolygon> shapes;
  for (const GrainSample& g : grains) shapes.push_back(g.worldShape);
  const PorosityField a = porosityField(world, -0.1, -0.02, 0.01, 30, 7);
  const PorosityField b = porosityField(shapes, -0.1, -0.02, 0.01, 30, 7);
  EXPECT_EQ(a.porosity, b.porosity);
  // The wall fills row 0 and 1 entirely but is not a grain: those cells stay mostly empty.
  EXPECT_EQ(a.cell(0, 0), 1.0);
}

ContactSample loaded(std::uint32_t a, std::uint32_t b, Vec2 point, double normalForce,
                     double tangentialForce) {
  return {a, b, point, {0.0, 1.0}, normalForce, tangentialForce};
}

TEST(BoxStatistics, EffectiveFrictionAtTheCoulombLimitIsOne) {
  // Every contact sliding: |F_T| = mu F_N, whatever the sign of F_T and the size of F_N.
  const Box box{0.0, 0.0, 0.1, 0.1};
  const double mu = 0.5;
  const std::vector<ContactSample> sliding{loaded(1, 2, {0.02, 0.02}, 2.0, 1.0),
                                           loaded(1, 3, {0.05, 0.05}, 8.0, -4.0),
                                           loaded(2, 3, {0.07, 0.03}, 0.25, 0.125)};
  const BoxStatistics s = boxStatistics(box, {}, sliding, mu);
  EXPECT_EQ(s.loadedContacts, 3u);
  EXPECT_DOUBLE_EQ(s.medianFrictionRatio, mu);
  EXPECT_DOUBLE_EQ(s.effectiveFriction, 1.0);
  // No tangential force at all: friction not mobilised, mu_eff = 0.
  const BoxStatistics stuck = boxStatistics(box, {}, {loaded(1, 2, {0.02, 0.02}, 2.0, 0.0)}, mu);
  EXPECT_EQ(stuck.effectiveFriction, 0.0);
}

TEST(BoxStatistics, EffectiveFrictionIsTheMedianOverLoadedContactsInTheBox) {
  const Box box{0.0, 0.0, 0.1, 0.1};
  const double mu = 0.4;
  // Ratios |F_T| / F_N inside: 0.1, 0.4, 0.2 (median 0.2); a contact with F_N = 0 (just
  // touching, its ratio undefined) and one outside the box are left out.
  std::vector<ContactSample> contacts{
      loaded(1, 2, {0.01, 0.01}, 10.0, 1.0), loaded(1, 3, {0.02, 0.02}, 1.0, -0.4),
      loaded(2, 3, {0.03, 0.03}, 5.0, 1.0), loaded(2, 4, {0.04, 0.04}, 0.0, 0.3),
      loaded(5, 6, {0.2, 0.05}, 1.0, 0.4)};
  BoxStatistics s = boxStatistics(box, {}, contacts, mu);
  EXPECT_EQ(s.contactsInBox, 4u);
  EXPECT_EQ(s.loadedContacts, 3u);
  EXPECT_DOUBLE_EQ(s.medianFrictionRatio, 0.2);
  EXPECT_DOUBLE_EQ(s.effectiveFriction, 0.2 / mu);
  // A fourth loaded contact (ratio 0.3): an even count takes the mean of 0.2 and 0.3.
  contacts.push_back(loaded(3, 4, {0.05, 0.05}, 2.0, 0.6));
  s = boxStatistics(box, {}, contacts, mu);
  EXPECT_EQ(s.loadedContacts, 4u);
  EXPECT_DOUBLE_EQ(s.medianFrictionRatio, 0.25);
  EXPECT_DOUBLE_EQ(s.effectiveFriction, 0.25 / mu);

  // Undefined: no loaded contact in the box, or no friction coefficient to scale by.
  EXPECT_TRUE(std::isnan(boxStatistics(box, {}, {contacts[3], contacts[4]}, mu).effectiveFriction));
  EXPECT_TRUE(std::isnan(boxStatistics(box, {}, contacts, 0.0).effectiveFriction));
  EXPECT_TRUE(std::isnan(boxStatistics(box, {}, contacts).effectiveFriction));
  EXPECT_DOUBLE_EQ(boxStatistics(box, {}, contacts).medianFrictionRatio, 0.25);
}

TEST(BoxStatistics, DownflowIsTheSumOfTheDownwardSpeedsOfTheBoxsGrains) {
  const Box box{0.0, 0.0, 0.1, 0.1};
  std::vector<GrainSample> grains{grainAt(1, {0.02, 0.02}), grainAt(2, {0.05, 0.05}),
                                  grainAt(3, {0.08, 0.08}), grainAt(4, {0.15, 0.05}),
                                  grainAt(5, {0.03, 0.07})};
  grains[0].velocity = {0.1, -0.25};  // down at 0.25 m/s (the horizontal part does not count)
  grains[1].velocity = {0.0, -0.5};   // down at 0.5 m/s
  grains[2].velocity = {0.0, 0.3};    // up
  grains[3].velocity = {0.0, -2.0};   // down, but its centre is outside the box
  grains[4].velocity = {-0.2, 0.0};   // level
  const BoxStatistics s = boxStatistics(box, grains, {});
  EXPECT_EQ(s.grainsMovingDown, 2u);
  // N_down * mean |v_y| = 2 * 0.375 m/s.
  EXPECT_DOUBLE_EQ(s.downflow, 0.75);
  EXPECT_EQ(boxStatistics(Box{0.2, 0.0, 0.3, 0.1}, grains, {}).downflow, 0.0);  // an empty box
}

TEST(BoxStatistics, SlidingGrainsOfAWorldGiveEffectiveFrictionOne) {
  // Two squares resting on a wall and sent sliding at 1 m/s: Cundall-Strack saturates at
  // once (k_t v dt >> mu F_N), so each contact sits at |F_T| = mu F_N. They start 1 nm
  // into the wall, about where Y A / l carries their weight (m g = 0.98 N; Y 1e-11 m^2 /
  // 0.01 m = 1 N), so that they stay on it rather than being thrown off.
  WorldSettings settings;
  settings.contact.tangential.friction = 0.3;
  World world(settings);
  world.addWall(rectangle({-1.0, -0.02}, {1.0, 0.0}));
  const ConvexPolygon square = rectangle({-0.005, -0.005}, {0.005, 0.005});
  world.addGrain(square, {0.02, 0.005 - 1e-9}, 0.0, 1000.0, {1.0, 0.0});
  world.addGrain(square, {0.06, 0.005 - 1e-9}, 0.0, 1000.0, {1.0, 0.0});
  const Box box{-1.0, -0.01, 1.0, 0.01};
  std::size_t measured = 0;
  for (int step = 0; step < 400; ++step) {
    world.step();
    const BoxStatistics s = boxStatistics(box, world, 0.3);
    if (s.loadedContacts == 0) continue;  // a bounce: no contact this step
    ++measured;
    EXPECT_NEAR(s.effectiveFriction, 1.0, 1e-9) << "step " << step;
  }
  EXPECT_GT(measured, 300u);
}

TEST(MovingStatistics, CentredWindowCutAtTheEnds) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> values{1.0, 3.0, 5.0, nan, 7.0};
  const MovingStatistics m = movingMeanStd(values, 1);
  ASSERT_EQ(m.mean.size(), 5u);
  EXPECT_DOUBLE_EQ(m.mean[0], 2.0);  // {1, 3}
  EXPECT_DOUBLE_EQ(m.std[0], 1.0);
  EXPECT_DOUBLE_EQ(m.mean[1], 3.0);  // {1, 3, 5}
  EXPECT_DOUBLE_EQ(m.std[1], std::sqrt(8.0 / 3.0));
  EXPECT_DOUBLE_EQ(m.mean[3], 6.0);  // {5, 7}: the NaN is left out
  EXPECT_DOUBLE_EQ(m.mean[4], 7.0);  // {7}
  EXPECT_EQ(m.std[4], 0.0);
  const MovingStatistics none = movingMeanStd({nan, nan}, 0);
  EXPECT_TRUE(std::isnan(none.mean[0]) && std::isnan(none.std[1]));
  EXPECT_EQ(movingMeanStd(values, 0).mean[2], 5.0);  // no window: the values themselves
}

}  // namespace
}  // namespace polydem
