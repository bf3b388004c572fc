#include "drivers/sim/sim_devices.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <type_traits>
#include <vector>

#include "drivers/common/toml_settings.h"

namespace samara::sim {
namespace {

using drivers::DeviceCounters;
using drivers::ForceTorqueSample;
using drivers::PowerSample;
using drivers::TachometerSample;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct FaultSettings {
  int64_t stop_after_reads = 0;
  int64_t nan_every = 0;
  int64_t dropout_every = 0;
  // From fault_at_s on the simulated clock, the device misbehaves as its
  // kind's keys say (fault_current_A, fault_force_N, fault_torque_Nm,
  // fault_stall); never without fault_at_s.
  std::optional<double> at_s;
  std::optional<double> current_A;
  double force_N = 0.0;
  double torque_Nm = 0.0;
  bool stall = false;
  bool Due(const SimRig& rig) const { return at_s && rig.now_s() >= *at_s; }
};

Result<FaultSettings> ReadFaults(const SettingsReader& s) {
  FaultSettings f;
  constexpr int64_t kMax = std::numeric_limits<int32_t>::max();
  for (auto [key, out] : {std::pair<std::string_view, int64_t*>{"fault_stop_after_reads", &f.stop_after_reads},
                          {"fault_nan_every", &f.nan_every},
                          {"fault_dropout_every", &f.dropout_every}}) {
    Result<int64_t> v = s.Int(key, 0, 0, kMax);
    if (!v.ok()) return v.status();
    *out = *v;
  }
  SAMARA_ASSIGN_OR_RETURN(f.at_s, s.OptionalDouble("fault_at_s"));
  if (f.at_s && !(*f.at_s >= 0.0))
    return OutOfRangeError(s.Where("fault_at_s") + ": must be >= 0 s");
  return f;
}

// The injected misbehaviour a kind understands: `keys` of fault_current_A,
// fault_force_N, fault_torque_Nm, fault_stall. Each needs fault_at_s.
Status ReadInjectedFaults(const SettingsReader& s, std::initializer_list<std::string_view> keys,
                          FaultSettings* f) {
  for (std::string_view key : keys) {
    if (!s.Has(key)) continue;
    if (!f->at_s)
      return InvalidArgumentError(s.Where(key) +
                                  ": needs fault_at_s (when it begins, simulated s)");
    if (key == "fault_current_A") {
      SAMARA_ASSIGN_OR_RETURN(f->current_A, s.OptionalDouble(key));
    } else if (key == "fault_force_N") {
      SAMARA_ASSIGN_OR_RETURN(f->force_N, s.Double(key, 0.0));
    } else if (key == "fault_torque_Nm") {
      SAMARA_ASSIGN_OR_RETURN(f->torque_Nm, s.Double(key, 0.0));
    } else if (key == "fault_stall") {
      SAMARA_ASSIGN_OR_RETURN(f->stall, s.Bool(key, false));
    }
  }
  return Status::Ok();
}

Result<double> ReadRate(const SettingsReader& s, double fallback, double max_Hz) {
  Result<double> r = s.PositiveDouble("rate_Hz", fallback);
  if (!r.ok()) return r;
  if (*r > max_Hz) return OutOfRangeError(s.Where("rate_Hz") + fmt::format(": at most {} Hz", max_Hz));
  return r;
}

// Fixed-capacity FIFO that overwrites the oldest sample when full, like a
// socket buffer that nobody drains; no allocation after construction.
template <typename T>
class SampleRing {
 public:
  explicit SampleRing(size_t capacity) : buf_(capacity) {}
  // Returns false when the oldest sample had to be dropped.
  bool Push(const T& v) {
    bool kept = true;
    if (size_ == buf_.size()) {
      head_ = (head_ + 1) % buf_.size();
      --size_;
      kept = false;
    }
    buf_[(head_ + size_) % buf_.size()] = v;
    ++size_;
    return kept;
  }
  size_t PopAllInto(std::vector<T>* out) {
    const size_t n = size_;
    for (size_t i = 0; i < n; ++i) out->push_back(buf_[(head_ + i) % buf_.size()]);
    head_ = size_ = 0;
    return n;
  }
  void Clear() { head_ = size_ = 0; }

 private:
  std::vector<T> buf_;
  size_t head_ = 0;
  size_t size_ = 0;
};

// Shared by the streaming sensors: a stream on the rig, a ring, faults.
template <typename Base, typename Sample>
class SimStreamingSensor : public Base, protected SimStream {
 public:
  SimStreamingSensor(SimRig* rig, std::string name, double rate_Hz, size_t capacity, FaultSettings faults)
      : Base(name), rig_(rig), rate_Hz_(rate_Hz), ring_(capacity), faults_(faults),
        gen_(rig->MakeGenerator(name)) {}
  ~SimStreamingSensor() override { rig_->RemoveStream(this); }

  Status Read(std::chrono::microseconds /*timeout*/, std::vector<Sample>* out) override {
    if (!this->active()) return FailedPreconditionError(this->name() + ": read while not active");
    ++reads_;
    if (faults_.stop_after_reads > 0 && reads_ > static_cast<uint64_t>(faults_.stop_after_reads)) {
      ++counters_.timeouts;
      return DeadlineExceededError(this->name() + ": no sample (device stopped answering)");
    }
    const size_t first = out->size();
    if (ring_.PopAllInto(out) == 0) {
      return DeadlineExceededError(this->name() + ": no sample due yet");
    }
    const int64_t now = rig_->NowUtime();
    for (size_t i = first; i < out->size(); ++i) (*out)[i].time.receive_utime = now;
    counters_.samples += out->size() - first;
    return Status::Ok();
  }
  DeviceCounters counters() const override { return counters_; }

 protected:
  Status OnConfigure() override { return Status::Ok(); }
  Status OnStart() override {
    rig_->RemoveStream(this);
    ring_.Clear();
    rig_->AddStream(this, rate_Hz_);
    return Status::Ok();
  }
  Status OnStop() override {
    rig_->RemoveStream(this);
    return Status::Ok();
  }
  // Returns true when the sample with this counter is to be lost.
  bool DropThis(uint64_t k) {
    if (faults_.dropout_every > 0 && k % faults_.dropout_every == 0) {
      ++counters_.dropped;
      return true;
    }
    return false;
  }
  bool NanThis(uint64_t k) const { return faults_.nan_every > 0 && k % faults_.nan_every == 0; }
  void Push(const Sample& s) {
    if (!ring_.Push(s)) ++counters_.dropped;
  }
  double Gauss(double sigma) { return sigma > 0.0 ? sigma * normal_(gen_) : 0.0; }

  SimRig* rig_;
  double rate_Hz_;
  SampleRing<Sample> ring_;
  FaultSettings faults_;
  std::mt19937_64 gen_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  DeviceCounters counters_;
  uint64_t reads_ = 0;
  uint64_t emitted_ = 0;
};

class SimForceTorque final : public SimStreamingSensor<drivers::ForceTorqueSensor, ForceTorqueSample> {
 public:
  using SimStreamingSensor::SimStreamingSensor;
  void set_rated_range(const std::array<double, 6>& r) { rated_ = r; }
  std::optional<std::array<double, 6>> RatedRange() const override { return rated_; }
  Status Bias() override {
    if (this->state() == drivers::LifecycleState::kFault) return FailedPreconditionError(name() + ": bias in fault");
    rig_->BiasCell();
    return Status::Ok();
  }

 private:
  void Emit(int64_t t_us) override {
    const uint64_t k = ++emitted_;
    if (DropThis(k)) return;
    ForceTorqueSample s;
    s.time.sample_utime = rig_->ToUtime(t_us);
    s.sequence = static_cast<uint32_t>(k);
    s.ft_sequence = static_cast<uint32_t>(k);
    const std::array<double, 6> w = rig_->CellReading();
    const SimParams& p = rig_->params();
    const bool nan = NanThis(k);
    for (int i = 0; i < 3; ++i) s.force_N[i] = nan ? kNaN : w[i] + Gauss(p.force_noise_N);
    for (int i = 0; i < 3; ++i) s.torque_Nm[i] = nan ? kNaN : w[3 + i] + Gauss(p.torque_noise_Nm);
    if (faults_.Due(*rig_)) {  // a load spike on the cell's z axis
      s.force_N[2] += faults_.force_N;
      s.torque_Nm[2] += faults_.torque_Nm;
    }
    Push(s);
  }
  std::array<double, 6> rated_{};
};

class SimPower final : public SimStreamingSensor<drivers::PowerSensor, PowerSample> {
 public:
  using SimStreamingSensor::SimStreamingSensor;

 private:
  void Emit(int64_t t_us) override {
    const uint64_t k = ++emitted_;
    if (DropThis(k)) return;
    const SimParams& p = rig_->params();
    PowerSample s;
    s.time.sample_utime = rig_->ToUtime(t_us);
    s.sequence = static_cast<uint32_t>(k);
    const double v = rig_->OutputVoltage(p.motor_channel);
    const double i = rig_->OutputCurrent(p.motor_channel);
    const bool nan = NanThis(k);
    s.voltage_V = nan ? kNaN : v + Gauss(p.power_voltage_noise_V);
    s.current_A = nan ? kNaN : i + Gauss(p.power_current_noise_rel * std::abs(i) + p.power_current_noise_A);
    if (faults_.Due(*rig_) && faults_.current_A) s.current_A = *faults_.current_A;
    Push(s);
  }
};

class SimTach final : public SimStreamingSensor<drivers::Tachometer, TachometerSample> {
 public:
  using SimStreamingSensor::SimStreamingSensor;

 private:
  void Emit(int64_t t_us) override {
    const uint64_t k = ++emitted_;
    if (DropThis(k)) return;
    TachometerSample s;
    s.time.sample_utime = rig_->ToUtime(t_us);
    const double w = rig_->motor_omega_rad_per_s() + Gauss(rig_->params().tach_noise_rad_per_s);
    // An optical tachometer shows a speed magnitude.
    s.omega_rad_per_s = NanThis(k) ? kNaN : std::max(0.0, w);
    Push(s);
  }
};

class SimTurntable final : public drivers::TurntableDriver {
 public:
  SimTurntable(SimRig* rig, std::string name, FaultSettings faults)
      : TurntableDriver(name), rig_(rig), faults_(faults), gen_(rig->MakeGenerator(name)) {}

  Status CommandRate(double rate_rad_per_s) override {
    if (!active()) return FailedPreconditionError(name() + ": command while not active");
    if (!std::isfinite(rate_rad_per_s)) return InvalidArgumentError(name() + ": rate is not finite");
    rig_->CommandTurntable(rate_rad_per_s);
    return Status::Ok();
  }
  // The servo's own ramp, used when its stop comes from a fault.
  void SetDeviceRampLimit(double rad_per_s2) override { ramp_rad_per_s2_ = rad_per_s2; }
  Result<drivers::TurntableState> ReadState() override {
    if (state() == drivers::LifecycleState::kUnconfigured) return FailedPreconditionError(name() + ": not configured");
    ++reads_;
    if (faults_.stop_after_reads > 0 && reads_ > static_cast<uint64_t>(faults_.stop_after_reads)) {
      ++counters_.timeouts;
      return UnavailableError(name() + ": no feedback (device stopped answering)");
    }
    if (faults_.Due(*rig_) && faults_.stall) rig_->StallTurntable();
    const SimTurntableTruth& t = rig_->turntable();
    drivers::TurntableState s;
    s.time.sample_utime = s.time.receive_utime = rig_->NowUtime();
    s.angle_rad = t.angle_rad;
    const double noise = rig_->params().turntable_rate_noise_rad_per_s;
    s.rate_rad_per_s = t.rate_rad_per_s + (noise > 0.0 ? noise * normal_(gen_) : 0.0);
    if (faults_.nan_every > 0 && reads_ % faults_.nan_every == 0) s.rate_rad_per_s = kNaN;
    s.commanded_rate_rad_per_s = t.commanded_rate_rad_per_s;
    ++counters_.samples;
    return s;
  }
  drivers::DeviceCounters counters() const override { return counters_; }

 protected:
  Status OnConfigure() override { return Status::Ok(); }
  Status OnStart() override {
    rig_->CommandTurntable(0.0);
    return Status::Ok();
  }
  // The servo's own stop: zero setpoint, its speed loop brings it down; a
  // fault's stop ramps the setpoint at the device ramp limit, when set.
  Status OnStop() override {
    if (state() == drivers::LifecycleState::kFault && ramp_rad_per_s2_ > 0.0) {
      rig_->RampTurntableTo(0.0, ramp_rad_per_s2_);
    } else {
      rig_->CommandTurntable(0.0);
    }
    return Status::Ok();
  }

 private:
  SimRig* rig_;
  FaultSettings faults_;
  double ramp_rad_per_s2_ = 0.0;
  std::mt19937_64 gen_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  DeviceCounters counters_;
  uint64_t reads_ = 0;
};

class SimSupply final : public drivers::BenchSupply {
 public:
  // Ranges of the GPD-3303S, which the sim stands in for: 3.2 A a
  // channel, 6.4 A with its two channels in parallel (max_current_A).
  static constexpr double kMaxVoltageV = 32.0;
  static constexpr double kMaxCurrentA = 3.2;
  static constexpr double kMaxParallelCurrentA = 6.4;

  SimSupply(SimRig* rig, std::string name, int channels, double max_current_A, FaultSettings faults)
      : BenchSupply(name), rig_(rig), channels_(channels), max_current_A_(max_current_A), faults_(faults) {}

  Result<std::string> Identify() override { return std::string("SIM,GPD-3303S,SN:SIM0001,V1.00"); }
  Status SetVoltage(int channel, double voltage_V) override {
    SAMARA_RETURN_IF_ERROR(CheckWrite(channel));
    if (!(voltage_V >= 0.0 && voltage_V <= kMaxVoltageV)) {
      return OutOfRangeError(fmt::format("{}: voltage {} V outside 0–{} V", name(), voltage_V, kMaxVoltageV));
    }
    rig_->SetSupplyVoltage(channel, std::round(voltage_V * 1000.0) / 1000.0);  // 1 mV steps
    return Status::Ok();
  }
  Status SetCurrentLimit(int channel, double current_A) override {
    SAMARA_RETURN_IF_ERROR(CheckWrite(channel));
    if (!(current_A >= 0.0 && current_A <= max_current_A_)) {
      return OutOfRangeError(fmt::format("{}: current {} A outside 0–{} A", name(), current_A, max_current_A_));
    }
    rig_->SetSupplyCurrentLimit(channel, std::round(current_A * 1000.0) / 1000.0);
    return Status::Ok();
  }
  Status SetOutput(bool on) override {
    if (on && !active()) return FailedPreconditionError(name() + ": output on while not active");
    rig_->SetSupplyOutput(on);
    return Status::Ok();
  }
  Result<drivers::SupplyChannelState> ReadChannel(int channel) override {
    if (channel < 1 || channel > channels_) return OutOfRangeError(fmt::format("{}: no channel {}", name(), channel));
    ++reads_;
    if (faults_.stop_after_reads > 0 && reads_ > static_cast<uint64_t>(faults_.stop_after_reads)) {
      ++counters_.timeouts;
      return UnavailableError(name() + ": no reply (device stopped answering)");
    }
    drivers::SupplyChannelState s;
    s.time.sample_utime = s.time.receive_utime = rig_->NowUtime();
    s.channel = channel;
    s.set_voltage_V = rig_->supply(channel).set_voltage_V;
    s.set_current_A = rig_->supply(channel).set_current_A;
    s.measured_voltage_V = std::round(rig_->OutputVoltage(channel) * 1000.0) / 1000.0;
    s.measured_current_A = std::round(rig_->OutputCurrent(channel) * 1000.0) / 1000.0;
    if (faults_.Due(*rig_) && faults_.current_A && rig_->output_on())
      s.measured_current_A = *faults_.current_A;
    s.output_on = rig_->output_on();
    ++counters_.samples;
    return s;
  }
  int channel_count() const override { return channels_; }
  drivers::DeviceCounters counters() const override { return counters_; }
  // A supply that stopped answering cannot confirm its outputs either.
  Result<bool> ReadBackOutputsOff() override {
    if (faults_.stop_after_reads > 0 && reads_ > static_cast<uint64_t>(faults_.stop_after_reads)) {
      return UnavailableError(name() + ": no reply (device stopped answering)");
    }
    return !rig_->output_on();
  }

  std::optional<drivers::SupplyChannelRange> ChannelRange(int channel) const override {
    if (channel < 1 || channel > channels_) return std::nullopt;
    return drivers::SupplyChannelRange{"GPD-3303S (sim)",
                                       max_current_A_ > kMaxCurrentA ? "parallel" : "independent",
                                       kMaxVoltageV, max_current_A_, true};
  }

 protected:
  Status OnConfigure() override { return Status::Ok(); }
  Status OnStart() override { return Status::Ok(); }
  Status OnStop() override {
    rig_->SetSupplyOutput(false);
    return Status::Ok();
  }

 private:
  Status CheckWrite(int channel) const {
    if (state() == drivers::LifecycleState::kUnconfigured || state() == drivers::LifecycleState::kFault) {
      return FailedPreconditionError(name() + ": write in state " + drivers::LifecycleStateName(state()));
    }
    if (channel < 1 || channel > channels_) return OutOfRangeError(fmt::format("{}: no channel {}", name(), channel));
    return Status::Ok();
  }

  SimRig* rig_;
  int channels_;
  double max_current_A_;
  FaultSettings faults_;
  DeviceCounters counters_;
  uint64_t reads_ = 0;
};

template <typename Iface, typename Impl>
Result<std::unique_ptr<Iface>> MakeStreaming(SimRig* rig, std::string name,
                                             const toml::table& settings, const std::string& source,
                                             double default_rate, double max_rate,
                                             int64_t default_capacity,
                                             std::initializer_list<std::string_view> injected) {
  SettingsReader s(settings, source, "devices." + name);
  Result<double> rate = ReadRate(s, default_rate, max_rate);
  if (!rate.ok()) return rate.status();
  Result<int64_t> cap = s.Int("queue_capacity", default_capacity, 1, 1 << 22);
  if (!cap.ok()) return cap.status();
  Result<FaultSettings> faults = ReadFaults(s);
  if (!faults.ok()) return faults.status();
  SAMARA_RETURN_IF_ERROR(ReadInjectedFaults(s, injected, &*faults));
  auto device =
      std::make_unique<Impl>(rig, std::move(name), *rate, static_cast<size_t>(*cap), *faults);
  if constexpr (std::is_same_v<Impl, SimForceTorque>) {
    // An ATI Nano25 (SI-125-3) unless the rig says otherwise.
    std::optional<double> fxy, fz, t;
    SAMARA_ASSIGN_OR_RETURN(fxy, s.OptionalDouble("rated_fxy_N"));
    SAMARA_ASSIGN_OR_RETURN(fz, s.OptionalDouble("rated_fz_N"));
    SAMARA_ASSIGN_OR_RETURN(t, s.OptionalDouble("rated_torque_Nm"));
    for (auto [key, v] :
         {std::pair{"rated_fxy_N", fxy}, {"rated_fz_N", fz}, {"rated_torque_Nm", t}}) {
      if (v && !(*v > 0.0)) return OutOfRangeError(s.Where(key) + ": must be > 0");
    }
    device->set_rated_range({fxy.value_or(125.0), fxy.value_or(125.0), fz.value_or(500.0),
                             t.value_or(3.0), t.value_or(3.0), t.value_or(3.0)});
  }
  return std::unique_ptr<Iface>(std::move(device));
}

}  // namespace

Result<std::unique_ptr<drivers::ForceTorqueSensor>> CreateSimForceTorqueSensor(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source) {
  return MakeStreaming<drivers::ForceTorqueSensor, SimForceTorque>(
      rig, std::move(name), settings, source, 1000.0, 7000.0, 16384,
      {"fault_force_N", "fault_torque_Nm"});
}

Result<std::unique_ptr<drivers::PowerSensor>> CreateSimPowerSensor(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source) {
  return MakeStreaming<drivers::PowerSensor, SimPower>(rig, std::move(name), settings, source, 30.0,
                                                       1000.0, 1024, {"fault_current_A"});
}

Result<std::unique_ptr<drivers::Tachometer>> CreateSimTachometer(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source) {
  return MakeStreaming<drivers::Tachometer, SimTach>(rig, std::move(name), settings, source, 2.0,
                                                     100.0, 256, {});
}

Result<std::unique_ptr<drivers::TurntableDriver>> CreateSimTurntable(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source) {
  SettingsReader s(settings, source, "devices." + name);
  Result<FaultSettings> faults = ReadFaults(s);
  if (!faults.ok()) return faults.status();
  SAMARA_RETURN_IF_ERROR(ReadInjectedFaults(s, {"fault_stall"}, &*faults));
  return std::unique_ptr<drivers::TurntableDriver>(std::make_unique<SimTurntable>(rig, std::move(name), *faults));
}

Result<std::unique_ptr<drivers::BenchSupply>> CreateSimSupply(
    SimRig* rig, std::string name, const toml::table& settings, const std::string& source) {
  SettingsReader s(settings, source, "devices." + name);
  Result<FaultSettings> faults = ReadFaults(s);
  if (!faults.ok()) return faults.status();
  SAMARA_RETURN_IF_ERROR(ReadInjectedFaults(s, {"fault_current_A"}, &*faults));
  Result<int64_t> channels = s.Int("channels", 2, 1, SimRig::kSupplyChannels);
  if (!channels.ok()) return channels.status();
  Result<double> max_current = s.PositiveDouble("max_current_A", SimSupply::kMaxCurrentA);
  if (!max_current.ok()) return max_current.status();
  if (*max_current > SimSupply::kMaxParallelCurrentA) {
    return OutOfRangeError(s.Where("max_current_A") + fmt::format(": at most {} A (the GPD-3303S's channels in parallel)",
                                                                  SimSupply::kMaxParallelCurrentA));
  }
  return std::unique_ptr<drivers::BenchSupply>(
      std::make_unique<SimSupply>(rig, std::move(name), static_cast<int>(*channels), *max_current, *faults));
}

}  // namespace samara::sim
