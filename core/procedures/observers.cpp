#include "procedures/observers.h"

#include "measures/channel_filter.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>

#include "components/post.h"
#include "components/registry.h"
#include "measures/barrier.h"
#include "step/energy.h"
#include "step/step.h"

namespace nf {

void SensorSampler::read(const Model& m, const State& s) {
  const std::vector<ComponentKind>& kinds = component_kinds();
  for (int k = 0; k < m.sensors.size(); ++k) {
    assert(m.sensors.kind[k] >= 0 && m.sensors.kind[k] < static_cast<int>(kinds.size()));
    value[k] = kinds[m.sensors.kind[k]].sensor_read(m, s, m.sensors.index[k]);
    max[k] = std::max(max[k], value[k]);
    if (keep && series[k].size() < series[k].capacity()) series[k].push_back(value[k]);
  }
}

void SensorSampler::sample(const Model& m, const State& s, std::vector<double>& out) const {
  const std::vector<ComponentKind>& kinds = component_kinds();
  for (int k = 0; k < m.sensors.size(); ++k) out[k] = kinds[m.sensors.kind[k]].sensor_read(m, s, m.sensors.index[k]);
}

void UniformSampler::start(double t_start, double dt_sample, const std::vector<double>& v0) {
  t0 = t_prev = t_start;
  period = dt_sample;
  k = 1;
  v_prev = v0;
  out = v0;
}

void SensorSampler::reset_max(bool keep_series, size_t samples) {
  std::fill(max.begin(), max.end(), 0.0);
  keep = keep_series;
  for (std::vector<double>& v : series) {
    v.clear();
    if (keep) v.reserve(samples);
  }
}

std::vector<double> SensorSampler::filtered_max(double dt, double cfc) const {
  std::vector<double> out;
  if (!keep || !measures::cfc_possible(dt, cfc)) return out;
  for (const std::vector<double>& v : series) {
    double peak = 0;  // [N]
    for (double x : measures::cfc_filter(v, dt, cfc)) peak = std::max(peak, x);
    out.push_back(peak);
  }
  return out;
}

ElementPeaks::ElementPeaks(const Model& m) {
  const std::vector<ComponentKind>& all = component_kinds();
  for (int k = 0; k < static_cast<int>(all.size()); ++k) {
    if (!all[k].peak_read || !all[k].count || all[k].count(m) == 0) continue;
    const int n = all[k].peak_count(m);
    if (n == 0) continue;
    kinds.push_back(k);
    first.push_back(static_cast<int>(name.size()));
    for (int i = 0; i < n; ++i) kind.push_back(k), name.push_back(all[k].peak_name(m, i));
  }
  now.assign(name.size(), 0.0);
  peak.assign(name.size(), 0.0);
  t_peak.assign(name.size(), 0.0);
}

void ElementPeaks::read(const Model& m, const State& s) {
  const std::vector<ComponentKind>& all = component_kinds();
  for (size_t j = 0; j < kinds.size(); ++j) all[kinds[j]].peak_read(m, s, now.data() + first[j]);
  for (size_t e = 0; e < now.size(); ++e)
    if (now[e] > peak[e]) peak[e] = now[e], t_peak[e] = s.t;
}

void ElementPeaks::reset() {
  std::fill(peak.begin(), peak.end(), 0.0);
  std::fill(t_peak.begin(), t_peak.end(), 0.0);
}

void EnergyWatch::start(const State& s) {
  e0 = s.energy.total();
  grav0 = s.energy.gravitational;
}

bool EnergyWatch::check(const Model& m, State& s, std::string& message) {
  sample_energy(m, s);
  const Ledger& e = s.energy;
  const double tot = e.total() - e.external;
  const double moved = e.kinetic + e.elastic + e.dissipated() + std::abs(e.gravitational - grav0);
  double vmax = 0;
  for (int i = 0; i < m.nodes.size(); ++i) vmax = std::max(vmax, s.v[i].squaredNorm());
  for (int b = 0; b < m.bodies.size(); ++b) vmax = std::max(vmax, s.bv[b].squaredNorm());
  vmax = std::sqrt(vmax);
  const bool finite = std::isfinite(tot) && std::isfinite(moved) && std::isfinite(vmax);
  if (finite) {
    scale = std::max(scale, moved);
    max_err = std::max(max_err, std::abs(tot - e0));
  }
  const double growth = tot - e0;
  const bool blowup = finite && growth > m.instability_energy_rel * scale && growth > 1e-3;
  const bool too_fast = finite && vmax > 2000;
  if (finite && !blowup && !too_fast) return true;
  char buf[384];
  std::snprintf(buf, sizeof buf, "run unstable at t = %.6g s (step %lld, phase '%s'): %s; ", s.t,
                static_cast<long long>(s.step), m.phases[s.phase].name.c_str(),
                !finite  ? "non-finite state"
                : blowup ? "the energy grew without a source"
                         : "a speed above 2000 m/s");
  message = buf + culprit(m, s);
  std::snprintf(buf, sizeof buf, " (energy balance error %.3g %%, dt = %.4g s, estimated critical step %.4g s)",
                100 * (finite ? growth / std::max(scale, 1e-300) : NAN), s.dt, m.dt_critical);
  message += buf;
  return false;
}

std::string culprit(const Model& m, const State& s) {
  int worst = -1;
  double vmax = -1;
  for (int i = 0; i < m.nodes.size(); ++i) {
    if (!s.x[i].allFinite() || !s.v[i].allFinite()) {
      worst = i;
      vmax = kInf;
      break;
    }
    const double v = s.v[i].norm();
    if (v > vmax) {
      vmax = v;
      worst = i;
    }
  }
  // A boulder faster than every node carries the blow-up (a launch, a contact that throws
  // it): name it, not a node that barely moves.
  int fast_body = -1;
  double vbody = vmax;
  for (int b = 0; b < m.bodies.size(); ++b)
    if (s.bx[b].allFinite() && s.bv[b].allFinite() && s.bv[b].norm() > vbody) {
      vbody = s.bv[b].norm();
      fast_body = b;
    }
  std::string out;
  char buf[256];
  if (fast_body >= 0) {
    std::snprintf(buf, sizeof buf, "boulder '%s' at %.4g m/s, faster than every node (the fastest: '%s' at %.4g m/s)",
                  m.bodies.name[fast_body].c_str(), vbody, worst >= 0 ? m.nodes.name[worst].c_str() : "-",
                  std::max(vmax, 0.0));
    out = buf;
    if (s.n_contacts > 0) out += "; it touches the barrier: the contact penalty carries it";
  } else if (worst >= 0) {
    if (vmax == kInf) {
      std::snprintf(buf, sizeof buf, "node '%s' has a non-finite position or velocity", m.nodes.name[worst].c_str());
    } else {
      std::snprintf(buf, sizeof buf, "fastest node '%s' at %.4g m/s", m.nodes.name[worst].c_str(), vmax);
    }
    out = buf;
    // Each kind names its stiffest element at the node; several kinds can meet there.
    std::vector<std::string> el;
    for (const ComponentKind& k : component_kinds())
      if (k.stiffest_at && k.count && k.count(m) > 0) {
        const std::string d = k.stiffest_at(m, worst);
        if (!d.empty()) el.push_back(d);
      }
    for (size_t i = 0; i < el.size(); ++i)
      out += (i == 0 ? (el.size() > 1 ? "; the stiffest elements there: " : "; its stiffest element is ") : ", and ") +
             el[i];
  }
  for (int b = 0; b < m.bodies.size(); ++b)
    if (!s.bx[b].allFinite() || !s.bv[b].allFinite())
      out += (out.empty() ? "" : "; ") + ("boulder '" + m.bodies.name[b] + "' has a non-finite state");
  return out;
}

const std::vector<uint8_t>& LooseNodes::get(const Model& m, const State& s) {
  if (s.ring.n_broken == at_) return loose_;
  at_ = s.ring.n_broken;
  const ContactSet& cs = m.contact_set;
  loose_.assign(m.nodes.size(), 1);
  for (int p = 0; p < cs.segments(); ++p)
    if (cs.seg_ring[p] < 0 || !s.ring.broken[cs.seg_ring[p]]) loose_[cs.seg0[p]] = loose_[cs.seg1[p]] = 0;
  for (int n : cs.lone_node) loose_[n] = 0;
  for (int n = 0; n < m.nodes.size(); ++n)
    if (s.inv_mass[n] == 0) loose_[n] = 0;  // anchored
  return loose_;
}

double downstream_extent(const Model& m, const State& s, const Vec3& dir, const std::vector<uint8_t>& loose) {
  double far = -kInf;
  for (int n = 0; n < m.nodes.size(); ++n)
    if (!loose[n]) far = std::max(far, s.x[n].dot(dir));
  return far;
}

bool ImpactTracker::step(const State& s, const Phase& p, const Vec3& dir) {
  const int ib = p.boulder;
  if (t_contact < 0 && s.n_contacts > 0) t_contact = s.t, x_contact = s.bx[ib];
  if (t_contact < 0) return false;
  travel = std::max(travel, (s.bx[ib] - x_contact).dot(dir));
  if (t_braked < 0 && s.bv[ib].dot(dir) <= 0) t_braked = s.t;
  return p.stop_speed > 0 && s.bv[ib].norm() < p.stop_speed;
}

void DeflectionTracker::frame(const Model& m, const State& s, const Phase& p, const std::vector<Vec3>& x_pretest,
                              const std::vector<Vec3>& x_start, const Vec3& dir, const std::vector<uint8_t>& loose) {
  const double defl = measures::max_deflection(s.x, x_pretest, dir, loose);
  if (defl > max) max = defl, t_max = s.t;
  max_phase = std::max(max_phase, measures::max_deflection(s.x, x_start, dir, loose));
  if (p.type == PhaseType::kImpact) min_height = std::min(min_height, measures::barrier_height(m, s.x, dir));
}

void DeflectionTracker::last(const State& s, const std::vector<Vec3>& x_pretest, const std::vector<Vec3>& x_start,
                             const Vec3& dir, const std::vector<uint8_t>& loose) {
  max = std::max(max, measures::max_deflection(s.x, x_pretest, dir, loose));
  max_phase = std::max(max_phase, measures::max_deflection(s.x, x_start, dir, loose));
}

Residual out_of_balance(const Model& m, const State& s, double wscale) {
  double fmax = 0;
  int at_node = -1, at_post = -1, at_body = -1;  // where it is largest
  const double* inertia = node_inertia(m, s);    // [kg] as the damping stage
  for (int n = 0; n < m.nodes.size(); ++n)
    if (s.inv_mass[n] > 0) {
      const double r = (s.f[n] + s.damping * inertia[n] * s.v[n]).norm();
      if (r > fmax) fmax = r, at_node = n;
    }
  // A post still turning is no equilibrium either (its nodes are not free nodes).
  if (m.posts.size() > 0) {
    int which = -1;
    const double r = post::residual_force(m, s, m.has(kDamping) ? s.damping : 0.0, &which);
    if (r > fmax) fmax = r, at_post = which, at_node = -1;
  }
  // Nor is a boulder still sinking into the net.
  for (int b = 0; b < m.bodies.size(); ++b)
    if (s.active[b]) {
      const double r = (s.bf[b] + s.damping * inertial_mass(m, s, b) * s.bv[b]).norm();
      if (r > fmax) fmax = r, at_body = b, at_node = at_post = -1;
    }
  Residual out;
  out.value = fmax / wscale;
  out.at = at_body >= 0   ? "boulder '" + m.bodies.name[at_body] + "'"
           : at_post >= 0 ? "post '" + m.posts.name[at_post] + "'"
           : at_node >= 0 ? "node '" + m.nodes.name[at_node] + "'"
                          : "";
  return out;
}

void BoulderActions::park(int b, bool on) {
  const int nprim = m.contact_set.segments() + static_cast<int>(m.contact_set.lone_node.size());
  s.active[b] = on;
  std::fill_n(s.contact_on.begin() + static_cast<size_t>(b) * nprim, nprim, 0);
  std::fill_n(s.contact_u.begin() + static_cast<size_t>(b) * nprim, nprim, Vec3::Zero());
}

void BoulderActions::take_out(int b) {
  park(b, false);
  s.bx[b] = m.bodies.x0[b];
  s.bv[b].setZero();
  s.bL[b].setZero();
  s.bw[b].setZero();
}

template <class Action>
void BoulderActions::booked(Action act) {
  sample_energy(m, s);
  const double e_before = s.energy.total();
  act();
  compute_forces(m, s, profile);
  sample_energy(m, s);
  s.energy.external += s.energy.total() - e_before;
}

void BoulderActions::begin_phase(const Phase& p) {
  if (p.remove.empty() && p.boulder < 0) return;
  booked([&] {
    for (int b : p.remove) take_out(b);
    if (p.boulder < 0) return;
    const int b = p.boulder;
    park(b, true);
    s.bx[b] = p.launch_position;
    s.bv[b] = p.launch_velocity;
    s.bq[b] = m.bodies.q0[b];
    const Mat3 R = s.bq[b].toRotationMatrix();
    s.bw[b] = m.bodies.w0[b];
    s.bL[b] = R * m.bodies.inertia[b].cwiseProduct(R.transpose() * s.bw[b]);
  });
}

bool BoulderActions::take_out_passed(const Phase& p, const Vec3& dir, const std::vector<uint8_t>& loose,
                                     std::vector<std::string>& warnings, double& v_out) {
  bool any = false;
  const double far = downstream_extent(m, s, dir, loose);
  for (int b = 0; b < m.bodies.size(); ++b) {
    if (!s.active[b]) continue;
    if (s.bx[b].dot(dir) - m.bodies.shape[b].bound_radius <= far + 1.0) continue;
    any = true;
    v_out = std::max(v_out, s.bv[b].norm());
    booked([&] { take_out(b); });
    char buf[200];
    std::snprintf(buf, sizeof buf, "boulder '%s' went through the net; taken out of the scene at t = %.4f s (%s)",
                  m.bodies.name[b].c_str(), s.t, p.name.c_str());
    warnings.push_back(buf);
  }
  return any;
}

}  // namespace nf
