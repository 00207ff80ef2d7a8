#pragma once
// Which instants a render shows, in plain numbers (no VTK): each launch's impact window
// (from the run's phase table and summary.json) and the movie's clock, a constant
// real-time factor ("slow motion 20x": one second of movie shows 50 ms of the run).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/run_file.h"

namespace nf::viz {

// A span of simulated time [s] and what happens in it.
struct TimeWindow {
  double t0 = 0, t1 = 0;  // [s]
  double t_contact = -1;  // [s] the block's first contact with the kit; < 0: none known
  std::string phase;      // the impact phase's name ("" for the whole run)
  int phase_index = -1;   // its index in the run's phase table
};

// The impact window of each launch (impact phase), in order: from a little before the
// block's first contact (a quarter of the braking time, never before the launch: a block
// waits out of the scene until then) to the end of its braking (the block's speed along the
// impact reversed) plus a quarter of the braking time, so its rebound starts on screen.
// Without a braking end (the block went through, or the phase was cut short) the window
// runs to the end of the phase; without a first contact (a killed run's summary holds
// none) it is the whole phase. phases: run.h5's table; summary_phases: summary.json's
// "phases" (null or shorter when the run was killed); t_last: the last frame's time [s]
// (the windows end there at the latest). Empty when the run has no impact phase.
std::vector<TimeWindow> impact_windows(const std::vector<PhaseRecord>& phases, const nlohmann::json& summary_phases,
                                       double t_last);

// The same, read from run_dir (run.h5 through run, run_dir/summary.json when there is one);
// a window starts at the impact phase's first frame at the earliest (the frame at the launch
// instant is the phase before's last: the block not launched yet).
std::vector<TimeWindow> impact_windows(const RunReader& run, const std::string& run_dir);

// The frames of windows, every every-th of each window's frames (frame_times ascending).
std::vector<int> frames_in(const std::vector<double>& frame_times, const std::vector<TimeWindow>& windows,
                           int every = 1);

// The movie's clock: which run frame each movie frame shows.
struct MoviePlan {
  std::vector<int> frames;  // (n_movie) run frame per movie frame, in order (repeats when slower than the run's frames)
  std::vector<int> window;  // (n_movie) index into the windows of each movie frame
  double slow_motion = 1;   // real-time factor: simulated time runs this many times slower
  double seconds = 0;       // [s] the movie's length
};

// The default real-time factor for windows lasting span_s [s] in all: about 12 s of movie,
// never slower than one run frame per movie frame (frame_dt [s] apart: a smooth movie),
// rounded down to 1, 2, 2.5 or 5 x 10^k.
double auto_slow_motion(double span_s, double frame_dt, int fps);

// Movie frame i of a window shows t0 + i / (fps * slow_motion), as the run's nearest frame.
// slow_motion <= 0: auto_slow_motion. Throws std::runtime_error when a window holds no frame.
MoviePlan plan_movie(const std::vector<double>& frame_times, const std::vector<TimeWindow>& windows, int fps,
                     double slow_motion);

// "slow motion 20x: 1 s of movie shows 50 ms", "real time", "time-lapse 4x: 1 s of movie
// shows 4 s": what the time stamp says of a factor.
std::string playback_text(double slow_motion);

}  // namespace nf::viz
