#include "model/stable_dt.h"

#include <algorithm>
#include <cmath>

#include "components/post.h"
#include "components/registry.h"
#include "contact/contact.h"

namespace nf {

std::vector<double> free_inv_mass(const Model& m) {
  const int n = m.nodes.size();
  std::vector<double> inv_mass(n);
  for (int i = 0; i < n; ++i) inv_mass[i] = m.nodes.mass[i] > 0 ? 1.0 / m.nodes.mass[i] : 0;
  for (int a = 0; a < m.anchors.size(); ++a)
    if (!(m.anchors.release_force[a] < kInf)) inv_mass[m.anchors.node[a]] = 0;  // never moves
  return inv_mass;
}

std::vector<double> node_omega2(const Model& m, double* kc_out, double* zeta_out, const State* s) {
  const int n = m.nodes.size();
  std::vector<double> inv_mass = s ? s->inv_mass : free_inv_mass(m);
  // In a state the posts' attachments move with their posts, with the inverse mass the
  // post shows at each (as built they are left out: the posts are heavy next to the net).
  if (s && m.posts.size() > 0) post::stiffness_weights(m, *s, inv_mass);
  std::vector<double> omega2(n, 0.0);

  for (const ComponentKind& k : component_kinds())
    if (k.stiffness && k.count && k.count(m) > 0) k.stiffness(m, inv_mass, omega2, s);

  // Penalty contact: a node touching a boulder or the ground feels its contacts on top of its
  // elements (boulder contact only while a boulder is in the scene, when a state is given).
  // Each contact primitive a node belongs to can press on it at once (a node where four ring
  // sides meet, under a block's face, gets four contacts): a segment's line contact adds at
  // most k_l min(L, 2 r_b) / 2 to either end's Gershgorin row, a lone node k.
  double rb = 0;  // [m] the largest bounding radius of a boulder that can touch
  for (int b = 0; b < m.bodies.size(); ++b)
    if (!s || s->active[b]) rb = std::max(rb, m.bodies.shape[b].bound_radius);
  double zeta = 0, kc = 0;
  std::vector<double> kn(n, 0.0);  // [N/m] each node's contact stiffness
  if (m.has(kContact) && rb > 0) {
    kc = m.contact.stiffness;
    zeta = m.contact.damping_ratio;
    const ContactSet& cs = m.contact_set;
    const std::vector<Vec3>& x = s ? s->x : m.nodes.x0;
    for (int p = 0; p < cs.segments(); ++p) {
      const double k = contact::primitive_stiffness(m.contact, (x[cs.seg1[p]] - x[cs.seg0[p]]).norm(), rb);
      kn[cs.seg0[p]] += k, kn[cs.seg1[p]] += k;
    }
    for (int i : cs.lone_node) kn[i] += kc;
  }
  if (m.has(kGround)) {
    // A node on the ground feels the ground's point penalty on top of the contacts.
    for (int i = 0; i < n; ++i) kn[i] += m.ground.law.stiffness;
    kc = std::max(kc, m.ground.law.stiffness);
    zeta = std::max(zeta, m.ground.law.damping_ratio);
  }
  for (int i = 0; i < n; ++i) omega2[i] += kn[i] * inv_mass[i];
  if (kc_out) *kc_out = kc;
  if (zeta_out) *zeta_out = zeta;
  return omega2;
}

namespace {

// The bound without its description: the node (or the post, *post_at_out) that sets it and
// the contact penalty it includes (*kc_out); either output may be null.
StableStep bound(const Model& m, const State* s, int* post_at_out = nullptr, double* kc_out = nullptr) {
  const int n = m.nodes.size();
  double kc = 0, zeta = 0;
  const std::vector<double> omega2 = node_omega2(m, &kc, &zeta, s);

  StableStep r;
  // A post's attachments are no free nodes: the post's rotation is bounded by their sum.
  std::vector<uint8_t> attached(n, 0);
  if (s)
    for (int k = 0; k < static_cast<int>(m.posts.att_node.size()); ++k) attached[m.posts.att_node[k]] = 1;
  for (int i = 0; i < n; ++i)
    if (!attached[i] && omega2[i] > r.omega2) {
      r.omega2 = omega2[i];
      r.node = i;
    }
  int post_at = -1;
  if (s && m.posts.size() > 0) {
    const double w2 = post::omega2_bound(m, omega2, &post_at);
    if (w2 > r.omega2)
      r.omega2 = w2, r.node = -1;
    else
      post_at = -1;
  }
  // Rigid bodies on the ground or against the net: their own contact frequency.
  for (int b = 0; b < m.bodies.size(); ++b)
    // (A boulder on fictitious inertia in a relaxation is kept within the step by the runner.)
    if (kc > 0 && (!s || (s->active[b] && s->inertia_scale[b] == 1))) {
      // [N/m] its contacts, and at least one segment along its diameter (it may gain one)
      const double kb = std::max({kc, 2 * contact::primitive_stiffness(m.contact, kInf, m.bodies.shape[b].bound_radius),
                                  s ? contact::body_contact_stiffness(m, *s, b) : 0.0});
      if (kb / m.bodies.mass[b] <= r.omega2) continue;
      r.omega2 = kb / m.bodies.mass[b];
      r.node = -1, post_at = -1;
    }
  if (r.omega2 > 0) {
    // The dashpot shortens the stable step: dt = 2/omega (sqrt(1 + z^2) - z).
    r.dt_critical = 2 / std::sqrt(r.omega2) * dashpot_factor(zeta);
  }
  if (post_at_out) *post_at_out = post_at;
  if (kc_out) *kc_out = kc;
  return r;
}

}  // namespace

double critical_step(const Model& m, const State& s) { return bound(m, &s).dt_critical; }

StableStep estimate_stable_step(const Model& m, const State* s) {
  int post_at = -1;
  double kc = 0;
  StableStep r = bound(m, s, &post_at, &kc);
  if (r.node >= 0) {
    for (const ComponentKind& k : component_kinds())
      if (k.stiffest_at && k.count && k.count(m) > 0) {
        const std::string d = k.stiffest_at(m, r.node);
        if (!d.empty()) r.element = d;
      }
    if (r.element.empty() && kc > 0) r.element = "contact penalty stiffness";
  } else if (post_at >= 0) {
    r.element = "the rotation of post '" + m.posts.name[post_at] + "' on its cables";
  } else if (kc > 0) {
    r.element = "contact penalty stiffness on a boulder";
  }
  return r;
}

}  // namespace nf
