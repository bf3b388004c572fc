#include "lib/replay/reduction_report.h"

#include <fmt/format.h>

#include <cmath>

namespace samara::replay {
namespace {

using reduction::MeanAndSd;
using reduction::MeasureWindow;

void Num(CsvWriter& csv, double v) {
  if (std::isfinite(v)) {
    csv.Add(v);
  } else {
    csv.Add("");
  }
}

const std::vector<std::string> kCommonColumns = {"step",
                                                 "setpoint_rate_rad_per_s",
                                                 "setpoint_voltage_V",
                                                 "n_samples",
                                                 "n_planned",
                                                 "lost",
                                                 "complete",
                                                 "spikes",
                                                 "outlier",
                                                 "settled",
                                                 "start_utime",
                                                 "end_utime"};

int64_t PrimaryLost(const MeasureWindow& w) {
  switch (w.primary) {
    case reduction::PrimaryStream::kWrench:
      return w.wrench_count.lost;
    case reduction::PrimaryStream::kPower:
      return w.power_count.lost;
    case reduction::PrimaryStream::kSupply:
      return w.supply_count.lost;
    case reduction::PrimaryStream::kTach:
      return w.tach_count.lost;
  }
  return 0;
}

void Common(CsvWriter& csv, const MeasureWindow& w, bool outlier) {
  csv.Add(w.marker.step);
  Num(csv, w.marker.setpoint_rate_rad_per_s);
  Num(csv, w.marker.setpoint_voltage_V);
  csv.Add(static_cast<long long>(w.samples));
  if (w.planned_samples >= 0) {
    csv.Add(static_cast<long long>(w.planned_samples));
  } else {
    csv.Add("");
  }
  csv.Add(static_cast<long long>(PrimaryLost(w)));
  csv.Add(w.complete ? 1 : 0);
  csv.Add(w.spikes);
  csv.Add(outlier ? 1 : 0);
  if (w.settle_checked) {
    csv.Add(w.settle == reduction::SettleState::kSettled ? 1 : 0);
  } else {
    csv.Add("");
  }
  csv.Add(static_cast<long long>(w.start_utime));
  csv.Add(static_cast<long long>(w.end_utime));
}

std::vector<std::string> With(std::vector<std::string> head) {
  head.insert(head.end(), kCommonColumns.begin(), kCommonColumns.end());
  return head;
}

// Every point of one kind, with its run.
template <typename Point>
struct Row {
  const RunReduction* run;
  const Point* point;
  const MeasureWindow& window() const { return run->windows.windows[point->window]; }
};
template <typename Point, typename Get>
std::vector<Row<Point>> Rows(const LogReduction& red, Get get) {
  std::vector<Row<Point>> rows;
  for (const RunReduction& rr : red.runs) {
    for (const Point& p : get(rr).points) rows.push_back({&rr, &p});
  }
  return rows;
}

nlohmann::json Stat(const MeanAndSd& s) {
  if (!s.ok()) return nullptr;
  return {{"mean", s.mean}, {"sd", s.sd}, {"n", s.n}};
}

nlohmann::json Flags(const MeasureWindow& w, const reduction::PointBase& p) {
  return {
      {"step", w.marker.step},
      {"config", w.marker.config},
      {"n_samples", w.samples},
      {"n_planned",
       w.planned_samples >= 0 ? nlohmann::json(w.planned_samples) : nlohmann::json(nullptr)},
      {"lost", PrimaryLost(w)},
      {"complete", w.complete},
      {"spikes", w.spikes},
      {"outlier", p.outlier},
      {"outlier_note", p.outlier_note},
      {"settled", w.settle_checked ? nlohmann::json(w.settle == reduction::SettleState::kSettled)
                                   : nlohmann::json(nullptr)},
      {"start_utime", w.start_utime},
      {"end_utime", w.end_utime}};
}

nlohmann::json Counts(const reduction::StreamCount& c) {
  return {{"n", c.n}, {"lost", c.lost}, {"invalid", c.invalid}, {"resets", c.resets}};
}

nlohmann::json WrenchJson(const reduction::Wrench& w) {
  return std::vector<double>(w.begin(), w.end());
}

std::string Hex(int64_t id) { return fmt::format("{:016x}", static_cast<uint64_t>(id)); }

}  // namespace

CsvWriter PointsCsv(const RecordedLog& log, const LogReduction& red, const std::string& kind) {
  std::string comment = fmt::format(
      "reduced by samara reduce from {}: mean of each MEASURE window, the load-cell "
      "bias (linear between the rests) removed",
      log.path);
  if (kind == "wing") {
    auto rows = Rows<reduction::WingPoint>(
        red, [](const RunReduction& r) -> const auto& { return r.wing; });
    bool electrical = !rows.empty();
    for (const auto& r : rows) electrical = electrical && r.window().power_voltage_V.ok();
    std::vector<std::string> head = {"config", "wing",     "beta_deg",  "omega",     "thrust",
                                     "torque", "omega_sd", "thrust_sd", "torque_sd", "n_ft"};
    if (electrical) head.insert(head.end(), {"u_m", "current"});
    CsvWriter csv(With(head));
    if (!rows.empty()) {
      const auto& g = rows.front().run->geometry;
      comment += fmt::format("; thrust = {:+g} * {} / {} m, torque = {:+g} * Tz", g.thrust_sign,
                             reduction::kWrenchAxisNames[g.thrust_axis], g.arm_m, g.torque_sign);
    }
    csv.AddComment(comment);
    for (const auto& r : rows) {
      const MeasureWindow& w = r.window();
      const auto& p = *r.point;
      csv.Add(w.marker.config).Add(w.marker.wing);
      Num(csv, w.marker.beta_deg);
      Num(csv, p.omega_rad_per_s.mean);
      Num(csv, p.thrust_N.mean);
      Num(csv, p.torque_Nm.mean);
      Num(csv, p.omega_rad_per_s.sd);
      Num(csv, p.thrust_N.sd);
      Num(csv, p.torque_Nm.sd);
      csv.Add(p.thrust_N.n);
      if (electrical) {
        Num(csv, w.power_voltage_V.mean);
        Num(csv, w.power_current_A.mean);
      }
      Common(csv, w, p.outlier);
      csv.EndRow();
    }
    return csv;
  }
  if (kind == "tare") {
    auto rows = Rows<reduction::TarePoint>(
        red, [](const RunReduction& r) -> const auto& { return r.tare; });
    CsvWriter csv(With({"config", "omega", "torque", "omega_sd", "torque_sd", "n_ft"}));
    csv.AddComment(comment + "; torque = the cell's tau_z (torque_sign * Tz) with the supply off");
    for (const auto& r : rows) {
      const auto& p = *r.point;
      csv.Add(r.window().marker.config);
      Num(csv, p.omega_rad_per_s.mean);
      Num(csv, p.torque_Nm.mean);
      Num(csv, p.omega_rad_per_s.sd);
      Num(csv, p.torque_Nm.sd);
      csv.Add(p.torque_Nm.n);
      Common(csv, r.window(), p.outlier);
      csv.EndRow();
    }
    return csv;
  }
  if (kind == "motor") {
    auto rows = Rows<reduction::MotorPoint>(
        red, [](const RunReduction& r) -> const auto& { return r.motor; });
    CsvWriter csv(With({"config", "load", "u_m", "current", "omega", "u_m_sd", "current_sd",
                        "omega_sd", "n_tach", "electrical_source"}));
    csv.AddComment(
        comment +
        "; u_m and current from the power sensor (else the supply), omega from the tachometer");
    for (const auto& r : rows) {
      const auto& p = *r.point;
      csv.Add(r.window().marker.config).Add(r.window().marker.wing);
      Num(csv, p.u_m_V.mean);
      Num(csv, p.current_A.mean);
      Num(csv, p.omega_rad_per_s.mean);
      Num(csv, p.u_m_V.sd);
      Num(csv, p.current_A.sd);
      Num(csv, p.omega_rad_per_s.sd);
      csv.Add(p.omega_rad_per_s.n);
      csv.Add(reduction::ElectricalSourceName(p.source));
      Common(csv, r.window(), p.outlier);
      csv.EndRow();
    }
    return csv;
  }
  if (kind == "prop") {
    auto rows = Rows<reduction::PropPoint>(
        red, [](const RunReduction& r) -> const auto& { return r.prop; });
    bool rotor = !rows.empty();
    for (const auto& r : rows) rotor = rotor && r.point->omega_rad_per_s.ok();
    std::vector<std::string> head = {"config", "u_m", "v_s", "thrust"};
    if (rotor) head.push_back("omega");
    head.insert(head.end(),
                {"turntable_rate_rad_per_s", "torque", "thrust_sd", "n_ft", "electrical_source"});
    CsvWriter csv(With(head));
    if (red.k_d && !rows.empty()) {
      comment += fmt::format(
          "; thrust = (tau_z + k_d Omega^2) / (2 r_m) per propeller, k_d = {:.6g} N m s^2 ({}), "
          "r_m = {} m, v_s = Omega r_m (0 at rest: setpoint 0, |Omega| <= 0.05 rad/s)",
          red.k_d->k_d_N_m_s2, red.k_d->source, rows.front().run->propeller_arm_m.value_or(0.0));
    }
    csv.AddComment(comment);
    for (const auto& r : rows) {
      const auto& p = *r.point;
      csv.Add(r.window().marker.config);
      Num(csv, p.u_m_V.mean);
      Num(csv, p.v_s_m_per_s);
      Num(csv, p.thrust_N.mean);
      if (rotor) Num(csv, p.omega_rad_per_s.mean);
      Num(csv, p.turntable_rad_per_s.mean);
      Num(csv, p.torque_Nm.mean);
      Num(csv, p.thrust_N.sd);
      csv.Add(p.thrust_N.n);
      csv.Add(reduction::ElectricalSourceName(p.source));
      Common(csv, r.window(), p.outlier);
      csv.EndRow();
    }
    return csv;
  }
  auto rows = Rows<reduction::HilTrial>(
      red, [](const RunReduction& r) -> const auto& { return r.hil; });
  CsvWriter csv(With({"config", "power_W", "power_sd_W", "voltage_V", "current_A", "duration_s",
                      "vertical_force_N", "yaw_torque_Nm", "omega"}));
  csv.AddComment(comment + "; power = mean of u*i per power-sensor sample");
  for (const auto& r : rows) {
    const auto& p = *r.point;
    csv.Add(r.window().marker.config);
    Num(csv, p.power_W.mean);
    Num(csv, p.power_W.sd);
    Num(csv, p.voltage_V.mean);
    Num(csv, p.current_A.mean);
    Num(csv, p.duration_s);
    Num(csv, p.vertical_force_N.mean);
    Num(csv, p.yaw_torque_Nm.mean);
    Num(csv, p.rate_rad_per_s.mean);
    Common(csv, r.window(), p.outlier);
    csv.EndRow();
  }
  return csv;
}

nlohmann::json ReductionJson(const RecordedLog& log, const LogReduction& red) {
  using nlohmann::json;
  json points = json::array();
  auto add = [&](json p, const MeasureWindow& w, const reduction::PointBase& base) {
    p.update(Flags(w, base));
    points.push_back(std::move(p));
  };
  for (const RunReduction& rr : red.runs) {
    auto win = [&](const reduction::PointBase& p) -> const MeasureWindow& {
      return rr.windows.windows[p.window];
    };
    if (red.kind == "wing") {
      for (const auto& p : rr.wing.points) {
        const MeasureWindow& w = win(p);
        add({{"wing", w.marker.wing},
             {"beta_deg", w.marker.beta_deg},
             {"omega", p.omega_rad_per_s.mean},
             {"omega_sd", p.omega_rad_per_s.sd},
             {"thrust", p.thrust_N.mean},
             {"thrust_sd", p.thrust_N.sd},
             {"torque", p.torque_Nm.mean},
             {"torque_sd", p.torque_Nm.sd},
             {"n_ft", p.thrust_N.n}},
            w, p);
      }
    }
    if (red.kind == "tare") {
      for (const auto& p : rr.tare.points) {
        add({{"omega", p.omega_rad_per_s.mean},
             {"omega_sd", p.omega_rad_per_s.sd},
             {"torque", p.torque_Nm.mean},
             {"torque_sd", p.torque_Nm.sd},
             {"n_ft", p.torque_Nm.n}},
            win(p), p);
      }
    }
    if (red.kind == "motor") {
      for (const auto& p : rr.motor.points) {
        add({{"load", win(p).marker.wing},
             {"u_m", p.u_m_V.mean},
             {"u_m_sd", p.u_m_V.sd},
             {"current", p.current_A.mean},
             {"current_sd", p.current_A.sd},
             {"omega", p.omega_rad_per_s.mean},
             {"omega_sd", p.omega_rad_per_s.sd},
             {"n_tach", p.omega_rad_per_s.n},
             {"electrical_source", reduction::ElectricalSourceName(p.source)}},
            win(p), p);
      }
    }
    if (red.kind == "prop") {
      for (const auto& p : rr.prop.points) {
        add({{"u_m", p.u_m_V.mean},
             {"v_s", p.v_s_m_per_s},
             {"thrust", p.thrust_N.mean},
             {"thrust_sd", p.thrust_N.sd},
             {"omega", p.omega_rad_per_s.ok() ? json(p.omega_rad_per_s.mean) : json(nullptr)},
             {"turntable_rate_rad_per_s", p.turntable_rad_per_s.mean},
             {"torque", p.torque_Nm.mean},
             {"n_ft", p.thrust_N.n},
             {"electrical_source", reduction::ElectricalSourceName(p.source)}},
            win(p), p);
      }
    }
    if (red.kind == "hil") {
      for (const auto& p : rr.hil.points) {
        add({{"power_W", p.power_W.mean},
             {"power_sd_W", p.power_W.sd},
             {"voltage_V", p.voltage_V.mean},
             {"current_A", p.current_A.mean},
             {"duration_s", p.duration_s},
             {"vertical_force_N", p.vertical_force_N.mean},
             {"yaw_torque_Nm", p.yaw_torque_Nm.mean},
             {"revolving_rate_rad_per_s", p.rate_rad_per_s.mean}},
            win(p), p);
      }
    }
  }

  json runs = json::array();
  for (const RunReduction& rr : red.runs) {
    const RecordedRun& run = log.runs[rr.run];
    const reduction::RunWindows& rw = rr.windows;
    json windows = json::array();
    for (const MeasureWindow& w : rw.windows) {
      windows.push_back(
          {{"step", w.marker.step},
           {"config", w.marker.config},
           {"setpoint_rate_rad_per_s", w.marker.setpoint_rate_rad_per_s},
           {"setpoint_voltage_V", w.marker.setpoint_voltage_V},
           {"start_utime", w.start_utime},
           {"end_utime", w.end_utime},
           {"duration_s", w.duration_s()},
           {"planned_duration_s", w.marker.planned_duration_s},
           {"ended_by_marker", w.ended_by_marker},
           {"limited_to_plan", w.limited_to_plan},
           {"cut_by", w.cut_by.empty() ? nlohmann::json(nullptr) : nlohmann::json(w.cut_by)},
           {"primary_stream", reduction::PrimaryStreamName(w.primary)},
           {"primary_rate_Hz", w.primary_rate_Hz},
           {"n_samples", w.samples},
           {"n_planned", w.planned_samples >= 0 ? json(w.planned_samples) : json(nullptr)},
           {"complete", w.complete},
           {"unusable", w.unusable.empty() ? json(nullptr) : json(w.unusable)},
           {"streams",
            {{"ft", Counts(w.wrench_count)},
             {"turntable", Counts(w.rate_count)},
             {"power", Counts(w.power_count)},
             {"supply", Counts(w.supply_count)},
             {"tach", Counts(w.tach_count)}}},
           {"wrench_mean",
            w.wrench[0].ok()
                ? json(std::vector<double>{w.wrench[0].mean, w.wrench[1].mean, w.wrench[2].mean,
                                           w.wrench[3].mean, w.wrench[4].mean, w.wrench[5].mean})
                : json(nullptr)},
           {"bias_removed", WrenchJson(w.bias)},
           {"turntable_rate_rad_per_s", Stat(w.rate_rad_per_s)},
           {"tach_rad_per_s", Stat(w.tach_rad_per_s)},
           {"power_W", Stat(w.power_W)},
           {"spikes", w.spikes},
           {"settle",
            {{"checked", w.settle_checked},
             {"state", reduction::SettleStateName(w.settle)},
             {"settle_time_s", w.settle_time_s},
             {"note", w.settle_note}}}});
    }
    json knots = json::array();
    for (const auto& k : rw.bias.knots) {
      knots.push_back(
          {{"utime", k.utime}, {"n", k.n}, {"step", k.step}, {"mean", WrenchJson(k.mean)}});
    }
    json skipped = json::array();
    for (const auto* kr : {&rr.wing.skipped, &rr.tare.skipped, &rr.motor.skipped, &rr.prop.skipped,
                           &rr.hil.skipped}) {
      for (const auto& s : *kr)
        skipped.push_back({{"step", rw.windows[s.window].marker.step}, {"reason", s.reason}});
    }
    runs.push_back(
        {{"kind", rr.kind},
         {"kind_source", rr.kind_source},
         {"config", run.config},
         {"session_id", run.session_id != 0 ? json(Hex(run.session_id)) : json(nullptr)},
         {"session",
          run.session >= 0 ? json(DescribeSession(log.sessions[run.session])) : json(nullptr)},
         {"rig_source", run.rig_source},
         {"legacy_markers", run.legacy_markers},
         {"geometry",
          {{"thrust_axis", reduction::kWrenchAxisNames[rr.geometry.thrust_axis]},
           {"thrust_sign", rr.geometry.thrust_sign},
           {"arm_m", rr.geometry.arm_m},
           {"torque_sign", rr.geometry.torque_sign},
           {"source", rr.geometry_source}}},
         {"propeller_arm_m", rr.propeller_arm_m ? json(*rr.propeller_arm_m) : json(nullptr)},
         {"planned_steps", rw.planned_steps},
         {"missing_steps", rw.missing_steps},
         {"finished", rw.finished},
         {"rates_Hz",
          {{"ft", rw.rates.wrench_Hz},
           {"turntable", rw.rates.rate_Hz},
           {"power", rw.rates.power_Hz},
           {"supply", rw.rates.supply_Hz},
           {"tach", rw.rates.tach_Hz}}},
         {"bias",
          {{"knots", knots},
           {"drift", rw.bias.drift_available() ? WrenchJson(rw.bias.Drift()) : json(nullptr)},
           {"drift_per_s",
            rw.bias.drift_available() ? WrenchJson(rw.bias.DriftPerS()) : json(nullptr)}}},
         {"windows", windows},
         {"skipped", skipped}});
  }

  json channels = json::array();
  for (const ChannelCount& c : log.channels) {
    channels.push_back({{"channel", c.channel},
                        {"events", c.events},
                        {"undecodable", c.undecodable},
                        {"use", c.use == ChannelCount::Use::kRead        ? "read"
                                : c.use == ChannelCount::Use::kNotNeeded ? "not needed"
                                                                         : "foreign: skipped"}});
  }
  const RunReduction* first = red.runs.empty() ? nullptr : &red.runs.front();
  return {{"log", log.path},
          {"kind", red.kind},
          {"points", points},
          {"n_points", points.size()},
          {"arm_m", first ? json(first->geometry.arm_m) : json(nullptr)},
          {"bias_drift", first && first->windows.bias.drift_available()
                             ? WrenchJson(first->windows.bias.Drift())
                             : json(nullptr)},
          {"windows",
           {{"total", red.windows},
            {"complete", red.complete},
            {"incomplete", red.incomplete},
            {"unusable", red.unusable}}},
          {"k_d", red.k_d ? json{{"value", red.k_d->k_d_N_m_s2},
                                 {"se", red.k_d->k_d_se},
                                 {"n", red.k_d->n},
                                 {"source", red.k_d->source}}
                          : json(nullptr)},
          {"runs", runs},
          {"channels", channels},
          {"read",
           {{"bytes", log.bytes},
            {"events", log.read.events},
            {"corrupt_stretches", log.read.corrupt_events},
            {"skipped_bytes", log.read.skipped_bytes},
            {"truncated_tail", log.read.truncated_tail}}},
          {"notes", red.notes},
          {"log_notes", log.notes}};
}

std::string SummaryText(const RecordedLog& log, const LogReduction& red) {
  std::string s = fmt::format(
      "{}: {} {} points from {} windows ({} complete, {} incomplete, {} unusable) in {} run{}\n",
      log.path, red.PointCount(red.kind), red.kind, red.windows, red.complete, red.incomplete,
      red.unusable, red.runs.size(), red.runs.size() == 1 ? "" : "s");
  auto flags = [](const MeasureWindow& w, const reduction::PointBase& p) {
    std::string f;
    if (!w.complete) f += " incomplete";
    if (p.outlier) f += " outlier";
    if (w.spikes > 0) f += " spikes";
    if (w.settle_checked && w.settle != reduction::SettleState::kSettled) f += " unsettled";
    return f;
  };
  auto samples = [](const MeasureWindow& w) {
    return w.planned_samples >= 0 ? fmt::format("{}/{}", w.samples, w.planned_samples)
                                  : fmt::format("{}", w.samples);
  };
  for (const RunReduction& rr : red.runs) {
    const auto& W = rr.windows.windows;
    if (red.kind == "wing" && !rr.wing.points.empty()) {
      s += fmt::format("{:<10} {:>5} {:>12} {:>12} {:>13} {:>11} {:>13}  flags\n", "config", "step",
                       "omega_rad/s", "thrust_N", "torque_Nm", "thrust_sd_N", "samples");
      for (const auto& p : rr.wing.points) {
        const MeasureWindow& w = W[p.window];
        s += fmt::format("{:<10} {:>5} {:>12.4f} {:>12.6f} {:>13.7f} {:>11.2e} {:>13} {}\n",
                         w.marker.config, w.marker.step, p.omega_rad_per_s.mean, p.thrust_N.mean,
                         p.torque_Nm.mean, p.thrust_N.sd, samples(w), flags(w, p));
      }
    }
    if ((red.kind == "tare" || red.kind == "prop") && !rr.tare.points.empty()) {
      s += fmt::format("{:<10} {:>5} {:>12} {:>13} {:>13}  flags (tare)\n", "config", "step",
                       "omega_rad/s", "torque_Nm", "samples");
      for (const auto& p : rr.tare.points) {
        const MeasureWindow& w = W[p.window];
        s += fmt::format("{:<10} {:>5} {:>12.4f} {:>13.4e} {:>13} {}\n", w.marker.config,
                         w.marker.step, p.omega_rad_per_s.mean, p.torque_Nm.mean, samples(w),
                         flags(w, p));
      }
    }
    if (red.kind == "motor" && !rr.motor.points.empty()) {
      s += fmt::format("{:<10} {:>5} {:>8} {:>10} {:>12} {:>13}  flags\n", "config", "step",
                       "u_m_V", "current_A", "omega_rad/s", "samples");
      for (const auto& p : rr.motor.points) {
        const MeasureWindow& w = W[p.window];
        s += fmt::format("{:<10} {:>5} {:>8.4f} {:>10.4f} {:>12.2f} {:>13} {}\n", w.marker.config,
                         w.marker.step, p.u_m_V.mean, p.current_A.mean, p.omega_rad_per_s.mean,
                         samples(w), flags(w, p));
      }
    }
    if (red.kind == "prop" && !rr.prop.points.empty()) {
      s += fmt::format("{:<10} {:>5} {:>8} {:>9} {:>10} {:>12} {:>13}  flags\n", "config", "step",
                       "u_m_V", "v_s_m/s", "thrust_N", "omega_rad/s", "samples");
      for (const auto& p : rr.prop.points) {
        const MeasureWindow& w = W[p.window];
        s += fmt::format(
            "{:<10} {:>5} {:>8.4f} {:>9.4f} {:>10.5f} {:>12} {:>13} {}\n", w.marker.config,
            w.marker.step, p.u_m_V.mean, p.v_s_m_per_s, p.thrust_N.mean,
            p.omega_rad_per_s.ok() ? fmt::format("{:.1f}", p.omega_rad_per_s.mean) : "-",
            samples(w), flags(w, p));
      }
    }
    if (red.kind == "hil" && !rr.hil.points.empty()) {
      s += fmt::format("{:<10} {:>5} {:>9} {:>10} {:>9} {:>10} {:>13} {:>13}  flags\n", "config",
                       "step", "power_W", "power_sd_W", "voltage_V", "current_A", "vert_force_N",
                       "yaw_torque_Nm");
      for (const auto& p : rr.hil.points) {
        const MeasureWindow& w = W[p.window];
        s += fmt::format(
            "{:<10} {:>5} {:>9.4f} {:>10.4f} {:>9.4f} {:>10.4f} {:>13.5f} {:>13.6f} {}\n",
            w.marker.config, w.marker.step, p.power_W.mean, p.power_W.sd, p.voltage_V.mean,
            p.current_A.mean, p.vertical_force_N.mean, p.yaw_torque_Nm.mean, flags(w, p));
      }
    }
    if (rr.windows.bias.drift_available()) {
      const auto d = rr.windows.bias.Drift();
      s += fmt::format(
          "bias drift between the first and last rest ({:.1f} s apart), removed linearly: F = "
          "({:.2e}, "
          "{:.2e}, {:.2e}) N, T = ({:.2e}, {:.2e}, {:.2e}) N·m\n",
          (rr.windows.bias.knots.back().utime - rr.windows.bias.knots.front().utime) * 1e-6, d[0],
          d[1], d[2], d[3], d[4], d[5]);
    } else {
      s += rr.windows.bias.knots.empty()
               ? "bias: no rest period with load-cell samples, none removed\n"
               : "bias drift: not available (needs a rest before and after); the first rest's bias "
                 "removed\n";
    }
  }
  if (red.k_d) {
    s += red.k_d->n > 0 ? fmt::format("platform drag k_d = {:.4e} ± {:.1e} N·m·s² ({})\n",
                                      red.k_d->k_d_N_m_s2, red.k_d->k_d_se, red.k_d->source)
                        : fmt::format("platform drag k_d = {:.4e} N·m·s² ({})\n",
                                      red.k_d->k_d_N_m_s2, red.k_d->source);
  }
  return s;
}

std::vector<std::string> Warnings(const RecordedLog& log, const LogReduction& red) {
  std::vector<std::string> out;
  for (const RunReduction& rr : red.runs) {
    const reduction::RunWindows& rw = rr.windows;
    for (const MeasureWindow& w : rw.windows) {
      const std::string at = fmt::format("step {} ({})", w.marker.step, w.marker.config);
      if (w.unusable.empty() && !w.complete) {
        out.push_back(fmt::format("{}: incomplete window: {} {} samples{}{}", at, w.samples,
                                  reduction::PrimaryStreamName(w.primary),
                                  w.planned_samples >= 0
                                      ? fmt::format(" of {} planned", w.planned_samples)
                                      : std::string(),
                                  !w.cut_by.empty()   ? " (the rig left its setpoint)"
                                  : w.ended_by_marker ? ""
                                                      : " (the log ends inside it)"));
      }
      if (!w.cut_by.empty()) {
        out.push_back(fmt::format("{}: the window ends {:.2f} s in, where {} (a stop or a fault)",
                                  at, w.duration_s(), w.cut_by));
      }
      if (w.limited_to_plan) {
        out.push_back(fmt::format(
            "{}: the marker after the window is missing: the window ends at its planned {:g} s", at,
            w.marker.planned_duration_s));
      }
      if (w.wrench_count.lost > 0 || w.power_count.lost > 0) {
        out.push_back(fmt::format(
            "{}: {} load-cell and {} power samples lost inside the window (sequence gaps)", at,
            w.wrench_count.lost, w.power_count.lost));
      }
      const int invalid = w.wrench_count.invalid + w.rate_count.invalid + w.power_count.invalid +
                          w.supply_count.invalid + w.tach_count.invalid;
      if (invalid > 0) out.push_back(fmt::format("{}: {} non-finite samples skipped", at, invalid));
      if (w.spikes > 0)
        out.push_back(
            fmt::format("{}: {} load-cell samples beyond 6 SDs of the window mean", at, w.spikes));
      if (w.settle_checked && w.settle != reduction::SettleState::kSettled) {
        out.push_back(fmt::format("{}: the window began unsettled: {}", at, w.settle_note));
      }
    }
    if (!rw.missing_steps.empty()) {
      out.push_back(fmt::format(
          "run {} ({}): steps {} of the {} planned have no MEASURE window in the log", rr.run,
          log.runs[rr.run].config, reduction::FormatSteps(rw.missing_steps), rw.planned_steps));
    }
    if (!rw.finished) {
      out.push_back(fmt::format("run {} ({}): no DONE marker: the run did not finish", rr.run,
                                log.runs[rr.run].config));
    }
    for (const auto* kr : {&rr.wing.skipped, &rr.tare.skipped, &rr.motor.skipped, &rr.prop.skipped,
                           &rr.hil.skipped}) {
      for (const auto& sk : *kr) {
        out.push_back(
            fmt::format("step {}: no point: {}", rw.windows[sk.window].marker.step, sk.reason));
      }
    }
    auto outliers = [&](const auto& kr) {
      for (const auto& p : kr.points) {
        if (p.outlier)
          out.push_back(fmt::format("step {}: outlier: {}", rw.windows[p.window].marker.step,
                                    p.outlier_note));
      }
    };
    outliers(rr.wing);
    outliers(rr.tare);
    outliers(rr.motor);
    outliers(rr.prop);
    outliers(rr.hil);
  }
  for (const std::string& n : log.notes) out.push_back(n);
  for (const std::string& n : red.notes) out.push_back(n);
  return out;
}

}  // namespace samara::replay
