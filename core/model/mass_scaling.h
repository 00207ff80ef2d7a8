#pragma once
// Selective mass scaling: raise the lumped mass of the nodes whose own stable step is
// below a target until the whole model's estimate reaches it, so a scene can run at a
// larger explicit step. The added mass is real in the run (inertia and weight): the
// accuracy study measures what it costs in the results.
#include "model/model.h"

namespace nf {

// Scales m.nodes.mass in place and records it in m.mass_scaling (call before the State is
// made). Nodes that never move are left alone; rigid bodies and posts keep their masses.
void scale_masses(Model& m, double target_dt);

}  // namespace nf
