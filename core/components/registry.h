#pragma once
// The one table of component kinds: a kind is a file pair in core/components/ and one row
// in registry.cpp (its scene table, its factory and the stages it takes part in, by name).
// The step loop calls each kind once per stage (never per element) and only when the kind
// has elements in the Model. A kind with contact segments, sensors or dossier rows is
// still also named in model/builder.cpp, io/run_file.cpp, viz/ and reports/.
#include <string>
#include <vector>

#include "model/builder.h"
#include "model/state.h"

namespace nf {

struct ComponentKind {
  const char* name = nullptr;  // scene array-of-tables key: [[cable]], [[anchor]], ...
  // Factory: reads every [[name]] table of the scene into the builder.
  void (*build)(Table& root, ModelBuilder& b) = nullptr;
  // Number of elements of this kind in a Model (0: the kind never runs).
  int (*count)(const Model& m) = nullptr;
  // Sizes and fills this kind's part of State (nullptr: nothing of its own).
  void (*init_state)(const Model& m, State& s) = nullptr;
  // Internal forces into s.f (and s.bf/s.bt); nullptr when the kind has none.
  void (*forces)(const Model& m, State& s) = nullptr;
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
  void (*stiffness)(const Model& m, const std::vector<double>& inv_mass,
                    std::vector<double>& omega2, const State* s) = nullptr;
  // Describes the stiffest element of this kind at a node ("" when none), for messages.
  std::string (*stiffest_at)(const Model& m, int node) = nullptr;
};

// Registry in build order (points before the cables that use them, ...).
const std::vector<ComponentKind>& component_kinds();

// The kinds of a Model that take part in each hook (filled by the builder, in registry
// order), so the step loop walks short lists of function pointers.
void collect_kernels(Model& m);

}  // namespace nf
