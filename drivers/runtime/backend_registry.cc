#include "drivers/runtime/backend_registry.h"

#include <set>

#include "drivers/sim/sim_devices.h"

namespace samara::runtime {

namespace {

template <typename Iface>
BackendRegistry::Factory SimFactory(
    Result<std::unique_ptr<Iface>> (*create)(sim::SimRig*, std::string, const toml::table&, const std::string&)) {
  return [create](const DeviceSpec& spec, BackendContext& ctx) -> Result<std::unique_ptr<drivers::LifecycleDevice>> {
    if (ctx.sim_rig == nullptr) return FailedPreconditionError(spec.where + "devices." + spec.name + ": sim:// needs a [sim] table");
    Result<std::unique_ptr<Iface>> d = create(ctx.sim_rig, spec.name, spec.settings, ctx.source);
    if (!d.ok()) return d.status();
    return std::unique_ptr<drivers::LifecycleDevice>(std::move(*d));
  };
}

}  // namespace

void RegisterRealBackends(BackendRegistry* registry);  // real_backends.cc

BackendRegistry BackendRegistry::Default() {
  BackendRegistry r;
  r.Register("sim", DeviceKind::kForceTorque, SimFactory(&sim::CreateSimForceTorqueSensor));
  r.Register("sim", DeviceKind::kTurntable, SimFactory(&sim::CreateSimTurntable));
  r.Register("sim", DeviceKind::kSupply, SimFactory(&sim::CreateSimSupply));
  r.Register("sim", DeviceKind::kPower, SimFactory(&sim::CreateSimPowerSensor));
  r.Register("sim", DeviceKind::kTachometer, SimFactory(&sim::CreateSimTachometer));
  RegisterRealBackends(&r);
  return r;
}

void BackendRegistry::Register(std::string scheme, DeviceKind kind, Factory factory) {
  factories_[{std::move(scheme), kind}] = std::move(factory);
}

bool BackendRegistry::Knows(const std::string& scheme) const {
  for (const auto& [key, f] : factories_) {
    if (key.first == scheme) return true;
  }
  return false;
}

std::string BackendRegistry::SchemeList() const {
  std::set<std::string> schemes;
  for (const auto& [key, f] : factories_) schemes.insert(key.first);
  std::string out;
  for (const std::string& s : schemes) out += (out.empty() ? "" : ", ") + s + "://";
  return out;
}

Result<std::unique_ptr<drivers::LifecycleDevice>> BackendRegistry::Create(const DeviceSpec& spec,
                                                                          BackendContext& context) const {
  if (!Knows(spec.scheme)) {
    return NotFoundError(spec.uri_where + "devices." + spec.name + ".uri: unknown URI scheme '" + spec.scheme +
                         "://' (known: " + SchemeList() + ")");
  }
  auto it = factories_.find({spec.scheme, spec.kind});
  if (it == factories_.end()) {
    return InvalidArgumentError(spec.uri_where + "devices." + spec.name + ".uri: " + spec.scheme + ":// has no " +
                                DeviceKindName(spec.kind) + " backend");
  }
  return it->second(spec, context);
}

}  // namespace samara::runtime
