#include "drivers/runtime/guards.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace samara::runtime {

Status TurntableGuard::SetTarget(double rate_rad_per_s) {
  if (!std::isfinite(rate_rad_per_s)) {
    return InvalidArgumentError("turntable rate command is not a finite number");
  }
  const double max = limits_.max_turntable_rate_rad_per_s;
  if (std::abs(rate_rad_per_s) > max) {
    target_rad_per_s_ = std::clamp(rate_rad_per_s, -max, max);
    fault_flags_ |= drivers::kTurntableFaultRateLimited;
    return Status::Ok();
  }
  target_rad_per_s_ = rate_rad_per_s;
  fault_flags_ &= ~static_cast<uint32_t>(drivers::kTurntableFaultRateLimited);
  return Status::Ok();
}

double TurntableGuard::Step(double dt_s) {
  const double max_step = limits_.max_turntable_accel_rad_per_s2 * std::max(0.0, dt_s);
  const double diff = target_rad_per_s_ - wire_rad_per_s_;
  wire_rad_per_s_ = std::abs(diff) <= max_step ? target_rad_per_s_ : wire_rad_per_s_ + std::copysign(max_step, diff);
  return wire_rad_per_s_;
}

Status CheckSupplySetpoint(const SupplySetpoint& s, const SafetyLimits& limits, int channel_count) {
  if (s.channel < 1 || s.channel > channel_count) {
    return OutOfRangeError(fmt::format("supply channel {} does not exist (1..{})", s.channel, channel_count));
  }
  if (!std::isfinite(s.voltage_V) || !std::isfinite(s.current_limit_A)) {
    return InvalidArgumentError("supply setpoint is not a finite number");
  }
  if (s.voltage_V < 0.0 || s.current_limit_A < 0.0) {
    return OutOfRangeError("supply setpoint is negative");
  }
  if (s.voltage_V > limits.max_supply_voltage_V) {
    return OutOfRangeError(fmt::format("supply voltage {} V over the rig limit max_supply_voltage_V = {} V",
                                       s.voltage_V, limits.max_supply_voltage_V));
  }
  if (s.current_limit_A > limits.max_supply_current_A) {
    return OutOfRangeError(fmt::format("supply current limit {} A over the rig limit max_supply_current_A = {} A",
                                       s.current_limit_A, limits.max_supply_current_A));
  }
  return Status::Ok();
}

}  // namespace samara::runtime
