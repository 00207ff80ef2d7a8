#pragma once
// ETAG 027 data (energy classes, residual height categories, SEL and test-condition limits),
// read from templates/dossier/etag27.json (compiled in; NETFALL_DOSSIER_TEMPLATES=DIR reads
// DIR/etag27.json instead). No ETAG number is written anywhere else in reports/.
#include <optional>
#include <string>
#include <vector>

namespace nf::report {

struct EnergyClass {
  std::string name;                      // "0" ... "8"
  std::optional<double> sel_kJ, mel_kJ;  // lower bounds [kJ]; none: the class has no SEL level
  bool strictly_above = false;           // "> value" (class 8) instead of ">= value"
};

struct Etag27 {
  std::string basis, table_source;
  std::vector<EnergyClass> classes;               // in increasing order
  double cat_A_min = 0.5, cat_C_max = 0.3;        // h_R / h_N
  double sel1_min = 0.7;                          // h_R / h_N after SEL launch 1
  double min_speed = 25;                          // [m/s]
  double density_min = 2400, density_max = 2700;  // [kg/m^3]
  double block_over_mesh = 3;                     // smallest block dimension / mesh opening
  int modules = 3;                                // functional modules of the kit under test
  double impact_offset_max = 0.05;                // impact point off the middle module's centre,
                                                  //   along the barrier / module width (project choice)
  double balance_max_rel = 0.01;                  // simulation: energy balance error
  double stopped_speed = 0.5;                     // simulation: [m/s]
  double force_cfc = 60;                          // [Hz] channel frequency class of the reported forces
};

// Parses the table; throws std::runtime_error naming `origin` when a field is missing.
Etag27 parse_etag27(const std::string& json_text, const std::string& origin);
// The table in force (embedded, or the override folder's).
const Etag27& etag27();

// Residual height category for h_R / h_N: "A", "B" or "C".
std::string height_category(const Etag27& e, double ratio);

// Energy class reached by a launch energy [kJ] at level "MEL" or "SEL": the highest class
// whose bound the energy reaches; nullopt below the first class with that level.
std::optional<EnergyClass> energy_class(const Etag27& e, double energy_kJ, const std::string& level);
// "class 2 (MEL >= 500 kJ)" or "below class 0 (MEL < 100 kJ)".
std::string energy_class_text(const Etag27& e, double energy_kJ, const std::string& level);

// Text of a template file: the override folder's when NETFALL_DOSSIER_TEMPLATES names a
// folder holding it, else the compiled-in copy. name: "dossier.html.mustache",
// "dossier.css" or "etag27.json".
std::string template_text(const std::string& name);

}  // namespace nf::report
