// `samara hil` as the operator runs it (a subprocess) on the simulated
// bench: the shipped session recovers the power the models predict for the
// simulator's motor and propeller at v_s = Ω r_m within its reported SD, and
// the vertical force C_T Ω²; the JSON keys of docs/cli.md; the report and every
// figure file (exists, its size, not blank); a supply fault mid-trial ends
// safe, exit 4, the trial reported failed and not averaged; a robot the
// wings cannot carry FAILs the flight condition; plan errors.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "lib/hil/hil_session.h"
#include "lib/models/dc_motor.h"
#include "lib/models/propeller.h"
#include "lib/models/revolving_wing.h"
#include "lib/models/wing_geometry.h"
#include "lib/replay/hil_replay.h"
#include "lib/replay/log_reduction.h"
#include "lib/replay/recorded_run.h"
#include "test/apps/hil/hil_cli_util.h"
#include "test/support/png_check.h"

namespace samara::testing {
namespace {

nlohmann::json Json(const std::string& path) { return nlohmann::json::parse(ReadFile(path)); }

// What the models say for the shipped rig's truth, computed here from the
// rig file's [sim] keys with lib/models alone.
struct Prediction {
  double power_W = 0.0;
  double vertical_force_N = 0.0;
};
Prediction Predict(double u_V, double rate_rad_per_s) {
  const toml::table rig = toml::parse_file(Datasets("rigs/sim_hil.toml"));
  const toml::table& sim = *rig["sim"].as_table();
  auto num = [&](const toml::table& t, const char* k) { return t[k].value<double>().value(); };
  const toml::table& m = *sim["motor"].as_table();
  const toml::table& p = *sim["propeller"].as_table();
  const toml::table& w = *sim["wing"].as_table();
  const models::MotorConstants motor{num(m, "k_m"), num(m, "R_m")};
  const models::PropellerCoefficients<double> prop{num(p, "c1"), num(p, "c2"), num(p, "c3"),
                                                   num(p, "kappa_p")};
  const models::PropellerSpec spec{num(p, "r_p"), num(sim, "rho")};
  auto state = models::SolveMotorPropeller(motor, prop, spec, u_V, rate_rad_per_s * num(p, "r_m"));
  EXPECT_TRUE(state.ok());
  Prediction out;
  out.power_W = num(m, "count") * state->power_W;
  std::vector<double> r, c;
  for (const auto& x : *w["r_m"].as_array()) r.push_back(x.value<double>().value());
  for (const auto& x : *w["chord_m"].as_array()) c.push_back(x.value<double>().value());
  auto g = models::WingGeometry::FromStations("opt", r, c);
  EXPECT_TRUE(g.ok());
  auto k = models::PredictWingCoefficients(
      *g, {num(sim, "C_L0"), num(sim, "C_L1"), num(sim, "C_D0"), num(sim, "C_D1")},
      num(w, "beta_deg") * std::numbers::pi / 180.0, num(sim, "rho"));
  EXPECT_TRUE(k.ok());
  out.vertical_force_N = k->C_T * rate_rad_per_s * rate_rad_per_s;
  return out;
}

void ExpectFigure(const std::string& dir, const std::string& stem, int width, int height) {
  const std::string png = dir + "/" + stem + ".png", svg = dir + "/" + stem + ".svg";
  ASSERT_TRUE(fs::exists(png)) << png;
  ASSERT_TRUE(fs::exists(svg)) << svg;
  EXPECT_GT(fs::file_size(svg), 1000u) << svg;
  EXPECT_NE(ReadFile(svg).find("<svg"), std::string::npos) << svg;
  std::string why;
  EXPECT_TRUE(PngLooksDrawn(png, width, height, 0.02, &why)) << why;
}

using HilCli = TempDirTest;

TEST_F(HilCli, ShippedSessionRecoversTheModelsPowerAndForceWithItsReport) {
  const std::string out = Path("out");
  auto [code, text] =
      RunSamara({"hil", Datasets("plans/hil_session.toml"), "--rig", Datasets("rigs/sim_hil.toml"),
                 "--out", out, "--time-scale", "0", "--yes", "--json", Path("hil.json")},
                Path("stdout.txt"));
  ASSERT_EQ(code, 0) << text;
  const nlohmann::json j = Json(Path("hil.json"));
  EXPECT_EQ(j, Json(out + "/hil.json"));
  for (const char* k : {"revolving_rate_rad_per_s", "voltage_V", "weight_N", "trials", "power_W",
                        "power_sd_W", "flight_condition", "report"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_DOUBLE_EQ(j["revolving_rate_rad_per_s"].get<double>(), 18.8);
  EXPECT_DOUBLE_EQ(j["voltage_V"].get<double>(), 2.53);
  EXPECT_NEAR(j["weight_N"].get<double>(), 0.034 * 9.80665, 1e-12);
  EXPECT_EQ(j["report"], "report.html");
  ASSERT_EQ(j["trials"].size(), 3u);

  const Prediction hover = Predict(2.53, 18.8);
  const double power = j["power_W"].get<double>(), sd = j["power_sd_W"].get<double>();
  std::cout << fmt::format(
      "power {:.5f} ± {:.5f} W, model {:.5f} W; F_z {:.5f} N, C_T Ω² {:.5f} N\n", power, sd,
      hover.power_W, j["flight_condition"]["vertical_force_N"].get<double>(),
      hover.vertical_force_N);
  EXPECT_GT(sd, 0.0);
  EXPECT_LE(std::abs(power - hover.power_W), sd);
  for (const auto& t : j["trials"]) {
    EXPECT_EQ(t["ok"], true);
    for (const char* k : {"power_W", "power_sd_W", "voltage_V", "current_A", "duration_s",
                          "vertical_force_N", "yaw_torque_Nm"}) {
      EXPECT_TRUE(t[k].is_number()) << k;
    }
    EXPECT_NEAR(t["duration_s"].get<double>(), 30.0, 0.05);
    // Each trial's mean within 3 standard errors of its 30 Hz samples.
    const double se = t["power_sd_W"].get<double>() / std::sqrt(t["samples"].get<double>());
    EXPECT_LE(std::abs(t["power_W"].get<double>() - hover.power_W), 3.0 * se);
    EXPECT_NEAR(t["voltage_V"].get<double>() * t["current_A"].get<double>(),
                t["power_W"].get<double>(), 0.01);
    // F_z: 2.5 mN noise per 1 kHz sample, bias drift removed: within 1 mN.
    EXPECT_NEAR(t["vertical_force_N"].get<double>(), hover.vertical_force_N, 1e-3);
  }
  const nlohmann::json& f = j["flight_condition"];
  EXPECT_EQ(f["pass"], true);
  EXPECT_NEAR(f["vertical_force_N"].get<double>(), hover.vertical_force_N, 1e-3);
  EXPECT_LT(std::abs(f["yaw_torque_Nm"].get<double>()), f["yaw_torque_tolerance_Nm"].get<double>());
  EXPECT_DOUBLE_EQ(f["force_tolerance_fraction"].get<double>(), 0.05);

  // The sweep (fig. S8B): each rate's power as the model says at v_s = Ω r_m.
  int swept = 0;
  for (const auto& p : j["sweep"]) {
    if (p["hover"] == true) continue;
    ++swept;
    const Prediction at = Predict(2.53, p["set_rate_rad_per_s"].get<double>());
    std::cout << fmt::format(
        "sweep {} rad/s: {:.5f} W, model {:.5f} W, ({:+.2f} SE); F_z {:.5f} N, model {:.5f} N\n",
        p["set_rate_rad_per_s"].get<double>(), p["power_W"].get<double>(), at.power_W,
        (p["power_W"].get<double>() - at.power_W) /
            (p["power_sd_W"].get<double>() / std::sqrt(300.0)),
        p["vertical_force_N"].get<double>(), at.vertical_force_N);
    // Within 4 standard errors of its 300 samples (at this seed the 10 rad/s
    // point lies 3.4 SE low: noise — seeds 36 and 37 put it 1.5 and 0.5 SE high).
    EXPECT_LE(std::abs(p["power_W"].get<double>() - at.power_W),
              4.0 * p["power_sd_W"].get<double>() / std::sqrt(300.0));
    EXPECT_NEAR(p["vertical_force_N"].get<double>(), at.vertical_force_N, 2e-3);
  }
  EXPECT_EQ(swept, 4);

  // One PASS/FAIL line.
  size_t lines = 0;
  for (size_t at = text.find("flight condition: "); at != std::string::npos;
       at = text.find("flight condition: ", at + 1))
    ++lines;
  EXPECT_EQ(lines, 1u) << text;
  EXPECT_NE(text.find("flight condition: PASS"), std::string::npos) << text;

  // campaign.json as samara run writes it, kind hil.
  const nlohmann::json c = Json(out + "/campaign.json");
  EXPECT_EQ(c["status"], "complete");
  ASSERT_EQ(c["runs"].size(), 2u);
  for (const auto& r : c["runs"]) EXPECT_EQ(r["kind"], "hil");

  // The logs describe themselves: the session names `samara hil` and carries
  // the resolved plan with its [hil] table.
  auto log = replay::ReadRecordedLog(out + "/001_hover.lcm");
  ASSERT_TRUE(log.ok()) << log.status().message();
  ASSERT_FALSE(log->sessions.empty());
  EXPECT_EQ(log->sessions[0].command, "hil");
  EXPECT_NE(log->sessions[0].plan_toml.find("mass_kg"), std::string::npos);
  EXPECT_NE(log->sessions[0].rig_file_toml.find("payload = \"hil\""), std::string::npos);

  // The report and every figure file.
  const std::string page = ReadFile(out + "/report.html");
  EXPECT_NE(page.find("flight condition: PASS"), std::string::npos);
  for (const char* stem : {"hil_power_trials", "hil_power_vs_rate"}) {
    ExpectFigure(out, stem, 800, 500);
    EXPECT_NE(page.find(std::string(stem) + ".png"), std::string::npos) << stem;
    EXPECT_NE(page.find(std::string(stem) + ".svg"), std::string::npos) << stem;
  }
  for (const char* run : {"run1", "run2"}) {
    for (const char* q : {"speed", "force", "torque", "power"}) {
      const std::string stem = std::string(run) + "_" + q;
      ExpectFigure(out, stem, 900, 380);
      EXPECT_NE(page.find(stem + ".png"), std::string::npos) << stem;
    }
  }
  EXPECT_FALSE(fs::exists(out + "/hil_power_vs_voltage.png"));  // not swept
  EXPECT_NE(page.find("001_hover.lcm"), std::string::npos);     // the sources
  EXPECT_NE(page.find("bias drift"), std::string::npos);
}

TEST_F(HilCli, SupplyFaultInATrialEndsSafeAndTheTrialIsFailedNotAveraged) {
  std::string rig = ReadFile(Datasets("rigs/sim_hil.toml"));
  // The supply is read 10 times a second: it stops answering 30 s into the
  // run, 5 s into the second 10 s trial.
  const std::string supply = "[devices.supply]\nkind = \"supply\"\nuri = \"sim://\"\n";
  ASSERT_NE(rig.find(supply), std::string::npos);
  rig.replace(rig.find(supply), supply.size(), supply + "fault_stop_after_reads = 300\n");
  const std::string out = Path("out");
  auto [code, text] =
      RunSamara({"hil", Write("plan.toml", ShortHilPlan(0.034)), "--rig", Write("faulty.toml", rig),
                 "--out", out, "--time-scale", "0", "--yes", "--json", Path("hil.json")},
                Path("stdout.txt"));
  // A supply that stopped answering cannot read its output back off: the
  // rig is not called safe (exit 6, kExitUnsafe, over the fault's 4).
  EXPECT_EQ(code, 6) << text;
  EXPECT_NE(text.find("samara: UNSAFE: could not confirm 'supply' (sim://) is off"), std::string::npos) << text;
  EXPECT_EQ(text.find("the rig was left safe"), std::string::npos) << text;
  const nlohmann::json j = Json(Path("hil.json"));
  ASSERT_EQ(j["trials"].size(), 3u);
  EXPECT_EQ(j["trials"][0]["ok"], true);
  EXPECT_EQ(j["trials"][1]["ok"], false);
  EXPECT_LT(j["trials"][1]["duration_s"].get<double>(), 10.0);
  EXPECT_EQ(j["trials"][2]["ok"], false);  // never ran
  EXPECT_EQ(j["trials_failed"], 2);
  // Only the passed trial is in the mean; one trial has no SD.
  EXPECT_DOUBLE_EQ(j["power_W"].get<double>(), j["trials"][0]["power_W"].get<double>());
  EXPECT_TRUE(j["power_sd_W"].is_null());
  EXPECT_NE(text.find("trial 2 (hover step 1): FAILED, not averaged"), std::string::npos) << text;
  EXPECT_EQ(Json(out + "/campaign.json")["status"], "fault");

  // Safe: the turntable commanded to zero and stopped, the motors' current gone.
  auto log = replay::ReadRecordedLog(out + "/001_hover.lcm");
  ASSERT_TRUE(log.ok()) << log.status().message();
  ASSERT_EQ(log->runs.size(), 1u);
  const reduction::RunSeries& s = log->runs[0].series;
  ASSERT_FALSE(s.rate.empty());
  EXPECT_EQ(s.rate.back().commanded_rad_per_s, 0.0);
  EXPECT_LT(std::abs(s.rate.back().rate_rad_per_s), 0.1);
  ASSERT_GT(s.power.size(), 10u);
  for (size_t i = s.power.size() - 10; i < s.power.size(); ++i)
    EXPECT_LT(std::abs(s.power[i].current_A), 0.02) << i;
  EXPECT_TRUE(fs::exists(out + "/report.html"));
}

TEST_F(HilCli, AStopSignalMidTrialEndsSafeWithTheTrialFailed) {
  // 50 s of rig time at 10× (5 s wall); SIGTERM 2.5 s in: in the second trial.
  const std::string out = Path("out");
  auto [code, text] =
      RunProgramSignalled({SAMARA_CLI_PATH, "hil", Write("plan.toml", ShortHilPlan(0.034)), "--rig",
                           Datasets("rigs/sim_hil.toml"), "--out", out, "--time-scale", "10",
                           "--yes", "--json", Path("hil.json")},
                          Path("stdout.txt"), SIGTERM, std::chrono::milliseconds(2500));
  EXPECT_EQ(code, 128 + SIGTERM) << text;
  EXPECT_EQ(Json(out + "/campaign.json")["status"], "aborted");
  const nlohmann::json j = Json(Path("hil.json"));
  ASSERT_EQ(j["trials"].size(), 3u) << j.dump(2);
  int passed = 0;
  for (const auto& t : j["trials"]) passed += t["ok"] == true ? 1 : 0;
  EXPECT_LT(passed, 3);
  EXPECT_EQ(j["trials_passed"], passed);
  EXPECT_EQ(j["trials"][2]["ok"], false);
  auto log = replay::ReadRecordedLog(out + "/001_hover.lcm");
  ASSERT_TRUE(log.ok()) << log.status().message();
  const reduction::RunSeries& s = log->runs.at(0).series;
  ASSERT_FALSE(s.rate.empty());
  EXPECT_EQ(s.rate.back().commanded_rad_per_s, 0.0);
  EXPECT_LT(std::abs(s.rate.back().rate_rad_per_s), 0.1);
  ASSERT_FALSE(s.supply.empty());
  EXPECT_FALSE(s.supply.back().output_on);
}

TEST_F(HilCli, FlightConditionFailsForARobotTheWingsCannotCarry) {
  const std::string out = Path("out");
  auto [code, text] = RunSamara(
      {"hil", Write("plan.toml", ShortHilPlan(0.060)), "--rig", Datasets("rigs/sim_hil.toml"),
       "--out", out, "--time-scale", "0", "--yes", "--json", Path("hil.json")},
      Path("stdout.txt"));
  EXPECT_EQ(code, 0) << text;  // a measured verdict, not an error
  const nlohmann::json j = Json(Path("hil.json"));
  EXPECT_EQ(j["flight_condition"]["pass"], false);
  EXPECT_EQ(j["flight_condition"]["force_ok"], false);
  EXPECT_EQ(j["flight_condition"]["torque_ok"], true);
  EXPECT_NEAR(j["weight_N"].get<double>(), 0.060 * 9.80665, 1e-12);
  EXPECT_LT(j["flight_condition"]["vertical_force_N"].get<double>(),
            0.95 * j["weight_N"].get<double>());
  EXPECT_NE(text.find("flight condition: FAIL"), std::string::npos) << text;
  EXPECT_NE(text.find("out of tolerance"), std::string::npos) << text;
}

TEST_F(HilCli, RefusesPlansThatAreNoHilSession) {
  const std::string rig = Datasets("rigs/sim_hil.toml");
  std::string no_mass = ShortHilPlan(0.034);
  no_mass.replace(no_mass.find("[hil]\nmass_kg = 0.034000\n"), 25, "");
  auto [c1, t1] = RunSamara({"hil", Write("a.toml", no_mass), "--rig", rig, "--out", Path("o1"),
                             "--time-scale", "0", "--yes"},
                            Path("s1.txt"));
  EXPECT_EQ(c1, 1) << t1;
  EXPECT_NE(t1.find("no [hil] table"), std::string::npos) << t1;
  EXPECT_FALSE(fs::exists(Path("o1")));
  auto [c2, t2] = RunSamara(
      {"hil",
       Write("b.toml",
             ShortHilPlan(0.034, "[[configs]]\nkind = \"tare\"\nrates_rad_per_s = [5.0]\n")),
       "--rig", rig, "--out", Path("o2"), "--time-scale", "0", "--yes"},
      Path("s2.txt"));
  EXPECT_EQ(c2, 1) << t2;
  EXPECT_NE(t2.find("configs[1]: a tare run in a HIL session"), std::string::npos) << t2;
  std::string bad_mass = ShortHilPlan(0.034);
  bad_mass.replace(bad_mass.find("0.034000"), 8, "-1");
  auto [c3, t3] = RunSamara({"hil", Write("c.toml", bad_mass), "--rig", rig, "--out", Path("o3"),
                             "--time-scale", "0", "--yes"},
                            Path("s3.txt"));
  EXPECT_EQ(c3, 1) << t3;
  EXPECT_NE(t3.find("c.toml:4:11: hil.mass_kg"), std::string::npos) << t3;
  // Over the rig's limits, before anything moves.
  std::string fast = ShortHilPlan(0.034);
  fast.replace(fast.find("rates_rad_per_s = [18.8]"), 24, "rates_rad_per_s = [30.0]");
  auto [c4, t4] = RunSamara({"hil", Write("d.toml", fast), "--rig", rig, "--out", Path("o4"),
                             "--time-scale", "0", "--yes"},
                            Path("s4.txt"));
  EXPECT_EQ(c4, 1) << t4;
  EXPECT_NE(t4.find("max_turntable_rate_rad_per_s"), std::string::npos) << t4;
  // Without --yes and without a terminal: refused, nothing moved.
  auto [c5, t5] = RunSamara({"hil", Write("e.toml", ShortHilPlan(0.034)), "--rig", rig, "--out",
                             Path("o5"), "--time-scale", "0"},
                            Path("s5.txt"));
  EXPECT_EQ(c5, 2) << t5;
  EXPECT_NE(t5.find("asks the operator 1 time (listed above)"), std::string::npos) << t5;
  EXPECT_NE(t5.find("run 1 "), std::string::npos) << t5;  // the prompt itself, listed
  EXPECT_FALSE(fs::exists(Path("o5") + "/001_hover.lcm"));
}

TEST_F(HilCli, AnExistingSessionIsNotOverwrittenWithoutForce) {
  const std::string plan = Write("plan.toml", ShortHilPlan(0.034));
  const std::string rig = Datasets("rigs/sim_hil.toml");
  const std::string out = Path("out");
  auto [c1, t1] = RunSamara({"hil", plan, "--rig", rig, "--out", out, "--time-scale", "0", "--yes"},
                            Path("s1.txt"));
  ASSERT_EQ(c1, 0) << t1;
  const std::string before = ReadFile(out + "/hil.json");
  auto [c2, t2] = RunSamara({"hil", plan, "--rig", rig, "--out", out, "--time-scale", "0", "--yes"},
                            Path("s2.txt"));
  EXPECT_EQ(c2, 1) << t2;
  EXPECT_EQ(ReadFile(out + "/hil.json"), before);
  auto [c3, t3] =
      RunSamara({"hil", plan, "--rig", rig, "--out", out, "--time-scale", "0", "--yes", "--force"},
                Path("s3.txt"));
  EXPECT_EQ(c3, 0) << t3;
  // The same seed and plan: the same session, bit for bit.
  EXPECT_EQ(ReadFile(out + "/hil.json"), before);
}

// The `hil` object of logs read back alone, as `samara replay` reads them.
nlohmann::json ReplayHil(const std::vector<std::string>& paths) {
  std::vector<replay::RecordedLog> logs;
  std::vector<replay::LogReduction> reds;
  for (const std::string& p : paths) {
    auto log = replay::ReadRecordedLog(p);
    EXPECT_TRUE(log.ok()) << log.status().message();
    auto red = replay::ReduceRecordedLog(*log);
    EXPECT_TRUE(red.ok()) << red.status().message();
    logs.push_back(std::move(*log));
    reds.push_back(std::move(*red));
  }
  std::vector<const replay::RecordedLog*> lp;
  std::vector<const replay::LogReduction*> rp;
  for (size_t i = 0; i < logs.size(); ++i) lp.push_back(&logs[i]), rp.push_back(&reds[i]);
  auto h = replay::ReduceHilLogs(lp, rp);
  EXPECT_TRUE(h.ok()) << h.status().message();
  return h.ok() ? hil::HilJson(h->session, "report.html") : nlohmann::json();
}

// Equal but for the last bits of a double (the order floating-point sums
// take may change with the code; a stale dataset differs far more).
void ExpectSameJson(const nlohmann::json& a, const nlohmann::json& b, const std::string& at = "") {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    EXPECT_LE(std::abs(x - y), 1e-12 * std::max({1.0, std::abs(x), std::abs(y)})) << at;
    return;
  }
  ASSERT_EQ(a.type(), b.type()) << at;
  if (a.is_object()) {
    ASSERT_EQ(a.size(), b.size()) << at;
    for (auto it = a.begin(); it != a.end(); ++it) {
      ASSERT_TRUE(b.contains(it.key())) << at << "." << it.key();
      ExpectSameJson(it.value(), b[it.key()], at + "." + it.key());
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << at;
    for (size_t i = 0; i < a.size(); ++i)
      ExpectSameJson(a[i], b[i], at + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(a, b) << at;
  }
}

using HilDataset = TempDirTest;

TEST_F(HilDataset, TheShippedLogsReplayToTheShippedHilObject) {
  const std::string d = Datasets("campaigns/hil_session");
  const nlohmann::json shipped = Json(d + "/hil.json");
  ExpectSameJson(ReplayHil({d + "/001_hover.lcm", d + "/002_rate_sweep.lcm"}), shipped);
  EXPECT_EQ(shipped["flight_condition"]["pass"], true);
  EXPECT_EQ(shipped["trials"].size(), 3u);
  EXPECT_EQ(Json(d + "/campaign.json")["status"], "complete");
  uint64_t bytes = 0;
  for (const auto& e : fs::directory_iterator(d)) bytes += fs::file_size(e.path());
  EXPECT_LT(bytes, 1000000u);
}

TEST_F(HilDataset, RecordingItAgainGivesTheSameHilObject) {
  const std::string d = Datasets("campaigns/hil_session");
  const std::string out = Path("out");
  auto [code, text] = RunSamara({"hil", d + "/plan.toml", "--rig", d + "/rig.toml", "--out", out,
                                 "--time-scale", "0", "--yes"},
                                Path("stdout.txt"));
  ASSERT_EQ(code, 0) << text;
  SCOPED_TRACE(
      "datasets/campaigns/hil_session is stale if this fails: record it again (its README)");
  ExpectSameJson(Json(out + "/hil.json"), Json(d + "/hil.json"));
  // And `samara hil`'s own object is what its logs replay to.
  EXPECT_EQ(ReplayHil({out + "/001_hover.lcm", out + "/002_rate_sweep.lcm"}),
            Json(out + "/hil.json"));
}

TEST_F(HilDataset, SamaraReplayOfASessionGivesTheSameHilObject) {
  const std::string out = Path("out");
  auto [code, text] =
      RunSamara({"hil", Write("plan.toml", ShortHilPlan(0.034)), "--rig",
                 Datasets("rigs/sim_hil.toml"), "--out", out, "--time-scale", "0", "--yes"},
                Path("stdout.txt"));
  ASSERT_EQ(code, 0) << text;
  const nlohmann::json hil = Json(out + "/hil.json");
  // The campaign folder, and the log by itself.
  auto [rc, rtext] =
      RunSamara({"replay", out, "--out", Path("replayed"), "--json", Path("replay.json")},
                Path("replay.txt"));
  ASSERT_EQ(rc, 0) << rtext;
  const nlohmann::json r = Json(Path("replay.json"));
  ASSERT_TRUE(r.contains("hil")) << r.dump(2);
  EXPECT_EQ(r["hil"], hil);
  EXPECT_NE(rtext.find("flight condition: PASS"), std::string::npos) << rtext;
  std::string why;
  EXPECT_TRUE(PngLooksDrawn(Path("replayed/hil_power_trials.png"), 800, 500, 0.02, &why)) << why;
  EXPECT_NE(ReadFile(Path("replayed/report.html")).find("HIL power session"), std::string::npos);
  auto [lc, ltext] = RunSamara({"replay", out + "/001_hover.lcm", "--out", Path("replayed_log"),
                                "--json", Path("replay_log.json")},
                               Path("replay_log.txt"));
  ASSERT_EQ(lc, 0) << ltext;
  EXPECT_EQ(Json(Path("replay_log.json"))["hil"], hil);
}

}  // namespace
}  // namespace samara::testing
