#include "components/clip.h"

#include <nlohmann/json.hpp>

#include "base/axial_damping.h"
#include "base/format.h"

// Design note: clips
// ------------------
// A clip joins a net node to a cable node (the connectors that hold a ring net on its
// longitudinal cables near the posts, designed to break at a set tension). Model: a
// tension-only linear bar of stiffness k [N/m] between its two nodes, rest length L0 (the
// initial distance, or `length`; 0 is allowed: a clip between two coincident nodes), so
//   T = k (L - L0) for L > L0, else 0.
// Rupture: when T exceeds break_force (strictly) at a force evaluation, the clip breaks at
// that instant and for good: it applies no force from that evaluation on (State: broken
// flag, time, and the count of broken clips). No mass of its own; clips are not contact
// segments (the boulder meets the net and the cables, not the connectors).
//
// Energy. The elastic energy 1/2 k (L - L0)^2 of intact clips goes to the ledger's elastic
// term (energy hook). At a break the energy the clip held is released: its elastic energy
// at the breaking configuration plus the kinetic energy the closing half-kick of its force
// would have given its two nodes, 1/2 m (|v + h f/(2m)|^2 - |v|^2) with v the half-step
// velocity (the integrator no longer applies a force that vanished within the step; the
// same bookkeeping as a ring rupture). Both go to the ledger's net_plastic term (energy
// dissipated in the net), so the ledger closes.
//
// Effect: clips set kRupture (builder); with `[effects] rupture = false` they never break
// (plain tension-only bars).
//
// Stable time step: k added to each end node's block Gershgorin bound, as for a bar.
//
// Scene ([[clip]]):
//   name        = "CU"                       one clip, or the prefix of a list of clips
//   points      = ["net1[1,16]", "UB.k1"]    one pair (net node, cable node), or an even list
//                                            read as consecutive pairs [a0, b0, a1, b1, ...]
//                                            (route groups expand in place): the clips are
//                                            then named "CU[0]", "CU[1]", ...
//   break_force = 30e3                       [N] (inf: never breaks)
//   k           = 1e7                        [N/m] (default 1e7)
//   length      = 0.05                       [m] rest length (default: the initial distance)

#include <cmath>
#include <cstdio>

namespace nf::clip {

int find(const Model& m, const std::string& name) {
  const Clips& c = m.clips;
  for (int i = 0; i < c.size(); ++i)
    if (c.name[i] == name) return i;
  return -1;
}

int broken_count(const State& s) { return s.clip.n_broken; }

void build(Table& root, ModelBuilder& b) {
  Clips& c = b.m.clips;
  for (Table& t : root.tables("clip")) {
    const std::string name = t.req_string("name");
    const std::vector<std::string> pts = t.req_string_list("points", 2);
    const double fb = t.req_number("break_force", {0, kInf, true, false, true});  // [N], inf ok
    const double k = t.number("k", 1e7, Range::positive());                       // [N/m]
    const bool has_len = t.has("length");
    const double len_in = t.number("length", 0, Range::non_negative());  // [m]
    t.finish();
    if (t.failed()) {  // reported: build nothing from a bad table
      b.failed_table("clip", name);
      continue;
    }
    if (pts.empty()) continue;
    const std::vector<int> nodes = b.route_ref(t, "points", pts);
    if (nodes.empty()) continue;  // unknown names, reported
    if (nodes.size() % 2 != 0) {
      t.error("points", "expected pairs of points (net node, cable node), got " + std::to_string(nodes.size()) +
                            " points (groups expanded)");
      continue;
    }
    const bool list = nodes.size() > 2;
    for (size_t p = 0; p + 1 < nodes.size(); p += 2) {
      const std::string cn = list ? name + "[" + std::to_string(p / 2) + "]" : name;
      if (!b.claim_name(t, "name", "clip", cn)) continue;
      const int a = nodes[p], z = nodes[p + 1];
      if (a == z) {
        t.error("points", "clip " + nf::quoted(cn) + " joins " + nf::quoted(b.m.nodes.name[a]) + " to itself");
        continue;
      }
      c.n0.push_back(a);
      c.n1.push_back(z);
      c.rest_len.push_back(has_len ? len_in : (b.m.nodes.x0[z] - b.m.nodes.x0[a]).norm());
      c.k.push_back(k);
      c.break_force.push_back(fb);
      c.name.push_back(cn);
    }
  }
}

int count(const Model& m) { return m.clips.size(); }

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Clips& c = m.clips;
  // One row per [[clip]] table: its clips are consecutive, named "<name>" or "<name>[i]".
  auto table_of = [&](int k) { return c.name[k].substr(0, c.name[k].find('[')); };
  for (int k = 0; k < c.size();) {
    const std::string name = table_of(k);
    int n = 0;
    while (k + n < c.size() && table_of(k + n) == name) ++n;
    rows.push_back({"Clip", name, std::to_string(n),
                    "break force " + (c.break_force[k] < kInf ? fmt::force(c.break_force[k]) : std::string("\u221e")) +
                        ", k = " + fmt::stiffness(c.k[k])});
    k += n;
  }
}

uint32_t effects(const Model& /*m*/) { return kRupture; }

void init_state(const Model& m, State& s) {
  const int n = m.clips.size();
  ClipState& cs = s.clip;
  cs.force.assign(n, 0.0);
  cs.peak.assign(n, 0.0);
  cs.broken.assign(n, 0);
  cs.broken_t.assign(n, kInf);
  cs.n_broken = 0;
}

// Hot loop: one pass over the clips, gather two nodes, scatter the force (or break).
void forces(const Model& m, State& s) {
  const Clips& c = m.clips;
  const int n = c.size();
  const int* n0 = c.n0.data();
  const int* n1 = c.n1.data();
  const double* l0 = c.rest_len.data();
  const double* kk = c.k.data();
  const double* fb = c.break_force.data();
  const Vec3* x = s.x.data();
  Vec3* f = s.f.data();
  ClipState& cs = s.clip;
  double* force = cs.force.data();
  double* peak = cs.peak.data();
  uint8_t* broken = cs.broken.data();
  const bool rupture = m.has(kRupture);
  double released = 0;
  for (int e = 0; e < n; ++e) {
    if (broken[e]) continue;
    const Vec3 d = x[n1[e]] - x[n0[e]];
    const double len = d.norm();
    const double t = tension(kk[e], l0[e], len);
    if (!(t > 0 && len > 0)) {
      force[e] = 0;
      continue;
    }
    const Vec3 fe = (t / len) * d;  // on n0, towards n1 (minus on n1)
    if (rupture && t > fb[e]) {
      // The clip breaks now: it applies nothing from this evaluation on. Released: its
      // elastic energy, plus the closing half-kick its force would have given its nodes.
      broken[e] = 1;
      cs.broken_t[e] = s.t;
      ++cs.n_broken;
      peak[e] = std::max(peak[e], t);
      force[e] = 0;
      double r = 0.5 * t * (len - l0[e]);
      const int q[2] = {n0[e], n1[e]};
      const Vec3 fq[2] = {fe, -fe};
      for (int i = 0; i < 2; ++i) {
        const double w = s.inv_mass[q[i]];
        if (w > 0) r += 0.5 * s.dt * s.v[q[i]].dot(fq[i]) + 0.125 * s.dt * s.dt * w * fq[i].squaredNorm();
      }
      released += r;
      continue;
    }
    f[n0[e]] += fe;
    f[n1[e]] -= fe;
    force[e] = t;
    peak[e] = std::max(peak[e], t);
  }
  s.energy.net_plastic += released;
}

void energy(const Model& m, const State& s, Ledger& led) {
  const Clips& c = m.clips;
  double e = 0;
  for (int i = 0; i < c.size(); ++i) {
    if (s.clip.broken[i]) continue;
    const double ext = (s.x[c.n1[i]] - s.x[c.n0[i]]).norm() - c.rest_len[i];
    if (ext > 0) e += 0.5 * c.k[i] * ext * ext;
  }
  led.elastic += e;
}

void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2,
               const State* /*as built*/) {
  const Clips& c = m.clips;
  for (int e = 0; e < c.size(); ++e) {
    const double wi = inv_mass[c.n0[e]], wj = inv_mass[c.n1[e]];
    const double cross = std::sqrt(wi * wj);
    omega2[c.n0[e]] += c.k[e] * (wi + cross);
    omega2[c.n1[e]] += c.k[e] * (wj + cross);
  }
}

std::string stiffest_at(const Model& m, int node) {
  const Clips& c = m.clips;
  int best = -1;
  for (int e = 0; e < c.size(); ++e)
    if ((c.n0[e] == node || c.n1[e] == node) && (best < 0 || c.k[e] > c.k[best])) best = e;
  if (best < 0) return "";
  char buf[256];
  std::snprintf(buf, sizeof buf, "clip '%s' (%s - %s, k = %.4g N/m)", c.name[best].c_str(),
                m.nodes.name[c.n0[best]].c_str(), m.nodes.name[c.n1[best]].c_str(), c.k[best]);
  return buf;
}

void begin_phase(const Model& m, State& s, const PhaseSpan& p) {
  s.clip.broken_at_phase = m.clips.size() > 0 && p.index > 0 ? s.clip.n_broken : 0;
}

void phase_summary(const Model& m, const State& s, const PhaseSpan& p, nlohmann::json& pj,
                   std::vector<std::string>& /*warnings*/) {
  if (m.clips.size() == 0) return;
  // Clips: broken so far (cumulative, like rings), and the ones this phase broke.
  pj["clips_broken"] = s.clip.n_broken;
  pj["clips_broken_phase"] = s.clip.n_broken - s.clip.broken_at_phase;
  nlohmann::json br = nlohmann::json::array();
  for (int c = 0; c < m.clips.size(); ++c)
    if (s.clip.broken[c] && (s.clip.broken_t[c] > p.t_start || (p.index == 0 && s.clip.broken_t[c] >= p.t_start)))
      br.push_back({{"name", m.clips.name[c]}, {"t_s", s.clip.broken_t[c]}, {"peak_N", s.clip.peak[c]}});
  pj["clips_broken_list"] = br;
}

int sensor_find(const Model& m, Table& t, std::string& target) {
  const std::string name = t.req_string("clip");
  target = "clip '" + name + "'";
  return find(m, name);
}

double sensor_read(const Model& /*m*/, const State& s, int clip) { return s.clip.force[clip]; }

void stiffness_damping(const Model& m, State& s, double beta) {
  const Clips& c = m.clips;
  double p = 0;  // [W]
  for (int e = 0; e < c.size(); ++e) {
    if (s.clip.broken[e] || !(s.clip.force[e] > 0)) continue;
    const int i = c.n0[e], j = c.n1[e];
    p += axial_damping(s.x[i], s.x[j], s.v[i], s.v[j], c.k[e], beta, s.f[i], s.f[j]);
  }
  s.energy.damping += p * s.dt;
}

}  // namespace nf::clip
