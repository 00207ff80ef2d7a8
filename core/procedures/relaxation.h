#pragma once
// Relaxation: an equilibrium phase with kinetic damping. Its static answer depends neither
// on the step nor on the inertia that lead to it, so it runs on its own terms:
//  - its own step: Phase::step_ratio of the critical step estimated in its current state,
//    never below the scene's dt, estimated again at every frame;
//  - the posts on fictitious inertia, each post's rotation at half the nodes' bound, and
//    the free nodes at half their largest bound (State::node_inertia), and none above
//    that bound as the net settles (keep_step);
//  - a boulder the net has brought to rest on fictitious inertia, the least its contacts
//    allow at the step; its weight stays m g.
// Every kinetic energy these changes remove is booked as damping; the phase ends at rest
// with the real inertias back. The runner owns the clock; this owns the inertias.
#include <vector>

#include <nlohmann/json.hpp>

#include "model/model.h"
#include "model/state.h"

namespace nf {

class Relaxation {
 public:
  // Inactive (every call a no-op) unless p is an equilibrium with kinetic damping and a
  // step_ratio. Puts the posts on their fictitious inertia.
  Relaxation(const Model& m, State& s, const Phase& p);
  bool active() const { return active_; }
  // [s] The step for the current state (the scene's dt when inactive).
  double step() const;
  // At every frame, before step(): a free node whose bound rose above the free nodes'
  // largest at the phase's start gets the inertia that brings it back, its momentum kept,
  // so that the step does not fall as the net settles.
  void keep_step();
  // Kinetic damping, after every step of a phase with Phase::kinetic_damping (active or
  // not): at a peak of the kinetic energy (on the inertias they move on) every velocity is
  // zeroed (free nodes, and the posts with their attached nodes); in the steps after a peak
  // (and the phase's first) the free nodes' velocities are damped by a factor that fades
  // out; each boulder is quenched on its own.
  void quench_kinetic_peaks();
  // After the boulder's own quench (its velocity zeroed this step): once it touches the
  // net, it settles on fictitious inertia from here on.
  void boulder_quenched(int b);
  // At every frame, after the step was set: a boulder whose contacts or step outgrew its
  // fictitious inertia gets more, its momentum kept.
  void frame();
  // The phase's end: everything at rest on its own inertia again. Returns the factors the
  // phase used, for summary.json.
  nlohmann::json end();

 private:
  void posts_on_fictitious_inertia();
  void nodes_on_fictitious_inertia();
  int contacts(int b) const;                   // boulder b's contact primitives in contact
  double boulder_inertia_needed(int b) const;  // [-] factor on its own inertia

  const Model& m_;
  State& s_;
  const Phase& p_;
  bool active_ = false;
  std::vector<double> post_scale_;  // [-] (n_post) factor on each post's inertia
  double ke_prev_ = 0;              // [J] the last step's kinetic energy (kinetic damping)
  double alpha_;                    // [-] the velocity damping per step now (after a peak)
  int since_peak_ = 0;              // [steps] since the last peak
  double w2_cap_ = 0;               // [1/s^2] the free nodes' largest bound at the start
};

}  // namespace nf
