#include "components/dissipator.h"

// Design note: energy dissipating devices (brakes)
// ------------------------------------------------
// A device is a bar between two nodes with rest length L0; its elongation is u = L - L0.
// Internal variable (State): the plastic elongation up >= 0, plus a broken flag.
//
// Law (one-dimensional elastoplasticity with linear kinematic hardening, tension only):
//   trial force        F* = K1 (u - up)
//   threshold          Y(up) = max(Fy + H up, 0),  H = K1 K2 / (K1 - K2)   (needs K2 < K1)
//   elastic / slack    F* <= Y:  F = max(F*, 0)  (no compression: a slack device carries 0)
//   plastic            F* >  Y:  dup = (F* - Fy - H up) / (K1 + H),  F = K1 (u - up - dup)
// so on monotone loading the tangent is K1 up to Fy, then K1 H / (K1 + H) = K2. Unloading is
// elastic (K1) down to zero force at u = up; reloading is elastic until the shifted force
// Fy + H up, then continues on the same K2 line. K1 + H = K1^2 / (K1 - K2) > 0 even for
// softening (K2 < 0, H < 0). A softening device whose threshold has fallen to 0 is spent:
// any further stretch is plastic flow at zero force (up follows u).
// The return mapping is exact for this piecewise linear law (no sub-stepping needed, the
// result does not depend on the size of the elongation increment).
//
// Dissipated energy: the plastic work of an increment is the integral of Y dup, exact for the
// linear threshold: (Fy + H (up + dup / 2)) dup (clipped where a softening threshold reaches
// 0). It accumulates in the ledger's `brakes` term and per device in State.
//
// Stroke ds: when up reaches ds (within the step's return mapping, the flow is clipped there):
//   blockage:  no more plastic flow; with F_b = Y(ds) and the blockage point u_b = ds + F_b/K1,
//              F = K1 (u - ds) for ds < u <= u_b and F_b + K3 (u - u_b) beyond (reversible,
//              0 below ds). With K3 = K1 this is just the elastic K1 line.
//   exhausted: the device breaks: F = 0 forever. The elastic energy it held at the stroke,
//              F_b^2 / (2 K1), is released at that instant and booked as dissipated (brakes),
//              so the ledger still closes.
// An infinite stroke (kInf) never blocks.
//
// Elastic energy (the ledger's `elastic` term via the energy hook) is the recoverable part:
// 1/2 K1 (u - up)^2 for u > up, or on the blocked branch 1/2 F_b u_b' + F_b (u - u_b) +
// 1/2 K3 (u - u_b)^2 (u_b' = F_b / K1); 0 when broken. Then kinetic + elastic + brakes is
// conserved by the law exactly (up to the time integration error).
//
// Effect switch: the builder sets kBrakes when the scene has devices. With
// `[effects] brakes = false` the devices are purely elastic tension-only K1 bars (the
// plastic elongation stays 0, no stroke, nothing dissipated): a way to see the barrier
// without its brakes.
//
// Stable time step: each device adds k = max(K1, K3) (K1 for exhausting devices) to its end
// nodes' block Gershgorin bound, as the cables do. The geometric stiffness T/L is not
// included (T stays moderate: Fy plus the hardening; significant only for very short
// devices).
//
// Mass: an optional device mass, lumped half on each end node.

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "base/axial_damping.h"
#include "base/format.h"
#include "base/json_number.h"

namespace nf::dissipator {

int find(const Model& m, const std::string& name) {
  const Dissipators& d = m.dissipators;
  for (int i = 0; i < d.size(); ++i)
    if (d.name[i] == name) return i;
  return -1;
}

void build(Table& root, ModelBuilder& b) {
  for (Table& t : root.tables("dissipator")) {
    const std::string name = t.req_string("name");
    const std::vector<std::string> pts = t.req_string_list("points", 2);
    const double k1 = t.req_number("k1", Range::positive());                     // [N/m]
    const double fy = t.req_number("fy", Range::positive());                     // [N]
    const double k2 = t.req_number("k2");                                        // [N/m] (negative: softening)
    const double stroke = t.req_number("stroke", {0, kInf, true, false, true});  // [m], inf ok
    const double k3 = t.number("k3", k1 > 0 ? k1 : 1.0, Range::positive());      // [N/m]
    const std::string after = t.choice("after_stroke", "blockage", {"blockage", "exhausted"});
    const bool has_len = t.has("length");
    const double len_in = t.number("length", 1.0, Range::positive());  // [m] rest length
    const double mass = t.number("mass", 0, Range::non_negative());    // [kg]
    t.finish();
    if (t.failed()) {  // reported: build nothing from a bad table
      b.failed_table("dissipator", name);
      continue;
    }

    bool ok = b.claim_name(t, "name", "dissipator", name);
    if (k1 > 0 && !(k2 < k1)) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "expected k2 < k1 (the post-activation tangent below the elastic stiffness "
                    "%.6g N/m), got %.6g",
                    k1, k2);
      t.error("k2", buf);
      ok = false;
    }
    if (pts.size() != 2) {
      if (!pts.empty())
        t.error("points", "expected exactly 2 points (the device's two ends), got " + std::to_string(pts.size()));
      continue;
    }
    const int n0 = b.node_ref(t, "points", pts[0]);
    const int n1 = b.node_ref(t, "points", pts[1]);
    if (n0 < 0 || n1 < 0 || !ok) continue;
    const double dist = (b.m.nodes.x0[n1] - b.m.nodes.x0[n0]).norm();
    if (!(dist > 0)) {
      t.error("points", nf::quoted(pts[0]) + " -> " + nf::quoted(pts[1]) + " has zero length: the two points coincide");
      continue;
    }
    const double rest = has_len ? len_in : dist;

    const Law p = make_law(k1, fy, k2, stroke, k3, after == "exhausted");
    Dissipators& d = b.m.dissipators;
    d.n0.push_back(n0);
    d.n1.push_back(n1);
    d.rest_len.push_back(rest);
    d.k1.push_back(k1);
    d.fy.push_back(fy);
    d.k2.push_back(k2);
    d.stroke.push_back(stroke);
    d.k3.push_back(k3);
    d.exhausts.push_back(p.exhausts ? 1 : 0);
    d.h.push_back(p.h);
    d.f_block.push_back(p.f_block);
    d.name.push_back(name);
    b.m.nodes.mass[n0] += 0.5 * mass;
    b.m.nodes.mass[n1] += 0.5 * mass;
  }
  // The builder's decide_effects sets kBrakes when devices exist (and the scene did not
  // switch it off); this bit is only a hint until then (decide_effects recomputes the bits).
  if (b.m.dissipators.size() > 0) b.m.effects |= kBrakes;
}

int count(const Model& m) { return m.dissipators.size(); }

void describe(const Model& m, std::vector<KitRow>& rows) {
  const Dissipators& d = m.dissipators;
  for (int e = 0; e < d.size(); ++e) {
    std::string spec = "K1 = " + fmt::stiffness(d.k1[e]) + ", F_y = " + fmt::force(d.fy[e]) +
                       ", K2 = " + fmt::stiffness(d.k2[e]) + ", stroke " +
                       (d.stroke[e] < kInf ? fmt::m(d.stroke[e], 2) : std::string("unlimited"));
    if (d.stroke[e] < kInf)
      spec += ", after the stroke: " +
              (d.exhausts[e] ? std::string("exhausted") : "blockage (K3 = " + fmt::stiffness(d.k3[e]) + ")");
    spec += "; between " + m.nodes.name[d.n0[e]] + " and " + m.nodes.name[d.n1[e]];
    rows.push_back({"Energy dissipating device", d.name[e], "1", spec});
  }
}

uint32_t effects(const Model& /*m*/) { return kBrakes; }

void init_state(const Model& m, State& s) {
  const int n = m.dissipators.size();
  DissipatorState& ds = s.dissipator;
  ds.plastic.assign(n, 0.0);
  ds.force.assign(n, 0.0);
  ds.peak.assign(n, 0.0);
  ds.work.assign(n, 0.0);
  ds.broken.assign(n, 0);
}

// Hot loop: one pass over the devices, gather two nodes, evaluate the law, scatter the force.
void forces(const Model& m, State& s) {
  const Dissipators& d = m.dissipators;
  const int n = d.size();
  const int* n0 = d.n0.data();
  const int* n1 = d.n1.data();
  const double* l0 = d.rest_len.data();
  const double* k1 = d.k1.data();
  const Vec3* x = s.x.data();
  Vec3* f = s.f.data();
  DissipatorState& ds = s.dissipator;
  double* up = ds.plastic.data();
  double* force = ds.force.data();
  double* peak = ds.peak.data();
  double* work = ds.work.data();
  uint8_t* broken = ds.broken.data();

  if (!m.has(kBrakes)) {
    // Brakes switched off: elastic tension-only K1 bars (up stays at its initial 0).
    for (int e = 0; e < n; ++e) {
      const Vec3 dx = x[n1[e]] - x[n0[e]];
      const double len = dx.norm();
      const double u = len - l0[e];
      peak[e] = std::max(peak[e], u);
      const double t = k1[e] * (u - up[e]);
      if (t > 0 && len > 0) {
        const Vec3 fe = (t / len) * dx;
        f[n0[e]] += fe;
        f[n1[e]] -= fe;
        force[e] = t;
      } else {
        force[e] = 0;
      }
    }
    return;
  }

  double dissipated = 0;
  for (int e = 0; e < n; ++e) {
    const Vec3 dx = x[n1[e]] - x[n0[e]];
    const double len = dx.norm();
    const double u = len - l0[e];
    peak[e] = std::max(peak[e], u);
    double w = 0;
    const double t = dissipator::force(law_of(d, e), u, up[e], broken[e], w);
    if (w != 0) {
      work[e] += w;
      dissipated += w;
    }
    if (t > 0 && len > 0) {
      const Vec3 fe = (t / len) * dx;
      f[n0[e]] += fe;
      f[n1[e]] -= fe;
    }
    force[e] = t;
  }
  s.energy.brakes += dissipated;
}

void energy(const Model& m, const State& s, Ledger& led) {
  const Dissipators& d = m.dissipators;
  const DissipatorState& ds = s.dissipator;
  double e = 0;
  for (int i = 0; i < d.size(); ++i) {
    const double u = (s.x[d.n1[i]] - s.x[d.n0[i]]).norm() - d.rest_len[i];
    e += elastic_energy(law_of(d, i), u, ds.plastic[i], ds.broken[i]);
  }
  led.elastic += e;
}

// Largest tangent stiffness the device can show [N/m].
static double device_k(const Dissipators& d, int e) { return d.exhausts[e] ? d.k1[e] : std::max(d.k1[e], d.k3[e]); }

void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2,
               const State* /*as built*/) {
  const Dissipators& d = m.dissipators;
  for (int e = 0; e < d.size(); ++e) {
    const double k = device_k(d, e);
    const double wi = inv_mass[d.n0[e]], wj = inv_mass[d.n1[e]];
    const double cross = std::sqrt(wi * wj);
    omega2[d.n0[e]] += k * (wi + cross);
    omega2[d.n1[e]] += k * (wj + cross);
  }
}

std::string stiffest_at(const Model& m, int node) {
  const Dissipators& d = m.dissipators;
  int best = -1;
  for (int e = 0; e < d.size(); ++e)
    if ((d.n0[e] == node || d.n1[e] == node) && (best < 0 || device_k(d, e) > device_k(d, best))) best = e;
  if (best < 0) return "";
  char buf[256];
  std::snprintf(buf, sizeof buf, "dissipator '%s' (%s - %s, max(K1, K3) = %.4g N/m)", d.name[best].c_str(),
                m.nodes.name[d.n0[best]].c_str(), m.nodes.name[d.n1[best]].c_str(), device_k(d, best));
  return buf;
}

void begin_phase(const Model& /*m*/, State& s, const PhaseSpan& /*p*/) {
  s.dissipator.plastic_at_phase = s.dissipator.plastic;
}

void phase_summary(const Model& m, const State& s, const PhaseSpan& /*p*/, nlohmann::json& pj,
                   std::vector<std::string>& /*warnings*/) {
  // Elongation (plastic, cumulative) by name, and the details.
  nlohmann::json dev = nlohmann::json::object(), dev_detail = nlohmann::json::object();
  for (int d = 0; d < m.dissipators.size(); ++d) {
    const std::string& dn = m.dissipators.name[d];
    dev[dn] = s.dissipator.plastic[d];
    dev_detail[dn] = {{"elongation_m", s.dissipator.plastic[d]},
                      {"phase_elongation_m", s.dissipator.plastic[d] - s.dissipator.plastic_at_phase[d]},
                      {"stroke_m", json_number(m.dissipators.stroke[d])},
                      {"stroke_used", json_number(s.dissipator.plastic[d] / m.dissipators.stroke[d])},
                      {"peak_elongation_m", s.dissipator.peak[d]},
                      {"dissipated_J", s.dissipator.work[d]},
                      {"broken", s.dissipator.broken[d] != 0}};
  }
  pj["devices"] = dev;
  pj["device_details"] = dev_detail;
}

void run_summary(const Model& m, const State& s, nlohmann::json& /*out*/, std::vector<std::string>& warnings) {
  for (int d = 0; d < m.dissipators.size(); ++d) {
    if (s.dissipator.broken[d])
      warnings.push_back("dissipator '" + m.dissipators.name[d] + "': stroke exhausted, the device broke");
    else if (s.dissipator.plastic[d] >= m.dissipators.stroke[d])
      warnings.push_back("dissipator '" + m.dissipators.name[d] + "': end of stroke reached (blockage)");
  }
}

int sensor_find(const Model& m, Table& t, std::string& target) {
  const std::string name = t.req_string("dissipator");
  target = "dissipator '" + name + "'";
  return find(m, name);
}

double sensor_read(const Model& /*m*/, const State& s, int device) { return s.dissipator.force[device]; }

void segments(const Model& m, ContactSet& cs) {
  for (int d = 0; d < m.dissipators.size(); ++d) cs.add(m.dissipators.n0[d], m.dissipators.n1[d], d);
}

double segment_force(const Model& /*m*/, const State& s, int device) { return s.dissipator.force[device]; }

void stiffness_damping(const Model& m, State& s, double beta) {
  const Dissipators& d = m.dissipators;
  double p = 0;  // [W]
  for (int e = 0; e < d.size(); ++e) {
    if (!(s.dissipator.force[e] > 0)) continue;
    const int i = d.n0[e], j = d.n1[e];
    p += axial_damping(s.x[i], s.x[j], s.v[i], s.v[j], d.k1[e], beta, s.f[i], s.f[j]);
  }
  s.energy.damping += p * s.dt;
}

}  // namespace nf::dissipator
