// A run's time series with its phases shaded: one figure per quantity
// (speed, force, torque, power), the REST / SETTLE / MEASURE periods of the
// schedule as coloured bands behind the traces. Generic (traces and spans
// of any source); RunTimeSeriesFigures makes the four panels of a recorded
// run (lib/reduction's RunSeries) for `samara run`, `samara replay` and
// `samara hil` alike. Long series are thinned to at most `max_points` per
// trace by keeping each bucket's minimum and maximum, so a spike or a
// dropout still shows.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "lib/reduction/samples.h"
#include "lib/report/figure.h"

namespace samara::report {

struct TimeSeriesTrace {
  std::string label;
  std::vector<double> t_s;  // time since the run's start
  std::vector<double> y;
  std::string color;  // "#rrggbb"; empty: gnuplot's own
};

struct PhaseSpan {
  double t0_s = 0.0;
  double t1_s = 0.0;
  reduction::Phase phase = reduction::Phase::kRest;
  std::string label;  // drawn above the band ("" for none)
};

struct TimeSeriesPanel {
  std::string title;
  std::string y_label;  // with the unit, e.g. "power u·i (W)"
  std::vector<TimeSeriesTrace> traces;
};

// The band colour of each phase (REST grey, SETTLE amber, MEASURE green).
std::string PhaseColor(reduction::Phase phase);

// min/max per bucket: at most max_points (≥ 4) points, first and last kept.
void Thin(const std::vector<double>& t, const std::vector<double>& y, size_t max_points,
          std::vector<double>* t_out, std::vector<double>* y_out);

// One figure: the panel's traces (thinned to max_points each) over the
// phase bands. Traces without a finite point are left out.
Figure TimeSeriesFigure(const TimeSeriesPanel& panel, const std::vector<PhaseSpan>& phases,
                        size_t max_points = 4000);

// The phases of a run from its markers: each marker starts a phase that
// lasts to the next (the last to `end_s`); MEASURE bands are labelled
// "1", "2", … in order. Times relative to `t0_utime`.
std::vector<PhaseSpan> PhasesFromMarkers(const std::vector<reduction::PhaseMarker>& markers,
                                         int64_t t0_utime, double end_s);

// The panels of a recorded run that hold data — speed (turntable Ω;
// tachometer ω on its own panel), force (F_x, F_y, F_z), torque (T_x, T_y,
// T_z), power (u·i of the power sensor, else of the supply) — as
// (stem, figure) pairs for FigureRenderer::RenderAll: STEM_PREFIX_speed,
// …_force, …_torque, …_power (…_rotor for the tachometer). `title` names
// the run. Load-cell values as recorded (the bias the rig applied; the
// drift is not removed here).
std::vector<std::pair<std::string, Figure>> RunTimeSeriesFigures(const reduction::RunSeries& run,
                                                                 const std::string& stem_prefix,
                                                                 const std::string& title,
                                                                 size_t max_points = 4000);

}  // namespace samara::report
