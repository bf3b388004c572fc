#include "lib/replay/log_reduction.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "lib/replay/rig_settings.h"
#include "lib/sysid/platform_drag_fit.h"

namespace samara::replay {
namespace {

using reduction::MeasureWindow;

std::string JoinKinds(const std::set<std::string>& kinds) {
  std::string out;
  for (const std::string& k : kinds) out += (out.empty() ? "" : " and ") + k;
  return out;
}

}  // namespace

size_t LogReduction::PointCount(const std::string& k) const {
  size_t n = 0;
  for (const RunReduction& r : runs) {
    if (k == "wing") n += r.wing.points.size();
    if (k == "tare") n += r.tare.points.size();
    if (k == "motor") n += r.motor.points.size();
    if (k == "prop") n += r.prop.points.size();
    if (k == "hil") n += r.hil.points.size();
  }
  return n;
}

Result<LogReduction> ReduceRecordedLog(const RecordedLog& log, const ReduceOptions& opt) {
  if (opt.kind && !reduction::IsRunKind(*opt.kind)) {
    return InvalidArgumentError(
        fmt::format("unknown run kind '{}' (use wing, tare, motor, prop or hil)", *opt.kind));
  }
  LogReduction out;
  std::set<std::string> kinds;

  for (size_t r = 0; r < log.runs.size(); ++r) {
    const RecordedRun& run = log.runs[r];
    if (run.series.markers.empty()) {
      out.notes.push_back(
          fmt::format("no run markers in the log ({} load-cell, {} turntable, {} power, {} supply, "
                      "{} tachometer samples): "
                      "nothing says where a window starts",
                      run.series.wrench.size(), run.series.rate.size(), run.series.power.size(),
                      run.series.supply.size(), run.series.tach.size()));
      continue;
    }
    RunReduction rr;
    rr.run = r;
    if (opt.kind) {
      rr.kind = *opt.kind;
      rr.kind_source = "--kind";
    } else if (!run.kind.empty()) {
      if (!reduction::IsRunKind(run.kind)) {
        return InvalidArgumentError(
            fmt::format("{}: run {} ({}): markers name an unknown kind '{}'; give --kind", log.path,
                        r, run.config, run.kind));
      }
      rr.kind = run.kind;
      rr.kind_source = "markers";
    } else {
      rr.kind = "wing";
      rr.kind_source = "markers predate kind: wing";
    }

    RigSettings rig;
    if (!run.rig_toml.empty()) {
      auto parsed = ParseRigSettings(run.rig_toml, run.rig_source);
      if (!parsed.ok()) return InvalidArgumentError(log.path + ": " + parsed.status().message());
      rig = *parsed;
    }
    // Geometry: the rig file's, then the options over it.
    if (rig.geometry) {
      rr.geometry = *rig.geometry;
      rr.geometry_source = run.rig_source + " " + rig.geometry_source;
    } else if (rr.kind == "wing" && (!opt.arm_m || !opt.thrust_axis)) {
      return InvalidArgumentError(
          fmt::format("{}: {}: the log records no rig file with the load-cell geometry; give --arm "
                      "and --thrust-axis (and the "
                      "signs if not +1)",
                      log.path, run.rig_toml.empty() ? "no rig file" : run.rig_source));
    } else {
      rr.geometry_source = "options";
      if (rr.kind != "wing" && rr.kind != "motor" && !opt.torque_sign) {
        out.notes.push_back(
            fmt::format("run {}: no load-cell geometry in the log: torque sign +1 assumed", r));
      }
    }
    if (opt.arm_m) rr.geometry.arm_m = *opt.arm_m;
    if (opt.thrust_axis) rr.geometry.thrust_axis = *opt.thrust_axis;
    if (opt.thrust_sign) rr.geometry.thrust_sign = *opt.thrust_sign;
    if (opt.torque_sign) rr.geometry.torque_sign = *opt.torque_sign;
    if (opt.arm_m || opt.thrust_axis || opt.thrust_sign || opt.torque_sign)
      rr.geometry_source += " and options";
    if (!(rr.geometry.arm_m > 0.0) || !std::isfinite(rr.geometry.arm_m)) {
      return OutOfRangeError(
          fmt::format("load-cell arm must be positive, got {}", rr.geometry.arm_m));
    }
    rr.propeller_arm_m = opt.propeller_arm_m ? opt.propeller_arm_m : rig.propeller_arm_m;

    // Windows: the rig's nominal rates where it states them, else the data's.
    const reduction::RunSeries& series = run.series;
    reduction::WindowOptions wopt = opt.windows;
    if (opt.kind || run.kind.empty()) wopt.kind = rr.kind;
    wopt.geometry = rr.geometry;
    wopt.supply_channel = rig.supply_channel;
    const reduction::StreamRates rates =
        reduction::MergeStreamRates(rig.rates, reduction::EstimateStreamRates(series));
    auto windows = reduction::ReduceWindows(series, rates, wopt);
    if (!windows.ok())
      return InvalidArgumentError(
          fmt::format("{}: run {}: {}", log.path, r, windows.status().message()));
    rr.windows = std::move(*windows);
    for (const std::string& n : rr.windows.notes)
      out.notes.push_back(fmt::format("run {}: {}", r, n));

    if (rr.kind == "wing") rr.wing = reduction::ReduceWing(rr.windows, rr.geometry, opt.kinds);
    if (rr.kind == "tare" || rr.kind == "prop")
      rr.tare = reduction::ReduceTare(rr.windows, rr.geometry, opt.kinds);
    if (rr.kind == "motor") rr.motor = reduction::ReduceMotor(rr.windows, opt.kinds);
    if (rr.kind == "hil") rr.hil = reduction::ReduceHil(rr.windows, rr.geometry, opt.kinds);
    kinds.insert(rr.kind);
    out.runs.push_back(std::move(rr));
  }

  // The points file holds one kind.
  if (opt.kind) {
    out.kind = *opt.kind;
  } else if (kinds.size() == 1) {
    out.kind = *kinds.begin();
  } else if (kinds == std::set<std::string>{"tare", "prop"}) {
    out.kind = "prop";
  } else if (kinds.size() > 1) {
    return InvalidArgumentError(
        fmt::format("{}: the log holds {} runs, whose points do not share one file; "
                    "choose one with --kind",
                    log.path, JoinKinds(kinds)));
  } else {
    out.kind = "wing";
  }

  // Propeller runs: k_d from the options, else fitted to the log's tare.
  if (kinds.count("prop")) {
    if (opt.k_d_N_m_s2) {
      out.k_d = PlatformDrag{*opt.k_d_N_m_s2, 0.0, 0, "--k-d"};
    } else {
      std::vector<sysid::TarePoint> tare;
      for (const RunReduction& rr : out.runs) {
        for (const auto& p : rr.tare.points) {
          if (rr.windows.windows[p.window].complete)
            tare.push_back({p.omega_rad_per_s.mean, p.torque_Nm.mean});
        }
      }
      if (tare.size() < 2) {
        return InvalidArgumentError(
            fmt::format("{}: a prop run needs the platform drag k_d: the log has {} complete tare "
                        "window{} (spins with the "
                        "supply off); give --k-d (from `samara sysid tare` on the campaign's tare)",
                        log.path, tare.size(), tare.size() == 1 ? "" : "s"));
      }
      auto fit = sysid::FitPlatformDrag(tare);
      if (!fit.ok()) {
        return InvalidArgumentError(fmt::format("{}: k_d from the log's tare windows: {}", log.path,
                                                fit.status().message()));
      }
      if (!fit->identification.identified()) {
        return InvalidArgumentError(
            fmt::format("{}: k_d from the log's tare windows: not identified: {}", log.path,
                        fit->identification.reason));
      }
      out.k_d = PlatformDrag{fit->k_d.value, fit->k_d.se, fit->n,
                             fmt::format("{} tare windows of this log", fit->n)};
    }
    for (RunReduction& rr : out.runs) {
      if (rr.kind != "prop") continue;
      if (!rr.propeller_arm_m) {
        return InvalidArgumentError(
            fmt::format("{}: run {}: the log's rig file gives no propeller radius r_m "
                        "([sim.propeller] or [propeller] r_m); "
                        "give --r-m",
                        log.path, rr.run));
      }
      auto prop = reduction::ReduceProp(rr.windows, rr.geometry,
                                        {*rr.propeller_arm_m, out.k_d->k_d_N_m_s2}, opt.kinds);
      if (!prop.ok()) return InvalidArgumentError(log.path + ": " + prop.status().message());
      rr.prop = std::move(*prop);
    }
  }

  // Counts: a window is usable when the run's reduction made a point of it.
  for (const RunReduction& rr : out.runs) {
    std::vector<bool> used(rr.windows.windows.size(), false);
    auto mark = [&](const auto& kr) {
      for (const auto& p : kr.points) used[p.window] = true;
    };
    mark(rr.wing);
    mark(rr.tare);
    mark(rr.motor);
    mark(rr.prop);
    mark(rr.hil);
    for (size_t k = 0; k < used.size(); ++k) {
      ++out.windows;
      if (!used[k]) {
        ++out.unusable;
      } else if (rr.windows.windows[k].complete) {
        ++out.complete;
      } else {
        ++out.incomplete;
      }
    }
  }
  return out;
}

std::string DescribeNoData(const RecordedLog& log, const LogReduction& red) {
  std::string s = fmt::format("{}: no complete measurement window", log.path);
  if (log.read.events == 0) return s + ": the log holds no events (nothing was recorded)";
  std::vector<std::string> parts;
  for (const ChannelCount& c : log.channels)
    parts.push_back(fmt::format("{} {}", c.events, c.channel));
  s += fmt::format(" in {} events (", log.read.events);
  for (size_t i = 0; i < parts.size(); ++i) s += (i ? ", " : "") + parts[i];
  s += ")";
  for (const std::string& n : red.notes) {
    if (n.rfind("no run markers", 0) == 0) s += "; " + n;
  }
  for (const RunReduction& rr : red.runs) {
    const reduction::RunWindows& w = rr.windows;
    const RecordedRun& run = log.runs[rr.run];
    s += fmt::format("; run {} ({} {}, {} markers{}):", rr.run, rr.kind, run.config,
                     run.series.markers.size(), w.finished ? "" : ", no DONE marker");
    if (w.windows.empty()) s += " no MEASURE phase";
    for (const MeasureWindow& m : w.windows) {
      s += fmt::format(" step {}:", m.marker.step);
      if (!m.unusable.empty()) {
        s += " " + m.unusable;
      } else if (m.planned_samples >= 0) {
        s += fmt::format(" {} of {} planned {} samples", m.samples, m.planned_samples,
                         reduction::PrimaryStreamName(m.primary));
      } else {
        s += fmt::format(" {} {} samples", m.samples, reduction::PrimaryStreamName(m.primary));
      }
      if (!m.cut_by.empty()) {
        s += " (ended where " + m.cut_by + ")";
      } else if (!m.ended_by_marker) {
        s += " (cut by the end of the log)";
      }
      s += ";";
    }
    if (!w.missing_steps.empty()) {
      s += fmt::format(" steps {} of {} not in the log;", reduction::FormatSteps(w.missing_steps),
                       w.planned_steps);
    }
    for (const auto* kr : {&rr.wing.skipped, &rr.tare.skipped, &rr.motor.skipped, &rr.prop.skipped,
                           &rr.hil.skipped}) {
      for (const reduction::SkippedWindow& sk : *kr) {
        if (w.windows[sk.window].unusable.empty())
          s += fmt::format(" step {}: {};", w.windows[sk.window].marker.step, sk.reason);
      }
    }
  }
  if (!s.empty() && s.back() == ';') s.pop_back();
  return s;
}

}  // namespace samara::replay
