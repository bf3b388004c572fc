#include "drivers/runtime/settle_judge.h"

#include <fmt/format.h>

#include <optional>

#include "lib/reduction/settle_detector.h"

namespace samara::runtime {
namespace {

// lib/reduction's SettleDetector behind the judge seam: the speed within
// tolerance of the setpoint and the load signal of the run's kind (thrust
// moment for a wing, vertical torque for tare and propellers, vertical
// force for HIL; the current for a motor sweep, whose turntable does not
// move) no longer drifting, after at least the step's settle_s.
class DetectingSettleJudge final : public SettleJudge {
 public:
  DetectingSettleJudge(const Experiment& e, const reduction::LoadCellGeometry& geometry)
      : kind_(e.kind), geometry_(geometry), motor_(e.kind == "motor") {
    c_.rate_tolerance_rad_per_s = e.settle.rate_tolerance_rad_per_s;
    c_.rate_tolerance_fraction = e.settle.rate_tolerance_fraction;
    c_.load_window_s = e.settle.load_window_s;
    c_.load_drift_fraction = e.settle.load_drift_fraction;
    c_.load_drift_sigmas = e.settle.load_drift_sigmas;
    c_.timeout_s = e.settle.timeout_s;
  }
  void Begin(const ExperimentPhase& settle, int64_t t_us) override {
    reduction::SettleCriteria c = c_;
    c.min_settle_s = settle.duration_s;
    detector_.emplace(c, settle.rate_rad_per_s, t_us);
  }
  void AddRate(int64_t t_us, double rate) override {
    if (detector_) detector_->AddRate(t_us, rate);
  }
  void AddWrench(int64_t t_us, const std::array<double, 6>& w) override {
    if (detector_ && !motor_)
      detector_->AddLoad(t_us, reduction::SettleSignal(kind_, w, geometry_));
  }
  void AddCurrent(int64_t t_us, double current_A) override {
    if (detector_ && motor_) detector_->AddLoad(t_us, current_A);
  }
  SettleVerdict Update(int64_t t_us) override {
    if (!detector_) return SettleVerdict::kSettling;
    switch (detector_->Update(t_us)) {
      case reduction::SettleState::kSettled:
        return SettleVerdict::kSettled;
      case reduction::SettleState::kTimedOut:
        return SettleVerdict::kTimedOut;
      default:
        return SettleVerdict::kSettling;
    }
  }
  std::string Describe() const override { return detector_ ? detector_->Describe() : ""; }

 private:
  std::string kind_;
  reduction::LoadCellGeometry geometry_;
  bool motor_;
  reduction::SettleCriteria c_;
  std::optional<reduction::SettleDetector> detector_;
};

}  // namespace

bool SettleDetectionAvailable() { return true; }

std::unique_ptr<SettleJudge> MakeSettleJudge(const Experiment& experiment, const RigFile& rig,
                                             std::string* note) {
  if (!experiment.settle.detect) return MakeFixedSettleJudge();
  reduction::LoadCellGeometry g;  // the simulated bench's defaults: Tx, +1, 0.150 m
  if (rig.sim) {
    g.thrust_axis = rig.sim->thrust_axis == sim::CellAxis::kTy ? reduction::kTy : reduction::kTx;
    g.thrust_sign = rig.sim->thrust_sign;
    g.arm_m = rig.sim->arm_m;
    g.torque_sign = rig.sim->torque_sign;
  } else if (note != nullptr) {
    *note =
        "a real rig's load-cell geometry is not in its rig file: settling watches the thrust "
        "moment on Tx";
  }
  return std::make_unique<DetectingSettleJudge>(experiment, g);
}

}  // namespace samara::runtime
