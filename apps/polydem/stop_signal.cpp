#include "stop_signal.hpp"

#include <csignal>

namespace polydem::app {
namespace {

volatile std::sig_atomic_t stopSignal = 0;
extern "C" void onStopSignal(int signal) { stopSignal = signal; }

}  // namespace

void installStopHandlers() {
  stopSignal = 0;
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
}

int stopRequested() { return stopSignal; }

}  // namespace polydem::app
