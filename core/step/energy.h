#pragma once
// Energy ledger: samples the kinetic, gravitational and elastic terms into s.energy (the
// dissipated terms accumulate in the stages that dissipate).
#include "model/state.h"

namespace nf {

void sample_energy(const Model& m, State& s);

}  // namespace nf
