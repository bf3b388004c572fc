#include "drivers/ati/daq/daq_sensor.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

namespace samara::drivers::ati {
namespace {

using namespace std::chrono_literals;

const std::string kCalPath = std::string(SAMARA_DATASETS_DIR) + "/cal/FT99999.cal";

class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            fmt::format("samara_ati_daq_{}_{}", ::getpid(), counter_++);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string Write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

Calibration LoadCal() {
  auto cal = LoadCalibrationFile(kCalPath);
  EXPECT_TRUE(cal.ok()) << cal.status().ToString();
  return *cal;
}

// Writes a recording: `n_rest` frames at rest (gauges = bias + noise), then
// `n_load` frames under `load` (N, N·m). Noise from std::mt19937_64 seed 42,
// σ = 1 mV; 1 kHz time column.
std::string MakeRecording(const Calibration& cal, const Vector6d& bias_V, const Vector6d& load,
                          int n_rest, int n_load, double noise_V, bool thermistor) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, noise_V);
  const Vector6d loaded = cal.matrix.inverse() * load + bias_V;
  std::string csv = "# synthetic: rest then load\ntime,v0,v1,v2,v3,v4,v5";
  csv += thermistor ? ",thermistor\n" : "\n";
  for (int i = 0; i < n_rest + n_load; ++i) {
    const Vector6d& v = i < n_rest ? bias_V : loaded;
    csv += fmt::format("{:.6f}", i * 0.001);
    for (int k = 0; k < 6; ++k) csv += fmt::format(",{:.9f}", v[k] + noise(rng));
    if (thermistor) csv += ",1.2";
    csv += "\n";
  }
  return csv;
}

// FT99999 has temperature slopes, so compensation is on by default and
// would need a thermistor column; most tests here are about other things.
toml::table FastSettings(int bias_samples = 100) {
  return toml::table{{"cal_file", kCalPath},
                     {"replay", "fast"},
                     {"bias_samples", bias_samples},
                     {"temperature_compensation", false}};
}

TEST(DaqSensorTest, FileSourceBiasesAndConvertsToSi) {
  const Calibration cal = LoadCal();
  Vector6d bias;
  bias << 0.12, -0.05, 0.3, 0.01, -0.2, 0.07;
  Vector6d load;
  load << 1.5, -2.0, 12.0, 0.05, -0.03, 0.02;  // N, N·m
  TempDir dir;
  const std::string csv =
      dir.Write("rec.csv", MakeRecording(cal, bias, load, 200, 300, 0.0005, true));
  auto made = CreateDaqForceTorqueSensor("atidaq+file://" + csv, FastSettings(200));
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  auto& s = **made;
  ASSERT_TRUE(s.Configure().ok()) << s.last_fault().ToString();
  ASSERT_TRUE(s.Start().ok());
  ASSERT_TRUE(s.Bias().ok());
  std::vector<ForceTorqueSample> got;
  while (s.Read(100ms, &got).ok()) {
  }
  ASSERT_EQ(got.size(), 500u);  // the bias frames are delivered too
  EXPECT_EQ(s.counters().samples, 500u);
  // At rest: zero within the noise (σ_v = 0.5 mV through |M| of order 30 N/V).
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[50].force_N[k], 0.0, 0.1);
  // Under load: the mean of the loaded frames recovers the load.
  Vector6d mean = Vector6d::Zero();
  for (size_t i = 200; i < 500; ++i) {
    for (int k = 0; k < 3; ++k) {
      mean[k] += got[i].force_N[k] / 300;
      mean[k + 3] += got[i].torque_Nm[k] / 300;
    }
  }
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(mean[k], load[k], k < 3 ? 0.01 : 0.001) << k;
  // Raw gauge voltages are kept, bias included.
  ASSERT_TRUE(got[0].gauge_V.has_value());
  EXPECT_NEAR((*got[0].gauge_V)[2], 0.3, 0.005);
  // Sample times follow the time column: 1 ms apart.
  EXPECT_EQ(got[10].time.sample_utime - got[9].time.sample_utime, 1000);
  EXPECT_EQ(got[499].sequence, 499u);
  // The end of the recording is a timeout, counted.
  EXPECT_GE(s.counters().timeouts, 1u);
}

TEST(DaqSensorTest, ToolTransformIsApplied) {
  const Calibration cal = LoadCal();
  Vector6d load;
  load << 2.0, 0, 0, 0, 0, 0;
  TempDir dir;
  const std::string csv =
      dir.Write("rec.csv", MakeRecording(cal, Vector6d::Zero(), load, 0, 10, 0.0, false));
  toml::table settings = FastSettings();
  settings.insert("tool_transform", toml::table{{"dz", 0.05}, {"rz", 90.0}});
  auto made = CreateDaqForceTorqueSensor("atidaq+file://" + csv, settings);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  ASSERT_TRUE((*made)->Configure().ok());
  ASSERT_TRUE((*made)->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE((*made)->Read(100ms, &got).ok());
  ASSERT_EQ(got.size(), 10u);
  // F_tool = Rzᵀ(2,0,0) = (0,−2,0); T = −d×F = −(0,0,0.05)×(2,0,0) = (0,−0.1,0),
  // then rotated: (−0.1, 0, 0).
  EXPECT_NEAR(got[0].force_N[0], 0.0, 1e-6);
  EXPECT_NEAR(got[0].force_N[1], -2.0, 1e-6);
  EXPECT_NEAR(got[0].torque_Nm[0], -0.1, 1e-6);
  EXPECT_NEAR(got[0].torque_Nm[1], 0.0, 1e-6);
}

TEST(DaqSensorTest, SaturatedGaugeFaultsNamingTheChannel) {
  TempDir dir;
  const std::string csv =
      dir.Write("sat.csv",
                "time,v0,v1,v2,v3,v4,v5\n0,0,0,0,0,0,0\n0.001,0,0,0,10.0,0,0\n0.002,0,0,0,0,0,0\n");
  auto made = CreateDaqForceTorqueSensor("atidaq+file://" + csv, FastSettings());
  ASSERT_TRUE(made.ok());
  ASSERT_TRUE((*made)->Configure().ok());
  ASSERT_TRUE((*made)->Start().ok());
  std::vector<ForceTorqueSample> got;
  Status st = (*made)->Read(100ms, &got);
  EXPECT_EQ(st.code(), StatusCode::kOutOfRange);
  EXPECT_NE(st.message().find("gauge 3 saturated"), std::string::npos) << st.message();
  EXPECT_EQ((*made)->state(), LifecycleState::kFault);
  EXPECT_EQ(got.size(), 3u);  // nothing read is thrown away
}

TEST(DaqSensorTest, BadRecordingsAndSettingsAreReported) {
  TempDir dir;
  const std::string missing = dir.Write("m.csv", "time,v0,v1,v2,v3,v4\n0,0,0,0,0,0\n");
  auto a = CreateDaqForceTorqueSensor("atidaq+file://" + missing, FastSettings());
  ASSERT_TRUE(a.ok());
  Status st = (*a)->Configure();
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(st.message().find("v5"), std::string::npos) << st.message();

  const std::string bad =
      dir.Write("b.csv", "time,v0,v1,v2,v3,v4,v5\n0,0,0,0,0,0,0\n0.001,0,x,0,0,0,0\n");
  auto b = CreateDaqForceTorqueSensor("atidaq+file://" + bad, FastSettings());
  ASSERT_TRUE(b.ok());
  st = (*b)->Configure();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("b.csv:3"), std::string::npos) << st.message();

  const std::string back =
      dir.Write("t.csv", "time,v0,v1,v2,v3,v4,v5\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n");
  auto c = CreateDaqForceTorqueSensor("atidaq+file://" + back, FastSettings());
  st = (*c)->Configure();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("does not increase"), std::string::npos) << st.message();

  EXPECT_EQ(CreateDaqForceTorqueSensor("atidaq+file://x.csv", toml::table{}).status().code(),
            StatusCode::kInvalidArgument);  // no cal_file
  EXPECT_EQ(CreateDaqForceTorqueSensor("atidaq+file://x.csv",
                                       toml::table{{"cal_file", "/nonexistent.cal"}})
                .status()
                .code(),
            StatusCode::kNotFound);
  EXPECT_EQ(CreateDaqForceTorqueSensor("daq://x", FastSettings()).status().code(),
            StatusCode::kInvalidArgument);
  toml::table typo = FastSettings();
  typo.insert("bias_sample", 3);
  EXPECT_EQ(CreateDaqForceTorqueSensor("atidaq+file://x.csv", typo).status().code(),
            StatusCode::kInvalidArgument);
  toml::table zero = FastSettings(0);
  EXPECT_FALSE(CreateDaqForceTorqueSensor("atidaq+file://x.csv", zero).ok());
}

TEST(DaqSensorTest, BiasNeedsEnoughFramesAndKeepsThem) {
  TempDir dir;
  const std::string csv =
      dir.Write("short.csv", "time,v0,v1,v2,v3,v4,v5\n0,0.1,0,0,0,0,0\n0.001,0.1,0,0,0,0,0\n");
  auto made = CreateDaqForceTorqueSensor("atidaq+file://" + csv, FastSettings(10));
  ASSERT_TRUE(made.ok());
  ASSERT_TRUE((*made)->Configure().ok());
  EXPECT_EQ((*made)->Bias().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE((*made)->Start().ok());
  Status st = (*made)->Bias();
  EXPECT_EQ(st.code(), StatusCode::kDeadlineExceeded);
  EXPECT_NE(st.message().find("2 of 10"), std::string::npos) << st.message();
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE((*made)->Read(10ms, &got).ok());
  EXPECT_EQ(got.size(), 2u);
}

TEST(DaqSensorTest, RealtimeReplayIsPacedByTheTimeColumn) {
  const Calibration cal = LoadCal();
  TempDir dir;
  // 60 frames at 1 kHz: the replay takes about 59 ms.
  const std::string csv = dir.Write(
      "rt.csv", MakeRecording(cal, Vector6d::Zero(), Vector6d::Zero(), 60, 0, 0.0, false));
  auto made = CreateDaqForceTorqueSensor(
      "atidaq+file://" + csv,
      toml::table{{"cal_file", kCalPath}, {"temperature_compensation", false}});
  ASSERT_TRUE(made.ok());
  ASSERT_TRUE((*made)->Configure().ok());
  ASSERT_TRUE((*made)->Start().ok());
  std::vector<ForceTorqueSample> got;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE((*made)->Read(100ms, &got).ok());
  EXPECT_LT(got.size(), 60u);  // the first read cannot have the whole file
  while ((*made)->Read(100ms, &got).ok()) {
  }
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(got.size(), 60u);
  EXPECT_GE(elapsed, 55ms);
  EXPECT_EQ(got[59].time.sample_utime - got[0].time.sample_utime, 59000);
}

TEST(DaqSensorTest, SimulatedSourceRecoversTheWrenchAfterBias) {
  toml::table settings{{"cal_file", kCalPath},
                       {"bias_samples", 20},
                       {"wrench", toml::array{0.5, 1.0, -3.0, 0.01, 0.02, -0.03}},
                       {"bias_V", toml::array{0.1, 0.2, 0.3, -0.1, -0.2, -0.3}},
                       {"rate_hz", 5000.0}};
  auto made = CreateDaqForceTorqueSensor("atidaq+sim://", settings);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  auto* sensor = static_cast<DaqForceTorqueSensor*>(made->get());
  ASSERT_TRUE(sensor->Configure().ok());
  ASSERT_TRUE(sensor->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(sensor->Read(100ms, &got).ok());
  // Unbiased: the offsets show up as a wrench.
  EXPECT_GT(std::abs(got.back().force_N[2] + 3.0), 0.1);
  // Bias at rest is what a user does; here the "rest" includes the load, so
  // after bias the reading is zero — which proves the bias is subtracted in
  // volts before the matrix.
  ASSERT_TRUE(sensor->Bias().ok());
  got.clear();
  ASSERT_TRUE(sensor->Read(100ms, &got).ok());
  EXPECT_NEAR(got.back().force_N[2], 0.0, 1e-9);
  Vector6d expected_bias = sensor->calibration().matrix.inverse() *
                           (Vector6d() << 0.5, 1.0, -3.0, 0.01, 0.02, -0.03).finished();
  expected_bias += (Vector6d() << 0.1, 0.2, 0.3, -0.1, -0.2, -0.3).finished();
  EXPECT_TRUE(sensor->bias_V().isApprox(expected_bias, 1e-9));
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Bias frames, then loaded frames, with a thermistor column: the scans of
// the reference's temperature-compensated case for FT10001.
std::string TemperatureRecording(const nlohmann::json& tc, int n_bias, int n_load) {
  std::string csv = "time,v0,v1,v2,v3,v4,v5,thermistor\n";
  for (int i = 0; i < n_bias + n_load; ++i) {
    const bool bias = i < n_bias;
    const auto& v = bias ? tc["bias_V"] : tc["volts"];
    csv += fmt::format("{:.6f}", i * 0.001);
    for (int k = 0; k < 6; ++k) csv += fmt::format(",{:.17g}", v[k].get<double>());
    csv += fmt::format(",{:.17g}\n",
                       (bias ? tc["bias_thermistor_V"] : tc["thermistor_V"]).get<double>());
  }
  return csv;
}

TEST(DaqSensorTest, TemperatureCompensationIsOnByDefaultAndMatchesAtidaq) {
  const std::string root = std::string(SAMARA_DATASETS_DIR) + "/..";
  const nlohmann::json ref =
      nlohmann::json::parse(ReadAll(root + "/test/drivers/ati/daq/atidaq_reference.json"));
  const nlohmann::json& tc = ref["files"]["datasets/cal/FT10001.cal"]["temperature_compensated"];
  const std::vector<double> expected = tc["wrench"].get<std::vector<double>>();
  TempDir dir;
  const std::string csv = dir.Write("tc.csv", TemperatureRecording(tc, 20, 5));
  const std::string cal = std::string(SAMARA_DATASETS_DIR) + "/cal/FT10001.cal";
  double largest = 0;
  for (double e : expected) largest = std::max(largest, std::abs(e));
  for (bool compensate : {true, false}) {
    toml::table settings{{"cal_file", cal}, {"replay", "fast"}, {"bias_samples", 20}};
    if (!compensate) settings.insert("temperature_compensation", false);
    auto made = CreateDaqForceTorqueSensor("atidaq+file://" + csv, settings);
    ASSERT_TRUE(made.ok()) << made.status().ToString();
    auto* sensor = static_cast<DaqForceTorqueSensor*>(made->get());
    EXPECT_EQ(sensor->temperature_compensation(), compensate);
    ASSERT_TRUE(sensor->Configure().ok()) << sensor->last_fault().ToString();
    ASSERT_TRUE(sensor->Start().ok());
    ASSERT_TRUE(sensor->Bias().ok());
    std::vector<ForceTorqueSample> got;
    while (sensor->Read(10ms, &got).ok()) {
    }
    ASSERT_EQ(got.size(), 25u);
    const ForceTorqueSample& last = got.back();
    double worst = 0;
    for (int k = 0; k < 6; ++k) {
      const double w = k < 3 ? last.force_N[k] : last.torque_Nm[k - 3];
      worst = std::max(worst, std::abs(w - expected[k]));
    }
    if (compensate) {
      EXPECT_LE(worst / largest, 1e-9) << "compensated wrench off by " << worst / largest;
    } else {
      // 0.35 V above T0 the slopes move the reading by about 0.1 %: off
      // means off.
      EXPECT_GT(worst / largest, 1e-4);
    }
  }
}

TEST(DaqSensorTest, TemperatureCompensationNeedsItsChannelAndItsSlopes) {
  TempDir dir;
  const std::string csv = dir.Write("nt.csv", "time,v0,v1,v2,v3,v4,v5\n0,0,0,0,0,0,0\n");
  auto made =
      CreateDaqForceTorqueSensor("atidaq+file://" + csv, toml::table{{"cal_file", kCalPath}});
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  Status st = (*made)->Configure();
  EXPECT_EQ(st.code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(st.message().find("temperature_compensation = false"), std::string::npos)
      << st.message();
  // A file without slopes cannot be compensated.
  auto no_slopes = CreateDaqForceTorqueSensor(
      "atidaq+file://" + csv,
      toml::table{{"cal_file", std::string(SAMARA_DATASETS_DIR) + "/cal/FT10002.cal"},
                  {"temperature_compensation", true}});
  EXPECT_EQ(no_slopes.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(no_slopes.status().message().find("no BiasSlope or GainSlope"), std::string::npos)
      << no_slopes.status().message();
  // Without slopes it is off by default, and a recording needs no thermistor.
  auto plain = CreateDaqForceTorqueSensor(
      "atidaq+file://" + csv,
      toml::table{{"cal_file", std::string(SAMARA_DATASETS_DIR) + "/cal/FT10002.cal"}});
  ASSERT_TRUE(plain.ok());
  EXPECT_TRUE((*plain)->Configure().ok());
}

}  // namespace
}  // namespace samara::drivers::ati
