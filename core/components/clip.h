#pragma once
// Clips: tension-only stiff bars joining a net node to a cable node, which break (for good)
// when their tension exceeds a break force. Data layout in clip_data.h, the model in clip.cpp.
#include "components/registry.h"

namespace nf::clip {

// Tension [N] of a clip of stiffness k [N/m] and rest length l0 [m] at length len [m]
// (tension only: 0 when slack).
inline double tension(double k, double l0, double len) { return len > l0 ? k * (len - l0) : 0.0; }

// Index of the clip named `name`, or -1 (cold: for measures and tests).
int find(const Model& m, const std::string& name);
// Clips broken so far.
int broken_count(const State& s);

void build(Table& root, ModelBuilder& b);  // [[clip]]
int count(const Model& m);
void describe(const Model& m, std::vector<KitRow>& rows);  // a row per [[clip]] table
uint32_t effects(const Model& m);                          // kRupture: clips break at their break force
void init_state(const Model& m, State& s);
void forces(const Model& m, State& s);
void stiffness_damping(const Model& m, State& s, double beta);  // taut, intact clips
void energy(const Model& m, const State& s, Ledger& e);
void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2, const State* s);
std::string stiffest_at(const Model& m, int node);
void begin_phase(const Model& m, State& s, const PhaseSpan& p);
// Sensor on a clip's tension: key `clip`.
int sensor_find(const Model& m, Table& t, std::string& target);
double sensor_read(const Model& m, const State& s, int clip);
// Clips broken so far and in the phase (clips_broken_list).
void phase_summary(const Model& m, const State& s, const PhaseSpan& p, nlohmann::json& out,
                   std::vector<std::string>& warnings);

}  // namespace nf::clip
