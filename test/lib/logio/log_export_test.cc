#include "lib/logio/log_export.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <gtest/gtest.h>

#include "lcmtypes/channels.h"
#include "samara/device_status_t.hpp"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/supply_command_t.hpp"
#include "samara/supply_state_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_command_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "samara_test/no_utime_t.hpp"
#include "samara_test/outer_t.hpp"
#include "test/lib/logio/test_util.h"

namespace samara::logio {
namespace {

namespace fs = std::filesystem;

using Table = std::vector<std::vector<std::string>>;

// RFC 4180 reader for the checks (quoted cells may hold commas, quotes, newlines).
Table ReadCsv(const fs::path& p) {
  const std::string s = testing::ReadText(p);
  Table rows(1);
  std::string cell;
  bool quoted = false;
  for (size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (quoted) {
      if (c == '"' && i + 1 < s.size() && s[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(cell);
      cell.clear();
    } else if (c == '\n') {
      rows.back().push_back(cell);
      cell.clear();
      rows.emplace_back();
    } else {
      cell += c;
    }
  }
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

std::map<std::string, std::string> Row(const Table& t, size_t i) {
  std::map<std::string, std::string> out;
  for (size_t c = 0; c < t[0].size(); ++c) out[t[0][c]] = c < t[i].size() ? t[i][c] : "<missing>";
  return out;
}

class LogExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("export");
    auto w = EventLogWriter::Create((dir_ / "in.log").string(), false);
    ASSERT_TRUE(w.ok());
    writer_ = std::move(w).value();
  }
  void TearDown() override { fs::remove_all(dir_); }

  template <typename Msg>
  void Put(const std::string& channel, const Msg& m, int64_t t = 5) {
    std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
    m.encode(b.data(), 0, static_cast<int>(b.size()));
    ASSERT_TRUE(writer_->Write(channel, t, b.data(), b.size()).ok());
  }
  Result<ExportReport> Export(const LcmTypeRegistry* types = nullptr) {
    EXPECT_TRUE(writer_->Close().ok());
    ExportOptions o;
    o.log_path = (dir_ / "in.log").string();
    o.out_dir = (dir_ / "out").string();
    o.types = types;
    return ExportLog(o);
  }
  fs::path dir_;
  std::unique_ptr<EventLogWriter> writer_;
};

double D(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

TEST_F(LogExportTest, EverySamaraTypeRoundTripsExactly) {
  // Values chosen to break any lossy formatting: thirds, extremes, NaN, ±0.
  samara::force_torque_t ft{};
  ft.utime = 1'700'000'000'123'456;
  ft.receive_utime = ft.utime + 17;
  ft.sequence = -2147483647 - 1;
  ft.ft_sequence = 2147483647;
  ft.status = 3;
  ft.force[0] = 1.0 / 3.0;
  ft.force[1] = -std::numeric_limits<double>::max();
  ft.force[2] = std::numeric_limits<double>::denorm_min();
  ft.torque[0] = -0.0;
  ft.torque[1] = 1e300;
  ft.torque[2] = 2.0 / 7.0;
  ft.num_gauges = 6;
  ft.gauge_volts = {0.1, 0.2, 0.3, -0.4, 5.0, 1e-9};
  Put(channels::kForceTorque, ft, 99);
  samara::force_torque_t ft2 = ft;
  ft2.num_gauges = 0;
  ft2.gauge_volts.clear();
  Put(channels::kForceTorque, ft2);
  samara::turntable_state_t ts{1, 2, M_PI, -M_E, 0.5, 0x0F};
  Put(channels::kTurntableState, ts);
  samara::turntable_command_t tc{3, 0, 1.0 / 9.0, 0, 0, 0, {}};
  Put(channels::kTurntableCommand, tc);
  samara::power_t pw{4, 5, 6, 12.000000000000002, -0.1};
  Put(channels::kPower, pw);
  samara::supply_state_t ss{7, 8, 2, 24.5, 3.2, 24.499, 0.001, true};
  Put(channels::kSupplyState, ss);
  samara::supply_command_t sc{9, 0, 1, 12.0, 1.5, false, 0, 0, 0, {}};
  Put(channels::kSupplyCommand, sc);
  samara::tachometer_t tach{10, 11, 104.71975511965977};
  Put(channels::kTachometer, tach);
  samara::run_marker_t rm{};
  rm.utime = 12;
  rm.step = 3;
  rm.config = "w3_b30";
  rm.wing = "wing, \"A\"";
  rm.beta_deg = std::nan("");
  rm.setpoint_rate_rad_per_s = 31.4;
  rm.setpoint_voltage_V = 11.1;
  rm.phase = samara::run_marker_t::PHASE_MEASURE;
  Put(channels::kRunMarker, rm);
  samara::device_status_t ds{};
  ds.utime = 13;
  ds.device = "load_cell";
  ds.backend_uri = "sim://";
  ds.lifecycle_state = 2;
  ds.samples = 1LL << 40;
  ds.last_fault = "line one\nline two";
  Put(channels::kDeviceStatus, ds);
  samara::log_info_t li{};
  li.utime = 14;
  li.rig_file_toml = "[rig]\nname = \"x,y\"\n";
  Put(channels::kLogInfo, li);

  auto report = Export();
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->exported.size(), 10u);
  EXPECT_TRUE(report->skipped.empty());

  Table t = ReadCsv(dir_ / "out" / "SAMARA_FT.csv");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0][0], "utime");
  const std::vector<std::string> header = {
      "utime", "receive_utime", "sequence", "ft_sequence", "status", "force[0]", "force[1]",
      "force[2]", "torque[0]", "torque[1]", "torque[2]", "num_gauges", "gauge_volts[0]",
      "gauge_volts[1]", "gauge_volts[2]", "gauge_volts[3]", "gauge_volts[4]", "gauge_volts[5]"};
  EXPECT_EQ(t[0], header);
  auto r = Row(t, 1);
  EXPECT_EQ(r["utime"], "1700000000123456");  // the message's own, not the event's 99
  EXPECT_EQ(r["sequence"], "-2147483648");
  EXPECT_EQ(D(r["force[0]"]), ft.force[0]);
  EXPECT_EQ(D(r["force[1]"]), ft.force[1]);
  EXPECT_EQ(D(r["force[2]"]), ft.force[2]);
  EXPECT_TRUE(std::signbit(D(r["torque[0]"])));
  EXPECT_EQ(D(r["torque[2]"]), ft.torque[2]);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(D(r["gauge_volts[" + std::to_string(i) + "]"]), ft.gauge_volts[i]);
  auto r2 = Row(t, 2);
  EXPECT_EQ(r2["num_gauges"], "0");
  EXPECT_EQ(r2["gauge_volts[0]"], "");  // shorter rows leave cells empty
  EXPECT_EQ(r2["gauge_volts[5]"], "");

  auto ts_row = Row(ReadCsv(dir_ / "out" / "SAMARA_TURNTABLE_STATE.csv"), 1);
  EXPECT_EQ(D(ts_row["angle_rad"]), M_PI);
  EXPECT_EQ(D(ts_row["rate_rad_per_s"]), -M_E);
  EXPECT_EQ(ts_row["fault_flags"], "15");
  EXPECT_EQ(D(Row(ReadCsv(dir_ / "out" / "SAMARA_TURNTABLE_CMD.csv"), 1)["rate_rad_per_s"]), 1.0 / 9.0);
  EXPECT_EQ(D(Row(ReadCsv(dir_ / "out" / "SAMARA_POWER.csv"), 1)["voltage_V"]), 12.000000000000002);
  auto ss_row = Row(ReadCsv(dir_ / "out" / "SAMARA_SUPPLY_STATE.csv"), 1);
  EXPECT_EQ(ss_row["output_on"], "1");
  EXPECT_EQ(ss_row["channel"], "2");
  EXPECT_EQ(Row(ReadCsv(dir_ / "out" / "SAMARA_SUPPLY_CMD.csv"), 1)["output_on"], "0");
  EXPECT_EQ(D(Row(ReadCsv(dir_ / "out" / "SAMARA_TACH.csv"), 1)["omega_rad_per_s"]), 104.71975511965977);
  auto rm_row = Row(ReadCsv(dir_ / "out" / "SAMARA_RUN_MARKER.csv"), 1);
  EXPECT_EQ(rm_row["wing"], "wing, \"A\"");
  EXPECT_TRUE(std::isnan(D(rm_row["beta_deg"])));
  EXPECT_EQ(rm_row["phase"], "2");
  // Enum values by name, in a column right after the number.
  EXPECT_EQ(rm_row["phase_name"], "measure");
  const Table rm_table = ReadCsv(dir_ / "out" / "SAMARA_RUN_MARKER.csv");
  const auto phase_at = std::find(rm_table[0].begin(), rm_table[0].end(), "phase");
  ASSERT_NE(phase_at, rm_table[0].end());
  EXPECT_EQ(*(phase_at + 1), "phase_name");
  auto ds_row = Row(ReadCsv(dir_ / "out" / "SAMARA_DEVICE_STATUS.csv"), 1);
  EXPECT_EQ(ds_row["last_fault"], "line one\nline two");
  EXPECT_EQ(ds_row["samples"], "1099511627776");
  EXPECT_EQ(ds_row["lifecycle_state"], "2");
  EXPECT_EQ(ds_row["lifecycle_state_name"], "active");
  EXPECT_EQ(Row(ReadCsv(dir_ / "out" / "SAMARA_LOG_INFO.csv"), 1)["rig_file_toml"], li.rig_file_toml);
}

TEST_F(LogExportTest, NestedTypesFlattenWithIndicesAndDots) {
  auto parsed = ParseLcmSource(testing::ReadText(SAMARA_TEST_LCM_FILE), "test.lcm");
  ASSERT_TRUE(parsed.ok());
  LcmTypeRegistry types;
  ASSERT_TRUE(types.Add(*parsed).ok());
  samara_test::no_utime_t nu{};
  nu.x = 0.25;
  nu.nested.b[1] = 1.5f;
  nu.nested.label = "L";
  Put("NO_UTIME", nu, 777);
  samara_test::outer_t o{};
  o.utime = 1;
  o.n = 1;
  o.many.resize(1);
  o.many[0].label = "first";
  o.k = 1;
  o.ragged = {{5}};
  Put("OUTER", o);
  o.n = 3;
  o.many.resize(3);
  o.many[2].b[0] = 0.1f;
  o.ragged = {{1, 2, 3}};
  Put("OUTER", o);
  auto report = Export(&types);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  Table nt = ReadCsv(dir_ / "out" / "NO_UTIME.csv");
  EXPECT_EQ(nt[0], (std::vector<std::string>{"utime", "x", "nested.a", "nested.b[0]", "nested.b[1]",
                                             "nested.label"}));
  EXPECT_EQ(nt[1][0], "777");  // no utime field: the event timestamp
  EXPECT_EQ(nt[1][4], "1.5");
  Table ot = ReadCsv(dir_ / "out" / "OUTER.csv");
  ASSERT_EQ(ot.size(), 3u);
  auto h = ot[0];
  auto has = [&](const std::string& c) { return std::find(h.begin(), h.end(), c) != h.end(); };
  EXPECT_TRUE(has("many[2].b[1]"));
  EXPECT_FALSE(has("many[3].a"));
  EXPECT_TRUE(has("grid[1][2]"));
  EXPECT_TRUE(has("blob[0][1]") == false);  // m = 0 in every message
  EXPECT_TRUE(has("ragged[0][2]"));
  EXPECT_TRUE(has("names[1]"));
  auto first = Row(ot, 1);
  EXPECT_EQ(first["many[0].label"], "first");
  EXPECT_EQ(first["many[2].label"], "");
  EXPECT_EQ(first["ragged[0][0]"], "5");
  EXPECT_EQ(first["ragged[0][2]"], "");
  auto second = Row(ot, 2);
  EXPECT_EQ(std::strtof(second["many[2].b[0]"].c_str(), nullptr), 0.1f);
  EXPECT_EQ(second["ragged[0][2]"], "3");
  for (size_t i = 1; i < ot.size(); ++i) EXPECT_EQ(ot[i].size(), h.size());
}

TEST_F(LogExportTest, HostileChannelNamesStayInsideTheDirectory) {
  samara::tachometer_t m{1, 2, 3.0};
  const std::vector<std::string> names = {
      "../../escape", "/etc/passwd", "..", ".", ".hidden", "a/b", "A/B", "a_b",
      std::string("nul\0byte", 8), std::string(900, 'x'), std::string(900, 'x') + "y",
      "new\nline", "SAMARA_TACH", "samara_tach", "\xff\xfe"};
  for (const std::string& n : names) Put(n, m);
  auto report = Export();
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->exported.size(), names.size());
  std::set<std::string> files;
  for (const ChannelExport& c : report->exported) {
    fs::path p(c.file);
    EXPECT_EQ(p.parent_path(), dir_ / "out") << c.file;
    const std::string f = p.filename().string();
    EXPECT_NE(f[0], '.') << f;
    EXPECT_EQ(f.find('/'), std::string::npos);
    EXPECT_EQ(f.find('\0'), std::string::npos);
    EXPECT_LE(f.size(), 120u);
    EXPECT_TRUE(files.insert(f).second) << "collision on " << f;
    EXPECT_EQ(c.rows, 1u);
    EXPECT_TRUE(fs::is_regular_file(p));
  }
  size_t in_dir = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) in_dir += e.is_regular_file();
  EXPECT_EQ(in_dir, names.size());
  // Nothing was written beside the output directory.
  size_t beside = 0;
  for (const auto& e : fs::directory_iterator(dir_)) beside += e.path().filename() != "in.log" && e.path().filename() != "out";
  EXPECT_EQ(beside, 0u);
  EXPECT_EQ(ChannelFileStem("../x"), "_._x");
  EXPECT_EQ(ChannelFileStem(""), "_");
  EXPECT_EQ(PrintableChannel(std::string("a\nb\0", 4)), "a\\x0ab\\x00");
}

TEST_F(LogExportTest, UnknownTypesAreReportedAndSkipped) {
  const uint8_t foreign[12] = {0xde, 0xad, 0xbe, 0xef, 0, 0, 0, 1, 9, 9, 9, 9};
  ASSERT_TRUE(writer_->Write("FOREIGN", 1, foreign, sizeof foreign).ok());
  ASSERT_TRUE(writer_->Write("FOREIGN", 2, foreign, sizeof foreign).ok());
  ASSERT_TRUE(writer_->Write("TINY", 3, foreign, 3).ok());
  samara::power_t p{1, 2, 3, 4, 5};
  Put("POWER", p);
  // A known channel with a cut-short message counts it as undecodable.
  std::vector<uint8_t> b(static_cast<size_t>(p.getEncodedSize()));
  p.encode(b.data(), 0, static_cast<int>(b.size()));
  ASSERT_TRUE(writer_->Write("POWER", 4, b.data(), b.size() - 1).ok());
  auto report = Export();
  ASSERT_TRUE(report.ok());
  ASSERT_EQ(report->exported.size(), 1u);
  EXPECT_EQ(report->exported[0].rows, 1u);
  EXPECT_EQ(report->exported[0].undecodable, 1u);
  ASSERT_EQ(report->skipped.size(), 2u);
  EXPECT_EQ(report->skipped[0].channel, "FOREIGN");
  EXPECT_EQ(report->skipped[0].fingerprint, 0xdeadbeef00000001u);
  EXPECT_EQ(report->skipped[0].messages, 2u);
  EXPECT_FALSE(fs::exists(dir_ / "out" / "FOREIGN.csv"));
}

TEST_F(LogExportTest, EnumNamesForEveryValueAndUnknownOnes) {
  for (int8_t phase : {0, 1, 2, 3, 7}) {
    samara::run_marker_t rm{};
    rm.utime = 100 + phase;
    rm.phase = phase;
    Put(channels::kRunMarker, rm);
  }
  ASSERT_TRUE(Export().ok());
  const Table t = ReadCsv(dir_ / "out" / "SAMARA_RUN_MARKER.csv");
  ASSERT_EQ(t.size(), 6u);
  const std::vector<std::string> names = {"rest", "settle", "measure", "done", "unknown"};
  for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(Row(t, i + 1)["phase_name"], names[i]);
}

TEST_F(LogExportTest, LcmSelfTestIsNeitherExportedNorReported) {
  // What lcm-logger records when an LCM instance starts on the URL.
  const uint8_t self_test[] = {'l', 'c', 'm', ' ', 's', 'e', 'l', 'f', ' ', 't', 'e', 's', 't'};
  ASSERT_TRUE(writer_->Write("LCM_SELF_TEST", 1, self_test, sizeof self_test).ok());
  samara::tachometer_t m{1, 2, 3.0};
  Put(channels::kTachometer, m);
  ASSERT_TRUE(writer_->Write("LCM_SELF_TEST", 3, self_test, sizeof self_test).ok());
  auto report = Export();
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  ASSERT_EQ(report->exported.size(), 1u);
  EXPECT_EQ(report->exported[0].channel, channels::kTachometer);
  EXPECT_TRUE(report->skipped.empty());
  EXPECT_FALSE(fs::exists(dir_ / "out" / "LCM_SELF_TEST.csv"));
}

TEST_F(LogExportTest, NoCsvIsWrittenOverAnInputEvenWithOverwrite) {
  samara::tachometer_t m{1, 2, 3.0};
  Put(channels::kTachometer, m);
  ASSERT_TRUE(writer_->Close().ok());
  fs::create_directories(dir_ / "out");
  // The log sits where its own CSV would go (a hard link to it).
  fs::create_hard_link(dir_ / "in.log", dir_ / "out" / "SAMARA_TACH.csv");
  const std::vector<uint8_t> bytes = testing::ReadAll(dir_ / "in.log");
  ExportOptions o;
  o.log_path = (dir_ / "in.log").string();
  o.out_dir = (dir_ / "out").string();
  o.overwrite = true;
  auto report = ExportLog(o);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(report.status().message().find("is an input"), std::string::npos);
  EXPECT_EQ(testing::ReadAll(dir_ / "in.log"), bytes);
  // Another input named by the caller is protected the same way.
  fs::remove(dir_ / "out" / "SAMARA_TACH.csv");
  testing::WriteAll(dir_ / "rig.toml", {'x'});
  fs::create_symlink(dir_ / "rig.toml", dir_ / "out" / "SAMARA_TACH.csv");
  o.inputs = {*IdentifyFile((dir_ / "rig.toml").string())};
  EXPECT_FALSE(ExportLog(o).ok());
  EXPECT_EQ(testing::ReadAll(dir_ / "rig.toml"), std::vector<uint8_t>{'x'});
}

TEST_F(LogExportTest, ErrorsForGarbageEmptyAndExistingFiles) {
  samara::tachometer_t m{1, 2, 3.0};
  Put("T", m);
  ASSERT_TRUE(Export().ok());
  ExportOptions o;
  o.log_path = (dir_ / "in.log").string();
  o.out_dir = (dir_ / "out").string();
  auto again = ExportLog(o);
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().code(), StatusCode::kFailedPrecondition);
  o.overwrite = true;
  EXPECT_TRUE(ExportLog(o).ok());

  testing::WriteAll(dir_ / "garbage.log", std::vector<uint8_t>(5000, 'g'));
  o.log_path = (dir_ / "garbage.log").string();
  auto g = ExportLog(o);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.status().message().find("not an LCM event log"), std::string::npos);
  testing::WriteAll(dir_ / "empty.log", {});
  o.log_path = (dir_ / "empty.log").string();
  EXPECT_FALSE(ExportLog(o).ok());
  o.log_path = (dir_ / "missing.log").string();
  auto missing = ExportLog(o);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  o.log_path = (dir_ / "in.log").string();
  o.out_dir = (dir_ / "in.log").string();  // a file, not a directory
  EXPECT_FALSE(ExportLog(o).ok());
}

}  // namespace
}  // namespace samara::logio
