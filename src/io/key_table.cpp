#include "io/key_table.hpp"

#include "scenario/time_step.hpp"

#include <sys/stat.h>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace polydem {
namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

/// The part of a key's name after its table: "mu" of "contact.mu" and of "contact[0].mu".
std::string leafOf(const std::string& name) {
  const std::size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(dot + 1);
}

}  // namespace

std::string describe(const Range& r) {
  std::string s;
  if (std::isfinite(r.min)) s += (r.minExclusive ? "> " : ">= ") + formatTomlDouble(r.min);
  if (std::isfinite(r.max)) s += (s.empty() ? "<= " : " and <= ") + formatTomlDouble(r.max);
  return s.empty() ? "finite" : s;
}

std::string singleQuoted(const std::string& text) { return "'" + text + "'"; }

/// std::to_chars without a precision: 0.005, 2.5e-06, 0.30000000000000004, 5e-324, so
/// run.toml and messages show the value that was written, not the 17-digit expansion.
std::string formatTomlDouble(double value) {
  char buffer[40];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  std::string text(buffer, error == std::errc() ? end : buffer);
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";  // TOML float, not integer
  return text;
}

std::string tomlBasicString(const std::string& text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof(escape), "\\u%04x", c);
      out += escape;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string didYouMean(const std::string& unknown, const std::vector<std::string>& known) {
  std::string best;
  std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
  const std::string unknownLeaf = leafOf(unknown);
  for (const std::string& name : known) {
    std::size_t d = editDistance(unknown, name);
    // The right key in the wrong table ("mu" for "contact.mu") is a near miss too.
    if (name != unknown && leafOf(name) == unknownLeaf) d = std::min<std::size_t>(d, 1);
    if (d < bestDistance) bestDistance = d, best = name;
  }
  if (!best.empty() && bestDistance <= std::max<std::size_t>(3, unknown.size() / 3))
    return "; did you mean " + singleQuoted(best) + "?";
  return "";
}

std::string position(const toml::source_region& region, const std::string& source) {
  const std::string file = region.path && !region.path->empty() ? *region.path : source;
  if (file.rfind("--set ", 0) == 0) return file;  // one value on the command line: no line to name
  return file + ":" + std::to_string(region.begin.line) + ":" + std::to_string(region.begin.column);
}

toml::table parseTomlText(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(position(e.source(), source) + ": not valid TOML: " + std::string(e.description()));
  }
}

std::string readConfigFile(const std::string& path, const std::string& kind) {
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode))
    throw ConfigError(path + ": is a directory, not a " + kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open the " + kind);
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path + ": cannot read the " + kind);
  return text.str();
}

Override parseOverride(std::string_view assignment) {
  const std::size_t equals = assignment.find('=');
  if (equals == std::string_view::npos)
    throw ConfigError("--set " + std::string(assignment) + ": expected key=value");
  auto trimmed = [](std::string_view s) {
    const std::size_t first = s.find_first_not_of(" \t");
    if (first == std::string_view::npos) return std::string();
    return std::string(s.substr(first, s.find_last_not_of(" \t") - first + 1));
  };
  Override o;
  o.name = trimmed(assignment.substr(0, equals));
  const std::string value = trimmed(assignment.substr(equals + 1));
  const std::string source = "--set " + o.name;
  try {
    o.holder = toml::parse("value = " + value, source);
  } catch (const toml::parse_error&) {
    o.holder = parseTomlText("value = " + tomlBasicString(value), source);  // a bare word is a string
  }
  return o;
}

std::string outOfRangeMessage(const std::string& name, double value, const Range& range) {
  return "key " + singleQuoted(name) + " = " + formatTomlDouble(value) + " is out of range: it must be " +
         describe(range);
}

void checkStableTimeStep(const std::string& key, double dt, double lightestMass,
                         const std::string& lightestGrain, double youngModulus) {
  const double bound = stableTimeStep(lightestMass, youngModulus);
  if (dt <= bound) return;
  throw ConfigError(
      "key " + singleQuoted(key) + " = " + formatTomlDouble(dt) + " s is above the stable bound " +
      formatTomlDouble(bound) + " s = sqrt(m_min / Y) for the lightest grain (" +
      (lightestGrain.empty() ? "" : lightestGrain + ", ") + "m_min = " + formatTomlDouble(lightestMass) +
      " kg) and the stiffest contact (Y = " + formatTomlDouble(youngModulus) + " N/m)");
}

const KeyTable<GrainShapeSettings>& grainShapeKeys() {
  using G = GrainShapeSettings;
  static const KeyTable<GrainShapeSettings> keys({
      makeKey("min_corners", &G::minCorners, "", "fewest corners", {3, kMaxPolygonCorners}),
      makeKey("max_corners", &G::maxCorners, "", "most corners", {3, kMaxPolygonCorners}),
      makeKey("mean_radius", &G::meanRadius, "m", "r_mean", kPositive),
      makeKey("radius_spread", &G::radiusSpread, "", "circum-radius uniform in [1-s, 1+s] r_mean",
              {0.0, 0.9}),
      makeChoiceKey<G>(
          "shape", [](auto& g) -> auto& { return g.rule; },
          std::vector<std::pair<std::string, GrainShapeRule>>{
              {"ellipse", GrainShapeRule::Ellipse}, {"random-angles", GrainShapeRule::RandomAngles}},
          "corner placement: \"ellipse\" (the authors' rule) or \"random-angles\" (corners at random "
          "angles)"),
  });
  return keys;
}

namespace {

Key<ContactParams> tangentialLawKey() {
  Key<ContactParams> key = makeChoiceKey<ContactParams>(
      "tangential_law", [](auto& c) -> auto& { return c.tangentialLaw; },
      std::vector<std::pair<std::string, TangentialLawKind>>{
          {"cundall-strack", TangentialLawKind::CundallStrack},
          {"haff-werner", TangentialLawKind::HaffWerner}},
      "\"cundall-strack\" (a spring S with c_t damping, capped at mu F_N) or \"haff-werner\" (F_T = "
      "-min(gamma_t |v_t|, mu F_N) sign(v_t), no spring)");
  key.rangeText = "\"cundall-strack\", \"haff-werner\"";
  return key;
}

Key<ContactParams> tangentialViscosityKey() {
  Key<ContactParams> key = makeKey(
      "tangential_viscosity", &ContactParams::viscous, &HaffWernerTangentialLaw::Params::viscosity, "N s/m^2",
      "gamma_t of the haff-werner law (> 0 with it; unused by cundall-strack)", kNonNegative);
  const auto range = key.check;
  key.check = [range](const ContactParams& c, const std::string& shown) {
    range(c, shown);
    if (c.tangentialLaw == TangentialLawKind::HaffWerner && !(c.viscous.viscosity > 0.0))
      throw ConfigError("key " + singleQuoted(shown) +
                        " = 0: tangential_law = \"haff-werner\" needs a positive viscosity gamma_t (its "
                        "force is gamma_t |v_t| below the Coulomb limit)");
  };
  return key;
}

}  // namespace

const KeyTable<ContactParams>& contactLawKeys() {
  using N = OverlapAreaNormalLaw::Params;
  using T = CundallStrackTangentialLaw::Params;
  // Every key of the law may change on resume, in a pullout and a scene alike: the state
  // holds the bodies and the contacts' history, not the law (the run says it changed).
  static const KeyTable<ContactParams> keys = resumableAll<ContactParams>({
      makeKey("youngs_modulus", &ContactParams::normal, &N::youngModulus, "N/m", "Y", kPositive),
      makeKey("damping", &ContactParams::normal, &N::damping, "", "gamma", kNonNegative),
      makeKey("mu", &ContactParams::tangential, &T::friction, "",
              "friction coefficient (the pullout's: during the pull)", kNonNegative),
      makeKey("tangential_stiffness_ratio", &ContactParams::tangential, &T::stiffnessRatio, "", "k_t / Y",
              kNonNegative),
      makeKey("tangential_damping", &ContactParams::tangential, &T::tangentialDamping, "",
              "c_t in F_T = S - c_t sqrt(k_t m_t) v_t", kNonNegative),
      addedLater(tangentialLawKey()),
      addedLater(tangentialViscosityKey()),
  });
  return keys;
}

const KeyTable<AnalysisConfig>& analysisKeys() {
  using A = AnalysisConfig;
  // What a run's records are analysed with: changeable on resume and by analyze --set.
  static const KeyTable<AnalysisConfig> keys = resumableAll<AnalysisConfig>({
      makeKey("field_steps_dh", &A::fieldStepsDh, "m",
              "dh of the field steps I, II, ...; [] = the paper's, scaled by plate width / 0.4 m", kPositive),
      makeKey("smoothing_window_fraction", &A::smoothingWindowFraction, "",
              "one LOESS window of the phase detection as a fraction of the dh range; 0 = the "
              "window that grows with dh "
              "(0.5 dh, from plate width / 800 to plate width / 10)",
              {0.0, 0.5, false}),
      makeKey("box_side", &A::boxSide, "m",
              "side of the sampling boxes 1, 2, 3 (b twice as wide; c spans the plate's top between box 2 "
              "and its mirror image); 0 = the paper's 0.1 m scaled by plate width / 0.4 m",
              {0.0, 1e3, false}),
      addedLater(makeKey("porosity_width", &A::porosityWidth, "m",
                         "side of the window the porosity field is coarse-grained over (cells of one mean "
                         "grain radius, the plate masked); 0 = three mean grain diameters",
                         {0.0, 1e3, false})),
  });
  return keys;
}

}  // namespace polydem
