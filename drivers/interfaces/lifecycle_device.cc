#include <chrono>

#include "drivers/interfaces/devices.h"

namespace samara::drivers {

int64_t HostUtimeNow() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

const char* LifecycleStateName(LifecycleState state) {
  switch (state) {
    case LifecycleState::kUnconfigured: return "unconfigured";
    case LifecycleState::kConfigured: return "configured";
    case LifecycleState::kActive: return "active";
    case LifecycleState::kFault: return "fault";
  }
  return "unknown";
}

Status LifecycleDevice::Configure() {
  if (state_ != LifecycleState::kUnconfigured) {
    return FailedPreconditionError(name_ + ": configure from state " + LifecycleStateName(state_));
  }
  Status s = OnConfigure();
  if (!s.ok()) {
    Fault(s);
    return s;
  }
  state_ = LifecycleState::kConfigured;
  return Status::Ok();
}

Status LifecycleDevice::Start() {
  if (state_ != LifecycleState::kConfigured) {
    return FailedPreconditionError(name_ + ": start from state " + LifecycleStateName(state_));
  }
  Status s = OnStart();
  if (!s.ok()) {
    Fault(s);
    return s;
  }
  state_ = LifecycleState::kActive;
  return Status::Ok();
}

Status LifecycleDevice::Stop() {
  // Always run the backend's stop: it is the safe state, wanted even after a
  // fault or before a completed start.
  Status s = OnStop();
  if (state_ == LifecycleState::kActive) state_ = LifecycleState::kConfigured;
  return s;
}

void LifecycleDevice::Fault(const Status& why) {
  last_fault_ = why;
  state_ = LifecycleState::kFault;
  (void)OnStop();
}

Status LifecycleDevice::Reset() {
  if (state_ != LifecycleState::kFault) {
    return FailedPreconditionError(name_ + ": reset from state " + LifecycleStateName(state_));
  }
  last_fault_ = Status::Ok();
  state_ = LifecycleState::kUnconfigured;
  return Status::Ok();
}

}  // namespace samara::drivers
