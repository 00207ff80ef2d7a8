#pragma once
// The step loop: velocity Verlet (kick, drift, forces, kick). Velocity-dependent forces
// (dashpots, friction, damping) see the half-step velocity. Each stage runs only when the
// Model has its effect; stage counters (always) and timers (when profiling) go to State.
#include "model/state.h"

namespace nf {

// Forces of the current configuration into s.f, s.bf, s.bt (also the anchors' reactions).
void compute_forces(const Model& m, State& s, bool profile = false);
// Advances the state by one step of s.dt (the scene's dt, or a relaxation's own step).
void step(const Model& m, State& s, bool profile = false);

}  // namespace nf
