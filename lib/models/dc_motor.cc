#include "lib/models/dc_motor.h"

#include <cmath>

#include <fmt/format.h>

namespace samara::models {

Status ValidateMotor(const MotorConstants& motor) {
  if (!std::isfinite(motor.k_m_V_s_per_rad) || !std::isfinite(motor.R_m_ohm)) {
    return InvalidArgumentError("motor constants must be finite");
  }
  if (motor.k_m_V_s_per_rad <= 0.0 || motor.R_m_ohm <= 0.0) {
    return OutOfRangeError(fmt::format("motor constants must be positive (k_m = {}, R_m = {})",
                                       motor.k_m_V_s_per_rad, motor.R_m_ohm));
  }
  return Status::Ok();
}

}  // namespace samara::models
