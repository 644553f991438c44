// A value given at times t_0 < t_1 < ...: a driven body's velocity over a stage.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace polydem {

/// A value given at times t_0 < t_1 < ... (s), linear between them or held from each
/// time to the next ("constant"); before t_0 the first value, after the last the last.
template <class T>
struct PiecewiseTable {
  std::vector<double> times;
  std::vector<T> values;
  bool linear = true;

  T at(double t) const {
    if (values.empty()) return T{};
    if (t <= times.front()) return values.front();
    if (t >= times.back()) return values.back();
    // First time strictly after t; t lies in [times[k-1], times[k]).
    const auto k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
    if (!linear) return values[k - 1];
    const double f = (t - times[k - 1]) / (times[k] - times[k - 1]);
    return values[k - 1] + f * (values[k] - values[k - 1]);
  }
};

}  // namespace polydem
