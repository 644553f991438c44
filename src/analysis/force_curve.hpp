// The pullout force curve F(dh): its peak, the three phases by curvature, a linear fit.
//
// Read-only computations on plain vectors (the paper, "Pullout resistance
// of the plate"); nothing here touches the engine, so a measured curve from a file and a
// curve from a run are analysed alike.
//
// Phases (paper): phase 1 concave, F'' < 0, around the peak (shear hardening and the
// strong short drop); phase 2 convex, F'' > 0 (the drop slows down); phase 3 linear,
// F'' ~ 0. The paper located the transitions by eye because "derivation would only
// amplify the noise"; here the derivatives come from a smoother, with these definitions:
//
// Smoothing. At every sample x_i a weighted least-squares quadratic
//     F(x) ~ c0 + c1 u + c2 u^2,  u = (x - c)/r,
// is fitted to the samples with |x - c| < r, weights (1 - |u|^3)^3 (tricube, Cleveland
// 1979: LOESS of degree 2), and evaluated at x_i: F = c0 + c1 t + c2 t^2, F' = (c1 +
// 2 c2 t)/r, F'' = 2 c2 / r^2, t = (x_i - c)/r. The window is given in dh (full width
// w = 2r, PhaseSettings::window, default 5 % of the dh range), not in samples, so
// unevenly spaced dh get the same physical resolution everywhere. The window centre c is
// x_i, moved inwards near the ends so that the window always has its full width inside
// the data (the Savitzky-Golay treatment of the ends: the first and last half windows
// share one fit, whose F'' is constant there). A window holding fewer than 5 samples or
// fewer than 3 distinct dh is widened (r grows by 25 % at a time) until it does; the
// count is reported (widenedWindows).
//   Why a local quadratic: it gives F, F' and F'' from one fit, without differencing
//   noisy samples, and reproduces any quadratic exactly, so a constant curvature is
//   measured without bias. Tricube rather than the uniform weights of Savitzky-Golay:
//   with uniform weights the F'' estimate jumps whenever a sample enters or leaves the
//   window, and the sign-change test below would see that jitter; tricube weights go to
//   zero at the window edge, so F''(x) is continuous. Rejected: finite differences of a
//   moving average (two smoothing scales, and F'' is still a difference of noisy values);
//   smoothing splines (the smoothing parameter has no physical unit); global fits of a
//   model curve (they presuppose the phase shapes the analysis is meant to find).
//
// Noise. sigma, the noise of a single sample, is estimated from the residuals F_i -
// Fsmooth_i as 1.4826 * median |residual| (robust against the force spikes of grain
// rearrangements), corrected by sqrt(n / (n - nu)) for what the smoother absorbs (nu =
// sum of the smoother's own weights, the trace of its hat matrix), and floored at 1e-9
// max|F| (rounding). Each F''_i is a fixed linear combination sum_j l_ij F_j, so its
// standard error for independent noise is sigma * |l_i|. DEM force noise is correlated
// (a force drop spans several records), which makes that an underestimate: for AR(1)
// noise of lag-1 autocorrelation rho and weights that vary slowly over the correlation
// length, the variance of sum l_j e_j is sigma^2 |l|^2 (1 + rho)/(1 - rho). rho is
// measured on the residuals (their lag-1 autocorrelation, clamped to [0, 0.9]) and the
// standard errors of the smoothed values (peak test) and curvatures (curvatureError)
// are raised by sqrt((1 + rho)/(1 - rho)); for white noise the factor is about 1.
//
// Window of a pullout (pulloutPhaseSettings). The paper's curve changes on a scale that
// grows with the displacement: the steps I-V it picks are at 0.0005, 0.01, 0.03, 0.075
// and 0.15 m, nearly a geometric progression; the peak is near 0.01 m (about one grain
// diameter and 1.3 % of the plate's depth, the displacement at which the shear band
// dilates), phase 1 ends within the first centimetres, phase 2 near 0.06-0.08 m. One
// window cannot serve both ends: 10 % of a 0.2 m range (0.02 m) averages the whole rise
// and drop of phase 1 into one fit, and a window fine enough for the peak has 30 times
// the curvature noise at phase 3 (it grows as w^-2.5). So the window is half the
// displacement, w = 0.5 dh (a transition at dh is located to about +-25 % of dh), never
// narrower than plateWidth / 800 (0.5 mm on the paper's plate, the dh of step I; where
// that holds fewer than 5 samples the window is widened as always) and never wider than
// plateWidth / 10 (0.04 m, reached at dh = 0.08 m, where the fit range begins: there
// phase 2's weak curvature has to be told from noise). Both bounds scale with the plate,
// as the paper's steps and fit range do in polydem. The persistence spans (convexSpanWindows,
// linearSpanWindows) count in the local window where the stretch starts. Validated on
// the synthetic curve F = F0 + A (dh/dp) exp(1 - dh/dp) - s dh (peak at dp, F'' = 0 at
// 2 dp, |F''| below 5 % of its convex maximum from about 7.75 dp) with dp = 0.01 m and
// AR(1) noise of the level and correlation measured on real runs
// (tests/analysis/test_force_curve.cpp, PaperShapedCurve).
//
// Peak. peakForce/peakDh are the largest raw sample (as in summary.json). The phases are
// anchored at the largest smoothed value, which counts as a peak (peakFound) only when
// it is an interior sample and stands out on both sides of it: the smoothed curve must
// rise to it and fall after it by more than noiseSigmas times the smoothed value's
// standard error. A monotonic or constant curve has no peak, hence no phases.
//
// Transition 1->2 (dh12): the first point after the peak where the smoothed F'' turns
// from negative to positive, located by linear interpolation between the two samples,
// and accepted only if the positive stretch that follows spans at least
// convexSpanWindows windows of dh and it is significant: somewhere in it F'' >
// noiseSigmas * curvatureError, or the rise of F' across it exceeds noiseSigmas times
// its standard error (F' has a noise of order sigma / w^1.5, F'' of sigma / w^2.5, so a
// weak convexity that lasts shows in F' first); otherwise the next crossing is tried. The search starts at
// the first concave sample at or after the peak. Persistence and significance keep noise from producing an
// early crossing.
//
// Transition 2->3 (dh23): the first point after dh12 from which
//     |F''| <= band = max(linearTolerance * curvatureScale, noiseSigmas * curvatureError)
// holds without a break over at least linearSpanWindows windows of dh (counted from the
// stretch's start) and over that span F' changes by no more than linearTolerance *
// curvatureScale * span or noiseSigmas times the change's standard error (a weak but
// steady curvature, lost pointwise in the noise of F'', still moves F'), where
// curvatureScale is the largest smoothed F'' after dh12 (the convex phase's curvature),
// located by interpolating |F''| - band between the last sample outside the band and
// the first inside. The relative term makes the definition independent of the units
// and size of the curve; the noise term means "not distinguishable from zero". A
// minimum span rather than "for the rest of the curve": late force events (clogging and
// avalanching, paper section "Anatomy of the flow") would otherwise push dh23 to the end.
// noiseSigmas = 4 rather than 3: the smoothed F'' is a correlated random process, and a
// span of two windows gives it several chances to leave a 3-sigma band; on the noisy
// synthetic curve of the tests (sigma = 0.2 N, 200 seeds) 3 sigmas pushed dh23 more than
// one window late in 4 seeds (up to 3 windows), 4 sigmas in none; 5 sigmas only moved
// the mean dh23 earlier (-0.4 mm at 4, -1.2 mm at 5).
//
// Resolution: a transition is smeared over about one window. On the synthetic curve of
// tests/analysis/test_force_curve.cpp (1000 samples over 0.25 m, default settings) dh12
// and dh23 come out 0.04 and 0.08 window late without noise; with noise of 2e-4 of the
// peak the largest errors over 200 seeds are 0.05 and 0.19 window; noise of 1 % of the
// peak needs a window of 20 % of the range and then gives 0.07 and 0.24 window. The
// curvature noise grows as sigma / w^2.5, so noisier curves need wider windows. On a
// default-preset pullout.csv (1000 records, noise about 4 % of the peak) the answers
// still moved with the window (5, 10, 20, 30 % of the range gave different or no
// transitions): there, read them together with a plot of the curve and of F''.
//
// Linear fit: ordinary least squares over xLo <= x <= xHi. The residuals of a DEM curve
// are strongly correlated (a force drop spans many records: on a default-preset run the
// lag-1 autocorrelation is about 0.8, so 601 samples carry the information of about 65),
// and the textbook errors s/sqrt(Sxx), s*sqrt(1/n + mean(x)^2/Sxx), s^2 = SSR/(n-2), are
// then about 3 times too small. They are kept (olsSlopeError, olsInterceptError); the
// reported errors are heteroskedasticity-and-autocorrelation consistent (HAC):
//     Var(theta) = (Z'Z)^-1 S (Z'Z)^-1 n/(n-2),  Z = [1, x - mean x],
//     S = sum_{l < B} (1 - l/B) (Gamma_l + Gamma_l'),  Gamma_l = sum_t g_t g_{t-l}',
//     g_t = u_t (1, x_t - mean x)
// (Newey and West 1987, Bartlett kernel), the samples taken in the order given (the order
// of acquisition). The bandwidth B is Andrews' (1991) AR(1) plug-in for the Bartlett
// kernel, B = 1.1447 (alpha n)^(1/3), alpha = 4 rho^2 / ((1 - rho)^2 (1 + rho)^2), rho
// the lag-1 regression coefficient of the slope's score (x_t - mean x) u_t: it grows
// with the correlation (B about 25 at rho = 0.8 and n = 601, near 0 for white noise,
// where the estimate is White's). Why not a fixed rule such as Newey-West's 4 (n/100)^(2/9)
// = 6 lags at n = 601: with weights 1 - l/7 up to lag 6 it keeps only 4.5 of the
// 1 + 2 sum 0.8^l = 9 the noise variance is inflated by, and the error would still be
// 30 % low. Rejected: a moving-block bootstrap (random, so the error of a run would
// change with a seed, and it needs a block length chosen by the same kind of rule);
// pre-whitening (Andrews and Monahan 1992: less bias at strong correlation, but a
// second model to explain). Measured on a line plus AR(1) noise, 601 samples, 400 seeds
// (mean reported slope error / scatter of the slopes): rho = 0.8: HAC 0.84, OLS 0.335;
// rho = 0.5: 0.92 and 0.58; rho = 0.9: 0.76 and 0.23; rho = 0: 1.00 and 1.01 (HAC within
// 1 % of OLS). The remaining shortfall at strong correlation is the kernel's truncation
// and the residuals' own detrending, both of order B/n; the intercept errors behave
// alike (tests/analysis/test_force_curve.cpp).
// residualLag1Autocorrelation is sum u_t u_{t-1} / sum u_t^2 and effectiveSamples
// n (1 - rho)/(1 + rho) with that rho clamped to [0, 1] (the number of independent
// samples with the same variance of the mean for AR(1) noise). The paper's range is dh
// in [0.08, 0.2] m for its 0.4 m plate; paperLinearFitRange scales it.
//
// Errors: empty input, size mismatch, non-finite values, decreasing dh and bad settings
// throw std::invalid_argument (a programming error of the caller); curves too short or
// too flat for an answer give found flags false and a note. A bad file is an
// AnalysisInputError naming the file, the line and the reason.
#pragma once

#include <polydem/error.hpp>

#include <cstddef>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace polydem {

/// A user error in an input file of the analysis (message: "file:line: reason").
class AnalysisInputError : public UserError {
 public:
  using UserError::UserError;
};

struct ForceCurve {
  std::vector<double> dh;     ///< m, plate displacement, non-decreasing
  std::vector<double> force;  ///< N, resistance (pullout.csv's force_y_N)
  std::string dhColumn;       ///< the header names the values were read from (dh_mm, force_kN)
  std::string forceColumn;
  std::string dhUnit = "m";  ///< the unit the file gave dh in (converted to m above)
  std::string forceUnit = "N";
  double dhToMetres = 1.0;  ///< the file's dh unit in m, to quote values in the file's units
  double forceToNewtons = 1.0;
};

/// The two columns of a wider file to read (`analyze --columns DH,FORCE`), by header
/// name; empty: polydem's pullout.csv or a file of two columns.
struct ForceCsvColumns {
  std::string dh;
  std::string force;
};

/// "dh in m, cm, mm or um; force in N, kN or mN": the units readForceCsv knows, for
/// messages and help texts.
std::string forceCsvUnits();

/// Reads a force curve from CSV. The first row that is neither blank nor a comment
/// ('#') must be a header naming the columns with their units: a file of numbers alone
/// is refused (its units would be a guess). The columns read are `columns` when given,
/// else polydem's pullout.csv's dh_m and force_y_N (other columns ignored), else the two
/// columns of a two-column file; a wider file needs `columns`. The delimiter is the
/// header's: ';', a tab or ',' (in that order of precedence), else runs of blanks.
/// CRLF line ends are accepted.
/// Units: a header name's unit is in trailing brackets ("dh [mm]") or else what follows
/// its last '_' (dh_mm, force_kN): dh in m, cm, mm or um, force in N, kN or mN; values
/// are converted to m and N. Messages quote values as the file writes them. Throws
/// AnalysisInputError (naming the file, the line and the reason) for an unreadable file,
/// a missing header, a column not found, a name without a unit or with one it does not
/// know, no data rows, a row with the wrong number of fields, a value that is not a
/// finite number (a decimal comma is named as such), or dh decreasing.
ForceCurve readForceCsv(const std::filesystem::path& path, const ForceCsvColumns& columns = {});
/// The same for text in memory; `source` names it in messages.
ForceCurve parseForceCsv(std::string_view text, const std::string& source,
                         const ForceCsvColumns& columns = {});

struct LinearFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double slope = kNaN;           ///< a in F = a*dh + b (N/m)
  double intercept = kNaN;       ///< b (N)
  double slopeError = kNaN;      ///< standard error of a, HAC (Newey-West, header comment)
  double interceptError = kNaN;  ///< standard error of b, HAC
  std::size_t points = 0;        ///< samples in [xLo, xHi]
  double residualStd = kNaN;     ///< s = sqrt(SSR / (points - 2))
  double olsSlopeError = kNaN;   ///< s / sqrt(Sxx): right only for uncorrelated noise
  double olsInterceptError = kNaN;
  double residualLag1Autocorrelation = kNaN;  ///< sum u_t u_{t-1} / sum u_t^2
  double effectiveSamples = kNaN;             ///< points (1 - rho)/(1 + rho), rho clamped to [0, 1]
  double hacBandwidth = kNaN;                 ///< B of the Bartlett weights 1 - l/B (Andrews' AR(1) rule)
  std::size_t hacLags = 0;                    ///< largest lag with a non-zero weight
  /// points >= 3 with distinct x: everything above is defined. With exactly two
  /// distinct x only slope and intercept are (the line through them).
  bool valid = false;
};

/// Least-squares line y = slope*x + intercept through the samples with xLo <= x <= xHi
/// (x need not be sorted; the samples' order is taken as the order of acquisition for
/// the autocorrelation of the residuals). Throws std::invalid_argument for empty or
/// mismatched vectors, non-finite values, or xLo > xHi.
LinearFit fitLine(const std::vector<double>& x, const std::vector<double>& y, double xLo, double xHi);

/// How fit's errors were computed, for summary.json: "newey-west bartlett, andrews ar(1)
/// bandwidth B (L lags)", or "none" for an invalid fit.
std::string fitErrorMethod(const LinearFit& fit);

struct DhRange {
  double lo = 0.0;  ///< m
  double hi = 0.0;  ///< m
};

/// The paper's plate and its linear-fit range (m), which paperLinearFitRange scales.
inline constexpr double kPaperPlateWidth = 0.4;
inline constexpr double kPaperFitLo = 0.08;
inline constexpr double kPaperFitHi = 0.2;

/// The paper's linear-fit range dh in [kPaperFitLo, kPaperFitHi], scaled by plateWidth /
/// kPaperPlateWidth.
DhRange paperLinearFitRange(double plateWidth);

struct PhaseSettings {
  double window = 0.0;           ///< m, full width of the local fit; <= 0: windowFraction of the dh range
  double windowFraction = 0.05;  ///< used when window <= 0; in (0, 1)
  /// > 0: the window grows with the displacement, w(dh) = clamp(windowGrowth (dh - dh_0),
  /// window, maxWindow) (needs window > 0 and maxWindow >= window); 0: one window.
  double windowGrowth = 0.0;
  double maxWindow = 0.0;          ///< m, the growing window's largest full width
  double linearTolerance = 0.05;   ///< |F''| below this fraction of the convex phase's F'' counts as linear
  double noiseSigmas = 4.0;        ///< standard errors that make a curvature or a peak significant
  double convexSpanWindows = 0.5;  ///< windows of dh that F'' > 0 must last after dh12
  double linearSpanWindows = 2.0;  ///< windows of dh that |F''| <= band must last after dh23
};

struct PhaseAnalysis {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double peakForce = kNaN;          ///< N, largest raw sample
  double peakDh = kNaN;             ///< m, its dh (the first, if tied)
  double smoothedPeakForce = kNaN;  ///< N, largest smoothed value
  double smoothedPeakDh = kNaN;     ///< m
  bool peakFound = false;           ///< the smoothed maximum is an interior, significant peak
  double dh12 = kNaN;               ///< m, transition concave -> convex
  double dh23 = kNaN;               ///< m, transition convex -> linear
  bool found12 = false;
  bool found23 = false;
  double window = kNaN;       ///< m, full width of the window used (the smallest, if it grows)
  double maxWindow = kNaN;    ///< m, the largest full width used (= window for one window)
  double windowGrowth = 0.0;  ///< the settings' windowGrowth (0: one window)
  double noiseStd = kNaN;     ///< N, estimated noise of one sample
  /// Lag-1 autocorrelation of the residuals F - Fsmooth, and the factor
  /// sqrt((1 + rho)/(1 - rho)) (rho clamped to [0, 0.9]) by which the standard errors of
  /// the smoothed values and curvatures are raised for it (header comment, "Noise").
  double noiseLag1Autocorrelation = kNaN;
  double noiseCorrelationFactor = kNaN;
  double curvatureScale = kNaN;    ///< N/m^2, largest smoothed F'' after dh12
  std::size_t widenedWindows = 0;  ///< windows widened to hold enough samples
  /// Per sample, aligned with the input; empty when the curve is too short to smooth.
  std::vector<double> smoothed;        ///< N
  std::vector<double> slope;           ///< N/m, F'
  std::vector<double> curvature;       ///< N/m^2, F''
  std::vector<double> curvatureError;  ///< N/m^2, standard error of F'' for independent noise
  std::string note;                    ///< why something was not found; empty when peak, dh12 and dh23 were
};

/// The peak and the phases of F(dh) as defined in the header comment. dh must be
/// non-decreasing (uneven spacing and repeated values are fine). Throws
/// std::invalid_argument for empty or mismatched vectors, non-finite values, decreasing
/// dh or settings out of range; a degenerate curve gives found flags false and a note.
PhaseAnalysis analysePhases(const std::vector<double>& dh, const std::vector<double>& force,
                            const PhaseSettings& settings = {});

/// The pullout's smoothing window (header comment, "Window of a pullout"): this fraction
/// of the displacement, between plateWidth / kPulloutMinWindowDivisor and plateWidth /
/// kPulloutMaxWindowDivisor. Named so that help texts quote what the code uses.
inline constexpr double kPulloutWindowGrowth = 0.5;
inline constexpr double kPulloutMinWindowDivisor = 800.0;
inline constexpr double kPulloutMaxWindowDivisor = 10.0;

/// The smoothing of a pullout's force curve, from the physics of the pullout (header
/// comment, "Window of a pullout"): a window growing with dh, half the displacement
/// (windowGrowth 0.5), between plateWidth / 800 and plateWidth / 10 (0.0005 and 0.04 m
/// for the paper's 0.4 m plate). windowFraction > 0 asks instead for one window of that
/// fraction of the dh range (analysis.smoothing_window_fraction).
PhaseSettings pulloutPhaseSettings(double plateWidth, double windowFraction = 0.0);

/// The force-curve results a run reports: phases, and the phase-3 linear fit.
struct ForceCurveReport {
  PhaseAnalysis phases;
  LinearFit fit;
  DhRange fitRange;
};

/// Phases of F(dh) with `settings` (for a pullout: pulloutPhaseSettings) and the linear
/// fit over `fitRange`.
ForceCurveReport analyseForceCurve(const std::vector<double>& dh, const std::vector<double>& force,
                                   DhRange fitRange, const PhaseSettings& settings);

}  // namespace polydem
