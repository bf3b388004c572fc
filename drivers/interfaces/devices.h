// Hardware-abstraction interfaces of the bench, one per device kind.
//
// Three layers (as in ros2_control): these small interfaces; a lifecycle
// state machine owned by the framework (LifecycleDevice, below) so every
// backend gets the same configure → start → stop → fault behaviour; and the
// backends (drivers/sim, drivers/real), chosen by URI in the rig file.
//
// Threading: a device is used by one runtime thread at a time. Read calls
// block at most for their timeout.
#pragma once

#include <chrono>
#include <memory>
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
};

// Servo turntable (revolving platform) with encoder and speed loop.
class TurntableDriver : public LifecycleDevice {
 public:
  using LifecycleDevice::LifecycleDevice;
  // Sends a rate setpoint as given; limits and ramps are enforced above the
  // backend by drivers/runtime, so every backend gets them.
  virtual Status CommandRate(double rate_rad_per_s) = 0;
  virtual Result<TurntableState> ReadState() = 0;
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
