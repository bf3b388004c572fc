#include "drivers/ati/daq/daq_source.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <thread>

#include "lib/common/csv_reader.h"

namespace samara::drivers::ati {

Status FileDaqSource::Open() {
  auto table = CsvTable::ReadFile(path_);
  if (!table.ok()) return table.status();
  auto time = table->RequireColumn("time");
  if (!time.ok()) return time.status();
  std::array<std::vector<double>, 6> v;
  for (int i = 0; i < 6; ++i) {
    auto col = table->RequireColumn(fmt::format("v{}", i));
    if (!col.ok()) return col.status();
    v[i] = std::move(*col);
  }
  auto therm = table->OptionalColumn("thermistor");
  if (!therm.ok()) return therm.status();
  has_thermistor_ = therm->has_value();
  frames_.clear();
  frames_.reserve(time->size());
  for (size_t r = 0; r < time->size(); ++r) {
    if (r > 0 && !((*time)[r] > (*time)[r - 1])) {
      return InvalidArgumentError(
          fmt::format("{}: column 'time': {} does not increase (previous {})", table->Where(r),
                      (*time)[r], (*time)[r - 1]));
    }
    DaqFrame f;
    f.time_s = (*time)[r];
    for (int i = 0; i < 6; ++i) f.gauge_V[i] = v[i][r];
    if (has_thermistor_) f.thermistor_V = (**therm)[r];
    frames_.push_back(f);
  }
  next_ = 0;
  running_ = false;
  return Status::Ok();
}

Status FileDaqSource::Read(std::chrono::microseconds timeout, std::vector<DaqFrame>* out) {
  if (next_ >= frames_.size()) {
    return DeadlineExceededError(
        fmt::format("{}: end of recording after {} frames", path_, frames_.size()));
  }
  if (replay_ == Replay::kFast) {
    const size_t end = std::min(frames_.size(), next_ + batch_);
    out->insert(out->end(), frames_.begin() + next_, frames_.begin() + end);
    next_ = end;
    return Status::Ok();
  }
  const auto now = std::chrono::steady_clock::now();
  if (!running_) {
    running_ = true;
    started_ = now;
  }
  const double t0 = frames_.front().time_s;
  auto due_at = [&](size_t i) {
    return started_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double>(frames_[i].time_s - t0));
  };
  const auto deadline = now + timeout;
  if (due_at(next_) > deadline) {
    std::this_thread::sleep_until(deadline);
    return DeadlineExceededError(fmt::format("{}: next frame not due within the timeout", path_));
  }
  std::this_thread::sleep_until(due_at(next_));
  const auto t = std::chrono::steady_clock::now();
  while (next_ < frames_.size() && due_at(next_) <= t) out->push_back(frames_[next_++]);
  return Status::Ok();
}

SimulatedDaqSource::SimulatedDaqSource(const Calibration& calibration, Options options)
    : inverse_(calibration.matrix.inverse()), options_(options), rng_(options.seed) {}

Status SimulatedDaqSource::Open() {
  if (!inverse_.allFinite())
    return InvalidArgumentError("simulated DAQ: singular calibration matrix");
  if (!(options_.rate_hz > 0)) return InvalidArgumentError("simulated DAQ: rate must be positive");
  produced_ = 0;
  running_ = false;
  return Status::Ok();
}

Status SimulatedDaqSource::Read(std::chrono::microseconds timeout, std::vector<DaqFrame>* out) {
  const auto now = std::chrono::steady_clock::now();
  if (!running_) {
    running_ = true;
    started_ = now;
  }
  const auto period = std::chrono::duration<double>(1.0 / options_.rate_hz);
  auto due_at = [&](uint64_t i) {
    return started_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          period * static_cast<double>(i));
  };
  if (due_at(produced_) > now + timeout) {
    std::this_thread::sleep_until(now + timeout);
    return DeadlineExceededError("simulated DAQ: no frame due within the timeout");
  }
  std::this_thread::sleep_until(due_at(produced_));
  const auto t = std::chrono::steady_clock::now();
  const Vector6d clean = inverse_ * options_.wrench_si + options_.bias_V;
  while (due_at(produced_) <= t) {
    DaqFrame f;
    f.time_s = static_cast<double>(produced_) / options_.rate_hz;
    for (int i = 0; i < 6; ++i) f.gauge_V[i] = clean[i] + options_.noise_V * noise_(rng_);
    f.thermistor_V = options_.thermistor_V;
    out->push_back(f);
    ++produced_;
  }
  return Status::Ok();
}

}  // namespace samara::drivers::ati
