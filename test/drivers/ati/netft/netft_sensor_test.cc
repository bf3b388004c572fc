#include "drivers/ati/netft/netft_sensor.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <set>
#include <thread>

#include "drivers/io/net/udp_socket.h"

#include "drivers/ati/common/units.h"
#include "test/emulators/netft/netft_emulator.h"

namespace samara::drivers::netft {
namespace {

using emulators::NetFtEmulator;
using emulators::NetFtEmulatorOptions;
using emulators::NetFtFaults;
using namespace std::chrono_literals;

// A box configured in lbf and lbf·in with counts that are far from 1e6, so
// a driver that hard-codes 1e6 or assumes SI is wrong by orders of magnitude.
NetFtEmulatorOptions ImperialBox() {
  NetFtEmulatorOptions o;
  o.calinfo.force_units = 1;   // lbf
  o.calinfo.torque_units = 1;  // lbf·in
  o.calinfo.counts_per_force = 2500;
  o.calinfo.counts_per_torque = 400;
  o.wrench = {1.5, -2.0, 10.0, 0.25, -0.5, 1.0};  // lbf, lbf·in
  return o;
}

std::unique_ptr<NetFtEmulator> StartEmulator(const NetFtEmulatorOptions& o) {
  auto e = NetFtEmulator::Start(o);
  EXPECT_TRUE(e.ok()) << e.status().ToString();
  return e.ok() ? std::move(*e) : nullptr;
}

toml::table Settings(const NetFtEmulator& e, toml::table extra = {}) {
  toml::table t{{"tcp_port", e.tcp_port()}, {"http_port", e.http_port()}, {"timeout_ms", 500}};
  for (auto&& [k, v] : extra) t.insert_or_assign(k, v);
  return t;
}

std::unique_ptr<NetFtSensor> MakeSensor(const NetFtEmulator& e, toml::table extra = {}) {
  auto s = CreateNetFtSensor(e.rdt_uri(), Settings(e, std::move(extra)));
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  if (!s.ok()) return nullptr;
  return std::unique_ptr<NetFtSensor>(static_cast<NetFtSensor*>(s->release()));
}

// Reads until `n` samples are collected or a read fails; returns the last status.
Status ReadAtLeast(NetFtSensor& s, size_t n, std::vector<ForceTorqueSample>* out) {
  const auto give_up = std::chrono::steady_clock::now() + 5s;
  while (out->size() < n && std::chrono::steady_clock::now() < give_up) {
    Status st = s.Read(300ms, out);
    if (!st.ok()) return st;
  }
  return out->size() >= n ? Status::Ok() : DeadlineExceededError("test: too few samples");
}

void ExpectWrench(const ForceTorqueSample& s, const std::array<double, 6>& expected, double tol) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.force_N[k], expected[k], tol) << "F"
                                                << "xyz"[k];
    EXPECT_NEAR(s.torque_Nm[k], expected[k + 3], tol) << "T"
                                                      << "xyz"[k];
  }
}

std::array<double, 6> ImperialToSi(const std::array<double, 6>& w) {
  return {w[0] * ati::kNewtonsPerLbf,        w[1] * ati::kNewtonsPerLbf,
          w[2] * ati::kNewtonsPerLbf,        w[3] * ati::kNewtonMetresPerLbfIn,
          w[4] * ati::kNewtonMetresPerLbfIn, w[5] * ati::kNewtonMetresPerLbfIn};
}

TEST(NetFtSensorTest, TcpCalInfoScalesNonSiUnitsAndCountsNotOneMillion) {
  auto emu = StartEmulator(ImperialBox());
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s);
  ASSERT_TRUE(s->Configure().ok()) << s->last_fault().ToString();
  EXPECT_EQ(s->scaling().counts_per_force, 2500);
  EXPECT_EQ(s->scaling().counts_per_torque, 400);
  ASSERT_TRUE(s->Start().ok());
  ASSERT_TRUE(emu->WaitForCommands(RdtCommand::kStartRealtime, 1, 1s));
  EXPECT_EQ(emu->last_sample_count(), 0u);
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 20, &got).ok());
  for (const auto& sample : got) ExpectWrench(sample, ImperialToSi(ImperialBox().wrench), 1e-9);
  // Consecutive sequences, nothing lost on loopback, times filled.
  for (size_t i = 1; i < got.size(); ++i) EXPECT_EQ(got[i].sequence, got[i - 1].sequence + 1);
  EXPECT_EQ(got[0].sequence, 1u);
  EXPECT_GT(got[0].time.receive_utime, 0);
  EXPECT_EQ(s->counters().dropped, 0u);
  EXPECT_EQ(s->counters().samples, got.size());
  ASSERT_TRUE(s->Stop().ok());
  EXPECT_TRUE(emu->WaitForCommands(RdtCommand::kStop, 1, 1s));
  EXPECT_EQ(s->state(), LifecycleState::kConfigured);
}

TEST(NetFtSensorTest, XmlSourceWithNewtonMillimetres) {
  NetFtEmulatorOptions o;
  o.calinfo.force_units = 2;   // N
  o.calinfo.torque_units = 4;  // N·mm
  o.calinfo.counts_per_force = 50000;
  o.calinfo.counts_per_torque = 1000;
  o.wrench = {4.0, 5.0, -6.0, 120.0, -250.0, 30.0};  // N, N·mm
  o.rate_hz = 1500;
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu, toml::table{{"calinfo_source", "xml"}});
  ASSERT_TRUE(s->Configure().ok()) << s->last_fault().ToString();
  EXPECT_EQ(s->scaling().counts_per_force, 50000);
  EXPECT_EQ(s->scaling().rdt_rate_hz, 1500);
  EXPECT_EQ(s->scaling().torque_unit_name, "N-mm");
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 5, &got).ok());
  ExpectWrench(got.back(), {4.0, 5.0, -6.0, 0.120, -0.250, 0.030}, 1e-9);
}

TEST(NetFtSensorTest, RigFileOverridesTheBoxCounts) {
  auto emu = StartEmulator(ImperialBox());
  ASSERT_TRUE(emu);
  // The box says 2500 counts/lbf; the rig file says 5000 counts/N.
  auto s = MakeSensor(*emu, toml::table{{"counts_per_force", 5000}, {"force_units", "N"}});
  ASSERT_TRUE(s->Configure().ok());
  EXPECT_EQ(s->scaling().counts_per_force, 5000);
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 3, &got).ok());
  EXPECT_NEAR(got.back().force_N[2], 10.0 * 2500 / 5000, 1e-9);
  EXPECT_NEAR(got.back().torque_Nm[2], 1.0 * ati::kNewtonMetresPerLbfIn, 1e-9);

  // calinfo_source = "settings" never asks the box.
  auto t = MakeSensor(*emu, toml::table{{"calinfo_source", "settings"},
                                        {"counts_per_force", 2500},
                                        {"counts_per_torque", 400},
                                        {"force_units", "lbf"},
                                        {"torque_units", "lbf-in"},
                                        {"tcp_port", 1}});
  ASSERT_TRUE(t->Configure().ok()) << t->last_fault().ToString();
}

TEST(NetFtSensorTest, BufferedStreamingDeliversEveryRecordWithSpreadTimes) {
  NetFtEmulatorOptions o = ImperialBox();
  o.records_per_datagram = 5;
  o.rate_hz = 2000;
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu, toml::table{{"streaming", "buffered"}, {"rdt_rate_hz", 2000}});
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  ASSERT_TRUE(emu->WaitForCommands(RdtCommand::kStartBuffered, 1, 1s));
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 40, &got).ok());
  EXPECT_EQ(got.size() % 5, 0u);
  for (size_t i = 1; i < got.size(); ++i) EXPECT_EQ(got[i].sequence, got[i - 1].sequence + 1);
  // Within a datagram the sample times step by 1/2000 s.
  EXPECT_EQ(got[0].time.receive_utime, got[4].time.receive_utime);
  EXPECT_EQ(got[4].time.sample_utime - got[0].time.sample_utime, 2000);
  EXPECT_EQ(got[4].time.sample_utime, got[4].time.receive_utime);
  EXPECT_EQ(s->netft_counters().datagrams * 5, got.size());
}

TEST(NetFtSensorTest, DroppedPacketsAreCounted) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.drop = {5, 6, 20};
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 30, &got).ok());
  EXPECT_EQ(s->counters().dropped, 3u);
  std::set<uint32_t> seen;
  for (const auto& g : got) seen.insert(g.sequence);
  EXPECT_FALSE(seen.count(5) || seen.count(6) || seen.count(20));
}

TEST(NetFtSensorTest, ReorderedAndDuplicatedPacketsAreNotDrops) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.swap_next = {10, 17};
  o.faults.duplicate = {12};
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 30, &got).ok());
  EXPECT_EQ(s->counters().dropped, 0u);
  EXPECT_EQ(s->netft_counters().reordered, 2u);
  EXPECT_EQ(s->netft_counters().duplicates, 1u);
  std::multiset<uint32_t> seen;
  for (const auto& g : got) seen.insert(g.sequence);
  for (uint32_t q = 1; q <= 25; ++q) EXPECT_EQ(seen.count(q), 1u) << q;
  // The late record is delivered where it arrived: 11 before 10.
  auto pos = [&](uint32_t q) {
    return std::find_if(got.begin(), got.end(), [&](auto& g) { return g.sequence == q; });
  };
  EXPECT_LT(pos(11), pos(10));
}

TEST(NetFtSensorTest, GarbageDatagramsAreCountedAndSkipped) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.garbage_after = {4, 9};
  o.faults.garbage_bytes = 37;
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 20, &got).ok());
  EXPECT_EQ(s->counters().malformed, 2u);
  EXPECT_EQ(s->counters().dropped, 0u);
  EXPECT_EQ(s->state(), LifecycleState::kActive);
  for (const auto& g : got) ExpectWrench(g, ImperialToSi(ImperialBox().wrench), 1e-9);
}

TEST(NetFtSensorTest, SequenceWrapNearTwoToTheThirtyTwo) {
  NetFtEmulatorOptions o = ImperialBox();
  o.first_sequence = 0xFFFFFFF0u;
  o.faults.drop = {0xFFFFFFFFu, 1u};  // one loss each side of the wrap
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 30, &got).ok());
  EXPECT_EQ(s->counters().dropped, 2u);
  EXPECT_EQ(s->netft_counters().restarts, 0u);
  EXPECT_EQ(got.front().sequence, 0xFFFFFFF0u);
  bool wrapped = false;
  for (const auto& g : got) wrapped = wrapped || g.sequence == 0u;
  EXPECT_TRUE(wrapped);
}

TEST(NetFtSensorTest, SeriousStatusFaultsTheDeviceByName) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.status_from = 15;
  o.faults.status = 0x80020000u;  // error summary + saturation
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  Status st = ReadAtLeast(*s, 100, &got);
  EXPECT_EQ(st.code(), StatusCode::kUnavailable);
  EXPECT_NE(st.message().find("saturation or A/D error"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("rdt_sequence 15"), std::string::npos) << st.message();
  EXPECT_EQ(s->state(), LifecycleState::kFault);
  EXPECT_EQ(s->last_fault().message(), st.message());
  // Data received before (and the faulty record itself) is kept.
  ASSERT_GE(got.size(), 15u);
  EXPECT_EQ(got[13].status, 0u);
  EXPECT_EQ(got[14].status, 0x80020000u);
  // The fault stopped the stream.
  EXPECT_TRUE(emu->WaitForCommands(RdtCommand::kStop, 1, 1s));
}

TEST(NetFtSensorTest, MonitorConditionWarningIsOnlyCounted) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.status_from = 3;
  o.faults.status = 0x80010000u;
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 20, &got).ok());
  EXPECT_EQ(s->state(), LifecycleState::kActive);
  EXPECT_GE(s->netft_counters().monitor_warnings, 18u);
  EXPECT_EQ(got.back().status, 0x80010000u);
}

TEST(NetFtSensorTest, SilentBoxGivesDeadlineExceeded) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.silent_after = 10;
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 10, &got).ok());
  const auto t0 = std::chrono::steady_clock::now();
  Status st = s->Read(100ms, &got);
  EXPECT_EQ(st.code(), StatusCode::kDeadlineExceeded) << st.ToString();
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 95ms);
  EXPECT_EQ(s->counters().timeouts, 1u);
  EXPECT_EQ(got.size(), 10u);
}

TEST(NetFtSensorTest, OverRatingFaultsNamingTheAxis) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.override_from = 8;
  o.faults.override_counts = {0, 0, 2500 * 60, 0, 0, 0};  // Fz = 60 lbf ≈ 267 N
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu, toml::table{{"max_force_N", 250.0}, {"max_torque_Nm", 3.0}});
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  Status st = ReadAtLeast(*s, 100, &got);
  EXPECT_EQ(st.code(), StatusCode::kOutOfRange);
  EXPECT_NE(st.message().find("Fz"), std::string::npos) << st.message();
  EXPECT_EQ(s->state(), LifecycleState::kFault);
}

TEST(NetFtSensorTest, BiasZeroesTheBoxOutput) {
  auto emu = StartEmulator(ImperialBox());
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  EXPECT_EQ(s->Bias().code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 3, &got).ok());
  ASSERT_TRUE(s->Bias().ok());
  ASSERT_TRUE(emu->WaitForCommands(RdtCommand::kSetSoftwareBias, 1, 1s));
  // Skip records already in flight before the bias took effect.
  std::vector<ForceTorqueSample> after;
  std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(s->Read(300ms, &after).ok());
  after.clear();
  ASSERT_TRUE(ReadAtLeast(*s, 5, &after).ok());
  ExpectWrench(after.back(), {0, 0, 0, 0, 0, 0}, 1e-12);
}

TEST(NetFtSensorTest, ToolTransformRotatesAndMovesTheMomentCentre) {
  NetFtEmulatorOptions o;
  o.calinfo.counts_per_force = 1000;
  o.calinfo.counts_per_torque = 1000;
  o.wrench = {1.0, 0.0, 2.0, 0.0, 0.0, 0.0};  // N, N·m
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  // Tool origin 0.1 m along sensor z, tool axes turned 90° about z.
  toml::table tool{{"dz", 0.1}, {"rz", 90.0}};
  auto s = MakeSensor(*emu, toml::table{{"tool_transform", tool}});
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 3, &got).ok());
  // T about the tool origin = T − d × F = −(0,0,0.1) × (1,0,2) = (0, −0.1, 0).
  // Tool x = sensor y, tool y = −sensor x: F_tool = (0, −1, 2), T_tool = (−0.1, 0, 0).
  ExpectWrench(got.back(), {0.0, -1.0, 2.0, -0.1, 0.0, 0.0}, 1e-9);
}

TEST(NetFtSensorTest, ConfigurationFailuresHaveSpecificCodes) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.truncate_calinfo = 10;
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto truncated = MakeSensor(*emu, toml::table{{"timeout_ms", 100}});
  Status st = truncated->Configure();
  EXPECT_TRUE(st.code() == StatusCode::kUnavailable || st.code() == StatusCode::kDeadlineExceeded)
      << st.ToString();
  EXPECT_NE(st.message().find("READCALINFO"), std::string::npos);
  EXPECT_EQ(truncated->state(), LifecycleState::kFault);

  NetFtFaults f;
  f.http_404 = true;
  emu->SetFaults(f);
  auto http = MakeSensor(*emu, toml::table{{"calinfo_source", "xml"}});
  EXPECT_EQ(http->Configure().code(), StatusCode::kNotFound);

  f = {};
  f.xml_override = "<netft><cfgcpf>1</cfgcpf>";
  emu->SetFaults(f);
  auto xml = MakeSensor(*emu, toml::table{{"calinfo_source", "xml"}});
  st = xml->Configure();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(st.message().find("netftapi2.xml?index=0:1:"), std::string::npos) << st.message();

  // Nothing listens on the TCP port.
  uint16_t dead;
  {
    auto l = io::TcpListener::Listen("127.0.0.1", 0);
    ASSERT_TRUE(l.ok());
    dead = l->local_port();
  }
  auto refused = MakeSensor(*emu, toml::table{{"tcp_port", dead}});
  EXPECT_EQ(refused->Configure().code(), StatusCode::kUnavailable);
}

TEST(NetFtSensorTest, StartStopRestartAndBoxThatVanishes) {
  auto emu = StartEmulator(ImperialBox());
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu);
  ASSERT_TRUE(s->Configure().ok());
  std::vector<ForceTorqueSample> got;
  EXPECT_EQ(s->Read(10ms, &got).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(s->Start().ok());
  ASSERT_TRUE(ReadAtLeast(*s, 5, &got).ok());
  ASSERT_TRUE(s->Stop().ok());
  ASSERT_TRUE(s->Stop().ok());  // idempotent
  ASSERT_TRUE(emu->WaitForCommands(RdtCommand::kStop, 2, 1s));
  ASSERT_TRUE(s->Start().ok());
  got.clear();
  ASSERT_TRUE(ReadAtLeast(*s, 5, &got).ok());
  // The box disappears: the read fails with a specific code, never hangs.
  emu.reset();
  Status st;
  for (int i = 0; i < 5 && st.ok(); ++i) st = s->Read(50ms, &got);
  EXPECT_TRUE(st.code() == StatusCode::kUnavailable || st.code() == StatusCode::kDeadlineExceeded)
      << st.ToString();
}

// Configuration 0 says 1e6 counts/N and N·m; the active one (2) says 2500
// counts/lbf and 400 counts/lbf·in: a plain /netftapi2.xml would scale the
// stream by configuration 0 and be wrong by orders of magnitude.
NetFtEmulatorOptions ThreeConfigurations() {
  NetFtEmulatorOptions o = ImperialBox();
  drivers::netft::CalInfo si;
  si.force_units = 2;
  si.torque_units = 3;
  si.counts_per_force = 1000000;
  si.counts_per_torque = 1000000;
  drivers::netft::CalInfo n_mm = si;
  n_mm.torque_units = 4;
  o.configurations = {si, n_mm, ImperialBox().calinfo};
  o.active_configuration = 2;
  return o;
}

TEST(NetFtSensorTest, XmlScalingComesFromTheActiveConfiguration) {
  auto emu = StartEmulator(ThreeConfigurations());
  ASSERT_TRUE(emu);
  EXPECT_NE(emu->Xml(0).find("<cfgcpf>1000000</cfgcpf>"), std::string::npos);
  auto s = MakeSensor(*emu, toml::table{{"calinfo_source", "xml"}});
  ASSERT_TRUE(s->Configure().ok()) << s->last_fault().ToString();
  EXPECT_EQ(s->scaling().configuration, 2);
  EXPECT_EQ(s->scaling().configuration_name, "config 2");
  EXPECT_EQ(s->scaling().counts_per_force, 2500);
  EXPECT_EQ(s->scaling().force_unit_name, "lbf");
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 5, &got).ok());
  ExpectWrench(got.back(), ImperialToSi(ImperialBox().wrench), 1e-9);
  // The doctor's reading of the same pages.
  auto active = ReadActiveConfiguration("127.0.0.1", emu->http_port(), 500ms);
  ASSERT_TRUE(active.ok()) << active.status().ToString();
  EXPECT_EQ(active->configuration, 2);
}

TEST(NetFtSensorTest, LostStartCommandsAreResentUntilRecordsCome) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.lose_start_commands = 2;
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu, toml::table{{"start_timeout_ms", 20}});
  ASSERT_TRUE(s->Configure().ok());
  ASSERT_TRUE(s->Start().ok()) << s->last_fault().ToString();
  EXPECT_EQ(emu->lost_start_commands(), 2);
  EXPECT_EQ(s->netft_counters().last_start_attempts, 3);
  EXPECT_EQ(s->netft_counters().start_resends, 2u);
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 10, &got).ok());
  // The record that answered the start is delivered, not dropped.
  EXPECT_EQ(got.front().sequence, 1u);
  EXPECT_EQ(s->counters().dropped, 0u);

  // More losses than attempts: the start fails, saying how many were sent.
  NetFtFaults lossy;
  lossy.lose_start_commands = 100;
  emu->SetFaults(lossy);
  auto t = MakeSensor(*emu, toml::table{{"start_timeout_ms", 5}, {"start_attempts", 3}});
  ASSERT_TRUE(t->Configure().ok());
  Status st = t->Start();
  EXPECT_EQ(st.code(), StatusCode::kUnavailable) << st.ToString();
  EXPECT_NE(st.message().find("no RDT record after 3 start commands"), std::string::npos)
      << st.message();
  EXPECT_EQ(t->netft_counters().last_start_attempts, 3);
}

TEST(NetFtSensorTest, TheClientPortSurvivesAReconfigure) {
  NetFtEmulatorOptions o = ImperialBox();
  o.faults.sticky_client = true;  // as boxes in the field
  auto emu = StartEmulator(o);
  ASSERT_TRUE(emu);
  auto s = MakeSensor(*emu, toml::table{{"start_timeout_ms", 50}, {"start_attempts", 2}});
  ASSERT_TRUE(s->Configure().ok());
  const uint16_t port = s->local_port();
  ASSERT_NE(port, 0);
  ASSERT_TRUE(s->Start().ok());
  std::vector<ForceTorqueSample> got;
  ASSERT_TRUE(ReadAtLeast(*s, 5, &got).ok());
  // A fault, a reset and a new configure: the box only streams to the port
  // it knows, so the client must still be there.
  s->Fault(UnavailableError("test: a fault"));
  ASSERT_TRUE(s->Reset().ok());
  ASSERT_TRUE(s->Configure().ok());
  EXPECT_EQ(s->local_port(), port);
  ASSERT_TRUE(s->Start().ok()) << s->last_fault().ToString();
  got.clear();
  ASSERT_TRUE(ReadAtLeast(*s, 5, &got).ok());

  // A second client on another port gets nothing from this box: what a
  // rebinding driver would meet.
  auto other = MakeSensor(*emu, toml::table{{"start_timeout_ms", 20}, {"start_attempts", 2}});
  ASSERT_TRUE(other->Configure().ok());
  EXPECT_NE(other->local_port(), port);
  EXPECT_EQ(other->Start().code(), StatusCode::kUnavailable);

  // A fixed local port may be asked for.
  auto fixed = ParseNetFtConfig("netft://127.0.0.1", toml::table{{"local_port", 40123}});
  ASSERT_TRUE(fixed.ok());
  EXPECT_EQ(fixed->local_port, 40123);
}

TEST(NetFtConfigTest, UriAndSettingsAreChecked) {
  toml::table empty;
  auto ok = ParseNetFtConfig("netft://192.168.1.1", empty);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->rdt_port, 49152);
  EXPECT_EQ(ok->tcp_port, 49151);
  EXPECT_EQ(ok->http_port, 80);
  EXPECT_EQ(ok->calinfo_source, CalInfoSource::kTcp);
  EXPECT_EQ(ParseNetFtConfig("netft://h:5000", empty)->rdt_port, 5000);
  EXPECT_EQ(ParseNetFtConfig("udp://h", empty).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseNetFtConfig("netft://h/x", empty).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseNetFtConfig("netft://h:0", empty).status().code(), StatusCode::kInvalidArgument);
  auto typo = ParseNetFtConfig("netft://h", toml::table{{"count_per_force", 1}});
  EXPECT_EQ(typo.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(typo.status().message().find("count_per_force"), std::string::npos);
  EXPECT_FALSE(ParseNetFtConfig("netft://h", toml::table{{"streaming", "fast"}}).ok());
  EXPECT_FALSE(ParseNetFtConfig("netft://h", toml::table{{"calinfo_source", "settings"}}).ok());
  EXPECT_FALSE(ParseNetFtConfig("netft://h", toml::table{{"force_units", "stone"}}).ok());
  EXPECT_FALSE(ParseNetFtConfig("netft://h", toml::table{{"counts_per_force", -5}}).ok());
  EXPECT_FALSE(ParseNetFtConfig("netft://h", toml::table{{"counts_per_force", "1e6"}}).ok());
  EXPECT_FALSE(
      ParseNetFtConfig("netft://h", toml::table{{"tool_transform", toml::table{{"dq", 1}}}}).ok());
  EXPECT_FALSE(ParseNetFtConfig("netft://h", toml::table{{"start_attempts", 0}}).ok());
  EXPECT_FALSE(ParseNetFtConfig("netft://h?x=1", empty).ok());
}

// The box's own address and RDT port send garbage at full speed (what a
// spoofed or broken sender looks like to a connected socket) and never a
// record: the start and every read still end within their timeouts.
TEST(NetFtSensorTest, AFloodOfGarbageFromTheBoxPortCannotHoldARead) {
  auto box = io::UdpSocket::Bind("127.0.0.1", 0);
  ASSERT_TRUE(box.ok()) << box.status().ToString();
  const uint16_t rdt_port = box->local_port();
  auto created = CreateNetFtSensor(
      fmt::format("netft://127.0.0.1:{}", rdt_port),
      toml::table{{"calinfo_source", "settings"}, {"counts_per_force", 1000000},
                  {"counts_per_torque", 1000000}, {"force_units", "N"}, {"torque_units", "N-m"},
                  {"timeout_ms", 300}, {"start_timeout_ms", 50}, {"start_attempts", 2},
                  // A deep queue (as far as net.core.rmem_max allows), kept
                  // full by the flood: it never runs dry while the reader
                  // drains it.
                  {"receive_buffer_bytes", 8 << 20}});
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  std::unique_ptr<NetFtSensor> s(static_cast<NetFtSensor*>(created->release()));
  ASSERT_TRUE(s->Configure().ok());
  const uint16_t client_port = s->local_port();
  std::atomic<bool> stop{false};
  std::atomic<uint64_t> sent{0};
  std::vector<std::thread> flood;
  for (int i = 0; i < 3; ++i) {
    flood.emplace_back([&] {
      const uint8_t junk[13] = {'n', 'o', 't', ' ', 'a', ' ', 'r', 'e', 'c', 'o', 'r', 'd', '!'};
      const io::Endpoint to{"127.0.0.1", client_port};
      const auto cap = std::chrono::steady_clock::now() + 45s;
      while (!stop && std::chrono::steady_clock::now() < cap) {
        if (box->SendTo(junk, to).ok()) ++sent;
      }
    });
  }
  // The flood is under way before the start, so that the start's drain of
  // stale datagrams meets it too.
  const auto flooding_by = std::chrono::steady_clock::now() + 5s;
  while (sent < 1000 && std::chrono::steady_clock::now() < flooding_by) {
    std::this_thread::sleep_for(1ms);
  }
  double start_s = 0, worst_s = 0;
  // At the lowest priority, as on a host loaded by the flood itself: the
  // flood outpaces the reader, so the queue never runs dry and only the
  // reader's own deadline can end a read.
  std::thread reader([&] {
    (void)::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
    const auto t_start = std::chrono::steady_clock::now();
    Status started = s->Start();
    start_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    // Generous: the reader runs at nice 19 among full-speed flooders, on a
    // machine that may be loaded by other tests too; the flood runs 45 s.
    EXPECT_LT(start_s, 10.0) << "the start was held by the flood";
    if (!started.ok()) {
      ADD_FAILURE() << "garbage answered the start, so the start should succeed: "
                    << started.ToString();
      return;
    }
    for (int i = 0; i < 5; ++i) {
      std::vector<ForceTorqueSample> out;
      const auto t0 = std::chrono::steady_clock::now();
      Status st = s->Read(300ms, &out);
      const double took =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      worst_s = std::max(worst_s, took);
      EXPECT_EQ(st.code(), StatusCode::kDeadlineExceeded) << st.ToString();
      EXPECT_TRUE(out.empty());
      EXPECT_LT(took, 0.3 + 10.0) << "read " << i << " was held by the flood";
    }
    EXPECT_GT(s->counters().malformed, 0u);
  });
  reader.join();
  stop = true;
  for (std::thread& t : flood) t.join();
  EXPECT_GT(sent.load(), 0u);
  std::printf("flood: %llu datagrams; start %.3f s, worst read %.3f s for a 300 ms timeout\n",
              static_cast<unsigned long long>(sent.load()), start_s, worst_s);
}

}  // namespace
}  // namespace samara::drivers::netft
