// libFuzzer harness for the identification inputs (issue 8 §2): any bytes
// read as the CSV of `sysid motor`, `sysid tare`, `sysid ctcq`, `sysid
// wing --coeffs`, `sysid prop` and a wing geometry, through the loaders
// the CLI uses (lib/inputs). Invariants: a refusal names the file (and,
// for a value outside its range, the line and the column); whatever loads
// is within its plausible range; and a fit of what loads never yields a
// non-finite estimate, standard error or RMSE while it says it identified,
// nor a non-finite C_T, C_Q from a geometry.
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lib/common/csv_reader.h"
#include "lib/inputs/bench_points.h"
#include "lib/inputs/ranges.h"
#include "lib/inputs/wing_geometry.h"
#include "lib/models/revolving_wing.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/thrust_torque_fit.h"
#include "test/fuzz/fuzz_check.h"

namespace {

using samara::CsvTable;
namespace inputs = samara::inputs;
namespace ranges = samara::inputs::ranges;

// True when `result` loaded; a refusal names the file, and a value out of
// range (a cell's, or a wing's as a whole) the line too: "fuzz.csv:N: ".
// Told by its code, not its text: a header may spell any message (found by
// this harness: a column named "…outside the plausible range").
template <typename T>
bool Loaded(const samara::Result<T>& result) {
  if (result.ok()) return true;
  const std::string& message = result.status().message();
  FUZZ_CHECK(message.rfind("fuzz.csv", 0) == 0);
  if (result.status().code() == samara::StatusCode::kOutOfRange) {
    constexpr std::string_view kFile = "fuzz.csv:";
    FUZZ_CHECK(message.rfind(kFile, 0) == 0 && message.size() > kFile.size() &&
               std::isdigit(static_cast<unsigned char>(message[kFile.size()])));
  }
  return false;
}

bool In(double v, const inputs::PlausibleRange& range) {
  return std::isfinite(v) && v >= range.min && v <= range.max;
}

bool Finite(const samara::sysid::Estimate& e) {
  return std::isfinite(e.value) && std::isfinite(e.se);
}

void Lines(const CsvTable& table, const std::vector<int>& lines, std::size_t n) {
  FUZZ_CHECK(lines.size() == n);
  for (std::size_t k = 0; k < lines.size(); ++k) FUZZ_CHECK(lines[k] == table.line(k));
}

void Motor(const CsvTable& table) {
  const auto data = inputs::LoadMotorPoints(table);
  if (!Loaded(data)) return;
  Lines(table, data->lines, data->points.size());
  for (const auto& p : data->points) {
    FUZZ_CHECK(In(p.u_m_V, ranges::kVoltage) && In(p.current_A, ranges::kCurrent));
    FUZZ_CHECK(In(p.omega_rad_per_s, ranges::kOmega));
  }
  const auto fit = samara::sysid::FitMotorConstants(data->points);
  if (!fit.ok()) {
    FUZZ_CHECK(!fit.status().message().empty());
    return;
  }
  if (!fit->identification.identified()) {
    FUZZ_CHECK(!fit->identification.reason.empty());
    return;
  }
  FUZZ_CHECK(Finite(fit->k_m) && Finite(fit->R_m) && std::isfinite(fit->omega.rmse));
}

void Tare(const CsvTable& table) {
  const auto data = inputs::LoadTarePoints(table);
  if (!Loaded(data)) return;
  Lines(table, data->lines, data->points.size());
  const auto fit = samara::sysid::FitPlatformDrag(data->points);
  if (!fit.ok() || !fit->identification.identified()) return;
  FUZZ_CHECK(Finite(fit->k_d) && std::isfinite(fit->torque.rmse));
}

void Ctcq(const CsvTable& table) {
  const auto data = inputs::LoadCtcqPoints(table);
  if (!Loaded(data)) return;
  std::size_t rows = 0;
  for (const auto& c : data->configs) {
    FUZZ_CHECK(c.points.size() >= 2 && c.points.size() == c.lines.size());
    FUZZ_CHECK(std::abs(c.beta_deg) < 90.0);
    rows += c.points.size();
    const auto fit = samara::sysid::FitThrustTorqueCoefficients(c.points);
    if (!fit.ok() || !fit->identification.identified()) continue;
    FUZZ_CHECK(Finite(fit->C_T) && Finite(fit->C_Q));
  }
  FUZZ_CHECK(rows == table.num_rows());
}

void Coefficients(const CsvTable& table) {
  const auto data = inputs::LoadCoefficients(table);
  if (!Loaded(data)) return;
  FUZZ_CHECK(data->rows.size() == table.num_rows() && data->rows.size() >= 3);
  for (const auto& r : data->rows) {
    FUZZ_CHECK(In(r.C_T, ranges::kThrustCoefficient) && In(r.C_Q, ranges::kTorqueCoefficient));
    FUZZ_CHECK(r.C_T_se.has_value() == r.C_Q_se.has_value());
  }
}

void Propeller(const CsvTable& table) {
  const auto free = inputs::LoadPropellerPoints(table);
  if (Loaded(free)) {
    for (const auto& p : free->points) {
      FUZZ_CHECK(In(p.omega_rad_per_s, ranges::kOmega) && p.omega_rad_per_s > 0.0);
      FUZZ_CHECK(In(p.v_s_m_per_s, ranges::kFreeStream) && In(p.thrust_N, ranges::kThrust));
    }
  }
  const auto driven = inputs::LoadMotorPropellerPoints(table);
  if (Loaded(driven)) {
    for (const auto& p : driven->points) {
      FUZZ_CHECK(In(p.u_m_V, ranges::kVoltage) && p.u_m_V > 0.0);
      FUZZ_CHECK(!p.omega_rad_per_s || In(*p.omega_rad_per_s, ranges::kOmega));
    }
  }
}

void Geometry(const CsvTable& table) {
  const auto wings = inputs::LoadWingGeometry(table);
  if (!Loaded(wings)) return;
  // A few wings only: the node-count search costs per planform.
  for (std::size_t k = 0; k < wings->wings.size() && k < 2; ++k) {
    const auto model = samara::models::RevolvingWingModel::Create(wings->wings[k].geometry, 4);
    FUZZ_CHECK(model.ok());
    const auto c = model->Coefficients<double>({0.1, 1.7, 0.0437, 1.106}, 0.35);
    FUZZ_CHECK(std::isfinite(c.C_T) && std::isfinite(c.C_Q));
    FUZZ_CHECK(c.C_T >= 0.0 && c.C_Q >= 0.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  samara::Result<CsvTable> table = CsvTable::Parse(text, "fuzz.csv");
  if (!table.ok() || table->num_rows() > 200) return 0;
  Motor(*table);
  Tare(*table);
  Ctcq(*table);
  Coefficients(*table);
  Propeller(*table);
  Geometry(*table);
  return 0;
}
