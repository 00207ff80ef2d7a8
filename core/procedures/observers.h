#pragma once
// What the runner watches while the phases run, each a small unit it calls at the step or
// at the frame: the named sensors, the energy balance with its instability watch, the
// boulder's impact, the barrier's deflection and height, the out-of-balance force of an
// equilibrium, the nodes nothing holds any more, and the procedure's own actions on the
// boulders (launch, removal, one that went through the net). None of them writes files.
#include <string>
#include <vector>

#include "model/model.h"
#include "model/state.h"

namespace nf {

// The named sensors ([[sensor]]): each reads its kind's quantity [N].
struct SensorSampler {
  explicit SensorSampler(const Model& m)
      : value(m.sensors.size(), 0.0), max(m.sensors.size(), 0.0), series(m.sensors.size()) {}
  void read(const Model& m, const State& s);                                    // value now, and max since reset_max()
  void sample(const Model& m, const State& s, std::vector<double>& out) const;  // values now only
  // Starts a phase: clears the maxima, and keeps its series (room for `samples` reads,
  // reserved here: none in a step) when `keep`, for filtered_max().
  void reset_max(bool keep = false, size_t samples = 0);
  // Each sensor's peak of the phase's series filtered at class cfc [Hz] (CFC, SAE J211-1),
  // sampled every dt [s]; empty unless the phase kept its series and the rate allows cfc.
  std::vector<double> filtered_max(double dt, double cfc) const;
  std::vector<double> value, max;           // (n_sensor) [N]
  std::vector<std::vector<double>> series;  // (n_sensor) [N] the phase's reads, when kept
  bool keep = false;
};

// run.h5's sensor samples in a relaxation, on the phase's uniform grid t0 + k / rate: its
// own step changes as the net settles, so the steps land anywhere; each grid time gets the
// values interpolated linearly between the two steps around it. (A dynamic phase's step
// divides the period: its samples are the steps' own, on the same grid.)
struct UniformSampler {
  void start(double t0, double period, const std::vector<double>& v0);  // at the phase start
  // The values now, at time t [s]; calls emit(t_k, values) for every grid time passed.
  template <class Emit>
  void step(double t, const std::vector<double>& v, Emit&& emit) {
    for (; t0 + static_cast<double>(k) * period <= t; ++k) {
      const double tk = t0 + static_cast<double>(k) * period;
      const double w = t > t_prev ? (tk - t_prev) / (t - t_prev) : 1.0;
      for (size_t i = 0; i < v.size(); ++i) out[i] = v_prev[i] + w * (v[i] - v_prev[i]);
      emit(tk, out);
    }
    t_prev = t;
    v_prev = v;  // same size: no allocation
  }
  double t0 = 0, period = 1, t_prev = 0;  // [s]
  int64_t k = 1;                          // the next grid time's index
  std::vector<double> v_prev, out;        // (n_sensor) [N]
};

// The reported forces of every element the kinds offer (ComponentKind::peak_read: each
// cable's largest tension, each anchor's reaction): the largest since reset() and when.
struct ElementPeaks {
  explicit ElementPeaks(const Model& m);
  void read(const Model& m, const State& s);  // the forces now, and the peaks
  void reset();
  std::vector<int> kind;          // (n_elem) index in component_kinds()
  std::vector<std::string> name;  // (n_elem) cold
  std::vector<double> now, peak;  // (n_elem) [N]
  std::vector<double> t_peak;     // (n_elem) [s]
  std::vector<int> first;         // (n_kind with the hook) first element of each such kind
  std::vector<int> kinds;         // (n_kind with the hook) its index in component_kinds()
};

// The energy balance: its relative error is |E(t) - E(0)| over the largest energy that
// moved (kinetic + elastic + dissipated + change of gravitational). A run is unstable when
// the energy grows without a source, a state turns non-finite or a speed passes 2000 m/s.
struct EnergyWatch {
  void start(const State& s);  // after the first ledger sample
  // Samples the ledger; false, with the message naming the culprit, when the run must stop.
  bool check(const Model& m, State& s, std::string& message);
  double rel() const { return scale > 0 ? max_err / scale : 0; }
  double e0 = 0, grav0 = 0, scale = 0, max_err = 0;  // [J]
};

// Names the node that went wrong (non-finite, else fastest) and its stiffest elements.
std::string culprit(const Model& m, const State& s);

// Nodes nothing holds any more (1): the contact points of torn rings that belong to no
// intact ring and to no other segment. They fly off with the boulder as debris. Marked
// again only when a ring has torn since the last call.
class LooseNodes {
 public:
  const std::vector<uint8_t>& get(const Model& m, const State& s);

 private:
  std::vector<uint8_t> loose_;
  int at_ = -1;  // s.ring.n_broken when marked
};

// [m] How far the barrier reaches along the impact direction: its most downstream node
// that something still holds. A boulder whose hull is beyond it has gone through the net.
double downstream_extent(const Model& m, const State& s, const Vec3& dir, const std::vector<uint8_t>& loose);

// An impact phase's boulder: first contact, its travel after it, when it was braked.
struct ImpactTracker {
  // After a step; true when the phase's stop_speed says the boulder has stopped.
  bool step(const State& s, const Phase& p, const Vec3& dir);
  double t_contact = -1, t_braked = -1, travel = 0;  // [s], [s], [m]
  Vec3 x_contact = Vec3::Zero();                     // [m]
};

// The barrier's deflection (from the pre-test configuration and from the phase's start)
// and, in an impact, its smallest height, sampled at the frames.
struct DeflectionTracker {
  void frame(const Model& m, const State& s, const Phase& p, const std::vector<Vec3>& x_pretest,
             const std::vector<Vec3>& x_start, const Vec3& dir, const std::vector<uint8_t>& loose);
  void last(const State& s, const std::vector<Vec3>& x_pretest, const std::vector<Vec3>& x_start, const Vec3& dir,
            const std::vector<uint8_t>& loose);  // the phase's end
  double max = 0, max_phase = 0, t_max = 0;      // [m], [m], [s]
  double min_height = kInf;                      // [m]
};

// The static out-of-balance force of an equilibrium over the scale wscale [N]: nodes
// (the damping force taken back out, or a heavily damped creep would pass for
// equilibrium), posts still turning, boulders still sinking into the net.
struct Residual {
  double value = -1;  // [-] largest force over wscale (-1: not measured)
  std::string at;     // where it is largest
};
Residual out_of_balance(const Model& m, const State& s, double wscale);

// The procedure's actions on the boulders. Their energy is booked as external, so the
// barrier's balance stays closed.
struct BoulderActions {
  const Model& m;
  State& s;
  bool profile;
  // At a phase's start: takes out the phase's removals and launches its boulder.
  void begin_phase(const Phase& p);
  // In a hold, at a frame: a boulder that went through the net falls on for the rest of the
  // hold (nothing to settle, and seconds of steps); it is taken out and the run says so.
  // Returns true when one was; v_out [m/s] keeps the fastest.
  bool take_out_passed(const Phase& p, const Vec3& dir, const std::vector<uint8_t>& loose,
                       std::vector<std::string>& warnings, double& v_out);

 private:
  void park(int b, bool on);
  void take_out(int b);
  // Runs act (a change of the scene's boulders), then the forces again, and books the
  // energy it changed as external.
  template <class Action>
  void booked(Action act);
};

}  // namespace nf
