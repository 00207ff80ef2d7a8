#pragma once
// State: everything that changes during a run. Sized once by make_state(); a step never
// allocates. Velocities are synchronous with positions between steps (velocity Verlet).
#include <array>
#include <cstdint>

#include "model/model.h"

namespace nf {

// Stages of the step loop, for counters and the --profile timers.
enum Stage : int {
  kStageIntegrate = 0,
  kStageGravity,
  kStageComponents,
  kStageContact,
  kStageGround,
  kStageDamping,
  kStageAnchors,
  kStageCount
};
inline constexpr const char* kStageName[kStageCount] = {"integrate", "gravity", "components", "contact",
                                                        "ground",    "damping", "anchors"};

struct StageStats {
  std::array<int64_t, kStageCount> calls{};   // times each stage ran
  std::array<double, kStageCount> seconds{};  // [s] wall time, filled only when profiling
  std::array<double, 32> kind_seconds{};      // [s] the components stage per component kind (profiling)
};

// Energy ledger [J]. Potential and kinetic terms are sampled; dissipated terms accumulate.
struct Ledger {
  double kinetic = 0;          // nodes and bodies (translation + rotation)
  double gravitational = 0;    // -m g.x, relative to the origin
  double elastic = 0;          // bars, contact and ground penalty springs
  double damping = 0;          // dissipated by damping (mass- and stiffness-proportional, kinetic)
  double contact_damping = 0;  // dissipated by the normal dashpots
  double friction = 0;         // dissipated by contact and ground friction (slip work)
  double brakes = 0;           // dissipated by energy dissipating devices (plastic work)
  double net_plastic = 0;      // dissipated by plasticity of the net (ring linkages)
  double sliding = 0;          // dissipated by friction of cables sliding through points
  // Energy the procedure put in (a launched boulder) minus what it took out (a removed
  // one): not a term of the barrier's balance, which is total() - external.
  double external = 0;
  double dissipated() const { return damping + contact_damping + friction + brakes + net_plastic + sliding; }
  double total() const { return kinetic + gravitational + elastic + dissipated(); }
};

struct State {
  double t = 0;  // [s]
  int64_t step = 0;
  // [s] The step of the running phase: the scene's dt, or an equilibrium phase's own
  // relaxation step (Phase::step_ratio). t = t_base + (step - step_base) dt, with the base
  // moved wherever dt changes (no drift from summing dt).
  double dt = 0;
  // [s] The time of the positions x: t, but during a step's force stage the time the
  // drift has moved them to (t + dt). Time-dependent forces (loads) are evaluated at it.
  double t_x = 0;
  double t_base = 0;  // [s]
  int64_t step_base = 0;

  // Nodes (n_node)
  std::vector<Vec3> x;           // [m]
  std::vector<Vec3> v;           // [m/s]
  std::vector<Vec3> f;           // [N] total force of the current step
  std::vector<double> inv_mass;  // [1/kg], 0 while an anchor holds the node
  // [kg] Each node's inertia in a relaxation, where the free nodes move on fictitious
  // inertia (their weight stays m g); empty otherwise: the nodes' masses.
  std::vector<double> node_inertia;

  // Bodies (n_body)
  std::vector<Vec3> bx, bv;     // [m], [m/s] centre of mass
  std::vector<Quat> bq;         // body frame -> world
  std::vector<Vec3> bL;         // [kg m^2/s] angular momentum, world frame
  std::vector<Vec3> bw;         // [rad/s] angular velocity, world frame
  std::vector<Vec3> bf, bt;     // [N], [N m] force and torque of the current step
  std::vector<uint8_t> active;  // 1 while the body takes part (launched, not removed)
  // [-] Factor on the body's inertia (mass and moments), 1 but in a relaxation, where a
  // boulder at rest in the net moves on fictitious inertia at the net's pace; its weight
  // stays m g.
  std::vector<double> inertia_scale;
  int driven = -1;  // body held at its velocity this phase (a pull), or -1

  // Bars (n_bar)
  std::vector<double> tension;  // [N] of the last force evaluation

  // Anchors (n_anchor)
  std::vector<Vec3> reaction;     // [N] force the anchor exerts on its node
  std::vector<uint8_t> released;  // 1 once the anchor let go

  // Contact history: tangential spring per (primitive, body); the primitives are the
  // Model's contact segments, then its lone nodes (ContactSet order). Ground history per
  // node, then per body: one slot for a sphere, one per vertex of a polyhedron.
  std::vector<Vec3> contact_u;      // (n_prim * n_body) [m] tangential spring extension
  std::vector<uint8_t> contact_on;  // (n_prim * n_body) 1 while in contact
  // Candidate lists (a Verlet list per body): the primitives within the bounding sphere
  // plus a skin when the list was built, valid while the body and every node have moved
  // less than half the skin since (contact/contact.cpp).
  std::vector<int> contact_list;         // (n_prim * n_body) primitive indices, ascending
  std::vector<int> contact_list_n;       // (n_body) entries in use
  std::vector<uint8_t> contact_list_ok;  // (n_body) 0: to be built at the next stage
  std::vector<Vec3> contact_list_c;      // (n_body) [m] body centre at the build
  std::vector<Vec3> contact_list_x;      // (n_node * n_body) [m] node positions at the build
  int64_t contact_list_builds = 0;       // list builds over the run (broad-phase cost)
  std::vector<Vec3> ground_u;            // (n_node + body slots) [m]
  int n_contacts = 0;                    // active boulder contacts this step
  double contact_elastic = 0;            // [J] penalty springs of the current boulder contacts
  double ground_elastic = 0;             // [J] penalty springs of the current ground contacts

  // Component kinds' own state (see their data headers).
  DissipatorState dissipator;
  ClipState clip;
  PostState post;
  RingNetState ring;
  SlidingCableState slide;

  double damping = 0;            // [1/s] current mass-proportional damping coefficient (phase)
  double stiffness_damping = 0;  // [s] current stiffness-proportional coefficient (phase)
  int phase = 0;                 // index of the running phase

  // State of the kinds that keep it in their own files (base/slots.h).
  KindSlots slots;

  Ledger energy;
  StageStats stats;
};

// Allocates and fills a State with the Model's initial conditions.
State make_state(const Model& m);

// [kg] The nodes' inertias as they move now (State::node_inertia in a relaxation, else
// their masses), indexed by node.
inline const double* node_inertia(const Model& m, const State& s) {
  return s.node_inertia.empty() ? m.nodes.mass.data() : s.node_inertia.data();
}
// Body b's inertia as it moves now (State::inertia_scale: its own but in a relaxation).
inline double inertial_mass(const Model& m, const State& s, int b) { return s.inertia_scale[b] * m.bodies.mass[b]; }
// [rad/s] Its angular velocity from its angular momentum and orientation.
inline Vec3 angular_velocity(const Model& m, const State& s, int b) {
  const Mat3 R = s.bq[b].toRotationMatrix();
  return R * (R.transpose() * s.bL[b]).cwiseQuotient(s.inertia_scale[b] * m.bodies.inertia[b]);
}
// [J] Its kinetic energy, translation and rotation.
inline double body_kinetic(const Model& m, const State& s, int b) {
  return 0.5 * s.inertia_scale[b] * m.bodies.mass[b] * s.bv[b].squaredNorm() + 0.5 * s.bL[b].dot(s.bw[b]);
}

}  // namespace nf
