#include "step/step.h"

#include <cassert>
#include <chrono>

#include "components/anchor.h"
#include "contact/contact.h"

namespace nf {

namespace {

using Clock = std::chrono::steady_clock;

// Runs one stage, counting it and, when profiling, timing it.
template <class F>
inline void run_stage(State& s, Stage st, bool profile, F&& fn) {
  ++s.stats.calls[st];
  if (!profile) {
    fn();
    return;
  }
  const auto t0 = Clock::now();
  fn();
  s.stats.seconds[st] += std::chrono::duration<double>(Clock::now() - t0).count();
}

// Runs a list of component kernels; when profiling, times each one against its kind.
inline void run_kernels(const Model& m, State& s, bool profile, const std::vector<void (*)(const Model&, State&)>& fns,
                        const std::vector<int>& kinds) {
  if (!profile) {
    for (auto* fn : fns) fn(m, s);
    return;
  }
  for (size_t k = 0; k < fns.size(); ++k) {
    const auto t0 = Clock::now();
    fns[k](m, s);
    s.stats.kind_seconds[kinds[k]] += std::chrono::duration<double>(Clock::now() - t0).count();
  }
}

inline void body_omega(const Model& m, State& s) {
  for (int b = 0; b < m.bodies.size(); ++b) s.bw[b] = angular_velocity(m, s, b);
}

// v += h a (nodes and bodies).
inline void kick(const Model& m, State& s, double h) {
  const int n = m.nodes.size();
  Vec3* v = s.v.data();
  const Vec3* f = s.f.data();
  const double* w = s.inv_mass.data();
  for (int i = 0; i < n; ++i) v[i] += (h * w[i]) * f[i];
  if (m.has(kBodies)) {
    for (int b = 0; b < m.bodies.size(); ++b) {
      if (b == s.driven) {
        // The driver cancels the body's force and torque: its work is brought in from outside.
        s.energy.external -= h * s.bf[b].dot(s.bv[b]);
        continue;
      }
      s.bv[b] += (h / inertial_mass(m, s, b)) * s.bf[b];
      s.bL[b] += h * s.bt[b];
    }
    body_omega(m, s);
  }
  for (auto* fn : m.kick_kernels) fn(m, s, h);
}

inline void drift(const Model& m, State& s) {
  const double dt = s.dt;
  const int n = m.nodes.size();
  Vec3* x = s.x.data();
  const Vec3* v = s.v.data();
  for (int i = 0; i < n; ++i) x[i] += dt * v[i];
  if (m.has(kBodies)) {
    for (int b = 0; b < m.bodies.size(); ++b) {
      s.bx[b] += dt * s.bv[b];
      const double wn = s.bw[b].norm();
      if (wn > 0) s.bq[b] = (Quat(Eigen::AngleAxisd(wn * dt, s.bw[b] / wn)) * s.bq[b]).normalized();
    }
    body_omega(m, s);  // the half-step angular velocity in the new orientation
  }
  for (auto* fn : m.drift_kernels) fn(m, s);
}

}  // namespace

void compute_forces(const Model& m, State& s, bool profile) {
  // Gravity doubles as the clearing pass: f = m g (or 0).
  run_stage(s, kStageGravity, profile, [&] {
    const int n = m.nodes.size();
    Vec3* f = s.f.data();
    if (m.has(kGravity)) {
      const double* mass = m.nodes.mass.data();
      for (int i = 0; i < n; ++i) f[i] = mass[i] * m.gravity;
      // A boulder waiting for its launch (or removed) feels nothing and stays put.
      for (int b = 0; b < m.bodies.size(); ++b)
        s.bf[b] = s.active[b] ? Vec3(m.bodies.mass[b] * m.gravity) : Vec3::Zero();
    } else {
      for (int i = 0; i < n; ++i) f[i].setZero();
      for (int b = 0; b < m.bodies.size(); ++b) s.bf[b].setZero();
    }
    for (int b = 0; b < m.bodies.size(); ++b) s.bt[b].setZero();
  });
  run_stage(s, kStageComponents, profile, [&] { run_kernels(m, s, profile, m.force_kernels, m.force_kernel_kind); });
  if (m.has(kContact)) run_stage(s, kStageContact, profile, [&] { contact::boulder_stage(m, s); });
  if (m.has(kGround)) run_stage(s, kStageGround, profile, [&] { contact::ground_stage(m, s); });
  if (m.has(kDamping) && s.damping > 0)
    run_stage(s, kStageDamping, profile, [&] {
      // Mass-proportional damping f = -alpha m v, with the half-step velocity.
      const double a = s.damping;
      const double* inertia = node_inertia(m, s);  // [kg]
      double p = 0;                                // [W] dissipated power
      for (int i = 0; i < m.nodes.size(); ++i) {
        if (s.inv_mass[i] == 0) continue;
        const double c = a * inertia[i];
        s.f[i] -= c * s.v[i];
        p += c * s.v[i].squaredNorm();
      }
      for (int b = 0; b < m.bodies.size(); ++b) {
        const double mb = inertial_mass(m, s, b);
        s.bf[b] -= a * mb * s.bv[b];
        s.bt[b] -= a * s.bL[b];
        p += a * (mb * s.bv[b].squaredNorm() + s.bL[b].dot(s.bw[b]));
      }
      s.energy.damping += p * s.dt;
    });
  if (m.has(kStiffnessDamping) && s.stiffness_damping > 0)
    run_stage(s, kStageDamping, profile, [&] {
      for (auto k : m.damping_kernels) k(m, s, s.stiffness_damping);
    });
  // Kinds with their own degrees of freedom collect the forces on their attached nodes.
  if (!m.gather_kernels.empty())
    run_stage(s, kStageComponents, profile,
              [&] { run_kernels(m, s, profile, m.gather_kernels, m.gather_kernel_kind); });
  if (m.anchors.size() > 0) run_stage(s, kStageAnchors, profile, [&] { anchor::stage(m, s); });
}

void step(const Model& m, State& s, bool profile) {
  assert(s.dt > 0 && s.x.size() == static_cast<size_t>(m.nodes.size()) && s.f.size() == s.x.size());
  run_stage(s, kStageIntegrate, profile, [&] {
    kick(m, s, 0.5 * s.dt);
    drift(m, s);
  });
  s.t_x = s.t_base + static_cast<double>(s.step + 1 - s.step_base) * s.dt;  // no drift from summing dt
  compute_forces(m, s, profile);
  run_stage(s, kStageIntegrate, profile, [&] { kick(m, s, 0.5 * s.dt); });
  --s.stats.calls[kStageIntegrate];  // one integration per step, in two halves
  ++s.step;
  s.t = s.t_x;
}

}  // namespace nf
