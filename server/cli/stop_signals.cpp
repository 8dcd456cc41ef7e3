#include "server/cli/stop_signals.hpp"

#include <csignal>

namespace emalive::cli {
namespace {

volatile std::sig_atomic_t g_stop_requested = 0;
void onStopSignal(int) { g_stop_requested = 1; }

struct sigaction g_old_int {}, g_old_term {};

}  // namespace

StopSignals::StopSignals() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  g_stop_requested = 0;
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

bool StopSignals::requested() const { return g_stop_requested != 0; }

bool StopSignals::takeRequested() {
  const bool was = g_stop_requested != 0;
  g_stop_requested = 0;
  return was;
}

}  // namespace emalive::cli
