// samara reduce LOG --out POINTS.csv: the averaged operating points of a
// recorded run (MODELS.md §6), one row per MEASURE phase of the run
// markers, in the columns `samara sysid ctcq` reads. The same code reduces
// a live run's log and a replayed dataset.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "lcmtypes/channels.h"
#include "lib/common/csv_writer.h"
#include "lib/common/file_io.h"
#include "lib/common/text.h"
#include "lib/logio/event_log.h"
#include "lib/reduction/window_reduction.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/turntable_state_t.hpp"

namespace samara::cli {
namespace {

struct ReduceOptions {
  std::string log_path;
  std::string out_path;
  std::string json_path;
  std::optional<double> arm_m;
  std::optional<std::string> thrust_axis;
  std::optional<double> thrust_sign;
  std::optional<double> torque_sign;
  double discard_s = 0.0;
};

// The decoded series of one log, in log order.
struct RecordedRun {
  std::vector<reduction::PhaseMarker> markers;
  std::vector<reduction::WrenchSample> wrench;
  std::vector<reduction::RateSample> rate;
  std::vector<reduction::ScalarSample> voltage, current;
  std::string rig_toml;
  std::string rig_name;
  uint64_t undecodable = 0;
};

template <typename Msg>
bool Decode(const logio::LogEvent& e, Msg* msg) {
  return msg->decode(e.data.data(), 0, static_cast<int>(e.data.size())) ==
         static_cast<int>(e.data.size());
}

RecordedRun ReadRun(const std::string& path) {
  auto reader = logio::EventLogReader::Open(path);
  if (!reader.ok()) throw CommandError{reader.status().message()};
  RecordedRun run;
  logio::LogEvent e;
  while (true) {
    auto more = (*reader)->Next(&e);
    if (!more.ok()) throw CommandError{path + ": " + more.status().message()};
    if (!*more) break;
    if (e.channel == channels::kForceTorque) {
      samara::force_torque_t m{};
      if (!Decode(e, &m)) { ++run.undecodable; continue; }
      run.wrench.push_back({m.utime, {m.force[0], m.force[1], m.force[2], m.torque[0],
                                      m.torque[1], m.torque[2]}});
    } else if (e.channel == channels::kTurntableState) {
      samara::turntable_state_t m{};
      if (!Decode(e, &m)) { ++run.undecodable; continue; }
      run.rate.push_back({m.utime, m.rate_rad_per_s});
    } else if (e.channel == channels::kPower) {
      samara::power_t m{};
      if (!Decode(e, &m)) { ++run.undecodable; continue; }
      run.voltage.push_back({m.utime, m.voltage_V});
      run.current.push_back({m.utime, m.current_A});
    } else if (e.channel == channels::kRunMarker) {
      samara::run_marker_t m{};
      if (!Decode(e, &m)) { ++run.undecodable; continue; }
      reduction::PhaseMarker p;
      p.utime = m.utime;
      p.step = m.step;
      p.config = m.config;
      p.wing = m.wing;
      p.beta_deg = m.beta_deg;
      p.setpoint_rate_rad_per_s = m.setpoint_rate_rad_per_s;
      p.setpoint_voltage_V = m.setpoint_voltage_V;
      if (m.phase < 0 || m.phase > 3) { ++run.undecodable; continue; }
      p.phase = static_cast<reduction::Phase>(m.phase);
      run.markers.push_back(std::move(p));
    } else if (e.channel == channels::kLogInfo) {
      samara::log_info_t m{};
      if (!Decode(e, &m)) { ++run.undecodable; continue; }
      run.rig_toml = m.rig_file_toml;
      run.rig_name = m.rig_file_name;
    }
  }
  for (const std::string& w : (*reader)->stats().warnings) {
    std::fprintf(stderr, "samara reduce: warning: %s\n", w.c_str());
  }
  // Devices time-stamp their own samples; the logger interleaves channels by
  // arrival, so each series is put in sample-time order here.
  auto by_time = [](const auto& a, const auto& b) { return a.utime < b.utime; };
  std::stable_sort(run.wrench.begin(), run.wrench.end(), by_time);
  std::stable_sort(run.rate.begin(), run.rate.end(), by_time);
  std::stable_sort(run.voltage.begin(), run.voltage.end(), by_time);
  std::stable_sort(run.current.begin(), run.current.end(), by_time);
  std::stable_sort(run.markers.begin(), run.markers.end(), by_time);
  return run;
}

// The load-cell geometry of the rig file recorded in the log: a real rig's
// [load_cell_geometry] table, else the simulated bench's [sim.load_cell].
reduction::LoadCellGeometry GeometryFromRig(const RecordedRun& run, const ReduceOptions& opt) {
  reduction::LoadCellGeometry g;
  const toml::table* table = nullptr;
  toml::table rig;
  if (!run.rig_toml.empty()) {
    try {
      rig = toml::parse(run.rig_toml, run.rig_name.empty() ? "rig file in log" : run.rig_name);
    } catch (const toml::parse_error& e) {
      throw CommandError{fmt::format("{}: the rig file recorded in the log does not parse: {}",
                                     opt.log_path, e.description())};
    }
    table = rig["load_cell_geometry"].as_table();
    if (table == nullptr) table = rig["sim"]["load_cell"].as_table();
  }
  if (table != nullptr) {
    if (auto v = (*table)["arm_m"].value<double>()) g.arm_m = *v;
    if (auto v = (*table)["thrust_sign"].value<double>()) g.thrust_sign = *v;
    if (auto v = (*table)["torque_sign"].value<double>()) g.torque_sign = *v;
    if (auto v = (*table)["thrust_axis"].value<std::string>()) {
      auto axis = reduction::ParseWrenchAxis(*v);
      if (!axis.ok()) throw CommandError{opt.log_path + ": rig file: " + axis.status().message()};
      g.thrust_axis = *axis;
    }
  } else if (!opt.arm_m || !opt.thrust_axis) {
    throw CommandError{opt.log_path +
                       ": the log records no rig file with the load-cell geometry; give --arm "
                       "and --thrust-axis (and the signs if not +1)"};
  }
  if (opt.arm_m) g.arm_m = *opt.arm_m;
  if (opt.thrust_sign) g.thrust_sign = *opt.thrust_sign;
  if (opt.torque_sign) g.torque_sign = *opt.torque_sign;
  if (opt.thrust_axis) {
    auto axis = reduction::ParseWrenchAxis(*opt.thrust_axis);
    if (!axis.ok()) throw CommandError{axis.status().message()};
    g.thrust_axis = *axis;
  }
  return g;
}

constexpr const char* kAxisNames[] = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};

void RunReduce(const ReduceOptions& opt) {
  if (!logio::LooksLikeEventLog(opt.log_path)) {
    auto bytes = ReadFileToString(opt.log_path, 1);  // names a missing file precisely
    if (!bytes.ok() && bytes.status().code() == StatusCode::kNotFound) {
      throw CommandError{bytes.status().message()};
    }
    throw CommandError{opt.log_path + ": not an LCM event log"};
  }
  RecordedRun run = ReadRun(opt.log_path);
  const reduction::LoadCellGeometry geometry = GeometryFromRig(run, opt);
  reduction::ReductionOptions ropt;
  ropt.discard_s = opt.discard_s;
  auto reduced = reduction::ReduceMeasureWindows(run.markers, run.wrench, run.rate, run.voltage,
                                                 run.current, geometry, ropt);
  if (!reduced.ok()) throw CommandError{opt.log_path + ": " + reduced.status().message()};

  CsvWriter csv({"config", "wing", "beta_deg", "omega", "thrust", "torque", "step",
                 "setpoint_rate_rad_per_s", "omega_sd", "thrust_sd", "torque_sd", "n_ft",
                 "u_m", "current", "start_utime", "end_utime"});
  csv.AddComment(fmt::format("reduced by samara reduce from {}: mean of each MEASURE window; "
                             "thrust = {:+g} * {} / {} m, torque = {:+g} * Tz",
                             opt.log_path, geometry.thrust_sign,
                             kAxisNames[geometry.thrust_axis],
                             geometry.arm_m, geometry.torque_sign));
  nlohmann::json points = nlohmann::json::array();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& p : reduced->points) {
    // The measured supply voltage where a power sensor was logged, else the
    // setpoint: u_m is what sysid motor/prop read.
    const double u_m = p.voltage_V.n > 0 ? p.voltage_V.mean : p.setpoint_voltage_V;
    const double current = p.current_A.n > 0 ? p.current_A.mean : nan;
    csv.Add(p.config).Add(p.wing).Add(p.beta_deg).Add(p.omega_rad_per_s.mean)
        .Add(p.thrust_N.mean).Add(p.torque_Nm.mean).Add(p.step).Add(p.setpoint_rate_rad_per_s)
        .Add(p.omega_rad_per_s.sd).Add(p.thrust_N.sd).Add(p.torque_Nm.sd).Add(p.thrust_N.n)
        .Add(u_m).Add(current).Add(static_cast<long long>(p.start_utime))
        .Add(static_cast<long long>(p.end_utime));
    csv.EndRow();
    points.push_back({{"step", p.step}, {"config", p.config}, {"wing", p.wing},
                      {"beta_deg", p.beta_deg}, {"omega", p.omega_rad_per_s.mean},
                      {"omega_sd", p.omega_rad_per_s.sd}, {"thrust", p.thrust_N.mean},
                      {"thrust_sd", p.thrust_N.sd}, {"torque", p.torque_Nm.mean},
                      {"torque_sd", p.torque_Nm.sd}, {"n_ft", p.thrust_N.n}});
  }
  WriteOutputOrThrow(opt.out_path, csv.text());

  std::printf("%s: %s from %zu load-cell and %zu turntable samples\n", opt.log_path.c_str(),
              Counted(reduced->points.size(), "point").c_str(), run.wrench.size(), run.rate.size());
  std::printf("%-10s %5s %12s %12s %12s %12s %7s\n", "config", "step", "omega", "thrust_N",
              "torque_Nm", "thrust_sd", "n");
  for (const auto& p : reduced->points) {
    std::printf("%-10s %5d %12.4f %12.6f %12.7f %12.2e %7d\n", p.config.c_str(), p.step,
                p.omega_rad_per_s.mean, p.thrust_N.mean, p.torque_Nm.mean, p.thrust_N.sd,
                p.thrust_N.n);
  }
  nlohmann::json drift = nullptr;
  if (reduced->bias_drift.available) {
    const auto& d = reduced->bias_drift.drift;
    std::printf("bias drift between first and last rest: F = (%.2e, %.2e, %.2e) N, "
                "T = (%.2e, %.2e, %.2e) N·m\n", d[0], d[1], d[2], d[3], d[4], d[5]);
    drift = std::vector<double>(d.begin(), d.end());
  } else {
    std::printf("bias drift: not available (needs a rest period before and after)\n");
  }
  if (run.undecodable > 0) {
    std::fprintf(stderr, "samara reduce: warning: %llu events on samara channels did not decode\n",
                 static_cast<unsigned long long>(run.undecodable));
  }
  if (!opt.json_path.empty()) {
    nlohmann::json j = {{"points", points},
                        {"bias_drift", drift},
                        {"arm_m", geometry.arm_m},
                        {"n_points", reduced->points.size()}};
    WriteOutputOrThrow(opt.json_path, j.dump(2) + "\n");
  }
}

}  // namespace

void AddReduceCommand(CLI::App& app) {
  auto opt = std::make_shared<ReduceOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reduce", "Average each MEASURE window of a recorded run into an operating point (CSV "
                "for `samara sysid ctcq`)");
  cmd->add_option("log", opt->log_path, "LCM event log (samara log or lcm-logger)")->required();
  cmd->add_option("--out", opt->out_path, "points CSV to write")->required();
  cmd->add_option("--json", opt->json_path, "also write the points and bias drift as JSON");
  cmd->add_option("--arm", opt->arm_m, "load-cell arm [m] (default: from the rig file in the log)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--thrust-axis", opt->thrust_axis, "cell axis that reads thrust × arm: Tx or Ty")
      ->check(CLI::IsMember({"Tx", "Ty", "tx", "ty"}));
  cmd->add_option("--thrust-sign", opt->thrust_sign, "+1 or -1")->check(CLI::IsMember({-1.0, 1.0}));
  cmd->add_option("--torque-sign", opt->torque_sign, "+1 or -1 (multiplies Tz)")
      ->check(CLI::IsMember({-1.0, 1.0}));
  cmd->add_option("--discard-s", opt->discard_s, "seconds dropped at the start of each window")
      ->check(CLI::NonNegativeNumber);
  DeclareFiles(cmd, {"log"}, {"--out", "--json"}).Run([opt] { RunReduce(*opt); });
}

}  // namespace samara::cli
