// SIGINT, SIGTERM and SIGHUP as a request to stop between chunks of steps: the runner
// (run/runner.hpp) checks it, writes a checkpoint and exits with 128 + the signal.
#pragma once

namespace polydem {

/// Installs the handlers. A request made earlier in the process stands: `polydem sweep`
/// installs them before its first run, and a signal between two of its runs stops the
/// next one at its first check.
void installStopHandlers();
/// The signal that asked to stop, or 0.
int stopRequested();
/// Forgets a request that was answered: a process that goes on after a stopped run (the
/// Python module in an interpreter) starts its next run without one.
void clearStopRequest();
/// "SIGINT", "SIGTERM", "SIGHUP" for messages.
const char* signalName(int signal);

}  // namespace polydem
