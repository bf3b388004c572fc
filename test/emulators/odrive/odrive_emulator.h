// An ODrive v3 on a pseudo-terminal: a thread serves the ASCII protocol on
// the pty master while the driver under test opens slave_path() like
// /dev/ttyACM0.
//
// Model per axis: a velocity setpoint (`v`), a first-order velocity
// response in closed loop (a coast-down with the same time constant when
// idle), position integrated exactly, and the 0.5.x watchdog (fed by `v`
// and `u`, armed by config.enable_watchdog; on expiry the axis goes idle
// with axis.error 0x800). Firmware 0.4.x: positions and velocities are in
// encoder counts, `enable_watchdog` does not exist, the watchdog is never
// armed for ASCII commands, and `f` and `u` are unknown commands, as on the
// real boards. As the firmware's line reader does, '!' ends a line like CR
// and LF; a refused `w` value is answered "not implemented".
//
// Input modes: passthrough (1), where `v` sets the speed loop's setpoint at
// once, and velocity ramp (2, INPUT_MODE_VEL_RAMP), where the setpoint
// moves towards the commanded input_vel at controller.config.vel_ramp_rate
// turns/s² whatever the host sends or stops sending, as the firmware's
// input filter does; the speed follows the setpoint with the time constant.
//
// Faults are injected per reply (see OdriveFault) and counted down, so a
// test can say "the next two replies are garbage".
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <utility>

#include "drivers/io/serial/pty.h"
#include "drivers/odrive/protocol.h"
#include "lib/common/status.h"

namespace samara::emulators {

struct OdriveEmulatorOptions {
  drivers::odrive::FirmwareVersion firmware{0, 5, 6};
  double counts_per_rev = 8192.0;       // units of 0.4.x
  double velocity_time_constant_s = 0.02;
  double vbus_voltage = 24.0;
  double initial_position_turns = 0.0;
  // > 0: `f` reports the position modulo this many turns (circular mode).
  double position_wrap_turns = 0.0;
  // Seed of the generator that makes garbage bytes.
  uint64_t seed = 1;
  // > 0: an `r` whose value prints longer than this answers "not
  // implemented", as firmware formatting into a small response buffer
  // (ascii_protocol.cpp: char response[10]) does.
  size_t max_property_chars = 0;
  // controller.config.vel_limit at power-up, turns/s: the speed loop clamps
  // its setpoint to it, as the firmware does.
  double vel_limit_turns_per_s = 10.0;
};

enum class OdriveFault {
  kNone,
  kGarbage,             // the reply line is replaced by random bytes
  kGarbagePrefix,       // random bytes without terminator, then the reply
  kBadChecksum,         // a checksummed reply carries checksum + 1
  kSilent,              // requests are read and ignored: the device stops answering
  kNanFeedback,         // `f` replies "nan nan"
  kHugeFeedback,        // `f` replies with an absurd velocity (1e30)
  kPartialLine,         // the reply is sent without its terminator
  kDelayed,             // the reply is sent after reply_delay
  kLateUnknownCommand,  // "unknown command" (a late answer to an earlier line) comes first
};

class OdriveEmulator {
 public:
  static constexpr int kForever = -1;

  /// Opens the pty and starts serving.
  static Result<std::unique_ptr<OdriveEmulator>> Start(OdriveEmulatorOptions options = {});
  ~OdriveEmulator();
  OdriveEmulator(const OdriveEmulator&) = delete;
  OdriveEmulator& operator=(const OdriveEmulator&) = delete;

  const std::string& path() const { return path_; }

  /// The next `count` replies (or every reply, kForever) suffer `fault`.
  /// kSilent counts requests rather than replies.
  void InjectFault(OdriveFault fault, int count = kForever,
                   std::chrono::milliseconds reply_delay = std::chrono::milliseconds(0));
  void ClearFaults() { InjectFault(OdriveFault::kNone, 0); }

  // Model state, in turns whatever the firmware's units.
  int axis_state(int axis) const;
  uint32_t axis_error(int axis) const;
  double velocity_setpoint_turns_per_s(int axis) const;
  double velocity_turns_per_s(int axis) const;
  double position_turns(int axis) const;
  bool watchdog_enabled(int axis) const;
  int input_mode(int axis) const;
  double vel_ramp_rate_turns_per_s2(int axis) const;
  /// The speed and the model time it holds for, read together: a speed
  /// sampled from another thread is exact at that time, whenever this
  /// thread last ran.
  std::pair<std::chrono::steady_clock::time_point, double> velocity_sample(int axis) const;
  /// The speed loop's setpoint (after the ramp), turns/s.
  double vel_setpoint_turns_per_s(int axis) const;
  double watchdog_timeout_s(int axis) const;
  /// Sets a position (e.g. to test unwrapping near a wrap boundary).
  void set_position_turns(int axis, double turns);
  /// Forces an axis out of closed loop with an error, as a motor fault would.
  void TripAxis(int axis, uint32_t error);

  // Traffic counters.
  uint64_t lines_received() const { return lines_received_.load(); }
  uint64_t velocity_commands() const { return velocity_commands_.load(); }
  uint64_t checksum_failures() const { return checksum_failures_.load(); }
  uint64_t watchdog_expiries() const { return watchdog_expiries_.load(); }
  /// Requests with a checksum (the driver's use_checksum).
  uint64_t checksummed_lines() const { return checksummed_lines_.load(); }
  /// Lines by their command letter ('f', 'u', …), '!' splits included.
  uint64_t commands(char op) const { return op_counts_[static_cast<unsigned char>(op)].load(); }

 private:
  struct Axis {
    int state = 1;  // idle
    int requested_state = 0;
    uint32_t error = 0;
    int control_mode = 2;
    double input_vel = 0.0;    // turns/s
    int input_mode = 1;        // passthrough
    double vel_ramp_rate = 1.0;  // turns/s², the firmware's default
    double vel_limit = 10.0;     // turns/s
    double vel_setpoint = 0.0;   // turns/s, after the input filter
    double input_torque = 0.0;
    double vel = 0.0;          // turns/s
    double pos = 0.0;          // turns
    bool enable_watchdog = false;
    double watchdog_timeout = 0.0;
    std::chrono::steady_clock::time_point last_feed{};
  };

  OdriveEmulator(io::PtyPair pty, OdriveEmulatorOptions options);
  void Serve(std::stop_token stop);
  void Advance(std::chrono::steady_clock::time_point now);  // needs mutex_
  // Returns the reply text (empty for none).
  std::string Handle(const drivers::odrive::Command& command);  // needs mutex_
  std::string ReadProperty(const std::string& name);             // needs mutex_
  std::string WriteProperty(const std::string& name, const std::string& value);
  void Reply(const std::string& text, bool checksum, bool is_feedback);
  void HandleLine(std::string_view line);
  double units() const;  // per turn on the wire

  io::PtyPair pty_;
  std::string path_;
  OdriveEmulatorOptions options_;
  mutable std::mutex mutex_;
  Axis axes_[2];
  std::chrono::steady_clock::time_point last_advance_;
  OdriveFault fault_ = OdriveFault::kNone;
  int fault_count_ = 0;
  std::chrono::milliseconds reply_delay_{0};
  std::mt19937_64 rng_;
  std::atomic<uint64_t> lines_received_{0};
  std::atomic<uint64_t> velocity_commands_{0};
  std::atomic<uint64_t> checksum_failures_{0};
  std::atomic<uint64_t> watchdog_expiries_{0};
  std::atomic<uint64_t> checksummed_lines_{0};
  std::array<std::atomic<uint64_t>, 256> op_counts_{};
  std::jthread thread_;
};

}  // namespace samara::emulators
