// The pullout force curve F(dh): its peak, the three phases by curvature, a linear fit.
//
// Read-only computations on plain vectors (the paper, "Pullout resistance of the plate");
// nothing here touches the engine, so a measured curve from a file and a curve from a run
// are analysed alike. Phases: 1 concave around the peak, 2 convex, 3 linear, located on
// a LOESS smoother (local tricube-weighted quadratics in a window that grows with dh) with
// noise-aware significance tests; the linear fit's errors are HAC (Newey-West, Andrews'
// bandwidth), since DEM force noise is strongly correlated. Every definition, each
// threshold's reason, the rejected alternatives and the validation are in
// docs/analysis.md, "How the force curve is analysed".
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
