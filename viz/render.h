#pragma once
// Offscreen rendering of a run folder: DIR/run.h5 -> DIR/frames/frame_NNNNN.png (NNNNN: the
// run's frame index) and, with movie, DIR/movie.mp4 (ffmpeg, H.264): by default each
// launch's impact window in slow motion at a stated real-time factor, every frame stamped
// with the simulated time (timeline.h). Reads only the run
// folder; needs no display (Mesa EGL, surfaceless). Frames stream from run.h5 one at a time:
// memory does not grow with the length of the run.
//
// Output is all or nothing: frames are written into a temporary folder beside the target
// (each PNG itself written to a temporary name and renamed) and the folder replaces
// DIR/<out_subdir> only once every frame is written; on failure the temporary folder is
// removed and a previous DIR/<out_subdir> is left as it was. The movie is encoded to a
// temporary name and renamed too.
//
// Not thread-safe: one render_run at a time per process (one GL context, HDF5 serial).
#include <string>
#include <vector>

#include "camera.h"

namespace nf::viz {

// What a render reports as it goes (a progress bar): its stages in order, "reading" (one
// pass over the run for the camera and the colour scale), "frames" and, with a movie,
// "movie" (ffmpeg), with the items each has (frames; 1 for the movie).
class RenderProgress {
 public:
  virtual ~RenderProgress() = default;
  virtual void stage_start(const std::string& name, int index, int count, int items) = 0;
  // done items of the stage; wall_s [s] since the render started.
  virtual void update(int done, double wall_s) = 0;
  virtual void stage_end(double wall_s) = 0;
};

struct RenderOptions {
  std::string view = "iso";        // camera preset: front, side, top, iso
  int every = 1;                   // every N-th frame (not with a movie: its frames follow its clock)
  int width = 1280, height = 720;  // [px]
  bool movie = false;              // also DIR/movie.mp4
  std::vector<int> frames;         // explicit frame indices (key frames); overrides window and every when non-empty
  // Which frames: "impact" (each launch's impact window, timeline.h), "all" (the whole run),
  // or "auto": impact for a movie, all otherwise. A run without an impact phase shows all.
  std::string window = "auto";
  // The movie's real-time factor: simulated time runs this many times slower (20: one second
  // of movie shows 50 ms); 0: auto_slow_motion (about 12 s of movie, at most one movie frame
  // per run frame).
  double slow_motion = 0;
  std::string out_subdir = "frames";
  double tension_max = 0;  // [N] top of the colour scale; 0: the run's rule (colour_scale below)
  int movie_fps = 25;      // [1/s] movie frames per second
  int multisamples = 4;    // anti-aliasing samples per pixel (0: none, ~2x faster)
  RenderProgress* progress = nullptr;
};

// The colour scale of a run's forces, the same for every render of it (key frames, series,
// movie): linear from 0 to a round value at or above the 95th percentile of the segments'
// own peak forces over the run's impact windows (the whole run without one). 95 % of the
// segments stay inside the scale; the few most loaded (the cables and devices the block
// pulls on) show in the above-scale colour while they exceed it, and the run's peak is
// stated beside the bar. A scale to the peak alone would leave the net one colour: a single
// cable carries several times the force of any ring.
struct ColourScale {
  double top_N = 1;          // [N] top of the scale (the above-scale colour beyond it)
  double percentile_N = 0;   // [N] the 95th percentile of the segments' peaks
  double peak_N = 0;         // [N] the largest force of any segment in the same frames
  bool from_impact = false;  // over the impact windows (else the whole run)
  bool given = false;        // top set by RenderOptions::tension_max
  std::string text;          // what the picture says of it, e.g. "0-50 kN: 95 % of segments stay below"
};

// The scale of segment peak forces peaks [N] (non-finite ones left out); given_top_N > 0
// sets the top instead. from_impact: the peaks are over the impact windows (the text says
// which).
ColourScale colour_scale(std::vector<float> peaks, bool from_impact, double given_top_N = 0);

struct RenderResult {
  int frames_written = 0;
  std::vector<std::string> files;  // the PNGs, in order, at their final paths
  double seconds = 0;              // wall time of the call [s]
  ColourScale scale;
  std::vector<double> window;  // [s] t0, t1 of each window shown (empty: explicit frames)
  double slow_motion = 0;      // the movie's real-time factor (0: no movie)
  double movie_seconds = 0;    // [s] the movie's length
  CameraPose camera;           // the camera every frame was taken with
};

// Renders the frames of the run folder run_dir. Throws std::runtime_error with a message
// naming the problem: no or unreadable run.h5, no frames, bad options (unknown view, bad
// size, frame index out of range), EGL or OpenGL missing (naming the Debian packages to
// install), ffmpeg missing (movie), a file that cannot be written.
RenderResult render_run(const std::string& run_dir, const RenderOptions& o);

// "WxH" -> width, height (both >= 16). Throws std::runtime_error on anything else.
void parse_size(const std::string& text, int& width, int& height);

}  // namespace nf::viz
