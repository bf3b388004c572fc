// The live identification of `samara dashboard`: every completed MEASURE
// window is reduced by lib/reduction (the same code as `samara reduce`) and
// its configuration's C_T, C_Q refitted by lib/sysid, so the operator sees
// the coefficients and their standard errors grow window by window.
//
// Pure computation on plain samples (no LCM, no threads): the dashboard's
// state feeds it, and a test can feed it synthetic windows.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lib/reduction/window_reduction.h"
#include "lib/sysid/thrust_torque_fit.h"

namespace samara::dashboard {

// Keeps every k-th sample offered, k doubling each time the buffer fills,
// so a window of any length and rate fits in `capacity` samples spread
// evenly over it: means stay unbiased, memory stays bounded.
template <typename T>
class DecimatingBuffer {
 public:
  explicit DecimatingBuffer(size_t capacity = 1 << 17) : capacity_(capacity < 2 ? 2 : capacity) {}
  void Add(const T& sample) {
    const uint64_t index = offered_++;
    if (index % stride_ != 0) return;
    if (samples_.size() == capacity_) {
      // Keep the even entries: original indices that are multiples of 2·stride.
      size_t kept = 0;
      for (size_t k = 0; k < samples_.size(); k += 2) samples_[kept++] = samples_[k];
      samples_.resize(kept);
      stride_ *= 2;
      if (index % stride_ != 0) return;
    }
    samples_.push_back(sample);
  }
  const std::vector<T>& samples() const { return samples_; }
  std::vector<T>& mutable_samples() { return samples_; }
  uint64_t offered() const { return offered_; }
  uint64_t stride() const { return stride_; }
  size_t capacity() const { return capacity_; }

 private:
  size_t capacity_;
  std::vector<T> samples_;
  uint64_t offered_ = 0;
  uint64_t stride_ = 1;
};

// The samples of one phase (REST or MEASURE) between its marker and the next.
struct PhaseWindow {
  explicit PhaseWindow(size_t capacity = 1 << 17)
      : wrench(capacity), rate(capacity), voltage(capacity), current(capacity) {}
  reduction::PhaseMarker marker;
  std::string kind;       // run_marker_t.kind: "wing", "tare", ...
  int64_t end_utime = 0;  // the next marker's time; 0 while the phase lasts
  DecimatingBuffer<reduction::WrenchSample> wrench;
  DecimatingBuffer<reduction::RateSample> rate;
  DecimatingBuffer<reduction::ScalarSample> voltage, current;
  size_t ApproxBytes() const;
};

// One reduced window. Thrust and torque follow from the window's mean
// wrench and the geometry; their SDs are known only for the geometry the
// window was reduced with.
struct LivePoint {
  int step = 0;
  double setpoint_rate_rad_per_s = 0.0;
  int64_t start_utime = 0, end_utime = 0;
  reduction::MeanAndSd omega_rad_per_s;
  reduction::Wrench mean_wrench{};
  reduction::MeanAndSd thrust_N, torque_Nm;  // n = 0 when reduced without a geometry
  std::optional<reduction::LoadCellGeometry> reduced_with;
};

struct ConfigEstimate {
  std::string config, wing, kind;
  double beta_deg = 0.0;
  std::vector<LivePoint> points;
  int windows_failed = 0;
  std::optional<sysid::ThrustTorqueFit> fit;  // once two points fit
  std::string message;                        // why there is no fit, or the last window's error
};

// Thrust [N] and drag torque [N·m] of a mean wrench through the geometry.
double ThrustOf(const reduction::Wrench& w, const reduction::LoadCellGeometry& g);
double TorqueOf(const reduction::Wrench& w, const reduction::LoadCellGeometry& g);

class LiveEstimator {
 public:
  explicit LiveEstimator(size_t max_points_per_config = 1000, size_t max_configs = 64)
      : max_points_(max_points_per_config), max_configs_(max_configs) {}

  // Reduces a completed MEASURE window (with the REST window that preceded
  // it, when there was one, so a reduction that takes the bias from the
  // rests has it) with the current geometry and refits its configuration. Samples need not be in
  // time order. A window that does not reduce is counted, and its error
  // becomes the configuration's message.
  void AddWindow(std::shared_ptr<const PhaseWindow> rest, PhaseWindow measure);

  // The geometry became known (or changed): thrust and torque of every point
  // are recomputed from its mean wrench, and the fits redone.
  void SetGeometry(const std::optional<reduction::LoadCellGeometry>& geometry);

  // The configuration of the latest window, or nullptr before the first.
  const ConfigEstimate* current() const { return configs_.empty() ? nullptr : &configs_.back(); }
  // Every configuration seen, oldest first (at most max_configs).
  const std::deque<ConfigEstimate>& configs() const { return configs_; }
  uint64_t windows() const { return windows_; }
  const std::optional<reduction::LoadCellGeometry>& geometry() const { return geometry_; }

 private:
  void Refit(ConfigEstimate* c) const;

  size_t max_points_, max_configs_;
  std::optional<reduction::LoadCellGeometry> geometry_;
  std::deque<ConfigEstimate> configs_;
  uint64_t windows_ = 0;
};

}  // namespace samara::dashboard
