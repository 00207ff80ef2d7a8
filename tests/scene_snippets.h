#pragma once
// TOML snippets the tests build their inline scenes from (the same few tables again and
// again otherwise).
#include <string>

namespace nf::test {

// Points "a" and "b" at the given positions (TOML arrays, m), both anchored, and a cable
// "c" from a to b of `segments` bars and `diameter` [m]; extra lines go into its table.
inline std::string anchored_cable(const std::string& a, const std::string& b, int segments, double diameter,
                                  const std::string& cable_extra = "") {
  return "[[point]]\nname = \"a\"\nposition = " + a + "\n[[point]]\nname = \"b\"\nposition = " + b +
         "\n[[anchor]]\npoint = \"a\"\n[[anchor]]\npoint = \"b\"\n[[cable]]\nname = \"c\"\npoints = [\"a\", \"b\"]\n"
         "segments = " + std::to_string(segments) + "\ndiameter = " + std::to_string(diameter) + "\n" + cable_extra;
}

// A sphere boulder "name" of `radius` [m] and `mass` [kg], parked at `position` (a TOML
// array, m) until a phase launches it.
inline std::string sphere_boulder(const std::string& name, double radius, double mass, const std::string& position) {
  return "[[boulder]]\nname = \"" + name + "\"\nshape = \"sphere\"\nradius = " + std::to_string(radius) +
         "\nmass = " + std::to_string(mass) + "\nposition = " + position + "\n";
}

}  // namespace nf::test
