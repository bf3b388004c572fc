#include "drivers/runtime/runtime.h"
#include "drivers/runtime/threaded_supply.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <functional>
#include <mutex>
#include <thread>

#include <unistd.h>

#include <fmt/format.h>

#include "drivers/odrive/odrive_turntable.h"
#include "drivers/runtime/experiment.h"
#include "drivers/runtime/guards.h"
#include "drivers/runtime/lcm_convert.h"
#include "lcmtypes/channels.h"
#include "lib/logio/lcm_decode.h"
#include "samara/logger_status_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/supply_command_t.hpp"
#include "samara/turntable_command_t.hpp"

namespace samara::runtime {

using drivers::DeviceCounters;
using drivers::LifecycleState;

namespace {

int64_t SteadyUs() {
  using namespace std::chrono;
  return duration_cast<microseconds>(steady_clock::now().time_since_epoch()).count();
}

// What device_status_t reports, copied out under the pump's lock.
struct DeviceSnapshot {
  LifecycleState state = LifecycleState::kUnconfigured;
  DeviceCounters counters;
  std::string last_fault;
};

// Typed subscription on the bus's LCM instance. LcmBus::Subscribe does not
// compile against LCM 1.3.1 (it passes a free function to subscribe(), not
// subscribeFunction()); this does the same, and never lets an exception
// cross LCM's C callback.
template <typename Msg>
struct Subscriber {
  std::function<void(const Msg&)> fn;
  uint64_t* errors;
  // Raw bytes, decoded here: lcm-gen's decode trusts the lengths it reads
  // (logio::DecodeLcm), and anyone on the bus can send these channels.
  static void Handle(const lcm::ReceiveBuffer* rb, const std::string&, Subscriber* self) {
    try {
      Msg msg;
      if (logio::DecodeLcm(msg, rb->data, rb->data_size) < 0) {
        ++*self->errors;
        return;
      }
      self->fn(msg);
    } catch (...) {
      ++*self->errors;
    }
  }
};

bool Finite(const drivers::ForceTorqueSample& s) {
  for (double v : s.force_N) if (!std::isfinite(v)) return false;
  for (double v : s.torque_Nm) if (!std::isfinite(v)) return false;
  return true;
}
bool Finite(const drivers::PowerSample& s) { return std::isfinite(s.voltage_V) && std::isfinite(s.current_A); }
bool Finite(const drivers::TachometerSample& s) { return std::isfinite(s.omega_rad_per_s); }

// Moves one sensor's samples from its device to the control loop, and
// applies the fault policy: a read error faults the device at once; no
// sample for sensor_timeout_s faults it as "stopped answering".
// Inline (sim) pumps read in the loop on the simulated clock; threaded
// (real) pumps read on their own thread on the host clock and hand over
// through a swapped buffer, so neither side allocates in steady state.
template <typename Device, typename Sample>
class SensorPump {
 public:
  SensorPump(Device* device, const DeviceSpec& spec, bool threaded)
      : device_(device), spec_(spec), threaded_(threaded),
        timeout_us_(static_cast<int64_t>(spec.sensor_timeout_s * 1e6)) {
    inbox_.reserve(8192);
    batch_.reserve(8192);
  }
  ~SensorPump() { StopThread(); }

  // now_us: the runtime clock for an inline pump; a threaded pump keeps
  // its own time on the host's steady clock.
  void Begin(int64_t now_us) {
    last_sample_us_ = threaded_ ? SteadyUs() : now_us;
    Snap();
    if (threaded_) {
      running_ = true;
      thread_ = std::thread([this] { ThreadMain(); });
    }
  }
  void StopThread() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  void RequestBias() {
    if constexpr (requires(Device* d) { d->Bias(); }) {
      if (threaded_) {
        bias_requested_ = true;
      } else if (device_->state() == LifecycleState::kActive) {
        Status s = device_->Bias();
        (void)s;
      }
    }
  }

  // Returns the samples gathered since the last call (finite ones only).
  const std::vector<Sample>& Collect(int64_t now_us) {
    batch_.clear();
    if (threaded_) {
      std::lock_guard<std::mutex> lock(mu_);
      batch_.swap(inbox_);
    } else if (device_->state() == LifecycleState::kActive) {
      Status s = device_->Read(std::chrono::microseconds(0), &batch_);
      HandleRead(s, now_us, batch_.empty() ? 0 : batch_.size());
      Snap();
    }
    // A non-finite sample is counted, not published.
    const size_t before = batch_.size();
    batch_.erase(std::remove_if(batch_.begin(), batch_.end(), [](const Sample& x) { return !Finite(x); }),
                 batch_.end());
    nonfinite_ += before - batch_.size();
    return batch_;
  }

  DeviceSnapshot snapshot() {
    std::lock_guard<std::mutex> lock(mu_);
    DeviceSnapshot s = snap_;
    s.counters.malformed += nonfinite_;
    return s;
  }
  Device* device() { return device_; }
  bool threaded() const { return threaded_; }

 private:
  void HandleRead(const Status& s, int64_t now_us, size_t n) {
    if (s.ok() && n > 0) {
      last_sample_us_ = now_us;
    } else if (s.ok() || s.code() == StatusCode::kDeadlineExceeded) {
      if (now_us - last_sample_us_ > timeout_us_) {
        device_->Fault(DeadlineExceededError(fmt::format("{}: no sample for {} s ({})", spec_.name,
                                                         spec_.sensor_timeout_s, s.ok() ? "empty read" : s.message())));
      }
    } else {
      device_->Fault(s);
    }
  }
  void Snap() {
    std::lock_guard<std::mutex> lock(mu_);
    snap_.state = device_->state();
    snap_.counters = device_->counters();
    if (!device_->last_fault().ok()) snap_.last_fault = device_->last_fault().message();
  }
  void ThreadMain() {
    std::vector<Sample> local;
    local.reserve(8192);
    while (running_ && device_->state() == LifecycleState::kActive) {
      if constexpr (requires(Device* d) { d->Bias(); }) {
        if (bias_requested_.exchange(false)) {
          Status s = device_->Bias();
          (void)s;
        }
      }
      local.clear();
      Status s = device_->Read(std::chrono::milliseconds(100), &local);
      HandleRead(s, SteadyUs(), local.size());
      if (!local.empty()) {
        std::lock_guard<std::mutex> lock(mu_);
        inbox_.insert(inbox_.end(), local.begin(), local.end());
      }
      Snap();
    }
    Snap();
  }

  Device* device_;
  const DeviceSpec& spec_;
  bool threaded_;
  int64_t timeout_us_;
  int64_t last_sample_us_ = 0;
  std::mutex mu_;
  std::vector<Sample> inbox_;
  std::vector<Sample> batch_;
  DeviceSnapshot snap_;
  uint64_t nonfinite_ = 0;
  std::atomic<bool> running_{false};
  std::atomic<bool> bias_requested_{false};
  std::thread thread_;
};

}  // namespace

struct Runtime::Impl {
  const RigFile& rig;
  bus::LcmBus* bus;
  RuntimeOptions options;
  RuntimeSummary* summary;

  std::unique_ptr<sim::SimRig> sim_rig;
  double time_scale = 1.0;
  std::vector<DeviceSlot> slots;
  drivers::ForceTorqueSensor* ft = nullptr;
  drivers::TurntableDriver* turntable = nullptr;
  drivers::BenchSupply* supply = nullptr;
  drivers::PowerSensor* power = nullptr;
  drivers::Tachometer* tach = nullptr;
  const DeviceSpec* turntable_spec = nullptr;
  const DeviceSpec* supply_spec = nullptr;
  const DeviceSpec* ft_spec = nullptr;
  const DeviceSpec* power_spec = nullptr;
  ThreadedSupply* threaded_supply = nullptr;  // the supply, when a worker drives it
  // Measured-value trips: when the speed began to depart from the command.
  int64_t rate_departed_since_us = -1;
  bool tripped = false;
  std::unique_ptr<SensorPump<drivers::ForceTorqueSensor, drivers::ForceTorqueSample>> ft_pump;
  std::unique_ptr<SensorPump<drivers::PowerSensor, drivers::PowerSample>> power_pump;
  std::unique_ptr<SensorPump<drivers::Tachometer, drivers::TachometerSample>> tach_pump;

  // Clocks: runtime time in µs since the start (simulated for a sim rig).
  int64_t start_host_utime = 0;
  int64_t start_steady_us = 0;
  int64_t now_us = 0;
  int64_t tick_us = 10000;
  int64_t tick_index = 0;

  TurntableGuard guard;
  CommandWatchdog<double> turntable_watchdog;
  CommandWatchdog<SupplySetpoint> supply_watchdog;
  std::optional<SupplySetpoint> supply_applied;  // what is on the wire
  bool supply_output_known_off = false;
  int turntable_feedback_failures = 0;
  int64_t next_turntable_publish_us = 0;
  int64_t next_supply_publish_us = 0;
  int64_t next_status_publish_us = 0;
  double last_measured_rate = 0.0;
  std::vector<DeviceSnapshot> last_snapshots;

  std::unique_ptr<ExperimentRunner> experiment;
  // With external control: the rig's key, and one authenticator per
  // command channel (each sender's sequence is judged per channel).
  std::optional<bus::CommandKey> command_key;
  std::optional<bus::CommandAuthenticator> turntable_auth;
  std::optional<bus::CommandAuthenticator> supply_auth;
  bool shutting_down = false;
  // Set when a device fault must end the run (PublishStatus decides).
  bool fault_ends_run = false;

  samara::session_info_t session_msg;
  int64_t next_session_steady_us = 0;
  int64_t next_session_rig_us = 0;  // reproducible sessions beat on the rig clock
  LiveReadings live;
  double last_dt_s = 0.0;  // runtime time the last AdvanceClock covered
  uint64_t handler_errors = 0;
  std::vector<lcm::Subscription*> subscriptions;
  std::vector<std::shared_ptr<void>> subscribers;

  MessageEncoder encoder;
  samara::force_torque_t ft_msg;
  samara::power_t power_msg;
  samara::tachometer_t tach_msg;
  samara::turntable_state_t turntable_msg;
  samara::supply_state_t supply_msg;
  const std::string ch_ft = channels::kForceTorque;
  const std::string ch_power = channels::kPower;
  const std::string ch_tach = channels::kTachometer;
  const std::string ch_turntable = channels::kTurntableState;
  const std::string ch_supply = channels::kSupplyState;

  Impl(const RigFile& r, bus::LcmBus* b, RuntimeOptions o, RuntimeSummary* s)
      : rig(r), bus(b), options(o), summary(s), guard(r.limits),
        turntable_watchdog(r.limits.command_timeout_s, r.limits.start_command_guard, 0,
                           r.control.max_clock_skew_s),
        supply_watchdog(r.limits.command_timeout_s, r.limits.start_command_guard, 0,
                        r.control.max_clock_skew_s) {}

  ~Impl() {
    StopDevicesIfRunning();
    Unsubscribe();
  }
  void StopDevicesIfRunning() {
    if (ft_pump) ft_pump->StopThread();
    if (power_pump) power_pump->StopThread();
    if (tach_pump) tach_pump->StopThread();
  }

  void Log(const std::string& line) {
    if (options.log != nullptr) std::fprintf(options.log, "samara %s: %s\n", options.command.c_str(), line.c_str());
  }
  int64_t NowUtime() const { return sim_rig ? sim_rig->NowUtime() : start_host_utime + now_us; }

  // Onto LCM (unless in-process only) and into every sink, encoded once.
  template <typename Msg>
  void Publish(const std::string& channel, const Msg& msg) {
    auto bytes = encoder.Encode(msg);
    if (!bytes.ok()) return;
    bool delivered = !options.sinks.empty();
    if (options.publish_on_bus) {
      delivered = bus->raw().publish(channel, bytes->first, static_cast<unsigned int>(bytes->second)) == 0 || delivered;
    }
    if (!options.sinks.empty()) {
      const int64_t utime = NowUtime();
      for (MessageSink* sink : options.sinks) sink->Write(channel, utime, bytes->first, static_cast<size_t>(bytes->second));
      CheckSinks();
    }
    if (delivered) ++summary->published;
  }

  // A sink that failed (the run's log cannot be written) ends the run as a
  // fault: the loop sees fault_ends_run at its next tick and stops the rig
  // safely.
  void CheckSinks() {
    if (sink_failed) return;
    for (MessageSink* sink : options.sinks) {
      if (std::optional<std::string> why = sink->failure()) {
        sink_failed = true;
        summary->faults.push_back(*why);
        Log(*why);
        if (!shutting_down) fault_ends_run = true;
        return;
      }
    }
  }
  bool sink_failed = false;

  Status Build(const BackendRegistry& registry) {
    if (rig.sim) {
      sim::SimParams p = *rig.sim;
      Result<std::unique_ptr<sim::SimRig>> r =
          sim::SimRig::Create(p, options.sim_epoch_utime.value_or(drivers::HostUtimeNow()));
      if (!r.ok()) return Status(r.status().code(), rig.source + ": " + r.status().message());
      sim_rig = std::move(*r);
      time_scale = options.time_scale.value_or(p.time_scale);
    }
    BackendContext ctx{sim_rig.get(), rig.source};
    for (const DeviceSpec& spec : rig.devices) {
      Result<std::unique_ptr<drivers::LifecycleDevice>> d = registry.Create(spec, ctx);
      if (!d.ok()) return d.status();
      slots.push_back({spec, std::move(*d)});
    }
    for (DeviceSlot& slot : slots) {
      drivers::LifecycleDevice* d = slot.device.get();
      const bool threaded = slot.spec.scheme != "sim";
      switch (slot.spec.kind) {
        case DeviceKind::kForceTorque:
          ft = static_cast<drivers::ForceTorqueSensor*>(d);
          ft_spec = &slot.spec;
          ft_pump = std::make_unique<SensorPump<drivers::ForceTorqueSensor, drivers::ForceTorqueSample>>(ft, slot.spec, threaded);
          break;
        case DeviceKind::kTurntable:
          turntable = static_cast<drivers::TurntableDriver*>(d);
          turntable_spec = &slot.spec;
          // A stop the device ramps itself, should the host stop commanding.
          turntable->SetDeviceRampLimit(rig.limits.max_turntable_accel_rad_per_s2);
          break;
        case DeviceKind::kSupply:
          if (threaded) {
            // A real supply's slow replies must never stall the loop that
            // feeds the turntable's watchdog.
            slot.device = std::make_unique<ThreadedSupply>(std::unique_ptr<drivers::BenchSupply>(
                static_cast<drivers::BenchSupply*>(slot.device.release())));
            d = slot.device.get();
            threaded_supply = static_cast<ThreadedSupply*>(d);
          }
          supply = static_cast<drivers::BenchSupply*>(d);
          supply_spec = &slot.spec;
          break;
        case DeviceKind::kPower:
          power = static_cast<drivers::PowerSensor*>(d);
          power_spec = &slot.spec;
          power_pump = std::make_unique<SensorPump<drivers::PowerSensor, drivers::PowerSample>>(power, slot.spec, threaded);
          break;
        case DeviceKind::kTachometer:
          tach = static_cast<drivers::Tachometer*>(d);
          tach_pump = std::make_unique<SensorPump<drivers::Tachometer, drivers::TachometerSample>>(tach, slot.spec, threaded);
          break;
      }
    }
    if (rig.experiment && options.run_experiment) {
      SAMARA_RETURN_IF_ERROR(CheckRampTimes(*rig.experiment, rig.limits));
      // The supply's channel count is known only once it is built; a
      // schedule on a channel it lacks would fault mid-run, after moving.
      const Experiment& e = *rig.experiment;
      const bool powers = std::any_of(e.steps.begin(), e.steps.end(),
                                      [](const ExperimentStep& s) { return s.voltage_V.has_value(); });
      if (powers && supply != nullptr && e.supply_channel > supply->channel_count()) {
        return OutOfRangeError(fmt::format("{}experiment.supply_channel: channel {} but devices.{} has {} channel{}",
                                           e.supply_channel_where, e.supply_channel, supply_spec->name,
                                           supply->channel_count(), supply->channel_count() == 1 ? "" : "s"));
      }
      experiment = std::make_unique<ExperimentRunner>(*rig.experiment, rig.limits.max_turntable_accel_rad_per_s2,
                                                      options.settle_judge ? options.settle_judge() : nullptr);
    }
    tick_us = static_cast<int64_t>(std::llround(1e6 / options.control_rate_Hz));
    last_snapshots.resize(slots.size());
    InitSession();
    // What the rig file alone shows (simulated instruments, calibration
    // files) is checked now, before anything is opened.
    return Preflight(/*configured=*/false);
  }

  // The checks before anything moves: the rig's limits, the schedule's
  // setpoints and the trips against what each instrument can do. Before
  // configure only what is known without asking the device is checked;
  // after configure the read-back facts too (the supply's tracking mode,
  // the ODrive's vel_limit).
  Status Preflight(bool configured) {
    const SafetyLimits& l = rig.limits;
    if (supply != nullptr) {
      const Experiment* e = experiment ? &experiment->experiment() : nullptr;
      const bool powers = e != nullptr && std::any_of(e->steps.begin(), e->steps.end(),
                                                      [](const ExperimentStep& s) {
                                                        return s.voltage_V.has_value();
                                                      });
      for (int ch = 1; ch <= supply->channel_count(); ++ch) {
        std::optional<drivers::SupplyChannelRange> r = supply->ChannelRange(ch);
        if (!r) continue;
        const std::string who = fmt::format("supply '{}' ({}{})", supply_spec->name, r->model,
                                            r->mode.empty() ? "" : ", " + r->mode);
        if (!r->programmable) {
          if (powers && e->supply_channel == ch) {
            return FailedPreconditionError(
                fmt::format("{}experiment.supply_channel: {}: channel {} follows channel 1 in {} "
                            "mode and takes no setpoint",
                            e->supply_channel_where, who, ch, r->mode));
          }
          continue;
        }
        if (l.max_supply_current_A > r->max_current_A + 1e-9) {
          return OutOfRangeError(
              fmt::format("{}: max_supply_current_A = {} A is beyond the instrument's 0–{} A range "
                          "on channel {}",
                          who, l.max_supply_current_A, r->max_current_A, ch));
        }
        if (l.max_supply_voltage_V > r->max_voltage_V + 1e-9) {
          return OutOfRangeError(
              fmt::format("{}: max_supply_voltage_V = {} V is beyond the instrument's 0–{} V range "
                          "on channel {}",
                          who, l.max_supply_voltage_V, r->max_voltage_V, ch));
        }
        if (powers && e->supply_channel == ch) {
          if (e->current_limit_A > r->max_current_A + 1e-9) {
            return OutOfRangeError(
                fmt::format("{}: experiment.current_limit_A = {} A is beyond the instrument's 0–{} "
                            "A range on channel {}",
                            who, e->current_limit_A, r->max_current_A, ch));
          }
          for (const ExperimentStep& s : e->steps) {
            if (s.voltage_V && *s.voltage_V > r->max_voltage_V + 1e-9) {
              return OutOfRangeError(fmt::format(
                  "{}voltage_V: {}: {} V is beyond the instrument's 0–{} V range on channel {}",
                  s.where, who, *s.voltage_V, r->max_voltage_V, ch));
            }
          }
        }
      }
    }
    if (turntable != nullptr) {
      if (std::optional<double> vmax = turntable->MaxRateRadPerS()) {
        if (l.max_turntable_rate_rad_per_s > *vmax + 1e-9) {
          return OutOfRangeError(fmt::format(
              "turntable '{}' ({}): max_turntable_rate_rad_per_s = {} rad/s is beyond the "
              "instrument's velocity limit "
              "of {:.3f} rad/s (vel_limit read back)",
              turntable_spec->name, turntable_spec->uri, l.max_turntable_rate_rad_per_s, *vmax));
        }
      }
    }
    const Trips& t = rig.trips;
    if (ft != nullptr && (t.force_fraction || t.torque_fraction)) {
      std::optional<std::array<double, 6>> rated = ft->RatedRange();
      if (!rated && configured) {
        return FailedPreconditionError(fmt::format(
            "{}trips.load_cell_{}_fraction: load cell '{}' ({}) does not report a rated range (its "
            "calibration or "
            "max_force_N / max_torque_Nm settings)",
            t.where, t.force_fraction ? "force" : "torque", ft_spec->name, ft_spec->uri));
      }
      if (rated && std::any_of(rated->begin(), rated->end(), [](double v) { return !(v > 0.0); })) {
        return FailedPreconditionError(fmt::format(
            "load cell '{}' ({}): its rated range has an axis of 0", ft_spec->name, ft_spec->uri));
      }
    }
    return Status::Ok();
  }

  // A reading beyond its trip: the run ends as a device fault, with the
  // reading, its value and the trip named.
  void Trip(const std::string& device, const std::string& what) {
    if (shutting_down || tripped) return;
    tripped = true;
    const std::string message = device + ": trip: " + what;
    summary->faults.push_back(message);
    Log(message);
    fault_ends_run = true;
  }

  void CheckSupplyTrips(const drivers::SupplyChannelState& st) {
    const Trips& t = rig.trips;
    if (t.supply_current_A && std::abs(st.measured_current_A) > *t.supply_current_A) {
      Trip(supply_spec->name,
           fmt::format("channel {} current {:.3f} A is beyond trips.supply_current_A = {} A",
                       st.channel, st.measured_current_A, *t.supply_current_A));
    }
    if (t.supply_voltage_V && std::abs(st.measured_voltage_V) > *t.supply_voltage_V) {
      Trip(supply_spec->name,
           fmt::format("channel {} voltage {:.3f} V is beyond trips.supply_voltage_V = {} V",
                       st.channel, st.measured_voltage_V, *t.supply_voltage_V));
    }
  }

  void CheckCellTrips(const drivers::ForceTorqueSample& s) {
    const Trips& t = rig.trips;
    if (!t.force_fraction && !t.torque_fraction) return;
    std::optional<std::array<double, 6>> rated = ft->RatedRange();
    if (!rated) return;
    static const char* kAxes[] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};
    for (int i = 0; i < 6; ++i) {
      const std::optional<double>& fraction = i < 3 ? t.force_fraction : t.torque_fraction;
      const double v = i < 3 ? s.force_N[i] : s.torque_Nm[i - 3];
      if (fraction && std::abs(v) > *fraction * (*rated)[i]) {
        Trip(ft_spec->name,
             fmt::format(
                 "{} = {:.4g} {} is beyond trips.load_cell_{}_fraction = {} of the rated {} {}",
                 kAxes[i], v, i < 3 ? "N" : "N·m", i < 3 ? "force" : "torque", *fraction,
                 (*rated)[i], i < 3 ? "N" : "N·m"));
        return;
      }
    }
  }

  void CheckRateTrip(double measured, double commanded) {
    const Trips& t = rig.trips;
    if (!t.turntable_rate_error_rad_per_s || shutting_down) return;
    const double error = measured - commanded;
    if (std::abs(error) <= *t.turntable_rate_error_rad_per_s) {
      rate_departed_since_us = -1;
      return;
    }
    if (rate_departed_since_us < 0) rate_departed_since_us = now_us;
    const double for_s = (now_us - rate_departed_since_us) * 1e-6;
    if (for_s > t.turntable_rate_error_s) {
      Trip(turntable_spec->name,
           fmt::format("speed {:.3f} rad/s departs from the command {:.3f} rad/s by {:.3f} rad/s "
                       "for {:.2f} s, "
                       "beyond trips.turntable_rate_error_rad_per_s = {} rad/s for {} s",
                       measured, commanded, std::abs(error), for_s,
                       *t.turntable_rate_error_rad_per_s, t.turntable_rate_error_s));
    }
  }

  void CheckPowerTrip(const drivers::PowerSample& s) {
    const Trips& t = rig.trips;
    if (t.power_current_A && std::abs(s.current_A) > *t.power_current_A) {
      Trip(power_spec->name, fmt::format("current {:.3f} A is beyond trips.power_current_A = {} A",
                                         s.current_A, *t.power_current_A));
    }
  }

  void InitSession() {
    session_msg = MakeSessionInfo(options.session, options.command, rig.name, rig.source, rig.text);
    summary->session_id = session_msg.session_id;
    if (command_key) {
      bus::CommandAuthSettings a;
      a.session_id = session_msg.session_id;
      a.max_clock_skew_s = rig.control.max_clock_skew_s;
      a.command_timeout_s = rig.limits.command_timeout_s;
      turntable_auth.emplace(*command_key, a);
      supply_auth.emplace(*command_key, a);
    }
  }

  // Announces the session: at once when `now`, else when the wall-clock
  // heartbeat is due (wall, not rig, clock: a listener's presence window
  // is wall time whatever the sim's time scale).
  void PublishSession(bool now) {
    const int64_t period_us = static_cast<int64_t>(kSessionHeartbeatS * 1e6);
    if (options.session.reproducible) {
      // Nobody listens for this session on a URL; the log's copies keep to
      // the rig clock so that the log is the same however fast the host ran.
      if (!now && now_us < next_session_rig_us) return;
      next_session_rig_us = now_us + period_us;
    } else {
      const int64_t steady = SteadyUs();
      if (!now && steady < next_session_steady_us) return;
      next_session_steady_us = steady + period_us;
    }
    session_msg.utime = NowUtime();
    Publish(channels::kSession, session_msg);
  }

  Status StartDevices() {
    // Actuators first, so the supply output is known off before anything else runs.
    std::vector<DeviceSlot*> order;
    for (DeviceKind k : {DeviceKind::kSupply, DeviceKind::kTurntable, DeviceKind::kForceTorque,
                         DeviceKind::kPower, DeviceKind::kTachometer}) {
      for (DeviceSlot& s : slots) if (s.spec.kind == k) order.push_back(&s);
    }
    // Every device configured, then checked against the plan, then started:
    // nothing moves before the read-back facts say the plan is possible.
    for (DeviceSlot* s : order) {
      Status st = s->device->Configure();
      if (!st.ok()) {
        StopDevices();
        return Status(st.code(), fmt::format("device '{}' ({}) did not start: {}", s->spec.name,
                                             s->spec.uri, st.message()));
      }
    }
    if (Status pre = Preflight(/*configured=*/true); !pre.ok()) {
      StopDevices();
      summary->preflight_refused = true;
      return pre;
    }
    for (DeviceSlot* s : order) {
      Status st = s->device->Start();
      if (!st.ok()) {
        StopDevices();
        return Status(st.code(), fmt::format("device '{}' ({}) did not start: {}", s->spec.name, s->spec.uri, st.message()));
      }
      if (s->spec.kind == DeviceKind::kSupply) {
        Status off = supply->SetOutput(false);
        if (!off.ok()) {
          StopDevices();
          return Status(off.code(), fmt::format("device '{}': cannot switch the output off: {}", s->spec.name, off.message()));
        }
        supply_output_known_off = true;
      }
    }
    start_host_utime = drivers::HostUtimeNow();
    start_steady_us = SteadyUs();
    turntable_watchdog =
        CommandWatchdog<double>(rig.limits.command_timeout_s, rig.limits.start_command_guard,
                                start_host_utime, rig.control.max_clock_skew_s);
    supply_watchdog = CommandWatchdog<SupplySetpoint>(
        rig.limits.command_timeout_s, rig.limits.start_command_guard, start_host_utime,
        rig.control.max_clock_skew_s);
    if (ft_pump) ft_pump->Begin(0);
    if (power_pump) power_pump->Begin(0);
    if (tach_pump) tach_pump->Begin(0);
    return Status::Ok();
  }

  // After StopDevices: each actuator's own read-back, never the driver's
  // last command, decides whether the rig may be called safe.
  void ConfirmSafeState() {
    summary->unconfirmed.clear();
    if (supply != nullptr) {
      Result<bool> off = supply->ReadBackOutputsOff();
      if (!off.ok() || !*off) {
        summary->unconfirmed.push_back(fmt::format(
            "could not confirm '{}' ({}) is off: {}. Switch it off by hand.", supply_spec->name, supply_spec->uri,
            off.ok() ? "its outputs read back ON" : off.status().message()));
      }
    }
    if (turntable != nullptr) {
      Result<drivers::TurntableState> st = turntable->ReadState();
      std::string why;
      if (!st.ok()) {
        why = st.status().message();
      } else if (!std::isfinite(st->rate_rad_per_s)) {
        why = "no rate reading";
      } else if (std::abs(st->rate_rad_per_s) > kSafeRateRadPerS) {
        why = fmt::format("it reads {:.3f} rad/s", st->rate_rad_per_s);
      }
      if (!why.empty()) {
        summary->unconfirmed.push_back(fmt::format("could not confirm '{}' ({}) has stopped: {}. Stop it by hand.",
                                                   turntable_spec->name, turntable_spec->uri, why));
      }
    }
    summary->safe_state_confirmed = summary->unconfirmed.empty();
  }

  void StopDevices() {
    if (ft_pump) ft_pump->StopThread();
    if (power_pump) power_pump->StopThread();
    if (tach_pump) tach_pump->StopThread();
    for (DeviceSlot& s : slots) {
      Status st = s.device->Stop();
      if (!st.ok()) Log(fmt::format("{}: stop: {}", s.spec.name, st.message()));
    }
  }

  template <typename Msg>
  Status SubscribeTo(const char* channel, std::function<void(const Msg&)> fn) {
    auto sub = std::make_unique<Subscriber<Msg>>(Subscriber<Msg>{std::move(fn), &handler_errors});
    lcm::Subscription* s = bus->raw().subscribeFunction(channel, &Subscriber<Msg>::Handle, sub.get());
    if (s == nullptr) return UnavailableError(std::string("cannot subscribe to ") + channel);
    s->setQueueCapacity(1000);
    subscriptions.push_back(s);
    subscribers.push_back(std::shared_ptr<void>(sub.release(), [](void* p) { delete static_cast<Subscriber<Msg>*>(p); }));
    return Status::Ok();
  }
  void Unsubscribe() {
    for (lcm::Subscription* s : subscriptions) bus->raw().unsubscribe(s);
    subscriptions.clear();
    subscribers.clear();
  }

  // Whether a command from the bus may reach the devices; counts it either
  // way. Nothing a refused or foreign command carries changes any state.
  template <typename Msg>
  bool AdmitCommand(const Msg& m, std::optional<bus::CommandAuthenticator>& auth,
                    CommandCounts* counts) {
    if (!options.external_control || !auth) {
      ++counts->foreign;
      return false;
    }
    if (!auth->Check(m, drivers::HostUtimeNow()).ok()) {
      for (size_t i = 0; i < bus::kCommandRefusalCount; ++i) {
        counts->refused[i] = auth->refused(static_cast<bus::CommandRefusal>(i));
      }
      return false;
    }
    if (experiment) {
      ++counts->not_applied;
      return false;
    }
    ++counts->accepted;
    return true;
  }

  // One line per command channel that heard anything.
  void ReportCommands() {
    auto report = [this](const char* channel, const CommandCounts& c) {
      if (c.foreign > 0) {
        Log(fmt::format("ignored {} foreign command{} on {} (external control is off)", c.foreign,
                        c.foreign == 1 ? "" : "s", channel));
      }
      const uint64_t refused = c.refused_total();
      if (c.accepted + c.not_applied + refused == 0) return;
      std::string why;
      for (size_t i = 0; i < bus::kCommandRefusalCount; ++i) {
        if (c.refused[i] == 0) continue;
        why += fmt::format("{}{} {}", why.empty() ? " (" : ", ", c.refused[i],
                           bus::CommandRefusalName(static_cast<bus::CommandRefusal>(i)));
      }
      if (!why.empty()) why += ")";
      const std::string not_applied =
          c.not_applied == 0
              ? ""
              : fmt::format(", {} authentic but not applied (the schedule owns the devices)",
                            c.not_applied);
      Log(fmt::format("external control on {}: {} accepted{}, {} refused{}", channel, c.accepted,
                      not_applied, refused, why));
    };
    report(channels::kTurntableCommand, summary->turntable_commands);
    report(channels::kSupplyCommand, summary->supply_commands);
  }

  Status Subscribe() {
    SAMARA_RETURN_IF_ERROR(SubscribeTo<samara::turntable_command_t>(
        channels::kTurntableCommand, [this](const samara::turntable_command_t& m) {
          if (!AdmitCommand(m, turntable_auth, &summary->turntable_commands)) return;
          if (shutting_down || !std::isfinite(m.rate_rad_per_s)) {
            ++summary->commands_rejected;
            return;
          }
          if (!turntable_watchdog.Offer(m.rate_rad_per_s, m.utime, drivers::HostUtimeNow(), NowUtime()).ok()) {
            ++summary->commands_rejected;
          }
        }));
    SAMARA_RETURN_IF_ERROR(SubscribeTo<samara::supply_command_t>(
        channels::kSupplyCommand, [this](const samara::supply_command_t& m) {
          if (!AdmitCommand(m, supply_auth, &summary->supply_commands)) return;
          SupplySetpoint sp{m.channel, m.voltage_V, m.current_limit_A, m.output_on != 0};
          const int channels = supply != nullptr ? supply->channel_count() : 0;
          // Switching off is always allowed; anything else is checked whole.
          if (shutting_down || (m.output_on && !CheckSupplySetpoint(sp, rig.limits, channels).ok())) {
            ++summary->commands_rejected;
            return;
          }
          if (!supply_watchdog.Offer(sp, m.utime, drivers::HostUtimeNow(), NowUtime()).ok()) {
            ++summary->commands_rejected;
          }
        }));
    return Status::Ok();
  }

  // A `samara log` recording this rig whose recording failed: the run's
  // data are no longer kept, so the run ends as a fault at the next tick
  // and the rig is stopped safely. The message is not authenticated, and
  // need not be: all a forged one can do is stop the rig, the safe
  // direction. One naming another session (another rig's logger) is not
  // ours to act on; 0 is a logger that had not heard a session yet.
  Status SubscribeLoggerStatus() {
    return SubscribeTo<samara::logger_status_t>(
        channels::kLoggerStatus, [this](const samara::logger_status_t& m) {
          if (logger_failed || shutting_down) return;
          if (m.session_id != 0 && m.session_id != session_msg.session_id) return;
          logger_failed = true;
          const std::string why = fmt::format("logger on {} (pid {}): recording {} failed: {}",
                                              m.hostname, m.pid, m.file, m.error);
          summary->faults.push_back(why);
          Log(why);
          fault_ends_run = true;
        });
  }
  bool logger_failed = false;

  void RunExperiment() {
    if (!experiment || shutting_down) return;
    std::optional<ExperimentPhase> began = experiment->Update(now_us);
    if (began) {
      const Experiment& e = experiment->experiment();
      // Every marker travels with its session, so a log cut anywhere
      // still says whose markers these are.
      PublishSession(true);
      samara::run_marker_t m;
      m.utime = m.receive_utime = NowUtime();
      m.session_id = session_msg.session_id;
      m.planned_duration_s = began->phase == samara::run_marker_t::PHASE_DONE ? 0.0 : began->duration_s;
      m.planned_steps = experiment->planned_steps();
      m.step = began->step;
      m.kind = e.kind;
      m.config = e.config;
      m.wing = e.wing;
      m.beta_deg = e.beta_deg;
      m.setpoint_rate_rad_per_s = began->rate_rad_per_s;
      m.setpoint_voltage_V = began->voltage_V.value_or(std::numeric_limits<double>::quiet_NaN());
      m.phase = began->phase;
      m.settled = began->phase == samara::run_marker_t::PHASE_MEASURE ? began->settled : 0;
      m.settle_time_s = began->phase == samara::run_marker_t::PHASE_MEASURE
                            ? began->settle_time_s
                            : std::numeric_limits<double>::quiet_NaN();
      if (began->phase == samara::run_marker_t::PHASE_SETTLE && experiment->judging()) {
        // Open-ended: it lasts until the data settle, at most the timeout.
        m.planned_duration_s = std::max(began->duration_s, e.settle.detect ? e.settle.timeout_s : began->duration_s);
      }
      Publish(channels::kRunMarker, m);
      live.phase = began->phase;
      live.step = began->step;
      live.phase_planned_s = m.planned_duration_s;
      if (options.observer != nullptr) options.observer->OnMarker(m);
      if (began->phase == samara::run_marker_t::PHASE_MEASURE && began->settled == samara::run_marker_t::SETTLED_TIMED_OUT) {
        Log(fmt::format("step {}: not settled within {} s ({}); the window begins unsettled", began->step,
                        e.settle.timeout_s, experiment->judge() != nullptr ? experiment->judge()->Describe() : ""));
      }
      static const char* kNames[] = {"rest", "settle", "measure", "done"};
      if (options.log_phases) Log(fmt::format("t={:.2f} s: step {} {} (rate {} rad/s{})", now_us * 1e-6, began->step, kNames[began->phase & 3],
                      began->rate_rad_per_s, began->voltage_V ? fmt::format(", {} V", *began->voltage_V) : ""));
      if (began->bias_at_start && ft_pump) ft_pump->RequestBias();
    }
    if (experiment->done()) {
      summary->experiment_done = true;
      return;
    }
    const ExperimentPhase* p = experiment->current();
    const int64_t host_now = drivers::HostUtimeNow();
    if (turntable != nullptr) {
      Status s = turntable_watchdog.Offer(p->rate_rad_per_s, host_now, host_now, NowUtime());
      (void)s;
    }
    if (supply != nullptr) {
      const Experiment& e = experiment->experiment();
      SupplySetpoint sp{e.supply_channel, p->voltage_V.value_or(0.0), e.current_limit_A, p->voltage_V.has_value()};
      Status s = supply_watchdog.Offer(sp, host_now, host_now, NowUtime());
      (void)s;
    }
  }

  void ControlTurntable(double dt_s) {
    if (turntable == nullptr) return;
    uint32_t watchdog_flag = 0;
    double target = 0.0;
    std::optional<double> cmd = turntable_watchdog.Current(NowUtime());
    if (!shutting_down && cmd) {
      target = *cmd;
    } else if (turntable_watchdog.expired()) {
      watchdog_flag = drivers::kTurntableFaultWatchdog;
    }
    (void)guard.SetTarget(target);  // finite by construction
    const double wire = guard.Step(dt_s);
    if (turntable->state() == LifecycleState::kActive) {
      Status s = turntable->CommandRate(wire);
      if (!s.ok()) {
        turntable->Fault(s);
        Log(fmt::format("{}: fault: {}", turntable_spec->name, s.message()));
      }
    }
    if (now_us < next_turntable_publish_us && !shutting_down) return;
    next_turntable_publish_us = now_us + static_cast<int64_t>(1e6 / turntable_spec->publish_rate_Hz);
    Result<drivers::TurntableState> st = turntable->ReadState();
    if (st.ok() && !(std::isfinite(st->rate_rad_per_s) && std::isfinite(st->angle_rad))) {
      // A garbled reading is a failed one: never published, never read as 0.
      st = Result<drivers::TurntableState>(InvalidArgumentError(turntable_spec->name + ": non-finite feedback"));
    }
    if (!st.ok()) {
      if (++turntable_feedback_failures >= 3 && turntable->state() == LifecycleState::kActive) {
        turntable->Fault(st.status());
        Log(fmt::format("{}: fault: {}", turntable_spec->name, st.status().message()));
      }
      return;
    }
    turntable_feedback_failures = 0;
    drivers::TurntableState state = *st;
    if ((state.fault_flags & drivers::kTurntableFaultDevice) &&
        turntable->state() == LifecycleState::kActive) {
      // The servo says it no longer obeys: a fault, not only a flag.
      turntable->Fault(
          FailedPreconditionError(turntable_spec->name + ": the drive reports a device fault"));
      Log(fmt::format("{}: fault: {}", turntable_spec->name, turntable->last_fault().message()));
    }
    if (turntable->state() == LifecycleState::kActive) CheckRateTrip(state.rate_rad_per_s, wire);
    last_measured_rate = state.rate_rad_per_s;
    live.rate_rad_per_s = state.rate_rad_per_s;
    if (experiment && experiment->judging()) experiment->judge()->AddRate(now_us, state.rate_rad_per_s);
    state.commanded_rate_rad_per_s = turntable->state() == LifecycleState::kActive ? wire : 0.0;
    state.fault_flags |= guard.fault_flags() | watchdog_flag;
    if (turntable->state() == LifecycleState::kFault) state.fault_flags |= drivers::kTurntableFaultDevice;
    ToLcm(state, &turntable_msg);
    Publish(ch_turntable, turntable_msg);
  }

  void SupplyOff() {
    if (supply == nullptr || supply->state() == LifecycleState::kUnconfigured) return;
    Status s = supply->SetOutput(false);
    if (!s.ok()) {
      supply->Fault(s);
      Log(fmt::format("{}: fault: {}", supply_spec->name, s.message()));
    }
    supply_applied.reset();
    supply_output_known_off = true;
  }

  void ControlSupply(bool force_publish) {
    if (supply == nullptr) return;
    if (threaded_supply != nullptr && supply->state() == LifecycleState::kActive) {
      // A setpoint the worker could not apply faults the supply this tick.
      if (Status h = threaded_supply->health(); !h.ok()) {
        supply->Fault(h);
        Log(fmt::format("{}: fault: {}", supply_spec->name, h.message()));
      }
    }
    std::optional<SupplySetpoint> want = shutting_down ? std::nullopt : supply_watchdog.Current(NowUtime());
    if (!want || !want->output_on) {
      if (!supply_output_known_off) SupplyOff();
    } else if (supply->state() == LifecycleState::kActive) {
      const SupplySetpoint& w = *want;
      const bool same = supply_applied && supply_applied->channel == w.channel &&
                        supply_applied->voltage_V == w.voltage_V &&
                        supply_applied->current_limit_A == w.current_limit_A;
      if (!same) {
        // Checked again right before the wire, whatever path it came by.
        Status s = CheckSupplySetpoint(w, rig.limits, supply->channel_count());
        if (s.ok()) s = supply->SetCurrentLimit(w.channel, w.current_limit_A);
        if (s.ok()) s = supply->SetVoltage(w.channel, w.voltage_V);
        if (s.ok()) s = supply->SetOutput(true);
        if (!s.ok()) {
          supply->Fault(s);
          Log(fmt::format("{}: fault: {}", supply_spec->name, s.message()));
        } else {
          supply_applied = w;
          supply_output_known_off = false;
        }
      }
    }
    if (now_us < next_supply_publish_us && !force_publish) return;
    next_supply_publish_us = now_us + static_cast<int64_t>(1e6 / supply_spec->publish_rate_Hz);
    for (int ch = 1; ch <= supply->channel_count(); ++ch) {
      Result<drivers::SupplyChannelState> st = supply->ReadChannel(ch);
      if (!st.ok()) {
        if (st.status().code() != StatusCode::kOutOfRange && supply->state() == LifecycleState::kActive) {
          supply->Fault(st.status());
          Log(fmt::format("{}: fault: {}", supply_spec->name, st.status().message()));
        }
        return;
      }
      ToLcm(*st, &supply_msg);
      Publish(ch_supply, supply_msg);
      CheckSupplyTrips(*st);
      if (power_pump == nullptr && experiment != nullptr && ch == experiment->experiment().supply_channel) {
        live.voltage_V = st->measured_voltage_V;
        live.current_A = st->measured_current_A;
        live.power_W = st->measured_voltage_V * st->measured_current_A;
        if (experiment->judging()) experiment->judge()->AddCurrent(now_us, st->measured_current_A);
      }
    }
  }

  // A sample's time on the runtime clock (its utime less the clock's epoch).
  int64_t RuntimeUs(int64_t sample_utime) const { return sample_utime - (NowUtime() - now_us); }

  void PublishSensors() {
    SettleJudge* judge = experiment && experiment->judging() ? experiment->judge() : nullptr;
    // Nothing turns on a rig without a turntable (a motor bench).
    if (judge != nullptr && turntable == nullptr) judge->AddRate(now_us, 0.0);
    if (ft_pump) {
      const std::vector<drivers::ForceTorqueSample>& batch = ft_pump->Collect(now_us);
      for (const drivers::ForceTorqueSample& s : batch) {
        ToLcm(s, &ft_msg);
        Publish(ch_ft, ft_msg);
        CheckCellTrips(s);
        if (judge != nullptr) {
          judge->AddWrench(RuntimeUs(s.time.sample_utime), {s.force_N[0], s.force_N[1], s.force_N[2], s.torque_Nm[0],
                                                            s.torque_Nm[1], s.torque_Nm[2]});
        }
      }
      if (!batch.empty()) {
        live.have_wrench = true;
        for (int i = 0; i < 3; ++i) {
          live.force_N[i] = batch.back().force_N[i];
          live.torque_Nm[i] = batch.back().torque_Nm[i];
        }
      }
    }
    if (power_pump) {
      for (const drivers::PowerSample& s : power_pump->Collect(now_us)) {
        ToLcm(s, &power_msg);
        Publish(ch_power, power_msg);
        CheckPowerTrip(s);
        live.voltage_V = s.voltage_V;
        live.current_A = s.current_A;
        live.power_W = s.voltage_V * s.current_A;
        if (judge != nullptr) judge->AddCurrent(RuntimeUs(s.time.sample_utime), s.current_A);
      }
    }
    if (tach_pump) {
      for (const drivers::TachometerSample& s : tach_pump->Collect(now_us)) {
        ToLcm(s, &tach_msg);
        Publish(ch_tach, tach_msg);
      }
    }
  }

  DeviceSnapshot Snapshot(DeviceSlot& slot) {
    if (ft_pump && slot.device.get() == ft) return ft_pump->snapshot();
    if (power_pump && slot.device.get() == power) return power_pump->snapshot();
    if (tach_pump && slot.device.get() == tach) return tach_pump->snapshot();
    DeviceSnapshot s;
    s.state = slot.device->state();
    s.counters = slot.device->counters();
    if (!slot.device->last_fault().ok()) s.last_fault = slot.device->last_fault().message();
    return s;
  }

  void PublishStatus(bool force) {
    const bool periodic = force || now_us >= next_status_publish_us;
    if (periodic) next_status_publish_us = now_us + 1000000;
    for (size_t i = 0; i < slots.size(); ++i) {
      DeviceSnapshot s = Snapshot(slots[i]);
      const bool changed = s.state != last_snapshots[i].state || s.last_fault != last_snapshots[i].last_fault;
      if (!periodic && !changed) continue;
      if (changed && s.state == LifecycleState::kFault) {
        summary->faults.push_back(slots[i].spec.name + ": " + s.last_fault);
        Log(fmt::format("{}: fault: {}", slots[i].spec.name, s.last_fault));
        // A schedule's data are useless once a device faulted, and a rig
        // whose turntable or supply no longer obeys must not run on.
        // Without a schedule a sensor fault is reported and the commander
        // decides; the other devices continue.
        const bool actuator = slots[i].spec.kind == DeviceKind::kTurntable || slots[i].spec.kind == DeviceKind::kSupply;
        if (!shutting_down && (actuator || (experiment && !experiment->done()))) fault_ends_run = true;
      }
      last_snapshots[i] = s;
      samara::device_status_t m;
      m.utime = NowUtime();
      m.device = slots[i].spec.name;
      m.backend_uri = slots[i].spec.uri;
      m.lifecycle_state = static_cast<int8_t>(s.state);
      m.samples = static_cast<int64_t>(s.counters.samples);
      m.dropped = static_cast<int64_t>(s.counters.dropped);
      m.malformed = static_cast<int64_t>(s.counters.malformed);
      m.timeouts = static_cast<int64_t>(s.counters.timeouts);
      m.last_fault = s.last_fault;
      Publish(channels::kDeviceStatus, m);
    }
  }

  // Advances the runtime clock one tick, pacing against the wall clock
  // unless the sim runs as fast as possible; LCM is handled meanwhile.
  void AdvanceClock() {
    ++tick_index;
    const int64_t target_us = tick_index * tick_us;
    if (sim_rig && time_scale == 0.0) {
      DrainBus(0);
    } else {
      const double scale = sim_rig ? time_scale : 1.0;
      const int64_t wall_deadline = start_steady_us + static_cast<int64_t>(target_us / scale);
      for (;;) {
        const int64_t left_us = wall_deadline - SteadyUs();
        if (left_us <= 0) break;
        DrainBus(static_cast<int>(std::max<int64_t>(1, left_us / 1000)));
      }
      DrainBus(0);
    }
    const int64_t before_us = now_us;
    if (sim_rig) {
      sim_rig->AdvanceTo(target_us);
      now_us = target_us;
    } else {
      now_us = SteadyUs() - start_steady_us;
      // After a stall (a slow instrument query) skip the missed ticks
      // rather than running them back to back.
      tick_index = std::max(tick_index, now_us / tick_us);
    }
    last_dt_s = (now_us - before_us) * 1e-6;
  }

  // Handles queued messages; with a timeout, waits for the first.
  void DrainBus(int timeout_ms) {
    Result<int> n = bus->HandleFor(timeout_ms);
    for (int i = 0; i < 10000 && n.ok() && *n > 0; ++i) n = bus->HandleFor(0);
  }

  void Observe() {
    if (options.observer == nullptr) return;
    live.t_us = now_us;
    live.stopping = shutting_down;
    if (experiment) {
      live.planned_steps = experiment->planned_steps();
      live.phase_elapsed_s = (now_us - experiment->phase_start_us()) * 1e-6;
    }
    options.observer->OnTick(live);
  }

  void Tick(double dt_s) {
    RunExperiment();
    ControlTurntable(dt_s);
    ControlSupply(false);
    PublishSensors();
    PublishStatus(false);
    PublishSession(false);
    Observe();
  }
};

uint64_t CommandCounts::refused_total() const {
  uint64_t n = 0;
  for (uint64_t r : refused) n += r;
  return n;
}

Status CheckExternalControl(const RigFile& rig, bool requested) {
  if (rig.control.external && !requested) {
    return FailedPreconditionError(
        rig.control.where +
        "control.external = true, but --external-control was not given; external "
        "control takes both the rig file and the command line");
  }
  if (!rig.control.external && requested) {
    return FailedPreconditionError(
        "--external-control was given, but " + rig.source +
        " has no [control] external = true (with key_file); external control takes "
        "both the rig file and the command line");
  }
  return Status::Ok();
}

Runtime::Runtime(RigFile rig) : rig_(std::move(rig)) {}
Runtime::~Runtime() = default;

Result<std::unique_ptr<Runtime>> Runtime::Create(RigFile rig, const BackendRegistry& registry, bus::LcmBus* bus,
                                                 RuntimeOptions options) {
  if (bus == nullptr || !bus->ok()) {
    return bus == nullptr ? InvalidArgumentError("no LCM bus") : bus->status();
  }
  if (!(options.control_rate_Hz > 0.0 && options.control_rate_Hz <= 1000.0)) {
    return OutOfRangeError("control rate must be in (0, 1000] Hz");
  }
  if (options.time_scale && !(*options.time_scale >= 0.0 && std::isfinite(*options.time_scale))) {
    return OutOfRangeError("time scale must be >= 0 (0 = as fast as possible)");
  }
  SAMARA_RETURN_IF_ERROR(CheckOdriveWatchdogOptIn(rig, options.allow_odrive_watchdog_off));
  std::unique_ptr<Runtime> rt(new Runtime(std::move(rig)));
  rt->impl_ = std::make_unique<Impl>(rt->rig_, bus, options, &rt->summary_);
  if (!rt->rig_.sim && options.time_scale && *options.time_scale != 1.0) {
    return InvalidArgumentError("--time-scale applies to sim:// rigs only; " + rt->rig_.source + " drives real devices");
  }
  SAMARA_RETURN_IF_ERROR(CheckExternalControl(rt->rig_, options.external_control));
  if (options.external_control) {
    Result<bus::CommandKey> key = bus::CommandKey::Load(rt->rig_.control.key_file);
    if (!key.ok())
      return Status(key.status().code(), rt->rig_.control.key_file_where + key.status().message());
    rt->impl_->command_key = std::move(*key);
  }
  SAMARA_RETURN_IF_ERROR(rt->impl_->Build(registry));
  return rt;
}

Status CheckOdriveWatchdogOptIn(const RigFile& rig, bool allowed) {
  for (const DeviceSpec& spec : rig.devices) {
    if (spec.kind != DeviceKind::kTurntable || spec.scheme != "odrive") continue;
    Result<std::string> why = drivers::odrive::DeviceWatchdogOffReason(spec.uri, spec.settings);
    if (!why.ok() || why->empty() || allowed) continue;  // a parse error is the backend's to report
    return FailedPreconditionError(fmt::format(
        "{}device '{}' ({}): {}, so the turntable would keep spinning if this process died; "
        "nothing was moved. Arm the device watchdog (watchdog_timeout_s > 0 on 0.5.x firmware), "
        "or pass {} to run it on the host watchdog alone",
        spec.where, spec.name, spec.uri, *why, drivers::odrive::kAllowWatchdogOffFlag));
  }
  return Status::Ok();
}

const char* EndReasonName(EndReason reason) {
  switch (reason) {
    case EndReason::kCompleted: return "completed";
    case EndReason::kDuration: return "duration";
    case EndReason::kStopRequested: return "stop requested";
    case EndReason::kDeviceFault: return "device fault";
  }
  return "unknown";
}

Status Runtime::ClaimUrl(const std::atomic<bool>* stop_requested) {
  Impl& m = *impl_;
  PresenceOptions p;
  p.window_s = m.options.presence_window_s;
  p.own_session_id = m.session_msg.session_id;
  p.stop_requested = stop_requested;
  Status s = CheckUrlIsFree(m.bus, p);
  if (!s.ok() && s.code() == StatusCode::kFailedPrecondition && m.options.allow_shared_url) {
    m.Log("sharing the URL as asked (--allow-shared-url): " + s.message());
    s = Status::Ok();
  }
  url_claimed_ = s.ok();
  return s;
}

Status Runtime::Run(const std::atomic<bool>* stop_requested, const std::atomic<int>* stop_signal) {
  Impl& m = *impl_;
  auto stop_asked = [&] { return stop_requested != nullptr && stop_requested->load(); };
  auto note_stop = [&] {
    summary_.end_reason = EndReason::kStopRequested;
    summary_.stop_signal = stop_signal != nullptr ? stop_signal->load() : 0;
  };
  if (!url_claimed_ && !m.options.url_claimed) SAMARA_RETURN_IF_ERROR(ClaimUrl(stop_requested));
  if (m.experiment) summary_.planned_steps = m.experiment->planned_steps();
  if (stop_asked()) {
    // Nothing was configured: nothing to make safe.
    note_stop();
    m.Log("stop requested before the devices started: nothing was started");
    return Status::Ok();
  }
  SAMARA_RETURN_IF_ERROR(m.Subscribe());
  SAMARA_RETURN_IF_ERROR(m.SubscribeLoggerStatus());
  m.PublishSession(true);  // a rig that is starting is already there
  SAMARA_RETURN_IF_ERROR(m.StartDevices());
  if (m.options.log_phases) m.Log(fmt::format("rig '{}' running ({} devices{}), session {:016x}", rig_.name, m.slots.size(),
                    m.sim_rig ? (m.time_scale == 0.0 ? ", sim as fast as possible"
                                                     : fmt::format(", sim at {}x", m.time_scale))
                              : "",
                    m.session_msg.session_id));
  m.PublishSession(true);
  m.PublishStatus(true);
  summary_.start_utime = m.NowUtime();
  const int64_t duration_us = m.options.duration_s ? static_cast<int64_t>(*m.options.duration_s * 1e6)
                                                   : std::numeric_limits<int64_t>::max();
  const char* why = "stop requested";
  for (;;) {
    if (stop_asked()) {
      note_stop();
      break;
    }
    if (m.now_us >= duration_us) {
      why = "duration reached";
      summary_.end_reason = EndReason::kDuration;
      break;
    }
    // A fault in the schedule's last tick still ends the run as a fault.
    if (m.fault_ends_run) {
      why = m.experiment ? "device fault: experiment stopped" : "device fault";
      summary_.end_reason = EndReason::kDeviceFault;
      break;
    }
    if (summary_.experiment_done) {
      why = "experiment done";
      summary_.end_reason = EndReason::kCompleted;
      break;
    }
    m.AdvanceClock();
    m.Tick(m.last_dt_s);
  }
  if (m.experiment) {
    summary_.steps_complete = m.experiment->steps_complete();
    const ExperimentPhase* p = m.experiment->current();
    const ExperimentPhase& at = p != nullptr ? *p : m.experiment->phases().back();
    summary_.step_reached = at.step;
    summary_.phase_reached = p != nullptr ? at.phase : samara::run_marker_t::PHASE_DONE;
    summary_.steps_unsettled = m.experiment->steps_unsettled();
  }
  if (m.options.log_phases || summary_.end_reason == EndReason::kDeviceFault) m.Log(fmt::format("{} at t={:.2f} s: ramping the turntable to zero, supply off", why, m.now_us * 1e-6));

  // Safe stop: supply off at once, the turntable ramped down at the
  // acceleration limit while every sensor keeps publishing.
  m.shutting_down = true;
  m.turntable_watchdog.Clear();
  m.supply_watchdog.Clear();
  m.SupplyOff();
  const double ramp_s = std::abs(m.guard.wire_rad_per_s()) / rig_.limits.max_turntable_accel_rad_per_s2;
  const int64_t give_up_us = m.now_us + static_cast<int64_t>((ramp_s + 5.0) * 1e6);
  while (m.turntable != nullptr && m.now_us < give_up_us) {
    const bool ramped = m.guard.wire_rad_per_s() == 0.0;
    if (ramped && std::abs(m.last_measured_rate) < 0.05) break;
    // A faulted turntable that still answers is watched while its own ramp
    // (SetDeviceRampLimit) brings it down.
    if (m.turntable->state() != LifecycleState::kActive &&
        (m.turntable->state() != LifecycleState::kFault || m.turntable_feedback_failures > 0)) {
      break;
    }
    m.AdvanceClock();
    m.ControlTurntable(m.last_dt_s);
    m.ControlSupply(false);
    m.PublishSensors();
    m.PublishStatus(false);
    m.PublishSession(false);
    m.Observe();
  }
  // The last word on the bus is the safe state.
  m.ControlTurntable(0.0);
  m.ControlSupply(true);
  m.PublishSensors();
  m.StopDevices();
  m.PublishStatus(true);
  // After the last status, so that its sample counts are what was published.
  m.ConfirmSafeState();
  m.Unsubscribe();
  summary_.runtime_s = m.now_us * 1e-6;
  summary_.end_utime = m.NowUtime();
  summary_.wall_s = (SteadyUs() - m.start_steady_us) * 1e-6;
  if (m.options.log_phases) m.Log(fmt::format("stopped after {:.2f} s ({:.2f} s wall), {} messages published, {} commands rejected",
                    summary_.runtime_s, summary_.wall_s, summary_.published, summary_.commands_rejected));
  m.ReportCommands();
  return Status::Ok();
}

}  // namespace samara::runtime
