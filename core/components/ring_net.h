#pragma once
// Ring nets: rings of 4 contact nodes and 7 elastoplastic linkages (4 sides, 2 diagonals,
// 1 tension-only perimeter loop), generated as R alternated rows of N rings; optional
// rupture at the ultimate ring tension. Data layout in ring_net_data.h, model and
// calibration in ring_net.cpp.
#include "components/registry.h"

namespace nf::ring_net {

// The calibration rule: a ring type's laws from its wire bundle (see ring_net.cpp).
// ultimate_tension may be kInf (no rupture; the laws then use the bundle's strength).
RingType derive(const std::string& name, double diameter, int windings, double wire_diameter, double wire_youngs,
                double density, double ultimate_tension);
// The shipped ring types, "R275" (barrier A) and "R350" (barrier B); nullptr otherwise.
const RingType* builtin(const std::string& name);

// Name of lattice node [i, j] of a ring net: "<net>[i,j]".
std::string node_name(const std::string& net, int i, int j);

void build(Table& root, ModelBuilder& b);  // [[ring_type]], [[ring_net]]
int count(const Model& m);
// The ring types used, then each net (value opening_m: its ring diameter).
void describe(const Model& m, std::vector<KitRow>& rows);
// kPlasticity when any linkage yields, kRupture when any ring type has a finite ultimate.
uint32_t effects(const Model& m);
void init_state(const Model& m, State& s);
void forces(const Model& m, State& s);
// Intact rings: sides and diagonals at their elastic k, the perimeter (taut) at E A / (pi D)
// on the rate of its length (the sum of the sides').
void stiffness_damping(const Model& m, State& s, double beta);
// forces() with at most `lanes` rings per SIMD group (1: ring by ring, the reference; 4:
// AVX where the CPU has it); returns the width used. Both give the same bits (tested).
int forces_lanes(const Model& m, State& s, int lanes);
void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2, const State* s);
std::string stiffest_at(const Model& m, int node);
void energy(const Model& m, const State& s, Ledger& e);
void begin_phase(const Model& m, State& s, const PhaseSpan& p);
// The 4 sides of every ring (skipped by the contact once the ring is torn); the force is
// the ring's strand tension (0 once torn).
void segments(const Model& m, ContactSet& cs);
double segment_force(const Model& m, const State& s, int ring);
// The phase's largest ring tension and its ruptures (rings_broken_list), with a warning
// naming the first torn ring.
void phase_summary(const Model& m, const State& s, const PhaseSpan& p, nlohmann::json& out,
                   std::vector<std::string>& warnings);

}  // namespace nf::ring_net
