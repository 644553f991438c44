#include "world/surface_profile.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace polydem {

int surfaceColumn(double x, double left, double width, int columns) {
  const double column = (x - left) / width * columns;
  if (!(column >= 0.0)) return 0;
  if (column >= columns - 1.0) return columns - 1;
  return static_cast<int>(column);
}

namespace {

SurfaceProfile profileOf(const World& world, double left, double right, double columnWidth, double ceiling,
                         bool insideOnly, const std::vector<std::uint32_t>& excluded) {
  const double width = right - left;
  const int columns = std::max(1, static_cast<int>(width / columnWidth));
  SurfaceProfile profile;
  profile.columnTop.assign(static_cast<std::size_t>(columns), 0.0);
  for (std::uint32_t tag : world.grainTags()) {
    const BodyState b = world.body(tag);
    if (!(b.position.y < ceiling)) continue;
    if (insideOnly && !(b.position.x >= left && b.position.x < right)) continue;
    if (std::find(excluded.begin(), excluded.end(), tag) != excluded.end()) continue;
    double top = -std::numeric_limits<double>::infinity();
    for (const Vec2& v : world.worldShape(tag).vertices) top = std::max(top, v.y);
    double& columnTop =
        profile.columnTop[static_cast<std::size_t>(surfaceColumn(b.position.x, left, width, columns))];
    columnTop = std::max(columnTop, top);
    if (profile.topOfTag.size() <= tag)
      profile.topOfTag.resize(tag + 1, -std::numeric_limits<double>::infinity());
    profile.topOfTag[tag] = top;
  }
  return profile;
}

}  // namespace

SurfaceProfile surfaceProfile(const World& world, double left, double right, double columnWidth,
                              const std::vector<std::uint32_t>& excluded) {
  return profileOf(world, left, right, columnWidth, std::numeric_limits<double>::infinity(), false, excluded);
}

SurfaceProfile surfaceProfileBelow(const World& world, double left, double right, double columnWidth,
                                   double ceiling) {
  return profileOf(world, left, right, columnWidth, ceiling, true, {});
}

}  // namespace polydem
