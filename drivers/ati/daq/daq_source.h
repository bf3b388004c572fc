// Where the DAQ path's gauge voltages come from: a CSV recording, a
// simulation, or (not built here) a real acquisition card.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "drivers/ati/daq/calibration.h"
#include "lib/common/status.h"

namespace samara::drivers::ati {

/// One scan of the card: six gauge voltages and, when wired, the thermistor.
struct DaqFrame {
  double time_s = 0.0;  ///< source time base, seconds
  std::array<double, 6> gauge_V{};
  std::optional<double> thermistor_V;
};

class DaqSource {
 public:
  virtual ~DaqSource() = default;
  /// Prepares the source (opens and validates the file, the card, …).
  virtual Status Open() = 0;
  /// Appends the frames available within `timeout` (at least one).
  /// kDeadlineExceeded when none came (a recording at its end says so).
  virtual Status Read(std::chrono::microseconds timeout, std::vector<DaqFrame>* out) = 0;
  /// 6, or 7 with a thermistor channel.
  virtual int channel_count() const = 0;
  virtual std::string Describe() const = 0;
};

enum class Replay {
  kRealtime,  ///< frames become available as their time column elapses
  kFast,      ///< every Read returns the next batch at once
};

/// A CSV recording with columns `time` (s), `v0`..`v5` (V) and optional
/// `thermistor` (V), found by name; `#` comments allowed. Time must
/// increase strictly. Errors name file:line.
class FileDaqSource : public DaqSource {
 public:
  FileDaqSource(std::string path, Replay replay, size_t batch = 256)
      : path_(std::move(path)), replay_(replay), batch_(batch) {}
  Status Open() override;
  Status Read(std::chrono::microseconds timeout, std::vector<DaqFrame>* out) override;
  int channel_count() const override { return has_thermistor_ ? 7 : 6; }
  std::string Describe() const override { return path_; }
  size_t frame_count() const { return frames_.size(); }

 private:
  std::string path_;
  Replay replay_;
  size_t batch_;
  std::vector<DaqFrame> frames_;
  bool has_thermistor_ = false;
  size_t next_ = 0;
  std::chrono::steady_clock::time_point started_;
  bool running_ = false;
};

/// Gauge voltages for a known wrench: v = M⁻¹ · w + bias + noise, paced at
/// `rate_hz` in real time. Deterministic: the noise comes from a
/// std::mt19937_64 seeded with `seed`.
class SimulatedDaqSource : public DaqSource {
 public:
  struct Options {
    Vector6d wrench_si = Vector6d::Zero();  ///< Fx..Tz in N, N·m, sensor frame
    Vector6d bias_V = Vector6d::Zero();     ///< unloaded gauge offsets
    double noise_V = 0.0;                   ///< standard deviation per gauge
    double rate_hz = 1000.0;
    uint64_t seed = 1;
    std::optional<double> thermistor_V;  ///< a seventh channel at this voltage
  };
  SimulatedDaqSource(const Calibration& calibration, Options options);
  Status Open() override;
  Status Read(std::chrono::microseconds timeout, std::vector<DaqFrame>* out) override;
  int channel_count() const override { return options_.thermistor_V ? 7 : 6; }
  std::string Describe() const override { return "simulated DAQ"; }
  /// Changes the applied load from the next frame on.
  void SetWrench(const Vector6d& wrench_si) { options_.wrench_si = wrench_si; }

 private:
  Matrix6d inverse_;
  Options options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  uint64_t produced_ = 0;
  std::chrono::steady_clock::time_point started_;
  bool running_ = false;
};

}  // namespace samara::drivers::ati
