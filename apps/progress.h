#pragma once
// Progress on stderr: a live bar on a terminal (after about a second), one line per phase
// otherwise; silent with --quiet.
#include "procedures/runner.h"

namespace nf::app {

class TerminalProgress : public ProgressSink {
 public:
  TerminalProgress(bool quiet, const Model& m);
  void phase_start(const Phase& p, int index, int count) override;
  void update(const Phase& p, double t_phase, double steps_per_s, double wall_s) override;
  void phase_end(const Phase& p, double wall_s) override;

 private:
  bool quiet_, tty_;
  bool drawn_ = false;
  const Model& m_;
  int index_ = 0, count_ = 0;
  // The current phase's simulated-time rate, from the last two updates.
  int rate_phase_ = -1;
  double last_t_ = 0, last_wall_ = 0;  // [s] simulated into the phase, [s] wall
  double sim_rate_ = 0;                // [s simulated / s wall]
};

}  // namespace nf::app
