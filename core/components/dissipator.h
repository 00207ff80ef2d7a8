#pragma once
// (see the data header)
#include "components/registry.h"

namespace nf::dissipator {

void build(Table& root, ModelBuilder& b);  // [[dissipator]]
int count(const Model& m);
void init_state(const Model& m, State& s);
void forces(const Model& m, State& s);
void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2);
std::string stiffest_at(const Model& m, int node);
void energy(const Model& m, const State& s, Ledger& e);

}  // namespace nf::dissipator
