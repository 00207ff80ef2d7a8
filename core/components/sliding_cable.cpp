#include "components/sliding_cable.h"

// Placeholder until the model lands: no scene table, no elements.
namespace nf::sliding_cable {
void build(Table&, ModelBuilder&) {}
int count(const Model&) { return 0; }
void init_state(const Model&, State&) {}
void forces(const Model&, State&) {}
void stiffness(const Model&, const std::vector<double>&, std::vector<double>&) {}
std::string stiffest_at(const Model&, int) { return ""; }
void energy(const Model&, const State&, Ledger&) {}
}  // namespace nf::sliding_cable
