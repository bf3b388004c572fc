// Hardware-abstraction interfaces of the bench, one per device kind.
//
// Three layers (as in ros2_control): these small interfaces; a lifecycle
// state machine owned by the framework (LifecycleDevice, below) so every
// backend gets the same configure → start → stop → fault behaviour; and the
// backends (drivers/sim, and one folder per instrument family: drivers/ati,
// drivers/odrive, drivers/gpd3303, drivers/power_module, drivers/tachometer),
// chosen by URI in the rig file.
//
// Threading: a device is used by one runtime thread at a time. Read calls
// block at most for their timeout.
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/interfaces/samples.h"
#include "lib/common/status.h"

namespace samara::drivers {

enum class LifecycleState { kUnconfigured, kConfigured, kActive, kFault };
const char* LifecycleStateName(LifecycleState state);

class LifecycleDevice {
 public:
  explicit LifecycleDevice(std::string name) : name_(std::move(name)) {}
  virtual ~LifecycleDevice() = default;
  LifecycleDevice(const LifecycleDevice&) = delete;
  LifecycleDevice& operator=(const LifecycleDevice&) = delete;

  // Transitions. Each checks the current state (kFailedPrecondition when the
  // transition is not allowed), calls the backend hook, and moves to kFault
  // if the hook fails. Stop() is always allowed and always leaves the device
  // safe: it is what Ctrl-C and the watchdog end in.
  Status Configure();
  Status Start();
  Status Stop();
  // Records a fault (from the runtime or the backend itself) and runs the
  // backend's safe-stop hook.
  void Fault(const Status& why);
  // From kFault back to kUnconfigured, after the operator has looked.
  Status Reset();

  LifecycleState state() const { return state_; }
  const std::string& name() const { return name_; }
  const Status& last_fault() const { return last_fault_; }
  virtual DeviceCounters counters() const { return {}; }

 protected:
  virtual Status OnConfigure() = 0;  // open ports, query identity, read calibration
  virtual Status OnStart() = 0;      // start streaming / enable outputs
  virtual Status OnStop() = 0;       // stop streaming / make actuators safe; must be idempotent
  bool active() const { return state_ == LifecycleState::kActive; }

 private:
  std::string name_;
  LifecycleState state_ = LifecycleState::kUnconfigured;
  Status last_fault_;
};

// ATI Nano25 through Net F/T (UDP) or gauges on a DAQ, or the simulated cell.
class ForceTorqueSensor : public LifecycleDevice {
 public:
  using LifecycleDevice::LifecycleDevice;
  // Appends every sample received within `timeout` (at least one unless it
  // returns an error). kDeadlineExceeded when nothing arrived: the sensor
  // stopped answering.
  virtual Status Read(std::chrono::microseconds timeout,
                      std::vector<ForceTorqueSample>* out) = 0;
  // Software bias: zero the reading at rest.
  virtual Status Bias() = 0;
  // The cell's rated range per axis (Fx Fy Fz in N, Tx Ty Tz in N·m), from
  // its calibration; nullopt when the backend does not know it (then no
  // check or trip can be made against it). Known after configure.
  virtual std::optional<std::array<double, 6>> RatedRange() const { return std::nullopt; }
};

// Servo turntable (revolving platform) with encoder and speed loop.
class TurntableDriver : public LifecycleDevice {
 public:
  using LifecycleDevice::LifecycleDevice;
  // Sends a rate setpoint as given; limits and ramps are enforced above the
  // backend by drivers/runtime, so every backend gets them.
  virtual Status CommandRate(double rate_rad_per_s) = 0;
  virtual Result<TurntableState> ReadState() = 0;
  // The device's own speed limit (the ODrive's vel_limit read back), in
  // platform rad/s; nullopt when unknown. Known after configure.
  virtual std::optional<double> MaxRateRadPerS() const { return std::nullopt; }
  // Asks the device to enforce this acceleration limit itself, so that a
  // stop ramps even when the host no longer commands it (the ODrive's
  // velocity-ramp input mode). Called before Configure; a device without
  // such a mode ignores it and the runtime's ramp is all there is.
  virtual void SetDeviceRampLimit(double /*rad_per_s2*/) {}
};

// What one supply channel can deliver, as the instrument is set up now.
struct SupplyChannelRange {
  std::string model;  // "GPD-3303S"
  std::string mode;   // the channels' coupling: "independent", "series", "parallel"
  double max_voltage_V = 0.0;
  double max_current_A = 0.0;
  // false: a tracking slave that follows channel 1 and refuses setpoints.
  bool programmable = true;
};

// Bench supply driving the motors (GW Instek GPD-3303S or simulated).
class BenchSupply : public LifecycleDevice {
 public:
  using LifecycleDevice::LifecycleDevice;
  virtual Result<std::string> Identify() = 0;
  virtual Status SetVoltage(int channel, double voltage_V) = 0;
  virtual Status SetCurrentLimit(int channel, double current_A) = 0;
  virtual Status SetOutput(bool on) = 0;  // all outputs, as the instrument does
  virtual Result<SupplyChannelState> ReadChannel(int channel) = 0;
  virtual int channel_count() const = 0;
  // After Stop(): asks the instrument itself whether every output is off
  // (true), still on (false), or fails when it cannot tell. What the
  // runtime's safe stop confirms before it calls the rig safe.
  virtual Result<bool> ReadBackOutputsOff() {
    return FailedPreconditionError(name() + ": this backend cannot read its outputs back");
  }

  // The channel's range; nullopt when unknown (before configure, for a
  // real instrument whose model and coupling are read from it).
  virtual std::optional<SupplyChannelRange> ChannelRange(int /*channel*/) const {
    return std::nullopt;
  }
};

// Voltage/current sensor (power module streaming at ~30 Hz, or simulated).
class PowerSensor : public LifecycleDevice {
 public:
  using LifecycleDevice::LifecycleDevice;
  virtual Status Read(std::chrono::microseconds timeout,
                      std::vector<PowerSample>* out) = 0;
};

// Rotor-speed tachometer (UNI-T UT372, a generic line source, or simulated).
class Tachometer : public LifecycleDevice {
 public:
  using LifecycleDevice::LifecycleDevice;
  virtual Status Read(std::chrono::microseconds timeout,
                      std::vector<TachometerSample>* out) = 0;
};

}  // namespace samara::drivers
