#pragma once
// Number formatting with units for the dossier and the kit descriptions (one style everywhere: SI, a space before the
// unit, a Unicode minus sign).
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace nf::fmt {

inline std::string minus(std::string s) {
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

// Fixed decimals; "-0.00" is printed as "0.00".
inline std::string fixed(double x, int decimals) {
  if (!std::isfinite(x)) return std::isnan(x) ? "n/a" : (x > 0 ? "\u221e" : "\u2212\u221e");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string s = buf;
  bool zero = true;
  for (char c : s)
    if (c >= '1' && c <= '9') zero = false;
  if (zero && s[0] == '-') s = s.substr(1);
  return minus(s);
}

// Significant digits, no exponent for 1e-3 <= |x| < 1e7.
inline std::string sig(double x, int digits = 3) {
  if (!std::isfinite(x)) return fixed(x, 0);
  if (x == 0) return "0";
  const double a = std::fabs(x);
  if (a < 1e-3 || a >= 1e7) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
    return minus(buf);
  }
  const int mag = static_cast<int>(std::floor(std::log10(a)));
  const int dec = std::max(0, digits - 1 - mag);
  return fixed(x, dec);
}

inline std::string signed_fixed(double x, int decimals) {
  std::string s = fixed(x, decimals);
  if (std::isfinite(x) && s.rfind("\u2212", 0) != 0 && x >= 0) s = "+" + s;
  return s;
}

inline std::string unit(const std::string& v, const char* u) { return v + " " + u; }

inline std::string m(double x, int decimals = 3) { return fixed(x, decimals) + " m"; }
inline std::string mm(double x_m, int decimals = 0) { return fixed(x_m * 1e3, decimals) + " mm"; }
inline std::string s(double x, int decimals = 3) { return fixed(x, decimals) + " s"; }
inline std::string kN(double N, int decimals = 1) { return fixed(N / 1e3, decimals) + " kN"; }
inline std::string kJ(double J, int decimals = 2) { return fixed(J / 1e3, decimals) + " kJ"; }
inline std::string pct(double ratio, int decimals = 1) { return fixed(ratio * 100, decimals) + " %"; }
inline std::string kg(double x) { return sig(x, 4) + " kg"; }
inline std::string mps(double x, int decimals = 2) { return fixed(x, decimals) + " m/s"; }

// Force with a unit that suits it: N, kN or MN.
inline std::string force(double N) {
  if (!std::isfinite(N)) return "\u221e";
  const double a = std::fabs(N);
  if (a >= 1e6) return sig(N / 1e6, 3) + " MN";
  if (a >= 1e3) return sig(N / 1e3, 3) + " kN";
  return sig(N, 3) + " N";
}
inline std::string stiffness(double Npm) {
  const double a = std::fabs(Npm);
  if (a >= 1e6) return sig(Npm / 1e6, 3) + " MN/m";
  if (a >= 1e3) return sig(Npm / 1e3, 3) + " kN/m";
  return sig(Npm, 3) + " N/m";
}
inline std::string energy(double J) {
  const double a = std::fabs(J);
  if (a >= 1e6) return sig(J / 1e6, 4) + " MJ";
  if (a >= 1e3) return sig(J / 1e3, 4) + " kJ";
  return sig(J, 3) + " J";
}
inline std::string pascal(double Pa) {
  if (std::fabs(Pa) >= 1e9) return sig(Pa / 1e9, 3) + " GPa";
  if (std::fabs(Pa) >= 1e6) return sig(Pa / 1e6, 3) + " MPa";
  return sig(Pa, 3) + " Pa";
}

inline std::string opt_or(const std::optional<double>& v, std::string (*f)(double, int), int dec,
                          const char* none = "\u2014") {
  return v ? f(*v, dec) : std::string(none);
}

inline std::string vec(double x, double y, double z, int decimals = 2) {
  return "(" + fixed(x, decimals) + ", " + fixed(y, decimals) + ", " + fixed(z, decimals) + ")";
}

// "a, b, c, …": at most max_shown names.
inline std::string names(const std::vector<std::string>& v, size_t max_shown = 6) {
  std::string s;
  for (size_t i = 0; i < v.size() && i < max_shown; ++i) s += (i ? ", " : "") + v[i];
  if (v.size() > max_shown) s += ", \u2026";
  return s;
}

// "a → b → … (n more) → z": a route of points, its middle elided past max_shown.
inline std::string route(const std::vector<std::string>& pts, size_t max_shown = 6) {
  std::string s;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (pts.size() > max_shown && i == max_shown - 2) {
      s += " \u2192 \u2026 (" + std::to_string(pts.size() - max_shown + 1) + " more)";
      i = pts.size() - 1;
    }
    if (!s.empty()) s += " \u2192 ";
    s += pts[i];
  }
  return s;
}

}  // namespace nf::fmt
