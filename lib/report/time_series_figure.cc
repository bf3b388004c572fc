#include "lib/report/time_series_figure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace samara::report {
namespace {

constexpr const char* kAxisColors[3] = {"#1f77b4", "#ff7f0e", "#2ca02c"};

bool AnyFinite(const std::vector<double>& y) {
  return std::any_of(y.begin(), y.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

std::string PhaseColor(reduction::Phase phase) {
  switch (phase) {
    case reduction::Phase::kRest:
      return "#bbbbbb";
    case reduction::Phase::kSettle:
      return "#f2c14e";
    case reduction::Phase::kMeasure:
      return "#7fc97f";
    case reduction::Phase::kDone:
      return "#dddddd";
  }
  return "#dddddd";
}

void Thin(const std::vector<double>& t, const std::vector<double>& y, size_t max_points,
          std::vector<double>* t_out, std::vector<double>* y_out) {
  t_out->clear();
  y_out->clear();
  const size_t n = std::min(t.size(), y.size());
  max_points = std::max<size_t>(max_points, 4);
  if (n <= max_points) {
    t_out->assign(t.begin(), t.begin() + n);
    y_out->assign(y.begin(), y.begin() + n);
    return;
  }
  // Two points (the bucket's min and max, in time order) per bucket.
  const size_t buckets = max_points / 2;
  for (size_t b = 0; b < buckets; ++b) {
    const size_t lo = b * n / buckets, hi = (b + 1) * n / buckets;
    size_t imin = lo, imax = lo;
    for (size_t i = lo; i < hi; ++i) {
      if (!std::isfinite(y[i])) continue;
      if (!std::isfinite(y[imin]) || y[i] < y[imin]) imin = i;
      if (!std::isfinite(y[imax]) || y[i] > y[imax]) imax = i;
    }
    const size_t first = std::min(imin, imax), second = std::max(imin, imax);
    t_out->push_back(t[first]);
    y_out->push_back(y[first]);
    if (second != first) {
      t_out->push_back(t[second]);
      y_out->push_back(y[second]);
    }
  }
}

Figure TimeSeriesFigure(const TimeSeriesPanel& panel, const std::vector<PhaseSpan>& phases,
                        size_t max_points) {
  Figure f;
  f.title = panel.title;
  f.x = {"t: time since the run's start (s)"};
  f.y = {panel.y_label};
  f.width_px = 900;
  f.height_px = 380;
  f.legend = "outside right top";
  for (const PhaseSpan& p : phases) {
    if (!(p.t1_s > p.t0_s)) continue;
    f.spans.push_back(Span(p.t0_s, p.t1_s, p.label, PhaseColor(p.phase)));
  }
  for (const TimeSeriesTrace& tr : panel.traces) {
    if (!AnyFinite(tr.y)) continue;
    Series s(tr.label);
    s.style = SeriesStyle::kLines;
    s.color = tr.color;
    s.line_width = 1.0;
    Thin(tr.t_s, tr.y, max_points, &s.x, &s.y);
    f.series.push_back(std::move(s));
  }
  return f;
}

std::vector<PhaseSpan> PhasesFromMarkers(const std::vector<reduction::PhaseMarker>& markers,
                                         int64_t t0_utime, double end_s) {
  std::vector<PhaseSpan> out;
  int measure = 0;
  for (size_t i = 0; i < markers.size(); ++i) {
    const reduction::PhaseMarker& m = markers[i];
    if (m.phase == reduction::Phase::kDone) continue;
    PhaseSpan p;
    p.phase = m.phase;
    p.t0_s = (m.utime - t0_utime) * 1e-6;
    p.t1_s = i + 1 < markers.size() ? (markers[i + 1].utime - t0_utime) * 1e-6 : end_s;
    if (m.phase == reduction::Phase::kMeasure) p.label = fmt::format("{}", ++measure);
    out.push_back(p);
  }
  return out;
}

std::vector<std::pair<std::string, Figure>> RunTimeSeriesFigures(const reduction::RunSeries& run,
                                                                 const std::string& stem_prefix,
                                                                 const std::string& title,
                                                                 size_t max_points) {
  // The run's clock starts at its first marker (or sample).
  int64_t t0 = std::numeric_limits<int64_t>::max(), t1 = std::numeric_limits<int64_t>::min();
  auto span = [&](int64_t u) {
    t0 = std::min(t0, u);
    t1 = std::max(t1, u);
  };
  for (const auto& m : run.markers) span(m.utime);
  if (!run.wrench.empty()) span(run.wrench.front().utime), span(run.wrench.back().utime);
  if (!run.rate.empty()) span(run.rate.front().utime), span(run.rate.back().utime);
  if (!run.power.empty()) span(run.power.front().utime), span(run.power.back().utime);
  if (!run.supply.empty()) span(run.supply.front().utime), span(run.supply.back().utime);
  if (!run.tach.empty()) span(run.tach.front().utime), span(run.tach.back().utime);
  std::vector<std::pair<std::string, Figure>> out;
  if (t0 > t1) return out;
  const auto secs = [t0](int64_t u) { return (u - t0) * 1e-6; };
  const std::vector<PhaseSpan> phases = PhasesFromMarkers(run.markers, t0, secs(t1));

  auto add = [&](const std::string& stem, TimeSeriesPanel panel) {
    panel.traces.erase(std::remove_if(panel.traces.begin(), panel.traces.end(),
                                      [](const TimeSeriesTrace& t) { return !AnyFinite(t.y); }),
                       panel.traces.end());
    if (panel.traces.empty()) return;
    out.emplace_back(stem_prefix + "_" + stem, TimeSeriesFigure(panel, phases, max_points));
  };

  if (!run.rate.empty()) {
    TimeSeriesTrace measured{"measured Omega", {}, {}, "#1f77b4"};
    TimeSeriesTrace commanded{"commanded", {}, {}, "#7f7f7f"};
    for (const auto& s : run.rate) {
      measured.t_s.push_back(secs(s.utime));
      measured.y.push_back(s.rate_rad_per_s);
      commanded.t_s.push_back(secs(s.utime));
      commanded.y.push_back(s.commanded_rad_per_s);
    }
    add("speed", {title + ": turntable speed", "Omega (rad/s)", {measured, commanded}});
  }
  if (!run.tach.empty()) {
    TimeSeriesTrace tach{"tachometer omega", {}, {}, "#9467bd"};
    for (const auto& s : run.tach) {
      tach.t_s.push_back(secs(s.utime));
      tach.y.push_back(s.value);
    }
    add("rotor", {title + ": rotor speed", "omega (rad/s)", {tach}});
  }
  if (!run.wrench.empty()) {
    for (int group = 0; group < 2; ++group) {
      std::vector<TimeSeriesTrace> traces(3);
      for (int a = 0; a < 3; ++a) {
        traces[a].label = reduction::kWrenchAxisNames[3 * group + a];
        traces[a].color = kAxisColors[a];
      }
      for (const auto& s : run.wrench) {
        for (int a = 0; a < 3; ++a) {
          traces[a].t_s.push_back(secs(s.utime));
          traces[a].y.push_back(s.wrench[3 * group + a]);
        }
      }
      if (group == 0)
        add("force", {title + ": load-cell force", "force (N)", traces});
      else
        add("torque", {title + ": load-cell torque", "torque (N m)", traces});
    }
  }
  TimeSeriesTrace power{"u i", {}, {}, "#d62728"};
  if (!run.power.empty()) {
    power.label = "u i (power sensor)";
    for (const auto& s : run.power) {
      power.t_s.push_back(secs(s.utime));
      power.y.push_back(s.voltage_V * s.current_A);
    }
  } else {
    power.label = "u i (supply readings, channel 1)";
    for (const auto& s : run.supply) {
      if (s.channel != 1) continue;
      power.t_s.push_back(secs(s.utime));
      power.y.push_back(s.voltage_V * s.current_A);
    }
  }
  if (!power.t_s.empty()) add("power", {title + ": electrical power", "power (W)", {power}});
  return out;
}

}  // namespace samara::report
