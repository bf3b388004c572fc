// The stop path of every command that moves the rig (`drive`, and `run`
// and `hil` to come): however the process is asked to end, the control
// loop sees a flag, and its safe stop (supply off, turntable ramped to
// zero, final states published, devices stopped) runs to its end.
//
// - SIGINT, SIGTERM, SIGHUP, SIGQUIT, and the job-control stops SIGTSTP
//   (Ctrl-Z), SIGTTIN and SIGTTOU: the handler only records the signal and
//   sets the flag; the process never suspends with the rig running. SIGHUP ignored when the process started (nohup) stays
//   ignored: the operator asked the rig to outlive the terminal.
// - A second signal (any of them) while stopping does not cut the safe stop
//   short: it is counted and answered with one line on stderr; the safe stop
//   is bounded (ramp time + 5 s). SIGKILL and SIGSTOP cannot be caught:
//   the GPD-3303S's dead-man supervisor switches its outputs off then.
// - SIGPIPE is ignored, so writing to a closed pipe never kills the process.
//   A closed pipe (or socket) on stdout or stderr — the reader (`head`,
//   `tee`, `less`) went away — is a stop request of its own, reported as
//   SIGPIPE: a watcher thread notices within 0.1 s, whether or not anything
//   was written, so the rig is not left running with nobody watching.
#pragma once

#include <atomic>
#include <string>
#include <vector>

namespace samara::cli {

class StopSignals {
 public:
  // Installs the handlers and the output watcher, once per process;
  // clears any earlier request.
  static void Install();

  // The flag the control loop polls, and the first signal that set it
  // (SIGPIPE for a closed output).
  static const std::atomic<bool>* requested();
  static const std::atomic<int>* signal_number();
  // Stop requests received so far (the first one and any repeats).
  static int count();

  // Requests the stop as `signal_number` would (async-signal-safe).
  static void Request(int signal_number);
};

// "SIGINT", "SIGTERM", "SIGHUP", "SIGQUIT", "SIGTSTP", ..., else "signal N".
std::string SignalName(int signal_number);

// The end of the stop path: with an actuator that could not be read back
// safe (RuntimeSummary::unconfirmed), one "UNSAFE: ..." line per device on
// stderr, the last as the command's error, exit kExitUnsafe. Returns when
// `unconfirmed` is empty.
void ThrowIfUnsafe(const std::vector<std::string>& unconfirmed);

}  // namespace samara::cli
