#include "drivers/runtime/experiment.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "samara/run_marker_t.hpp"

namespace samara::runtime {

std::vector<ExperimentPhase> BuildPhases(const Experiment& e, double max_accel_rad_per_s2) {
  std::vector<ExperimentPhase> phases;
  ExperimentPhase rest;
  rest.phase = samara::run_marker_t::PHASE_REST;
  rest.duration_s = e.rest_s;
  rest.bias_at_start = true;
  phases.push_back(rest);
  int32_t k = 0;
  for (int r = 0; r < e.repeats; ++r) {
    for (const ExperimentStep& s : e.steps) {
      ExperimentPhase p;
      p.step = k;
      p.rate_rad_per_s = s.rate_rad_per_s;
      p.voltage_V = s.voltage_V;
      p.phase = samara::run_marker_t::PHASE_SETTLE;
      p.duration_s = s.settle_s;
      phases.push_back(p);
      p.phase = samara::run_marker_t::PHASE_MEASURE;
      p.duration_s = s.measure_s;
      phases.push_back(p);
      ++k;
    }
  }
  const double last_rate = e.steps.empty() ? 0.0 : e.steps.back().rate_rad_per_s;
  if (max_accel_rad_per_s2 > 0.0 && last_rate != 0.0) {
    ExperimentPhase spin_down;
    spin_down.phase = samara::run_marker_t::PHASE_SETTLE;
    spin_down.step = k;
    spin_down.duration_s = std::abs(last_rate) / max_accel_rad_per_s2 + kSpinDownMarginS;
    phases.push_back(spin_down);
  }
  ExperimentPhase end;
  end.phase = samara::run_marker_t::PHASE_REST;
  end.step = k;
  end.duration_s = e.end_rest_s;
  phases.push_back(end);
  return phases;
}

Status CheckRampTimes(const Experiment& e, const SafetyLimits& limits) {
  double rate = 0.0;
  for (const ExperimentStep& s : e.steps) {
    const double ramp_s = std::abs(s.rate_rad_per_s - rate) / limits.max_turntable_accel_rad_per_s2;
    if (s.settle_s < ramp_s) {
      return OutOfRangeError(fmt::format(
          "{}experiment.steps: settle_s = {} s is shorter than the {:.2f} s ramp from {} to {} rad/s at "
          "limits.max_turntable_accel_rad_per_s2 = {}",
          s.where, s.settle_s, ramp_s, rate, s.rate_rad_per_s, limits.max_turntable_accel_rad_per_s2));
    }
    rate = s.rate_rad_per_s;
  }
  // A repeat starts from the last step's rate.
  if (e.repeats > 1 && !e.steps.empty()) {
    const ExperimentStep& first = e.steps.front();
    const double ramp_s = std::abs(first.rate_rad_per_s - rate) / limits.max_turntable_accel_rad_per_s2;
    if (first.settle_s < ramp_s) {
      return OutOfRangeError(fmt::format("{}experiment.steps: settle_s = {} s is shorter than the {:.2f} s ramp "
                                         "from the last step back to the first on a repeat",
                                         first.where, first.settle_s, ramp_s));
    }
  }
  return Status::Ok();
}

int32_t ExperimentRunner::planned_steps() const {
  return static_cast<int32_t>(experiment_.steps.size()) * experiment_.repeats;
}

int32_t ExperimentRunner::steps_complete() const {
  int32_t n = 0;
  for (size_t i = 0; i < std::min(index_, phases_.size()); ++i) {
    n += phases_[i].phase == samara::run_marker_t::PHASE_MEASURE ? 1 : 0;
  }
  return n;
}

int8_t SettledCode(SettleVerdict verdict) {
  switch (verdict) {
    case SettleVerdict::kSettled: return samara::run_marker_t::SETTLED_YES;
    case SettleVerdict::kTimedOut: return samara::run_marker_t::SETTLED_TIMED_OUT;
    default: return samara::run_marker_t::SETTLED_FIXED;
  }
}

namespace {

class FixedSettleJudge final : public SettleJudge {
 public:
  void Begin(const ExperimentPhase& settle, int64_t t_us) override {
    start_us_ = t_us;
    length_us_ = static_cast<int64_t>(std::llround(settle.duration_s * 1e6));
  }
  SettleVerdict Update(int64_t t_us) override {
    return t_us - start_us_ >= length_us_ ? SettleVerdict::kElapsed : SettleVerdict::kSettling;
  }
  std::string Describe() const override { return fmt::format("fixed settle time {:.2f} s", length_us_ * 1e-6); }

 private:
  int64_t start_us_ = 0;
  int64_t length_us_ = 0;
};

}  // namespace

std::unique_ptr<SettleJudge> MakeFixedSettleJudge() { return std::make_unique<FixedSettleJudge>(); }

bool ExperimentRunner::Judged(const ExperimentPhase& p) const {
  return judge_ != nullptr && p.phase == samara::run_marker_t::PHASE_SETTLE && p.step >= 0 &&
         p.step < planned_steps();
}

bool ExperimentRunner::judging() const {
  return started_ && !done_ && index_ < phases_.size() && Judged(phases_[index_]);
}

std::optional<ExperimentPhase> ExperimentRunner::Update(int64_t t_us) {
  if (done_) return std::nullopt;
  if (!started_) {
    started_ = true;
    phase_start_us_ = t_us;
    if (Judged(phases_[0])) judge_->Begin(phases_[0], t_us);
    return phases_[0];
  }
  bool changed = false;
  while (index_ < phases_.size()) {
    const ExperimentPhase& p = phases_[index_];
    if (Judged(p)) {
      const SettleVerdict v = judge_->Update(t_us);
      if (v == SettleVerdict::kSettling) break;
      // The MEASURE window that follows says how its settle ended.
      if (index_ + 1 < phases_.size() && phases_[index_ + 1].phase == samara::run_marker_t::PHASE_MEASURE) {
        phases_[index_ + 1].settled = SettledCode(v);
        phases_[index_ + 1].settle_time_s = (t_us - phase_start_us_) * 1e-6;
      }
      if (v == SettleVerdict::kTimedOut) ++unsettled_;
      phase_start_us_ = t_us;
    } else {
      const int64_t length_us = static_cast<int64_t>(std::llround(p.duration_s * 1e6));
      if (t_us - phase_start_us_ < length_us) break;
      if (index_ + 1 < phases_.size() && phases_[index_ + 1].phase == samara::run_marker_t::PHASE_MEASURE) {
        phases_[index_ + 1].settle_time_s = p.duration_s;
      }
      phase_start_us_ += length_us;
    }
    ++index_;
    changed = true;
    if (index_ < phases_.size() && Judged(phases_[index_])) judge_->Begin(phases_[index_], phase_start_us_);
  }
  if (index_ >= phases_.size()) {
    done_ = true;
    ExperimentPhase d;
    d.phase = samara::run_marker_t::PHASE_DONE;
    d.step = static_cast<int32_t>(phases_.back().step);
    return d;
  }
  if (changed) return phases_[index_];
  return std::nullopt;
}

}  // namespace samara::runtime
