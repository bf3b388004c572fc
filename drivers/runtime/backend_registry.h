// Backends by URI scheme: sim:// (the simulated bench) and the real
// drivers' factories. A rig file's devices become instances here.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "drivers/interfaces/devices.h"
#include "drivers/runtime/rig_file.h"
#include "drivers/sim/sim_rig.h"
#include "lib/common/status.h"

namespace samara::runtime {

// What a factory gets besides its own [devices.NAME] table.
struct BackendContext {
  sim::SimRig* sim_rig = nullptr;  // set when the rig has a [sim] table
  std::string source;              // rig file name, for messages
};

// One configured-but-not-started device with its rig-file entry.
struct DeviceSlot {
  DeviceSpec spec;
  std::unique_ptr<drivers::LifecycleDevice> device;
};

class BackendRegistry {
 public:
  using Factory = std::function<Result<std::unique_ptr<drivers::LifecycleDevice>>(const DeviceSpec&, BackendContext&)>;

  // sim:// for all five kinds plus every real backend compiled in.
  static BackendRegistry Default();

  void Register(std::string scheme, DeviceKind kind, Factory factory);
  bool Knows(const std::string& scheme) const;
  // "atidaq+file, gpd3303, ..." for messages.
  std::string SchemeList() const;

  // Creates (does not configure) the device a spec names; errors name the
  // rig-file position: unknown scheme, a scheme that has no backend of the
  // kind, or the backend's own settings error.
  Result<std::unique_ptr<drivers::LifecycleDevice>> Create(const DeviceSpec& spec, BackendContext& context) const;

 private:
  std::map<std::pair<std::string, DeviceKind>, Factory> factories_;
};

}  // namespace samara::runtime
