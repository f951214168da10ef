// Small text helpers shared by the SVG renderers (cp_output, svg_plot):
// number formatting for attributes and labels, XML escaping, and "nice" axis
// ticks. Header-only; nothing here allocates beyond the returned strings.
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace shearfoil::server::svg {

// Shortest text that reads back as the same double.
inline std::string shortest(double v) {
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// `decimals` fixed decimals; "-0.0" is written "0.0".
inline std::string fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (!s.empty() && s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

// Text safe inside an element or a quoted attribute. Control characters other
// than tab and newline are not allowed in XML 1.0 and become spaces. Invalid
// UTF-8 is left to the caller (the API only passes through JSON strings,
// which nlohmann has already validated).
inline std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') out += ' ';
        else out += c;
    }
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) for about `count` ticks
// over `range` (> 0).
inline double nice_step(double range, int count) {
  double raw = range / count;
  double power = std::pow(10.0, std::floor(std::log10(raw)));
  double f = raw / power;
  double nice = f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10;
  return nice * power;
}

// Decimals needed to print multiples of `step` exactly enough.
inline int decimals_for(double step) {
  return std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 12);
}

}  // namespace shearfoil::server::svg
