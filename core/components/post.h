#pragma once
// Rigid posts: base free, hinged or fixed; cables attach at named points; axial compression against the Euler load P_cr = pi^2 E I / L^2.
#include "components/registry.h"

namespace nf::post {

void build(Table& root, ModelBuilder& b);  // [[post]]
int count(const Model& m);
void init_state(const Model& m, State& s);
void kick(const Model& m, State& s, double h);
void drift(const Model& m, State& s);
void gather(const Model& m, State& s);
void energy(const Model& m, const State& s, Ledger& e);

}  // namespace nf::post
