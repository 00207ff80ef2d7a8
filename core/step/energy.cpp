#include "step/energy.h"

#include "components/registry.h"

namespace nf {

void sample_energy(const Model& m, State& s) {
  double kin = 0, grav = 0;
  const double* inertia = node_inertia(m, s);  // [kg]
  for (int i = 0; i < m.nodes.size(); ++i) {
    kin += 0.5 * inertia[i] * s.v[i].squaredNorm();
    grav -= m.nodes.mass[i] * m.gravity.dot(s.x[i]);
  }
  for (int b = 0; b < m.bodies.size(); ++b) {
    if (!s.active[b]) continue;
    kin += body_kinetic(m, s, b);
    grav -= m.bodies.mass[b] * m.gravity.dot(s.bx[b]);
  }
  s.energy.kinetic = kin;
  s.energy.gravitational = m.has(kGravity) ? grav : 0;
  s.energy.elastic = s.contact_elastic + s.ground_elastic;
  for (const ComponentKind& k : component_kinds())
    if (k.energy && k.count && k.count(m) > 0) k.energy(m, s, s.energy);
}

}  // namespace nf
