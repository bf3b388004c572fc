// `samara reduce` as a user runs it, on LCM event logs written here with
// the generated types (and one recorded by lcm-logger): a known thrust and
// torque per speed must come back, each kind in the columns its `sysid`
// command reads (checked by running that command on the output), cut and
// mixed logs flagged or refused, and bad logs get one clear message.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "lib/common/csv_reader.h"
#include "lib/logio/event_log.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/lib/logio/test_util.h"
#include "test/lib/reduction/synthetic_run.h"
#include "test/lib/replay/log_writer.h"
#include "test/support/synthetic_bench.h"

namespace samara {
namespace {

namespace fs = std::filesystem;
using reduction::kTx;
using reduction::kTz;
using reduction::testing::kNaN;
using reduction::testing::MakeRun;
using reduction::testing::Spec;
using reduction::testing::Step;
using reduction::testing::Truth;
using replay::testing::EventsOf;
using replay::testing::WriteLog;

constexpr int64_t kT0 = 1'700'000'000'000'000;  // µs, an arbitrary epoch time
constexpr double kCt = 3.0e-4, kCq = 2.0e-5, kArm = 0.150;
constexpr int kExitNoData = 5;

template <typename Msg>
void Write(logio::EventLogWriter* w, const char* channel, int64_t t, const Msg& m) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  ASSERT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  ASSERT_TRUE(w->Write(channel, t, buf.data(), buf.size()).ok());
}

// A marker as the drive of the project skeleton published it: no kind, no
// session, no plan (all zero).
samara::run_marker_t Marker(int64_t t, int step, int8_t phase, double rate) {
  samara::run_marker_t m{};
  m.utime = t;
  m.receive_utime = t;
  m.step = step;
  m.config = "w2_b30";
  m.wing = "w2";
  m.beta_deg = 30.0;
  m.setpoint_rate_rad_per_s = rate;
  m.setpoint_voltage_V = NAN;
  m.phase = phase;
  return m;
}

// A run like the sim bench's: rest 1 s, two speeds (settle 1 s, measure
// 2 s), rest 1 s; the cell reads T·arm on Ty (rig geometry in the log's rig
// file) and Q on Tz, noiseless; markers, F/T at 500 Hz and the turntable at
// 100 Hz interleaved in time as a logger would record them.
void WriteRun(const fs::path& path, bool with_rig, bool nan_sample) {
  auto w = logio::EventLogWriter::Create(path.string(), true);
  ASSERT_TRUE(w.ok());
  samara::log_info_t info{};
  info.utime = kT0;
  info.software_version = "test";
  if (with_rig) {
    info.rig_file_name = "rig.toml";
    info.rig_file_toml = "[sim.load_cell]\narm_m = 0.150\nthrust_axis = \"Ty\"\nthrust_sign = 1\n";
  }
  Write(w->get(), channels::kLogInfo, kT0, info);
  const double omega[2] = {8.0, 20.0};
  const int64_t s = 1'000'000;
  std::vector<std::pair<int64_t, samara::run_marker_t>> markers = {
      {0, Marker(0, -1, 0, 0)},           {1 * s, Marker(0, 0, 1, omega[0])},
      {2 * s, Marker(0, 0, 2, omega[0])}, {4 * s, Marker(0, 1, 1, omega[1])},
      {5 * s, Marker(0, 1, 2, omega[1])}, {7 * s, Marker(0, 2, 0, 0)},
      {8 * s, Marker(0, 2, 3, 0)}};
  size_t next_marker = 0;
  for (int64_t t = 0; t < 8 * s; t += 2000) {
    while (next_marker < markers.size() && markers[next_marker].first <= t) {
      auto m = markers[next_marker].second;
      m.utime = kT0 + markers[next_marker].first;
      Write(w->get(), channels::kRunMarker, m.utime, m);
      ++next_marker;
    }
    const double rate = t >= 1 * s && t < 4 * s   ? omega[0]
                        : t >= 4 * s && t < 7 * s ? omega[1]
                                                  : 0.0;
    samara::force_torque_t ft{};
    ft.utime = kT0 + t;
    ft.receive_utime = ft.utime + 300;
    ft.sequence = static_cast<int32_t>(t / 2000);
    ft.torque[1] = kCt * rate * rate * kArm;
    ft.torque[2] = kCq * rate * rate;
    if (nan_sample && t == 3 * s) ft.torque[2] = NAN;
    ft.num_gauges = 0;
    Write(w->get(), channels::kForceTorque, ft.receive_utime, ft);
    if (t % 10000 == 0) {
      samara::turntable_state_t tt{};
      tt.utime = kT0 + t;
      tt.receive_utime = tt.utime + 500;
      tt.rate_rad_per_s = rate;
      tt.commanded_rate_rad_per_s = rate;
      Write(w->get(), channels::kTurntableState, tt.receive_utime, tt);
    }
  }
  ASSERT_TRUE((*w)->Close().ok());
}

class ReduceCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = logio::testing::MakeTempDir("reducecli"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  int Samara(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {SAMARA_CLI_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    logio::testing::Child c(argv, (dir_ / "out.txt").string(), (dir_ / "err.txt").string());
    return c.Wait();
  }
  int Run(std::vector<std::string> args) {
    args.insert(args.begin(), "reduce");
    return Samara(args);
  }
  std::string Out() { return logio::testing::ReadText(dir_ / "out.txt"); }
  std::string Err() { return logio::testing::ReadText(dir_ / "err.txt"); }
  std::string P(const char* name) { return (dir_ / name).string(); }
  // Writes a synthetic run as `samara log` records a session of `samara drive`.
  void WriteSession(const char* name, reduction::RunSeries s, const std::string& rig_toml,
                    int64_t id = 0x51) {
    for (auto& m : s.markers) m.session_id = id;
    auto session = replay::testing::Session(id, "rig", rig_toml);
    WriteLog(P(name), EventsOf(s, {&session}));
  }
  fs::path dir_;
};

TEST_F(ReduceCliTest, RecoversThrustAndTorqueOfEachMeasuredSpeed) {
  WriteRun(dir_ / "run.lcm", /*with_rig=*/true, /*nan_sample=*/false);
  ASSERT_EQ(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "points.csv").string()}), 0)
      << Err();
  auto table = CsvTable::ReadFile((dir_ / "points.csv").string());
  ASSERT_TRUE(table.ok()) << table.status().ToString();
  ASSERT_EQ(table->num_rows(), 2u);
  SCOPED_TRACE(logio::testing::ReadText(dir_ / "points.csv"));
  auto omega = table->RequireColumn("omega", ColumnCheck::kFinite);
  auto thrust = table->RequireColumn("thrust", ColumnCheck::kFinite);
  auto torque = table->RequireColumn("torque", ColumnCheck::kFinite);
  auto n = table->RequireColumn("n_ft", ColumnCheck::kFinite);
  ASSERT_TRUE(omega.ok() && thrust.ok() && torque.ok() && n.ok());
  const double expected_omega[2] = {8.0, 20.0};
  for (int k = 0; k < 2; ++k) {
    const double w = expected_omega[k];
    EXPECT_DOUBLE_EQ((*omega)[k], w);
    EXPECT_NEAR((*thrust)[k], kCt * w * w, 1e-12);
    EXPECT_NEAR((*torque)[k], kCq * w * w, 1e-12);
    EXPECT_EQ((*n)[k], 1000);  // 2 s at 500 Hz
  }
  EXPECT_EQ(table->cell(0, *table->ColumnIndex("config")), "w2_b30");
  EXPECT_EQ(logio::testing::ReadText(dir_ / "points.csv").find("nan"), std::string::npos);
  // The points go straight into the identification.
  EXPECT_EQ(Samara({"sysid", "ctcq", "--points", P("points.csv")}), 0) << Err();
}

TEST_F(ReduceCliTest, GeometryFromFlagsWhenTheLogHasNoRigFile) {
  WriteRun(dir_ / "run.lcm", /*with_rig=*/false, /*nan_sample=*/false);
  EXPECT_EQ(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "p.csv").string()}), 1);
  EXPECT_NE(Err().find("--arm"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "p.csv"));
  ASSERT_EQ(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "p.csv").string(), "--arm", "0.3",
                 "--thrust-axis", "Ty"}),
            0)
      << Err();
  auto table = CsvTable::ReadFile((dir_ / "p.csv").string());
  ASSERT_TRUE(table.ok());
  auto thrust = table->RequireColumn("thrust", ColumnCheck::kFinite);
  ASSERT_TRUE(thrust.ok());
  EXPECT_NEAR((*thrust)[1], kCt * 400.0 * kArm / 0.3, 1e-12);  // arm doubled: half the thrust
}

// A non-finite sample (a driver would never publish one; the log says so)
// is skipped and reported, the window's point kept.
TEST_F(ReduceCliTest, NonFiniteSampleIsSkippedAndReported) {
  WriteRun(dir_ / "run.lcm", /*with_rig=*/true, /*nan_sample=*/true);
  ASSERT_EQ(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "p.csv").string()}), 0) << Err();
  EXPECT_NE(Err().find("step 0 (w2_b30): 1 non-finite samples skipped"), std::string::npos)
      << Err();
  auto table = CsvTable::ReadFile(P("p.csv"));
  ASSERT_TRUE(table.ok());
  EXPECT_TRUE(table->RequireColumn("torque", ColumnCheck::kFinite).ok());
  EXPECT_EQ((*table->RequireColumn("n_ft", ColumnCheck::kFinite))[0], 999);
}

TEST_F(ReduceCliTest, NotALogAndMissingFile) {
  std::ofstream(dir_ / "x.lcm") << "config,omega\n1,2\n";
  EXPECT_EQ(Run({(dir_ / "x.lcm").string(), "--out", (dir_ / "p.csv").string()}), 1);
  EXPECT_NE(Err().find("not an LCM event log"), std::string::npos) << Err();
  EXPECT_EQ(Run({(dir_ / "missing.lcm").string(), "--out", (dir_ / "p.csv").string()}), 1);
  EXPECT_NE(Err().find("missing.lcm"), std::string::npos) << Err();
}

TEST_F(ReduceCliTest, TruncatedLogStillReducesWhatWasRecorded) {
  WriteRun(dir_ / "run.lcm", /*with_rig=*/true, /*nan_sample=*/false);
  // A crash mid-write: the last event is cut short.
  fs::resize_file(dir_ / "run.lcm", fs::file_size(dir_ / "run.lcm") - 7);
  ASSERT_EQ(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "p.csv").string()}), 0) << Err();
  EXPECT_NE(Err().find("last event cut short"), std::string::npos) << Err();
  auto table = CsvTable::ReadFile((dir_ / "p.csv").string());
  ASSERT_TRUE(table.ok());
  EXPECT_EQ(table->num_rows(), 2u);
}

// Issue 13 §3: two rigs on one URL used to reduce into averaged points, exit 0.
TEST_F(ReduceCliTest, TwoRigsOnOneLogAreRefusedNamingBoth) {
  Spec a, b;
  a.steps = b.steps = {{10}, {20}, {30}, {40}, {50}};
  a.session_id = 0x1111;
  b.session_id = 0x2222;
  b.seed = 8;
  auto ra = MakeRun(a), rb = MakeRun(b);
  auto sa = replay::testing::Session(0x1111, "sim_wing", replay::testing::SimRig("sim_wing"),
                                     "hostA", 11);
  auto sb =
      replay::testing::Session(0x2222, "sim_hil", replay::testing::SimRig("sim_hil"), "hostB", 22);
  WriteLog(P("two.lcm"),
           replay::testing::Merge(EventsOf(ra.series, {&sa}), EventsOf(rb.series, {&sb, 900})));
  EXPECT_EQ(Run({P("two.lcm"), "--out", P("p.csv")}), 1);
  EXPECT_NE(Err().find("two sources"), std::string::npos) << Err();
  EXPECT_NE(Err().find("0000000000001111 (samara drive of rig 'sim_wing' on host hostA, pid 11)"),
            std::string::npos)
      << Err();
  EXPECT_NE(Err().find("0000000000002222 (samara drive of rig 'sim_hil' on host hostB, pid 22)"),
            std::string::npos)
      << Err();
  EXPECT_FALSE(fs::exists(P("p.csv")));

  // Markers without a session id (an older drive): the same steps twice.
  a.session_id = b.session_id = 0;
  auto ca = MakeRun(a), cb = MakeRun(b);
  for (auto& m : cb.series.markers) m.utime += 700;
  WriteLog(P("twoold.lcm"), replay::testing::Merge(EventsOf(ca.series), EventsOf(cb.series)));
  EXPECT_EQ(Run({P("twoold.lcm"), "--out", P("p.csv"), "--arm", "0.15", "--thrust-axis", "Tx"}), 1);
  EXPECT_NE(Err().find("run markers from two sources interleave"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(P("p.csv")));
}

// Issue 13 §4: after Ctrl-C mid-step the point of 111 of 20 000 planned
// samples came out with no warning.
TEST_F(ReduceCliTest, CtrlCMidStepMarksTheWindowIncompleteAndNamesTheMissingSteps) {
  Spec spec;
  spec.steps = {{10}, {20}, {30}};
  spec.measure_s = 100.0;  // 20 000 samples at 200 Hz
  spec.cut_at_s = 1 + 1 + 100 + 1 + 0.555;
  spec.torque_noise_Nm = 1e-4;
  auto made = MakeRun(spec);
  WriteSession("cut.lcm", made.series, replay::testing::SimRig("sim_wing"));
  ASSERT_EQ(Run({P("cut.lcm"), "--out", P("p.csv"), "--json", P("p.json")}), 0) << Err();
  EXPECT_NE(Err().find("step 1 (w1_b30): incomplete window: 111 load-cell samples of 20000 planned "
                       "(the log ends "
                       "inside it)"),
            std::string::npos)
      << Err();
  EXPECT_NE(Err().find("steps 2 of the 3 planned have no MEASURE window in the log"),
            std::string::npos)
      << Err();
  EXPECT_NE(Err().find("no DONE marker"), std::string::npos) << Err();
  auto table = CsvTable::ReadFile(P("p.csv"));
  ASSERT_TRUE(table.ok());
  ASSERT_EQ(table->num_rows(), 2u);
  auto complete = table->RequireColumn("complete", ColumnCheck::kFinite);
  auto n = table->RequireColumn("n_samples", ColumnCheck::kFinite);
  auto planned = table->RequireColumn("n_planned", ColumnCheck::kFinite);
  ASSERT_TRUE(complete.ok() && n.ok() && planned.ok());
  EXPECT_EQ((*complete)[0], 1);
  EXPECT_EQ((*complete)[1], 0);
  EXPECT_EQ((*n)[0], 20000);
  EXPECT_EQ((*n)[1], 111);
  EXPECT_EQ((*planned)[1], 20000);
  auto j = nlohmann::json::parse(logio::testing::ReadText(dir_ / "p.json"));
  EXPECT_TRUE(j["points"][0]["complete"].get<bool>());
  EXPECT_FALSE(j["points"][1]["complete"].get<bool>());
  EXPECT_EQ(j["points"][1]["n_samples"], 111);
  EXPECT_EQ(j["runs"][0]["missing_steps"], nlohmann::json::array({2}));
  EXPECT_EQ(j["windows"]["incomplete"], 1);
}

TEST_F(ReduceCliTest, NoCompleteWindowIsNoDataWithWhatWasFound) {
  Spec spec;
  spec.steps = {{10}, {20}};
  spec.measure_s = 100.0;
  spec.cut_at_s = 1 + 1 + 0.555;
  auto made = MakeRun(spec);
  WriteSession("cut.lcm", made.series, replay::testing::SimRig("sim_wing"));
  EXPECT_EQ(Run({P("cut.lcm"), "--out", P("p.csv")}), kExitNoData);
  EXPECT_NE(Err().find("no complete measurement window"), std::string::npos) << Err();
  EXPECT_NE(
      Err().find("step 0: 111 of 20000 planned load-cell samples (cut by the end of the log)"),
      std::string::npos)
      << Err();
  EXPECT_NE(Err().find("steps 1 of 2 not in the log"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(P("p.csv")));

  // Samples but no markers; an empty file.
  made.series.markers.clear();
  WriteLog(P("nomarkers.lcm"), EventsOf(made.series));
  EXPECT_EQ(Run({P("nomarkers.lcm"), "--out", P("p.csv")}), kExitNoData);
  EXPECT_NE(Err().find("no run markers"), std::string::npos) << Err();
  std::ofstream(dir_ / "empty.lcm").close();
  EXPECT_EQ(Run({P("empty.lcm"), "--out", P("p.csv")}), kExitNoData);
  EXPECT_NE(Err().find("holds no events"), std::string::npos) << Err();
}

// Issue 6 "Bad input": a lossy recorder's gaps, foreign channels, a foreign
// type on a samara channel, a cut tail: reduce what is there, say what was
// skipped, count the losses per window.
TEST_F(ReduceCliTest, HostileLogReducesWhatIsThereAndSaysWhatItSkipped) {
  Spec spec;
  spec.steps = {{10}, {20}};
  spec.torque_noise_Nm = 1e-4;
  auto made = MakeRun(spec);
  auto& w = made.series.wrench;
  w.erase(std::remove_if(w.begin(), w.end(), [](const auto& s) { return s.sequence % 20 == 7; }),
          w.end());
  for (auto& m : made.series.markers) m.session_id = 3;
  auto session = replay::testing::Session(3, "rig", replay::testing::SimRig("sim_wing"));
  auto events = EventsOf(made.series, {&session});
  events.insert(events.begin() + 50,
                replay::testing::Event{events[50].t, "VICON_POSE", std::vector<uint8_t>(64, 1)});
  events.insert(events.begin() + 60, replay::testing::Event{events[60].t, channels::kTurntableState,
                                                            std::vector<uint8_t>(52, 9)});
  WriteLog(P("hostile.lcm"), events);
  fs::resize_file(P("hostile.lcm"), fs::file_size(P("hostile.lcm")) - 5);
  ASSERT_EQ(Run({P("hostile.lcm"), "--out", P("p.csv"), "--json", P("p.json")}), 0) << Err();
  EXPECT_NE(Err().find("skipped 1 events on channel 'VICON_POSE': not a samara channel"),
            std::string::npos)
      << Err();
  EXPECT_NE(Err().find("do not decode as samara.turntable_state_t"), std::string::npos) << Err();
  EXPECT_NE(Err().find("last event cut short"), std::string::npos) << Err();
  EXPECT_NE(Err().find("step 0 (w1_b30): 20 load-cell and 0 power samples lost"), std::string::npos)
      << Err();
  auto table = CsvTable::ReadFile(P("p.csv"));
  ASSERT_TRUE(table.ok());
  ASSERT_EQ(table->num_rows(), 2u);
  auto lost = table->RequireColumn("lost", ColumnCheck::kFinite);
  auto complete = table->RequireColumn("complete", ColumnCheck::kFinite);
  EXPECT_EQ((*lost)[0], 20);  // 1 in 20 of 400
  EXPECT_EQ((*complete)[0], 1);
  auto j = nlohmann::json::parse(logio::testing::ReadText(dir_ / "p.json"));
  EXPECT_EQ(j["runs"][0]["windows"][0]["streams"]["ft"]["lost"], 20);
}

// The columns of each kind are what its `sysid` command reads: run it.
TEST_F(ReduceCliTest, PropLogGivesTareAndPropellerPointsThatIdentify) {
  const auto motor = testing::PaperMotor();
  const auto prop = testing::PaperPropeller();
  const auto spec_p = testing::PaperPropellerSpec();
  constexpr double kRm = 0.247, kKd = 2.0e-5;
  Spec spec;
  spec.kind = "prop";
  spec.config = "prop_pair";
  spec.wing = "prop20";
  for (double w : {8.0, 14.0, 20.0, 26.0, 32.0, 38.0, 44.0}) spec.steps.push_back({w, kNaN});
  for (double u : {0.5, 1.0, 1.5, 1.94, 2.25, 2.75, 3.0}) spec.steps.push_back({0.0, u});
  for (double u : {1.94, 2.75})
    for (double w : {8.0, 16.0, 24.0, 32.0, 40.0}) spec.steps.push_back({w, u});
  spec.with_power = spec.with_tach = true;
  spec.torque_noise_Nm = 1e-4;
  spec.power_noise = 0.002;
  spec.tach_noise = 25;
  spec.bias_drift_per_s = {0, 0, 0, 0, 0, 2e-6};
  spec.truth = [&](const Step& s) {
    Truth t;
    const double omega = s.rate_rad_per_s;
    double tp = 0.0;
    if (std::isfinite(s.voltage_V)) {
      auto st = *models::SolveMotorPropeller(motor, prop, spec_p, s.voltage_V, omega * kRm);
      tp = st.thrust_N;
      t.voltage_V = s.voltage_V;
      t.current_A = st.current_A;
      t.rotor_rad_per_s = st.omega_rad_per_s;
    }
    t.wrench[kTz] = 2 * kRm * tp - kKd * omega * omega;
    return t;
  };
  auto made = MakeRun(spec);
  WriteSession("prop.lcm", made.series, replay::testing::SimRig("sim_prop", "prop"));
  ASSERT_EQ(Run({P("prop.lcm"), "--out", P("prop.csv"), "--tare-out", P("tare.csv")}), 0) << Err();
  EXPECT_NE(Out().find("platform drag k_d"), std::string::npos) << Out();

  ASSERT_EQ(Samara({"sysid", "tare", "--input", P("tare.csv"), "--json", P("tare.json")}), 0)
      << Err();
  auto tare = nlohmann::json::parse(logio::testing::ReadText(dir_ / "tare.json"));
  EXPECT_NEAR(tare["k_d"].get<double>(), kKd, 3 * tare["k_d_se"].get<double>() + 1e-8)
      << tare.dump();
  EXPECT_EQ(tare["n"], 7);

  std::ofstream(dir_ / "motor.json")
      << "{\"k_m\": " << motor.k_m_V_s_per_rad << ", \"R_m\": " << motor.R_m_ohm << "}";
  ASSERT_EQ(Samara({"sysid", "prop", "--input", P("prop.csv"), "--motor", P("motor.json"),
                    "--radius", "0.02", "--json", P("fit.json")}),
            0)
      << Err() << Out();
  auto fit = nlohmann::json::parse(logio::testing::ReadText(dir_ / "fit.json"));
  EXPECT_EQ(fit["n"], 17);
  EXPECT_NEAR(fit["c1"].get<double>(), prop.c1, 4 * fit["c1_se"].get<double>() + 0.02 * prop.c1)
      << fit.dump();
  EXPECT_NEAR(fit["c2"].get<double>(), prop.c2, 4 * fit["c2_se"].get<double>() + 0.02 * prop.c2)
      << fit.dump();
}

TEST_F(ReduceCliTest, MotorSweepOfThreeLoadsIdentifiesTheMotor) {
  const auto motor = testing::PaperMotor();
  const auto spec_p = testing::PaperPropellerSpec();
  std::vector<replay::testing::Event> events;
  int64_t id = 100;
  int64_t shift = 0;
  for (double scale : {0.8, 0.9, 1.0}) {
    auto prop = testing::PaperPropeller();
    prop.c1 *= scale;
    prop.c3 *= scale;
    Spec spec;
    spec.kind = "motor";
    spec.config = fmt::format("load_{:.1f}", scale);
    spec.wing = spec.config;
    spec.steps = {{0, 0.1}, {0, 0.8}, {0, 1.5}, {0, 2.2}, {0, 3.0}};
    spec.measure_s = 10.0;
    spec.with_power = spec.with_tach = true;
    spec.power_noise = 0.002;
    spec.tach_noise = 25;
    spec.session_id = ++id;
    spec.truth = [&, prop](const Step& s) {
      auto st = *models::SolveMotorPropeller(motor, prop, spec_p, s.voltage_V, 0.0);
      return Truth{{}, s.voltage_V, st.current_A, st.omega_rad_per_s};
    };
    auto made = MakeRun(spec);
    auto session =
        replay::testing::Session(id, "sim_motor", replay::testing::SimRig("sim_motor", "prop"));
    auto e = EventsOf(made.series, {&session});
    for (auto& x : e) x.t += shift;  // one run after the other in the log
    shift = e.back().t + 1'000'000 - e.front().t + shift;
    events.insert(events.end(), e.begin(), e.end());
  }
  WriteLog(P("motor.lcm"), events);
  ASSERT_EQ(Run({P("motor.lcm"), "--out", P("motor.csv")}), 0) << Err();
  auto table = CsvTable::ReadFile(P("motor.csv"));
  ASSERT_TRUE(table.ok());
  EXPECT_EQ(table->num_rows(), 15u);
  ASSERT_EQ(Samara({"sysid", "motor", "--input", P("motor.csv"), "--json", P("m.json")}), 0)
      << Err();
  auto m = nlohmann::json::parse(logio::testing::ReadText(dir_ / "m.json"));
  EXPECT_NEAR(m["k_m"].get<double>(), motor.k_m_V_s_per_rad, 4 * m["k_m_se"].get<double>())
      << m.dump();
  EXPECT_NEAR(m["R_m"].get<double>(), motor.R_m_ohm, 4 * m["R_m_se"].get<double>()) << m.dump();
}

TEST_F(ReduceCliTest, HilTrialsAsTheHilReportHasThem) {
  Spec spec;
  spec.kind = "hil";
  spec.config = "hil_hover";
  spec.steps = {{18.8, 2.53}};
  spec.repeats = 3;
  spec.measure_s = 30.0;
  spec.with_power = true;
  spec.power_noise = 0.01;
  spec.force_noise_N = 0.0025;
  spec.truth = [](const Step& s) {
    Truth t;
    t.wrench[2] = 0.333;
    t.voltage_V = s.voltage_V;
    t.current_A = 3.1;
    return t;
  };
  auto made = MakeRun(spec);
  WriteSession("hil.lcm", made.series, replay::testing::SimRig("sim_hil", "hil"));
  ASSERT_EQ(Run({P("hil.lcm"), "--out", P("hil.csv")}), 0) << Err();
  auto table = CsvTable::ReadFile(P("hil.csv"));
  ASSERT_TRUE(table.ok());
  ASSERT_EQ(table->num_rows(), 3u);
  auto power = table->RequireColumn("power_W", ColumnCheck::kFinite);
  auto fz = table->RequireColumn("vertical_force_N", ColumnCheck::kFinite);
  ASSERT_TRUE(power.ok() && fz.ok());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR((*power)[k], 2.53 * 3.1, 0.005);
    EXPECT_NEAR((*fz)[k], 0.333, 0.001);
  }
}

// A log recorded by lcm-logger (on another host, say) reduces with no flags
// when the drive announced its session with the rig file.
TEST_F(ReduceCliTest, LcmLoggerLogWithTheSessionReducesWithNoFlags) {
  Spec spec;
  spec.steps = {{10}, {20}};
  spec.rest_s = spec.end_rest_s = 0.5;
  spec.settle_s = 0.5;
  spec.measure_s = 1.0;
  spec.ft_Hz = 100;
  spec.session_id = 0x10660;
  spec.truth = [](const Step& s) {
    Truth t;
    t.wrench[kTx] = kCt * s.rate_rad_per_s * s.rate_rad_per_s * kArm;
    return t;
  };
  auto made = MakeRun(spec);
  auto session = replay::testing::Session(0x10660, "sim_wing",
                                          replay::testing::SimRig("sim_wing", "wing", 100));
  auto events = EventsOf(made.series, {&session});

  // A port no other test uses: ctest runs tests in parallel in one network namespace.
  const std::string url = "udpm://239.255.76.67:7781?ttl=0";
  const fs::path log = dir_ / "lcm-logger.lcm";
  // In a process group of its own, stopped as Ctrl-C stops it (pip's
  // lcm-logger is a script around the real one; see event_log_test).
  logio::testing::Child logger(
      {LCM_LOGGER_PATH, "-q", "--flush-interval=10", "--lcm-url=" + url, log.string()}, "", "",
      /*own_process_group=*/true);
  ASSERT_TRUE(logger.started());
  bus::LcmBus bus(url);
  ASSERT_TRUE(bus.ok());
  lcm_t* lcm = bus.raw().getUnderlyingLCM();
  const uint8_t probe = 0;
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::error_code ec;
  while ((!fs::exists(log, ec) || fs::file_size(log, ec) == 0) &&
         std::chrono::steady_clock::now() < deadline) {
    lcm_publish(lcm, "PROBE", &probe, 1);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GT(fs::file_size(log, ec), 0u) << "lcm-logger did not start";
  for (const auto& e : events) {
    ASSERT_EQ(
        lcm_publish(lcm, e.channel.c_str(), e.data.data(), static_cast<unsigned>(e.data.size())),
        0);
    // Paced: lcm-logger's 30-message queue drops silently when its thread stalls.
    std::this_thread::sleep_for(std::chrono::microseconds(700));
  }
  // lcm-logger flushes when it writes past its flush interval: probe until
  // the DONE marker is on disk, then stop it.
  auto done_on_disk = [&] {
    auto r = logio::EventLogReader::Open(log.string());
    if (!r.ok()) return false;
    logio::LogEvent e;
    int markers = 0;
    while (*(*r)->Next(&e)) markers += e.channel == channels::kRunMarker;
    return markers == static_cast<int>(made.series.markers.size());
  };
  deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done_on_disk() && std::chrono::steady_clock::now() < deadline) {
    lcm_publish(lcm, "PROBE", &probe, 1);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  logger.SignalGroup(SIGINT);
  logger.Wait();
  ASSERT_EQ(Run({log.string(), "--out", P("p.csv")}), 0) << Err();
  EXPECT_NE(Err().find("channel 'PROBE': not a samara channel"), std::string::npos) << Err();
  auto table = CsvTable::ReadFile(P("p.csv"));
  ASSERT_TRUE(table.ok());
  ASSERT_EQ(table->num_rows(), 2u);
  auto thrust = table->RequireColumn("thrust", ColumnCheck::kFinite);
  auto complete = table->RequireColumn("complete", ColumnCheck::kFinite);
  EXPECT_NEAR((*thrust)[1], kCt * 400, 1e-9);
  EXPECT_EQ((*complete)[0], 1);
  EXPECT_EQ((*complete)[1], 1);
}

}  // namespace
}  // namespace samara
