#include "components/post.h"

// Placeholder until the post model lands: no scene table, no elements.
namespace nf::post {
void build(Table&, ModelBuilder&) {}
int count(const Model&) { return 0; }
void init_state(const Model&, State&) {}
void kick(const Model&, State&, double) {}
void drift(const Model&, State&) {}
void gather(const Model&, State&) {}
void energy(const Model&, const State&, Ledger&) {}
}  // namespace nf::post
