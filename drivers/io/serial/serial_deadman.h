// A dead-man supervisor for an instrument on a serial line that has no
// watchdog of its own (the GPD-3303S keeps its outputs on forever).
//
// Start() forks a small process that holds a duplicate of the serial
// descriptor and one end of a heartbeat socket pair. The driver beats on
// every command and a thread of this class beats every 0.1 s. While armed,
// the supervisor writes the instrument's "off" command when
//   - the heartbeat socket reaches EOF: the driver's process died, however
//     (SIGKILL, the OOM killer, a crash, an uncaught exception anywhere), or
//   - no beat came for beat_timeout (the process hangs or was SIGSTOPped),
// then reads the state back with the confirm query where it can, reports on
// stderr and exits. Disarmed (before Start of the device, after its own
// safe stop) EOF ends it without a word and without touching the line, so
// `samara doctor`, which only asks, never switches anything.
//
// The child of fork() runs only async-signal-safe calls (poll, read, write,
// nanosleep, clock_gettime, close_range, sigaction, setsid, _exit): it is
// correct with a multi-threaded parent. It leaves the terminal's session
// (setsid) and ignores the terminal's and the group's stop signals, so a
// Ctrl-C to the foreground group reaches only the driver, whose safe stop
// then disarms it. It cannot outlive a clean shutdown: it holds no other
// descriptor, and the driver's end of the socket is close-on-exec, so EOF
// comes when the driver's process ends.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <stop_token>
#include <string>
#include <thread>

#include "drivers/io/unique_fd.h"
#include "lib/common/status.h"

namespace samara::io {

struct DeadmanOptions {
  // Who it speaks for, in its stderr lines: "supply (GPD-3303S on /dev/ttyUSB0)".
  std::string device;
  // Written as is, e.g. "OUT0\n".
  std::string off_command;
  // Written after the off command; empty: nothing can confirm it.
  std::string confirm_query;
  // The reply confirms "off" when its confirm_digit-th decimal digit
  // (0-based, other characters skipped) is '0'.
  int confirm_digit = 0;
  // The instrument ignores a command that arrives sooner than this after
  // the previous one (the driver beats the time its line is free again).
  std::chrono::milliseconds off_response{80};
  // How long the confirm query may take to answer.
  std::chrono::milliseconds confirm_timeout{1000};
  // Off command and confirm query are tried this often until confirmed.
  int attempts = 2;
  std::chrono::milliseconds beat_timeout{500};
};

class SerialDeadman {
 public:
  using Clock = std::chrono::steady_clock;

  // Forks the supervisor for `serial_fd` (which stays the caller's).
  static Result<std::unique_ptr<SerialDeadman>> Start(int serial_fd, DeadmanOptions options);
  // Closes the heartbeat and reaps the supervisor: disarmed, it exits at
  // once; armed, it switches the instrument off first.
  ~SerialDeadman();
  SerialDeadman(const SerialDeadman&) = delete;
  SerialDeadman& operator=(const SerialDeadman&) = delete;

  // A beat: the driver is alive, and the line is busy until `line_free`
  // (the supervisor waits for it before its off command).
  void Beat(Clock::time_point line_free);
  // From now on a lost heartbeat switches the instrument off.
  Status Arm();
  // The driver's own off is done: a lost heartbeat does nothing.
  Status Disarm();
  bool armed() const { return armed_.load(); }
  // kUnavailable once the supervisor is known gone (a beat failed): the
  // instrument is no longer guarded.
  Status Healthy() const;
  pid_t pid() const { return pid_; }

 private:
  SerialDeadman(UniqueFd socket, pid_t pid, std::string device, std::chrono::milliseconds beat_timeout);
  Status Send(char kind);
  void BeatLoop(std::stop_token stop);

  UniqueFd socket_;
  pid_t pid_ = -1;
  std::string device_;
  std::atomic<bool> armed_{false};
  std::atomic<bool> gone_{false};
  std::atomic<int64_t> line_free_ns_{0};
  std::chrono::milliseconds beat_interval_;
  std::mutex wait_mu_;
  std::condition_variable_any wait_cv_;
  std::jthread beater_;
};

}  // namespace samara::io
