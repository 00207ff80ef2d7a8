#pragma once
// Runs a Model's phases to the end: the step loop, the frame and sensor output, the
// energy ledger with its instability watch, and the per-phase measures of summary.json.
// Callable in-process (no output folder) so a campaign can run many scenes cheaply.
#include <nlohmann/json.hpp>
#include <atomic>
#include <string>

#include "model/state.h"

namespace nf {

// Receives progress; the runner calls it a few times per second at most, never per step.
struct ProgressSink {
  virtual ~ProgressSink() = default;
  virtual void phase_start(const Phase& p, int index, int count) = 0;
  // t_phase: simulated time into the phase [s]; steps_per_s: recent speed.
  virtual void update(const Phase& p, double t_phase, double steps_per_s, double wall_s) = 0;
  virtual void phase_end(const Phase& p, double wall_s) = 0;
};

struct RunOptions {
  std::string out_dir;   // "" : no files (in-process use)
  bool profile = false;  // time each stage
  ProgressSink* progress = nullptr;
  int64_t max_steps = -1;  // stop after this many steps (tests, fuzzing); -1: none
  // Set non-zero (a signal number) by the caller to end the run at the next step: the
  // run then writes its frames and summary.json with status "stopped". Null: never.
  const std::atomic<int>* stop_signal = nullptr;
};

struct RunResult {
  bool completed = false;  // all phases ran
  bool unstable = false;   // stopped by the instability watch
  std::string message;     // why it stopped early
  nlohmann::json summary;  // what summary.json holds
  State state;             // final state
};

RunResult run(const Model& m, const RunOptions& opt);

// Makes DIR ready for a run: refuses an existing non-empty folder unless force, in which
// case the previous run's files are removed; before removing anything, refuses a folder it
// cannot write and a disk with less room than need_bytes (the run's estimate, 0: no check).
// Throws std::runtime_error.
void prepare_run_folder(const std::string& dir, bool force, double need_bytes = 0);

// Hash of the dynamic state (FNV-1a over positions, velocities, forces, bodies): equal
// hashes mean bit-identical runs.
uint64_t state_hash(const State& s);

}  // namespace nf
