#include "drivers/ati/daq/daq_sensor.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <span>

#include "drivers/common/backend_settings.h"

namespace samara::drivers::ati {

DaqForceTorqueSensor::DaqForceTorqueSensor(std::string name, Calibration calibration,
                                           std::unique_ptr<DaqSource> source,
                                           DaqSensorOptions options)
    : ForceTorqueSensor(std::move(name)),
      calibration_(std::move(calibration)),
      source_(std::move(source)),
      options_(options) {
  volts_to_wrench_ = calibration_.matrix;
  if (options_.tool_transform) {
    volts_to_wrench_ = ToolTransformMatrix(*options_.tool_transform) * volts_to_wrench_;
  }
}

Status DaqForceTorqueSensor::OnConfigure() {
  SAMARA_RETURN_IF_ERROR(source_->Open());
  if (options_.temperature_compensation && source_->channel_count() < 7) {
    return FailedPreconditionError(fmt::format(
        "{}: temperature compensation needs the thermistor channel, which {} does not have "
        "(a 'thermistor' column for a recording); set temperature_compensation = false to "
        "run without it",
        name(), source_->Describe()));
  }
  held_.clear();
  have_origin_ = false;
  return Status::Ok();
}

Status DaqForceTorqueSensor::OnStart() { return Status::Ok(); }

Status DaqForceTorqueSensor::OnStop() { return Status::Ok(); }

Status DaqForceTorqueSensor::Convert(const DaqFrame& frame, ForceTorqueSample* s) {
  if (!have_origin_) {
    // The source has its own time base; anchor it to the host clock at the
    // first frame.
    have_origin_ = true;
    host_origin_utime_ = HostUtimeNow();
    source_origin_s_ = frame.time_s;
  }
  s->time.receive_utime = HostUtimeNow();
  s->time.sample_utime =
      host_origin_utime_ +
      static_cast<int64_t>(std::llround((frame.time_s - source_origin_s_) * 1e6));
  s->sequence = sequence_;
  s->ft_sequence = sequence_;
  ++sequence_;
  Vector6d v;
  std::array<double, 6> g{};
  for (int i = 0; i < 6; ++i) {
    v[i] = frame.gauge_V[i];
    g[i] = frame.gauge_V[i];
  }
  s->gauge_V = g;
  Vector6d bias_free;
  if (options_.temperature_compensation) {
    if (!frame.thermistor_V) {
      return DataLossError(
          fmt::format("{}: frame at t = {} s has no thermistor voltage", name(), frame.time_s));
    }
    bias_free = calibration_.Compensate(v, *frame.thermistor_V) - compensated_bias_V_;
  } else {
    bias_free = v - bias_V_;
  }
  const Vector6d w = volts_to_wrench_ * bias_free;
  for (int k = 0; k < 3; ++k) {
    s->force_N[k] = w[k];
    s->torque_Nm[k] = w[k + 3];
  }
  if (!v.allFinite() || !w.allFinite()) {
    return DataLossError(fmt::format("{}: non-finite gauge voltage{} at t = {} s", name(),
                                     v.allFinite() ? " after temperature compensation" : "",
                                     frame.time_s));
  }
  if (options_.gauge_limit_V > 0) {
    for (int i = 0; i < 6; ++i) {
      if (std::abs(v[i]) >= options_.gauge_limit_V) {
        return OutOfRangeError(
            fmt::format("{}: gauge {} saturated ({:.4f} V, limit {:.4f} V) at t = {} s", name(), i,
                        v[i], options_.gauge_limit_V, frame.time_s));
      }
    }
  }
  return Status::Ok();
}

Status DaqForceTorqueSensor::Read(std::chrono::microseconds timeout,
                                  std::vector<ForceTorqueSample>* out) {
  if (!active()) return FailedPreconditionError(name() + ": read needs an active sensor");
  frames_.clear();
  frames_.insert(frames_.end(), held_.begin(), held_.end());
  held_.clear();
  if (frames_.empty()) {
    Status s = source_->Read(timeout, &frames_);
    if (!s.ok()) {
      if (s.code() == StatusCode::kDeadlineExceeded) {
        ++counters_.timeouts;
        return Status(s.code(), fmt::format("{}: {}", name(), s.message()));
      }
      Status f(s.code(), fmt::format("{}: {}", name(), s.message()));
      Fault(f);
      return f;
    }
  }
  Status fault;
  for (const DaqFrame& frame : frames_) {
    ForceTorqueSample sample;
    Status s = Convert(frame, &sample);
    out->push_back(sample);
    ++counters_.samples;
    if (!s.ok() && fault.ok()) fault = s;
  }
  if (!fault.ok()) {
    Fault(fault);
    return fault;
  }
  return Status::Ok();
}

Status DaqForceTorqueSensor::Bias() {
  if (!active()) return FailedPreconditionError(name() + ": bias needs an active sensor");
  std::vector<DaqFrame> frames(held_.begin(), held_.end());
  const auto deadline = std::chrono::steady_clock::now() + options_.bias_timeout;
  while (frames.size() < static_cast<size_t>(options_.bias_samples)) {
    auto remaining = std::chrono::duration_cast<std::chrono::microseconds>(
        deadline - std::chrono::steady_clock::now());
    if (remaining.count() <= 0) {
      held_.assign(frames.begin(), frames.end());
      return DeadlineExceededError(
          fmt::format("{}: bias: {} of {} frames", name(), frames.size(), options_.bias_samples));
    }
    Status s = source_->Read(remaining, &frames);
    if (!s.ok()) {
      held_.assign(frames.begin(), frames.end());
      return Status(s.code(), fmt::format("{}: bias: {} of {} frames: {}", name(), frames.size(),
                                          options_.bias_samples, s.message()));
    }
  }
  Vector6d sum = Vector6d::Zero();
  double thermistor_sum = 0.0;
  const size_t n = static_cast<size_t>(options_.bias_samples);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 6; ++k) sum[k] += frames[i].gauge_V[k];
    thermistor_sum += frames[i].thermistor_V.value_or(std::numeric_limits<double>::quiet_NaN());
  }
  const Vector6d bias = sum / static_cast<double>(n);
  // ATIDAQ's RTBias, on the averaged scan: the compensated bias is taken at
  // the bias scan's own temperature.
  const Vector6d compensated =
      options_.temperature_compensation
          ? calibration_.Compensate(bias, thermistor_sum / static_cast<double>(n))
          : Vector6d::Zero();
  if (!bias.allFinite() || !compensated.allFinite()) {
    held_.assign(frames.begin(), frames.end());
    return DataLossError(name() + ": bias: non-finite gauge or thermistor voltages");
  }
  bias_V_ = bias;
  compensated_bias_V_ = compensated;
  held_.assign(frames.begin(), frames.end());
  return Status::Ok();
}

Result<std::unique_ptr<ForceTorqueSensor>> CreateDaqForceTorqueSensor(std::string_view uri,
                                                                      const toml::table& settings) {
  auto r = BackendSettings::Parse(
      uri, settings,
      {"cal_file", "temperature_compensation", "tool_transform", "bias_samples", "replay",
       "gauge_limit_V", "wrench", "bias_V", "noise_V", "rate_hz", "seed", "thermistor_V"});
  if (!r.ok()) return r.status();
  SAMARA_RETURN_IF_ERROR(r->ExpectScheme({"atidaq+file", "atidaq+sim"}));
  const bool is_file = r->scheme() == "atidaq+file";
  if (!r->uri().query.empty()) {
    return InvalidArgumentError(fmt::format("'{}': atidaq URIs take no query options", uri));
  }
  static constexpr std::string_view kSimOnly[] = {"wrench",  "bias_V", "noise_V",
                                                  "rate_hz", "seed",   "thermistor_V"};
  static constexpr std::string_view kFileOnly[] = {"replay"};
  for (std::string_view key : is_file ? std::span<const std::string_view>(kSimOnly)
                                      : std::span<const std::string_view>(kFileOnly)) {
    if (r->Has(key)) {
      return InvalidArgumentError(
          fmt::format("{}: not a setting of {}://", r->Where(key), r->scheme()));
    }
  }
  if (!r->Has("cal_file")) {
    return InvalidArgumentError(fmt::format("{}: setting 'cal_file' is required", uri));
  }
  std::string cal_path;
  SAMARA_ASSIGN_OR_RETURN(cal_path, r->String("cal_file", ""));
  auto cal = LoadCalibrationFile(cal_path);
  if (!cal.ok()) return cal.status();

  DaqSensorOptions options;
  SAMARA_ASSIGN_OR_RETURN(options.tool_transform, ParseToolTransform(*r));
  int64_t bias = 0;
  SAMARA_ASSIGN_OR_RETURN(bias, r->Int("bias_samples", 100, 1, 10'000'000));
  options.bias_samples = static_cast<int>(bias);
  const double default_limit =
      cal->output_range_V > 0
          ? (cal->output_bipolar ? cal->output_range_V / 2 : cal->output_range_V)
          : 0.0;
  SAMARA_ASSIGN_OR_RETURN(options.gauge_limit_V,
                          r->PositiveDouble("gauge_limit_V", default_limit, true));
  SAMARA_ASSIGN_OR_RETURN(
      options.temperature_compensation,
      r->Bool("temperature_compensation", cal->temperature_compensation_available()));
  if (options.temperature_compensation && !cal->temperature_compensation_available()) {
    return InvalidArgumentError(
        fmt::format("{}: {} has no BiasSlope or GainSlope to compensate with",
                    r->Where("temperature_compensation"), cal_path));
  }

  std::unique_ptr<DaqSource> source;
  if (is_file) {
    if (r->path().empty()) return InvalidArgumentError(fmt::format("'{}': no file path", uri));
    std::string replay;
    SAMARA_ASSIGN_OR_RETURN(replay, r->String("replay", "realtime"));
    if (replay != "realtime" && replay != "fast") {
      return InvalidArgumentError(
          fmt::format("{}: '{}' (realtime or fast)", r->Where("replay"), replay));
    }
    source = std::make_unique<FileDaqSource>(r->path(),
                                             replay == "fast" ? Replay::kFast : Replay::kRealtime);
  } else {
    if (!r->path().empty()) return InvalidArgumentError(fmt::format("'{}': takes no path", uri));
    SimulatedDaqSource::Options sim;
    for (const char* key : {"wrench", "bias_V"}) {
      if (!r->Has(key)) continue;
      std::vector<double> values;
      SAMARA_ASSIGN_OR_RETURN(values, r->DoubleArray(key));
      if (values.size() != 6) {
        return InvalidArgumentError(r->Where(key) + ": must be an array of six numbers");
      }
      for (size_t i = 0; i < 6; ++i)
        (std::string_view(key) == "wrench" ? sim.wrench_si : sim.bias_V)[i] = values[i];
    }
    SAMARA_ASSIGN_OR_RETURN(sim.noise_V, r->PositiveDouble("noise_V", 0.0, true));
    SAMARA_ASSIGN_OR_RETURN(sim.rate_hz, r->PositiveDouble("rate_hz", 1000.0));
    if (sim.rate_hz > 1e6) return OutOfRangeError(r->Where("rate_hz") + ": at most 1e6");
    int64_t seed = 1;
    SAMARA_ASSIGN_OR_RETURN(seed, r->Int("seed", 1, 0, std::numeric_limits<int64_t>::max()));
    sim.seed = static_cast<uint64_t>(seed);
    SAMARA_ASSIGN_OR_RETURN(sim.thermistor_V, r->OptionalDouble("thermistor_V"));
    if (!sim.thermistor_V) sim.thermistor_V = cal->thermistor;
    source = std::make_unique<SimulatedDaqSource>(*cal, sim);
  }
  return std::unique_ptr<ForceTorqueSensor>(std::make_unique<DaqForceTorqueSensor>(
      std::string(uri), std::move(*cal), std::move(source), options));
}

}  // namespace samara::drivers::ati
