#include "procedures/relaxation.h"

#include <algorithm>
#include <cmath>

#include "components/post.h"
#include "contact/contact.h"
#include "model/stable_dt.h"

namespace nf {

namespace {

// [-] A boulder's fictitious inertia over the least its contacts allow (which leaves its
// own step 2.5 times the relaxation's). On its own mass a 660 kg block creeps for seconds
// against a net the kinetic damping keeps stopping. With the nodes on their masses the
// least made it chatter against its contacts and keep the net's kinetic energy peaking
// (barrier A's hold: 100k steps at 1, 78k at 10, 97k at 100); with the nodes on
// fictitious inertia too it settles with them (A's hold: 21.5k steps at 1, 37.0k at 3,
// 69.7k at 10; B's holds, which the posts end, 0.94-1.01 s of relaxation at 1 and 10).
constexpr double kBoulderInertiaMargin = 1;

// After every peak of the kinetic energy the free nodes' velocities are damped by 1 - a per
// step: a = kPeakDamping [-] from the peak, falling by kPeakDampingDecay per step after
// kPeakDampingDelay steps, left at 0 below kPeakDampingFloor (~ 550 steps on). The
// schedule is FIRE's for its mixing factor (Bitzek et al. 2006, PRL 97 170201), without
// its steering of v towards f. The motion that restarts from rest after a peak is first
// the fast modes' (largest accelerations): they are damped out there, and the slow modes,
// which take longer to start, then run free to the next peak. Relaxation steps over 4
// round-off runs: barrier B 244k on kinetic damping with the scene's 5 /s of mass-
// proportional damping, 215k on kinetic damping alone, 190k with this; barrier A 46.4k,
// 47.5k, 36.7k. The start 0.1 / 0.5 or the decay 0.98 / 0.995 gave 189-199k on B
// (within the runs' spread). FIRE's steering as well: 184-196k, and steered by the
// whole net's |v| / |f| a stiff node took velocity kicks far above dt f / m: it chattered
// at +-10 N (a period of 3 steps) and held one removal for 0.9 s.
constexpr double kPeakDamping = 0.25;
constexpr double kPeakDampingDecay = 0.99;
constexpr int kPeakDampingDelay = 5;  // [steps]
constexpr double kPeakDampingFloor = 1e-3;

// [1/s^2] The free nodes' largest bound in w2 (node_omega2), the one the posts and the
// nodes are put at half of: the posts' attachments move with their posts and anchored
// nodes not at all (inverse mass 0 in the state), so neither counts.
double free_nodes_bound(const Model& m, const State& s, const std::vector<double>& w2) {
  double w2n = 0;
  for (int n = 0; n < m.nodes.size(); ++n)
    if (s.inv_mass[n] > 0) w2n = std::max(w2n, w2[n]);
  return w2n;
}

}  // namespace

Relaxation::Relaxation(const Model& m, State& s, const Phase& p)
    : m_(m), s_(s), p_(p), post_scale_(m.posts.size(), 1.0), alpha_(kPeakDamping) {
  active_ = p.type == PhaseType::kEquilibrium && p.kinetic_damping && p.step_ratio > 0;
  if (!active_) return;
  if (m.posts.size() > 0) posts_on_fictitious_inertia();
  nodes_on_fictitious_inertia();
  keep_step();  // the lighter nodes' cross terms raise their stiff neighbours' bounds
}

void Relaxation::posts_on_fictitious_inertia() {
  const Model& m = m_;
  State& s = s_;
  // Each post's rotation at half the nodes' bound, never above its own inertia. On their
  // own a heavy post on soft cables turns for seconds after the net has settled (barrier
  // B's holds: the residual largest at the posts for 2 s). Barrier A at the nodes' bound:
  // equilibrium 28,900 steps (30,000 at half), but the hold no longer converges in 3 s; at
  // a quarter: 34,100.
  const std::vector<double> w2 = node_omega2(m, nullptr, nullptr, &s);
  const double w2n = free_nodes_bound(m, s, w2);
  const double ke0 = post::kinetic(m, s);
  for (int q = 0; q < m.posts.size(); ++q) {
    const double g = 2 * post::omega2_of(m, w2, q) / w2n;
    if (!(g > 0 && g < 1)) continue;
    post::scale_inertia(s, q, g);
    post_scale_[q] = g;
  }
  s.energy.damping += ke0 - post::kinetic(m, s);
}

// Each free node at half the nodes' bound too, never above its own mass: dynamic
// relaxation's nodal masses (Underwood). A node the step leaves headroom (a cable point:
// soft segments, little mass beside the net's stiff rings) gets lighter, and the slow
// modes of such parts speed up to the net's pace: on their own masses barrier B's slack
// cable spans creep for seconds under a kinetic damping the net's fast modes keep
// triggering (both removals at their 3 s limit). The step is estimated again with these
// inertias (step()); the velocities are kept, the kinetic energy that goes is booked.
void Relaxation::nodes_on_fictitious_inertia() {
  const Model& m = m_;
  State& s = s_;
  const std::vector<double> w2 = node_omega2(m, nullptr, nullptr, &s);
  const double w2n = free_nodes_bound(m, s, w2);
  if (!(w2n > 0)) return;
  s.node_inertia = m.nodes.mass;
  w2_cap_ = w2n;
  for (int n = 0; n < m.nodes.size(); ++n) {
    const double g = 2 * w2[n] / w2n;
    if (!(s.inv_mass[n] > 0 && g > 0 && g < 1)) continue;
    s.energy.damping += 0.5 * (1 - g) * m.nodes.mass[n] * s.v[n].squaredNorm();
    s.node_inertia[n] = g * m.nodes.mass[n];
    s.inv_mass[n] = 1 / s.node_inertia[n];
  }
}

// A node's bound rises as the net settles (a sliding segment drained shorter, a boulder's
// contacts taken up): on the inertia it started with, the node would take the step down
// with it, and every other node's progress per step with the step (barrier B's second
// hold: from 1.8e-5 to 1.4e-5 s, set by a drained segment of a seam cable, then by a clip
// at a clip point). It gets the inertia that takes its bound back to the cap instead,
// its momentum kept (the kinetic energy that goes is booked as damping). Its cross terms
// with its neighbours scale as the square root of its inverse inertia, so one pass can
// leave it a little above the cap: the next frame's takes it closer, and the step is
// always estimated from the bounds as they are.
void Relaxation::keep_step() {
  if (!active_ || s_.node_inertia.empty() || !(w2_cap_ > 0)) return;
  const std::vector<double> w2 = node_omega2(m_, nullptr, nullptr, &s_);
  for (int n = 0; n < m_.nodes.size(); ++n) {
    if (!(s_.inv_mass[n] > 0 && w2[n] > w2_cap_)) continue;
    const double r = w2[n] / w2_cap_;  // [-] the rise of its inertia
    s_.energy.damping += 0.5 * s_.node_inertia[n] * s_.v[n].squaredNorm() * (1 - 1 / r);
    s_.v[n] /= r;
    s_.node_inertia[n] *= r;
    s_.inv_mass[n] = 1 / s_.node_inertia[n];
  }
}

double Relaxation::step() const {
  if (!active_) return m_.dt;
  // Sliding segments that drained in an impact are stiffer than built: the state's estimate.
  const double crit = critical_step(m_, s_);
  return std::isfinite(crit) ? std::max(m_.dt, p_.step_ratio * crit) : m_.dt;  // nothing moves
}

int Relaxation::contacts(int b) const {
  const size_t np = m_.contact_set.segments() + m_.contact_set.lone_node.size();
  const auto first = s_.contact_on.begin() + static_cast<std::ptrdiff_t>(b * np);
  return static_cast<int>(std::count(first, first + static_cast<std::ptrdiff_t>(np), 1));
}

// Its mass and moments m_f and I_f >= m_f R^2 with m_f = margin K dt^2 / (r df)^2 (R its
// bounding radius, r the step_ratio, df the dashpot's factor, K twice the stiffness of its
// contacts and at least 8 point penalties for the contacts it gains; the 4 of the bound's
// coupling and friction terms folded in).
double Relaxation::boulder_inertia_needed(int b) const {
  const double df = dashpot_factor(m_.contact.damping_ratio), r = p_.step_ratio;
  const double K = std::max(8 * m_.contact.stiffness, 2 * contact::body_contact_stiffness(m_, s_, b));  // [N/m]
  const double mf = K * s_.dt * s_.dt / (r * df * r * df);                                              // [kg]
  const double R = m_.bodies.shape[b].bound_radius;
  const double f = std::max(mf / m_.bodies.mass[b], mf * R * R / m_.bodies.inertia[b].minCoeff());
  return std::min(1.0, kBoulderInertiaMargin * f);
}

void Relaxation::quench_kinetic_peaks() {
  const Model& m = m_;
  State& s = s_;
  // The free nodes' kinetic energy [J] (with the velocities before this step's damping)
  // and their velocities damped by 1 - a: a peak zeroes them anyway.
  const double b = 1 - alpha_;
  double ke = 0;
  const double* inertia = node_inertia(m, s);  // [kg]
  for (int n = 0; n < m.nodes.size(); ++n)
    if (s.inv_mass[n] > 0) {
      ke += inertia[n] * s.v[n].squaredNorm();
      if (alpha_ > 0) s.v[n] *= b;
    }
  ke *= 0.5;
  const double ke_nodes = ke;
  if (m.posts.size() > 0) ke += post::kinetic(m, s);
  if (ke < ke_prev_) {
    for (int n = 0; n < m.nodes.size(); ++n)
      if (s.inv_mass[n] > 0) s.v[n].setZero();
    if (m.posts.size() > 0) post::stop(m, s);
    s.energy.damping += ke;
    ke = 0;
    alpha_ = kPeakDamping, since_peak_ = 0;
  } else if (alpha_ > 0) {
    const double lost = (1 - b * b) * ke_nodes;  // [J]
    s.energy.damping += lost;
    ke -= lost;
    if (++since_peak_ > kPeakDampingDelay) alpha_ *= kPeakDampingDecay;
    if (alpha_ < kPeakDampingFloor) alpha_ = 0;
  }
  ke_prev_ = ke;
  // A boulder is quenched on its own: its velocity is zeroed when it moves against its
  // force (its kinetic energy would fall), its spin when it turns against its torque.
  // Zeroed at the net's peaks instead, it stays frozen wherever the net's small
  // high-frequency motion makes peaks every few steps, out of balance (a block held
  // 0.8 kN off equilibrium for 2 s of barrier A's hold).
  for (int b = 0; b < m.bodies.size(); ++b) {
    if (!s.active[b]) continue;
    bool quenched = false;
    if (s.bf[b].dot(s.bv[b]) < 0) {
      s.energy.damping += 0.5 * s.inertia_scale[b] * m.bodies.mass[b] * s.bv[b].squaredNorm();
      s.bv[b].setZero();
      quenched = true;
    }
    if (s.bt[b].dot(s.bw[b]) < 0) {
      s.energy.damping += 0.5 * s.bL[b].dot(s.bw[b]);
      s.bL[b].setZero(), s.bw[b].setZero();
    }
    if (quenched) boulder_quenched(b);
  }
}

void Relaxation::boulder_quenched(int b) {
  if (!active_ || s_.inertia_scale[b] != 1 || contacts(b) == 0) return;
  s_.energy.damping += 0.5 * s_.bL[b].dot(s_.bw[b]);
  s_.bL[b].setZero(), s_.bw[b].setZero();
  s_.inertia_scale[b] = boulder_inertia_needed(b);
}

void Relaxation::frame() {
  if (!active_) return;
  // Twice what it needs, so that it is not raised again at the next frame.
  for (int b = 0; b < m_.bodies.size(); ++b) {
    if (!s_.active[b] || s_.inertia_scale[b] == 1) continue;
    const double need = boulder_inertia_needed(b);
    if (need <= s_.inertia_scale[b]) continue;
    const double f = std::min(1.0, 2 * need), ke0 = body_kinetic(m_, s_, b);
    s_.bv[b] *= s_.inertia_scale[b] / f;
    s_.inertia_scale[b] = f;
    s_.bw[b] = angular_velocity(m_, s_, b);
    s_.energy.damping += ke0 - body_kinetic(m_, s_, b);
  }
}

nlohmann::json Relaxation::end() {
  if (!active_) return nullptr;
  // The nodes off their masses stop (a lighter one's velocity would carry more energy on
  // its mass).
  int lighter = 0;
  double least = 1, most = 1;  // [-] the smallest and largest share of its mass a node moved on
  for (int n = 0; n < static_cast<int>(s_.node_inertia.size()); ++n) {
    if (s_.node_inertia[n] == m_.nodes.mass[n]) continue;
    const double g = s_.node_inertia[n] / m_.nodes.mass[n];
    ++lighter, least = std::min(least, g), most = std::max(most, g);
    s_.energy.damping += 0.5 * s_.node_inertia[n] * s_.v[n].squaredNorm();
    s_.v[n].setZero();
    if (s_.inv_mass[n] > 0) s_.inv_mass[n] = 1.0 / m_.nodes.mass[n];
  }
  s_.node_inertia.clear();
  nlohmann::json boulders = nlohmann::json::object(), posts = nlohmann::json::object();
  for (int b = 0; b < m_.bodies.size(); ++b)
    if (s_.active[b]) boulders[m_.bodies.name[b]] = s_.inertia_scale[b];
  for (int q = 0; q < m_.posts.size(); ++q) posts[m_.posts.name[q]] = post_scale_[q];
  for (int b = 0; b < m_.bodies.size(); ++b) {
    if (s_.inertia_scale[b] == 1) continue;
    s_.energy.damping += body_kinetic(m_, s_, b);
    s_.bv[b].setZero(), s_.bL[b].setZero(), s_.bw[b].setZero();
    s_.inertia_scale[b] = 1;
  }
  if (std::any_of(post_scale_.begin(), post_scale_.end(), [](double g) { return g != 1; })) {
    s_.energy.damping += post::kinetic(m_, s_);
    post::stop(m_, s_);
    for (int q = 0; q < m_.posts.size(); ++q) post::scale_inertia(s_, q, 1 / post_scale_[q]);
    std::fill(post_scale_.begin(), post_scale_.end(), 1.0);
  }
  return {{"step_ratio", p_.step_ratio},     {"boulder_inertia_scale", boulders},
          {"post_inertia_scale", posts},     {"nodes_on_fictitious_inertia", lighter},
          {"node_inertia_scale_min", least}, {"node_inertia_scale_max", most}};
}

}  // namespace nf
