#include "drivers/ati_daq/daq_sensor.h"

#include <cmath>

#include <fmt/format.h>

#include "drivers/ati_daq/settings.h"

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
      host_origin_utime_ + static_cast<int64_t>(std::llround((frame.time_s - source_origin_s_) * 1e6));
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
  const Vector6d w = volts_to_wrench_ * (v - bias_V_);
  for (int k = 0; k < 3; ++k) {
    s->force_N[k] = w[k];
    s->torque_Nm[k] = w[k + 3];
  }
  if (!v.allFinite()) {
    return DataLossError(fmt::format("{}: non-finite gauge voltage at t = {} s", name(), frame.time_s));
  }
  if (options_.gauge_limit_V > 0) {
    for (int i = 0; i < 6; ++i) {
      if (std::abs(v[i]) >= options_.gauge_limit_V) {
        return OutOfRangeError(fmt::format("{}: gauge {} saturated ({:.4f} V, limit {:.4f} V) at t = {} s",
                                           name(), i, v[i], options_.gauge_limit_V, frame.time_s));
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
      return DeadlineExceededError(fmt::format("{}: bias: {} of {} frames", name(), frames.size(),
                                               options_.bias_samples));
    }
    Status s = source_->Read(remaining, &frames);
    if (!s.ok()) {
      held_.assign(frames.begin(), frames.end());
      return Status(s.code(), fmt::format("{}: bias: {} of {} frames: {}", name(), frames.size(),
                                          options_.bias_samples, s.message()));
    }
  }
  Vector6d sum = Vector6d::Zero();
  const size_t n = static_cast<size_t>(options_.bias_samples);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 6; ++k) sum[k] += frames[i].gauge_V[k];
  }
  if (!sum.allFinite()) {
    held_.assign(frames.begin(), frames.end());
    return DataLossError(name() + ": bias: non-finite gauge voltages");
  }
  bias_V_ = sum / static_cast<double>(n);
  held_.assign(frames.begin(), frames.end());
  return Status::Ok();
}

Result<std::unique_ptr<ForceTorqueSensor>> CreateDaqForceTorqueSensor(std::string_view uri,
                                                                      const toml::table& settings) {
  constexpr std::string_view kFile = "atidaq+file://";
  constexpr std::string_view kSim = "atidaq+sim://";
  const std::string where(uri);
  const bool is_file = uri.substr(0, kFile.size()) == kFile;
  const bool is_sim = uri.substr(0, kSim.size()) == kSim;
  if (!is_file && !is_sim) {
    return InvalidArgumentError(
        fmt::format("'{}': expected atidaq+file://PATH.csv or atidaq+sim://", uri));
  }
  if (is_file) {
    SAMARA_RETURN_IF_ERROR(CheckKnownKeys(
        settings, {"cal_file", "tool_transform", "bias_samples", "replay", "gauge_limit_V"}, where));
  } else {
    SAMARA_RETURN_IF_ERROR(CheckKnownKeys(settings,
                                          {"cal_file", "tool_transform", "bias_samples",
                                           "gauge_limit_V", "wrench", "bias_V", "noise_V",
                                           "rate_hz", "seed"},
                                          where));
  }
  if (settings.get("cal_file") == nullptr) {
    return InvalidArgumentError(fmt::format("{}: setting 'cal_file' is required", where));
  }
  auto cal_path = GetString(settings, "cal_file", "", where);
  if (!cal_path.ok()) return cal_path.status();
  auto cal = LoadCalibrationFile(*cal_path);
  if (!cal.ok()) return cal.status();

  DaqSensorOptions options;
  auto tool = ParseToolTransform(settings, where);
  if (!tool.ok()) return tool.status();
  options.tool_transform = *tool;
  auto bias = GetNumber(settings, "bias_samples", 100, where);
  if (!bias.ok()) return bias.status();
  if (*bias < 1 || *bias > 1e7 || *bias != std::floor(*bias)) {
    return InvalidArgumentError(fmt::format("{}: bias_samples = {} (a positive integer)", where, *bias));
  }
  options.bias_samples = static_cast<int>(*bias);
  const double default_limit =
      cal->output_range_V > 0 ? (cal->output_bipolar ? cal->output_range_V / 2 : cal->output_range_V)
                              : 0.0;
  auto limit = GetNumber(settings, "gauge_limit_V", default_limit, where);
  if (!limit.ok()) return limit.status();
  if (*limit < 0) return InvalidArgumentError(fmt::format("{}: gauge_limit_V must be >= 0", where));
  options.gauge_limit_V = *limit;

  std::unique_ptr<DaqSource> source;
  if (is_file) {
    const std::string path(uri.substr(kFile.size()));
    if (path.empty()) return InvalidArgumentError(fmt::format("'{}': no file path", uri));
    auto replay = GetString(settings, "replay", "realtime", where);
    if (!replay.ok()) return replay.status();
    if (*replay != "realtime" && *replay != "fast") {
      return InvalidArgumentError(fmt::format("{}: replay '{}' (realtime or fast)", where, *replay));
    }
    source = std::make_unique<FileDaqSource>(path, *replay == "fast" ? Replay::kFast : Replay::kRealtime);
  } else {
    if (uri.size() != kSim.size()) return InvalidArgumentError(fmt::format("'{}': takes no path", uri));
    SimulatedDaqSource::Options sim;
    for (const char* key : {"wrench", "bias_V"}) {
      const toml::node* node = settings.get(key);
      if (node == nullptr) continue;
      const toml::array* arr = node->as_array();
      if (arr == nullptr || arr->size() != 6) {
        return InvalidArgumentError(fmt::format("{}: '{}' must be an array of six numbers",
                                                NodeWhere(*node, where), key));
      }
      for (size_t i = 0; i < 6; ++i) {
        auto v = (*arr)[i].value<double>();
        if (!v || !std::isfinite(*v)) {
          return InvalidArgumentError(fmt::format("{}: '{}'[{}] is not a number",
                                                  NodeWhere(*node, where), key, i));
        }
        (std::string_view(key) == "wrench" ? sim.wrench_si : sim.bias_V)[i] = *v;
      }
    }
    auto noise = GetNumber(settings, "noise_V", 0.0, where);
    if (!noise.ok()) return noise.status();
    auto rate = GetNumber(settings, "rate_hz", 1000.0, where);
    if (!rate.ok()) return rate.status();
    auto seed = GetNumber(settings, "seed", 1, where);
    if (!seed.ok()) return seed.status();
    if (*noise < 0 || *rate <= 0 || *rate > 1e6 || *seed < 0) {
      return InvalidArgumentError(fmt::format("{}: noise_V >= 0, 0 < rate_hz <= 1e6, seed >= 0", where));
    }
    sim.noise_V = *noise;
    sim.rate_hz = *rate;
    sim.seed = static_cast<uint64_t>(*seed);
    source = std::make_unique<SimulatedDaqSource>(*cal, sim);
  }
  return std::unique_ptr<ForceTorqueSensor>(std::make_unique<DaqForceTorqueSensor>(
      where, std::move(*cal), std::move(source), options));
}

}  // namespace samara::drivers::ati
