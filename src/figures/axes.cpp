// Axes and ticks (axes.hpp): tick values chosen on a 1-2-5 ladder for about one tick per
// given spacing, labelled with as many decimals as the step needs, and the marker dots drawn
// as one clipped Cairo path.
#include "figures/axes.hpp"

#include "figures/surface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace polydem::figures_detail {
namespace {

// Ticks: 1-2-5 steps, about `target` of them over [lo, hi].

double niceStep(double range, int target) {
  const double raw = range / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double fraction = raw / magnitude;
  double nice = 10.0;
  if (fraction <= 1.0) {
    nice = 1.0;
  } else if (fraction <= 2.0) {
    nice = 2.0;
  } else if (fraction <= 2.5) {
    nice = 2.5;
  } else if (fraction <= 5.0) {
    nice = 5.0;
  }
  return nice * magnitude;
}

std::vector<double> ticks(double lo, double hi, int target) {
  std::vector<double> out;
  if (!(hi > lo)) {
    out.push_back(lo);
    return out;
  }
  const double step = niceStep(hi - lo, target);
  const double first = std::ceil(lo / step - 1e-9) * step;
  for (int i = 0; i < 1000; ++i) {
    double t = first + i * step;
    if (t > hi + 1e-9 * step) {
      break;
    }
    if (std::abs(t) < 1e-12 * step) {
      t = 0.0;  // no "-0" and no 1e-17 at zero
    }
    out.push_back(t);
  }
  return out;
}

/// Tick label: as many decimals as the step needs, exponent form for very large/small.
std::string tickLabel(double value, double step) {
  std::array<char, 64> buffer{};
  const double magnitude = std::max(std::abs(value), step);
  if (magnitude >= 1e5 || (magnitude < 1e-3 && magnitude > 0.0)) {
    std::snprintf(buffer.data(), buffer.size(), "%.2g", value);
  } else {
    const int decimals =
        std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)) +
                       (std::abs(step / std::pow(10.0, std::floor(std::log10(step))) - 2.5) < 1e-9 ? 1 : 0),
                   0, 6);
    std::snprintf(buffer.data(), buffer.size(), "%.*f", decimals, value);
  }
  // A minus sign, not a hyphen: as wide as a digit, as typesetting has it.
  const std::string label = buffer.data();
  return label.starts_with('-') ? "\u2212" + label.substr(1) : label;
}

/// "10^{k}", with a minus sign for k < 0.
std::string decadeLabel(int k) {
  return "10^{" + (k < 0 ? "\u2212" + std::to_string(-k) : std::to_string(k)) + "}";
}

}  // namespace

AxisTicks axisTicks(double lo, double hi, double lengthPt, double spacingPt) {
  AxisTicks t;
  const int target = std::max(2, static_cast<int>(lengthPt / spacingPt));
  t.values = ticks(lo, hi, target);
  t.step = t.values.size() > 1 ? t.values[1] - t.values[0] : niceStep(std::max(hi - lo, 1e-12), target);
  for (const double v : t.values) {
    t.labels.push_back(tickLabel(v, t.step));
  }
  return t;
}

AxisTicks decadeTicks(double lo, double hi, double lengthPt, double spacingPt) {
  AxisTicks t;
  const int first = static_cast<int>(std::lround(lo));
  const int last = static_cast<int>(std::lround(hi));
  const int target = std::max(2, static_cast<int>(lengthPt / spacingPt));
  const int step = std::max(1, (last - first + target - 1) / target);
  t.step = step;
  for (int k = first; k <= last; k += step) {
    t.values.push_back(k);
    t.labels.push_back(decadeLabel(k));
  }
  return t;
}

AxisTicks fixedStepTicks(double lo, double hi, double step) {
  AxisTicks t;
  t.step = step;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) {
    t.values.push_back(k * step == 0.0 ? 0.0 : k * step);
    t.labels.push_back(tickLabel(t.values.back(), step));
  }
  return t;
}

void drawMarkers(cairo_t* cr, const std::vector<Vec2>& points, double radius, Rgb colour, double alpha,
                 double left, double top, double right, double bottom) {
  cairo_save(cr);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_clip(cr);
  setColour(cr, colour, alpha);
  for (const Vec2& p : points) {
    cairo_new_sub_path(cr);
    cairo_arc(cr, p.x, p.y, radius, 0.0, 2.0 * std::numbers::pi);
  }
  cairo_fill(cr);
  cairo_restore(cr);
}

}  // namespace polydem::figures_detail
