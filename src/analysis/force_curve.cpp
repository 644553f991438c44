#include "analysis/force_curve.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <span>
#include <sstream>
#include <utility>

namespace polydem {
namespace {

constexpr std::size_t kMinWindowSamples = 5;
constexpr std::size_t kMinDistinctDh = 3;
/// The residuals' lag-1 autocorrelation is clamped to this before it raises the errors:
/// beyond it the factor (4.4 here) would rest on a few samples of a nearly constant
/// residual, and the smoother has absorbed such slow noise into the curve anyway.
constexpr double kMaxNoiseCorrelation = 0.9;
/// Rounding level of the noise estimate, relative to max |F|.
constexpr double kNoiseFloorRelative = 1e-9;
/// Bound on the AR(1) coefficient in the bandwidth rule: at 0.97 the bandwidth is
/// already about 12 n^(1/3) (the rule's alpha grows as 1/(1 - rho)^2 without bound).
constexpr double kMaxScoreAutocorrelation = 0.97;

std::string formatValue(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

void requireFinite(const std::vector<double>& values, const char* name) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) + "] is not a finite number");
}

void requireCurve(const std::vector<double>& x, const std::vector<double>& y, const char* xName,
                  const char* yName) {
  if (x.empty()) throw std::invalid_argument(std::string("empty input: no ") + xName + " values");
  if (x.size() != y.size())
    throw std::invalid_argument(std::string(xName) + " has " + std::to_string(x.size()) + " values but " +
                                yName + " has " + std::to_string(y.size()));
  requireFinite(x, xName);
  requireFinite(y, yName);
}

// ------------------------------------------------------------------------------------
// Local quadratic fit

/// One window's fit evaluated at its sample, with the norms of the linear weights that
/// map the samples to the smoothed value and to F''.
struct LocalFit {
  double value = 0.0;
  double slope = 0.0;
  double curvature = 0.0;
  double valueWeightNorm = 0.0;      ///< |l0|: standard error of value = sigma * |l0|
  double slopeWeightNorm = 0.0;      ///< |l1|, in 1/m
  double curvatureWeightNorm = 0.0;  ///< |l2|, in 1/m^2
  double ownWeight = 0.0;            ///< l0_i, the weight of the sample itself (hat diagonal)
  bool widened = false;
};

double tricube(double u) {
  const double a = 1.0 - std::abs(u) * u * u;
  return a > 0.0 ? a * a * a : 0.0;
}

/// Weighted quadratic through the samples within r of c, or false when they are too
/// few or too close to collinear in dh.
bool fitWindow(const std::vector<double>& x, const std::vector<double>& y, std::size_t i, double c, double r,
               LocalFit& fit) {
  const auto lo = static_cast<std::size_t>(std::lower_bound(x.begin(), x.end(), c - r) - x.begin());
  const auto hi = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), c + r) - x.begin());
  std::size_t samples = 0, distinct = 0;
  double previous = 0.0;
  double s[5] = {0, 0, 0, 0, 0}, t[3] = {0, 0, 0};
  for (std::size_t j = lo; j < hi; ++j) {
    const double u = (x[j] - c) / r;
    const double w = tricube(u);
    if (w <= 0.0) continue;
    if (samples == 0 || x[j] != previous) ++distinct;
    previous = x[j];
    ++samples;
    double power = w;
    for (int k = 0; k < 5; ++k) {
      s[k] += power;
      if (k < 3) t[k] += power * y[j];
      power *= u;
    }
  }
  if (samples < kMinWindowSamples || distinct < kMinDistinctDh) return false;
  // Inverse of the symmetric normal matrix [[s0 s1 s2] [s1 s2 s3] [s2 s3 s4]] by cofactors.
  const double m00 = s[2] * s[4] - s[3] * s[3];
  const double m01 = s[2] * s[3] - s[1] * s[4];
  const double m02 = s[1] * s[3] - s[2] * s[2];
  const double m11 = s[0] * s[4] - s[2] * s[2];
  const double m12 = s[1] * s[2] - s[0] * s[3];
  const double m22 = s[0] * s[2] - s[1] * s[1];
  const double det = s[0] * m00 + s[1] * m01 + s[2] * m02;
  if (!(det > 1e-10 * s[0] * s[2] * s[4])) return false;
  const double a[3][3] = {{m00 / det, m01 / det, m02 / det},
                          {m01 / det, m11 / det, m12 / det},
                          {m02 / det, m12 / det, m22 / det}};
  double coef[3];
  for (int k = 0; k < 3; ++k) coef[k] = a[k][0] * t[0] + a[k][1] * t[1] + a[k][2] * t[2];
  const double tau = (x[i] - c) / r;
  fit.value = coef[0] + coef[1] * tau + coef[2] * tau * tau;
  fit.slope = (coef[1] + 2.0 * coef[2] * tau) / r;
  fit.curvature = 2.0 * coef[2] / (r * r);
  // Row vectors mapping the basis (1, u, u^2) of one sample to value and to c2.
  const double valueRow[3] = {a[0][0] + tau * a[1][0] + tau * tau * a[2][0],
                              a[0][1] + tau * a[1][1] + tau * tau * a[2][1],
                              a[0][2] + tau * a[1][2] + tau * tau * a[2][2]};
  const double slopeRow[3] = {a[1][0] + 2.0 * tau * a[2][0], a[1][1] + 2.0 * tau * a[2][1],
                              a[1][2] + 2.0 * tau * a[2][2]};
  double valueNorm2 = 0.0, slopeNorm2 = 0.0, curvatureNorm2 = 0.0;
  fit.ownWeight = 0.0;
  for (std::size_t j = lo; j < hi; ++j) {
    const double u = (x[j] - c) / r;
    const double w = tricube(u);
    if (w <= 0.0) continue;
    const double l0 = w * (valueRow[0] + valueRow[1] * u + valueRow[2] * u * u);
    const double l1 = w * (slopeRow[0] + slopeRow[1] * u + slopeRow[2] * u * u);
    const double l2 = w * (a[2][0] + a[2][1] * u + a[2][2] * u * u);
    valueNorm2 += l0 * l0;
    slopeNorm2 += l1 * l1;
    curvatureNorm2 += l2 * l2;
    if (j == i) fit.ownWeight = l0;
  }
  fit.valueWeightNorm = std::sqrt(valueNorm2);
  fit.slopeWeightNorm = std::sqrt(slopeNorm2) / r;
  fit.curvatureWeightNorm = 2.0 / (r * r) * std::sqrt(curvatureNorm2);
  return true;
}

double median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  double m = *middle;
  if (values.size() % 2 == 0) m = 0.5 * (m + *std::max_element(values.begin(), middle));
  return m;
}

void checkSettings(const PhaseSettings& s) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("PhaseSettings: ") + what);
  };
  require(std::isfinite(s.window), "window must be a finite number (m; <= 0 for windowFraction)");
  require(s.windowGrowth >= 0.0 && std::isfinite(s.windowGrowth), "windowGrowth must be finite and >= 0");
  if (s.windowGrowth > 0.0) {
    require(s.window > 0.0, "a growing window (windowGrowth > 0) needs its smallest width, window > 0");
    require(std::isfinite(s.maxWindow) && s.maxWindow >= s.window, "maxWindow must be finite and >= window");
  }
  if (s.window <= 0.0)
    require(s.windowFraction > 0.0 && s.windowFraction < 1.0, "windowFraction must be in (0, 1)");
  require(s.linearTolerance >= 0.0 && s.linearTolerance < 1.0, "linearTolerance must be in [0, 1)");
  require(s.noiseSigmas >= 0.0 && std::isfinite(s.noiseSigmas), "noiseSigmas must be finite and >= 0");
  require(s.convexSpanWindows >= 0.0 && std::isfinite(s.convexSpanWindows),
          "convexSpanWindows must be finite and >= 0");
  require(s.linearSpanWindows >= 0.0 && std::isfinite(s.linearSpanWindows),
          "linearSpanWindows must be finite and >= 0");
}

}  // namespace

// --------------------------------------------------------------------------------------
// Linear fit

LinearFit fitLine(const std::vector<double>& x, const std::vector<double>& y, double xLo, double xHi) {
  requireCurve(x, y, "x", "y");
  if (!(xLo <= xHi))
    throw std::invalid_argument("fit range [" + formatValue(xLo) + ", " + formatValue(xHi) + "] is empty");
  LinearFit fit;
  // The samples in range, in the order given (the order of acquisition, which is what
  // the autocorrelation of the residuals refers to).
  std::vector<std::size_t> in;
  double sumX = 0.0, sumY = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] < xLo || x[i] > xHi) continue;
    in.push_back(i);
    sumX += x[i];
    sumY += y[i];
  }
  fit.points = in.size();
  if (fit.points < 2) return fit;
  const double n = static_cast<double>(fit.points);
  const double meanX = sumX / n, meanY = sumY / n;
  double sxx = 0.0, sxy = 0.0;  // centred sums: no cancellation for x far from 0
  for (std::size_t i : in) {
    sxx += (x[i] - meanX) * (x[i] - meanX);
    sxy += (x[i] - meanX) * (y[i] - meanY);
  }
  if (!(sxx > 0.0)) return fit;  // all x equal: no line
  fit.slope = sxy / sxx;
  fit.intercept = meanY - fit.slope * meanX;
  if (fit.points < 3) return fit;
  std::vector<double> residual(in.size()), centredX(in.size());
  double ssr = 0.0;
  for (std::size_t t = 0; t < in.size(); ++t) {
    centredX[t] = x[in[t]] - meanX;
    residual[t] = y[in[t]] - (fit.slope * x[in[t]] + fit.intercept);
    ssr += residual[t] * residual[t];
  }
  const double variance = ssr / (n - 2.0);
  fit.residualStd = std::sqrt(variance);
  fit.olsSlopeError = std::sqrt(variance / sxx);
  fit.olsInterceptError = std::sqrt(variance * (1.0 / n + meanX * meanX / sxx));

  double lag1 = 0.0;
  for (std::size_t t = 1; t < residual.size(); ++t) lag1 += residual[t] * residual[t - 1];
  fit.residualLag1Autocorrelation = ssr > 0.0 ? lag1 / ssr : 0.0;
  const double rhoResidual = std::clamp(fit.residualLag1Autocorrelation, 0.0, 1.0);
  fit.effectiveSamples = n * (1.0 - rhoResidual) / (1.0 + rhoResidual);

  // Andrews' AR(1) plug-in bandwidth from the slope's score v_t = (x_t - mean x) u_t
  // (the intercept's score gets weight 0, as in Andrews 1991, eq. 6.4).
  double vv = 0.0, vLag = 0.0;
  for (std::size_t t = 1; t < residual.size(); ++t) {
    const double v = centredX[t] * residual[t], previous = centredX[t - 1] * residual[t - 1];
    vv += previous * previous;
    vLag += v * previous;
  }
  const double rho =
      std::clamp(vv > 0.0 ? vLag / vv : 0.0, -kMaxScoreAutocorrelation, kMaxScoreAutocorrelation);
  const double alpha = 4.0 * rho * rho / ((1.0 - rho) * (1.0 - rho) * (1.0 + rho) * (1.0 + rho));
  fit.hacBandwidth = std::min(1.1447 * std::cbrt(alpha * n), n);

  // Newey-West: Var(theta) = (Z'Z)^-1 S (Z'Z)^-1 with Z = [1, x - mean x], so that
  // Z'Z = diag(n, Sxx), and S = sum_l w_l sum_t g_t g_{t-l}' (+ transpose for l > 0),
  // g_t = u_t (1, x_t - mean x), Bartlett weights w_l = 1 - l / bandwidth.
  double s00 = 0.0, s01 = 0.0, s11 = 0.0;
  for (std::size_t lag = 0; lag < residual.size() && static_cast<double>(lag) < fit.hacBandwidth; ++lag) {
    const double weight = 1.0 - static_cast<double>(lag) / fit.hacBandwidth;
    double c00 = 0.0, c01 = 0.0, c10 = 0.0, c11 = 0.0;
    for (std::size_t t = lag; t < residual.size(); ++t) {
      const double uu = residual[t] * residual[t - lag];
      c00 += uu;
      c01 += uu * centredX[t - lag];
      c10 += uu * centredX[t];
      c11 += uu * centredX[t] * centredX[t - lag];
    }
    const double both = lag == 0 ? 1.0 : 2.0;  // Gamma_l + Gamma_l'
    s00 += weight * both * c00;
    s01 += weight * (lag == 0 ? c01 : c01 + c10);
    s11 += weight * both * c11;
    fit.hacLags = lag;
  }
  // n / (n - 2): the degrees of freedom the fit took, as in s^2 (with no lags and
  // homoskedastic noise the estimate is then the OLS one on average).
  const double dof = n / (n - 2.0);
  const double varMean = dof * s00 / (n * n);  // of the fitted value at mean x
  const double varSlope = dof * s11 / (sxx * sxx);
  const double covMeanSlope = dof * s01 / (n * sxx);
  fit.slopeError = std::sqrt(std::max(varSlope, 0.0));
  fit.interceptError =
      std::sqrt(std::max(varMean + meanX * meanX * varSlope - 2.0 * meanX * covMeanSlope, 0.0));
  fit.valid = true;
  return fit;
}

std::string fitErrorMethod(const LinearFit& fit) {
  if (!fit.valid) return "none";
  char text[96];
  std::snprintf(text, sizeof(text), "newey-west bartlett, andrews ar(1) bandwidth %.3g (%zu lags)",
                fit.hacBandwidth, fit.hacLags);
  return text;
}

DhRange paperLinearFitRange(double plateWidth) {
  if (!(plateWidth > 0.0) || !std::isfinite(plateWidth))
    throw std::invalid_argument("plate width must be a positive number (m), not " + formatValue(plateWidth));
  const double scale = plateWidth / kPaperPlateWidth;
  return {kPaperFitLo * scale, kPaperFitHi * scale};
}

// --------------------------------------------------------------------------------------
// Phases

PhaseAnalysis analysePhases(const std::vector<double>& dh, const std::vector<double>& force,
                            const PhaseSettings& settings) {
  requireCurve(dh, force, "dh", "force");
  for (std::size_t i = 1; i < dh.size(); ++i)
    if (dh[i] < dh[i - 1])
      throw std::invalid_argument("dh must be non-decreasing, but dh[" + std::to_string(i) +
                                  "] = " + formatValue(dh[i]) + " < dh[" + std::to_string(i - 1) +
                                  "] = " + formatValue(dh[i - 1]));
  checkSettings(settings);

  PhaseAnalysis result;
  const std::size_t n = dh.size();
  const auto rawPeak = static_cast<std::size_t>(std::max_element(force.begin(), force.end()) - force.begin());
  result.peakForce = force[rawPeak];
  result.peakDh = dh[rawPeak];

  const double range = dh.back() - dh.front();
  const double window = settings.window > 0.0 ? settings.window : settings.windowFraction * range;
  const bool growing = settings.windowGrowth > 0.0;
  // Full width of the window at displacement x (header comment, "Window of a pullout").
  auto windowAt = [&](double x) {
    return growing ? std::clamp(settings.windowGrowth * (x - dh.front()), window, settings.maxWindow)
                   : window;
  };
  result.window = window;
  result.windowGrowth = settings.windowGrowth;
  result.maxWindow = windowAt(dh.back());
  std::size_t distinct = 1;
  for (std::size_t i = 1; i < n; ++i) distinct += dh[i] != dh[i - 1] ? 1 : 0;
  if (n < kMinWindowSamples || distinct < kMinDistinctDh) {
    result.note = "too short: " + std::to_string(n) + " samples at " + std::to_string(distinct) +
                  " distinct dh; the local quadratic fit needs at least 5 samples at 3 distinct dh";
    return result;
  }
  if (!(window < range)) {
    result.note = "the window (" + formatValue(window) + " m) is not narrower than the dh range (" +
                  formatValue(range) + " m)";
    return result;
  }

  // Smoothing: one local quadratic per sample, the window moved inside the data at the ends.
  std::vector<double> valueWeightNorm(n), slopeWeightNorm(n), curvatureWeightNorm(n);
  result.smoothed.resize(n);
  result.slope.resize(n);
  result.curvature.resize(n);
  result.curvatureError.resize(n);
  double trace = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double halfWindow = 0.5 * windowAt(dh[i]);
    const double centre = std::clamp(dh[i], dh.front() + halfWindow, dh.back() - halfWindow);
    double radius = halfWindow;
    LocalFit fit;
    // Once the radius exceeds the range every sample is in (at least 5 at 3 distinct
    // dh); only dh values clustered within rounding of each other fail beyond that.
    bool fitted = fitWindow(dh, force, i, centre, radius, fit);
    while (!fitted && radius < 4.0 * range) {
      radius *= 1.25;
      fitted = fitWindow(dh, force, i, centre, radius, fit);
    }
    if (!fitted) {
      result.smoothed.clear();
      result.slope.clear();
      result.curvature.clear();
      result.curvatureError.clear();
      result.note =
          "the dh values are too close together for a quadratic fit around dh = " + formatValue(dh[i]);
      return result;
    }
    if (radius > halfWindow) ++result.widenedWindows;
    result.smoothed[i] = fit.value;
    result.slope[i] = fit.slope;
    result.curvature[i] = fit.curvature;
    valueWeightNorm[i] = fit.valueWeightNorm;
    slopeWeightNorm[i] = fit.slopeWeightNorm;
    curvatureWeightNorm[i] = fit.curvatureWeightNorm;
    trace += fit.ownWeight;
  }

  // Noise of one sample from the residuals (robust), corrected for the smoother's trace,
  // and the factor by which their correlation raises the errors of weighted sums.
  std::vector<double> residuals(n);
  double forceScale = 0.0, lagged = 0.0, squared = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = force[i] - result.smoothed[i];
    residuals[i] = std::abs(u);
    forceScale = std::max(forceScale, std::abs(force[i]));
    squared += u * u;
    if (i > 0) lagged += u * (force[i - 1] - result.smoothed[i - 1]);
  }
  double sigma = 1.4826 * median(residuals);
  if (trace < static_cast<double>(n))
    sigma *= std::sqrt(static_cast<double>(n) / (static_cast<double>(n) - trace));
  sigma = std::max(sigma, kNoiseFloorRelative * forceScale);
  result.noiseStd = sigma;
  result.noiseLag1Autocorrelation = squared > 0.0 ? lagged / squared : 0.0;
  const double rho = std::clamp(result.noiseLag1Autocorrelation, 0.0, kMaxNoiseCorrelation);
  result.noiseCorrelationFactor = std::sqrt((1.0 + rho) / (1.0 - rho));
  const double sigmaOfSums = sigma * result.noiseCorrelationFactor;
  for (std::size_t i = 0; i < n; ++i) result.curvatureError[i] = sigmaOfSums * curvatureWeightNorm[i];

  // Peak of the smoothed curve: interior and standing out of the noise on both sides.
  const std::vector<double>& smooth = result.smoothed;
  const auto peak = static_cast<std::size_t>(std::max_element(smooth.begin(), smooth.end()) - smooth.begin());
  result.smoothedPeakForce = smooth[peak];
  result.smoothedPeakDh = dh[peak];
  const double peakError = settings.noiseSigmas * sigmaOfSums * valueWeightNorm[peak];
  const double rise =
      smooth[peak] -
      *std::min_element(smooth.begin(), smooth.begin() + static_cast<std::ptrdiff_t>(peak) + 1);
  const double fall =
      smooth[peak] - *std::min_element(smooth.begin() + static_cast<std::ptrdiff_t>(peak), smooth.end());
  if (peak == 0 || peak + 1 == n || !(rise > peakError) || !(fall > peakError)) {
    result.note =
        "no peak: the smoothed force " +
        std::string(peak == 0       ? "is largest at the first sample"
                    : peak + 1 == n ? "is largest at the last sample"
                                    : "does not rise and fall by more than its noise around its maximum");
    return result;
  }
  result.peakFound = true;

  // 1 -> 2: the first significant, persistent turn of F'' from negative to positive.
  const std::vector<double>& curv = result.curvature;
  const std::vector<double>& curvError = result.curvatureError;
  std::size_t concave = peak;
  while (concave < n && !(curv[concave] < 0.0)) ++concave;
  if (concave == n) {
    result.note = "no concave stretch (F'' < 0) at or after the peak";
    return result;
  }
  std::size_t first12 = n;  // first sample of the accepted convex stretch
  double convexSpan = settings.convexSpanWindows * window;
  for (std::size_t i = concave + 1; i < n; ++i) {
    if (!(curv[i - 1] <= 0.0 && curv[i] > 0.0)) continue;
    const double crossing = dh[i - 1] + (dh[i] - dh[i - 1]) * (-curv[i - 1]) / (curv[i] - curv[i - 1]);
    convexSpan = settings.convexSpanWindows * windowAt(crossing);
    std::size_t end = i;
    bool significant = false;
    while (end < n && curv[end] > 0.0) {
      significant = significant || curv[end] > settings.noiseSigmas * curvError[end];
      ++end;
    }
    // Or the slope's rise over the whole stretch stands out (F' is far less noisy than F'').
    const double slopeRise = result.slope[end - 1] - result.slope[i - 1];
    const double slopeRiseError = sigmaOfSums * std::hypot(slopeWeightNorm[end - 1], slopeWeightNorm[i - 1]);
    significant = significant || slopeRise > settings.noiseSigmas * slopeRiseError;
    if (significant && dh[end - 1] - crossing >= convexSpan) {
      result.dh12 = crossing;
      result.found12 = true;
      first12 = i;
      break;
    }
    i = end;  // the next crossing can only start after this stretch
  }
  if (!result.found12) {
    result.note = "no turn of F'' from negative to positive after the peak that is significant and lasts " +
                  formatValue(convexSpan) + " m";
    return result;
  }

  // 2 -> 3: the first point after dh12 from which |F''| stays within the band for the span.
  double scale = 0.0;
  for (std::size_t i = first12; i < n; ++i) scale = std::max(scale, curv[i]);
  result.curvatureScale = scale;
  auto linearSpanFrom = [&](std::size_t i) { return settings.linearSpanWindows * windowAt(dh[i]); };
  auto excess = [&](std::size_t i) {  // > 0 outside the band
    return std::abs(curv[i]) -
           std::max(settings.linearTolerance * scale, settings.noiseSigmas * curvError[i]);
  };
  // And over the span F' must not rise by more than the tolerated curvature would make it
  // (nor by more than its noise): a weak but steady curvature, lost in the noise of F''
  // pointwise, still shows as a rise of the far less noisy F'.
  auto slopeSettled = [&](std::size_t a, std::size_t b) {
    const double slopeChange = std::abs(result.slope[b] - result.slope[a]);
    const double error = sigmaOfSums * std::hypot(slopeWeightNorm[a], slopeWeightNorm[b]);
    return slopeChange <=
           std::max(settings.linearTolerance * scale * (dh[b] - dh[a]), settings.noiseSigmas * error);
  };
  std::size_t start = n;
  for (std::size_t i = first12; i < n; ++i) {
    if (excess(i) > 0.0) {
      start = n;
      continue;
    }
    if (start == n) start = i;
    while (start < i && dh[i] - dh[start] >= linearSpanFrom(start) && !slopeSettled(start, i)) ++start;
    if (dh[i] - dh[start] >= linearSpanFrom(start) && slopeSettled(start, i)) {
      result.found23 = true;
      break;
    }
  }
  if (!result.found23) {
    result.note = "no stretch of " + formatValue(settings.linearSpanWindows) +
                  " windows after dh12 where |F''| stays below " + formatValue(settings.linearTolerance) +
                  " of the convex curvature and within " + formatValue(settings.noiseSigmas) +
                  " standard errors";
    return result;
  }
  if (start > first12 && excess(start - 1) > 0.0) {
    const double outside = excess(start - 1), inside = excess(start);
    result.dh23 = dh[start - 1] + (dh[start] - dh[start - 1]) * outside / (outside - inside);
  } else {
    result.dh23 = dh[start];
  }
  result.dh23 = std::max(result.dh23, result.dh12);
  return result;
}

PhaseSettings pulloutPhaseSettings(double plateWidth, double windowFraction) {
  PhaseSettings settings;
  if (windowFraction > 0.0) {
    settings.window = 0.0;
    settings.windowFraction = windowFraction;
    return settings;
  }
  settings.window = plateWidth / kPulloutMinWindowDivisor;
  settings.windowGrowth = kPulloutWindowGrowth;
  settings.maxWindow = plateWidth / kPulloutMaxWindowDivisor;
  return settings;
}

ForceCurveReport analyseForceCurve(const std::vector<double>& dh, const std::vector<double>& force,
                                   DhRange fitRange, const PhaseSettings& settings) {
  ForceCurveReport report;
  report.fitRange = fitRange;
  report.phases = analysePhases(dh, force, settings);
  report.fit = fitLine(dh, force, fitRange.lo, fitRange.hi);
  return report;
}

}  // namespace polydem
