// The real instruments' factories, wired by URI scheme. Each factory gets
// its [devices.NAME] table without the keys drivers/runtime owns (kind,
// uri, publish_rate_Hz, sensor_timeout_s), so a backend that refuses
// unknown keys sees only its own.
#include "drivers/ati/daq/daq_sensor.h"
#include "drivers/ati/netft/netft_sensor.h"
#include "drivers/gpd3303/gpd3303_supply.h"
#include "drivers/odrive/odrive_turntable.h"
#include "drivers/power_module/power_module_sensor.h"
#include "drivers/runtime/backend_registry.h"
#include "drivers/tachometer/tachometer.h"

namespace samara::runtime {
namespace {

toml::table BackendSettings(const toml::table& device) {
  toml::table t = device;
  for (const char* key : {"kind", "uri", "publish_rate_Hz", "sensor_timeout_s"}) t.erase(key);
  return t;
}

template <typename Iface>
BackendRegistry::Factory Real(Result<std::unique_ptr<Iface>> (*create)(std::string_view, const toml::table&)) {
  return [create](const DeviceSpec& spec, BackendContext&) -> Result<std::unique_ptr<drivers::LifecycleDevice>> {
    Result<std::unique_ptr<Iface>> d = create(spec.uri, BackendSettings(spec.settings));
    if (!d.ok()) {
      return Status(d.status().code(), spec.where + "devices." + spec.name + ": " + d.status().message());
    }
    return std::unique_ptr<drivers::LifecycleDevice>(std::move(*d));
  };
}

}  // namespace

void RegisterRealBackends(BackendRegistry* r) {
  r->Register("netft", DeviceKind::kForceTorque, Real(&drivers::netft::CreateNetFtSensor));
  r->Register("atidaq+file", DeviceKind::kForceTorque, Real(&drivers::ati::CreateDaqForceTorqueSensor));
  r->Register("atidaq+sim", DeviceKind::kForceTorque, Real(&drivers::ati::CreateDaqForceTorqueSensor));
  r->Register("odrive", DeviceKind::kTurntable, Real(&drivers::odrive::CreateOdriveTurntable));
  r->Register("gpd3303", DeviceKind::kSupply, Real(&drivers::gpd3303::CreateGpd3303Supply));
  r->Register("powermod", DeviceKind::kPower, Real(&drivers::CreatePowerModuleSensor));
  r->Register("powermod+udp", DeviceKind::kPower, Real(&drivers::CreatePowerModuleSensor));
  r->Register("ut372", DeviceKind::kTachometer, Real(&drivers::CreateTachometer));
  r->Register("ut372+serial", DeviceKind::kTachometer, Real(&drivers::CreateTachometer));
  r->Register("tachline", DeviceKind::kTachometer, Real(&drivers::CreateTachometer));
}

}  // namespace samara::runtime
