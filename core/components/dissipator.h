#pragma once
// Energy dissipating devices (brakes): tension-only bars with an elastoplastic law with
// linear kinematic hardening (K1 up to Fy, then K2, elastic unloading, a stroke after which
// the device blocks with K3 or is exhausted). The law is a pure function below so it can be
// tested and reused on its own; the formulation is described at the top of dissipator.cpp.
#include <algorithm>
#include <cstdint>

#include "components/registry.h"

namespace nf::dissipator {

// Parameters of one device's law (all SI). Build it with make_law().
struct Law {
  double k1 = 0;          // [N/m] elastic stiffness
  double fy = 0;          // [N] activation force
  double h = 0;           // [N/m] plastic modulus K1 K2 / (K1 - K2) (< 0: softening)
  double stroke = kInf;   // [m] available plastic elongation
  double k3 = 0;          // [N/m] blockage stiffness (beyond the blockage point)
  double f_block = 0;     // [N] force at the blockage point: max(Fy + H stroke, 0)
  bool exhausts = false;  // true: no resistance after the stroke (instead of K3)
};

// Requires k1 > 0, fy > 0, k2 < k1, stroke > 0 (kInf allowed), k3 > 0.
inline Law make_law(double k1, double fy, double k2, double stroke, double k3, bool exhausts) {
  Law p;
  p.k1 = k1;
  p.fy = fy;
  p.h = k1 * k2 / (k1 - k2);
  p.stroke = stroke;
  p.k3 = k3;
  p.f_block = stroke < kInf ? std::max(fy + p.h * stroke, 0.0) : 0.0;
  p.exhausts = exhausts;
  return p;
}

// Activation threshold at plastic elongation up [m]: Fy + H up, never below 0 [N].
inline double threshold(const Law& p, double up) { return std::max(p.fy + p.h * up, 0.0); }

// Plastic work [J] of a plastic flow from a to b >= a: the integral of threshold(p) dp
// (exact: the threshold is linear, clipped at 0 once a softening device is spent).
inline double flow_work(const Law& p, double a, double b) {
  if (p.h < 0) {
    const double spent = -p.fy / p.h;  // plastic elongation where the threshold reaches 0
    b = std::min(b, spent);
    if (!(b > a)) return 0.0;
  }
  return (p.fy + p.h * 0.5 * (a + b)) * (b - a);
}

// Force [N] of a blocked device (plastic elongation at the stroke) at elongation u [m]:
// K1 up to the blockage point u_b = stroke + f_block / K1, then K3; reversible.
inline double blocked_force(const Law& p, double u) {
  const double e = u - p.stroke;
  if (!(e > 0)) return 0.0;
  const double eb = p.f_block / p.k1;
  return e <= eb ? p.k1 * e : p.f_block + p.k3 * (e - eb);
}

// One law evaluation. Given the elongation u = L - L0 [m] and the device's state (plastic
// elongation up [m], broken flag), returns the tension [N] (>= 0), updates the state and
// adds the dissipated energy of the increment [J] to work.
inline double force(const Law& p, double u, double& up, uint8_t& broken, double& work) {
  if (broken) return 0.0;
  if (up >= p.stroke) return blocked_force(p, u);  // blocked (exhausting devices are broken)
  const double trial = p.k1 * (u - up);
  const double y = threshold(p, up);
  if (trial <= y) return trial > 0 ? trial : 0.0;  // elastic, or slack (tension only)
  // Plastic: return mapping onto the threshold line K1 (u - up') = Fy + H up'.
  double upn = y > 0 ? up + (trial - y) / (p.k1 + p.h) : u;
  if (p.h < 0 && p.fy + p.h * upn < 0) upn = u;  // spent past the zero threshold: F = 0
  const bool at_stroke = upn >= p.stroke;
  if (at_stroke) upn = p.stroke;
  work += flow_work(p, up, upn);
  up = upn;
  if (!at_stroke) return p.k1 * (u - upn);
  if (p.exhausts) {
    // The device lets go: the elastic energy it held at the stroke is released (dissipated).
    broken = 1;
    work += 0.5 * p.f_block * p.f_block / p.k1;
    return 0.0;
  }
  return blocked_force(p, u);
}

// Recoverable (elastic) energy [J] held at elongation u with the state (up, broken): the
// work the device gives back when unloaded to slack.
inline double elastic_energy(const Law& p, double u, double up, uint8_t broken) {
  if (broken) return 0.0;
  if (up >= p.stroke) {
    const double e = u - p.stroke;
    if (!(e > 0)) return 0.0;
    const double eb = p.f_block / p.k1;
    if (e <= eb) return 0.5 * p.k1 * e * e;
    const double d = e - eb;
    return 0.5 * p.f_block * eb + p.f_block * d + 0.5 * p.k3 * d * d;
  }
  const double e = u - up;
  return e > 0 ? 0.5 * p.k1 * e * e : 0.0;
}

// The law of device i of a Model.
inline Law law_of(const Dissipators& d, int i) {
  Law p;
  p.k1 = d.k1[i];
  p.fy = d.fy[i];
  p.h = d.h[i];
  p.stroke = d.stroke[i];
  p.k3 = d.k3[i];
  p.f_block = d.f_block[i];
  p.exhausts = d.exhausts[i] != 0;
  return p;
}

// Index of the device named `name`, or -1 (cold: for measures and tests).
int find(const Model& m, const std::string& name);

void build(Table& root, ModelBuilder& b);  // [[dissipator]]
int count(const Model& m);
void describe(const Model& m, std::vector<KitRow>& rows);  // a row per device, in build order
uint32_t effects(const Model& m);                          // kBrakes: energy dissipating devices
void init_state(const Model& m, State& s);
void forces(const Model& m, State& s);
void stiffness_damping(const Model& m, State& s, double beta);  // loaded devices, k = K1
void stiffness(const Model& m, const std::vector<double>& inv_mass, std::vector<double>& omega2, const State* s);
std::string stiffest_at(const Model& m, int node);
void begin_phase(const Model& m, State& s, const PhaseSpan& p);
// Sensor on a device's tension: key `dissipator`.
int sensor_find(const Model& m, Table& t, std::string& target);
double sensor_read(const Model& m, const State& s, int device);
void segments(const Model& m, ContactSet& cs);  // every device, end to end
double segment_force(const Model& m, const State& s, int device);
// Each device's elongation by name (devices) and its details (device_details).
void phase_summary(const Model& m, const State& s, const PhaseSpan& p, nlohmann::json& out,
                   std::vector<std::string>& warnings);
// Warnings for the devices at the end of their stroke or broken.
void run_summary(const Model& m, const State& s, nlohmann::json& out, std::vector<std::string>& warnings);
void energy(const Model& m, const State& s, Ledger& e);

}  // namespace nf::dissipator
