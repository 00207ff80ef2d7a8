#pragma once
// Text helpers shared by the studies' CSV tables.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace nf::study {

// A number in a CSV cell; empty for NaN or infinity.
inline std::string csv_cell(double x) {
  if (!std::isfinite(x)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

// A CSV text cell, quoted, its quotes doubled.
inline std::string csv_quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// Overrides (or any words) joined by spaces.
inline std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

}  // namespace nf::study
