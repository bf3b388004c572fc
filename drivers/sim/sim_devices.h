// Simulated backends of the five device interfaces (URI "sim://"), all on
// one SimRig. They produce the same sample structs, counters and lifecycle
// behaviour as the real drivers, and inject faults on request.
//
// Reads never block: the simulated clock does not move during a call, so a
// Read with nothing due returns kDeadlineExceeded at once, and the runtime
// judges "stopped answering" by the rig's clock.
//
// Device settings (in [devices.NAME], besides kind/uri):
//   rate_Hz                  sample rate (F/T ≤ 7000, default 1000; power 30; tachometer 2)
//   queue_capacity           samples buffered between reads (F/T default 16384); overflow drops the oldest
//   fault_stop_after_reads   after N reads the device stops answering (0 = never)
//   fault_nan_every          every Nth sample is NaN (0 = never)
//   fault_dropout_every      every Nth sample is lost (a sequence gap)
//   channels                 supply channel count (default 2)
//   max_current_A            supply current range (default 3.2 A; 6.4 A: the GPD-3303S's channels in parallel)
#pragma once

#include <memory>
#include <string>

#include <toml++/toml.h>

#include "drivers/interfaces/devices.h"
#include "drivers/sim/sim_rig.h"
#include "lib/common/status.h"

namespace samara::sim {

Result<std::unique_ptr<drivers::ForceTorqueSensor>> CreateSimForceTorqueSensor(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source);
Result<std::unique_ptr<drivers::TurntableDriver>> CreateSimTurntable(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source);
Result<std::unique_ptr<drivers::BenchSupply>> CreateSimSupply(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source);
Result<std::unique_ptr<drivers::PowerSensor>> CreateSimPowerSensor(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source);
Result<std::unique_ptr<drivers::Tachometer>> CreateSimTachometer(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source);

}  // namespace samara::sim
