// What the bench instruments measure, as plain structs. Drivers produce
// these; drivers/runtime turns them into LCM messages, so the interfaces
// carry no LCM dependency and are testable without a bus.
//
// Time base: every sample carries sample_utime (when the instrument sampled
// it, on the host's CLOCK_REALTIME microsecond scale; a backend without
// device time stamps uses its best estimate) and receive_utime (when the host
// read it). Never mix the two.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace samara::drivers {

// Microseconds since the Unix epoch on the host clock (LCM's utime).
int64_t HostUtimeNow();

struct SampleTime {
  int64_t sample_utime = 0;
  int64_t receive_utime = 0;
};

// Six-axis load cell reading in the sensor frame (right-handed, as ATI
// defines it; no axis flips here — a tool transform belongs in the rig file).
struct ForceTorqueSample {
  SampleTime time;
  uint32_t sequence = 0;     // RDT sequence, or a backend counter
  uint32_t ft_sequence = 0;  // ADC sample counter where the device has one
  uint32_t status = 0;       // device status word, 0 = healthy
  std::array<double, 3> force_N{};    // Fx, Fy, Fz
  std::array<double, 3> torque_Nm{};  // Tx, Ty, Tz
  // Raw strain-gauge voltages, only on the DAQ path.
  std::optional<std::array<double, 6>> gauge_V;
};

// Bits of TurntableState::fault_flags.
enum TurntableFault : uint32_t {
  kTurntableFaultNone = 0,
  kTurntableFaultWatchdog = 1u << 0,     // commands stopped; ramping to zero
  kTurntableFaultRateLimited = 1u << 1,  // a command was clamped to the limit
  kTurntableFaultNoFeedback = 1u << 2,   // feedback query failed or timed out
  kTurntableFaultDevice = 1u << 3,       // the controller reports an error
};

struct TurntableState {
  SampleTime time;
  double angle_rad = 0.0;          // platform angle, unwrapped
  double rate_rad_per_s = 0.0;     // measured (encoder) rate, positive CCW seen from above
  double commanded_rate_rad_per_s = 0.0;  // what is on the wire after ramp/limits
  uint32_t fault_flags = kTurntableFaultNone;
};

struct PowerSample {
  SampleTime time;
  uint32_t sequence = 0;
  double voltage_V = 0.0;
  double current_A = 0.0;
};

struct SupplyChannelState {
  SampleTime time;
  int channel = 1;                // 1-based, as the instrument numbers them
  double set_voltage_V = 0.0;
  double set_current_A = 0.0;     // current limit
  double measured_voltage_V = 0.0;
  double measured_current_A = 0.0;
  bool output_on = false;
};

struct TachometerSample {
  SampleTime time;
  double omega_rad_per_s = 0.0;
};

// Per-device health counters, published with the device state and checked
// by tests: a driver never hides a dropped or malformed packet.
struct DeviceCounters {
  uint64_t samples = 0;
  uint64_t dropped = 0;    // known losses (sequence gaps)
  uint64_t malformed = 0;  // packets or lines that failed to parse
  uint64_t timeouts = 0;
};

}  // namespace samara::drivers
