#include "model/mass_scaling.h"

#include <cmath>

#include "model/stable_dt.h"

namespace nf {

void scale_masses(Model& m, double target_dt) {
  MassScaling& r = m.mass_scaling;
  r = MassScaling{};
  r.target_dt = target_dt;
  const int n = m.nodes.size();
  double total = 0;
  for (int i = 0; i < n; ++i) total += m.nodes.mass[i];
  const std::vector<double> mass0 = m.nodes.mass;
  // A node's bound falls as 1/m for its own elements' k/m_i terms and as 1/sqrt(m) for the
  // coupling terms, so scaling by (target/dt_i)^2 overshoots slightly at first and the
  // neighbours' scaling then relaxes it: a few passes settle it.
  for (int pass = 0; pass < 30; ++pass) {
    double kc = 0, zeta = 0;
    const std::vector<double> w2 = node_omega2(m, &kc, &zeta);
    const double damp = dashpot_factor(zeta);
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      if (!(w2[i] > 0) || !(m.nodes.mass[i] > 0)) continue;
      const double dti = 2 / std::sqrt(w2[i]) * damp;
      if (dti >= target_dt) continue;
      const double f = (target_dt / dti) * (target_dt / dti) * 1.01;  // 1 % margin
      m.nodes.mass[i] *= f;
      changed = true;
    }
    if (!changed) break;
  }
  for (int i = 0; i < n; ++i)
    if (m.nodes.mass[i] != mass0[i]) {
      ++r.nodes;
      r.added_kg += m.nodes.mass[i] - mass0[i];
    }
  r.added_rel = total > 0 ? r.added_kg / total : 0;
  r.dt_critical = estimate_stable_step(m).dt_critical;
}

}  // namespace nf
