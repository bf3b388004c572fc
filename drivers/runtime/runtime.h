// The driver runtime behind `samara drive`: configures and starts the rig's
// devices, publishes their samples and states on LCM, takes turntable and
// supply commands from LCM (or from the rig's experiment schedule) through
// the guards and the watchdog, and on a stop request, a device fault or the
// end of the schedule leaves every actuator safe.
//
// Clock: a sim rig runs on its simulated clock (time_scale simulated
// seconds per wall second, 0 = as fast as possible); otherwise the host
// clock. Command expiry and the experiment schedule use this clock;
// command staleness is judged on the host clock the sender stamped.
//
// Threads: the control loop (turntable, supply, publishing, LCM handling)
// runs on the caller's thread. Real sensors are read by one thread each;
// sim sensors are polled in the loop, in step with the simulated clock.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/runtime/backend_registry.h"
#include "drivers/runtime/rig_file.h"
#include "lib/bus/lcm_bus.h"
#include "lib/common/status.h"

namespace samara::runtime {

struct RuntimeOptions {
  std::optional<double> time_scale;  // overrides [sim] time_scale
  std::optional<double> duration_s;  // stop after this long on the runtime clock
  double control_rate_Hz = 100.0;
  bool run_experiment = true;        // execute [experiment] when present
  // Optional progress lines (phase changes, faults) — e.g. stderr.
  std::FILE* log = nullptr;
};

struct RuntimeSummary {
  double runtime_s = 0.0;        // on the runtime clock
  double wall_s = 0.0;
  uint64_t published = 0;        // messages published
  uint64_t commands_rejected = 0;
  bool experiment_done = false;
  std::vector<std::string> faults;  // "device: message"
};

class Runtime {
 public:
  // Builds every device (nothing is configured or moved yet). Errors name
  // the rig-file position.
  static Result<std::unique_ptr<Runtime>> Create(RigFile rig, const BackendRegistry& registry,
                                                 bus::LcmBus* bus, RuntimeOptions options = {});
  ~Runtime();

  // Configures and starts every device, then runs the control loop until
  // *stop_requested, the duration, or the end of the schedule; then ramps
  // the turntable to zero, switches the supply off and stops every device.
  // A device that fails to configure or start stops everything before
  // anything moves. The return is OK when the run ended by request.
  Status Run(const std::atomic<bool>* stop_requested);

  const RuntimeSummary& summary() const { return summary_; }
  const RigFile& rig() const { return rig_; }

 private:
  struct Impl;
  explicit Runtime(RigFile rig);
  RigFile rig_;
  std::unique_ptr<Impl> impl_;
  RuntimeSummary summary_;
};

}  // namespace samara::runtime
