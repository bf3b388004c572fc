// libFuzzer harness for the identification inputs (issue 8 §2): any bytes
// read as the CSV of `sysid motor`, `sysid tare`, `sysid ctcq` and a wing
// geometry, with the CLI's column checks and plausible ranges
// (apps/samara/sysid_inputs.h). Invariants: a value outside its range is
// refused naming file:line and the column; and whatever passes the checks,
// a fit never yields a non-finite estimate, standard error or RMSE while
// it says it identified, nor a non-finite C_T, C_Q from a geometry.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "apps/samara/sysid_inputs.h"
#include "lib/common/csv_reader.h"
#include "lib/models/revolving_wing.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/thrust_torque_fit.h"
#include "test/fuzz/fuzz_check.h"

namespace {

using samara::ColumnCheck;
using samara::CsvTable;
namespace ranges = samara::cli::ranges;

// The column as the CLI reads it, or nullopt when it refuses it; a refusal
// for range names the file, the line and the column.
std::optional<std::vector<double>> Column(const CsvTable& table, const char* name,
                                          ColumnCheck checks,
                                          const samara::cli::PlausibleRange& range) {
  auto values = table.RequireColumn(name, checks);
  if (!values.ok()) return std::nullopt;
  const samara::Status in_range = samara::cli::CheckRange(table, name, *values, range);
  if (!in_range.ok()) {
    FUZZ_CHECK(in_range.message().rfind("fuzz.csv:", 0) == 0);
    FUZZ_CHECK(in_range.message().find(std::string("column '") + name + "'") != std::string::npos);
    FUZZ_CHECK(in_range.message().find("outside the plausible range") != std::string::npos);
    return std::nullopt;
  }
  for (double v : *values) FUZZ_CHECK(std::isfinite(v) && v >= range.min && v <= range.max);
  return std::move(values).value();
}

bool Finite(const samara::sysid::Estimate& e) { return std::isfinite(e.value) && std::isfinite(e.se); }

void Motor(const CsvTable& table) {
  const auto u = Column(table, "u_m", ColumnCheck::kFinite, ranges::kVoltage);
  const auto i = Column(table, "current", ColumnCheck::kFinite, ranges::kCurrent);
  const auto w = Column(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega);
  if (!u || !i || !w) return;
  std::vector<samara::sysid::MotorPoint> points;
  for (std::size_t k = 0; k < u->size(); ++k) points.push_back({(*u)[k], (*i)[k], (*w)[k]});
  const auto fit = samara::sysid::FitMotorConstants(points);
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
  const auto w = Column(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega);
  const auto q = Column(table, "torque", ColumnCheck::kFinite, ranges::kTorque);
  if (!w || !q) return;
  std::vector<samara::sysid::TarePoint> points;
  for (std::size_t k = 0; k < w->size(); ++k) points.push_back({(*w)[k], (*q)[k]});
  const auto fit = samara::sysid::FitPlatformDrag(points);
  if (!fit.ok() || !fit->identification.identified()) return;
  FUZZ_CHECK(Finite(fit->k_d) && std::isfinite(fit->torque.rmse));
}

void Ctcq(const CsvTable& table) {
  const auto w = Column(table, "omega", ColumnCheck::kNonNegative, ranges::kOmega);
  const auto t = Column(table, "thrust", ColumnCheck::kFinite, ranges::kThrust);
  const auto q = Column(table, "torque", ColumnCheck::kFinite, ranges::kTorque);
  if (!w || !t || !q) return;
  std::vector<samara::sysid::ThrustTorquePoint> points;
  for (std::size_t k = 0; k < w->size(); ++k) points.push_back({(*w)[k], (*t)[k], (*q)[k]});
  const auto fit = samara::sysid::FitThrustTorqueCoefficients(points);
  if (!fit.ok() || !fit->identification.identified()) return;
  FUZZ_CHECK(Finite(fit->C_T) && Finite(fit->C_Q));
}

void Geometry(const CsvTable& table) {
  const auto wings = samara::cli::LoadWingGeometries(table);
  if (!wings.ok()) {
    FUZZ_CHECK(wings.status().message().rfind("fuzz.csv", 0) == 0);
    return;
  }
  // A few wings only: the node-count search costs per planform.
  for (std::size_t k = 0; k < wings->size() && k < 2; ++k) {
    const auto model = samara::models::RevolvingWingModel::Create((*wings)[k].geometry, 4);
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
  Geometry(*table);
  return 0;
}
