#include "lib/reduction/settle_detector.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace samara::reduction {
namespace {

int64_t Micros(double s) { return static_cast<int64_t>(std::llround(s * 1e6)); }

}  // namespace

Status ValidateSettleCriteria(const SettleCriteria& c) {
  const std::pair<const char*, double> nonnegative[] = {
      {"rate_tolerance_rad_per_s", c.rate_tolerance_rad_per_s},
      {"rate_tolerance_fraction", c.rate_tolerance_fraction},
      {"rate_window_s", c.rate_window_s},
      {"load_window_s", c.load_window_s},
      {"load_drift_tolerance", c.load_drift_tolerance},
      {"load_drift_fraction", c.load_drift_fraction},
      {"load_drift_sigmas", c.load_drift_sigmas},
      {"min_settle_s", c.min_settle_s}};
  for (const auto& [name, v] : nonnegative) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      return InvalidArgumentError(
          fmt::format("settle criteria: {} must be finite and ≥ 0, got {}", name, v));
    }
  }
  if (!(c.timeout_s > 0.0) || !std::isfinite(c.timeout_s)) {
    return InvalidArgumentError(
        fmt::format("settle criteria: timeout_s must be positive, got {}", c.timeout_s));
  }
  // Durations become µs counts added to sample times: a day is more than
  // any settle, and past ~10^12 s the count overflows.
  const std::pair<const char*, double> durations[] = {{"rate_window_s", c.rate_window_s},
                                                      {"load_window_s", c.load_window_s},
                                                      {"min_settle_s", c.min_settle_s},
                                                      {"timeout_s", c.timeout_s}};
  for (const auto& [name, v] : durations) {
    if (v > kMaxSettleDurationS) {
      return InvalidArgumentError(fmt::format(
          "settle criteria: {} must be at most {} s (a day), got {}", name, kMaxSettleDurationS, v));
    }
  }
  if (c.min_load_samples < 2) {
    return InvalidArgumentError("settle criteria: min_load_samples must be at least 2");
  }
  return Status::Ok();
}

const char* SettleStateName(SettleState s) {
  switch (s) {
    case SettleState::kSettling:
      return "settling";
    case SettleState::kSettled:
      return "settled";
    case SettleState::kTimedOut:
      return "timed out";
  }
  return "?";
}

double SettleDetector::Sums::Var() const {
  if (n < 2) return 0.0;
  return std::max(0.0, (s2 - s * s / n) / (n - 1));
}

SettleDetector::SettleDetector(const SettleCriteria& criteria, double setpoint_rad_per_s,
                               int64_t start_utime)
    : c_(criteria),
      load_window_us_(Micros(criteria.load_window_s)),
      rate_window_us_(Micros(criteria.rate_window_s)),
      min_settle_us_(Micros(criteria.min_settle_s)),
      timeout_us_(Micros(criteria.timeout_s)),
      setpoint_(setpoint_rad_per_s),
      start_utime_(start_utime) {}

void SettleDetector::AddRate(int64_t utime, double rate_rad_per_s) {
  if (utime < start_utime_) return;
  if (!std::isfinite(rate_rad_per_s)) {
    ++diag_.invalid_samples;
    return;
  }
  rates_.emplace_back(utime, rate_rad_per_s);
  rate_sum_ += rate_rad_per_s;
}

void SettleDetector::AddLoad(int64_t utime, double value) {
  if (utime < start_utime_) return;
  if (!std::isfinite(value)) {
    ++diag_.invalid_samples;
    return;
  }
  if (!have_offset_) {
    have_offset_ = true;
    offset_ = value;
    first_load_utime_ = utime;
  }
  const double x = value - offset_;
  recent_.emplace_back(utime, x);
  recent_sums_.Add(x);
}

void SettleDetector::Slide(int64_t now) {
  const int64_t w = load_window_us_;
  while (!recent_.empty() && recent_.front().first < now - w) {
    older_.push_back(recent_.front());
    older_sums_.Add(recent_.front().second);
    recent_sums_.Remove(recent_.front().second);
    recent_.pop_front();
  }
  while (!older_.empty() && older_.front().first < now - 2 * w) {
    older_sums_.Remove(older_.front().second);
    older_.pop_front();
  }
  const int64_t rw = rate_window_us_;
  while (!rates_.empty() && rates_.front().first < now - rw) {
    rate_sum_ -= rates_.front().second;
    rates_.pop_front();
  }
  // Sums that add and remove for minutes drift by rounding; rebuild them
  // when a window empties.
  if (rates_.empty()) rate_sum_ = 0.0;
  if (recent_.empty()) recent_sums_ = {};
  if (older_.empty()) older_sums_ = {};
}

SettleState SettleDetector::Update(int64_t now) {
  if (state_ != SettleState::kSettling) return state_;
  Slide(now);

  if (c_.rate_window_s > 0.0) {
    diag_.rate_tolerance_rad_per_s =
        std::max(c_.rate_tolerance_rad_per_s, c_.rate_tolerance_fraction * std::abs(setpoint_));
    diag_.rate_samples = static_cast<int>(rates_.size());
    if (rates_.empty()) {
      diag_.rate_ok = false;
    } else {
      diag_.rate_mean_rad_per_s = rate_sum_ / static_cast<double>(rates_.size());
      diag_.rate_error_rad_per_s = std::abs(diag_.rate_mean_rad_per_s - setpoint_);
      diag_.rate_ok = diag_.rate_error_rad_per_s <= diag_.rate_tolerance_rad_per_s;
    }
  } else {
    diag_.rate_ok = true;
  }

  if (c_.load_window_s > 0.0) {
    const int64_t w = load_window_us_;
    const bool observed = have_offset_ && first_load_utime_ <= now - 2 * w;
    diag_.load_evaluated =
        observed && recent_sums_.n >= c_.min_load_samples && older_sums_.n >= c_.min_load_samples;
    if (diag_.load_evaluated) {
      const double m_recent = recent_sums_.Mean();
      const double m_older = older_sums_.Mean();
      const double se =
          std::sqrt(recent_sums_.Var() / recent_sums_.n + older_sums_.Var() / older_sums_.n);
      diag_.load_drift = std::abs(m_recent - m_older);
      diag_.load_tolerance =
          std::max({c_.load_drift_tolerance, c_.load_drift_fraction * std::abs(m_recent + offset_),
                    c_.load_drift_sigmas * se});
      diag_.load_ok = diag_.load_drift <= diag_.load_tolerance;
    } else {
      diag_.load_ok = false;
    }
  } else {
    diag_.load_ok = true;
  }

  const int64_t elapsed = now - start_utime_;
  if (diag_.rate_ok && diag_.load_ok && elapsed >= min_settle_us_) {
    state_ = SettleState::kSettled;
    decided_utime_ = now;
  } else if (elapsed >= timeout_us_) {
    state_ = SettleState::kTimedOut;
    decided_utime_ = start_utime_ + timeout_us_;
  }
  return state_;
}

std::string SettleDetector::Describe() const {
  if (state_ == SettleState::kSettled) {
    return fmt::format("settled after {:.2f} s", settle_time_s());
  }
  std::string why;
  if (!diag_.rate_ok && diag_.rate_samples == 0) {
    why = "no turntable samples yet";
  } else if (!diag_.rate_ok) {
    why = fmt::format("speed {:.4g} rad/s is {:.3g} from the setpoint {:.4g} (tolerance {:.3g})",
                      diag_.rate_mean_rad_per_s, diag_.rate_error_rad_per_s, setpoint_,
                      diag_.rate_tolerance_rad_per_s);
  }
  if (!diag_.load_ok) {
    if (!why.empty()) why += "; ";
    why += diag_.load_evaluated
               ? fmt::format("load moving mean drifts by {:.3g} (tolerance {:.3g})",
                             diag_.load_drift, diag_.load_tolerance)
               : std::string("not enough load-cell samples yet");
  }
  if (state_ == SettleState::kTimedOut) {
    return fmt::format("not settled within {:.1f} s: {}", c_.timeout_s, why);
  }
  return why.empty() ? std::string("settling") : why;
}

double SettleSignal(const std::string& kind, const Wrench& w, const LoadCellGeometry& g) {
  if (kind == "motor") return std::numeric_limits<double>::quiet_NaN();
  if (kind == "hil") return w[kFz];
  if (kind == "tare" || kind == "prop") return g.torque_sign * w[kTz];
  return g.thrust_sign * w[g.thrust_axis];  // wing, and logs that predate the kind
}

}  // namespace samara::reduction
