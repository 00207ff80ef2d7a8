#pragma once
// Accuracy against cost: one scene run in-process under a list of numerical settings
// (time step, mass scaling, sliding-solver tolerance, ring law), each compared with the
// finest setting in the quantities a barrier engineer reads off a test: maximum
// elongation, residual height, peak sensor tensions, dissipator elongations. The result
// is a table (CSV, JSON) and a Pareto front of error against wall time.
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace nf::study {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Setting {
  std::string group;              // "dt", "mass scaling", "sliding solver", "ring law"
  std::string label;              // short, for the chart
  std::vector<std::string> sets;  // scene overrides (the --set syntax)
};

struct Outcome {
  Setting setting;
  std::string status;         // "completed", "unstable", "refused" (the scene refused it)
  std::string message;        // why, when not completed
  double dt = 0;              // [s]
  double wall_s = 0;          // [s] the run alone (the model's build excluded)
  double time_factor = 0;     // [-] wall / simulated
  double balance_error = 0;   // [-] energy ledger
  double added_mass_rel = 0;  // [-] mass scaling
  // Results: "elongation_m", "residual_height_m", "sensor:<name>" (CFC 60 peak) and
  // "sensor_raw:<name>" (raw peak) [N], "device:<name>" [m].
  std::map<std::string, double> values;
  // Errors against the reference [-]: elongation and height relative to the reference
  // value; sensors (raw sensors, devices) the largest relative difference over those
  // carrying at least a tenth of the reference's largest peak (elongation); max: the
  // largest of elongation, height, sensors and devices (the raw peaks are beside it). NaN
  // when not available.
  double err_elongation = kNaN, err_height = kNaN, err_sensors = kNaN, err_sensors_raw = kNaN, err_devices = kNaN,
         err_max = kNaN;
  // The same setting's replicate runs (--replicates), each with its free nodes moved at
  // round-off (solver.perturbation = r 1e-12 m): their results, and the band of err_max
  // over the setting's runs, the first included [-] (both NaN with one run).
  std::vector<std::map<std::string, double>> replicates;
  double err_max_lo = kNaN, err_max_hi = kNaN;
  bool reference = false;  // the finest setting, the others' yardstick
  bool pareto = false;     // no other setting is both faster and more accurate
};

// The default sweep for a scene whose own step is dt [s] and critical step dt_crit [s]:
// the reference (dt / 10), dt / 4, dt / 2, dt, larger steps up to 0.9 dt_crit; mass
// scaling to 1.5 and 2 x dt_crit; sliding tolerances 1e-6 and 1e-3; elastic rings (when
// the scene has plasticity). The first setting is the reference.
std::vector<Setting> default_settings(double dt, double dt_crit, bool has_sliding, bool has_plasticity);

// Progress: called after each setting (index from 0, count).
using OnOutcome = std::function<void(const Outcome&, int, int)>;

// Runs the scene (with base overrides) under every setting, in order, on this thread; the
// file is read once, at the start (SceneError when it cannot be read or parsed).
// The reference runs first; its failure throws std::runtime_error (nothing to compare).
// With replicates > 1 each setting runs that many times, the r-th (from 0) with
// solver.perturbation = r 1e-12 m added to its own: the errors stay the first run's, and
// err_max_lo / err_max_hi give their band (a path-dependent quantity shows as a wide one).
std::vector<Outcome> run_accuracy(const std::string& scene, const std::vector<std::string>& base_sets,
                                  const std::vector<Setting>& settings, const OnOutcome& on_outcome = {},
                                  int replicates = 1);

// Marks the Pareto front (completed settings only) and fills the errors.
void compare(std::vector<Outcome>& rows);

// One row per setting: group, label, overrides, status, dt, wall_s, time_factor,
// balance, added mass, errors, pareto, then every result value (column per quantity).
std::string to_csv(const std::vector<Outcome>& rows);
nlohmann::json to_json(const std::vector<Outcome>& rows);
// The rows of to_json back (the errors and the front computed again): a study's table
// re-read, e.g. after the error measure changed. Throws on a malformed table.
std::vector<Outcome> from_json(const nlohmann::json& settings);

// The result quantities of a run's summary.json (what the errors compare), from the first
// impact phase on: the largest elongation, the last residual height, every sensor's peak
// tension, the last phase's device elongations.
std::map<std::string, double> results_of(const nlohmann::json& summary);

}  // namespace nf::study
