// The two JSON value forms the run summaries write by hand (summary.json of pullouts
// and scenes): a number with ten significant digits (null when not finite) and a
// quoted string (quotes and backslashes escaped, control characters dropped).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace polydem {

inline std::string jsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  char text[40];
  std::snprintf(text, sizeof(text), "%.10g", value);
  return text;
}

inline std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

}  // namespace polydem
