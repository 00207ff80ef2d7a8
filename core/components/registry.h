#pragma once
// The one table of component kinds: a kind is a file pair in core/components/ and one row
// in registry.cpp (its scene table, its factory and the stages it takes part in, by name).
// The step loop calls each kind once per stage (never per element) and only when the kind
// has elements in the Model. A kind with contact segments, sensors or dossier rows is
// still also named in model/builder.cpp, io/run_file.cpp, viz/ and reports/.
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "model/builder.h"
#include "model/state.h"

namespace nf {

// One row of the dossier's kit table (the components tested): what it is, its name, how
// many, its specification in words.
struct KitRow {
  std::string kind, name, count, spec;
  // Facts the reports compute with, in SI units named by the key ("opening_m": the ring
  // diameter a block is compared with; "min_size_m": a block's smallest dimension).
  std::vector<std::pair<std::string, double>> values = {};
};

// The phase a kind's phase summary is about.
struct PhaseSpan {
  int index = 0;       // in m.phases
  double t_start = 0;  // [s]
};

struct ComponentKind {
  const char* name = nullptr;  // scene array-of-tables key: [[cable]], [[anchor]], ...
  // Factory: reads every [[name]] table of the scene into the builder.
  void (*build)(Table& root, ModelBuilder& b) = nullptr;
  // Number of elements of this kind in a Model (0: the kind never runs).
  int (*count)(const Model& m) = nullptr;
  // The effect bits (model.h) its elements call for, so the step runs their stages; the
  // scene's [effects] may still switch them off. Called only when count > 0.
  uint32_t (*effects)(const Model& m) = nullptr;
  // Sizes and fills this kind's part of State (nullptr: nothing of its own).
  void (*init_state)(const Model& m, State& s) = nullptr;
  // Internal forces into s.f (and s.bf/s.bt); nullptr when the kind has none.
  void (*forces)(const Model& m, State& s) = nullptr;
  // Stiffness-proportional (Rayleigh) damping: adds beta K v [N] of its elements (their
  // elastic stiffness, taut elements only) to s.f and books the power to the ledger's
  // damping. Called only in phases with stiffness_damping > 0.
  void (*stiffness_damping)(const Model& m, State& s, double beta) = nullptr;
  // Kinds with their own degrees of freedom (rigid posts): velocity update by h [s],
  // position update by dt (placing their attached nodes), and the collection of the
  // forces on their attached nodes after every force stage. nullptr when none.
  void (*kick)(const Model& m, State& s, double h) = nullptr;
  void (*drift)(const Model& m, State& s) = nullptr;
  void (*gather)(const Model& m, State& s) = nullptr;
  // Adds its kinetic, gravitational and elastic energy [J] to the ledger sample.
  void (*energy)(const Model& m, const State& s, Ledger& e) = nullptr;
  // Adds to each node's bound on omega^2 [1/s^2] for the stable time step (block
  // Gershgorin: sum of k/m_i + k/sqrt(m_i m_j) over its elements), in the state s (a
  // kind whose stiffness changes in a run: sliding segments drain) or, with nullptr, as
  // built; nullptr when none.
  void (*stiffness)(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2,
                    const State* s) = nullptr;
  // Describes the stiffest element of this kind at a node ("" when none), for messages.
  std::string (*stiffest_at)(const Model& m, int node) = nullptr;

  // Reporting (summary.json), called for every registered kind, with elements or not, so a
  // kind writes its sections (even empty ones) itself. begin_phase snapshots, in the
  // kind's part of State, what its phase section compares against; phase_summary adds its
  // keys and warnings to the phase's object at the phase end; run_summary the same for
  // the run as a whole.
  void (*begin_phase)(const Model& m, State& s, const PhaseSpan& p) = nullptr;
  void (*phase_summary)(const Model& m, const State& s, const PhaseSpan& p, nlohmann::json& out,
                        std::vector<std::string>& warnings) = nullptr;
  void (*run_summary)(const Model& m, const State& s, nlohmann::json& out,
                      std::vector<std::string>& warnings) = nullptr;

  // Sensors ([[sensor]] tables). sensor_key: the key that names this kind's element
  // ("dissipator"; two kinds may share one: plain and sliding cables both answer "cable").
  // sensor_find: reads the table's keys and returns the element's index, -1 when the name
  // is not one of this kind's (the next kind with the key is asked), -2 after reporting an
  // error at the table's key; it fills target with the element in words ("cable 'S1',
  // segment 0"). sensor_read: the quantity [N] now. sensor_quantity: what it is, in words.
  const char* sensor_key = nullptr;
  int (*sensor_find)(const Model& m, Table& t, std::string& target) = nullptr;
  double (*sensor_read)(const Model& m, const State& s, int index) = nullptr;
  const char* sensor_quantity = nullptr;

  // Contact segments: the geometry a boulder touches and the frames draw. segments()
  // appends this kind's to the contact set (ContactSet::add: end nodes, its element, the
  // ring a side belongs to); segment_force is the force [N] the element of a segment
  // carries now, for the frames. The contact set lists the kinds by segment_order (it sets
  // the summation order of the contact forces), then by registry order.
  void (*segments)(const Model& m, ContactSet& cs) = nullptr;
  double (*segment_force)(const Model& m, const State& s, int group) = nullptr;
  int segment_order = 0;

  // Dossier rows: this kind's rows of the kit table, from the Model as built, written to
  // summary.json ("kit") for the reports.
  void (*describe)(const Model& m, std::vector<KitRow>& rows) = nullptr;

  // Reported forces: the elements whose peak force the dossier tables beside the named
  // sensors (each cable's largest tension, each anchor's reaction), read at the sensor
  // rate by the runner (procedures/observers.h, ElementPeaks).
  const char* peak_quantity = nullptr;                                         // "cable tension"
  int (*peak_count)(const Model& m) = nullptr;                                 // elements reported
  std::string (*peak_name)(const Model& m, int i) = nullptr;                   // element i's name
  void (*peak_read)(const Model& m, const State& s, double* force) = nullptr;  // [N] each one's now
};

// Registry in build order (points before the cables that use them, ...).
const std::vector<ComponentKind>& component_kinds();
// Index of the kind named `name` in component_kinds(), or -1.
int kind_index(const std::string& name);

// The kinds of a Model that take part in each hook (filled by the builder, in registry
// order), so the step loop walks short lists of function pointers.
void collect_kernels(Model& m);

}  // namespace nf
