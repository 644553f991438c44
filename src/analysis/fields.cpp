// Local porosity and sampling-box statistics; definitions in fields.hpp.
#include "analysis/fields.hpp"

#include "world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace polydem {
namespace {

/// Sutherland-Hodgman clipping of a convex polygon by an axis-aligned rectangle, with
/// reusable buffers (one clip per grain and cell: no allocation after the first few).
class RectangleClipper {
 public:
  /// Area of `polygon` inside [lo, hi].
  ///
  /// The clip runs in coordinates relative to lo. Near a cell, a corner's world
  /// coordinate and the cell edge's are within a factor of 2 of each other, so the
  /// subtraction is exact (Sterbenz), while the crossing points computed afterwards are
  /// rounded at the scale of the cell (~1e-18 m) instead of the scale of the world
  /// coordinates (~1e-16 m at 1 m): that is what makes a grain's pieces add up to its
  /// area to ~1e-15 relative. Neighbouring cells still see the same edge: x1 - x0 and
  /// v.x - x1 are both exact there.
  double area(const ConvexPolygon& polygon, Vec2 lo, Vec2 hi) {
    if (!(hi.x > lo.x) || !(hi.y > lo.y) || polygon.vertices.size() < 3) {
      return 0.0;
    }
    a_.clear();
    for (const Vec2 v : polygon.vertices) {
      a_.push_back(v - lo);
    }
    const Vec2 size = hi - lo;
    // Each stage keeps the side where (coordinate - bound) * sign >= 0: a vertex on
    // the boundary counts as inside, so a grain edge lying on a cell edge survives.
    clip(a_, b_, 0, 0.0, +1.0);
    clip(b_, a_, 0, size.x, -1.0);
    clip(a_, b_, 1, 0.0, +1.0);
    clip(b_, a_, 1, size.y, -1.0);
    const std::size_t n = a_.size();
    if (n < 3) {
      return 0.0;
    }
    double twiceArea = 0.0;
    Vec2 previous = a_[n - 1];
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 current = a_[i];
      twiceArea += cross(previous, current);
      previous = current;
    }
    return 0.5 * twiceArea;
  }

 private:
  static double coordinate(Vec2 p, int axis) { return axis == 0 ? p.x : p.y; }

  /// Keeps the part of `in` with sign * (p[axis] - bound) >= 0, written to `out`.
  static void clip(const std::vector<Vec2>& in, std::vector<Vec2>& out, int axis, double bound, double sign) {
    out.clear();
    const std::size_t n = in.size();
    if (n == 0) {
      return;
    }
    Vec2 previous = in[n - 1];
    bool previousInside = sign * (coordinate(previous, axis) - bound) >= 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 current = in[i];
      const bool currentInside = sign * (coordinate(current, axis) - bound) >= 0.0;
      if (currentInside != previousInside) {
        // The edge crosses the line strictly (its ends differ in side), so the two
        // coordinates differ and the division is safe. The crossing is placed exactly
        // on the line, so neighbouring cells see the same boundary coordinate.
        const double t =
            (bound - coordinate(previous, axis)) / (coordinate(current, axis) - coordinate(previous, axis));
        if (axis == 0) {
          out.push_back({bound, previous.y + t * (current.y - previous.y)});
        } else {
          out.push_back({previous.x + t * (current.x - previous.x), bound});
        }
      }
      if (currentInside) {
        out.push_back(current);
      }
      previous = current;
      previousInside = currentInside;
    }
  }

  std::vector<Vec2> a_, b_;
};

/// Cell index range [first, last] along one axis that [lo, hi] may touch, widened by one
/// cell on each side against rounding in the division (the clip decides exactly), and
/// clamped to [0, count - 1]. Returns false when the range misses the grid.
bool cellRange(double lo, double hi, double origin, double cellSize, int count, int& first, int& last) {
  if (count <= 0) {
    return false;
  }
  const double top = static_cast<double>(count - 1);
  const double a = std::floor((lo - origin) / cellSize) - 1.0;
  const double b = std::floor((hi - origin) / cellSize) + 1.0;
  if (!(b >= 0.0) || !(a <= top)) {
    return false;  // also rejects NaN corners
  }
  first = static_cast<int>(std::max(a, 0.0));
  last = static_cast<int>(std::min(b, top));
  return true;
}

std::vector<ConvexPolygon> dynamicGrainShapes(const World& world) {
  std::vector<ConvexPolygon> shapes;
  for (const std::uint32_t tag : world.grainTags()) shapes.push_back(world.worldShape(tag));
  return shapes;
}

}  // namespace

double clippedArea(const ConvexPolygon& polygon, Vec2 lo, Vec2 hi) {
  RectangleClipper clipper;
  return clipper.area(polygon, lo, hi);
}

PorosityField porosityField(const std::vector<ConvexPolygon>& grainsWorld, double xMin, double yMin,
                            double cellSize, int nx, int ny) {
  if (!(cellSize > 0.0) || !std::isfinite(cellSize)) {
    throw std::invalid_argument("porosityField: cell size must be positive and finite");
  }
  if (nx < 0 || ny < 0) {
    throw std::invalid_argument("porosityField: negative cell count");
  }
  if (!std::isfinite(xMin) || !std::isfinite(yMin)) {
    throw std::invalid_argument("porosityField: grid origin must be finite");
  }
  PorosityField field;
  field.nx = nx;
  field.ny = ny;
  field.cellSize = cellSize;
  field.xMin = xMin;
  field.yMin = yMin;
  const std::size_t cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  field.solidArea.assign(cells, 0.0);

  RectangleClipper clipper;
  for (const ConvexPolygon& grain : grainsWorld) {
    if (grain.vertices.size() < 3) {
      continue;
    }
    Vec2 lo = grain.vertices.front();
    Vec2 hi = lo;
    for (const Vec2 v : grain.vertices) {
      lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
      hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
    }
    int ix0 = 0, ix1 = 0, iy0 = 0, iy1 = 0;
    if (!cellRange(lo.x, hi.x, xMin, cellSize, nx, ix0, ix1) ||
        !cellRange(lo.y, hi.y, yMin, cellSize, ny, iy0, iy1)) {
      continue;
    }
    for (int iy = iy0; iy <= iy1; ++iy) {
      // Edges as origin + i h for every cell, so neighbours share them bit for bit.
      const double y0 = yMin + iy * cellSize;
      const double y1 = yMin + (iy + 1) * cellSize;
      for (int ix = ix0; ix <= ix1; ++ix) {
        const double x0 = xMin + ix * cellSize;
        const double x1 = xMin + (ix + 1) * cellSize;
        field.solidArea[field.index(ix, iy)] += clipper.area(grain, {x0, y0}, {x1, y1});
      }
    }
  }

  const double cellArea = cellSize * cellSize;
  field.porosity.resize(cells);
  for (std::size_t i = 0; i < cells; ++i) {
    field.porosity[i] = 1.0 - field.solidArea[i] / cellArea;  // raw: may dip below 0
  }
  return field;
}

PorosityField coarseGrainedPorosity(const PorosityField& fine, int halfCells,
                                    const std::vector<bool>& masked) {
  if (halfCells < 0) throw std::invalid_argument("coarseGrainedPorosity: negative window");
  const std::size_t cells = static_cast<std::size_t>(fine.nx) * static_cast<std::size_t>(fine.ny);
  if (!masked.empty() && masked.size() != cells)
    throw std::invalid_argument("coarseGrainedPorosity: the mask does not match the grid");
  auto isMasked = [&](int ix, int iy) { return !masked.empty() && masked[fine.index(ix, iy)]; };
  // Summed-area tables of the unmasked cells' solid area and count: each window is then
  // four lookups, whatever its size.
  const auto stride = static_cast<std::size_t>(fine.nx) + 1;
  std::vector<double> solidSum(stride * (static_cast<std::size_t>(fine.ny) + 1), 0.0);
  std::vector<double> countSum(solidSum.size(), 0.0);
  for (int iy = 0; iy < fine.ny; ++iy)
    for (int ix = 0; ix < fine.nx; ++ix) {
      const bool open = !isMasked(ix, iy);
      const std::size_t at = (static_cast<std::size_t>(iy) + 1) * stride + static_cast<std::size_t>(ix) + 1;
      solidSum[at] = (open ? fine.solid(ix, iy) : 0.0) + solidSum[at - 1] + solidSum[at - stride] -
                     solidSum[at - stride - 1];
      countSum[at] =
          (open ? 1.0 : 0.0) + countSum[at - 1] + countSum[at - stride] - countSum[at - stride - 1];
    }
  auto windowSum = [&](const std::vector<double>& table, int x0, int y0, int x1, int y1) {
    // cells [x0, x1) x [y0, y1)
    const auto at = [&](int x, int y) {
      return table[static_cast<std::size_t>(y) * stride + static_cast<std::size_t>(x)];
    };
    return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
  };
  PorosityField coarse = fine;
  const double cellArea = fine.cellSize * fine.cellSize;
  for (int iy = 0; iy < fine.ny; ++iy)
    for (int ix = 0; ix < fine.nx; ++ix) {
      const int x0 = std::max(0, ix - halfCells), x1 = std::min(fine.nx, ix + halfCells + 1);
      const int y0 = std::max(0, iy - halfCells), y1 = std::min(fine.ny, iy + halfCells + 1);
      const double count = windowSum(countSum, x0, y0, x1, y1);
      const double solid = windowSum(solidSum, x0, y0, x1, y1);
      const std::size_t k = fine.index(ix, iy);
      coarse.solidArea[k] = solid;
      coarse.porosity[k] =
          count > 0.5 ? 1.0 - solid / (count * cellArea) : std::numeric_limits<double>::quiet_NaN();
    }
  return coarse;
}

std::vector<bool> cellsCoveredBy(const PorosityField& field, const std::vector<ConvexPolygon>& bodies) {
  std::vector<bool> covered(static_cast<std::size_t>(field.nx) * static_cast<std::size_t>(field.ny), false);
  for (const ConvexPolygon& body : bodies)
    for (int iy = 0; iy < field.ny; ++iy)
      for (int ix = 0; ix < field.nx; ++ix) {
        const Vec2 lo{field.xMin + ix * field.cellSize, field.yMin + iy * field.cellSize};
        const Vec2 hi{lo.x + field.cellSize, lo.y + field.cellSize};
        if (clippedArea(body, lo, hi) > 0.0) covered[field.index(ix, iy)] = true;
      }
  return covered;
}

PorosityField porosityField(const World& world, double xMin, double yMin, double cellSize, int nx, int ny) {
  return porosityField(dynamicGrainShapes(world), xMin, yMin, cellSize, nx, ny);
}

GaussianFit fitGaussian(const std::vector<Vec2>& vectors) {
  GaussianFit fit;
  fit.count = vectors.size();
  if (vectors.empty()) {
    return fit;
  }
  const double n = static_cast<double>(vectors.size());
  Vec2 sum;
  for (const Vec2 v : vectors) {
    sum += v;
  }
  fit.mean = sum * (1.0 / n);
  double sxx = 0.0, sxy = 0.0, syy = 0.0;
  for (const Vec2 v : vectors) {
    const Vec2 d = v - fit.mean;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
  }
  fit.covXX = sxx / n;
  fit.covXY = sxy / n;
  fit.covYY = syy / n;

  // Eigenvalues of the symmetric 2x2 matrix: half trace +- the radius of Mohr's circle.
  const double halfTrace = 0.5 * (fit.covXX + fit.covYY);
  const double radius = std::hypot(0.5 * (fit.covXX - fit.covYY), fit.covXY);
  fit.lambdaMax = halfTrace + radius;
  fit.lambdaMin = std::max(halfTrace - radius, 0.0);  // >= 0 but for rounding
  // halfTrace - radius cancels: for vectors along one line (one contact, +F and -F) it
  // leaves about eps * lambdaMax instead of 0, an elongation of about 1e8. Below a few
  // eps of lambdaMax the difference carries no information.
  if (fit.lambdaMin <= 16.0 * std::numeric_limits<double>::epsilon() * fit.lambdaMax) {
    fit.lambdaMin = 0.0;
  }

  double phi = 0.5 * std::atan2(2.0 * fit.covXY, fit.covXX - fit.covYY) * 180.0 / std::numbers::pi;
  if (phi < 0.0) {
    phi += 180.0;
  }
  if (phi >= 180.0) {
    phi -= 180.0;
  }
  fit.orientationDeg = phi + 0.0;  // no -0

  if (fit.lambdaMin > 0.0) {
    fit.elongation = std::sqrt(fit.lambdaMax / fit.lambdaMin);
  } else {
    fit.elongation = fit.lambdaMax > 0.0 ? std::numeric_limits<double>::infinity() : 1.0;
  }
  constexpr double kChiSquare2Dof95 = 5.991;
  fit.majorAxisLength = 2.0 * std::sqrt(kChiSquare2Dof95 * fit.lambdaMax);
  fit.minorAxisLength = 2.0 * std::sqrt(kChiSquare2Dof95 * fit.lambdaMin);
  return fit;
}

BoxStatistics boxStatistics(const Box& box, const std::vector<GrainSample>& grains,
                            const std::vector<ContactSample>& contacts, double frictionCoefficient) {
  if (!(box.xMax > box.xMin) || !(box.yMax > box.yMin)) {
    throw std::invalid_argument("boxStatistics: empty box (need xMax > xMin and yMax > yMin)");
  }
  BoxStatistics stats;
  stats.box = box;

  // Grains by centroid, and the porosity from the clipped areas of all grains.
  std::unordered_map<std::uint32_t, std::size_t> contactCount;
  RectangleClipper clipper;
  for (const GrainSample& grain : grains) {
    if (box.contains(grain.centroid)) {
      contactCount.emplace(grain.tag, 0);
      if (grain.velocity.y < 0.0) {
        ++stats.grainsMovingDown;
        stats.downflow -= grain.velocity.y;
      }
    }
    stats.solidArea += clipper.area(grain.worldShape, {box.xMin, box.yMin}, {box.xMax, box.yMax});
  }
  stats.grainsInBox = contactCount.size();
  stats.porosity = 1.0 - stats.solidArea / box.area();

  std::vector<double> frictionRatios;  // |F_T| / F_N of the loaded contacts in the box
  for (const ContactSample& contact : contacts) {
    // Every contact of a selected grain counts, wherever its partner is.
    if (auto it = contactCount.find(contact.tagA); it != contactCount.end()) {
      ++it->second;
    }
    if (contact.tagB != contact.tagA) {
      if (auto it = contactCount.find(contact.tagB); it != contactCount.end()) {
        ++it->second;
      }
    }
    if (box.contains(contact.point)) {
      ++stats.contactsInBox;
      const Vec2 force = contact.normalForce * contact.normal;
      stats.forceVectors.push_back(force);
      stats.forceVectors.push_back(-force);  // n and -n are the same contact
      if (contact.normalForce > 0.0)
        frictionRatios.push_back(std::abs(contact.tangentialForce) / contact.normalForce);
    }
  }
  stats.loadedContacts = frictionRatios.size();
  if (!frictionRatios.empty()) {
    const std::size_t half = frictionRatios.size() / 2;
    std::nth_element(frictionRatios.begin(), frictionRatios.begin() + static_cast<std::ptrdiff_t>(half),
                     frictionRatios.end());
    double median = frictionRatios[half];
    if (frictionRatios.size() % 2 == 0)  // the largest of the lower half is the other middle value
      median = 0.5 * (median + *std::max_element(frictionRatios.begin(),
                                                 frictionRatios.begin() + static_cast<std::ptrdiff_t>(half)));
    stats.medianFrictionRatio = median;
    if (frictionCoefficient > 0.0) stats.effectiveFriction = median / frictionCoefficient;
  }
  for (const auto& [tag, count] : contactCount) {
    if (count >= 2) {
      ++stats.grainsCounted;
      stats.contactsOfCounted += count;
    }
  }
  if (stats.grainsCounted > 0) {
    stats.coordinationNumber =
        static_cast<double>(stats.contactsOfCounted) / static_cast<double>(stats.grainsCounted);
  }
  stats.fit = fitGaussian(stats.forceVectors);
  return stats;
}

BoxStatistics boxStatistics(const Box& box, const World& world, double frictionCoefficient) {
  std::vector<GrainSample> grains;
  for (const std::uint32_t tag : world.grainTags()) {
    const BodyState body = world.body(tag);
    grains.push_back({tag, world.worldShape(tag), body.position, body.velocity});
  }
  std::vector<ContactSample> contacts;
  for (const ContactRecord& record : world.contacts()) {
    contacts.push_back(
        {record.tagA, record.tagB, record.point, record.normal, record.normalForce, record.tangentialForce});
  }
  return boxStatistics(box, grains, contacts, frictionCoefficient);
}

MovingStatistics movingMeanStd(const std::vector<double>& values, std::size_t halfWindow) {
  MovingStatistics out;
  const std::size_t n = values.size();
  out.mean.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.std.assign(n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i >= halfWindow ? i - halfWindow : 0;
    const std::size_t hi = std::min(n - 1, i + halfWindow);
    double sum = 0.0;
    std::size_t count = 0;
    for (std::size_t k = lo; k <= hi; ++k)
      if (std::isfinite(values[k])) sum += values[k], ++count;
    if (count == 0) continue;
    const double mean = sum / static_cast<double>(count);
    double squares = 0.0;
    for (std::size_t k = lo; k <= hi; ++k)
      if (std::isfinite(values[k])) squares += (values[k] - mean) * (values[k] - mean);
    out.mean[i] = mean;
    out.std[i] = std::sqrt(squares / static_cast<double>(count));
  }
  return out;
}

}  // namespace polydem
