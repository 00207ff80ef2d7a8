#pragma once
// Sliding cables (the curtain effect): a cable through an ordered route of points whose
// material moves between neighbouring segments where it passes a sliding point, obeying
// the capstan law T_high <= T_low exp(mu theta). Solved every step with an active set for
// stick / slip: each run of slipping points is one scalar equation in one tension.
#include "components/registry.h"

namespace nf::sliding_cable {

// How cable-net and cable-post connections behave (barriers.md section 3).
enum class Curtain { kCEF, kCENF, kNCE, kNSL };

void build(Table& root, ModelBuilder& b);  // [[sliding_cable]] and the root key `curtain`
int count(const Model& m);
void describe(const Model& m, std::vector<KitRow>& rows);  // the curtain switch and each cable
// Reported forces: each sliding cable's largest segment tension.
int peak_count(const Model& m);
std::string peak_name(const Model& m, int cable);
void peak_read(const Model& m, const State& s, double* force);
// kSliding where a point slides (NSL turns cables into bars), kSlidingFriction with friction.
uint32_t effects(const Model& m);
void init_state(const Model& m, State& s);
void forces(const Model& m, State& s);
void stiffness_damping(const Model& m, State& s, double beta);  // taut segments, k = E A / rest
void energy(const Model& m, const State& s, Ledger& e);
void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2, const State* s);
std::string stiffest_at(const Model& m, int node);
// Sensor on one segment of a sliding cable: keys `cable` and `segment`.
int sensor_find(const Model& m, Table& t, std::string& target);
double sensor_read(const Model& m, const State& s, int segment);
void segments(const Model& m, ContactSet& cs);  // every segment
double segment_force(const Model& m, const State& s, int segment);
// The solver's cost and honesty counters (sliding_*) and a warning when more than 1 % of
// the solves that moved material left the capstan law violated.
void run_summary(const Model& m, const State& s, nlohmann::json& out, std::vector<std::string>& warnings);

// Raises each segment's rest_min so that no sliding segment can shorten past the length at
// which its stiffness EA / l would take one of its nodes' stable step below dt: the point
// draining it holds there instead (the step stays stable whatever the sliding does). Each
// node's headroom, what its bound leaves above its other elements at dt, is shared by its
// sliding segments in proportion to their initial stiffness. Call once the Model is
// complete (masses final). Returns the number of segments whose minimum it raised.
int limit_shortening(Model& m);

// Redistributes the material of cable c for the current node positions (the solver the
// force kernel calls; exposed for tests). Returns the friction work of the step [J].
double solve(const Model& m, State& s, int c);

}  // namespace nf::sliding_cable
