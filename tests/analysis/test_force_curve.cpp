// The force-curve analysis on curves whose answer is known by construction.
//
// The synthetic pullout curve (SyntheticCurve) has the paper's three phases with exact
// transition points: a concave parabola around the peak up to dh12 = 0.04 m, a convex
// exponential decay onto a straight line that it joins at dh23 = 0.10 m with equal value
// and slope (F'' jumps from 0.135 of its phase-2 maximum to zero there), and the line
// F = -800 N/m * dh + 700 N up to 0.25 m. Tolerances are stated in windows (the full
// width of the smoothing window) and sit above the largest errors measured over 200
// noise seeds (numbers beside each test).
#include "analysis/force_curve.hpp"
#include "geometry/random.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

namespace polydem {
namespace {

struct SyntheticCurve {
  double slope = -800.0;     ///< a of phase 3 (N/m)
  double intercept = 700.0;  ///< b of phase 3 (N)
  double dh12 = 0.04;        ///< m
  double dh23 = 0.10;        ///< m
  double decay = 0.03;       ///< lambda of phase 2 (m)
  double amplitude = 50.0;   ///< C of phase 2 (N)
  double peakDh = 0.02;      ///< m, vertex of the phase-1 parabola
  double bend = 0.0;         ///< k of phase 1 (N/m^2), from continuity of F and F' at dh12
  double peakForce = 0.0;    ///< N

  explicit SyntheticCurve(double joinDh = 0.10, double decayLength = 0.03, double decayAmplitude = 50.0)
      : dh23(joinDh), decay(decayLength), amplitude(decayAmplitude) {
    const double slopeAt12 = slope + excess1(dh12);
    const double valueAt12 = slope * dh12 + intercept + excess(dh12);
    bend = -slopeAt12 / (2.0 * (dh12 - peakDh));
    peakForce = valueAt12 + bend * (dh12 - peakDh) * (dh12 - peakDh);
  }
  /// Phase 2 minus the line: C (e^{-(x - x23)/lambda} - 1 + (x - x23)/lambda), zero with
  /// zero slope at x23, curvature C/lambda^2 e^{-(x - x23)/lambda} > 0.
  double excess(double x) const {
    const double u = (x - dh23) / decay;
    return amplitude * (std::exp(-u) - 1.0 + u);
  }
  double excess1(double x) const { return amplitude / decay * (1.0 - std::exp(-(x - dh23) / decay)); }
  double force(double x) const {
    if (x < dh12) return peakForce - bend * (x - peakDh) * (x - peakDh);
    if (x < dh23) return slope * x + intercept + excess(x);
    return slope * x + intercept;
  }
  double curvature(double x) const {
    if (x < dh12) return -2.0 * bend;
    if (x < dh23) return amplitude / (decay * decay) * std::exp(-(x - dh23) / decay);
    return 0.0;
  }
};

constexpr double kLength = 0.25;  // m, dh range of the synthetic curves
constexpr std::size_t kSamples = 1000;

std::vector<double> evenDh(std::size_t n = kSamples) {
  std::vector<double> dh(n);
  for (std::size_t i = 0; i < n; ++i) dh[i] = kLength * static_cast<double>(i) / static_cast<double>(n - 1);
  return dh;
}

/// Increments drawn uniformly from [0.2, 1.8] times the mean spacing: neighbouring
/// spacings differ by up to a factor of 9.
std::vector<double> jitteredDh(std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<double> steps(kSamples - 1);
  double total = 0.0;
  for (double& s : steps) total += (s = rng.uniform(0.2, 1.8));
  std::vector<double> dh(kSamples, 0.0);
  for (std::size_t i = 1; i < kSamples; ++i) dh[i] = dh[i - 1] + steps[i - 1] * kLength / total;
  dh.back() = kLength;
  return dh;
}

/// Standard normal by Box-Muller from the deterministic SplitMix64 stream.
double gaussian(SplitMix64& rng) {
  const double u1 = 1.0 - rng.uniform();  // (0, 1]
  const double u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::vector<double> sample(const SyntheticCurve& curve, const std::vector<double>& dh, double noise,
                           std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<double> force(dh.size());
  for (std::size_t i = 0; i < dh.size(); ++i) force[i] = curve.force(dh[i]) + noise * gaussian(rng);
  return force;
}

// --------------------------------------------------------------------------------------
// The construction itself

TEST(SyntheticCurve, IsContinuousWithTheIntendedPhases) {
  const SyntheticCurve c;
  const double h = 1e-7;
  for (double x : {c.dh12, c.dh23}) {
    EXPECT_NEAR(c.force(x - h), c.force(x + h), 2.0 * h * 2e4) << x;  // |F'| < 2e4 N/m
    const double left = (c.force(x - h) - c.force(x - 2 * h)) / h;
    const double right = (c.force(x + 2 * h) - c.force(x + h)) / h;
    EXPECT_NEAR(left, right, 1e-3 * std::abs(left) + 1.0) << x;
  }
  EXPECT_LT(c.curvature(0.01), 0.0);
  EXPECT_GT(c.curvature(0.05), 0.0);
  EXPECT_EQ(c.curvature(0.2), 0.0);
  // The jump at dh23 is a clear fraction of the phase-2 curvature.
  EXPECT_NEAR(c.curvature(c.dh23 - 1e-12) / c.curvature(c.dh12), std::exp(-2.0), 1e-9);
  EXPECT_GT(c.peakForce, c.force(0.0));
}

// --------------------------------------------------------------------------------------
// Phases

TEST(AnalysePhases, NoiseFreeCurveGivesTheConstructedTransitions) {
  const SyntheticCurve c;
  const std::vector<double> dh = evenDh();
  const PhaseAnalysis r = analysePhases(dh, sample(c, dh, 0.0, 0));
  ASSERT_TRUE(r.peakFound) << r.note;
  ASSERT_TRUE(r.found12) << r.note;
  ASSERT_TRUE(r.found23) << r.note;
  EXPECT_TRUE(r.note.empty());
  EXPECT_DOUBLE_EQ(r.window, 0.05 * kLength);
  const double spacing = kLength / static_cast<double>(kSamples - 1);
  EXPECT_NEAR(r.peakDh, c.peakDh, spacing);
  EXPECT_NEAR(r.peakForce, c.peakForce, c.bend * spacing * spacing);
  EXPECT_NEAR(r.smoothedPeakDh, c.peakDh, spacing);
  EXPECT_NEAR(r.smoothedPeakForce, c.peakForce, c.bend * spacing * spacing);
  // Measured: dh12 +0.00048 m (0.04 window), dh23 +0.00101 m (0.08 window).
  EXPECT_NEAR(r.dh12, c.dh12, 0.1 * r.window);
  EXPECT_NEAR(r.dh23, c.dh23, 0.15 * r.window);
  // A local quadratic reproduces a quadratic and a line exactly, away from the joints.
  for (std::size_t i = 0; i < dh.size(); ++i) {
    const double x = dh[i];
    const bool nearJoint = std::abs(x - c.dh12) < 0.6 * r.window || std::abs(x - c.dh23) < 0.6 * r.window;
    if (nearJoint || (x > c.dh12 && x < c.dh23)) continue;
    EXPECT_NEAR(r.smoothed[i], c.force(x), 1e-8) << x;
    EXPECT_NEAR(r.curvature[i], c.curvature(x), 1e-6 * c.bend) << x;
    if (x > c.dh23) {
      EXPECT_NEAR(r.slope[i], c.slope, 1e-6) << x;
    }
  }
  EXPECT_LT(r.noiseStd, 1e-5);
  EXPECT_EQ(r.widenedWindows, 0u);
  EXPECT_EQ(r.smoothed.size(), dh.size());
  EXPECT_EQ(r.curvatureError.size(), dh.size());
}

/// Largest |error| of dh12 and dh23 over `seeds` noise seeds.
struct SeedErrors {
  double dh12 = 0.0, dh23 = 0.0, window = 0.0, noiseRatio = 0.0;  // noiseRatio: worst |sigma_est/sigma - 1|
  int missed = 0;
};

SeedErrors errorsOverSeeds(double noise, const PhaseSettings& settings, int seeds, bool jittered) {
  const SyntheticCurve c;
  SeedErrors e;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto s = static_cast<std::uint64_t>(seed);
    const std::vector<double> dh = jittered ? jitteredDh(1000 + s) : evenDh();
    const PhaseAnalysis r = analysePhases(dh, sample(c, dh, noise, s), settings);
    e.window = r.window;
    if (!r.found12 || !r.found23) {
      ++e.missed;
      continue;
    }
    e.dh12 = std::max(e.dh12, std::abs(r.dh12 - c.dh12));
    e.dh23 = std::max(e.dh23, std::abs(r.dh23 - c.dh23));
    e.noiseRatio = std::max(e.noiseRatio, std::abs(r.noiseStd / noise - 1.0));
  }
  return e;
}

TEST(AnalysePhases, SmallNoiseWithTheDefaultWindow) {
  // sigma = 0.2 N (2e-4 of the peak). Measured over 200 seeds: |dh12 error| <= 0.0006 m
  // (0.05 window), |dh23 error| <= 0.0024 m (0.19 window).
  const SeedErrors e = errorsOverSeeds(0.2, {}, 50, false);
  EXPECT_EQ(e.missed, 0);
  EXPECT_LT(e.dh12, 0.1 * e.window);
  EXPECT_LT(e.dh23, 0.3 * e.window);
  EXPECT_LT(e.noiseRatio, 0.15);
}

TEST(AnalysePhases, OnePercentNoiseWithAWideWindow) {
  // sigma = 10 N (1 % of the peak) needs a window of 20 % of the range (0.05 m). Measured
  // over 200 seeds: |dh12 error| <= 0.0035 m (0.07 window), |dh23 error| <= 0.012 m
  // (0.24 window).
  PhaseSettings settings;
  settings.window = 0.05;
  const SeedErrors e = errorsOverSeeds(10.0, settings, 50, false);
  EXPECT_EQ(e.missed, 0);
  EXPECT_LT(e.dh12, 0.1 * settings.window);
  EXPECT_LT(e.dh23, 0.35 * settings.window);
  EXPECT_LT(e.noiseRatio, 0.15);
}

TEST(AnalysePhases, UnevenSpacing) {
  const SyntheticCurve c;
  // Noise-free on jittered dh: the same accuracy as on even dh.
  const std::vector<double> dh = jitteredDh(7);
  const PhaseAnalysis r = analysePhases(dh, sample(c, dh, 0.0, 0));
  ASSERT_TRUE(r.found12 && r.found23) << r.note;
  EXPECT_NEAR(r.dh12, c.dh12, 0.1 * r.window);
  EXPECT_NEAR(r.dh23, c.dh23, 0.15 * r.window);
  // Noisy on jittered dh. Measured over 200 seeds: 0.0007 m (0.06 window) and 0.0025 m
  // (0.20 window).
  const SeedErrors e = errorsOverSeeds(0.2, {}, 50, true);
  EXPECT_EQ(e.missed, 0);
  EXPECT_LT(e.dh12, 0.1 * e.window);
  EXPECT_LT(e.dh23, 0.35 * e.window);

  // Dense at the start, sparse at the end (spacing grows by a factor of ~50).
  std::vector<double> graded(kSamples);
  for (std::size_t i = 0; i < kSamples; ++i) {
    const double u = static_cast<double>(i) / static_cast<double>(kSamples - 1);
    graded[i] = kLength * u * u;
  }
  const PhaseAnalysis g = analysePhases(graded, sample(c, graded, 0.0, 0));
  ASSERT_TRUE(g.found12 && g.found23) << g.note;
  EXPECT_NEAR(g.dh12, c.dh12, 0.1 * g.window);
  EXPECT_NEAR(g.dh23, c.dh23, 0.15 * g.window);
}

TEST(AnalysePhases, AGapWiderThanTheWindowIsBridged) {
  const SyntheticCurve c;
  // A 0.03 m gap (2.4 windows) in phase 3 with one lone sample in its middle, whose
  // window must be widened to hold 5 samples.
  std::vector<double> dh;
  for (double x : evenDh())
    if (x < 0.15 || x > 0.18) dh.push_back(x);
  dh.insert(std::upper_bound(dh.begin(), dh.end(), 0.165), 0.165);
  const PhaseAnalysis r = analysePhases(dh, sample(c, dh, 0.0, 0));
  EXPECT_GT(r.widenedWindows, 0u);
  ASSERT_TRUE(r.found12 && r.found23) << r.note;
  EXPECT_NEAR(r.dh12, c.dh12, 0.1 * r.window);
  EXPECT_NEAR(r.dh23, c.dh23, 0.15 * r.window);
  for (std::size_t i = 0; i < dh.size(); ++i) {
    if (dh[i] > 0.12) {
      EXPECT_NEAR(r.curvature[i], 0.0, 1e-6 * c.bend) << dh[i];
    }
  }
}

TEST(AnalysePhases, RepeatedDhValuesAreAccepted) {
  const SyntheticCurve c;
  std::vector<double> dh;
  for (double x : evenDh(600)) {
    dh.push_back(x);
    dh.push_back(x);  // every dh twice, as two records at the same displacement
  }
  const PhaseAnalysis r = analysePhases(dh, sample(c, dh, 0.0, 0));
  ASSERT_TRUE(r.found12 && r.found23) << r.note;
  EXPECT_NEAR(r.dh12, c.dh12, 0.1 * r.window);
  EXPECT_NEAR(r.dh23, c.dh23, 0.15 * r.window);
}

TEST(AnalysePhases, DegenerateCurvesGiveFlagsNotExceptions) {
  auto expectNothingFound = [](const PhaseAnalysis& r, const char* what) {
    EXPECT_FALSE(r.found12) << what;
    EXPECT_FALSE(r.found23) << what;
    EXPECT_TRUE(std::isnan(r.dh12)) << what;
    EXPECT_TRUE(std::isnan(r.dh23)) << what;
    EXPECT_FALSE(r.note.empty()) << what;
  };
  {  // fewer samples than a quadratic fit needs
    const PhaseAnalysis r = analysePhases({0.0, 0.1, 0.2, 0.3}, {1.0, 3.0, 2.0, 1.0});
    expectNothingFound(r, "4 samples");
    EXPECT_FALSE(r.peakFound);
    EXPECT_DOUBLE_EQ(r.peakForce, 3.0);  // the raw peak is still reported
    EXPECT_DOUBLE_EQ(r.peakDh, 0.1);
    EXPECT_TRUE(r.smoothed.empty());
  }
  {  // a single dh
    const PhaseAnalysis r = analysePhases(std::vector<double>(10, 0.5), std::vector<double>(10, 1.0));
    expectNothingFound(r, "one dh");
  }
  const std::vector<double> dh = evenDh();
  {  // constant force: no peak
    const PhaseAnalysis r = analysePhases(dh, std::vector<double>(dh.size(), 1234.5));
    expectNothingFound(r, "constant");
    EXPECT_FALSE(r.peakFound);
    ASSERT_EQ(r.curvature.size(), dh.size());
    for (double v : r.curvature) EXPECT_NEAR(v, 0.0, 1e-6);
  }
  {  // constant force with noise: the maximum of the smoothed noise is no peak
    std::vector<double> force(dh.size());
    SplitMix64 rng(3);
    for (double& f : force) f = 1000.0 + gaussian(rng);
    const PhaseAnalysis r = analysePhases(dh, force);
    expectNothingFound(r, "noisy constant");
    EXPECT_FALSE(r.peakFound);
  }
  {  // monotonic rise: the maximum is at the end
    std::vector<double> force(dh.size());
    for (std::size_t i = 0; i < dh.size(); ++i) force[i] = 1000.0 * (1.0 - std::exp(-dh[i] / 0.05));
    const PhaseAnalysis r = analysePhases(dh, force);
    expectNothingFound(r, "rise");
    EXPECT_FALSE(r.peakFound);
    EXPECT_DOUBLE_EQ(r.peakDh, kLength);
  }
  {  // a window wider than the curve
    const SyntheticCurve c;
    PhaseSettings settings;
    settings.window = 2.0 * kLength;
    const PhaseAnalysis r = analysePhases(dh, sample(c, dh, 0.0, 0), settings);
    expectNothingFound(r, "wide window");
    EXPECT_NE(r.note.find("window"), std::string::npos) << r.note;
  }
  {  // a peak that is concave throughout: no convex phase
    std::vector<double> force(dh.size());
    for (std::size_t i = 0; i < dh.size(); ++i) force[i] = 1000.0 - 1e5 * (dh[i] - 0.1) * (dh[i] - 0.1);
    const PhaseAnalysis r = analysePhases(dh, force);
    EXPECT_TRUE(r.peakFound) << r.note;
    expectNothingFound(r, "parabola");
  }
  {  // concave peak, then a convex decay that never becomes linear: the exponential's
     // join with the line is moved past the end of the curve
    const SyntheticCurve c(0.4, 0.3, 2000.0);
    const PhaseAnalysis r = analysePhases(dh, sample(c, dh, 0.0, 0));
    EXPECT_TRUE(r.peakFound) << r.note;
    EXPECT_TRUE(r.found12) << r.note;
    EXPECT_NEAR(r.dh12, c.dh12, 0.25 * r.window);
    EXPECT_FALSE(r.found23);
    EXPECT_TRUE(std::isnan(r.dh23));
    EXPECT_FALSE(r.note.empty());
  }
}

TEST(AnalysePhases, RejectsInvalidInput) {
  EXPECT_THROW(analysePhases({}, {}), std::invalid_argument);
  EXPECT_THROW(analysePhases({0.0, 1.0}, {1.0}), std::invalid_argument);
  EXPECT_THROW(analysePhases({0.0, 1.0, 2.0}, {1.0, std::nan(""), 2.0}), std::invalid_argument);
  EXPECT_THROW(analysePhases({0.0, 1.0, INFINITY}, {1.0, 2.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(analysePhases({0.0, 2.0, 1.0}, {1.0, 2.0, 3.0}), std::invalid_argument);
  const std::vector<double> dh = evenDh(), force(dh.size(), 1.0);
  auto bad = [&](auto change) {
    PhaseSettings s;
    change(s);
    EXPECT_THROW(analysePhases(dh, force, s), std::invalid_argument);
  };
  bad([](PhaseSettings& s) { s.windowFraction = 0.0; });
  bad([](PhaseSettings& s) { s.windowFraction = 1.5; });
  bad([](PhaseSettings& s) { s.window = std::nan(""); });
  bad([](PhaseSettings& s) { s.linearTolerance = -0.1; });
  bad([](PhaseSettings& s) { s.noiseSigmas = -1.0; });
  bad([](PhaseSettings& s) { s.linearSpanWindows = INFINITY; });
  bad([](PhaseSettings& s) { s.convexSpanWindows = -1.0; });
}

// --------------------------------------------------------------------------------------
// Linear fit

TEST(FitLine, MatchesTheTextbookFormulasOnFivePoints) {
  // x = 0..4, y = 1 3 2 5 4: mean x 2, Sxx 10, Sxy 8, so a = 0.8, b = 3 - 0.8*2 = 1.4;
  // residuals -0.4 0.8 -1 1.2 -0.6, SSR 3.6, s^2 = 3.6/3 = 1.2;
  // SE(a) = sqrt(1.2/10) = sqrt(0.12), SE(b) = sqrt(1.2 (1/5 + 4/10)) = sqrt(0.72).
  // Two points outside [0, 4] must be ignored.
  const std::vector<double> x = {-1.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
  const std::vector<double> y = {100.0, 1.0, 3.0, 2.0, 5.0, 4.0, -100.0};
  const LinearFit f = fitLine(x, y, 0.0, 4.0);
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.points, 5u);
  EXPECT_NEAR(f.slope, 0.8, 1e-14);
  EXPECT_NEAR(f.intercept, 1.4, 1e-14);
  EXPECT_NEAR(f.olsSlopeError, std::sqrt(0.12), 1e-14);
  EXPECT_NEAR(f.olsInterceptError, std::sqrt(0.72), 1e-14);
  EXPECT_NEAR(f.residualStd, std::sqrt(1.2), 1e-14);
  // sum u_t u_{t-1} = -0.32 - 0.8 - 1.2 - 0.72 = -3.04 over SSR 3.6.
  EXPECT_NEAR(f.residualLag1Autocorrelation, -3.04 / 3.6, 1e-14);
  EXPECT_DOUBLE_EQ(f.effectiveSamples, 5.0);  // negative correlation counts as none
  // Unsorted x gives the same line and OLS errors.
  const LinearFit g = fitLine({4.0, 0.0, 3.0, 1.0, 2.0}, {4.0, 1.0, 5.0, 3.0, 2.0}, 0.0, 4.0);
  EXPECT_NEAR(g.slope, 0.8, 1e-14);
  EXPECT_NEAR(g.olsSlopeError, std::sqrt(0.12), 1e-14);
}

/// A straight line plus AR(1) noise u_t = rho u_{t-1} + e_t, stationary from the first
/// sample (u_0 has variance 1/(1 - rho^2) in units of e).
std::vector<double> lineWithAr1Noise(const std::vector<double>& x, double slope, double intercept, double rho,
                                     double sigma, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<double> y(x.size());
  double u = gaussian(rng) / std::sqrt(1.0 - rho * rho);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i > 0) u = rho * u + gaussian(rng);
    y[i] = slope * x[i] + intercept + sigma * u;
  }
  return y;
}

struct ErrorScatter {
  double slopeScatter = 0.0, meanSlopeError = 0.0, meanOlsSlopeError = 0.0;
  double interceptScatter = 0.0, meanInterceptError = 0.0, meanOlsInterceptError = 0.0;
  double meanLag1 = 0.0, meanEffectiveSamples = 0.0;
};

/// Fits of a line plus AR(1) noise over many seeds, on the default preset's phase-3
/// sampling (601 records over dh in [0.08, 0.2] m).
ErrorScatter scatterOverSeeds(double rho, int seeds) {
  const double slope = -800.0, intercept = 700.0;
  std::vector<double> x(601);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.08 + 0.12 * static_cast<double>(i) / 600.0;
  double sa = 0.0, sa2 = 0.0, sb = 0.0, sb2 = 0.0;
  ErrorScatter r;
  for (int seed = 1; seed <= seeds; ++seed) {
    const LinearFit f = fitLine(
        x, lineWithAr1Noise(x, slope, intercept, rho, 2.0, static_cast<std::uint64_t>(seed)), 0.08, 0.2);
    EXPECT_TRUE(f.valid);
    sa += f.slope - slope;
    sa2 += (f.slope - slope) * (f.slope - slope);
    sb += f.intercept - intercept;
    sb2 += (f.intercept - intercept) * (f.intercept - intercept);
    r.meanSlopeError += f.slopeError / seeds;
    r.meanOlsSlopeError += f.olsSlopeError / seeds;
    r.meanInterceptError += f.interceptError / seeds;
    r.meanOlsInterceptError += f.olsInterceptError / seeds;
    r.meanLag1 += f.residualLag1Autocorrelation / seeds;
    r.meanEffectiveSamples += f.effectiveSamples / seeds;
  }
  const double n = seeds;
  r.slopeScatter = std::sqrt(sa2 / n - (sa / n) * (sa / n));
  r.interceptScatter = std::sqrt(sb2 / n - (sb / n) * (sb / n));
  return r;
}

TEST(FitLine, ErrorsAllowForAutocorrelatedNoise) {
  // rho = 0.8, as the residuals of a default-preset run: the noise variance of a mean is
  // inflated about (1 + rho)/(1 - rho) = 9 times, so OLS errors are about 3 times too
  // small. Measured over 400 seeds: HAC / scatter 0.84 (slope and intercept), OLS 0.335.
  const ErrorScatter r = scatterOverSeeds(0.8, 400);
  EXPECT_NEAR(r.meanSlopeError / r.slopeScatter, 1.0, 0.25);
  EXPECT_NEAR(r.meanInterceptError / r.interceptScatter, 1.0, 0.25);
  EXPECT_LT(r.meanOlsSlopeError / r.slopeScatter, 0.45);  // what the fit reported before
  EXPECT_LT(r.meanOlsInterceptError / r.interceptScatter, 0.45);
  EXPECT_NEAR(r.meanLag1, 0.8, 0.03);
  EXPECT_NEAR(r.meanEffectiveSamples, 601.0 * 0.2 / 1.8, 12.0);
  std::vector<double> x(601);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.08 + 0.12 * static_cast<double>(i) / 600.0;
  const LinearFit f = fitLine(x, lineWithAr1Noise(x, -800.0, 700.0, 0.8, 2.0, 7), 0.08, 0.2);
  EXPECT_GT(f.hacBandwidth, 15.0);
  EXPECT_EQ(fitErrorMethod(f).rfind("newey-west bartlett, andrews ar(1) bandwidth ", 0), 0u)
      << fitErrorMethod(f);
  EXPECT_EQ(fitErrorMethod(LinearFit{}), "none");
}

TEST(FitLine, ErrorsAgreeWithOlsForUncorrelatedNoise) {
  // Measured over 400 seeds: HAC / scatter 1.00, OLS / scatter 1.01.
  const ErrorScatter r = scatterOverSeeds(0.0, 400);
  EXPECT_NEAR(r.meanSlopeError / r.meanOlsSlopeError, 1.0, 0.1);
  EXPECT_NEAR(r.meanInterceptError / r.meanOlsInterceptError, 1.0, 0.1);
  EXPECT_NEAR(r.meanSlopeError / r.slopeScatter, 1.0, 0.15);
  EXPECT_NEAR(r.meanLag1, 0.0, 0.03);
}

TEST(FitLine, RecoversThePhase3LineOfANoisyCurve) {
  const SyntheticCurve c;
  const std::vector<double> dh = evenDh();
  const double noise = 1.0;
  const std::vector<double> force = sample(c, dh, noise, 11);
  const LinearFit f = fitLine(dh, force, 0.12, 0.24);
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.points, 480u);
  EXPECT_LT(std::abs(f.slope - c.slope), 3.0 * f.slopeError) << f.slope << " +- " << f.slopeError;
  EXPECT_LT(std::abs(f.intercept - c.intercept), 3.0 * f.interceptError)
      << f.intercept << " +- " << f.interceptError;
  EXPECT_NEAR(f.residualStd, noise, 0.1 * noise);
  // Noise-free: exact, with vanishing errors.
  const LinearFit exact = fitLine(dh, sample(c, dh, 0.0, 0), 0.12, 0.24);
  EXPECT_NEAR(exact.slope, c.slope, 1e-9);
  EXPECT_NEAR(exact.intercept, c.intercept, 1e-9);
  EXPECT_LT(exact.slopeError, 1e-9);
}

TEST(FitLine, StandardErrorsMatchTheScatterOverSeeds) {
  // The reported slope error must be the actual scatter of the slope: over 400 seeds the
  // standard deviation of the estimates equals the mean reported error within 10 %, and
  // about 68 % of the estimates lie within one reported error of the truth.
  const SyntheticCurve c;
  const std::vector<double> dh = evenDh();
  const int seeds = 400;
  double sum = 0.0, sum2 = 0.0, errorSum = 0.0, interceptSum2 = 0.0, interceptErrorSum = 0.0;
  int withinOne = 0;
  for (int seed = 1; seed <= seeds; ++seed) {
    const LinearFit f = fitLine(dh, sample(c, dh, 2.0, static_cast<std::uint64_t>(seed)), 0.12, 0.24);
    sum += f.slope - c.slope;
    sum2 += (f.slope - c.slope) * (f.slope - c.slope);
    errorSum += f.slopeError;
    interceptSum2 += (f.intercept - c.intercept) * (f.intercept - c.intercept);
    interceptErrorSum += f.interceptError;
    withinOne += std::abs(f.slope - c.slope) < f.slopeError ? 1 : 0;
  }
  const double n = seeds;
  const double scatter = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(scatter / (errorSum / n), 1.0, 0.1);
  EXPECT_NEAR(std::sqrt(interceptSum2 / n) / (interceptErrorSum / n), 1.0, 0.1);
  EXPECT_NEAR(withinOne / n, 0.683, 0.07);
}

TEST(FitLine, DegenerateRanges) {
  const std::vector<double> x = {0.0, 1.0, 2.0, 3.0}, y = {1.0, 2.0, 3.0, 5.0};
  const LinearFit none = fitLine(x, y, 10.0, 20.0);
  EXPECT_EQ(none.points, 0u);
  EXPECT_FALSE(none.valid);
  EXPECT_TRUE(std::isnan(none.slope));
  const LinearFit two = fitLine(x, y, 0.5, 2.5);  // exactly the line through two points
  EXPECT_EQ(two.points, 2u);
  EXPECT_FALSE(two.valid);
  EXPECT_DOUBLE_EQ(two.slope, 1.0);
  EXPECT_DOUBLE_EQ(two.intercept, 1.0);
  EXPECT_TRUE(std::isnan(two.slopeError));
  const LinearFit vertical = fitLine({1.0, 1.0, 1.0}, {1.0, 2.0, 3.0}, 0.0, 2.0);
  EXPECT_EQ(vertical.points, 3u);
  EXPECT_FALSE(vertical.valid);
  EXPECT_TRUE(std::isnan(vertical.slope));
  EXPECT_THROW(fitLine(x, y, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(fitLine(x, y, std::nan(""), 1.0), std::invalid_argument);
  EXPECT_THROW(fitLine({}, {}, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(fitLine({1.0, 2.0}, {1.0}, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(fitLine({1.0, 2.0}, {1.0, std::nan("")}, 0.0, 1.0), std::invalid_argument);
}

TEST(FitLine, ThePaperRangeScalesWithThePlate) {
  const DhRange paper = paperLinearFitRange(0.4);
  EXPECT_DOUBLE_EQ(paper.lo, 0.08);
  EXPECT_DOUBLE_EQ(paper.hi, 0.2);
  const DhRange scaled = paperLinearFitRange(0.08);  // the default preset's plate
  EXPECT_NEAR(scaled.lo, 0.016, 1e-15);
  EXPECT_NEAR(scaled.hi, 0.04, 1e-15);
  EXPECT_THROW(paperLinearFitRange(0.0), std::invalid_argument);
  EXPECT_THROW(paperLinearFitRange(-1.0), std::invalid_argument);
}

// --------------------------------------------------------------------------------------
// CSV reader

class ForceCsv : public ::testing::Test {
 protected:
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const std::filesystem::path folder =
        std::filesystem::path(::testing::TempDir()) /
        ("polydem_force_csv_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(folder);
    const std::filesystem::path path = folder / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  /// The message of the AnalysisInputError that reading `text` throws ("" if none).
  std::string errorOf(const std::string& text) {
    const std::filesystem::path path = write("bad.csv", text);
    try {
      readForceCsv(path);
    } catch (const AnalysisInputError& e) {
      return e.what();
    }
    return "";
  }
};

// The header and rows exactly as RunDirectory writes pullout.csv (formats/record_columns.hpp:
// pulloutHeader and formatPulloutRow, alpha_deg and alpha_edge_deg left empty), from a
// default-preset run.
constexpr const char* kPulloutCsv =
    "time_s,dh_m,force_y_N,force_x_N,plate_contacts,d_force,alpha_deg,alpha_edge_deg\n"
    "0,0,161.391212,71.4324623,17,0.54025,,\n"
    "0.002,4e-05,1092.29995,80.7634041,11,0.498894,,\n"
    "0.004,8e-05,1062.07811,69.1,12,0.51,,\n";

TEST_F(ForceCsv, ReadsPolydemsPulloutCsvByColumnName) {
  const ForceCurve c = readForceCsv(write("pullout.csv", kPulloutCsv));
  ASSERT_EQ(c.dh.size(), 3u);
  EXPECT_EQ(c.dh, (std::vector<double>{0.0, 4e-05, 8e-05}));
  EXPECT_EQ(c.force, (std::vector<double>{161.391212, 1092.29995, 1062.07811}));
  // Columns are found by name, in any order.
  const ForceCurve d = readForceCsv(write("reordered.csv", "force_y_N,time_s,dh_m\n5,0,0.1\n6,1,0.2\n"));
  EXPECT_EQ(d.dh, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(d.force, (std::vector<double>{5.0, 6.0}));
}

TEST_F(ForceCsv, ReadsTwoColumnFilesWithAHeader) {
  const std::vector<double> dh = {0.0, 0.01, 0.02}, force = {10.0, 20.5, -3e2};
  for (const char* text : {"dh_m,force_N\n0,10\n0.01,20.5\n0.02,-3e2\n",
                           "dh_m,F_N\n0,10\n0.01,20.5\n0.02,-3e2",  // no final newline
                           "# measured\n\n dh [m] , F [N]\r\n0, 10\r\n0.01 ,+20.5\r\n\r\n0.02,-3e2\r\n",
                           "dh_m force_N\n0\t10\n0.01   20.5\n  0.02 -3e2\n"}) {  // blanks
    const ForceCurve c = readForceCsv(write("two.csv", text));
    EXPECT_EQ(c.dh, dh) << text;
    EXPECT_EQ(c.force, force) << text;
  }
  // The parser without a file.
  EXPECT_EQ(parseForceCsv("dh_m,force_N\n1,2\n3,4\n", "memory").force, (std::vector<double>{2.0, 4.0}));
}

// The unit of a two-column file is read from its header: dh_mm is millimetres, not
// metres; an unknown unit is refused, naming the column and the units known.
TEST_F(ForceCsv, ReadsTheUnitsFromTheHeader) {
  const ForceCurve metres = readForceCsv(write("m.csv", "dh_m,force_N\n0,10\n0.01,20.5\n0.02,30\n"));
  const ForceCurve millimetres = readForceCsv(write("mm.csv", "dh_mm,force_N\n0,10\n10,20.5\n20,30\n"));
  EXPECT_EQ(millimetres.dhUnit, "mm");
  EXPECT_EQ(metres.dhUnit, "m");
  ASSERT_EQ(millimetres.dh.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(millimetres.dh[i], metres.dh[i]);
  EXPECT_EQ(millimetres.force, metres.force);
  const ForceCurve kilonewtons = readForceCsv(write("kn.csv", "dh_cm,force_kN\n1,0.5\n2,1.5\n"));
  EXPECT_DOUBLE_EQ(kilonewtons.dh[1], 0.02);
  EXPECT_DOUBLE_EQ(kilonewtons.force[1], 1500.0);
  for (const char* header : {"dh_in,force_N", "dh_m,force_lbf"}) {
    const std::string message = errorOf(std::string(header) + "\n0,1\n1,2\n");
    EXPECT_NE(message.find("bad.csv:1:"), std::string::npos) << message;
    EXPECT_NE(message.find("a unit polydem does not know"), std::string::npos) << message;
  }
}

TEST_F(ForceCsv, BadRowsNameTheFileLineAndReason) {
  auto expectError = [&](const std::string& text, const std::string& where, const std::string& why) {
    const std::string message = errorOf(text);
    EXPECT_NE(message.find("bad.csv" + where), std::string::npos) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
  };
  std::string pullout = kPulloutCsv;
  expectError(pullout + "0.006,1.2e-4,abc,1,1,1,,\n", ":5:", "force_y_N is not a finite number: \"abc\"");
  expectError(pullout + "0.006,,100,1,1,1,,\n", ":5:", "dh_m is not a finite number");
  expectError(pullout + "0.006,1.2e-4,100\n", ":5:", "3 fields, expected 8");
  expectError(pullout + "0.006,1e-5,100,1,1,1,,\n", ":5:", "smaller than 8e-05 on line 4");
  expectError(pullout + "0.006,1.2e-4,nan,1,1,1,,\n", ":5:", "not a finite number");
  expectError("dh_m,force_N\n0,1\n0.1,2\n0.2,inf\n", ":4:", "force_N is not a finite number: \"inf\"");
  expectError("dh_m,force_N\n0,1\n0.1,2,3\n", ":3:", "3 fields, expected 2");
  expectError("0,1,2\n", ":1:", "no header");
  expectError("time_s,dh_m,force_x_N\n0,0,1\n", ":1:", "the header has 3 columns");
  expectError("dh_m,F_N\n# comment\n0,1\n0.1,1e999\n", ":4:", "F_N is not a finite number");
  EXPECT_NE(errorOf("").find("no data rows"), std::string::npos);
  EXPECT_NE(errorOf("dh_m,force_N\n\n").find("no data rows"), std::string::npos);
  // Files that cannot be read.
  try {
    readForceCsv(write("x.csv", "").parent_path() / "missing.csv");
    ADD_FAILURE() << "no error for a missing file";
  } catch (const AnalysisInputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv: cannot open"), std::string::npos) << e.what();
  }
  EXPECT_THROW(readForceCsv(write("y.csv", "").parent_path()), AnalysisInputError);
}

/// The message of the AnalysisInputError that parsing `text` throws ("" if none).
std::string parseError(const std::string& text, const ForceCsvColumns& columns = {}) {
  try {
    parseForceCsv(text, "memory", columns);
  } catch (const AnalysisInputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A file of numbers alone would be read in units nobody stated (a curve in mm and kN
// read as m and N gives a plausible but wrong answer): it is refused, saying what header
// to write, in the file's own delimiter, with the units known.
TEST(ForceCsvText, RefusesAFileWithoutAHeader) {
  const std::string bare = parseError("# a load cell\n0,1\n0.01,2\n");
  EXPECT_TRUE(contains(bare, "memory:2: no header")) << bare;
  EXPECT_TRUE(contains(bare, "e.g. dh_mm,force_kN (dh in m, cm, mm or um; force in N, kN or mN)")) << bare;
  EXPECT_FALSE(contains(bare, "--columns")) << bare;
  EXPECT_TRUE(contains(parseError("0,5;1,25\n"), "e.g. dh_mm;force_kN")) << parseError("0,5;1,25\n");
  EXPECT_TRUE(contains(parseError("0 1\n"), "e.g. dh_mm force_kN"));
  const std::string wide = parseError("0,0,1\n1,0.01,2\n");
  EXPECT_TRUE(contains(wide, "no header") && contains(wide, "--columns DH,FORCE")) << wide;
  // A header must give the units too.
  const std::string unitless = parseError("dh,force_N\n0,1\n");
  EXPECT_TRUE(
      contains(unitless, "memory:1: the dh column 'dh' names no unit; name it dh_m, dh_cm, dh_mm or dh_um"))
      << unitless;
  EXPECT_TRUE(contains(parseError("dh_mm,F\n0,1\n"), "the force column 'F' names no unit"));
}

// --columns DH,FORCE picks two columns of a wider file by header name, and their units
// still come from the names.
TEST(ForceCsvText, PicksColumnsByName) {
  const std::string text = "time_s,dh_mm,force_kN\n0,0,1\n1,10,2.5\n2,20,2\n";
  const ForceCurve c = parseForceCsv(text, "memory", {"dh_mm", "force_kN"});
  ASSERT_EQ(c.dh.size(), 3u);
  EXPECT_DOUBLE_EQ(c.dh[1], 0.01);
  EXPECT_DOUBLE_EQ(c.force[1], 2500.0);
  EXPECT_EQ(c.dhColumn, "dh_mm");
  EXPECT_EQ(c.forceColumn, "force_kN");
  EXPECT_EQ(c.dhUnit, "mm");
  EXPECT_EQ(c.forceUnit, "kN");
  EXPECT_DOUBLE_EQ(c.dhToMetres, 1e-3);
  EXPECT_DOUBLE_EQ(c.forceToNewtons, 1e3);
  // In any order, and in polydem's pullout.csv too.
  EXPECT_EQ(parseForceCsv("force_kN,dh_mm,t_s\n1,0,0\n2,10,1\n", "memory", {"dh_mm", "force_kN"}).force,
            (std::vector<double>{1000.0, 2000.0}));
  EXPECT_EQ(parseForceCsv(kPulloutCsv, "memory", {"dh_m", "force_x_N"}).force,
            (std::vector<double>{71.4324623, 80.7634041, 69.1}));
  // An unknown name lists the header's columns; a wider file without --columns suggests it.
  const std::string unknown = parseError(text, {"dh", "force_kN"});
  EXPECT_TRUE(contains(unknown,
                       "memory:1: --columns names 'dh', which the header does not have; its 3 "
                       "columns: time_s, dh_mm, force_kN"))
      << unknown;
  const std::string unpicked = parseError(text);
  EXPECT_TRUE(contains(unpicked,
                       "memory:1: the header has 3 columns (time_s, dh_mm, force_kN); pick dh and "
                       "force with --columns DH,FORCE"))
      << unpicked;
  // The units are the picked names': a time column is no displacement.
  EXPECT_TRUE(
      contains(parseError(text, {"time_s", "force_kN"}), "'time_s' is in 's', a unit polydem does not know"));
}

TEST(ForceCsvText, ReadsTheHeadersDelimiter) {
  const std::vector<double> dh = {0.0, 0.01}, force = {1000.0, 2000.0};
  for (const char* text : {"dh_mm;force_kN\n0;1\n10;2\n",                // semicolons
                           "dh [mm]\tforce [kN]\n0\t1\n10\t 2\n",        // tabs (names with blanks)
                           "t_s\tdh_mm\tforce_kN\n0\t0\t1\n1\t10\t2\n",  // tabs, three columns
                           "dh_mm  force_kN\n0 1\n10\t2\n"}) {           // runs of blanks
    const bool wide = std::string(text).starts_with("t_s");
    const ForceCurve c =
        parseForceCsv(text, "memory", wide ? ForceCsvColumns{"dh_mm", "force_kN"} : ForceCsvColumns{});
    ASSERT_EQ(c.dh.size(), 2u) << text;
    EXPECT_DOUBLE_EQ(c.dh[1], dh[1]) << text;
    EXPECT_EQ(c.force, force) << text;
  }
}

// A decimal comma is named as such, with the number as polydem reads it.
TEST(ForceCsvText, NamesADecimalComma) {
  const std::string semicolon = parseError("dh_mm;force_kN\n0,5;1\n");
  EXPECT_TRUE(contains(semicolon,
                       "memory:2: dh_mm \"0,5\" has a decimal comma; polydem reads decimal points: "
                       "write 0.5"))
      << semicolon;
  EXPECT_TRUE(contains(parseError("dh_mm\tforce_kN\n0.5\t1,25\n"), "force_kN \"1,25\" has a decimal comma"));
  // In a comma file the decimal commas split the numbers: the row has too many fields.
  const std::string comma = parseError("dh_mm,force_kN\n0,5,1,25\n");
  EXPECT_TRUE(contains(comma,
                       "memory:2: 4 fields, expected 2; if \"0,5\" is one number with a decimal comma, "
                       "write 0.5"))
      << comma;
  EXPECT_EQ(parseError("dh_mm;force_kN\nabc;1\n"), "memory:2: dh_mm is not a finite number: \"abc\"");
}

// Values are quoted as the file writes them, in its units, not converted to metres.
TEST(ForceCsvText, QuotesValuesInTheFilesUnits) {
  const std::string unsorted = parseError("dh_mm,force_kN\n0,1\n10,2\n# a note\n5,3\n");
  EXPECT_EQ(unsorted, "memory:5: dh_mm = 5 is smaller than 10 on line 3; the curve must be sorted by dh");
}

TEST(ForceCsvText, CountsInTheRightNumber) {
  const std::string one = parseError("displacement\n1\n");
  EXPECT_TRUE(contains(one, "memory:1: the header has 1 column (displacement); a force curve needs two"))
      << one;
  EXPECT_EQ(parseError("dh_mm,force_kN\n1\n"), "memory:2: 1 field, expected 2");
  EXPECT_TRUE(contains(parseError("dh_mm,force_kN\n1,2,3\n"), "memory:2: 3 fields, expected 2"));
  EXPECT_TRUE(contains(parseError("a_mm,b_kN,c_s,d_s\n1,2,3,4\n"), "the header has 4 columns"));
  EXPECT_TRUE(contains(parseError("t_s,dh_mm,force_kN\n0,1,2\n", {"dh", "force_kN"}), "its 3 columns: "));
  EXPECT_TRUE(contains(parseError("dh_mm\n0\n", {"dh", "force_kN"}), "its 1 column: dh_mm"));
}

TEST_F(ForceCsv, AReadCurveFeedsTheAnalysis) {
  // Write the synthetic curve with the pullout.csv header, read it back, analyse.
  const SyntheticCurve c;
  const std::vector<double> dh = evenDh();
  const std::vector<double> force = sample(c, dh, 0.0, 0);
  std::string text = "time_s,dh_m,force_y_N,force_x_N,plate_contacts,d_force,alpha_deg,alpha_edge_deg\n";
  char row[128];
  for (std::size_t i = 0; i < dh.size(); ++i) {
    std::snprintf(row, sizeof(row), "%.9g,%.9g,%.9g,0,1,0.5,,\n", dh[i] / 0.02, dh[i], force[i]);
    text += row;
  }
  const ForceCurve curve = readForceCsv(write("pullout.csv", text));
  ASSERT_EQ(curve.dh.size(), dh.size());
  const PhaseAnalysis r = analysePhases(curve.dh, curve.force);
  ASSERT_TRUE(r.found12 && r.found23) << r.note;
  EXPECT_NEAR(r.dh12, c.dh12, 0.1 * r.window);
  EXPECT_NEAR(r.dh23, c.dh23, 0.15 * r.window);
}

// --------------------------------------------------------------------------------------
// The paper-shaped curve with the pullout's growing window (pulloutPhaseSettings)
//
// F = F0 + A u e^(1 - u) - s dh, u = dh / dp: the peak near dp, concave before 2 dp and
// convex after (the line adds no curvature), |F''| below 5 % of its convex maximum (at
// 3 dp) from 7.75 dp on, the definition of phase 3 with linearTolerance 0.05. With the
// paper's dp = 0.01 m: peak at 0.01 m, dh12 = 0.02 m, dh23 = 0.0775 m, on the paper's
// 2000 records over 0.2 m, with AR(1) noise (lag-1 correlation rho, marginal standard
// deviation sigma).

struct PaperShapedCurve {
  double base = 6000.0;       ///< F0 (N)
  double amplitude = 3000.0;  ///< A (N)
  double peakDh = 0.01;       ///< dp (m)
  double slope = 10000.0;     ///< s (N/m)
  double force(double x) const {
    const double u = x / peakDh;
    return base + amplitude * u * std::exp(1.0 - u) - slope * x;
  }
  double dh12() const { return 2.0 * peakDh; }
  /// Where (u - 2) e^-u falls to linearTolerance times its maximum e^-3 (bisection).
  double dh23(double linearTolerance = 0.05) const {
    double lo = 3.0, hi = 30.0;
    for (int k = 0; k < 100; ++k) {
      const double mid = 0.5 * (lo + hi);
      ((mid - 2.0) * std::exp(-mid) > linearTolerance * std::exp(-3.0) ? lo : hi) = mid;
    }
    return lo * peakDh;
  }
};

std::vector<double> paperDh() {
  std::vector<double> dh(2001);
  for (std::size_t i = 0; i < dh.size(); ++i) dh[i] = 1e-4 * static_cast<double>(i);
  return dh;
}

std::vector<double> paperShapedSample(const PaperShapedCurve& c, const std::vector<double>& dh, double sigma,
                                      double rho, std::uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<double> force(dh.size());
  double u = gaussian(rng);
  const double innovation = std::sqrt(1.0 - rho * rho);
  for (std::size_t i = 0; i < dh.size(); ++i) {
    if (i > 0) u = rho * u + innovation * gaussian(rng);
    force[i] = c.force(dh[i]) + sigma * u;
  }
  return force;
}

struct PaperShapedErrors {
  double dh12 = 0.0, dh23Early = 0.0, dh23Late = 0.0, peakDh = 0.0;  // worst errors (m)
  double mean12 = 0.0, mean23 = 0.0;                                 // mean signed errors (m)
  double meanRho = 0.0;
  int missed = 0;
};

PaperShapedErrors paperShapedErrors(double sigma, double rho, int seeds) {
  const PaperShapedCurve c;
  const std::vector<double> dh = paperDh();
  const PhaseSettings settings = pulloutPhaseSettings(0.4);
  PaperShapedErrors e;
  for (int seed = 1; seed <= seeds; ++seed) {
    const PhaseAnalysis r =
        analysePhases(dh, paperShapedSample(c, dh, sigma, rho, static_cast<std::uint64_t>(seed)), settings);
    e.meanRho += r.noiseLag1Autocorrelation / seeds;
    if (!r.peakFound || !r.found12 || !r.found23) {
      ++e.missed;
      continue;
    }
    e.peakDh = std::max(e.peakDh, std::abs(r.smoothedPeakDh - c.peakDh));
    e.dh12 = std::max(e.dh12, std::abs(r.dh12 - c.dh12()));
    e.dh23Early = std::max(e.dh23Early, c.dh23() - r.dh23);
    e.dh23Late = std::max(e.dh23Late, r.dh23 - c.dh23());
    e.mean12 += r.dh12 - c.dh12();
    e.mean23 += r.dh23 - c.dh23();
  }
  const int found = seeds - e.missed;
  if (found > 0) {
    e.mean12 /= found;
    e.mean23 /= found;
  }
  return e;
}

TEST(PulloutPhaseSettings, GrowWithDhBetweenBoundsScaledByThePlate) {
  const PhaseSettings s = pulloutPhaseSettings(0.4);
  EXPECT_DOUBLE_EQ(s.window, 0.0005);
  EXPECT_DOUBLE_EQ(s.maxWindow, 0.04);
  EXPECT_DOUBLE_EQ(s.windowGrowth, 0.5);
  EXPECT_DOUBLE_EQ(pulloutPhaseSettings(0.2).window, 0.00025);
  const PhaseSettings fraction = pulloutPhaseSettings(0.4, 0.1);  // one window, as asked
  EXPECT_EQ(fraction.windowGrowth, 0.0);
  EXPECT_EQ(fraction.windowFraction, 0.1);
  const PhaseAnalysis r =
      analysePhases(paperDh(), paperShapedSample(PaperShapedCurve{}, paperDh(), 0.0, 0.0, 1), s);
  EXPECT_DOUBLE_EQ(r.window, 0.0005);
  EXPECT_DOUBLE_EQ(r.maxWindow, 0.04);
  EXPECT_DOUBLE_EQ(r.windowGrowth, 0.5);
}

TEST(PaperShapedCurve, HasItsPhasesWhereConstructed) {
  const PaperShapedCurve c;
  EXPECT_NEAR(c.dh23(), 0.0775, 0.0005);
  const std::vector<double> dh = paperDh();
  const std::vector<double> f = paperShapedSample(c, dh, 0.0, 0.0, 1);
  const auto peak = std::max_element(f.begin(), f.end()) - f.begin();
  EXPECT_NEAR(dh[static_cast<std::size_t>(peak)], 0.0094, 0.0003);  // the line moves it a little
}

TEST(AnalysePhases, PaperShapedCurveWithoutNoise) {
  const PaperShapedCurve c;
  const PhaseAnalysis r =
      analysePhases(paperDh(), paperShapedSample(c, paperDh(), 0.0, 0.0, 1), pulloutPhaseSettings(0.4));
  ASSERT_TRUE(r.peakFound && r.found12 && r.found23) << r.note;
  // Measured: peak 0.0097 m, dh12 0.0202 m, dh23 0.0790 m.
  EXPECT_NEAR(r.smoothedPeakDh, 0.0094, 0.001);
  EXPECT_NEAR(r.dh12, c.dh12(), 0.001);
  EXPECT_NEAR(r.dh23, c.dh23(), 0.003);
}

TEST(AnalysePhases, PaperShapedCurveWithTheNoiseOfRealRuns) {
  // Noise as on real runs: AR(1) with lag-1 correlation 0.75 (the residuals of a default
  // run's phase-3 fit), sigma 1 % and 3.3 % of the amplitude A (a half run's records
  // scatter by about 5 % of its drop from the peak). Measured over 100 seeds (worst |error|,
  // mean signed error, m): sigma 30: peak 0.0014, dh12 0.0106 (+0.0015), dh23 -0.025/+0.007
  // (-0.0115); sigma 100: 1 seed without dh12, peak 0.0026, dh12 0.034 (+0.0087), dh23
  // -0.037/+0.004 (-0.026). dh23 comes early in noise: the residual curvature of late
  // phase 2 (below 5 % of its maximum from 0.0775 m) is not told from zero there, so phase
  // 3 begins near 0.05 m. sigma 200 with rho 0.75 finds no dh12 on 22 seeds of 100.
  {
    const PaperShapedErrors e = paperShapedErrors(30.0, 0.75, 100);
    EXPECT_EQ(e.missed, 0);
    EXPECT_LT(e.peakDh, 0.002);
    EXPECT_LT(e.dh12, 0.0125);
    EXPECT_LT(std::abs(e.mean12), 0.003);
    EXPECT_LT(e.dh23Early, 0.03);
    EXPECT_LT(e.dh23Late, 0.01);
    EXPECT_NEAR(e.mean23, -0.0115, 0.005);
    EXPECT_NEAR(e.meanRho, 0.72, 0.03);  // what the smoother leaves of rho = 0.75
  }
  {
    const PaperShapedErrors e = paperShapedErrors(100.0, 0.75, 100);
    EXPECT_LE(e.missed, 3);
    EXPECT_LT(e.peakDh, 0.003);
    EXPECT_LT(e.dh12, 0.04);
    EXPECT_LT(std::abs(e.mean12), 0.012);
    EXPECT_LT(e.dh23Early, 0.045);
    EXPECT_LT(e.dh23Late, 0.01);
    EXPECT_NEAR(e.mean23, -0.026, 0.008);
  }
}

}  // namespace
}  // namespace polydem
