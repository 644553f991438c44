// The configuration loader (io/config_toml): the resolved run.toml reproduces the
// configuration exactly, every preset is valid, and every bad input is a ConfigError
// whose message names the key (and, for file input, the file and line).
#include "io/config_toml.hpp"
#include "io/presets.hpp"
#include "scenario/pullout.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>

namespace polydem {
namespace {

/// EXPECT_CONTAINS(text, part) / EXPECT_NOT_CONTAINS: substring checks that print both.
::testing::AssertionResult contains(const char* textExpr, const char* partExpr, const std::string& text,
                                    const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << textExpr << " does not contain " << partExpr << "\n  text: " << text << "\n  part: " << part;
}
::testing::AssertionResult lacks(const char* textExpr, const char* partExpr, const std::string& text,
                                 const std::string& part) {
  if (text.find(part) == std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << textExpr << " contains " << partExpr << "\n  text: " << text;
}
#define EXPECT_CONTAINS(text, part) EXPECT_PRED_FORMAT2(contains, text, part)
#define EXPECT_NOT_CONTAINS(text, part) EXPECT_PRED_FORMAT2(lacks, text, part)

PulloutConfig preset(const std::string& name) {
  const auto config = presetConfig(name);
  if (!config) throw std::runtime_error("no preset " + name);
  return *config;
}

/// The message of the ConfigError `f` throws; a test failure when it throws none.
template <class F>
std::string configErrorOf(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a ConfigError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected a ConfigError, nothing was thrown";
  return "";
}

std::string parseError(const std::string& text, const PulloutConfig& base = preset("tiny")) {
  return configErrorOf([&] { parseConfig(text, "job.toml", base); });
}

std::string validateError(const PulloutConfig& config) {
  return configErrorOf([&] { validateConfig(config); });
}

std::uint64_t bits(double value) { return std::bit_cast<std::uint64_t>(value); }

// ---------------------------------------------------------------------------------
// Round trip and presets

class PresetRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(PresetRoundTrip, ParseOfWriteReproducesThePresetExactly) {
  const PulloutConfig original = preset(GetParam());
  const std::string written = writeConfig(original);
  // Parsed onto a base that differs in almost every key (the struct defaults are the
  // paper's; tiny differs from those), so a key that writeConfig forgets shows up.
  for (const PulloutConfig& base : {PulloutConfig{}, preset("tiny"), preset("paper")}) {
    const PulloutConfig parsed = parseConfig(written, "run.toml", base);
    EXPECT_EQ(writeConfig(parsed), written);
    EXPECT_EQ(parsed.run.preset, original.run.preset);
    EXPECT_EQ(parsed.run.seed, original.run.seed);
    EXPECT_EQ(bits(parsed.contact.tangential.friction), bits(original.contact.tangential.friction));
    EXPECT_EQ(bits(parsed.contact.normal.youngModulus), bits(original.contact.normal.youngModulus));
    EXPECT_EQ(bits(parsed.contact.tangential.stiffnessRatio),
              bits(original.contact.tangential.stiffnessRatio));
    EXPECT_EQ(bits(parsed.time.dt), bits(original.time.dt));
    EXPECT_EQ(bits(parsed.box.width), bits(original.box.width));
    EXPECT_EQ(bits(parsed.plate.velocity), bits(original.plate.velocity));
    EXPECT_EQ(bits(parsed.pull.recordInterval), bits(original.pull.recordInterval));
    EXPECT_EQ(bits(parsed.output.checkpointInterval), bits(original.output.checkpointInterval));
    EXPECT_EQ(parsed.grains.minCorners, original.grains.minCorners);
    EXPECT_EQ(parsed.grains.maxCorners, original.grains.maxCorners);
    EXPECT_EQ(parsed.deposition.grainsBelow, original.deposition.grainsBelow);
    EXPECT_EQ(parsed.deposition.grainsAbove, original.deposition.grainsAbove);
  }
}

TEST_P(PresetRoundTrip, PresetIsValidAndNamesItself) {
  const PulloutConfig config = preset(GetParam());
  EXPECT_NO_THROW(validateConfig(config));
  EXPECT_EQ(config.run.preset, GetParam());
}

INSTANTIATE_TEST_SUITE_P(Presets, PresetRoundTrip, ::testing::Values("tiny", "default", "half", "paper"));

TEST(Presets, ListedPresetsAreExactlyTheKnownOnes) {
  std::vector<std::string> names;
  for (const PresetInfo& p : presets()) {
    names.push_back(p.name);
    EXPECT_TRUE(presetConfig(p.name).has_value()) << p.name;
    EXPECT_FALSE(p.summary.empty()) << p.name;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"tiny", "default", "half", "paper"}));
  EXPECT_FALSE(presetConfig("nope").has_value());
  EXPECT_FALSE(presetConfig("").has_value());
}

// A preset is a table of overrides on the defaults (the paper's setup): every key whose
// value differs from the default is one its table sets, and the paper changes only what
// the paper leaves open (the box width and the grain counts).
TEST(Presets, EachIsATableOfOverridesOnTheDefaults) {
  const auto defaults = configValues(PulloutConfig{});
  for (const PresetInfo& p : presets()) {
    const auto values = configValues(*presetConfig(p.name));
    ASSERT_EQ(values.size(), defaults.size());
    std::vector<std::string> changed;
    for (std::size_t i = 0; i < values.size(); ++i)
      if (values[i].second != defaults[i].second) changed.push_back(values[i].first);
    for (const std::string& key : changed) {
      const std::string name = key.substr(key.find('.') + 1);
      EXPECT_NE(p.overrides.find("\n" + name + " = "), std::string::npos) << p.name << ": " << key;
    }
    if (p.name == "paper") {
      EXPECT_EQ(changed, (std::vector<std::string>{"run.preset", "box.width", "deposition.grains_below",
                                                   "deposition.grains_above"}));
    }
  }
}

TEST(RoundTrip, AwkwardDoublesSurviveExactly) {
  PulloutConfig c = preset("tiny");
  c.contact.tangential.friction = 0.1 + 0.2;  // 0.30000000000000004
  c.contact.normal.damping = 1.0 / 3.0;
  c.plate.velocity = -0.0;    // sign of zero is kept
  c.grains.density = 5e-324;  // smallest subnormal
  c.box.wallThickness = 1e300;
  c.contact.normal.youngModulus = 123456789.0;  // integral value, must stay a TOML float
  c.deposition.relaxTime = 0.0;
  c.run.seed = std::numeric_limits<std::int64_t>::max();
  const PulloutConfig parsed = parseConfig(writeConfig(c), "run.toml", PulloutConfig{});
  EXPECT_EQ(bits(parsed.contact.tangential.friction), bits(c.contact.tangential.friction));
  EXPECT_EQ(bits(parsed.contact.normal.damping), bits(c.contact.normal.damping));
  EXPECT_EQ(bits(parsed.plate.velocity), bits(-0.0));
  EXPECT_EQ(bits(parsed.grains.density), bits(c.grains.density));
  EXPECT_EQ(bits(parsed.box.wallThickness), bits(c.box.wallThickness));
  EXPECT_EQ(bits(parsed.contact.normal.youngModulus), bits(c.contact.normal.youngModulus));
  EXPECT_EQ(bits(parsed.deposition.relaxTime), bits(0.0));
  EXPECT_EQ(parsed.run.seed, c.run.seed);
  EXPECT_EQ(writeConfig(parsed), writeConfig(c));
}

TEST(RoundTrip, NumbersAreWrittenInTheirShortestExactForm) {
  // Shortest text that reads back bit for bit (std::to_chars): 0.1 is "0.1", not
  // 0.10000000000000001; the awkward values still survive exactly.
  const double values[] = {0.1,  1.0 / 3.0, 2.5e-6, 1e-300,      5e-324, 2.2250738585072009e-308,
                           -0.0, 0.1 + 0.2, 1e22,   123456789.0, 0.005,  std::numeric_limits<double>::max()};
  const char* shortest[] = {
      "0.1",  "0.3333333333333333",  "2.5e-06", "1e-300",      "5e-324", "2.225073858507201e-308",
      "-0.0", "0.30000000000000004", "1e+22",   "123456789.0", "0.005",  "1.7976931348623157e+308"};
  for (std::size_t i = 0; i < std::size(values); ++i) {
    EXPECT_EQ(formatTomlDouble(values[i]), shortest[i]) << i;
    PulloutConfig c = preset("tiny");
    c.contact.normal.damping = values[i];
    const PulloutConfig parsed = parseConfig(writeConfig(c), "run.toml", PulloutConfig{});
    EXPECT_EQ(bits(parsed.contact.normal.damping), bits(values[i])) << shortest[i];
  }
}

TEST(RoundTrip, PresetRunTomlHasShortNumbersAndSpacedComments) {
  for (const char* name : {"default", "tiny", "half", "paper"}) {
    const std::string written = writeConfig(preset(name));
    if (std::string(name) == "default") {
      EXPECT_NE(written.find("\ndt = 2.5e-06 "), std::string::npos) << written;
    }
    // The 17-digit expansion of a short decimal shows as a run of 0s or 9s (0.2 was
    // 0.20000000000000001); a value such as 2/7 keeps its 16 digits.
    EXPECT_FALSE(std::regex_search(written, std::regex("0000000|9999999"))) << name << ":\n" << written;
    std::istringstream lines(written);
    std::string line;
    while (std::getline(lines, line)) {
      const std::size_t hash = line.find('#');
      if (hash == std::string::npos || hash == 0) continue;
      EXPECT_EQ(line[hash - 1], ' ') << name << ": " << line;
    }
  }
}

TEST(RoundTrip, StringsWithQuotesAndBackslashesSurvive) {
  PulloutConfig c = preset("tiny");
  for (const std::string label :
       {"my \"special\" run", "C:\\runs\\a", "tab\there", "line\nbreak", "ümlaut"}) {
    c.run.preset = label;
    const std::string written = writeConfig(c);
    PulloutConfig parsed;
    ASSERT_NO_THROW(parsed = parseConfig(written, "run.toml", PulloutConfig{})) << written;
    EXPECT_EQ(parsed.run.preset, label);
    EXPECT_EQ(writeConfig(parsed), written);
  }
}

TEST(RoundTrip, EveryKeyIsWrittenOnceAndAcceptedBack) {
  const PulloutConfig tiny = preset("tiny");
  const std::string written = writeConfig(tiny);
  const std::vector<std::string> names = configKeys();
  ASSERT_GE(names.size(), 20u);
  EXPECT_NE(std::find(names.begin(), names.end(), "contact.mu"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "time.dt"), names.end());
  for (const std::string& name : names) {
    const std::string table = name.substr(0, name.find('.'));
    const std::string leaf = name.substr(name.find('.') + 1);
    // The key's line "leaf = value   # help" follows its "[table]" header.
    const std::size_t header = written.find("\n[" + table + "]\n");
    ASSERT_NE(header, std::string::npos) << name;
    const std::size_t line = written.find("\n" + leaf + " = ", header);
    ASSERT_NE(line, std::string::npos) << name;
    const std::size_t valueBegin = line + 1 + leaf.size() + 3;
    std::string value = written.substr(valueBegin, written.find('#', valueBegin) - valueBegin);
    value.erase(value.find_last_not_of(' ') + 1);
    // Writing the key back through --set leaves the configuration as it was.
    PulloutConfig overridden = tiny;
    ASSERT_NO_THROW(applyOverride(overridden, name + "=" + value)) << name << "=" << value;
    EXPECT_EQ(writeConfig(overridden), written) << name;
  }
}

TEST(RoundTrip, AbsentKeysKeepTheBase) {
  const PulloutConfig tiny = preset("tiny");
  const PulloutConfig parsed = parseConfig("[contact]\nmu = 0.25\n", "job.toml", tiny);
  PulloutConfig expected = tiny;
  expected.contact.tangential.friction = 0.25;
  EXPECT_EQ(writeConfig(parsed), writeConfig(expected));
  EXPECT_EQ(writeConfig(parseConfig("", "empty.toml", tiny)), writeConfig(tiny));
  // Dotted keys and integers for floats are ordinary TOML.
  const PulloutConfig dotted = parseConfig("contact.mu = 1\ntime.dt = 2e-6\n", "job.toml", tiny);
  EXPECT_EQ(dotted.contact.tangential.friction, 1.0);
  EXPECT_EQ(dotted.time.dt, 2e-6);
}

// output.vtk_format: binary by default, "ascii" on request, another word refused; a
// run.toml written before the key existed (without it) still loads, as binary, while a
// run.toml missing any older key is refused as cut short.
TEST(VtkFormatKey, DefaultsToBinaryAndOldRunTomlWithoutItResumes) {
  const PulloutConfig tiny = preset("tiny");
  EXPECT_EQ(tiny.output.vtkFormat, VtkFormat::Binary);
  EXPECT_EQ(parseConfig("[output]\nvtk_format = \"ascii\"\n", "job.toml", tiny).output.vtkFormat,
            VtkFormat::Ascii);
  EXPECT_CONTAINS(parseError("[output]\nvtk_format = \"zlib\"\n"),
                  "key 'output.vtk_format' = \"zlib\" must be one of \"binary\", \"ascii\"");
  PulloutConfig ascii = tiny;
  ascii.output.vtkFormat = VtkFormat::Ascii;
  const std::string written = writeConfig(ascii);
  EXPECT_CONTAINS(written, "vtk_format = \"ascii\"");
  EXPECT_EQ(parseResolvedConfig(written, "run.toml").output.vtkFormat, VtkFormat::Ascii);

  const std::regex line("\nvtk_format = [^\n]*");
  const std::string old = std::regex_replace(written, line, "");
  ASSERT_EQ(old.find("vtk_format"), std::string::npos);
  EXPECT_EQ(parseResolvedConfig(old, "run.toml").output.vtkFormat, VtkFormat::Binary);
  const std::string cut = std::regex_replace(written, std::regex("\nsnapshot_interval = [^\n]*"), "");
  EXPECT_CONTAINS(configErrorOf([&] { parseResolvedConfig(cut, "run.toml"); }), "'output.snapshot_interval'");
}

TEST(PresetNamedIn, ReadsRunPreset) {
  EXPECT_EQ(presetNamedIn("[run]\npreset = \"tiny\"\n", "job.toml"), "tiny");
  EXPECT_EQ(presetNamedIn("[contact]\nmu = 0.3\n", "job.toml"), "");
  const std::string message = configErrorOf([] { presetNamedIn("[run]\npreset = 3\n", "job.toml"); });
  EXPECT_CONTAINS(message, "'run.preset'");
  EXPECT_CONTAINS(message, "job.toml:2");
  EXPECT_CONTAINS(configErrorOf([] { presetNamedIn("[run\n", "job.toml"); }), "job.toml:1");
}

// ---------------------------------------------------------------------------------
// Unknown keys

TEST(UnknownKey, NamesKeySourceLineAndNearestKey) {
  const std::string message = parseError("# a job\n[contact]\nmue = 0.3\n");
  EXPECT_CONTAINS(message, "unknown key 'contact.mue'");
  EXPECT_CONTAINS(message, "job.toml:3:");
  EXPECT_CONTAINS(message, "did you mean 'contact.mu'");
}

TEST(UnknownKey, RightLeafInTheWrongTableSuggestsTheRightTable) {
  // "mu" at top level: the friction coefficient lives in [contact].
  std::string message = parseError("mu = 0.3\n");
  EXPECT_CONTAINS(message, "unknown key 'mu'");
  EXPECT_CONTAINS(message, "job.toml:1:");
  EXPECT_CONTAINS(message, "did you mean 'contact.mu'");
  // "dt" in the wrong table.
  message = parseError("\n\n[contact]\ndt = 1e-6\n");
  EXPECT_CONTAINS(message, "unknown key 'contact.dt'");
  EXPECT_CONTAINS(message, "job.toml:4:");
  EXPECT_CONTAINS(message, "did you mean 'time.dt'");
  // "[contact] friction": the only key named friction is the deposition's one; the
  // suggestion names a key that exists, and the unknown key is named as written.
  message = parseError("[contact]\nfriction = 0.3\n");
  EXPECT_CONTAINS(message, "unknown key 'contact.friction'");
  EXPECT_CONTAINS(message, "job.toml:2:");
  EXPECT_CONTAINS(message, "did you mean 'deposition.friction'");
}

TEST(UnknownKey, UnknownTableAndFarOffNamesHaveNoMisleadingSuggestion) {
  std::string message = parseError("[contact]\nmu = 0.3\n\n[frobnication]\nwibble_wobble_factor = 2\n");
  EXPECT_CONTAINS(message, "unknown key 'frobnication.wibble_wobble_factor'");
  EXPECT_CONTAINS(message, "job.toml:5:");
  EXPECT_NOT_CONTAINS(message, "did you mean");
  // An unknown key in a sub-table of a known table.
  message = parseError("[contact.extra]\nmu = 0.3\n");
  EXPECT_CONTAINS(message, "unknown key 'contact.extra.mu'");
}

TEST(UnknownKey, ArrayOfTablesIsAnUnknownKey) {
  const std::string message = parseError("[[contact]]\nmu = 0.3\n");
  EXPECT_CONTAINS(message, "unknown key 'contact'");
}

// ---------------------------------------------------------------------------------
// Wrong types

TEST(WrongType, StringForANumber) {
  const std::string message = parseError("[contact]\nmu = \"high\"\n");
  EXPECT_CONTAINS(message, "'contact.mu'");
  EXPECT_CONTAINS(message, "must be a number");
  EXPECT_CONTAINS(message, "job.toml:2:");
}

TEST(WrongType, FloatForAnInteger) {
  const std::string message = parseError("[grains]\nmin_corners = 6.5\n");
  EXPECT_CONTAINS(message, "'grains.min_corners'");
  EXPECT_CONTAINS(message, "must be an integer");
  EXPECT_CONTAINS(message, "job.toml:2:");
}

TEST(WrongType, OtherMismatches) {
  EXPECT_CONTAINS(parseError("[run]\npreset = 3\n"), "'run.preset' must be a string");
  EXPECT_CONTAINS(parseError("[contact]\nmu = true\n"), "'contact.mu' must be a number");
  EXPECT_CONTAINS(parseError("[contact]\nmu = [0.1, 0.2]\n"), "'contact.mu' must be a number");
  EXPECT_CONTAINS(parseError("[run]\nseed = \"one\"\n"), "'run.seed' must be an integer");
  const std::string message = parseError("[grains]\nmin_corners = 99999999999\n");
  EXPECT_CONTAINS(message, "'grains.min_corners'");
  EXPECT_CONTAINS(message, "integer range");
}

// ---------------------------------------------------------------------------------
// Broken TOML

TEST(BrokenToml, MessageHasLineAndColumn) {
  const std::string message = parseError("[contact]\nmu = 0.3\ndamping = = 0.5\n");
  EXPECT_CONTAINS(message, "not valid TOML");
  EXPECT_TRUE(std::regex_search(message, std::regex(R"(job\.toml:3:[0-9]+)"))) << message;
}

TEST(BrokenToml, VariousSyntaxErrors) {
  for (const std::string& text :
       {std::string("[contact\nmu = 0.3\n"), std::string("[contact]\nmu = 0.3\nmu = 0.4\n"),
        std::string("[contact]\nmu 0.3\n"), std::string("[run]\npreset = \"tiny\n")}) {
    const std::string message = parseError(text);
    EXPECT_CONTAINS(message, "not valid TOML") << text;
    EXPECT_TRUE(std::regex_search(message, std::regex(R"(job\.toml:[0-9]+:[0-9]+)"))) << message;
  }
}

// ---------------------------------------------------------------------------------
// Values out of range (validateConfig names the key)

TEST(OutOfRange, FrictionBelowZero) {
  PulloutConfig c = preset("tiny");
  c.contact.tangential.friction = -0.1;
  const std::string message = validateError(c);
  EXPECT_CONTAINS(message, "'contact.mu'");
  EXPECT_CONTAINS(message, "out of range");
  c.contact.tangential.friction = 0.0;  // the boundary is allowed
  EXPECT_NO_THROW(validateConfig(c));
}

TEST(OutOfRange, YoungsModulusMustBePositive) {
  PulloutConfig c = preset("tiny");
  c.contact.normal.youngModulus = 0.0;
  EXPECT_CONTAINS(validateError(c), "'contact.youngs_modulus'");
  c.contact.normal.youngModulus = -1e8;
  EXPECT_CONTAINS(validateError(c), "'contact.youngs_modulus'");
}

TEST(OutOfRange, DampingBelowZero) {
  PulloutConfig c = preset("tiny");
  c.contact.normal.damping = -0.01;
  EXPECT_CONTAINS(validateError(c), "'contact.damping'");
}

TEST(OutOfRange, NotFiniteValues) {
  PulloutConfig c = preset("tiny");
  c.contact.tangential.friction = std::numeric_limits<double>::quiet_NaN();
  EXPECT_CONTAINS(validateError(c), "'contact.mu'");
  c = preset("tiny");
  c.pull.duration = std::numeric_limits<double>::infinity();
  EXPECT_CONTAINS(validateError(c), "'pull.duration'");
  // Through the parser too: TOML has nan and inf.
  c = parseConfig("[contact]\nmu = nan\n", "job.toml", preset("tiny"));
  EXPECT_CONTAINS(validateError(c), "'contact.mu'");
}

TEST(OutOfRange, CornersAndCounts) {
  PulloutConfig c = preset("tiny");
  c.grains.minCorners = 2;
  EXPECT_CONTAINS(validateError(c), "'grains.min_corners'");
  c = preset("tiny");
  c.grains.maxCorners = 65;
  EXPECT_CONTAINS(validateError(c), "'grains.max_corners'");
  c = preset("tiny");
  c.deposition.grainsBelow = 0;
  EXPECT_CONTAINS(validateError(c), "'deposition.grains_below'");
  c = preset("tiny");
  c.deposition.grainsAbove = -1;
  EXPECT_CONTAINS(validateError(c), "'deposition.grains_above'");
  c = preset("tiny");
  c.run.seed = -1;
  EXPECT_CONTAINS(validateError(c), "'run.seed'");
  c = preset("tiny");
  c.grains.radiusSpread = 0.95;
  EXPECT_CONTAINS(validateError(c), "'grains.radius_spread'");
}

TEST(OutOfRange, MaxCornersBelowMinCorners) {
  PulloutConfig c = preset("tiny");
  c.grains.minCorners = 8;
  c.grains.maxCorners = 7;
  const std::string message = validateError(c);
  EXPECT_CONTAINS(message, "'grains.max_corners'");
  EXPECT_CONTAINS(message, "'grains.min_corners'");
  c.grains.maxCorners = 8;  // equal is fine
  EXPECT_NO_THROW(validateConfig(c));
}

TEST(OutOfRange, PlateWiderThanTheBox) {
  PulloutConfig c = preset("tiny");
  c.plate.width = c.box.width * 1.5;
  std::string message = validateError(c);
  EXPECT_CONTAINS(message, "'plate.width'");
  EXPECT_CONTAINS(message, "'box.width'");
  c.plate.width = c.box.width;  // as wide as the box: no gap for grains to pass
  EXPECT_CONTAINS(validateError(c), "'plate.width'");
}

TEST(OutOfRange, BoxNarrowerThanTwoGrains) {
  PulloutConfig c = preset("tiny");
  c.box.width = 0.02;
  c.plate.width = 0.01;
  EXPECT_CONTAINS(validateError(c), "'box.width'");
}

TEST(OutOfRange, MoreGrainsThanFit) {
  PulloutConfig c = preset("tiny");
  c.deposition.grainsAbove = 100000;
  c.box.height = 0.3;
  const std::string message = validateError(c);
  EXPECT_CONTAINS(message, "more grains than fit");
  EXPECT_CONTAINS(message, "'box.height'");
  EXPECT_CONTAINS(message, "100060 grains");
  // The same grains fit in a tall enough box.
  PulloutConfig few = preset("tiny");
  few.box.height = 0.05;
  EXPECT_CONTAINS(validateError(few), "more grains than fit");
}

TEST(OutOfRange, TimeStepAboveTheStableBound) {
  PulloutConfig c = preset("tiny");
  c.time.dt = 1e-3;
  const std::string message = validateError(c);
  EXPECT_CONTAINS(message, "'time.dt'");
  EXPECT_CONTAINS(message, "stable bound");
  std::smatch match;
  ASSERT_TRUE(std::regex_search(message, match, std::regex(R"(stable bound ([0-9.eE+-]+) s)"))) << message;
  const double bound = std::strtod(match[1].str().c_str(), nullptr);
  ASSERT_TRUE(std::isfinite(bound) && bound > 0) << message;
  // The bound is sqrt(m_min / Y) with the m_min and Y the message quotes.
  ASSERT_TRUE(std::regex_search(message, match, std::regex(R"(m_min = ([0-9.eE+-]+) kg)"))) << message;
  const double lightest = std::strtod(match[1].str().c_str(), nullptr);
  EXPECT_NEAR(bound, std::sqrt(lightest / c.contact.normal.youngModulus), 1e-12 * bound);
  // The tiny preset's step is well inside the bound, and the bound is where it says.
  EXPECT_LT(preset("tiny").time.dt, bound);
  c.time.dt = bound * (1 - 1e-9);
  EXPECT_NO_THROW(validateConfig(c));
  c.time.dt = bound * (1 + 1e-9);
  EXPECT_CONTAINS(validateError(c), "stable bound");
  // Stiffer contacts lower the bound.
  PulloutConfig stiff = preset("tiny");
  stiff.contact.normal.youngModulus = 1e12;
  EXPECT_CONTAINS(validateError(stiff), "stable bound");
}

// ---------------------------------------------------------------------------------
// --set overrides

TEST(Override, SetsTheValue) {
  PulloutConfig c = preset("tiny");
  applyOverride(c, "contact.mu=0.25");
  EXPECT_EQ(c.contact.tangential.friction, 0.25);
  applyOverride(c, "  contact.mu =  0.125 ");
  EXPECT_EQ(c.contact.tangential.friction, 0.125);
  applyOverride(c, "deposition.grains_above=17");
  EXPECT_EQ(c.deposition.grainsAbove, 17);
  applyOverride(c, "time.dt=4e-6");
  EXPECT_EQ(c.time.dt, 4e-6);
  applyOverride(c, "contact.mu=1");  // an integer for a float
  EXPECT_EQ(c.contact.tangential.friction, 1.0);
}

TEST(Override, OnlyTheNamedKeyChanges) {
  const PulloutConfig tiny = preset("tiny");
  PulloutConfig c = tiny;
  applyOverride(c, "contact.mu=0.25");
  PulloutConfig expected = tiny;
  expected.contact.tangential.friction = 0.25;
  EXPECT_EQ(writeConfig(c), writeConfig(expected));
}

TEST(Override, MissingEqualsIsAnError) {
  PulloutConfig c = preset("tiny");
  const std::string message = configErrorOf([&] { applyOverride(c, "contact.mu"); });
  EXPECT_CONTAINS(message, "contact.mu");
  EXPECT_CONTAINS(message, "key=value");
  EXPECT_EQ(c.contact.tangential.friction, preset("tiny").contact.tangential.friction);
}

TEST(Override, UnknownKeyIsAnErrorWithSuggestion) {
  PulloutConfig c = preset("tiny");
  std::string message = configErrorOf([&] { applyOverride(c, "contact.mue=0.3"); });
  EXPECT_CONTAINS(message, "unknown key 'contact.mue'");
  EXPECT_CONTAINS(message, "did you mean 'contact.mu'");
  message = configErrorOf([&] { applyOverride(c, "mu=0.3"); });
  EXPECT_CONTAINS(message, "unknown key 'mu'");
  EXPECT_CONTAINS(message, "did you mean 'contact.mu'");
  message = configErrorOf([&] { applyOverride(c, "contact=0.3"); });
  EXPECT_CONTAINS(message, "unknown key 'contact'");
  message = configErrorOf([&] { applyOverride(c, "=0.3"); });
  EXPECT_CONTAINS(message, "unknown key ''");
}

TEST(Override, BareWordIsAString) {
  PulloutConfig c = preset("tiny");
  applyOverride(c, "run.preset=my-sweep");
  EXPECT_EQ(c.run.preset, "my-sweep");
  applyOverride(c, "run.preset=\"quoted name\"");
  EXPECT_EQ(c.run.preset, "quoted name");
  applyOverride(c, "run.preset=paper");
  EXPECT_EQ(c.run.preset, "paper");
  // A bare word where a number belongs is a type error naming the key.
  const std::string message = configErrorOf([&] { applyOverride(c, "contact.mu=high"); });
  EXPECT_CONTAINS(message, "'contact.mu' must be a number");
  EXPECT_CONTAINS(message, "--set contact.mu");
  EXPECT_CONTAINS(configErrorOf([&] { applyOverride(c, "contact.mu="); }), "'contact.mu'");
  EXPECT_CONTAINS(configErrorOf([&] { applyOverride(c, "grains.min_corners=6.5"); }),
                  "'grains.min_corners' must be an integer");
}

TEST(Override, ValueOutOfRangeIsCaughtByValidation) {
  PulloutConfig c = preset("tiny");
  applyOverride(c, "contact.mu=-0.5");  // well-typed: parsing accepts it
  EXPECT_CONTAINS(validateError(c), "'contact.mu'");
}

// ---------------------------------------------------------------------------------
// Files

class ConfigFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = std::filesystem::temp_directory_path() /
              ("polydem-test-config-" + std::to_string(::getpid()) + "-" + info->name());
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  void TearDown() override { std::filesystem::remove_all(folder_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = folder_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  std::filesystem::path folder_;
};

TEST_F(ConfigFile, MissingFileNamesTheFile) {
  const std::string path = (folder_ / "no-such-job.toml").string();
  const std::string message = configErrorOf([&] { loadConfigFile(path, PulloutConfig{}); });
  EXPECT_CONTAINS(message, path);
}

TEST_F(ConfigFile, DirectoryIsNotAConfigurationFile) {
  const std::string message = configErrorOf([&] { loadConfigFile(folder_.string(), PulloutConfig{}); });
  EXPECT_CONTAINS(message, folder_.string());
}

TEST_F(ConfigFile, LoadsAndReportsErrorsWithThePath) {
  const auto good = write("good.toml", "[run]\npreset = \"tiny\"\n\n[contact]\nmu = 0.3\n");
  const PulloutConfig c = loadConfigFile(good.string(), preset("tiny"));
  EXPECT_EQ(c.contact.tangential.friction, 0.3);
  const auto bad = write("bad.toml", "[run]\npreset = \"tiny\"\n\n[contact]\nmue = 0.3\n");
  const std::string message = configErrorOf([&] { loadConfigFile(bad.string(), preset("tiny")); });
  EXPECT_CONTAINS(message, bad.string() + ":5:");
  EXPECT_CONTAINS(message, "did you mean 'contact.mu'");
}

TEST_F(ConfigFile, WrittenRunTomlLoadsBack) {
  for (const char* name : {"tiny", "default", "half", "paper"}) {
    const PulloutConfig original = preset(name);
    const auto path = write(std::string(name) + ".toml", writeConfig(original));
    EXPECT_EQ(writeConfig(loadConfigFile(path.string(), PulloutConfig{})), writeConfig(original)) << name;
  }
}

TEST(ConfigLists, FieldStepsParseRoundTripAndAreChecked) {
  const PulloutConfig base = *presetConfig("tiny");
  PulloutConfig c = parseConfig("[analysis]\nfield_steps_dh = [0.001, 2, 0.004]\n", "job.toml", base);
  ASSERT_EQ(c.analysis.fieldStepsDh.size(), 3U);
  EXPECT_EQ(c.analysis.fieldStepsDh[1], 2.0);  // an integer element is a number
  const PulloutConfig again = parseConfig(writeConfig(c), "run.toml", PulloutConfig{});
  EXPECT_EQ(again.analysis.fieldStepsDh, c.analysis.fieldStepsDh);
  EXPECT_TRUE(parseConfig(writeConfig(base), "run.toml", c).analysis.fieldStepsDh.empty());  // [] is written
  try {
    parseConfig("[analysis]\nfield_steps_dh = 0.01\n", "job.toml", base);
    ADD_FAILURE() << "a number where a list belongs was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("job.toml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("list"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseConfig("[analysis]\nfield_steps_dh = [0.01, \"x\"]\n", "job.toml", base), ConfigError);
  PulloutConfig negative = base;
  applyOverride(negative, "analysis.field_steps_dh=[0.01, -0.02]");
  EXPECT_THROW(validateConfig(negative), ConfigError);
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

TEST(PlateDuringUpper, ReadsHeldOrFreeAndNamesTheKeyOtherwise) {
  PulloutConfig c = preset("tiny");
  EXPECT_FALSE(c.deposition.plateFree);  // held, as every preset
  c.deposition.plateFree = true;
  const std::string text = writeConfig(c);
  EXPECT_NE(text.find("plate_during_upper = \"free\""), std::string::npos);
  EXPECT_TRUE(parseConfig(text, "run.toml", PulloutConfig{}).deposition.plateFree);
  try {
    parseConfig("[deposition]\nplate_during_upper = \"loose\"\n", "job.toml", PulloutConfig{});
    FAIL() << "an unknown word was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("deposition.plate_during_upper"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("\"held\", \"free\""), std::string::npos) << e.what();
  }
  // The free plate deposits a bed of its own; the relaxation after it does not.
  PulloutConfig relaxed = preset("tiny");
  relaxed.deposition.relaxTime = 1.0;
  EXPECT_EQ(pulloutBedKey(relaxed), pulloutBedKey(preset("tiny")));
  EXPECT_NE(pulloutBedKey(c), pulloutBedKey(preset("tiny")));
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

TEST(TangentialLaw, HaffWernerNeedsItsViscosityAndShapesAFrictionalBedOnly) {
  const PulloutConfig c =
      parseConfig("[contact]\ntangential_law = \"haff-werner\"\ntangential_viscosity = 2000.0\n", "job.toml",
                  preset("tiny"));
  EXPECT_EQ(c.contact.tangentialLaw, TangentialLawKind::HaffWerner);
  EXPECT_EQ(c.contact.viscous.viscosity, 2000.0);
  EXPECT_EQ(parseConfig(writeConfig(c), "run.toml", PulloutConfig{}).contact.tangentialLaw,
            TangentialLawKind::HaffWerner);
  try {
    PulloutConfig bad =
        parseConfig("[contact]\ntangential_law = \"haff-werner\"\n", "job.toml", preset("tiny"));
    validateConfig(bad);
    FAIL() << "a Haff-Werner law without viscosity was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("contact.tangential_viscosity"), std::string::npos) << e.what();
  }
  // A frictionless deposit is the same bed under either law; a frictional one is not.
  EXPECT_EQ(pulloutBedKey(c), pulloutBedKey(preset("tiny")));
  PulloutConfig frictional = c, frictionalSpring = preset("tiny");
  frictional.deposition.friction = frictionalSpring.deposition.friction = 0.3;
  EXPECT_NE(pulloutBedKey(frictional), pulloutBedKey(frictionalSpring));
}

}  // namespace
}  // namespace polydem

namespace polydem {
namespace {

TEST(KeyTable, TheBedKeyFollowsTheKeysThatShapeTheBedAndNoOthers) {
  const PulloutConfig a = preset("tiny");
  PulloutConfig after = a;  // what comes after deposition
  after.contact.tangential.friction = 0.1;
  after.plate.velocity = 0.001;
  after.pull.duration = 3.0;
  after.deposition.relaxTime = 0.5;
  after.output.snapshotInterval = 0.3;
  after.analysis.boxSide = 0.07;
  EXPECT_EQ(pulloutBedKey(a), pulloutBedKey(after));
  PulloutConfig density = a, shape = a, criterion = a, seed = a, box = a, skin = a;
  density.grains.density = 2000.0;
  shape.grains.rule = GrainShapeRule::RandomAngles;
  criterion.deposition.settleEnergyRatio = 1e-3;
  seed.run.seed += 1;
  box.box.width *= 1.01;
  skin.broadphase.skin *= 2.0;
  for (const PulloutConfig* changed : {&density, &shape, &criterion, &seed, &box, &skin})
    EXPECT_NE(pulloutBedKey(a), pulloutBedKey(*changed));
}

TEST(KeyTable, ResumeMayChangeHowARunIsIntegratedWrittenAndAnalysedOnly) {
  for (const char* key :
       {"time.dt", "contact.mu", "contact.tangential_law", "health.max_overlap_fraction", "output.report",
        "output.vtk_format", "analysis.box_side", "deposition.max_settle_time", "deposition.allow_unsettled"})
    EXPECT_TRUE(resumableKey(key)) << key;
  for (const char* key :
       {"run.seed", "grains.density", "box.width", "plate.velocity", "pull.duration", "deposition.relax_time",
        "deposition.friction", "deposition.plate_during_upper", "no.such_key"})
    EXPECT_FALSE(resumableKey(key)) << key;
}

}  // namespace
}  // namespace polydem
