#include "signals.h"

#include <unistd.h>

namespace nf::app {

namespace {

std::atomic<int> g_signal{0};

void on_signal(int sig) {
  if (g_signal.load() != 0) _exit(128 + sig);  // the second one: at once
  g_signal.store(sig);
  static const char msg[] = "\nnetfall: stopping at the next step, writing what the run has (again to quit at once)\n";
  [[maybe_unused]] const ssize_t n = write(STDERR_FILENO, msg, sizeof msg - 1);
}

}  // namespace

StopOnSignals::StopOnSignals() {
  g_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopOnSignals::~StopOnSignals() {
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

const std::atomic<int>* StopOnSignals::flag() const { return &g_signal; }

int StopOnSignals::signal() const { return g_signal.load(); }

}  // namespace nf::app
