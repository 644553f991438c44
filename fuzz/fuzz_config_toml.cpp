// libFuzzer target: the TOML configuration loader (job files, run.toml, --set).
//
// Any text must give a configuration or a ConfigError: no crash, no sanitizer report,
// no other exception. A configuration that parses must also survive the run.toml
// round trip: writeConfig, parsed again as a complete run.toml, gives the same text.
#include "io/config_toml.hpp"
#include "io/presets.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace {

using polydem::ConfigError;
using polydem::PulloutConfig;

/// validateConfig draws every grain's shape: beyond a few thousand grains an input
/// only measures that loop, so such inputs skip it.
bool cheapToValidate(const PulloutConfig& c) {
  return c.deposition.grainsBelow >= 0 && c.deposition.grainsAbove >= 0 &&
         static_cast<long>(c.deposition.grainsBelow) + c.deposition.grainsAbove <= 2000;
}

void checkRoundTrip(const PulloutConfig& config) {
  const std::string written = polydem::writeConfig(config);
  PulloutConfig again;
  try {
    again = polydem::parseConfig(written, "run.toml", PulloutConfig{});
  } catch (const ConfigError&) {
    __builtin_trap();  // writeConfig wrote what parseConfig refuses
  }
  if (polydem::writeConfig(again) != written) __builtin_trap();  // the round trip changed a value
  if (!cheapToValidate(config)) return;
  bool valid = true;
  try {
    polydem::validateConfig(config);
  } catch (const ConfigError&) {
    valid = false;
  }
  try {
    (void)polydem::parseResolvedConfig(written, "run.toml");
    if (!valid) __builtin_trap();  // an invalid configuration passed as a run.toml
  } catch (const ConfigError&) {
    if (valid) __builtin_trap();  // a valid configuration's own run.toml refused
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const std::string base = polydem::presetNamedIn(text, "job.toml");
    const auto preset = polydem::presetConfig(base.empty() ? "default" : base);
    if (preset) checkRoundTrip(polydem::parseConfig(text, "job.toml", *preset));
  } catch (const ConfigError&) {
  }
  // The first line as a --set override of the default preset.
  try {
    PulloutConfig config = *polydem::presetConfig("default");
    polydem::applyOverride(config, text.substr(0, text.find('\n')));
    checkRoundTrip(config);
  } catch (const ConfigError&) {
  }
  return 0;
}
