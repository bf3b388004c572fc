// Every command of docs/cli.md's Identification and Forward-model tables, run as
// the built `samara` on small files this test writes: exit code, the JSON
// contract keys and values (the same as calling lib/sysid directly on the
// same points, so the plumbing — columns by name, degrees, lines — is
// exact), the summary on stdout and the outliers named by CSV line.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "lib/common/csv_reader.h"
#include "lib/common/csv_writer.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "lib/sysid/motor_fit.h"
#include "lib/sysid/platform_drag_fit.h"
#include "lib/sysid/propeller_fit.h"
#include "lib/sysid/thrust_torque_fit.h"
#include "test/apps/sysid/cli_runner.h"
#include "test/support/synthetic_bench.h"

namespace samara::testing {
namespace {

using nlohmann::json;

std::string Fmt(double v) { return FormatCsvDouble(v); }

class CliCommandsTest : public ::testing::Test {
 protected:
  CliRun Run(const std::vector<std::string>& args) {
    CliRun run = RunCli(args, dir_);
    EXPECT_NE(run.exit_code, -1) << "samara crashed: " << run.err;
    return run;
  }
  void ExpectOk(const CliRun& run) {
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_EQ(run.err, "");
  }
  TempDir dir_;
};

TEST_F(CliCommandsTest, HelpOnEveryCommand) {
  for (const std::vector<std::string>& cmd :
       std::vector<std::vector<std::string>>{{"sysid", "ctcq"},
                                             {"sysid", "wing"},
                                             {"sysid", "motor"},
                                             {"sysid", "tare"},
                                             {"sysid", "prop"},
                                             {"model", "wing"},
                                             {"model", "prop"}}) {
    std::vector<std::string> args = cmd;
    args.push_back("--help");
    const CliRun run = Run(args);
    EXPECT_EQ(run.exit_code, 0) << cmd[1];
    EXPECT_NE(run.out.find("--json"), std::string::npos) << cmd[1] << run.out;
    EXPECT_NE(run.out.find("Usage:"), std::string::npos) << cmd[1];
  }
}

// Two configurations (6 speeds each, one repeat), columns shuffled, an extra
// column, a comment and CRLF — the file a lab would hand over.
TEST_F(CliCommandsTest, CtcqFitsEachConfigurationAndWritesCsvForSysidWing) {
  std::mt19937_64 rng(11);  // noise N(0, 1 mN) and N(0, 0.05 mN·m) on T, Q
  std::normal_distribution<double> n01(0.0, 1.0);
  std::string csv = "# hand-made wing points\r\nomega,torque,config,note,thrust,wing,beta_deg\r\n";
  std::vector<sysid::ThrustTorquePoint> a, b;
  for (int k = 1; k <= 6; ++k) {
    const double w = 2.0 * std::numbers::pi * k;
    a.push_back({w, 3.1e-4 * w * w + 1e-3 * n01(rng), 2.2e-5 * w * w + 5e-5 * n01(rng)});
    b.push_back({w, 5.0e-4 * w * w + 1e-3 * n01(rng), 6.0e-5 * w * w + 5e-5 * n01(rng)});
  }
  for (const auto& p : a) {
    csv += fmt::format("{},{},A20,x,{},wA,20\r\n", Fmt(p.omega_rad_per_s), Fmt(p.torque_N_m),
                       Fmt(p.thrust_N));
  }
  for (const auto& p : b) {
    csv += fmt::format("{},{},\"B,35\",y,{},wB,35.5\r\n", Fmt(p.omega_rad_per_s),
                       Fmt(p.torque_N_m), Fmt(p.thrust_N));
  }
  const std::string points = dir_.Write("P.csv", csv);
  const CliRun run = Run({"sysid", "ctcq", "--points", points, "--out", dir_.File("C.csv"),
                          "--json", dir_.File("c.json")});
  ExpectOk(run);
  const json out = ReadJson(dir_.File("c.json"));
  ASSERT_EQ(out["configs"].size(), 2u);
  const auto fit_a = *sysid::FitThrustTorqueCoefficients(a);
  const auto fit_b = *sysid::FitThrustTorqueCoefficients(b);
  const json& ja = out["configs"][0];
  EXPECT_EQ(ja["config"], "A20");
  EXPECT_EQ(ja["wing"], "wA");
  EXPECT_EQ(ja["beta_deg"], 20.0);
  EXPECT_EQ(ja["C_T"].get<double>(), fit_a.C_T.value);
  EXPECT_EQ(ja["C_T_se"].get<double>(), fit_a.C_T.se);
  EXPECT_EQ(ja["C_Q"].get<double>(), fit_a.C_Q.value);
  EXPECT_EQ(ja["C_Q_se"].get<double>(), fit_a.C_Q.se);
  EXPECT_EQ(ja["n"], 6);
  EXPECT_EQ(ja["residuals"]["thrust"].size(), 6u);
  EXPECT_EQ(ja["lines"][0], 3);
  EXPECT_NEAR(ja["C_T"].get<double>(), 3.1e-4, 4 * fit_a.C_T.se);
  const json& jb = out["configs"][1];
  EXPECT_EQ(jb["config"], "B,35");
  EXPECT_EQ(jb["beta_deg"], 35.5);
  EXPECT_EQ(jb["C_Q"].get<double>(), fit_b.C_Q.value);
  EXPECT_EQ(jb["lines"][0], 9);
  EXPECT_TRUE(out["outliers"].empty());
  EXPECT_FALSE(out["method"].get<std::string>().empty());
  // The summary is a table an operator reads.
  EXPECT_NE(run.out.find("A20"), std::string::npos);
  EXPECT_NE(run.out.find("C_T (N·s²)"), std::string::npos);
  // One format per column: C_T values of 1e-4 are all in scientific form.
  EXPECT_NE(run.out.find(fmt::format("{:.5e}", fit_b.C_T.value)), std::string::npos) << run.out;

  // --out holds the same numbers, readable by `sysid wing --coeffs`.
  const auto table = CsvTable::ReadFile(dir_.File("C.csv"));
  ASSERT_TRUE(table.ok()) << table.status().ToString();
  EXPECT_EQ(table->header(), (std::vector<std::string>{"config", "wing", "beta_deg", "C_T",
                                                       "C_T_se", "C_Q", "C_Q_se", "n"}));
  EXPECT_EQ((*table->RequireColumn("C_T"))[0], fit_a.C_T.value);
  EXPECT_EQ((*table->RequireColumn("C_Q_se"))[1], fit_b.C_Q.se);
  EXPECT_EQ((*table->RequireStringColumn("config"))[1], "B,35");
}

TEST_F(CliCommandsTest, MotorMatchesTheSolverAndNamesAnOutlierByLine) {
  // 15 paper-like points (seed 5), then one tachometer glitch on line 10.
  std::vector<MotorRow> rows = SyntheticMotorRows(5);
  rows[7].omega += 400.0;  // data row 8 = line 10 (comment and header first)
  std::string csv = "# motor test\nomega,u_m,current\n";
  std::vector<sysid::MotorPoint> points;
  for (const MotorRow& r : rows) {
    csv += fmt::format("{},{},{}\n", Fmt(r.omega), Fmt(r.u_m), Fmt(r.current));
    points.push_back({r.u_m, r.current, r.omega});
  }
  const CliRun run = Run({"sysid", "motor", "--input", dir_.Write("M.csv", csv), "--json",
                          dir_.File("motor.json")});
  ExpectOk(run);
  const auto fit = *sysid::FitMotorConstants(points);
  const json out = ReadJson(dir_.File("motor.json"));
  EXPECT_EQ(out["k_m"].get<double>(), fit.k_m.value);
  EXPECT_EQ(out["k_m_se"].get<double>(), fit.k_m.se);
  EXPECT_EQ(out["R_m"].get<double>(), fit.R_m.value);
  EXPECT_EQ(out["R_m_se"].get<double>(), fit.R_m.se);
  EXPECT_EQ(out["rmse_omega"].get<double>(), fit.omega.rmse);
  EXPECT_EQ(out["n"], 15);
  EXPECT_EQ(out["residuals"]["omega"].size(), 15u);
  ASSERT_EQ(out["outliers"].size(), 1u);
  EXPECT_EQ(out["outliers"][0]["line"], 10);
  EXPECT_EQ(out["outliers"][0]["quantity"], "omega");
  EXPECT_NE(run.out.find("M.csv:10"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("V·s/rad"), std::string::npos);
}

TEST_F(CliCommandsTest, TareMatchesTheSolver) {
  std::string csv = "torque,omega\n";
  std::vector<sysid::TarePoint> points;
  for (const TareRow& r : SyntheticTareRows(6)) {
    csv += fmt::format("{},{}\n", Fmt(r.torque), Fmt(r.omega));
    points.push_back({r.omega, r.torque});
  }
  const CliRun run =
      Run({"sysid", "tare", "--input", dir_.Write("T.csv", csv), "--json", dir_.File("t.json")});
  ExpectOk(run);
  const auto fit = *sysid::FitPlatformDrag(points);
  const json out = ReadJson(dir_.File("t.json"));
  EXPECT_EQ(out["k_d"].get<double>(), fit.k_d.value);
  EXPECT_EQ(out["k_d_se"].get<double>(), fit.k_d.se);
  EXPECT_EQ(out["n"], 11);
  EXPECT_NEAR(fit.k_d.value, kPaperPlatformDrag_N_m_s2, 3 * fit.k_d.se);
  EXPECT_EQ(out["residuals"]["torque"].size(), 11u);
}

// The chain of docs/cli.md: sysid motor → --motor of sysid prop → --prop of
// model prop, each reading what the previous one wrote.
TEST_F(CliCommandsTest, PropWithMotorChainsIntoModelProp) {
  const models::MotorConstants motor = PaperMotor();
  const std::string motor_json = dir_.Write(
      "motor.json", json{{"k_m", motor.k_m_V_s_per_rad}, {"R_m", motor.R_m_ohm}}.dump());
  // 24 of the paper's points (seed 8), every fourth.
  const std::vector<PropRow> all = SyntheticPropRows(8);
  std::string csv = "v_s,thrust,u_m\n";
  std::vector<sysid::MotorPropellerPoint> points;
  for (std::size_t i = 0; i < all.size(); i += 4) {
    csv += fmt::format("{},{},{}\n", Fmt(all[i].v_s), Fmt(all[i].thrust), Fmt(all[i].u_m));
    points.push_back({all[i].u_m, all[i].v_s, all[i].thrust, std::nullopt});
  }
  const CliRun run = Run({"sysid", "prop", "--input", dir_.Write("P.csv", csv), "--motor",
                          motor_json, "--radius", "0.02", "--json", dir_.File("prop.json")});
  ExpectOk(run);
  sysid::PropellerFitOptions options;
  options.spec = {0.02, kRho};
  const auto fit = *sysid::FitMotorPropeller(points, motor, options);
  const json out = ReadJson(dir_.File("prop.json"));
  for (const auto& [key, e] : std::vector<std::pair<std::string, sysid::Estimate>>{
           {"c1", fit.c1}, {"c2", fit.c2}, {"c3", fit.c3}, {"kappa_p", fit.kappa_p}}) {
    EXPECT_DOUBLE_EQ(out[key].get<double>(), e.value) << key;
    EXPECT_DOUBLE_EQ(out[key + "_se"].get<double>(), e.se) << key;
  }
  EXPECT_EQ(out["n"], static_cast<int>(points.size()));
  EXPECT_EQ(out["radius"], 0.02);
  EXPECT_EQ(out["rho"], kRho);
  EXPECT_EQ(out["k_m"], motor.k_m_V_s_per_rad);
  EXPECT_EQ(out["R_m"], motor.R_m_ohm);
  EXPECT_DOUBLE_EQ(out["rmse_thrust"].get<double>(), fit.thrust.rmse);
  EXPECT_EQ(out["residuals"]["thrust"].size(), points.size());

  const CliRun model = Run({"model", "prop", "--prop", dir_.File("prop.json"), "--u-m", "2.75",
                            "--v-s", "3", "--json", dir_.File("state.json")});
  ExpectOk(model);
  const auto state = *models::SolveMotorPropeller(motor, fit.coefficients(), options.spec, 2.75, 3.0);
  const json s = ReadJson(dir_.File("state.json"));
  EXPECT_NEAR(s["thrust"].get<double>(), state.thrust_N, 1e-12);
  EXPECT_NEAR(s["omega"].get<double>(), state.omega_rad_per_s, 1e-9);
  EXPECT_NEAR(s["current"].get<double>(), state.current_A, 1e-12);
  EXPECT_NEAR(s["power"].get<double>(), state.power_W, 1e-12);
  EXPECT_NE(model.out.find("thrust"), std::string::npos);
}

TEST_F(CliCommandsTest, PropWithMeasuredOmegaUsesIt) {
  std::string csv = "u_m,v_s,thrust,omega\n";
  const std::vector<PropRow> all = SyntheticPropRows(9);
  for (std::size_t i = 0; i < all.size(); i += 3) {
    csv += fmt::format("{},{},{},{}\n", Fmt(all[i].u_m), Fmt(all[i].v_s), Fmt(all[i].thrust),
                       Fmt(all[i].omega));
  }
  const std::string motor_json =
      dir_.Write("motor.json", json{{"k_m", 6.58e-4}, {"R_m", 0.87}}.dump());
  const CliRun run = Run({"sysid", "prop", "--input", dir_.Write("P.csv", csv), "--motor",
                          motor_json, "--radius", "0.02", "--json", dir_.File("prop.json")});
  ExpectOk(run);
  const json out = ReadJson(dir_.File("prop.json"));
  EXPECT_TRUE(out.contains("rmse_omega"));
  EXPECT_EQ(out["residuals"]["omega"].size(), out["residuals"]["thrust"].size());
}

TEST_F(CliCommandsTest, PropWithoutMotorThrustOnlyAndWithTorque) {
  const std::vector<PropOmegaRow> rows = SyntheticPropOmegaRows(10);
  std::string thrust_only = "omega,v_s,thrust\n", with_torque = "omega,v_s,thrust,torque\n";
  std::vector<sysid::PropellerPoint> points;
  for (std::size_t i = 0; i < rows.size(); i += 3) {
    const PropOmegaRow& r = rows[i];
    thrust_only += fmt::format("{},{},{}\n", Fmt(r.omega), Fmt(r.v_s), Fmt(r.thrust));
    with_torque +=
        fmt::format("{},{},{},{}\n", Fmt(r.omega), Fmt(r.v_s), Fmt(r.thrust), Fmt(r.torque));
    points.push_back({r.omega, r.v_s, r.thrust, r.torque});
  }
  ExpectOk(Run({"sysid", "prop", "--input", dir_.Write("a.csv", thrust_only), "--radius", "0.02",
                "--json", dir_.File("a.json")}));
  const json a = ReadJson(dir_.File("a.json"));
  EXPECT_TRUE(a.contains("c1") && a.contains("c2_se") && a.contains("rmse_thrust"));
  EXPECT_FALSE(a.contains("c3"));
  EXPECT_FALSE(a.contains("k_m"));
  // A thrust-only propeller cannot drive the steady state: model prop says why.
  const CliRun no_torque = Run({"model", "prop", "--prop", dir_.File("a.json"), "--u-m", "2",
                                "--v-s", "0"});
  EXPECT_NE(no_torque.exit_code, 0);
  EXPECT_NE(no_torque.err.find("missing key 'c3'"), std::string::npos) << no_torque.err;

  ExpectOk(Run({"sysid", "prop", "--input", dir_.Write("b.csv", with_torque), "--radius", "0.02",
                "--rho", "1.204", "--json", dir_.File("b.json")}));
  sysid::PropellerFitOptions options;
  options.spec = {0.02, kRho};
  const auto fit = *sysid::FitPropeller(points, options);
  const json b = ReadJson(dir_.File("b.json"));
  EXPECT_DOUBLE_EQ(b["c1"].get<double>(), fit.c1.value);
  EXPECT_DOUBLE_EQ(b["c3"].get<double>(), fit.c3->value);
  EXPECT_DOUBLE_EQ(b["kappa_p_se"].get<double>(), fit.kappa_p->se);
  EXPECT_TRUE(b.contains("rmse_torque"));
  EXPECT_EQ(b["residuals"]["torque"].size(), points.size());
  // Without k_m in prop.json, model prop takes the motor from --motor.
  const std::string motor_json =
      dir_.Write("motor.json", json{{"k_m", 6.58e-4}, {"R_m", 0.87}}.dump());
  const CliRun needs_motor =
      Run({"model", "prop", "--prop", dir_.File("b.json"), "--u-m", "2", "--v-s", "0"});
  EXPECT_NE(needs_motor.exit_code, 0);
  EXPECT_NE(needs_motor.err.find("missing key 'k_m'"), std::string::npos) << needs_motor.err;
  ExpectOk(Run({"model", "prop", "--prop", dir_.File("b.json"), "--motor", motor_json, "--u-m",
                "2", "--v-s", "0"}));
}

// The paper-like propeller and motor of docs/models.md §10's static table.
TEST_F(CliCommandsTest, ModelPropReproducesThePaperLikeStaticPoints) {
  const std::string prop = dir_.Write(
      "prop.json", json{{"c1", 6.23e-8}, {"c2", 0.535}, {"c3", 2.32e-10}, {"kappa_p", 1.2},
                        {"radius", 0.02}, {"rho", 1.204}, {"k_m", 6.58e-4}, {"R_m", 0.87}}
                       .dump());
  struct Row {
    const char* u_m;
    double omega, thrust_mN, current;
  };
  for (const Row& row : {Row{"1.94", 1533.2, 62.9, 1.070}, Row{"2.75", 1932.1, 100.0, 1.700}}) {
    const CliRun run = Run({"model", "prop", "--prop", prop, "--u-m", row.u_m, "--v-s", "0",
                            "--json", dir_.File("s.json"), "--force"});
    // A hand-written prop.json has no data_range: computed, with a warning.
    EXPECT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.err.find("records no data_range"), std::string::npos) << run.err;
    const json s = ReadJson(dir_.File("s.json"));
    EXPECT_NEAR(s["omega"].get<double>(), row.omega, 0.5) << row.u_m;
    EXPECT_NEAR(s["thrust"].get<double>() * 1e3, row.thrust_mN, 0.1) << row.u_m;
    EXPECT_NEAR(s["current"].get<double>(), row.current, 0.001) << row.u_m;
    EXPECT_NEAR(s["power"].get<double>(), std::stod(row.u_m) * s["current"].get<double>(), 1e-12);
  }
}

std::string GeometryCsv() {
  std::string csv = "wing,r,chord\n";
  for (const GeometryRow& g : PaperLikeGeometryRows()) {
    csv += fmt::format("{},{},{}\n", g.wing, Fmt(g.r), Fmt(g.chord));
  }
  return csv;
}

TEST_F(CliCommandsTest, ModelWingMatchesTheForwardModelInDegrees) {
  const std::string geometry = dir_.Write("W.csv", GeometryCsv());
  const CliRun run = Run({"model", "wing", "--geometry", geometry, "--wing", "w5", "--beta-deg",
                          "20", "--cl0", "0.1", "--cl1", "1.7", "--cd0", "0.0437", "--cd1",
                          "1.106", "--omega", "30", "--json", dir_.File("w.json")});
  ExpectOk(run);
  const auto wings = PaperLikeWings();
  const auto model = *models::RevolvingWingModel::Create(wings[4]);
  const auto k = model.Predict(PaperLiftDrag(), DegToRad(20.0), kRho);
  const json out = ReadJson(dir_.File("w.json"));
  EXPECT_DOUBLE_EQ(out["C_T"].get<double>(), k.C_T);
  EXPECT_DOUBLE_EQ(out["C_Q"].get<double>(), k.C_Q);
  ASSERT_EQ(out["r"].size(), k.stations.size());
  ASSERT_EQ(out["alpha_deg"].size(), k.stations.size());
  const std::size_t mid = k.stations.size() / 2;
  EXPECT_DOUBLE_EQ(out["alpha_deg"][mid].get<double>(), k.stations[mid].alpha_rad * 180 / std::numbers::pi);
  // α = β − φ < β along the span.
  EXPECT_LT(out["alpha_deg"][mid].get<double>(), 20.0);
  EXPECT_GT(out["alpha_deg"][mid].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(out["thrust"].get<double>(), k.C_T * 900.0);
  EXPECT_NE(run.out.find("C_T = "), std::string::npos);
}

// Four configurations of two wings made by the forward model at known
// coefficients (× 1 % noise, seed 12): both methods recover them, and
// nelder-mead reports both objectives.
TEST_F(CliCommandsTest, WingRecoversTheCoefficientsWithBothMethods) {
  const std::string geometry = dir_.Write("W.csv", GeometryCsv());
  const auto wings = PaperLikeWings();
  std::mt19937_64 rng(12);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::string csv = "C_Q,beta_deg,wing,config,C_T\n";
  struct Config {
    const char* name;
    int wing;
    double beta_deg;
  };
  for (const Config& c : {Config{"a10", 0, 10}, Config{"a30", 0, 30}, Config{"a50", 0, 50},
                          Config{"d5", 3, 5}, Config{"d20", 3, 20}, Config{"d40", 3, 40}}) {
    const auto k = *models::PredictWingCoefficients(wings[c.wing], PaperLiftDrag(),
                                                    DegToRad(c.beta_deg), kRho);
    csv += fmt::format("{},{},{},{},{}\n", Fmt(k.C_Q * (1 + 0.01 * n01(rng))), c.beta_deg,
                       wings[c.wing].name(), c.name, Fmt(k.C_T * (1 + 0.01 * n01(rng))));
  }
  const std::string coeffs = dir_.Write("C.csv", csv);
  const CliRun ceres = Run({"sysid", "wing", "--coeffs", coeffs, "--geometry", geometry,
                            "--json", dir_.File("ceres.json")});
  ExpectOk(ceres);
  const json c = ReadJson(dir_.File("ceres.json"));
  const models::LiftDragCoefficients<double> truth = PaperLiftDrag();
  const double truths[] = {truth.C_L0, truth.C_L1, truth.C_D0, truth.C_D1};
  const char* names[] = {"C_L0", "C_L1", "C_D0", "C_D1"};
  for (int i = 0; i < 4; ++i) {
    const double se = c[std::string(names[i]) + "_se"].get<double>();
    EXPECT_GT(se, 0.0) << names[i];
    EXPECT_NEAR(c[names[i]].get<double>(), truths[i], 4 * se) << names[i];
  }
  EXPECT_EQ(c["n"], 6);
  EXPECT_EQ(c["rho"], kRho);
  EXPECT_TRUE(c.contains("rmse_C_T") && c.contains("rmse_C_Q") && c.contains("objective"));
  EXPECT_EQ(c["residuals"]["C_T"].size(), 6u);
  EXPECT_EQ(c["configs"][3]["beta_deg"].get<double>(), 5.0);
  EXPECT_EQ(c["configs"][3]["line"], 5);
  EXPECT_FALSE(c.contains("cross_check"));

  const CliRun nm = Run({"sysid", "wing", "--coeffs", coeffs, "--geometry", geometry, "--method",
                         "nelder-mead", "--json", dir_.File("nm.json")});
  ExpectOk(nm);
  const json n = ReadJson(dir_.File("nm.json"));
  ASSERT_TRUE(n.contains("cross_check"));
  EXPECT_EQ(n["method_name"], "nelder-mead");
  EXPECT_TRUE(n["objectives"].contains("ceres"));
  EXPECT_TRUE(n["objectives"].contains("nelder-mead"));
  // Both methods reach the same optimum to the solvers' tolerances.
  EXPECT_NEAR(n["objective"].get<double>(), c["objective"].get<double>(),
              1e-3 * c["objective"].get<double>() + 1e-9);
  EXPECT_NEAR(n["C_L1"].get<double>(), c["C_L1"].get<double>(), c["C_L1_se"].get<double>());
  EXPECT_NE(nm.out.find("(ceres"), std::string::npos) << nm.out;
}

}  // namespace
}  // namespace samara::testing
