// Command safety in the driver layer, so every backend gets it: a guarded
// turntable rate (clamp, acceleration ramp, NaN rejected), guarded supply
// setpoints (limits checked before the wire), and a command watchdog (only
// the latest command counts, commands expire, a start-up guard rejects
// stale ones; "no command yet" is std::nullopt), after drake-iiwa-driver.
#pragma once

#include <cstdint>
#include <optional>

#include "drivers/interfaces/samples.h"
#include "lib/common/status.h"

namespace samara::runtime {

struct SafetyLimits {
  double max_turntable_rate_rad_per_s = 14.0 * 3.14159265358979;
  double max_turntable_accel_rad_per_s2 = 10.0;
  double max_supply_voltage_V = 4.0;
  double max_supply_current_A = 2.0;
  double command_timeout_s = 0.5;
  // Reject commands issued before the runtime started (a replayed or
  // queued message must not move anything).
  bool start_command_guard = true;
};

// Rate setpoint path of the turntable: what the operator asked for becomes
// what goes on the wire, one control step at a time.
class TurntableGuard {
 public:
  explicit TurntableGuard(const SafetyLimits& limits) : limits_(limits) {}

  // A new target. NaN/inf is rejected (the target is unchanged); a target
  // beyond the rate limit is clamped and reported with the rate-limited flag.
  Status SetTarget(double rate_rad_per_s);
  // Moves the wire rate towards the target by at most max_accel · dt and
  // returns it.
  double Step(double dt_s);
  // Makes the wire rate start from a measured rate (after a restart).
  void ResetWire(double rate_rad_per_s) { wire_rad_per_s_ = rate_rad_per_s; }

  double target_rad_per_s() const { return target_rad_per_s_; }
  double wire_rad_per_s() const { return wire_rad_per_s_; }
  // TurntableFault bits raised by the guard (rate-limited), sticky until
  // a target within the limit arrives.
  uint32_t fault_flags() const { return fault_flags_; }
  bool at_target() const { return wire_rad_per_s_ == target_rad_per_s_; }

 private:
  SafetyLimits limits_;
  double target_rad_per_s_ = 0.0;
  double wire_rad_per_s_ = 0.0;
  uint32_t fault_flags_ = drivers::kTurntableFaultNone;
};

struct SupplySetpoint {
  int channel = 1;
  double voltage_V = 0.0;
  double current_limit_A = 0.0;
  bool output_on = false;
};

// OK when the setpoint is finite, non-negative and within the rig limits;
// kInvalidArgument for NaN, kOutOfRange over a limit. Nothing is clamped:
// a supply setpoint over the limit is refused whole.
Status CheckSupplySetpoint(const SupplySetpoint& setpoint, const SafetyLimits& limits,
                           int channel_count);

// Latest-command slot with expiry. Two clocks: staleness is judged on the
// host clock the sender stamped the command with (utime), expiry on the
// runtime clock (the simulated clock of a sim rig, else the host clock).
template <typename Command>
class CommandWatchdog {
 public:
  // start_host_utime: host time the runtime started (for the start guard).
  // max_clock_skew_s: how far ahead of the host clock a stamp may be; one
  // further ahead would otherwise outrank every honest command until the
  // clock caught up.
  CommandWatchdog(double timeout_s, bool start_command_guard, int64_t start_host_utime,
                  double max_clock_skew_s = 0.1)
      : timeout_us_(static_cast<int64_t>(timeout_s * 1e6)),
        skew_us_(static_cast<int64_t>(max_clock_skew_s * 1e6)),
        start_guard_(start_command_guard),
        start_utime_(start_host_utime) {}

  // Offers a command issued at issued_utime (sender's host clock), arriving
  // at host time host_now_utime and runtime time now_utime. Stale commands —
  // issued before start (with the guard), older than the timeout when they
  // arrive, or older than the current one — are rejected with
  // kDeadlineExceeded and do not replace the latest; one stamped ahead of
  // the host clock by more than the skew is rejected with kOutOfRange.
  // A rejected command changes nothing but the count.
  Status Offer(const Command& command, int64_t issued_utime, int64_t host_now_utime,
               int64_t now_utime) {
    if (issued_utime - host_now_utime > skew_us_) {
      ++rejected_;
      return OutOfRangeError(
          "command stamped ahead of the host clock by more than max_clock_skew_s");
    }
    if (start_guard_ && issued_utime < start_utime_) {
      ++rejected_;
      return DeadlineExceededError("command issued before the driver started (start-up guard)");
    }
    if (host_now_utime - issued_utime > timeout_us_) {
      ++rejected_;
      return DeadlineExceededError("command older than command_timeout_s when it arrived");
    }
    if (latest_ && issued_utime < latest_issued_utime_) {
      ++rejected_;
      return DeadlineExceededError("command older than the latest one");
    }
    latest_ = command;
    latest_issued_utime_ = issued_utime;
    latest_received_utime_ = now_utime;
    expired_ = false;
    return Status::Ok();
  }

  // The latest command while it is fresh; nullopt when none arrived yet or
  // the latest expired (no new command within the timeout of its arrival).
  std::optional<Command> Current(int64_t now_utime) {
    if (!latest_) return std::nullopt;
    if (now_utime - latest_received_utime_ > timeout_us_) {
      expired_ = true;
      return std::nullopt;
    }
    return latest_;
  }
  // True once a command was received and then expired (until the next one).
  bool expired() const { return expired_; }
  bool ever_commanded() const { return latest_.has_value(); }
  uint64_t rejected() const { return rejected_; }
  // Drops the latest command (shutdown, or after a device fault).
  void Clear() { latest_.reset(); expired_ = false; }

 private:
  int64_t timeout_us_;
  int64_t skew_us_;
  bool start_guard_;
  int64_t start_utime_;
  std::optional<Command> latest_;
  int64_t latest_issued_utime_ = 0;
  int64_t latest_received_utime_ = 0;
  bool expired_ = false;
  uint64_t rejected_ = 0;
};

}  // namespace samara::runtime
