#pragma once
// Progress on stderr: a live bar on a terminal (after about a second), one line per phase
// (a render: per stage) otherwise; silent with --quiet.
#include <cstdio>
#include <string>

#include "procedures/runner.h"
#include "viz/render.h"

namespace nf::app {

// "[#########.....................]": frac (0..1) of width characters.
std::string progress_bar(double frac, int width = 30);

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

// A render's stages (reading, frames, movie) in the run's style: on a terminal, after the
// render has taken a second, a bar with the frames done and the stage's ETA, redrawn at most
// five times a second; each stage ends with one line "render 2/3 'frames' done in 4.2 s
// (130 frames)" (so a log gets one line per stage). tty and out are for tests.
class RenderBar : public viz::RenderProgress {
 public:
  explicit RenderBar(bool quiet);
  RenderBar(bool quiet, bool tty, std::FILE* out);
  void stage_start(const std::string& name, int index, int count, int items) override;
  void update(int done, double wall_s) override;
  void stage_end(double wall_s) override;

 private:
  bool quiet_, tty_;
  std::FILE* out_;
  bool drawn_ = false;
  std::string name_;
  int index_ = 0, count_ = 0, items_ = 0, done_ = 0;
  double start_ = -1, last_draw_ = -1;  // [s] the stage's first update, the last redraw
};

}  // namespace nf::app
