#pragma once
// Cables: chains of tension-only linear elastic bars (E, area from the diameter, rest
// length, optional pre-tension); the linear density gives lumped node masses.
#include "components/registry.h"

namespace nf::cable {

// Section and material of a cable, read from a scene table (shared with net generators).
struct Section {
  double diameter = 0;        // [m] nominal
  double area = 0;            // [m^2] metallic area (default: pi d^2 / 4)
  double youngs = 100e9;      // [Pa]
  double linear_density = 0;  // [kg/m] (default: density * area)
  double pretension = 0;      // [N] initial tension (sets the rest length)
};
Section read_section(Table& t);

// Appends one bar and lumps half its mass on each end. Returns the bar index.
int add_bar(ModelBuilder& b, int n0, int n1, double rest_len, double ea, int cable, double linear_density);
// Rest length that gives tension T in a bar of geometric length L: L / (1 + T / EA).
double rest_length_for(double geometric_len, double tension, double ea);

void build(Table& root, ModelBuilder& b);  // [[cable]]
int count(const Model& m);
// The kit table's rows of the plain cables (and of the sliding cables that slide nowhere).
void describe(const Model& m, std::vector<KitRow>& rows);
// Reported forces: each cable's largest bar tension.
int peak_count(const Model& m);
std::string peak_name(const Model& m, int cable);
void peak_read(const Model& m, const State& s, double* force);
// A cable section in words: "Ø 22.0 mm, A = 245 mm², E = 100 GPa, 2.0 kg/m, pretension none".
std::string section_text(double diameter, double area, double youngs, double linear_density, double pretension);
void forces(const Model& m, State& s);
void stiffness_damping(const Model& m, State& s, double beta);  // taut bars, k = E A / L0
void energy(const Model& m, const State& s, Ledger& e);
void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2, const State* s);
std::string stiffest_at(const Model& m, int node);
// The segment `seg` (negative counts from the end) of a cable of n segments, or -2 after an
// error at t's key `segment` (shared by plain and sliding cables' sensors).
int segment_index(Table& t, const std::string& name, int n, int seg);
// Sensor on one bar of a cable: keys `cable` and `segment` (negative counts from the end).
int sensor_find(const Model& m, Table& t, std::string& target);
double sensor_read(const Model& m, const State& s, int bar);
void segments(const Model& m, ContactSet& cs);  // every bar
double segment_force(const Model& m, const State& s, int bar);

}  // namespace nf::cable
