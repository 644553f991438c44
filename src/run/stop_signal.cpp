#include "run/stop_signal.hpp"

#include <csignal>

namespace polydem {
namespace {

volatile std::sig_atomic_t stopSignal = 0;
extern "C" void onStopSignal(int signal) { stopSignal = signal; }

}  // namespace

void installStopHandlers() {
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  // A closed terminal or ssh session; a SIGHUP that is ignored already (nohup) stays so.
  struct sigaction current {};
  if (::sigaction(SIGHUP, nullptr, &current) == 0 && current.sa_handler != SIG_IGN)
    std::signal(SIGHUP, onStopSignal);
}

int stopRequested() { return stopSignal; }

void clearStopRequest() { stopSignal = 0; }

const char* signalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "a signal";
  }
}

}  // namespace polydem
