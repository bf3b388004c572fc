#include "lib/replay/log_reduction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "lib/common/csv_reader.h"
#include "lib/replay/reduction_report.h"
#include "lib/replay/rig_settings.h"
#include "test/lib/logio/test_util.h"
#include "test/lib/reduction/synthetic_run.h"
#include "test/lib/replay/log_writer.h"

namespace samara::replay {
namespace {

namespace fs = std::filesystem;
using reduction::kTx;
using reduction::kTz;
using reduction::testing::kNaN;
using reduction::testing::MakeRun;
using reduction::testing::Spec;
using reduction::testing::Step;
using reduction::testing::Truth;
using testing::EventsOf;
using testing::WriteLog;

constexpr double kRm = 0.247, kKd = 1.0e-5;
double PropThrust(double u, double v_s) { return 0.04 * u - 0.003 * v_s; }

// sim_prop.toml's schedule in small: tare spins, static, free stream.
Spec PropSpec() {
  Spec s;
  s.kind = "prop";
  s.config = "prop_pair";
  s.wing = "prop20";
  s.beta_deg = kNaN;
  s.steps = {{10, kNaN}, {20, kNaN}, {30, kNaN}, {40, kNaN},
             {0, 1.0},   {0, 2.0},   {20, 1.94}, {40, 1.94}};
  s.with_power = s.with_tach = true;
  s.measure_s = 4.0;
  s.torque_noise_Nm = 1e-4;
  s.power_noise = 0.005;
  s.tach_noise = 25;
  s.bias0 = {0, 0, 0, 0, 0, 0.002};
  s.bias_drift_per_s = {0, 0, 0, 0, 0, 1e-5};
  s.truth = [](const Step& st) {
    Truth t;
    const double omega = st.rate_rad_per_s;
    const bool powered = std::isfinite(st.voltage_V);
    t.wrench[kTz] =
        2 * kRm * (powered ? PropThrust(st.voltage_V, omega * kRm) : 0.0) - kKd * omega * omega;
    t.voltage_V = powered ? st.voltage_V : 0.0;
    t.current_A = powered ? 1.2 * st.voltage_V : 0.0;
    t.rotor_rad_per_s = powered ? 900 * st.voltage_V : 0.0;
    return t;
  };
  return s;
}

class LogReductionTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = logio::testing::MakeTempDir("logreduction"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  RecordedLog Write(reduction::RunSeries s, const std::string& rig_toml,
                    const char* name = "run.lcm") {
    auto session = testing::Session(42, "rig", rig_toml);
    for (auto& m : s.markers) m.session_id = 42;
    WriteLog((dir_ / name).string(), EventsOf(s, {&session}));
    auto log = ReadRecordedLog((dir_ / name).string());
    EXPECT_TRUE(log.ok()) << log.status().ToString();
    return log.ok() ? *log : RecordedLog{};
  }
  fs::path dir_;
};

TEST_F(LogReductionTest, PropRunTakesKdFromItsOwnTareSpins) {
  auto made = MakeRun(PropSpec());
  RecordedLog log = Write(made.series, testing::SimRig("sim_prop", "prop"));
  auto red = ReduceRecordedLog(log);
  ASSERT_TRUE(red.ok()) << red.status().ToString();
  EXPECT_EQ(red->kind, "prop");
  ASSERT_TRUE(red->k_d);
  EXPECT_EQ(red->k_d->n, 4);
  EXPECT_NEAR(red->k_d->k_d_N_m_s2, kKd, 3 * red->k_d->k_d_se + 1e-8);
  EXPECT_LT(red->k_d->k_d_se, 0.05 * kKd);
  ASSERT_EQ(red->runs.size(), 1u);
  const RunReduction& rr = red->runs[0];
  EXPECT_EQ(rr.propeller_arm_m.value_or(0.0), kRm);  // from [sim.propeller]
  ASSERT_EQ(rr.tare.points.size(), 4u);
  ASSERT_EQ(rr.prop.points.size(), 4u);
  for (const auto& p : rr.prop.points) {
    const auto& m = rr.windows.windows[p.window].marker;
    EXPECT_NEAR(p.thrust_N.mean, PropThrust(m.setpoint_voltage_V, m.setpoint_rate_rad_per_s * kRm),
                2e-4);
  }
  EXPECT_EQ(red->complete, 8);
  EXPECT_EQ(red->PointCount("prop"), 4u);
  EXPECT_EQ(red->PointCount("tare"), 4u);

  // The points files: the columns sysid prop and sysid tare read first.
  CsvWriter prop = PointsCsv(log, *red, "prop");
  CsvWriter tare = PointsCsv(log, *red, "tare");
  EXPECT_EQ(prop.text().find("nan"), std::string::npos) << prop.text();
  auto pt = CsvTable::Parse(prop.text(), "prop.csv");
  ASSERT_TRUE(pt.ok()) << pt.status().ToString();
  for (const char* c :
       {"u_m", "v_s", "thrust", "omega", "complete", "n_planned", "lost", "outlier"}) {
    EXPECT_TRUE(pt->ColumnIndex(c).has_value()) << c;
  }
  auto tt = CsvTable::Parse(tare.text(), "tare.csv");
  ASSERT_TRUE(tt.ok());
  EXPECT_EQ(tt->num_rows(), 4u);
  EXPECT_TRUE(tt->RequireColumn("omega", ColumnCheck::kFinite).ok());
  EXPECT_TRUE(tt->RequireColumn("torque", ColumnCheck::kFinite).ok());

  nlohmann::json j = ReductionJson(log, *red);
  EXPECT_EQ(j["kind"], "prop");
  EXPECT_EQ(j["windows"]["complete"], 8);
  EXPECT_EQ(j["points"].size(), 4u);
  EXPECT_TRUE(j["points"][0]["complete"].get<bool>());
  EXPECT_NEAR(j["k_d"]["value"].get<double>(), kKd, 1e-6);
}

TEST_F(LogReductionTest, PropRunWithoutTareNeedsKd) {
  Spec spec = PropSpec();
  spec.steps = {{0, 1.0}, {20, 1.94}};
  auto made = MakeRun(spec);
  RecordedLog log = Write(made.series, testing::SimRig("sim_prop", "prop"));
  auto red = ReduceRecordedLog(log);
  ASSERT_FALSE(red.ok());
  EXPECT_NE(red.status().message().find("--k-d"), std::string::npos) << red.status().message();
  ReduceOptions o;
  o.k_d_N_m_s2 = kKd;
  auto given = ReduceRecordedLog(log, o);
  ASSERT_TRUE(given.ok()) << given.status().ToString();
  EXPECT_EQ(given->k_d->source, "--k-d");
  EXPECT_NEAR(given->runs[0].prop.points[1].thrust_N.mean, PropThrust(1.94, 20 * kRm), 2e-4);
}

TEST_F(LogReductionTest, WingRunWithoutGeometryNeedsTheArm) {
  Spec spec;
  spec.steps = {{10}};
  spec.truth = [](const Step& s) {
    Truth t;
    t.wrench[kTx] = 1e-4 * s.rate_rad_per_s * s.rate_rad_per_s * 0.3;
    return t;
  };
  auto made = MakeRun(spec);
  RecordedLog log = Write(made.series, "[rig]\nname = \"real\"\n");
  auto red = ReduceRecordedLog(log);
  ASSERT_FALSE(red.ok());
  EXPECT_NE(red.status().message().find("--arm"), std::string::npos);
  ReduceOptions o;
  o.arm_m = 0.3;
  o.thrust_axis = kTx;
  auto ok = ReduceRecordedLog(log, o);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_NEAR(ok->runs[0].wing.points[0].thrust_N.mean, 1e-4 * 100, 1e-9);
}

TEST_F(LogReductionTest, KindFromTheMarkersOrTheOptions) {
  Spec spec;
  spec.kind = "";  // markers that predate `kind`
  spec.steps = {{10}, {20}};
  auto made = MakeRun(spec);
  RecordedLog log = Write(made.series, testing::SimRig("sim_wing"));
  auto red = ReduceRecordedLog(log);
  ASSERT_TRUE(red.ok());
  EXPECT_EQ(red->kind, "wing");
  EXPECT_EQ(red->runs[0].kind_source, "markers predate kind: wing");
  ReduceOptions o;
  o.kind = "tare";
  auto tare = ReduceRecordedLog(log, o);
  ASSERT_TRUE(tare.ok());
  EXPECT_EQ(tare->kind, "tare");
  EXPECT_EQ(tare->runs[0].tare.points.size(), 2u);
  o.kind = "spin";
  EXPECT_EQ(ReduceRecordedLog(log, o).status().code(), StatusCode::kInvalidArgument);
}

TEST_F(LogReductionTest, RunsOfTwoKindsNeedOneChosen) {
  Spec wing;
  wing.steps = {{10}};
  wing.session_id = 1;
  Spec motor;
  motor.kind = "motor";
  motor.steps = {{0, 1.0}};
  motor.with_power = motor.with_tach = true;
  motor.session_id = 2;
  motor.truth = [](const Step& s) { return Truth{{}, s.voltage_V, 0.4, 1200}; };
  auto a = MakeRun(wing), b = MakeRun(motor);
  auto sa = testing::Session(1, "a", testing::SimRig("a"));
  auto sb = testing::Session(2, "b", testing::SimRig("b"));
  auto events = EventsOf(a.series, {&sa});
  auto more = EventsOf(b.series, {&sb});
  events.insert(events.end(), more.begin(), more.end());
  WriteLog((dir_ / "mixed.lcm").string(), events);
  auto log = ReadRecordedLog((dir_ / "mixed.lcm").string());
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  ASSERT_EQ(log->runs.size(), 2u);
  auto red = ReduceRecordedLog(*log);
  ASSERT_FALSE(red.ok());
  EXPECT_NE(red.status().message().find("motor and wing"), std::string::npos)
      << red.status().message();
  EXPECT_NE(red.status().message().find("--kind"), std::string::npos);
}

// Issue 13 §4: Ctrl-C mid-step.
TEST_F(LogReductionTest, ACutRunSaysWhatItFound) {
  Spec spec;
  spec.steps = {{10}, {20}, {30}, {40}};
  spec.cut_at_s = 2.555;  // 0.555 s into step 0's window
  auto made = MakeRun(spec);
  RecordedLog log = Write(made.series, testing::SimRig("sim_wing"));
  auto red = ReduceRecordedLog(log);
  ASSERT_TRUE(red.ok()) << red.status().ToString();
  EXPECT_EQ(red->complete, 0);
  EXPECT_EQ(red->incomplete, 1);
  const std::string m = DescribeNoData(log, *red);
  EXPECT_NE(m.find("no complete measurement window"), std::string::npos) << m;
  EXPECT_NE(m.find("step 0: 111 of 400 planned load-cell samples (cut by the end of the log)"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("steps 1–3 of 4 not in the log"), std::string::npos) << m;
  EXPECT_NE(m.find("no DONE marker"), std::string::npos) << m;
  std::string warnings;
  for (const auto& w : Warnings(log, *red)) warnings += w + "\n";
  EXPECT_NE(warnings.find("incomplete window: 111 load-cell samples of 400 planned"),
            std::string::npos)
      << warnings;
}

TEST_F(LogReductionTest, NoMarkersIsNoDataWithTheCounts) {
  Spec spec;
  spec.steps = {{10}};
  auto made = MakeRun(spec);
  made.series.markers.clear();
  WriteLog((dir_ / "nomarkers.lcm").string(), EventsOf(made.series));
  auto log = ReadRecordedLog((dir_ / "nomarkers.lcm").string());
  ASSERT_TRUE(log.ok());
  auto red = ReduceRecordedLog(*log);
  ASSERT_TRUE(red.ok());
  EXPECT_EQ(red->complete, 0);
  const std::string m = DescribeNoData(*log, *red);
  EXPECT_NE(m.find("no run markers"), std::string::npos) << m;
  EXPECT_NE(m.find("1000 load-cell"), std::string::npos) << m;
}

TEST(RigSettingsTest, SimulatedBenchDefaultsAndRates) {
  auto s = ParseRigSettings(
      "[rig]\nname = \"b\"\n[devices.load_cell]\nkind = \"force_torque\"\nuri = \"sim://\"\n"
      "[devices.tach]\nkind = \"tachometer\"\nuri = \"sim://\"\nrate_Hz = 4\n"
      "[devices.turntable]\nkind = \"turntable\"\nuri = \"odrive:///dev/ttyACM0\"\n"
      "[sim]\npayload = \"prop\"\n[experiment]\nsupply_channel = 2\n",
      "b.toml");
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->name, "b");
  ASSERT_TRUE(s->geometry);
  EXPECT_EQ(s->geometry->thrust_axis, reduction::kTx);  // the simulator's default
  EXPECT_EQ(s->geometry->arm_m, 0.150);
  EXPECT_EQ(s->rates.wrench_Hz, 1000.0);
  EXPECT_EQ(s->rates.tach_Hz, 4.0);
  EXPECT_EQ(s->rates.rate_Hz, 50.0);
  EXPECT_TRUE(std::isnan(s->rates.power_Hz));
  EXPECT_EQ(s->propeller_arm_m.value_or(0), 0.247);
  EXPECT_EQ(s->supply_channel, 2);
  EXPECT_EQ(s->experiment_kind, "prop");
}

TEST(RigSettingsTest, RealRigGeometryTableAndErrorsNameThePlace) {
  auto s = ParseRigSettings(
      "[load_cell_geometry]\narm_m = 0.2\nthrust_axis = \"Ty\"\nthrust_sign = -1\n"
      "[devices.load_cell]\nkind = \"force_torque\"\nuri = \"netft://192.0.2.10\"\n",
      "lab.toml");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->geometry->arm_m, 0.2);
  EXPECT_EQ(s->geometry->thrust_axis, reduction::kTy);
  EXPECT_EQ(s->geometry->thrust_sign, -1.0);
  EXPECT_TRUE(std::isnan(s->rates.wrench_Hz));  // a Net F/T streams at its own rate
  EXPECT_FALSE(s->propeller_arm_m);
  auto bad = ParseRigSettings("[load_cell_geometry]\narm_m = \"far\"\n", "lab.toml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("lab.toml:2:9"), std::string::npos)
      << bad.status().message();
  auto broken = ParseRigSettings("[rig\nname=1", "x.toml");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("x.toml:1:"), std::string::npos)
      << broken.status().message();
  auto axis = ParseRigSettings("[sim.load_cell]\nthrust_axis = \"Tq\"\n", "s.toml");
  EXPECT_NE(axis.status().message().find("thrust_axis"), std::string::npos);
}

}  // namespace
}  // namespace samara::replay
