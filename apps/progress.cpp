#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace nf::app {

std::string progress_bar(double frac, int width) {
  frac = std::clamp(std::isfinite(frac) ? frac : 0.0, 0.0, 1.0);
  std::string bar(static_cast<size_t>(frac * width), '#');
  bar.resize(static_cast<size_t>(width), '.');
  return "[" + bar + "]";
}

TerminalProgress::TerminalProgress(bool quiet, const Model& m)
    : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0), m_(m) {}

void TerminalProgress::phase_start(const Phase&, int index, int count) {
  index_ = index;
  count_ = count;
}

void TerminalProgress::update(const Phase& p, double t_phase, double steps_per_s, double wall_s) {
  // A bar only for runs longer than about a second, and only on a terminal.
  if (quiet_ || !tty_ || wall_s < 1.0) return;
  const double frac = p.duration > 0 ? std::min(1.0, t_phase / p.duration) : 1;
  // The phase's ETA from its measured simulated-time rate (a relaxation steps on its own,
  // larger step); the run's adds the later phases, each at its own step (a relaxation's
  // from the build's critical step estimate) and the measured step rate: an estimate, high
  // when an equilibrium ends early on its residual, low when a block in the net shortens
  // a relaxation's step.
  if (rate_phase_ == index_ && wall_s > last_wall_ && t_phase > last_t_)
    sim_rate_ = (t_phase - last_t_) / (wall_s - last_wall_);
  else if (rate_phase_ != index_)
    sim_rate_ = 0;
  rate_phase_ = index_, last_t_ = t_phase, last_wall_ = wall_s;
  const double phase_eta = sim_rate_ > 0 ? (p.duration - t_phase) / sim_rate_ : 0;  // [s] wall
  double run_eta = phase_eta;
  for (int k = index_ + 1; k < count_ && steps_per_s > 0; ++k) {
    const Phase& q = m_.phases[k];
    const bool relax = q.kinetic_damping && q.step_ratio > 0 && std::isfinite(m_.dt_critical);
    run_eta += q.duration / (relax ? std::max(m_.dt, q.step_ratio * m_.dt_critical) : m_.dt) / steps_per_s;
  }
  std::fprintf(stderr, "\r[%d/%d] %-14.14s %s %5.1f%%  t=%.4f s  %.3g steps/s  phase ETA %.0f s, run %s%.0f s   ",
               index_ + 1, count_, p.name.c_str(), progress_bar(frac).c_str(), 100 * frac, t_phase, steps_per_s,
               phase_eta, index_ + 1 < count_ ? "about " : "", run_eta);
  drawn_ = true;
}

void TerminalProgress::phase_end(const Phase& p, double wall_s) {
  if (quiet_) return;
  if (tty_ && drawn_) std::fputs("\r\033[K", stderr);
  drawn_ = false;
  std::fprintf(stderr, "phase %d/%d '%s' done in %.3f s\n", index_ + 1, count_, p.name.c_str(), wall_s);
}

RenderBar::RenderBar(bool quiet) : RenderBar(quiet, isatty(STDERR_FILENO) != 0, stderr) {}

RenderBar::RenderBar(bool quiet, bool tty, std::FILE* out) : quiet_(quiet), tty_(tty), out_(out) {}

void RenderBar::stage_start(const std::string& name, int index, int count, int items) {
  name_ = name, index_ = index, count_ = count, items_ = items, done_ = 0;
  start_ = -1;
}

void RenderBar::update(int done, double wall_s) {
  done_ = done;
  if (start_ < 0) start_ = wall_s;
  // A bar only for renders longer than about a second, and only on a terminal.
  if (quiet_ || !tty_ || wall_s < 1.0 || (drawn_ && wall_s - last_draw_ < 0.2)) return;
  last_draw_ = wall_s;
  drawn_ = true;
  if (name_ == "movie") {  // ffmpeg says nothing as it goes
    std::fprintf(out_, "\rrender [%d/%d] movie    encoding with ffmpeg ...   ", index_, count_);
    std::fflush(out_);
    return;
  }
  const double frac = items_ > 0 ? static_cast<double>(done) / items_ : 0;
  const double rate = wall_s > start_ && done > 0 ? done / (wall_s - start_) : 0;  // [items / s]
  const std::string eta =
      rate > 0 ? std::to_string(static_cast<long>(std::lround((items_ - done) / rate))) + " s" : "-";
  std::fprintf(out_, "\rrender [%d/%d] %-8.8s %s %5.1f%%  %d/%d frames  ETA %s   ", index_, count_, name_.c_str(),
               progress_bar(frac).c_str(), 100 * frac, done, items_, eta.c_str());
  std::fflush(out_);
}

void RenderBar::stage_end(double wall_s) {
  if (quiet_) return;
  if (tty_ && drawn_) std::fputs("\r\033[K", out_);
  drawn_ = false;
  const double took = wall_s - std::max(start_, 0.0);
  if (name_ == "movie")
    std::fprintf(out_, "render %d/%d '%s' done in %.3f s\n", index_, count_, name_.c_str(), took);
  else
    std::fprintf(out_, "render %d/%d '%s' done in %.3f s (%d frames)\n", index_, count_, name_.c_str(), took, items_);
  std::fflush(out_);
}

}  // namespace nf::app
