// make_datasets OUT_DIR — writes the example datasets of datasets/sysid/
// (CSV inputs of every `samara sysid` command, a README per folder and
// truth.json) under OUT_DIR/sysid/. Deterministic: fixed seeds, the
// PAPERLIKE.md truths and the forward models of lib/models, through
// test/support/synthetic_bench.h. The shipped files are this program's
// output; the datasets_fresh test regenerates them and compares.
#include <sys/stat.h>

#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "lib/common/csv_writer.h"
#include "lib/common/file_io.h"
#include "lib/models/revolving_wing.h"
#include "test/support/synthetic_bench.h"

namespace {

namespace st = samara::testing;
using nlohmann::json;

// Seeds of std::mt19937_64, one per dataset.
constexpr std::uint64_t kWingPointsSeed = 20261201;
constexpr std::uint64_t kWingCoeffsSeed = 20261202;
constexpr std::uint64_t kMotorSeed = 20261203;
constexpr std::uint64_t kTareSeed = 20261204;
constexpr std::uint64_t kPropSeed = 20261205;
constexpr std::uint64_t kPropDatabaseSeed = 20261206;

// Measurements are written with 7 significant digits, like the instruments'
// resolution; exact settings (voltages, pitches) come out short anyway.
constexpr int kDigits = 7;

void Check(const samara::Status& status) {
  if (!status.ok()) {
    std::fprintf(stderr, "make_datasets: %s\n", status.ToString().c_str());
    std::exit(1);
  }
}

void MakeDir(const std::string& path) {
  if (::mkdir(path.c_str(), 0755) != 0 && errno != EEXIST) {
    std::fprintf(stderr, "make_datasets: cannot create %s\n", path.c_str());
    std::exit(1);
  }
}

std::string Header(const std::string& what) {
  return fmt::format(
      "{}\nMade by datasets/tools/make_datasets.cc (target make_datasets) from the\n"
      "PAPERLIKE.md truths; see README.md in this folder. Units SI, angles in degrees.",
      what);
}

void WriteWing(const std::string& dir, json* truth) {
  MakeDir(dir);
  // Geometry of the six wings.
  samara::CsvWriter geometry({"wing", "r", "chord"}, Header("Six paper-like wings: stations root to tip (m)."));
  for (const st::GeometryRow& row : st::PaperLikeGeometryRows()) {
    geometry.Add(row.wing).Add(row.r, kDigits).Add(row.chord, kDigits);
    geometry.EndRow();
  }
  Check(geometry.WriteFile(dir + "/geometry.csv"));

  // Averaged points of the 29 configurations (input of `sysid ctcq`).
  samara::CsvWriter points({"config", "wing", "beta_deg", "omega", "thrust", "torque"}, Header(fmt::format(
      "Wing test, 29 configurations x 5 speeds x 3 repeats (seed {}).", kWingPointsSeed)));
  for (const st::WingPointRow& row : st::SyntheticWingPoints(kWingPointsSeed)) {
    points.Add(row.config).Add(row.wing).Add(row.beta_deg, kDigits).Add(row.omega, kDigits);
    points.Add(row.thrust, kDigits).Add(row.torque, kDigits);
    points.EndRow();
  }
  Check(points.WriteFile(dir + "/points.csv"));

  // Empirical coefficients of the 29 configurations (input of `sysid wing`),
  // with the standard deviation of their noise as C_T_se, C_Q_se (the
  // columns `sysid ctcq --out` writes).
  double mean_t = 0.0, mean_q = 0.0;
  const auto model_coeffs = st::PaperLikeModelCoefficients();
  for (const auto& r : model_coeffs) {
    mean_t += r.C_T / model_coeffs.size();
    mean_q += r.C_Q / model_coeffs.size();
  }
  samara::CsvWriter coeffs({"config", "wing", "beta_deg", "C_T", "C_T_se", "C_Q", "C_Q_se"},
                           Header(fmt::format("C_T, C_Q of 29 configurations: model + N(0, 2 % of the "
                                              "mean coefficient) (seed {}); C_T_se, C_Q_se that SD.",
                                              kWingCoeffsSeed)));
  for (const st::WingCoefficientRow& row : st::SyntheticWingCoefficients(kWingCoeffsSeed)) {
    coeffs.Add(row.config).Add(row.wing).Add(row.beta_deg, kDigits).Add(row.C_T, kDigits);
    coeffs.Add(0.02 * mean_t, kDigits).Add(row.C_Q, kDigits).Add(0.02 * mean_q, kDigits);
    coeffs.EndRow();
  }
  Check(coeffs.WriteFile(dir + "/coeffs.csv"));

  // The model coefficients each configuration was made from.
  const auto truth_ld = st::PaperLiftDrag();
  json configs = json::array();
  std::string table;
  for (const st::WingConfigRow& c : st::PaperLikeConfigurations()) {
    for (const samara::models::WingGeometry& g : st::PaperLikeWings()) {
      if (g.name() != c.wing) continue;
      const auto model = *samara::models::RevolvingWingModel::Create(g);
      const auto k = model.Coefficients(truth_ld, st::DegToRad(c.beta_deg), st::kRho);
      configs.push_back({{"config", c.config}, {"wing", c.wing}, {"beta_deg", c.beta_deg},
                         {"C_T", k.C_T}, {"C_Q", k.C_Q}});
      table += fmt::format("| {} | {} | {} | {:.5g} | {:.5g} |\n", c.config, c.wing, c.beta_deg,
                           k.C_T, k.C_Q);
    }
  }
  (*truth)["wing"] = {{"C_L0", truth_ld.C_L0}, {"C_L1", truth_ld.C_L1}, {"C_D0", truth_ld.C_D0},
                      {"C_D1", truth_ld.C_D1}, {"rho", st::kRho}, {"configs", configs}};

  std::string readme = fmt::format(R"(# Wing test: C_T, C_Q and lift/drag coefficients

Synthetic data like the paper's wing test (29 configurations of six wings,
0–50° pitch), made by `make_datasets` (datasets/tools/make_datasets.cc) with
test/support/synthetic_bench.h and the forward model of lib/models
(MODELS.md §1, ρ = {} kg/m³).

| file | what | made from |
| --- | --- | --- |
| geometry.csv | `wing,r,chord`: stations of the six wings w1–w6 (AR 1.6–5.7) | `PaperLikeGeometryRows()` |
| points.csv | `config,wing,beta_deg,omega,thrust,torque`: 29 configs × 5 speeds (2π…14π rad/s) × 3 repeats | `SyntheticWingPoints(seed {})`: model T, Q + N(0, 0.5 mN), N(0, 0.02 mN·m) |
| coeffs.csv | `config,wing,beta_deg,C_T,C_T_se,C_Q,C_Q_se` of the 29 configs | `SyntheticWingCoefficients(seed {})`: model + N(0, 2 % of the mean C_T, C_Q); C_T_se, C_Q_se that SD |

Truth (PAPERLIKE.md): C_L0 = {}, C_L1 = {}, C_D0 = {}, C_D1 = {}.

```sh
samara sysid ctcq --points points.csv --out my_coeffs.csv
samara sysid wing --coeffs coeffs.csv --geometry geometry.csv
samara model wing --geometry geometry.csv --wing w5 --beta-deg 20 --cl0 0.1 --cl1 1.7 --cd0 0.0437 --cd1 1.106
```

Model C_T (N·s²) and C_Q (N·m·s²) of each configuration at the truth (what
`sysid ctcq` on points.csv should recover, within its standard errors):

| config | wing | beta_deg | C_T | C_Q |
| --- | --- | --- | --- | --- |
{}
Measurements are written with {} significant digits. Machine-readable
truths: ../truth.json.
)",
                                   st::kRho, kWingPointsSeed, kWingCoeffsSeed, truth_ld.C_L0,
                                   truth_ld.C_L1, truth_ld.C_D0, truth_ld.C_D1, table, kDigits);
  Check(samara::WriteFileAtomically(dir + "/README.md", readme));
}

void WriteMotor(const std::string& dir, json* truth) {
  MakeDir(dir);
  samara::CsvWriter motor({"u_m", "current", "omega"}, Header(fmt::format(
      "Motor steady states: 3 propellers x 5 voltages 0.1-3.0 V (seed {}).", kMotorSeed)));
  for (const st::MotorRow& row : st::SyntheticMotorRows(kMotorSeed)) {
    motor.Add(row.u_m, kDigits).Add(row.current, kDigits).Add(row.omega, kDigits);
    motor.EndRow();
  }
  Check(motor.WriteFile(dir + "/motor.csv"));
  const auto m = st::PaperMotor();
  (*truth)["motor"] = {{"k_m", m.k_m_V_s_per_rad}, {"R_m", m.R_m_ohm}};
  const std::string readme = fmt::format(R"(# DC motor: k_m, R_m

`motor.csv` (`u_m,current,omega`): steady states of the motor driving three
propellers (the paper-like one with c1, c3 scaled by 0.8, 0.9, 1.0) at five
voltages 0.1–3.0 V, like the paper's. Made by `make_datasets`
(datasets/tools/make_datasets.cc) with `SyntheticMotorRows(seed {})` of
test/support/synthetic_bench.h: the steady state of lib/models
(SolveMotorPropeller), then ω + N(0, 25 rad/s) (tachometer) and
i + N(0, 0.5 % + 2 mA).

Truth (PAPERLIKE.md): k_m = {} V·s/rad, R_m = {} Ω.

```sh
samara sysid motor --input motor.csv --json motor.json
```
)",
                                         kMotorSeed, m.k_m_V_s_per_rad, m.R_m_ohm);
  Check(samara::WriteFileAtomically(dir + "/README.md", readme));
}

void WriteTare(const std::string& dir, json* truth) {
  MakeDir(dir);
  samara::CsvWriter tare({"omega", "torque"}, Header(fmt::format(
      "Propeller turntable spun without propellers, 11 speeds (seed {}).", kTareSeed)));
  for (const st::TareRow& row : st::SyntheticTareRows(kTareSeed)) {
    tare.Add(row.omega, kDigits).Add(row.torque, kDigits);
    tare.EndRow();
  }
  Check(tare.WriteFile(dir + "/tare.csv"));
  (*truth)["tare"] = {{"k_d", st::kPaperPlatformDrag_N_m_s2}};
  const std::string readme = fmt::format(R"(# Platform drag: k_d

`tare.csv` (`omega,torque`): the propeller turntable spun without propellers
at 11 speeds 2–30 rad/s; torque is the cell's vertical torque
τ_z = −k_d Ω² + N(0, 0.1 mN·m). Made by `make_datasets`
(datasets/tools/make_datasets.cc) with `SyntheticTareRows(seed {})` of
test/support/synthetic_bench.h.

Truth: k_d = {} N·m·s² (not in the paper; chosen so the platform alone takes
about 7 mN·m at the hover speed 18.8 rad/s).

```sh
samara sysid tare --input tare.csv
```
)",
                                         kTareSeed, st::kPaperPlatformDrag_N_m_s2);
  Check(samara::WriteFileAtomically(dir + "/README.md", readme));
}

void WriteProp(const std::string& dir, json* truth) {
  MakeDir(dir);
  const std::vector<st::PropRow> rows = st::SyntheticPropRows(kPropSeed);
  samara::CsvWriter points({"u_m", "v_s", "thrust"}, Header(fmt::format(
      "Motor-driven propeller, the paper's 95 points (seed {}).", kPropSeed)));
  samara::CsvWriter with_omega({"u_m", "v_s", "thrust", "omega"}, Header(fmt::format(
      "Motor-driven propeller, the paper's 95 points with the tachometer speed (seed {}).",
      kPropSeed)));
  for (const st::PropRow& row : rows) {
    points.Add(row.u_m, kDigits).Add(row.v_s, kDigits).Add(row.thrust, kDigits);
    points.EndRow();
    with_omega.Add(row.u_m, kDigits).Add(row.v_s, kDigits).Add(row.thrust, kDigits);
    with_omega.Add(row.omega, kDigits);
    with_omega.EndRow();
  }
  Check(points.WriteFile(dir + "/points.csv"));
  Check(with_omega.WriteFile(dir + "/points_with_omega.csv"));

  samara::CsvWriter database({"omega", "v_s", "thrust", "torque"}, Header(fmt::format(
      "Propeller-database style: measured speed, thrust and shaft torque (seed {}).",
      kPropDatabaseSeed)));
  for (const st::PropOmegaRow& row : st::SyntheticPropOmegaRows(kPropDatabaseSeed)) {
    database.Add(row.omega, kDigits).Add(row.v_s, kDigits).Add(row.thrust, kDigits);
    database.Add(row.torque, kDigits);
    database.EndRow();
  }
  Check(database.WriteFile(dir + "/database.csv"));

  const auto m = st::PaperMotor();
  const json motor = {{"k_m", m.k_m_V_s_per_rad},
                      {"R_m", m.R_m_ohm},
                      {"note", "the motor the propeller data were made with (PAPERLIKE.md)"}};
  Check(samara::WriteFileAtomically(dir + "/motor.json", motor.dump(2) + "\n"));

  const auto p = st::PaperPropeller();
  const auto spec = st::PaperPropellerSpec();
  (*truth)["prop"] = {{"c1", p.c1},           {"c2", p.c2}, {"c3", p.c3},
                      {"kappa_p", p.kappa_p}, {"radius", spec.radius_m},
                      {"rho", spec.rho_kg_per_m3}, {"k_m", m.k_m_V_s_per_rad}, {"R_m", m.R_m_ohm}};
  const std::string readme = fmt::format(R"(# Motor-driven propeller: c1, c2, c3, kappa_p

Made by `make_datasets` (datasets/tools/make_datasets.cc) with
test/support/synthetic_bench.h and the steady state of lib/models
(MODELS.md §5: τ_m = τ_p solved for ω).

| file | what | made from |
| --- | --- | --- |
| points.csv | `u_m,v_s,thrust`: the paper's 95 points (seven voltages 0.5–3.0 V ×3 and 3.5 V ×2 static; 1.94 V and 2.75 V at v_s = 0…11 m/s ×3) | `SyntheticPropRows(seed {})`: thrust + N(0, 2.6 mN) |
| points_with_omega.csv | the same points with the tachometer speed `omega` | ω + N(0, 25 rad/s) |
| database.csv | `omega,v_s,thrust,torque`: propeller-database style (speed measured, shaft torque) for the no-motor form | `SyntheticPropOmegaRows(seed {})`: thrust + N(0, 2.6 mN), torque + N(0, 10 µN·m) |
| motor.json | k_m, R_m the data were made with (what `--motor` reads) | PAPERLIKE.md |

Truth (PAPERLIKE.md, r_p = {} m, ρ = {} kg/m³): c1 = {} N·s², c2 = {},
c3 = {} N·m·s², κ_p = {}; motor k_m = {} V·s/rad, R_m = {} Ω.

```sh
samara sysid prop --input points.csv --motor motor.json --radius 0.02 --json prop.json
samara sysid prop --input database.csv --radius 0.02
samara model prop --prop prop.json --u-m 2.75 --v-s 0
```
)",
                                         kPropSeed, kPropDatabaseSeed, spec.radius_m,
                                         spec.rho_kg_per_m3, p.c1, p.c2, p.c3, p.kappa_p,
                                         m.k_m_V_s_per_rad, m.R_m_ohm);
  Check(samara::WriteFileAtomically(dir + "/README.md", readme));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_datasets OUT_DIR  (writes OUT_DIR/sysid/...)\n");
    return 2;
  }
  const std::string root = std::string(argv[1]) + "/sysid";
  MakeDir(argv[1]);
  MakeDir(root);
  json truth;
  truth["note"] = "The truths the example datasets were made from (PAPERLIKE.md).";
  WriteWing(root + "/wing", &truth);
  WriteMotor(root + "/motor", &truth);
  WriteTare(root + "/tare", &truth);
  WriteProp(root + "/propeller", &truth);
  Check(samara::WriteFileAtomically(root + "/truth.json", truth.dump(2) + "\n"));
  return 0;
}
