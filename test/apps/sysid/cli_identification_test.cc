// Fits that fail loudly (issue 13 §4, issue 8 §1): every sysid command
// whose fit did not identify — a parameter on its bound, collinear data, a
// singular covariance — exits kExitNotIdentified (3) with one stderr line
// naming the reason, still writes its JSON with `converged: false`, and
// prints no standard error for what the data cannot see. And `samara model`
// against the range of the data a fit was made from: warn outside it,
// refuse beyond the margin unless --extrapolate.
#include <cmath>
#include <numbers>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "lib/common/csv_reader.h"
#include "lib/common/csv_writer.h"
#include "lib/models/propeller.h"
#include "test/apps/sysid/cli_runner.h"
#include "test/support/synthetic_bench.h"

namespace samara::testing {
namespace {

using nlohmann::json;

constexpr int kExitNotIdentified = 3;  // apps/samara/exit_codes.h

const std::string kData = std::string(SAMARA_DATASETS_DIR) + "/sysid";

class CliIdentificationTest : public ::testing::Test {
 protected:
  CliRun Run(const std::vector<std::string>& args) {
    CliRun run = RunCli(args, dir_);
    EXPECT_NE(run.exit_code, -1) << "samara crashed: " << run.err;
    return run;
  }
  // The shipped geometry with every chord scaled by `factor`.
  std::string ScaledGeometry(double factor) {
    CsvTable table = *CsvTable::ReadFile(kData + "/wing/geometry.csv");
    std::string csv = "wing,r,chord\n";
    const auto r = *table.RequireColumn("r"), chord = *table.RequireColumn("chord");
    const auto wing = *table.RequireStringColumn("wing");
    for (std::size_t i = 0; i < r.size(); ++i) {
      csv += fmt::format("{},{},{}\n", wing[i], FormatCsvDouble(r[i]),
                         FormatCsvDouble(chord[i] * factor));
    }
    return dir_.Write(fmt::format("W_{}.csv", factor), csv);
  }
  // One stderr line, "samara: " first, containing every one of `parts`.
  void ExpectOneLine(const CliRun& run, const std::vector<std::string>& parts) {
    const std::vector<std::string> lines = Lines(run.err);
    ASSERT_EQ(lines.size(), 1u) << run.err;
    EXPECT_EQ(lines[0].rfind("samara: ", 0), 0u) << run.err;
    for (const std::string& p : parts) EXPECT_NE(lines[0].find(p), std::string::npos) << run.err;
  }
  TempDir dir_;
};

// Every number printed in `text` is at most 12 characters long: the
// summary's formats never spell out 1e300 in fixed point.
void ExpectShortNumbers(const std::string& text) {
  const std::regex number("[-+]?[0-9][0-9.]*(e[-+]?[0-9]+)?");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it) {
    EXPECT_LE(it->str().size(), 12u) << it->str();
  }
}

// The shipped coefficients on wings with a tenth of the real chords: the
// model can only approach them with C_L0, C_L1 and C_D1 on their upper
// bounds. Before: exit 0 with those numbers as the result.
TEST_F(CliIdentificationTest, WingOnItsBoundsExitsNotIdentified) {
  const std::string json_path = dir_.File("wing.json");
  const CliRun run = Run({"sysid", "wing", "--coeffs", kData + "/wing/coeffs.csv", "--geometry",
                          ScaledGeometry(0.1), "--json", json_path});
  EXPECT_EQ(run.exit_code, kExitNotIdentified) << run.out << run.err;
  ExpectOneLine(run, {"coeffs.csv: not identified", "C_L0 = 1.5 (upper bound 1.5)",
                      "C_L1 = 5 (upper bound 5)", "C_D1 = 6 (upper bound 6)"});
  EXPECT_NE(run.out.find("NOT IDENTIFIED"), std::string::npos) << run.out;
  ExpectShortNumbers(run.out);
  const json out = ReadJson(json_path);
  EXPECT_EQ(out["converged"], false);
  EXPECT_EQ(out["solver_converged"], true);
  EXPECT_EQ(out["at_bounds"], json({"C_L0", "C_L1", "C_D1"}));
  EXPECT_NE(out["reason"].get<std::string>().find("on their bounds"), std::string::npos);
  // No SE for a parameter its bound holds; the free one keeps its SE.
  EXPECT_TRUE(out["C_L0_se"].is_null());
  EXPECT_TRUE(out["C_D1_se"].is_null());
  EXPECT_TRUE(out["C_D0_se"].is_number());
  EXPECT_TRUE(out["covariance"][0][0].is_null());
  EXPECT_TRUE(out["covariance"][2][2].is_number());
}

// Drag a tenth of the shipped one: C_D0 and C_D1 end on zero, where C_L/C_D
// has no maximum. The summary says so in words (it once printed a
// 300-digit number) and the JSON has null there.
TEST_F(CliIdentificationTest, UnboundedGlideRatioIsSaidInWords) {
  CsvTable table = *CsvTable::ReadFile(kData + "/wing/coeffs.csv");
  std::string csv = "config,wing,beta_deg,C_T,C_Q\n";
  const auto config = *table.RequireStringColumn("config"), wing = *table.RequireStringColumn("wing");
  const auto beta = *table.RequireColumn("beta_deg"), ct = *table.RequireColumn("C_T"),
             cq = *table.RequireColumn("C_Q");
  for (std::size_t i = 0; i < ct.size(); ++i) {
    csv += fmt::format("{},{},{},{},{}\n", config[i], wing[i], beta[i], FormatCsvDouble(ct[i]),
                       FormatCsvDouble(0.1 * cq[i]));
  }
  const CliRun run = Run({"sysid", "wing", "--coeffs", dir_.Write("C.csv", csv), "--geometry",
                          kData + "/wing/geometry.csv", "--json", dir_.File("w.json")});
  EXPECT_EQ(run.exit_code, kExitNotIdentified) << run.out << run.err;
  ExpectOneLine(run, {"C_D0 = 0 (lower bound 0)"});
  EXPECT_NE(run.out.find("max C_L/C_D unbounded (C_D reaches 0)"), std::string::npos) << run.out;
  ExpectShortNumbers(run.out);
  const json out = ReadJson(dir_.File("w.json"));
  EXPECT_TRUE(out["summary"]["max_glide_ratio"].is_null());
  EXPECT_EQ(out["converged"], false);
}

// Current proportional to voltage: k_m and R_m are not separable.
TEST_F(CliIdentificationTest, CollinearMotorDataNameWhatIsNotIdentifiable) {
  const std::string input =
      dir_.Write("M.csv", "u_m,current,omega\n1,0.5,1000\n2,1,2000\n3,1.5,3000\n2.5,1.25,2480\n");
  const CliRun run = Run({"sysid", "motor", "--input", input, "--json", dir_.File("m.json")});
  EXPECT_EQ(run.exit_code, kExitNotIdentified) << run.out << run.err;
  ExpectOneLine(run, {"M.csv: not identified", "singular covariance (rank 1 of 2)",
                      "voltage and current are collinear"});
  const json out = ReadJson(dir_.File("m.json"));
  EXPECT_EQ(out["converged"], false);
  EXPECT_NE(out["reason"].get<std::string>().find("collinear"), std::string::npos);
  EXPECT_EQ(out["not_identifiable"], json({"k_m", "R_m"}));
  EXPECT_TRUE(out["k_m_se"].is_null());
  EXPECT_TRUE(out["R_m_se"].is_null());
  EXPECT_EQ(out["identifiability"]["rank"], 1);
  EXPECT_NE(run.out.find("not identifiable from these data (no standard error): k_m, R_m"),
            std::string::npos)
      << run.out;
}

// Static thrust-stand data (87 points at v_s = 0, a Crazyflie-sized rotor)
// through `sysid prop` without --motor: thrust = ω² c1 (c2 − X(c1, c2)), so
// only k = c1 (c2 − X0) is determined. Reported with its SE (that of the
// least-squares slope of thrust on ω²), c1 and c2 without SEs, exit 3.
TEST_F(CliIdentificationTest, StaticPropellerDataPinOnlyTheirThrustCoefficient) {
  const models::PropellerSpec spec{0.0235, 1.204};
  const models::PropellerCoefficients<double> truth{1.407e-7, 0.2121, 1e-10, 1.2};
  std::mt19937_64 rng(87);  // thrust noise N(0, 2 mN)
  std::normal_distribution<double> n01(0.0, 1.0);
  std::string csv = "omega,v_s,thrust\n";
  double s4 = 0.0, st = 0.0;
  std::vector<std::pair<double, double>> points;
  for (int i = 0; i < 87; ++i) {
    const double w = 500.0 + 2000.0 * i / 86.0;
    const double t = models::PropellerThrustN(truth, w, 0.0, spec) + 2e-3 * n01(rng);
    csv += fmt::format("{},0,{}\n", FormatCsvDouble(w), FormatCsvDouble(t));
    points.push_back({w, t});
    s4 += w * w * w * w;
    st += t * w * w;
  }
  const double k = st / s4;
  double ss = 0.0;
  for (const auto& [w, t] : points) ss += (t - k * w * w) * (t - k * w * w);
  const double k_se = std::sqrt(ss / 86.0 / s4);

  const CliRun run = Run({"sysid", "prop", "--input", dir_.Write("P.csv", csv), "--radius",
                          "0.0235", "--json", dir_.File("p.json")});
  EXPECT_EQ(run.exit_code, kExitNotIdentified) << run.out << run.err;
  ExpectOneLine(run, {"P.csv: not identified", "the data do not determine c1, c2",
                      "they pin k = c1 (c2 - X0)"});
  EXPECT_NE(run.out.find("what the data do determine"), std::string::npos) << run.out;
  const json out = ReadJson(dir_.File("p.json"));
  EXPECT_EQ(out["converged"], false);
  EXPECT_EQ(out["not_identifiable"], json({"c1", "c2"}));
  EXPECT_TRUE(out["c1_se"].is_null());
  EXPECT_TRUE(out["c2_se"].is_null());
  EXPECT_EQ(out["identifiability"]["rank"], 1);
  ASSERT_EQ(out["pinned"].size(), 1u);
  EXPECT_EQ(out["pinned"][0]["name"], "k");
  EXPECT_NEAR(out["pinned"][0]["value"].get<double>(), k, 1e-9 * k);
  EXPECT_NEAR(out["pinned"][0]["se"].get<double>(), k_se, 1e-3 * k_se);
}

// The shipped motor-driven propeller points at v_s = 0 only (29 of them)
// through `sysid prop --motor`: static data see thrust = k ω² and shaft
// torque = k_tau ω², two combinations of the four parameters. Exit 3, the
// JSON written with converged: false, the two pinned combinations with
// their SEs, no SE for c1 … kappa_p; and `model prop` refuses the result.
TEST_F(CliIdentificationTest, StaticMotorDrivenPropellerDataPinThrustAndTorqueCoefficients) {
  CsvTable table = *CsvTable::ReadFile(kData + "/propeller/points.csv");
  const auto u_m = *table.RequireColumn("u_m"), v_s = *table.RequireColumn("v_s"),
             thrust = *table.RequireColumn("thrust");
  std::string csv = "u_m,v_s,thrust\n";
  int rows = 0;
  for (std::size_t i = 0; i < u_m.size(); ++i) {
    if (v_s[i] != 0.0) continue;
    csv += fmt::format("{},0,{}\n", FormatCsvDouble(u_m[i]), FormatCsvDouble(thrust[i]));
    ++rows;
  }
  ASSERT_GE(rows, 10);
  const std::string prop = dir_.File("p.json");
  const CliRun run = Run({"sysid", "prop", "--input", dir_.Write("S.csv", csv), "--motor",
                          kData + "/propeller/motor.json", "--radius", "0.02", "--json", prop});
  EXPECT_EQ(run.exit_code, kExitNotIdentified) << run.out << run.err;
  ExpectOneLine(run, {"S.csv: not identified", "the data do not determine c1, c2, c3, kappa_p",
                      "they pin k = c1 (c2 - X0)", "they pin k_tau = c3 + r_p k kappa_p X0"});
  EXPECT_NE(run.out.find("NOT IDENTIFIED"), std::string::npos) << run.out;
  const json out = ReadJson(prop);
  EXPECT_EQ(out["converged"], false);
  EXPECT_NE(out["reason"].get<std::string>().find("singular covariance (rank 2 of 4)"),
            std::string::npos)
      << out["reason"];
  EXPECT_EQ(out["not_identifiable"], json({"c1", "c2", "c3", "kappa_p"}));
  for (const char* name : {"c1", "c2", "c3", "kappa_p"}) {
    EXPECT_TRUE(out[std::string(name) + "_se"].is_null()) << name;
  }
  EXPECT_EQ(out["identifiability"]["rank"], 2);
  ASSERT_EQ(out["pinned"].size(), 2u);
  EXPECT_EQ(out["pinned"][0]["name"], "k");
  EXPECT_EQ(out["pinned"][1]["name"], "k_tau");
  for (const json& c : out["pinned"]) {
    EXPECT_GT(c["value"].get<double>(), 0.0) << c;
    EXPECT_GT(c["se"].get<double>(), 0.0) << c;
    EXPECT_LT(c["se"].get<double>(), c["value"].get<double>()) << c;
  }
  const CliRun model = Run({"model", "prop", "--prop", prop, "--u-m", "2", "--v-s", "0"});
  EXPECT_EQ(model.exit_code, 1) << model.err;
  ExpectOneLine(model, {"did not identify (converged: false)"});
}

// `sysid ctcq --out` carries C_T_se, C_Q_se; `sysid wing` reads them and
// says which covariance it reports; every sysid JSON records the range of
// its data.
TEST_F(CliIdentificationTest, CtcqStandardErrorsShapeTheWingCovariance) {
  const std::string coeffs = dir_.File("C.csv");
  const CliRun ctcq = Run({"sysid", "ctcq", "--points", kData + "/wing/points.csv", "--out",
                           coeffs, "--json", dir_.File("ctcq.json")});
  ASSERT_EQ(ctcq.exit_code, 0) << ctcq.err;
  const CsvTable table = *CsvTable::ReadFile(coeffs);
  EXPECT_TRUE(table.HasColumn("C_T_se") && table.HasColumn("C_Q_se"));
  const json c = ReadJson(dir_.File("ctcq.json"));
  EXPECT_EQ(c["converged"], true);
  EXPECT_DOUBLE_EQ(c["data_range"]["omega"]["max"].get<double>(), 43.98230);
  const CliRun wing = Run({"sysid", "wing", "--coeffs", coeffs, "--geometry",
                           kData + "/wing/geometry.csv", "--json", dir_.File("w.json")});
  ASSERT_EQ(wing.exit_code, 0) << wing.err;
  const json w = ReadJson(dir_.File("w.json"));
  EXPECT_EQ(w["converged"], true);
  EXPECT_TRUE(w["reason"].is_null());
  EXPECT_NE(w["covariance_method"].get<std::string>().find("shaped across configurations by their C_T_se"),
            std::string::npos);
  EXPECT_EQ(w["covariance"].size(), 4u);
  EXPECT_EQ(w["covariance_order"], json({"C_L0", "C_L1", "C_D0", "C_D1"}));
  EXPECT_NE(wing.out.find("covariance: sandwich"), std::string::npos);
  EXPECT_EQ(w["identifiability"]["rank"], 4);
  EXPECT_DOUBLE_EQ(w["data_range"]["beta_deg"]["min"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(w["data_range"]["beta_deg"]["max"].get<double>(), 50.0);
  EXPECT_LT(w["data_range"]["alpha_deg"]["max"].get<double>(), 50.0);
  for (const char* name : {"C_L0", "C_L1", "C_D0", "C_D1"}) {
    EXPECT_GT(w[std::string(name) + "_se"].get<double>(), 0.0) << name;
  }
  // Only one of the two columns is an error, not a silent fallback.
  const std::string half = dir_.Write("half.csv", "config,wing,beta_deg,C_T,C_T_se,C_Q\n"
                                                  "a,w1,10,4e-5,1e-7,1.8e-6\nb,w1,30,1.3e-4,1e-7,8.7e-6\n"
                                                  "c,w1,50,1.5e-4,1e-7,1.8e-5\n");
  const CliRun bad = Run({"sysid", "wing", "--coeffs", half, "--geometry",
                          kData + "/wing/geometry.csv"});
  EXPECT_EQ(bad.exit_code, 1);
  ExpectOneLine(bad, {"half.csv: missing column 'C_Q_se'"});
}

// model prop against the data sysid prop saw (u_m 0.5–3 V, v_s 0–11 m/s):
// inside, silent; outside, a warning; beyond the 25 % margin, refused
// unless --extrapolate.
TEST_F(CliIdentificationTest, ModelPropWarnsOutsideItsDataAndRefusesFarOutside) {
  const std::string motor = dir_.File("motor.json"), prop = dir_.File("prop.json");
  ASSERT_EQ(Run({"sysid", "motor", "--input", kData + "/motor/motor.csv", "--json", motor}).exit_code, 0);
  ASSERT_EQ(Run({"sysid", "prop", "--input", kData + "/propeller/points.csv", "--motor", motor,
                 "--radius", "0.02", "--json", prop}).exit_code, 0);
  const json p = ReadJson(prop);
  EXPECT_DOUBLE_EQ(p["data_range"]["u_m"]["min"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(p["data_range"]["u_m"]["max"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(p["data_range"]["v_s"]["max"].get<double>(), 11.0);
  EXPECT_GT(p["data_range"]["omega"]["max"].get<double>(), 1500.0);

  const CliRun inside = Run({"model", "prop", "--prop", prop, "--u-m", "2.5", "--v-s", "5",
                             "--json", dir_.File("in.json")});
  EXPECT_EQ(inside.exit_code, 0) << inside.err;
  EXPECT_EQ(inside.err, "");
  EXPECT_EQ(ReadJson(dir_.File("in.json"))["extrapolation"]["extrapolating"], false);

  const CliRun outside = Run({"model", "prop", "--prop", prop, "--u-m", "3.3", "--v-s", "5",
                              "--json", dir_.File("out.json")});
  EXPECT_EQ(outside.exit_code, 0) << outside.err;
  EXPECT_NE(outside.err.find("samara: warning: u_m = 3.3 V is outside the data"), std::string::npos)
      << outside.err;
  EXPECT_EQ(ReadJson(dir_.File("out.json"))["extrapolation"]["extrapolating"], true);

  const CliRun far = Run({"model", "prop", "--prop", prop, "--u-m", "4.5", "--v-s", "5",
                          "--json", dir_.File("far.json")});
  EXPECT_EQ(far.exit_code, 1);
  ExpectOneLine(far, {"u_m = 4.5 V is outside the data", "beyond the 25 % margin",
                      "pass --extrapolate"});
  EXPECT_EQ(far.out, "");
  EXPECT_FALSE(std::filesystem::exists(dir_.File("far.json")));
  const CliRun forced = Run({"model", "prop", "--prop", prop, "--u-m", "4.5", "--v-s", "5",
                             "--extrapolate", "--json", dir_.File("forced.json")});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.err.find("(--extrapolate)"), std::string::npos);
  const json f = ReadJson(dir_.File("forced.json"));
  EXPECT_GT(f["thrust"].get<double>(), p["data_range"]["thrust"]["max"].get<double>());
}

// model wing from a sysid wing JSON: its coefficients, its pitch/α range.
TEST_F(CliIdentificationTest, ModelWingUsesTheFitAndItsRange) {
  const std::string wing_json = dir_.File("wing.json"), geometry = kData + "/wing/geometry.csv";
  ASSERT_EQ(Run({"sysid", "wing", "--coeffs", kData + "/wing/coeffs.csv", "--geometry", geometry,
                 "--json", wing_json}).exit_code, 0);
  const json fit = ReadJson(wing_json);
  const CliRun inside = Run({"model", "wing", "--geometry", geometry, "--wing", "w3", "--beta-deg",
                             "30", "--lift-drag", wing_json, "--json", dir_.File("in.json")});
  EXPECT_EQ(inside.exit_code, 0) << inside.err;
  EXPECT_EQ(inside.err, "");
  const json in = ReadJson(dir_.File("in.json"));
  EXPECT_EQ(in["C_L1"], fit["C_L1"]);
  // The same prediction from the flags.
  const CliRun flags = Run({"model", "wing", "--geometry", geometry, "--wing", "w3", "--beta-deg",
                            "30", "--cl0", FormatCsvDouble(fit["C_L0"].get<double>()), "--cl1",
                            FormatCsvDouble(fit["C_L1"].get<double>()), "--cd0",
                            FormatCsvDouble(fit["C_D0"].get<double>()), "--cd1",
                            FormatCsvDouble(fit["C_D1"].get<double>()), "--json", dir_.File("f.json")});
  EXPECT_EQ(flags.exit_code, 0) << flags.err;
  EXPECT_DOUBLE_EQ(ReadJson(dir_.File("f.json"))["C_T"].get<double>(), in["C_T"].get<double>());

  const CliRun outside = Run({"model", "wing", "--geometry", geometry, "--wing", "w3", "--beta-deg",
                              "58", "--lift-drag", wing_json, "--json", dir_.File("out.json")});
  EXPECT_EQ(outside.exit_code, 0) << outside.err;
  EXPECT_NE(outside.err.find("warning: beta_deg = 58 deg is outside the data"), std::string::npos)
      << outside.err;
  const json o = ReadJson(dir_.File("out.json"));
  EXPECT_EQ(o["extrapolation"]["extrapolating"], true);
  EXPECT_EQ(o["extrapolation"]["checked"][0]["quantity"], "beta_deg");
  EXPECT_EQ(o["extrapolation"]["checked"][0]["status"], "outside");
  EXPECT_EQ(in["extrapolation"]["extrapolating"], false);
  const CliRun far = Run({"model", "wing", "--geometry", geometry, "--wing", "w3", "--beta-deg",
                          "75", "--lift-drag", wing_json});
  EXPECT_EQ(far.exit_code, 1);
  ExpectOneLine(far, {"beta_deg = 75 deg is outside the data", "pass --extrapolate"});
  EXPECT_EQ(Run({"model", "wing", "--geometry", geometry, "--wing", "w3", "--beta-deg", "75",
                 "--lift-drag", wing_json, "--extrapolate"}).exit_code, 0);
  // Both sources of coefficients, or neither: a usage error.
  const CliRun both = Run({"model", "wing", "--geometry", geometry, "--wing", "w3", "--beta-deg",
                           "30", "--lift-drag", wing_json, "--cl0", "0.1"});
  EXPECT_EQ(both.exit_code, 2);
  ExpectOneLine(both, {"give one of them"});
  const CliRun neither = Run({"model", "wing", "--geometry", geometry, "--wing", "w3",
                              "--beta-deg", "30", "--cl0", "0.1"});
  EXPECT_EQ(neither.exit_code, 2);
  ExpectOneLine(neither, {"--lift-drag wing.json", "--cl0, --cl1, --cd0, --cd1"});
}

// A fit that did not identify is not a model.
TEST_F(CliIdentificationTest, ModelRefusesAFitThatDidNotIdentify) {
  const std::string wing_json = dir_.File("wing.json");
  ASSERT_EQ(Run({"sysid", "wing", "--coeffs", kData + "/wing/coeffs.csv", "--geometry",
                 ScaledGeometry(0.1), "--json", wing_json}).exit_code,
            kExitNotIdentified);
  const CliRun run = Run({"model", "wing", "--geometry", kData + "/wing/geometry.csv", "--wing",
                          "w3", "--beta-deg", "30", "--lift-drag", wing_json});
  EXPECT_EQ(run.exit_code, 1);
  ExpectOneLine(run, {"did not identify (converged: false)"});
}

}  // namespace
}  // namespace samara::testing
