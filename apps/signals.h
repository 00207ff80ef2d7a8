#pragma once
// Ctrl-C (SIGINT) and SIGTERM during a run: the first ends it at the next step boundary
// (the run writes its frames and summary.json with status "stopped"); a second exits at
// once. Installed for the life of the object; the previous handlers come back after.
#include <atomic>
#include <csignal>

namespace nf::app {

class StopOnSignals {
 public:
  StopOnSignals();
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;
  const std::atomic<int>* flag() const;  // for RunOptions::stop_signal
  int signal() const;                    // the signal received, 0: none
  int exit_code() const { return 128 + signal(); }  // 130 (SIGINT), 143 (SIGTERM)

 private:
  struct sigaction old_int_, old_term_;
};

}  // namespace nf::app
