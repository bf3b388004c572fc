// samara cal FILE.cal [--volts v0,...,v5] [--json F] — reads an ATI
// calibration file (CalFileVersion 1.0 or 1.1) and shows the 6×6 matrix the
// DAQ path uses, in SI, built as ATIDAQ builds it (docs/cli.md, "Instruments").
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/samara/command_io.h"
#include "apps/samara/commands.h"
#include "apps/samara/json_output.h"
#include "apps/samara/sysid_cli_support.h"
#include "drivers/ati/daq/calibration.h"

namespace samara::cli {
namespace {

using drivers::ati::Calibration;
using drivers::ati::kAxisNames;
using drivers::ati::Vector6d;

struct CalOptions {
  std::string file;
  std::string volts;  // "v0,v1,...,v5", empty when not given
  std::string json;
};

Vector6d ParseVolts(const std::string& text) {
  Vector6d v;
  size_t start = 0;
  int n = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    std::string_view field(text.data() + start,
                           (comma == std::string::npos ? text.size() : comma) - start);
    while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
    while (!field.empty() && field.back() == ' ') field.remove_suffix(1);
    if (n == 6) throw CommandError{fmt::format("--volts: more than six values in '{}'", text)};
    double x = 0;
    auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), x);
    if (field.empty() || ec != std::errc() || ptr != field.data() + field.size() ||
        !std::isfinite(x)) {
      throw CommandError{fmt::format("--volts: value {} '{}' is not a finite number", n + 1, field)};
    }
    v[n++] = x;
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (n != 6) throw CommandError{fmt::format("--volts: {} values, expected six (v0..v5)", n)};
  return v;
}

void RunCal(const CalOptions& options) {
  auto loaded = drivers::ati::LoadCalibrationFile(options.file);
  if (!loaded.ok()) throw CommandError{loaded.status().message()};
  const Calibration& cal = *loaded;
  std::optional<Vector6d> volts;
  if (!options.volts.empty()) volts = ParseVolts(options.volts);

  fmt::print("{}: serial {}, {} {} ({} gauges{}), calibrated {}, CalFileVersion {}\n", options.file,
             cal.serial, cal.body_style.empty() ? "?" : cal.body_style, cal.part_number,
             cal.num_gages, cal.thermistor ? " + thermistor" : "",
             cal.cal_date.empty() ? "?" : cal.cal_date,
             cal.cal_file_version.empty() ? "?" : cal.cal_file_version);
  fmt::print("file units: force {} (×{} → N), torque {} (×{} → N·m), distance {}\n",
             cal.force_units, cal.newtons_per_force_unit, cal.torque_units,
             cal.newton_metres_per_torque_unit, cal.dist_units);
  const auto& bt = cal.basic_transform;
  if (cal.matrix_source == "Axis") {
    fmt::print(
        "matrix: ATIDAQ's construction, Axis rows ÷ scale under BasicTransform "
        "d = ({:.6g}, {:.6g}, {:.6g}) m, r = ({:.6g}, {:.6g}, {:.6g})°\n",
        bt.displacement_m[0], bt.displacement_m[1], bt.displacement_m[2], bt.rotation_deg[0],
        bt.rotation_deg[1], bt.rotation_deg[2]);
  } else {
    fmt::print("matrix: the UserAxis rows (the file has no Axis rows)\n");
  }
  if (const auto& check = cal.user_axis_check) {
    const std::string where =
        fmt::format("row {}, gauge {}: differs by {:.3g} {}/V (tolerance {:.3g})",
                    drivers::ati::kAxisNames[check->row], check->gauge, check->max_abs_diff,
                    check->row < 3 ? cal.force_units : cal.torque_units, check->tolerance);
    if (check->agrees) {
      fmt::print(
          "UserAxis rows agree with it to their printed digits (largest difference {:.3g})\n",
          check->max_abs_diff);
    } else {
      fmt::print(stderr,
                 "samara: warning: {}: the UserAxis rows disagree with ATIDAQ's construction "
                 "from the Axis rows ({}); the construction is used, as ATIDAQ does\n",
                 options.file, where);
    }
  }
  fmt::print("temperature compensation: {}\n",
             cal.temperature_compensation_available()
                 ? fmt::format("in the file (thermistor {} V); on by default on the DAQ path",
                               cal.thermistor.value_or(0.0))
                 : std::string("not in the file"));
  // Force rows in N/V, torque rows in N·m/V: one table each, so every
  // column has one unit and one number format.
  for (int block = 0; block < 2; ++block) {
    const char* unit = block == 0 ? "N" : "N·m";
    std::vector<std::string> header = {"axis"};
    for (int j = 0; j < 6; ++j) header.push_back(fmt::format("gauge {} ({}/V)", j, unit));
    header.push_back(fmt::format("max ({})", unit));
    std::vector<std::vector<std::string>> rows;
    for (int i = 3 * block; i < 3 * block + 3; ++i) {
      std::vector<std::string> row = {kAxisNames[i]};
      for (int j = 0; j < 6; ++j) row.push_back(fmt::format("{:.5e}", cal.matrix(i, j)));
      row.push_back(fmt::format("{:.5e}", cal.max_si[i]));
      rows.push_back(std::move(row));
    }
    fmt::print("{} matrix in SI, rows {}:\n", block == 0 ? "force" : "torque",
               block == 0 ? "Fx..Fz" : "Tx..Tz");
    fmt::print("{}",
               FormatTextTable(header, rows, {false, true, true, true, true, true, true, true}));
  }

  nlohmann::json out = {{"command", "cal"},
                        {"file", options.file},
                        {"serial", cal.serial},
                        {"body_style", cal.body_style},
                        {"part_number", cal.part_number},
                        {"cal_date", cal.cal_date},
                        {"cal_file_version", cal.cal_file_version},
                        {"matrix_source", cal.matrix_source},
                        {"channels", cal.channel_count()},
                        {"max", cal.max_si},
                        {"axes", {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"}}};
  out["file_units"] = {{"force", cal.force_units},
                       {"torque", cal.torque_units},
                       {"distance", cal.dist_units},
                       {"angle", cal.angle_units}};
  out["units"] = {{"force", "N"},
                  {"torque", "N·m"},
                  {"matrix_force_rows", "N/V"},
                  {"matrix_torque_rows", "N·m/V"}};
  nlohmann::json matrix = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    matrix.push_back(std::vector<double>{cal.matrix(i, 0), cal.matrix(i, 1), cal.matrix(i, 2),
                                         cal.matrix(i, 3), cal.matrix(i, 4), cal.matrix(i, 5)});
  }
  out["matrix"] = std::move(matrix);
  out["basic_transform"] = {{"dx", bt.displacement_m[0]},   {"dy", bt.displacement_m[1]},
                            {"dz", bt.displacement_m[2]},   {"rx_deg", bt.rotation_deg[0]},
                            {"ry_deg", bt.rotation_deg[1]}, {"rz_deg", bt.rotation_deg[2]}};
  if (const auto& check = cal.user_axis_check) {
    out["user_axis_check"] = {
        {"agrees", check->agrees},       {"max_abs_diff", check->max_abs_diff},
        {"row", kAxisNames[check->row]}, {"gauge", check->gauge},
        {"tolerance", check->tolerance}, {"worst_ratio", check->worst_ratio}};
  }
  out["temperature_compensation"] = {{"available", cal.temperature_compensation_available()}};
  if (cal.bias_slope) out["temperature_compensation"]["bias_slope"] = *cal.bias_slope;
  if (cal.gain_slope) out["temperature_compensation"]["gain_slope"] = *cal.gain_slope;
  if (cal.thermistor) out["temperature_compensation"]["thermistor_V"] = *cal.thermistor;
  if (volts) {
    const Vector6d w = cal.Apply(*volts);
    fmt::print("wrench for volts {}: ", options.volts);
    for (int i = 0; i < 6; ++i) {
      fmt::print("{}{} = {:.5e} {}", i ? ", " : "", kAxisNames[i], w[i], i < 3 ? "N" : "N·m");
    }
    fmt::print("\n");
    out["volts"] = std::vector<double>(volts->data(), volts->data() + 6);
    out["wrench"] = std::vector<double>(w.data(), w.data() + 6);
  }
  WriteJsonOrThrow(options.json, out);
}

}  // namespace

void AddCalCommand(CLI::App& app) {
  auto options = std::make_shared<CalOptions>();
  CLI::App* cmd = app.add_subcommand(
      "cal", "Read an ATI .cal calibration file; print its 6x6 matrix in SI (N, N·m per volt)");
  cmd->add_option("file", options->file, "the .cal file")->required();
  cmd->add_option("--volts", options->volts,
                  "six bias-free gauge voltages v0,...,v5: print the wrench they mean");
  cmd->add_option("--json", options->json, "write the results as JSON (keys matrix, wrench, ...)");
  DeclareFiles(cmd, {"file"}, {"--json"}).Run([options] { RunCal(*options); });
}

}  // namespace samara::cli
