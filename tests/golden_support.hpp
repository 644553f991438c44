// Golden tests: today's numbers, committed, compared bit for bit (tests/golden/README.md).
//
// A golden is either a file under tests/golden/ (compared as text, byte for byte) or a
// constant in a test's source (a state hash). With POLYDEM_REGENERATE_GOLDEN=1 in the
// environment the tests write what they compute instead of comparing; the diff is then
// reviewed and committed together with the kEngineRevision bump.
//
// Rejected: comparing with a tolerance. A refactor meant to change nothing must change
// no bit, and any tolerance would hide the first, smallest change.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#ifndef POLYDEM_GOLDEN_DIR
#error "POLYDEM_GOLDEN_DIR (tests/golden) must be defined by the build"
#endif

namespace polydem::testing {

/// True when POLYDEM_REGENERATE_GOLDEN=1: goldens are rewritten, not compared.
inline bool regeneratingGoldens() {
  const char* value = std::getenv("POLYDEM_REGENERATE_GOLDEN");
  return value != nullptr && std::string_view(value) == "1";
}

inline std::string goldenPath(const std::string& name) {
  return std::string(POLYDEM_GOLDEN_DIR) + "/" + name;
}

inline std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

inline std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Compares `actual` with the golden file `name` byte for byte, naming the first lines
/// that differ; in regenerate mode writes it instead.
inline void expectMatchesGoldenFile(const std::string& name, const std::string& actual) {
  const std::string path = goldenPath(name);
  if (regeneratingGoldens()) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << actual;
    out.close();
    ASSERT_TRUE(out) << "could not write " << path;
    std::printf("golden regenerated: %s\n", path.c_str());
    return;
  }
  const std::string expected = readWholeFile(path);
  ASSERT_FALSE(expected.empty()) << path << " is missing or empty; POLYDEM_REGENERATE_GOLDEN=1 writes it";
  if (expected == actual) return;
  const std::vector<std::string> want = splitLines(expected);
  const std::vector<std::string> got = splitLines(actual);
  std::ostringstream message;
  message << path << " differs from what this code computes (tests/golden/README.md says what to do)\n";
  int shown = 0;
  for (std::size_t i = 0; i < std::max(want.size(), got.size()) && shown < 5; ++i) {
    const std::string& w = i < want.size() ? want[i] : std::string("<no line>");
    const std::string& g = i < got.size() ? got[i] : std::string("<no line>");
    if (w == g) continue;
    message << "  line " << i + 1 << "\n    golden: " << w << "\n    now:    " << g << '\n';
    ++shown;
  }
  ADD_FAILURE() << message.str();
}

}  // namespace polydem::testing
