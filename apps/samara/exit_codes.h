// The one exit-code table of every `samara` command (README, "Exit codes").
// Scripts and schedulers branch on these, so a code keeps its meaning.
#pragma once

#include <csignal>

namespace samara::cli {

inline constexpr int kExitOk = 0;
// A file, value, plan or rig that cannot be used, or an output that would
// replace an input or an existing file without --force.
inline constexpr int kExitBadInput = 1;
// The command line itself: an unknown option or subcommand, a missing argument.
inline constexpr int kExitUsage = 2;
// A fit that did not identify: a parameter on its bound, no convergence,
// a singular covariance.
inline constexpr int kExitNotIdentified = 3;
// A device faulted or stopped answering; the rig was left safe.
inline constexpr int kExitDeviceFault = 4;
// Nothing usable arrived or remains (an empty recording, logs with no run).
inline constexpr int kExitNoData = 5;
// After the safe stop an actuator could not be read back safe (the supply's
// output off, the turntable stopped): someone must make it safe by hand.
// Wins over every other code of the run, the signal's included.
inline constexpr int kExitUnsafe = 6;
// Ended by a signal after the safe stop: 128 + the signal's number, as a
// shell reports it (130 for Ctrl-C, 129 HUP, 131 QUIT, 143 TERM).
constexpr int ExitForSignal(int signal_number) { return 128 + signal_number; }
inline constexpr int kExitInterrupted = 128 + SIGINT;

}  // namespace samara::cli
