// `samara reduce` as a user runs it, on LCM event logs written here with
// the generated types: a known thrust and torque per speed must come back
// in the points CSV, and bad logs get one clear error.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lcmtypes/channels.h"
#include "lib/common/csv_reader.h"
#include "lib/logio/event_log.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/lib/logio/test_util.h"

namespace samara {
namespace {

namespace fs = std::filesystem;
constexpr int64_t kT0 = 1'700'000'000'000'000;  // µs, an arbitrary epoch time
constexpr double kCt = 3.0e-4, kCq = 2.0e-5, kArm = 0.150;

template <typename Msg>
void Write(logio::EventLogWriter* w, const char* channel, int64_t t, const Msg& m) {
  std::vector<uint8_t> buf(m.getEncodedSize());
  ASSERT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  ASSERT_TRUE(w->Write(channel, t, buf.data(), buf.size()).ok());
}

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
      {0, Marker(0, -1, 0, 0)},       {1 * s, Marker(0, 0, 1, omega[0])},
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
    const double rate = t >= 1 * s && t < 4 * s ? omega[0] : t >= 4 * s && t < 7 * s ? omega[1] : 0.0;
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
  void TearDown() override { if (!HasFailure()) fs::remove_all(dir_); }
  int Run(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {SAMARA_CLI_PATH, "reduce"};
    argv.insert(argv.end(), args.begin(), args.end());
    logio::testing::Child c(argv, (dir_ / "out.txt").string(), (dir_ / "err.txt").string());
    return c.Wait();
  }
  std::string Err() { return logio::testing::ReadText(dir_ / "err.txt"); }
  fs::path dir_;
};

TEST_F(ReduceCliTest, RecoversThrustAndTorqueOfEachMeasuredSpeed) {
  WriteRun(dir_ / "run.lcm", /*with_rig=*/true, /*nan_sample=*/false);
  ASSERT_EQ(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "points.csv").string()}), 0) << Err();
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
}

TEST_F(ReduceCliTest, GeometryFromFlagsWhenTheLogHasNoRigFile) {
  WriteRun(dir_ / "run.lcm", /*with_rig=*/false, /*nan_sample=*/false);
  EXPECT_NE(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "p.csv").string()}), 0);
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

TEST_F(ReduceCliTest, NonFiniteSampleIsOneClearError) {
  WriteRun(dir_ / "run.lcm", /*with_rig=*/true, /*nan_sample=*/true);
  EXPECT_EQ(Run({(dir_ / "run.lcm").string(), "--out", (dir_ / "p.csv").string()}), 1);
  EXPECT_NE(Err().find("step 0"), std::string::npos) << Err();
  EXPECT_NE(Err().find("non-finite"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(dir_ / "p.csv"));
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
  EXPECT_NE(Err().find("warning"), std::string::npos) << Err();
  auto table = CsvTable::ReadFile((dir_ / "p.csv").string());
  ASSERT_TRUE(table.ok());
  EXPECT_EQ(table->num_rows(), 2u);
}

}  // namespace
}  // namespace samara
