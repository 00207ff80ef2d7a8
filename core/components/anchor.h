#pragma once
// Anchors: a node held fixed (zero displacement). Optionally released once the reaction
// exceeds a force, after which the node moves freely.
#include "components/registry.h"

namespace nf::anchor {
void build(Table& root, ModelBuilder& b);  // [[anchor]]
int count(const Model& m);
void describe(const Model& m, std::vector<KitRow>& rows);  // one row for all anchors
// Reported forces: each anchor's reaction (magnitude; 0 once released).
int peak_count(const Model& m);
std::string peak_name(const Model& m, int anchor);
void peak_read(const Model& m, const State& s, double* force);
uint32_t effects(const Model& m);                          // kAnchorRelease when one lets go above a force
// Reaction of each anchor (the force that keeps its node still) and the release check.
// Runs after all forces are summed, before the velocity update.
void stage(const Model& m, State& s);
// Sensor on an anchor's reaction (its magnitude): key `anchor`.
int sensor_find(const Model& m, Table& t, std::string& target);
double sensor_read(const Model& m, const State& s, int anchor);
}  // namespace nf::anchor
