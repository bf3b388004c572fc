#include "lib/reduction/windows.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>

namespace samara::reduction {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Samples ahead to prefetch in the passes over a window (one cache line
// each): the series is many megabytes, read once per window.
constexpr size_t kPrefetchSamples = 32;
// A phase planned longer than 30 years is no plan's: its marker bounds
// nothing, and its µs count could overflow the clock it is added to.
constexpr double kMaxPhaseS = 1e9;

// Index range [first, last) of samples with utime in [t0, t1).
template <typename Sample>
std::pair<size_t, size_t> Range(const std::vector<Sample>& s, int64_t t0, int64_t t1) {
  auto by_time = [](const Sample& a, int64_t t) { return a.utime < t; };
  auto first = std::lower_bound(s.begin(), s.end(), t0, by_time);
  auto last = std::lower_bound(first, s.end(), std::max(t0, t1), by_time);
  return {static_cast<size_t>(first - s.begin()), static_cast<size_t>(last - s.begin())};
}

template <typename Sample>
bool IsTimeOrdered(const std::vector<Sample>& s) {
  return std::is_sorted(s.begin(), s.end(),
                        [](const Sample& a, const Sample& b) { return a.utime < b.utime; });
}

template <typename Sample>
double MedianIntervalRateHz(const std::vector<Sample>& s) {
  if (s.size() < 3) return kNaN;
  const size_t intervals = s.size() - 1;
  const size_t take = std::min<size_t>(intervals, 4096);
  std::vector<int64_t> d;
  d.reserve(take);
  for (size_t k = 0; k < take; ++k) {
    const size_t i = k * intervals / take;
    int64_t dt = 0;  // any clock a log holds: a difference may not fit
    if (!__builtin_sub_overflow(s[i + 1].utime, s[i].utime, &dt) && dt > 0) d.push_back(dt);
  }
  if (d.size() < 2) return kNaN;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return 1e6 / static_cast<double>(*mid);
}

// Sequence losses of a counted series inside a window. A jump that is no
// loss — backwards, or more than the time between the samples can hold at
// 1.5× the nominal rate — is a reset (a device restart), never a loss: a
// drop count must not exceed what a gap can mean. Gaps that straddle the
// window's edges are shared by time (the missing samples spread evenly over
// the gap, those inside the window counted).
template <typename Sample>
class SequenceCounter {
 public:
  SequenceCounter(double rate_Hz, StreamCount* count) : rate_Hz_(rate_Hz), count_(count) {}

  // Samples a, b consecutive inside the window.
  void Between(const Sample& a, const Sample& b) {
    const int64_t d = Intervals(a, b);
    if (d == 0) {
      ++count_->resets;
    } else {
      count_->lost += d - 1;
    }
  }
  // The gap before the window's first sample and after its last.
  void Edges(const std::vector<Sample>& s, size_t first, size_t last, int64_t t0, int64_t t1) {
    if (first >= last) return;
    if (first > 0) Edge(s[first - 1], s[first], t0, /*count_from_t=*/true);
    if (last < s.size()) Edge(s[last - 1], s[last], t1, /*count_from_t=*/false);
  }

 private:
  // Intervals (samples missing + 1) between a and b; 1 for none, 0 for a reset.
  int64_t Intervals(const Sample& a, const Sample& b) const {
    if (b.sequence < 0 || a.sequence < 0) return 1;
    const uint32_t d = static_cast<uint32_t>(b.sequence - a.sequence);
    if (d == 1) return 1;
    const double dt_s = (static_cast<double>(b.utime) - static_cast<double>(a.utime)) * 1e-6;
    const double most = std::isfinite(rate_Hz_) ? dt_s * rate_Hz_ * 1.5 + 2.0 : 65536.0;
    if (d == 0 || static_cast<double>(d - 1) > most) return 0;
    return static_cast<int64_t>(d);
  }
  // ceil((t − a)·d / span) within [0, d], in 128 bits: a log another tool
  // wrote may hold any timestamps, and (t − a)·d of two far-apart ones
  // overflows 64 (found by test/fuzz/replay/fuzz_replay_log.cc). Outside
  // [0, d] the callers' clamps give the same counts.
  static int64_t MissingIndex(int64_t t, int64_t a, __int128 span, int64_t d) {
    const __int128 num = (static_cast<__int128>(t) - a) * d;
    const __int128 q = num >= 0 ? (num + span - 1) / span : -((-num) / span);
    return static_cast<int64_t>(std::clamp<__int128>(q, 0, d));
  }
  // Missing sample j (1..d−1) between a and b is at a + j·span/d; count
  // those at or after t (window start) or before t (window end).
  void Edge(const Sample& a, const Sample& b, int64_t t, bool count_from_t) {
    const int64_t d = Intervals(a, b);
    if (d == 0) {
      ++count_->resets;
      return;
    }
    const __int128 span = static_cast<__int128>(b.utime) - a.utime;
    if (d == 1 || span <= 0) return;
    if (count_from_t) {
      const int64_t j_min = std::max<int64_t>(1, MissingIndex(t, a.utime, span, d));
      count_->lost += std::max<int64_t>(0, d - j_min);
    } else {
      const int64_t j_max = MissingIndex(t, a.utime, span, d) - 1;
      count_->lost += std::clamp<int64_t>(j_max, 0, d - 1);
    }
  }

  double rate_Hz_;
  StreamCount* count_;
};

bool AllFinite(const Wrench& w) {
  for (double x : w) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// The wrench axes the kind reads: spikes are counted on these.
std::vector<int> AxesOfKind(const std::string& kind, const LoadCellGeometry& g) {
  if (kind == "motor") return {};
  if (kind == "hil") return {kFz, kTz};
  if (kind == "tare" || kind == "prop") return {kTz};
  return {g.thrust_axis, kTz};
}

PrimaryStream PrimaryOf(const std::string& kind, const RunSeries& run) {
  if (kind == "motor") {
    if (!run.tach.empty()) return PrimaryStream::kTach;
    if (!run.power.empty()) return PrimaryStream::kPower;
    return PrimaryStream::kSupply;
  }
  if (kind == "hil" && !run.power.empty()) return PrimaryStream::kPower;
  return PrimaryStream::kWrench;
}

// Runs the settle detector over a window's SETTLE phase (and on into the
// window, to say when it would have settled), as the live runner does. The
// detector's two load windows are fitted into the recorded settle phase
// (at most half of it each), so a schedule's short fixed settle time is
// judged on what it held. The detector confirms settling only once both
// of its windows are past the transient, so on a fixed-time schedule it
// often settles a little into the window: then the window counts as
// settled when dropping its start would move the mean by no more than the
// detector's own drift tolerance.
void CheckSettle(const RunSeries& run, const BiasModel& bias, const PhaseMarker& settle_marker,
                 MeasureWindow* w, const WindowOptions& opt) {
  SettleCriteria c = opt.settle;
  const int64_t t_start = settle_marker.utime;
  const int64_t t_measure = w->marker.utime;
  const double settle_s = (t_measure - t_start) * 1e-6;
  if (c.load_window_s > 0.0) c.load_window_s = std::min(c.load_window_s, settle_s / 2.0);
  if (c.rate_window_s > 0.0) c.rate_window_s = std::min(c.rate_window_s, settle_s / 5.0);
  if (!(c.load_window_s > 0.0) && opt.settle.load_window_s > 0.0)
    return;  // no settle phase to judge
  const int64_t timeout_us = static_cast<int64_t>(std::llround(c.timeout_s * 1e6));
  const int64_t t_limit = std::min(w->end_utime, t_start + timeout_us + 1);
  const std::string& kind = w->marker.kind;

  // The load signal: the tachometer for a motor sweep, else the kind's one
  // load-cell axis with its sign (SettleSignal), bias-free so the drift
  // tolerance is a fraction of the load itself.
  const bool tach = kind == "motor";
  int axis = 0;
  double sign = 1.0;
  if (!tach) {
    Wrench unit{};
    for (int a = 0; a < 6; ++a) {
      Wrench e{};
      e[a] = 1.0;
      unit[a] = SettleSignal(kind, e, opt.geometry);
    }
    axis = static_cast<int>(
        std::find_if(unit.begin(), unit.end(), [](double u) { return u != 0.0; }) - unit.begin());
    if (axis == 6) return;
    sign = unit[axis];
  }
  const size_t n_all = tach ? run.tach.size() : run.wrench.size();
  auto utime_at = [&](size_t k) { return tach ? run.tach[k].utime : run.wrench[k].utime; };
  BiasModel::Piece piece = bias.PieceAt(t_start);
  auto value_at = [&](size_t k) {
    if (tach) return run.tach[k].value;
    const WrenchSample& ws = run.wrench[k];
    if (ws.utime >= piece.until || ws.utime < piece.from) piece = bias.PieceAt(ws.utime);
    return sign * (ws.wrench[axis] - piece.At(ws.utime, axis));
  };
  auto range = [&](int64_t t0, int64_t t1) {
    return tach ? Range(run.tach, t0, t1) : Range(run.wrench, t0, t1);
  };

  SettleDetector d(c, settle_marker.setpoint_rate_rad_per_s, t_start);
  // Not a structured binding: clang 14 (the sanitizer build's) cannot
  // capture one in the lambda below.
  const auto rate_range = Range(run.rate, t_start, t_limit);
  const size_t rl = rate_range.second;
  size_t ri = rate_range.first;
  SettleState s = SettleState::kSettling;
  bool judged_at_start = false;
  SettleState at_start = SettleState::kSettling;
  std::string note_at_start;
  auto evaluate = [&](int64_t t) {
    for (; ri < rl && run.rate[ri].utime <= t; ++ri)
      d.AddRate(run.rate[ri].utime, run.rate[ri].rate_rad_per_s);
    s = d.Update(t);
  };
  auto judge_start = [&](int64_t t) {  // before the first sample of the window
    if (!judged_at_start && t >= t_measure) {
      judged_at_start = true;
      if (s == SettleState::kSettling) evaluate(t_measure);
      at_start = s;
      note_at_start = d.Describe();
    }
  };
  auto [f, l] = range(t_start, t_limit);
  for (size_t k = f; k < l && k < n_all && s == SettleState::kSettling; ++k) {
    if (!tach && k + kPrefetchSamples < l) __builtin_prefetch(&run.wrench[k + kPrefetchSamples]);
    judge_start(utime_at(k));
    const double v = value_at(k);
    d.AddLoad(utime_at(k), v);
    evaluate(utime_at(k));
  }
  judge_start(t_measure);
  if (s == SettleState::kSettling && t_limit > t_start + timeout_us) evaluate(t_start + timeout_us);

  w->settle_checked = true;
  if (s == SettleState::kSettled) w->settle_time_s = d.settle_time_s();
  if (at_start == SettleState::kSettled) {
    w->settle = SettleState::kSettled;
    return;
  }
  if (s == SettleState::kTimedOut) {
    w->settle = SettleState::kTimedOut;
    w->settle_note = d.Describe();
    return;
  }
  if (s != SettleState::kSettled) {
    w->settle = SettleState::kSettling;
    w->settle_note = "not settled by the end of the window: " + d.Describe();
    return;
  }
  // Settled inside the window: does its unsettled start matter?
  RunningStats all, settled;
  auto [wf, wl] = range(w->start_utime, w->end_utime);
  for (size_t k = wf; k < wl; ++k) {
    const double v = value_at(k);
    if (!std::isfinite(v)) continue;
    all.Add(v);
    if (utime_at(k) >= d.decided_utime()) settled.Add(v);
  }
  const MeanAndSd a = all.Get(), b = settled.Get();
  const double into_s = (d.decided_utime() - t_measure) * 1e-6;
  if (b.n < 2) {
    w->settle = SettleState::kSettling;
    w->settle_note = fmt::format("settled only {:.2f} s into the window ({} at its start)", into_s,
                                 note_at_start);
    return;
  }
  const double shift = std::abs(a.mean - b.mean);
  const double tolerance =
      std::max({c.load_drift_tolerance, c.load_drift_fraction * std::abs(b.mean),
                c.load_drift_sigmas * a.se()});
  if (shift <= tolerance) {
    w->settle = SettleState::kSettled;
    w->settle_note = fmt::format(
        "settled {:.2f} s into the window; its start moves the mean by only {:.3g} "
        "(tolerance {:.3g})",
        into_s, shift, tolerance);
  } else {
    w->settle = SettleState::kSettling;
    w->settle_note = fmt::format(
        "settled {:.2f} s into the window, and its unsettled start moves the mean by {:.3g} "
        "(tolerance {:.3g}; {} at its start)",
        into_s, shift, tolerance, note_at_start);
  }
}

// Where a phase ends when the marker after it ends it at `next` (the next
// marker's time or the end of the data): there, unless that is later than
// its planned duration allows (1 % + 50 ms for a late marker) — then the
// next marker is missing and the phase ends at its planned duration, so
// it never runs on into the next phase's data.
int64_t PhaseEnd(const PhaseMarker& m, int64_t next, bool* limited = nullptr) {
  // Beyond kMaxPhaseS a plan duration says nothing a log's clock can hold.
  if (!std::isfinite(m.planned_duration_s) || !(m.planned_duration_s > 0.0) ||
      m.planned_duration_s > kMaxPhaseS) {
    return next;
  }
  const int64_t planned = m.utime + static_cast<int64_t>(std::llround(m.planned_duration_s * 1e6));
  const int64_t latest =
      m.utime + static_cast<int64_t>(std::llround(m.planned_duration_s * 1.01e6)) + 50'000;
  if (next <= latest) return next;
  if (limited != nullptr) *limited = true;
  return planned;
}

// A stop or a fault publishes no marker: the drive ramps the turntable to
// zero and switches the supply off while the log goes on. The window ends
// after the last turntable state whose commanded rate is still the one it
// began with, or at the first supply state of the motors' channel that is
// off in a window with a voltage.
void CutWhereTheRigLeftTheSetpoint(const RunSeries& run, int supply_channel, MeasureWindow* w) {
  int64_t cut = w->end_utime;
  auto [rf, rl] = Range(run.rate, w->start_utime, w->end_utime);
  double c0 = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = rf; k < rl; ++k) {
    const double c = run.rate[k].commanded_rad_per_s;
    if (!std::isfinite(c)) continue;
    if (!std::isfinite(c0)) {
      c0 = c;
    } else if (std::abs(c - c0) > std::max(1e-3, 1e-4 * std::abs(c0))) {
      // The command changed after the last state that still had c0: end
      // there, keeping nothing of unknown setpoint.
      cut = run.rate[k - 1].utime + 1;
      w->cut_by = fmt::format("the turntable was commanded from {:.4g} to {:.4g} rad/s", c0, c);
      break;
    }
  }
  if (std::isfinite(w->marker.setpoint_voltage_V)) {
    auto [sf, sl] = Range(run.supply, w->start_utime, cut);
    for (size_t k = sf; k < sl; ++k) {
      if (run.supply[k].channel == supply_channel && !run.supply[k].output_on) {
        cut = run.supply[k].utime;
        w->cut_by = "the supply's output went off";
        break;
      }
    }
  }
  w->end_utime = std::max(w->start_utime, cut);
}

}  // namespace

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kRest:
      return "rest";
    case Phase::kSettle:
      return "settle";
    case Phase::kMeasure:
      return "measure";
    case Phase::kDone:
      return "done";
  }
  return "?";
}

const char* PrimaryStreamName(PrimaryStream s) {
  switch (s) {
    case PrimaryStream::kWrench:
      return "load-cell";
    case PrimaryStream::kPower:
      return "power-sensor";
    case PrimaryStream::kSupply:
      return "supply";
    case PrimaryStream::kTach:
      return "tachometer";
  }
  return "?";
}

Result<WrenchAxis> ParseWrenchAxis(const std::string& name) {
  std::string lower;
  for (char c : name)
    lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  for (int i = 0; i < 6; ++i) {
    std::string n = kWrenchAxisNames[i];
    n[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(n[0])));
    if (lower == n) return static_cast<WrenchAxis>(i);
  }
  return InvalidArgumentError("unknown load-cell axis '" + name +
                              "' (use Fx, Fy, Fz, Tx, Ty or Tz)");
}

bool IsRunKind(const std::string& kind) {
  return kind == "wing" || kind == "tare" || kind == "motor" || kind == "prop" || kind == "hil";
}

Wrench BiasModel::At(int64_t utime) const {
  Wrench b{};
  if (knots.empty()) return b;
  if (utime <= knots.front().utime) return knots.front().mean;
  if (utime >= knots.back().utime) return knots.back().mean;
  size_t k = 1;
  while (k < knots.size() && knots[k].utime < utime) ++k;
  const BiasKnot& a = knots[k - 1];
  const BiasKnot& c = knots[k];
  const double f = static_cast<double>(utime - a.utime) / static_cast<double>(c.utime - a.utime);
  for (int i = 0; i < 6; ++i) b[i] = a.mean[i] + f * (c.mean[i] - a.mean[i]);
  return b;
}

BiasModel::Piece BiasModel::PieceAt(int64_t utime) const {
  Piece p;
  constexpr int64_t kForever = std::numeric_limits<int64_t>::max();
  p.from = utime;
  p.until = kForever;
  if (knots.empty()) return p;
  if (utime < knots.front().utime) {
    // Constant here, so `from` is the time asked for: t − from stays
    // small for every t of the piece, where INT64_MIN would overflow it.
    p.until = knots.front().utime;
    p.at = knots.front().mean;
    return p;
  }
  if (utime >= knots.back().utime) {
    p.from = knots.back().utime;
    p.at = knots.back().mean;
    return p;
  }
  size_t k = 1;
  while (k < knots.size() && knots[k].utime <= utime) ++k;
  const BiasKnot& a = knots[k - 1];
  const BiasKnot& c = knots[k];
  p.from = a.utime;
  p.until = c.utime;
  p.at = a.mean;
  const double span = static_cast<double>(c.utime - a.utime);
  for (int i = 0; i < 6; ++i) p.slope_per_us[i] = (c.mean[i] - a.mean[i]) / span;
  return p;
}

Wrench BiasModel::Drift() const {
  Wrench d{};
  if (!drift_available()) return d;
  for (int i = 0; i < 6; ++i) d[i] = knots.back().mean[i] - knots.front().mean[i];
  return d;
}

Wrench BiasModel::DriftPerS() const {
  Wrench d = Drift();
  if (!drift_available()) return d;
  const double dt_s = (static_cast<double>(knots.back().utime) - static_cast<double>(knots.front().utime)) * 1e-6;
  for (double& x : d) x = dt_s > 0.0 ? x / dt_s : 0.0;
  return d;
}

StreamRates EstimateStreamRates(const RunSeries& run) {
  StreamRates r;
  r.wrench_Hz = MedianIntervalRateHz(run.wrench);
  r.rate_Hz = MedianIntervalRateHz(run.rate);
  r.power_Hz = MedianIntervalRateHz(run.power);
  r.tach_Hz = MedianIntervalRateHz(run.tach);
  // One supply state per channel per poll: the rate of the motors' channel
  // is what a window counts, so estimate on channel 1's share.
  std::vector<SupplySample> one;
  for (const SupplySample& s : run.supply) {
    if (s.channel == 1) one.push_back(s);
  }
  r.supply_Hz = MedianIntervalRateHz(one.empty() ? run.supply : one);
  return r;
}

StreamRates MergeStreamRates(const StreamRates& given, const StreamRates& estimated) {
  auto pick = [](double g, double e) { return std::isfinite(g) && g > 0.0 ? g : e; };
  return {pick(given.wrench_Hz, estimated.wrench_Hz), pick(given.rate_Hz, estimated.rate_Hz),
          pick(given.power_Hz, estimated.power_Hz), pick(given.supply_Hz, estimated.supply_Hz),
          pick(given.tach_Hz, estimated.tach_Hz)};
}

std::string FormatSteps(const std::vector<int>& steps) {
  std::string out;
  for (size_t i = 0; i < steps.size();) {
    size_t j = i;
    while (j + 1 < steps.size() && steps[j + 1] == steps[j] + 1) ++j;
    if (!out.empty()) out += ", ";
    out += j == i ? fmt::format("{}", steps[i])
                  : fmt::format("{}{}{}", steps[i], j == i + 1 ? ", " : "–", steps[j]);
    i = j + 1;
  }
  return out;
}

Result<RunWindows> ReduceWindows(const RunSeries& run, const StreamRates& rates,
                                 const WindowOptions& opt) {
  if (run.markers.empty())
    return InvalidArgumentError("no run markers: nothing says where a window starts");
  if (!IsTimeOrdered(run.markers)) return InvalidArgumentError("run markers are not in time order");
  // Each series is in time order (the load cell's within every range read,
  // between binary-search edges inside the markers' span), so its ends and
  // the markers' bound every time the reduction subtracts.
  auto plausible = [](const auto& series) {
    return series.empty() ||
           (IsPlausibleUtime(series.front().utime) && IsPlausibleUtime(series.back().utime));
  };
  if (!plausible(run.markers) || !plausible(run.wrench) || !plausible(run.rate) ||
      !plausible(run.power) || !plausible(run.supply) || !plausible(run.tach)) {
    return OutOfRangeError(fmt::format(
        "sample times beyond ±{} µs (73,000 years): the log's clock is corrupt", kMaxAbsUtime));
  }
  // The load cell's series is most of the memory: its order is checked in
  // the passes that read it (every sample of every window and rest, and
  // the edges the binary searches find), not by a pass of its own.
  if (!IsTimeOrdered(run.rate) || !IsTimeOrdered(run.power) || !IsTimeOrdered(run.supply) ||
      !IsTimeOrdered(run.tach)) {
    return InvalidArgumentError("samples are not in time order");
  }
  const Status unordered = InvalidArgumentError("load-cell samples are not in time order");
  auto ordered_range = [&](size_t f, size_t l) {
    if (f > 0 && f < run.wrench.size() && run.wrench[f - 1].utime > run.wrench[f].utime)
      return false;
    if (l > f && l < run.wrench.size() && run.wrench[l - 1].utime > run.wrench[l].utime)
      return false;
    return true;
  };
  if (!(opt.rest_use_fraction > 0.0 && opt.rest_use_fraction <= 1.0)) {
    return OutOfRangeError(
        fmt::format("rest_use_fraction must be in (0, 1], got {}", opt.rest_use_fraction));
  }
  if (!(opt.discard_s >= 0.0) || !(opt.discard_s <= kMaxPhaseS)) {
    return OutOfRangeError(fmt::format("discard_s must be in [0, {:g}] s, got {}", kMaxPhaseS, opt.discard_s));
  }
  if (opt.check_settle) SAMARA_RETURN_IF_ERROR(ValidateSettleCriteria(opt.settle));

  RunWindows out;
  out.rates = rates;
  int64_t end_of_data = run.markers.back().utime;
  auto extend = [&](const auto& s) {
    if (!s.empty()) end_of_data = std::max(end_of_data, s.back().utime + 1);
  };
  extend(run.wrench);
  extend(run.rate);
  extend(run.power);
  extend(run.supply);
  extend(run.tach);
  out.kind = opt.kind;
  for (const PhaseMarker& m : run.markers) {
    if (!m.kind.empty() && out.kind.empty()) out.kind = m.kind;
    out.planned_steps = std::max(out.planned_steps, m.planned_steps);
    if (m.phase == Phase::kDone) out.finished = true;
  }
  const int64_t discard_us = static_cast<int64_t>(std::llround(opt.discard_s * 1e6));

  // Bias knots from every REST period with load-cell samples.
  int invalid_rest = 0;
  for (size_t m = 0; m < run.markers.size(); ++m) {
    if (run.markers[m].phase != Phase::kRest) continue;
    const int64_t t0 = run.markers[m].utime;
    const int64_t t1 = PhaseEnd(
        run.markers[m], m + 1 < run.markers.size() ? run.markers[m + 1].utime : end_of_data);
    const int64_t from = t1 - static_cast<int64_t>(std::llround((t1 - t0) * opt.rest_use_fraction));
    auto [first, last] = Range(run.wrench, from, t1);
    if (!ordered_range(first, last)) return unordered;
    std::array<RunningStats, 6> axis;
    RunningStats time;
    for (size_t k = first; k < last; ++k) {
      const WrenchSample& s = run.wrench[k];
      if (k + kPrefetchSamples < last) __builtin_prefetch(&run.wrench[k + kPrefetchSamples]);
      if (k > first && s.utime < run.wrench[k - 1].utime) return unordered;
      if (!AllFinite(s.wrench)) {
        ++invalid_rest;
        continue;
      }
      for (int a = 0; a < 6; ++a) axis[a].Add(s.wrench[a]);
      time.Add(static_cast<double>(s.utime - from));
    }
    if (axis[0].n() < opt.min_wrench_samples) continue;
    BiasKnot knot;
    knot.utime = from + static_cast<int64_t>(std::llround(time.Get().mean));
    for (int a = 0; a < 6; ++a) knot.mean[a] = axis[a].Get().mean;
    knot.n = axis[0].n();
    knot.step = run.markers[m].step;
    out.bias.knots.push_back(knot);
  }
  if (invalid_rest > 0) {
    out.notes.push_back(
        fmt::format("{} non-finite load-cell samples in rest periods skipped", invalid_rest));
  }
  if (out.bias.knots.empty() && !run.wrench.empty()) {
    out.notes.push_back("no rest period with load-cell samples: no bias removed");
  }

  const BiasModel no_bias;
  std::set<int> measured;
  for (size_t m = 0; m < run.markers.size(); ++m) {
    const PhaseMarker& marker = run.markers[m];
    if (marker.phase != Phase::kMeasure) continue;
    measured.insert(marker.step);
    MeasureWindow w;
    w.marker = marker;
    if (!opt.kind.empty() || w.marker.kind.empty()) w.marker.kind = out.kind;
    w.ended_by_marker = m + 1 < run.markers.size();
    w.start_utime = marker.utime + discard_us;
    const int64_t end = PhaseEnd(marker, w.ended_by_marker ? run.markers[m + 1].utime : end_of_data,
                                 &w.limited_to_plan);
    w.end_utime = std::max(w.start_utime, end);
    CutWhereTheRigLeftTheSetpoint(run, opt.supply_channel, &w);
    const std::string& kind = w.marker.kind;

    // Load cell, bias removed sample by sample.
    {
      // One pass for the means, SDs, extremes and sequence gaps; a second
      // for spikes only when an extreme says there may be one.
      auto [f, l] = Range(run.wrench, w.start_utime, w.end_utime);
      std::array<RunningStats, 6> axis;
      Wrench lo, hi;
      lo.fill(std::numeric_limits<double>::infinity());
      hi.fill(-std::numeric_limits<double>::infinity());
      SequenceCounter<WrenchSample> gaps(rates.wrench_Hz, &w.wrench_count);
      const BiasModel& bias = opt.remove_bias ? out.bias : no_bias;
      BiasModel::Piece piece = bias.PieceAt(w.start_utime);
      if (!ordered_range(f, l)) return unordered;
      for (size_t k = f; k < l; ++k) {
        const WrenchSample& s = run.wrench[k];
        if (k + kPrefetchSamples < l) __builtin_prefetch(&run.wrench[k + kPrefetchSamples]);
        if (k > f) {
          if (s.utime < run.wrench[k - 1].utime) return unordered;
          gaps.Between(run.wrench[k - 1], s);
        }
        if (!AllFinite(s.wrench)) {
          ++w.wrench_count.invalid;
          continue;
        }
        if (s.utime >= piece.until) piece = bias.PieceAt(s.utime);
        const Wrench b = piece.At(s.utime);
        for (int a = 0; a < 6; ++a) {
          const double x = s.wrench[a] - b[a];
          axis[a].Add(x);
          lo[a] = std::min(lo[a], x);
          hi[a] = std::max(hi[a], x);
        }
      }
      for (int a = 0; a < 6; ++a) w.wrench[a] = axis[a].Get();
      w.wrench_count.n = axis[0].n();
      gaps.Edges(run.wrench, f, l, w.start_utime, w.end_utime);
      w.bias = bias.At(std::midpoint(w.start_utime, w.end_utime));
      for (int a : AxesOfKind(kind, opt.geometry)) {
        const MeanAndSd& st = w.wrench[a];
        if (!(st.sd > 0.0)) continue;
        const double limit = opt.spike_sigmas * st.sd;
        if (hi[a] - st.mean <= limit && st.mean - lo[a] <= limit)
          continue;  // none beyond the limit
        piece = bias.PieceAt(w.start_utime);
        for (size_t k = f; k < l; ++k) {
          const WrenchSample& s = run.wrench[k];
          if (!AllFinite(s.wrench)) continue;
          if (s.utime >= piece.until) piece = bias.PieceAt(s.utime);
          const double x = s.wrench[a] - piece.At(s.utime, a);
          if (std::abs(x - st.mean) > limit) ++w.spikes;
        }
      }
    }
    // Turntable.
    {
      auto [f, l] = Range(run.rate, w.start_utime, w.end_utime);
      RunningStats st;
      for (size_t k = f; k < l; ++k) {
        if (!std::isfinite(run.rate[k].rate_rad_per_s)) {
          ++w.rate_count.invalid;
          continue;
        }
        st.Add(run.rate[k].rate_rad_per_s);
      }
      w.rate_rad_per_s = st.Get();
      w.rate_count.n = st.n();
    }
    // Tachometer.
    {
      auto [f, l] = Range(run.tach, w.start_utime, w.end_utime);
      RunningStats st;
      for (size_t k = f; k < l; ++k) {
        if (!std::isfinite(run.tach[k].value)) {
          ++w.tach_count.invalid;
          continue;
        }
        st.Add(run.tach[k].value);
      }
      w.tach_rad_per_s = st.Get();
      w.tach_count.n = st.n();
    }
    // Power sensor: u, i and the power u·i of each sample.
    {
      auto [f, l] = Range(run.power, w.start_utime, w.end_utime);
      RunningStats u, i, p;
      for (size_t k = f; k < l; ++k) {
        const PowerSample& s = run.power[k];
        if (!std::isfinite(s.voltage_V) || !std::isfinite(s.current_A)) {
          ++w.power_count.invalid;
          continue;
        }
        u.Add(s.voltage_V);
        i.Add(s.current_A);
        p.Add(s.voltage_V * s.current_A);
      }
      w.power_voltage_V = u.Get();
      w.power_current_A = i.Get();
      w.power_W = p.Get();
      w.power_count.n = u.n();
      SequenceCounter<PowerSample> gaps(rates.power_Hz, &w.power_count);
      for (size_t k = f + 1; k < l; ++k) gaps.Between(run.power[k - 1], run.power[k]);
      gaps.Edges(run.power, f, l, w.start_utime, w.end_utime);
    }
    // Supply: the motors' channel as the supply measures it.
    {
      auto [f, l] = Range(run.supply, w.start_utime, w.end_utime);
      RunningStats u, i;
      for (size_t k = f; k < l; ++k) {
        const SupplySample& s = run.supply[k];
        if (s.channel != opt.supply_channel) continue;
        if (!std::isfinite(s.voltage_V) || !std::isfinite(s.current_A)) {
          ++w.supply_count.invalid;
          continue;
        }
        u.Add(s.voltage_V);
        i.Add(s.current_A);
      }
      w.supply_voltage_V = u.Get();
      w.supply_current_A = i.Get();
      w.supply_count.n = u.n();
    }

    // Completeness on the kind's primary stream.
    w.primary = PrimaryOf(kind, run);
    const StreamCount* primary = &w.wrench_count;
    switch (w.primary) {
      case PrimaryStream::kWrench:
        w.primary_rate_Hz = rates.wrench_Hz;
        break;
      case PrimaryStream::kPower:
        w.primary_rate_Hz = rates.power_Hz;
        primary = &w.power_count;
        break;
      case PrimaryStream::kSupply:
        w.primary_rate_Hz = rates.supply_Hz;
        primary = &w.supply_count;
        break;
      case PrimaryStream::kTach:
        w.primary_rate_Hz = rates.tach_Hz;
        primary = &w.tach_count;
        break;
    }
    w.samples = primary->n;
    const double planned_s = marker.planned_duration_s - opt.discard_s;
    if (std::isfinite(marker.planned_duration_s) && marker.planned_duration_s > 0.0 &&
        std::isfinite(w.primary_rate_Hz) && w.primary_rate_Hz > 0.0) {
      w.planned_samples =
          static_cast<int64_t>(std::llround(std::max(0.0, planned_s) * w.primary_rate_Hz));
      const double accounted = static_cast<double>(primary->n + primary->lost + primary->invalid);
      w.complete =
          accounted >= opt.complete_fraction * static_cast<double>(w.planned_samples) - 1.0;
    } else {
      // A log from before planned durations: a window that ran until the
      // next marker is whole; one the log's end cut is not.
      w.complete = w.ended_by_marker;
    }
    const int min_primary = w.primary == PrimaryStream::kWrench ? opt.min_wrench_samples : 1;
    if (primary->n < min_primary) {
      w.unusable = fmt::format("{} {} samples in the window (need {})", primary->n,
                               PrimaryStreamName(w.primary), min_primary);
      w.complete = false;
    }

    if (opt.check_settle && m > 0 && run.markers[m - 1].phase == Phase::kSettle &&
        run.markers[m - 1].step == marker.step) {
      CheckSettle(run, opt.remove_bias ? out.bias : no_bias, run.markers[m - 1], &w, opt);
    }
    out.windows.push_back(std::move(w));
  }
  for (int s = 0; s < out.planned_steps; ++s) {
    if (!measured.count(s)) out.missing_steps.push_back(s);
  }
  return out;
}

}  // namespace samara::reduction
