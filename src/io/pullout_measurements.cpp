#include "io/pullout_measurements.hpp"

#include "analysis/cone_angle.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace polydem {

std::vector<std::pair<std::string, Box>> PulloutMeasurements::boxes(Vec2 lo, Vec2 hi) const {
  const double s = config_.plate.width / 0.4;
  const double side = 0.1 * s;
  const double centreX = 0.5 * (lo.x + hi.x);
  const double middle = 0.5 * config_.box.width;
  return {
      {"1", {hi.x, hi.y, hi.x + side, hi.y + side}},
      {"2", {hi.x - side, hi.y, hi.x, hi.y + side}},
      {"3", {hi.x, lo.y - side, hi.x + side, lo.y}},
      {"c", {centreX - side, hi.y, centreX + side, hi.y + side}},
      {"b", {middle - side, 0.0, middle + side, side}},
  };
}

void PulloutMeasurements::measure(const World& world, std::uint32_t plateTag, PulloutRecord& record) {
  const ConeAngleResult cone = computeConeAngle(world, plateTag, ConeAngleSettings{});
  record.alphaDeg = cone.valid ? cone.alphaDeg : std::numeric_limits<double>::quiet_NaN();

  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi{-lo.x, -lo.y};
  for (const Vec2& v : world.worldShape(plateTag).vertices) {
    lo = {std::min(lo.x, v.x), std::min(lo.y, v.y)};
    hi = {std::max(hi.x, v.x), std::max(hi.y, v.y)};
  }
  for (const auto& [name, box] : boxes(lo, hi)) {
    const BoxStatistics b = boxStatistics(box, world);
    char row[400];
    std::snprintf(row, sizeof(row), "%.9g,%.9g,%s,%zu,%zu,%.6g,%.6g,%zu,%.6g,%.6g,%.6g,%.6g,%.6g", record.time,
                  record.dh, name.c_str(), b.grainsInBox, b.grainsCounted, b.coordinationNumber, b.porosity,
                  b.contactsInBox, b.fit.mean.x, b.fit.mean.y, b.fit.orientationDeg,
                  std::isfinite(b.fit.elongation) ? b.fit.elongation : -1.0, b.fit.majorAxisLength);
    rows_.emplace_back(row);
  }
}

std::vector<std::string> PulloutMeasurements::takeBoxRows() {
  std::vector<std::string> rows;
  rows.swap(rows_);
  return rows;
}

}  // namespace polydem
