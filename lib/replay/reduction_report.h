// A LogReduction as files and text: the points CSV of each kind (the
// columns the matching `samara sysid` command reads, first, then the
// window's counts and flags), the JSON of `samara reduce --json`, the
// summary table and the warnings an operator must see.
//
// CSV columns after the contract ones (docs/cli.md), for every kind:
//   step, setpoint_rate_rad_per_s, setpoint_voltage_V (empty: supply off),
//   n_samples (of the kind's primary stream), n_planned (empty: unknown),
//   lost (sequence gaps of that stream inside the window), complete (1/0),
//   spikes, outlier (1/0, kinds.h gives the rule), settled (1/0, empty when
//   not checked), start_utime, end_utime [µs].
// A value that is not finite is written as an empty cell, never "nan".
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lib/common/csv_writer.h"
#include "lib/replay/log_reduction.h"

namespace samara::replay {

// kind: wing, tare, motor, prop or hil (tare: the tare runs' points and a
// prop run's supply-off spins).
CsvWriter PointsCsv(const RecordedLog& log, const LogReduction& reduction, const std::string& kind);

nlohmann::json ReductionJson(const RecordedLog& log, const LogReduction& reduction);

// The table of the points of reduction.kind, with the bias drift and k_d.
std::string SummaryText(const RecordedLog& log, const LogReduction& reduction);

// One line each: incomplete windows (samples against planned), steps never
// measured, windows that gave no point and why, outliers, spikes, windows
// that began unsettled, what the reader skipped.
std::vector<std::string> Warnings(const RecordedLog& log, const LogReduction& reduction);

}  // namespace samara::replay
