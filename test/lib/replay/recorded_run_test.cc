#include "lib/replay/recorded_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "samara_legacy/run_marker_t.hpp"
#include "samara_legacy_v2/run_marker_t.hpp"
#include "test/lib/logio/test_util.h"
#include "test/lib/reduction/synthetic_run.h"
#include "test/lib/replay/log_writer.h"

namespace samara::replay {
namespace {

namespace fs = std::filesystem;
using reduction::testing::kNaN;
using reduction::testing::kSecond;
using reduction::testing::kT0;
using reduction::testing::MakeRun;
using reduction::testing::Spec;
using reduction::testing::Step;
using reduction::testing::Truth;
using testing::EventsOf;
using testing::Merge;
using testing::WriteLog;

Spec AllStreams(uint64_t seed = 3) {
  Spec s;
  s.kind = "prop";
  s.config = "prop_pair";
  s.wing = "prop20";
  s.steps = {{10, kNaN}, {20, 1.5}};
  s.with_power = s.with_supply = s.with_tach = true;
  s.force_noise_N = 0.01;
  s.torque_noise_Nm = 1e-3;
  s.rate_noise = 1e-3;
  s.power_noise = 0.01;
  s.tach_noise = 10;
  s.seed = seed;
  s.truth = [](const Step& st) {
    Truth t;
    t.wrench = {0.1, 0.2, 0.3, 0.01, 0.02, 0.03};
    t.voltage_V = std::isfinite(st.voltage_V) ? st.voltage_V : 0.0;
    t.current_A = 0.5;
    t.rotor_rad_per_s = 1500;
    return t;
  };
  return s;
}

class RecordedRunTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = logio::testing::MakeTempDir("recordedrun"); }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  std::string Path(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(RecordedRunTest, FastDecodersMatchTheLcmGenTypes) {
  EXPECT_TRUE(FastDecodersMatchLcmTypes());
}

TEST_F(RecordedRunTest, EveryStreamComesBackExactlyAsEncoded) {
  Spec spec = AllStreams();
  spec.session_id = 0x1234abcd;
  auto made = MakeRun(spec);
  // Sequence counters past 2^31 (read as unsigned), as a long-running RDT stream has.
  for (auto& w : made.series.wrench) w.sequence += 0xFFFFFF00ll;
  auto session = testing::Session(spec.session_id, "sim_prop", testing::SimRig("sim_prop", "prop"));
  WriteLog(Path("run.lcm"), EventsOf(made.series, {&session}));
  for (auto& w : made.series.wrench) w.sequence = static_cast<uint32_t>(w.sequence);

  auto log = ReadRecordedLog(Path("run.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  ASSERT_EQ(log->runs.size(), 1u);
  const RecordedRun& run = log->runs[0];
  const reduction::RunSeries& s = run.series;
  ASSERT_EQ(s.wrench.size(), made.series.wrench.size());
  for (size_t i = 0; i < s.wrench.size(); ++i) {
    ASSERT_EQ(s.wrench[i].utime, made.series.wrench[i].utime);
    ASSERT_EQ(s.wrench[i].wrench, made.series.wrench[i].wrench);
    ASSERT_EQ(s.wrench[i].sequence, made.series.wrench[i].sequence);
  }
  ASSERT_EQ(s.rate.size(), made.series.rate.size());
  EXPECT_EQ(s.rate[77].rate_rad_per_s, made.series.rate[77].rate_rad_per_s);
  ASSERT_EQ(s.power.size(), made.series.power.size());
  EXPECT_EQ(s.power[40].voltage_V, made.series.power[40].voltage_V);
  EXPECT_EQ(s.power[40].current_A, made.series.power[40].current_A);
  EXPECT_EQ(s.power[40].sequence, 40);
  ASSERT_EQ(s.supply.size(), made.series.supply.size());
  EXPECT_EQ(s.supply[11].channel, made.series.supply[11].channel);
  EXPECT_EQ(s.supply[10].voltage_V, made.series.supply[10].voltage_V);
  ASSERT_EQ(s.tach.size(), made.series.tach.size());
  EXPECT_EQ(s.tach[5].value, made.series.tach[5].value);
  ASSERT_EQ(s.markers.size(), made.series.markers.size());
  EXPECT_EQ(s.markers[3].phase, reduction::Phase::kSettle);
  EXPECT_EQ(s.markers[3].setpoint_voltage_V, 1.5);
  EXPECT_EQ(s.markers[3].planned_duration_s, 1.0);
  EXPECT_EQ(s.markers[3].planned_steps, 2);
  EXPECT_EQ(run.kind, "prop");
  EXPECT_EQ(run.config, "prop_pair");
  EXPECT_EQ(run.session_id, 0x1234abcd);
  ASSERT_GE(run.session, 0);
  EXPECT_EQ(log->sessions[run.session].hostname, "bench1");
  EXPECT_EQ(run.rig_toml, testing::SimRig("sim_prop", "prop"));
  EXPECT_NE(run.rig_source.find("session_info_t"), std::string::npos);
  EXPECT_FALSE(run.legacy_markers);
  EXPECT_TRUE(log->notes.empty()) << log->notes.front();
}

TEST_F(RecordedRunTest, SamplesArePutInSampleTimeOrder) {
  auto made = MakeRun(AllStreams());
  auto events = EventsOf(made.series);
  // A logger that received the load cell in bursts: swap neighbours.
  for (size_t i = 0; i + 1 < events.size(); i += 7) std::swap(events[i], events[i + 1]);
  WriteLog(Path("shuffled.lcm"), events);
  auto log = ReadRecordedLog(Path("shuffled.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  const auto& s = log->runs[0].series;
  EXPECT_TRUE(std::is_sorted(s.wrench.begin(), s.wrench.end(),
                             [](const auto& a, const auto& b) { return a.utime < b.utime; }));
  EXPECT_TRUE(std::is_sorted(s.markers.begin(), s.markers.end(),
                             [](const auto& a, const auto& b) { return a.utime < b.utime; }));
  EXPECT_EQ(s.wrench.size(), made.series.wrench.size());
}

// Issue 13 §3: two rigs on one URL; `samara log` mixes both.
TEST_F(RecordedRunTest, TwoSessionsInterleavedAreRefusedNamingBoth) {
  Spec a = AllStreams(1), b = AllStreams(2);
  a.session_id = 0x0a0a0a0a0a0a0a0a;
  b.session_id = 0x0b0b0b0b0b0b0b0b;
  auto ra = MakeRun(a), rb = MakeRun(b);
  auto sa = testing::Session(a.session_id, "sim_wing", testing::SimRig("sim_wing"), "bench1", 100);
  auto sb = testing::Session(b.session_id, "sim_hil", testing::SimRig("sim_hil"), "bench2", 200);
  WriteLog(Path("two.lcm"),
           Merge(EventsOf(ra.series, {&sa, 300}), EventsOf(rb.series, {&sb, 700})));
  auto log = ReadRecordedLog(Path("two.lcm"));
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.status().code(), StatusCode::kFailedPrecondition);
  const std::string& m = log.status().message();
  EXPECT_NE(m.find("two sources"), std::string::npos) << m;
  EXPECT_NE(m.find("0a0a0a0a0a0a0a0a"), std::string::npos) << m;
  EXPECT_NE(m.find("0b0b0b0b0b0b0b0b"), std::string::npos) << m;
  EXPECT_NE(m.find("'sim_wing' on host bench1, pid 100"), std::string::npos) << m;
  EXPECT_NE(m.find("'sim_hil' on host bench2, pid 200"), std::string::npos) << m;
}

// A foreign publisher injects run markers of a session it never announces,
// inside the rig's session: they are left out, said so in the notes, and
// the rig's run reads as it was recorded.
TEST_F(RecordedRunTest, ForeignMarkersOfAnUnannouncedSessionAreLeftOutAndNoted) {
  Spec a = AllStreams(1), b = AllStreams(2);
  a.session_id = 0x0a0a;
  b.session_id = 0x0bad;
  b.config = "forged";
  auto ra = MakeRun(a), rb = MakeRun(b);
  reduction::RunSeries markers_only;
  markers_only.markers = rb.series.markers;
  for (auto& m : markers_only.markers) m.utime += 1500;
  auto sa = testing::Session(a.session_id, "sim_wing", testing::SimRig("sim_wing"), "bench1", 100);
  WriteLog(Path("injected.lcm"), Merge(EventsOf(ra.series, {&sa}), EventsOf(markers_only)));
  auto log = ReadRecordedLog(Path("injected.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  ASSERT_EQ(log->runs.size(), 1u);
  EXPECT_EQ(log->runs[0].series.markers.size(), ra.series.markers.size());
  for (const auto& m : log->runs[0].series.markers) EXPECT_NE(m.config, "forged");
  ASSERT_EQ(log->sessions.size(), 1u);
  EXPECT_EQ(log->sessions[0].session_id, 0x0a0a);
  bool noted = false;
  for (const std::string& n : log->notes)
    noted = noted || (n.find("0000000000000bad") != std::string::npos &&
                      n.find("foreign") != std::string::npos);
  EXPECT_TRUE(noted);
}

// Markers that carry no session (an older drive): the same steps twice.
TEST_F(RecordedRunTest, IdenticalStepsFromAnUnknownSecondSourceAreRefused) {
  auto ra = MakeRun(AllStreams(1));
  auto rb = MakeRun(AllStreams(2));
  for (auto& m : rb.series.markers) m.utime += 1500;  // started 1.5 ms later
  WriteLog(Path("two.lcm"), Merge(EventsOf(ra.series), EventsOf(rb.series)));
  auto log = ReadRecordedLog(Path("two.lcm"));
  ASSERT_FALSE(log.ok());
  EXPECT_EQ(log.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(log.status().message().find("two sources interleave"), std::string::npos)
      << log.status().message();
  EXPECT_NE(log.status().message().find("without a session id"), std::string::npos)
      << log.status().message();
}

TEST_F(RecordedRunTest, MarkersWithoutSessionInsideAnotherSessionAreRefused) {
  Spec a = AllStreams(1);
  a.session_id = 77;
  auto ra = MakeRun(a), rb = MakeRun(AllStreams(2));
  for (auto& m : rb.series.markers) m.utime += 2 * kSecond;
  auto sa = testing::Session(77, "sim_wing", testing::SimRig("sim_wing"));
  WriteLog(Path("two.lcm"), Merge(EventsOf(ra.series, {&sa}), EventsOf(rb.series)));
  auto log = ReadRecordedLog(Path("two.lcm"));
  ASSERT_FALSE(log.ok());
  EXPECT_NE(log.status().message().find("without a session id"), std::string::npos)
      << log.status().message();
}

TEST_F(RecordedRunTest, SessionsOneAfterTheOtherAreTwoRunsEachWithItsRig) {
  Spec a = AllStreams(1), b = AllStreams(2);
  a.session_id = 1;
  b.session_id = 2;
  b.config = "second";
  auto ra = MakeRun(a), rb = MakeRun(b);
  const int64_t shift = 100 * kSecond;
  auto shift_all = [&](reduction::RunSeries& s) {
    for (auto& x : s.markers) x.utime += shift;
    for (auto& x : s.wrench) x.utime += shift;
    for (auto& x : s.rate) x.utime += shift;
    for (auto& x : s.power) x.utime += shift;
    for (auto& x : s.supply) x.utime += shift;
    for (auto& x : s.tach) x.utime += shift;
  };
  shift_all(rb.series);
  auto sa = testing::Session(1, "rig_a", testing::SimRig("rig_a"));
  auto sb = testing::Session(2, "rig_b", testing::SimRig("rig_b"));
  auto events = EventsOf(ra.series, {&sa});
  auto second = EventsOf(rb.series, {&sb});
  events.insert(events.end(), second.begin(), second.end());
  WriteLog(Path("seq.lcm"), events);
  auto log = ReadRecordedLog(Path("seq.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  ASSERT_EQ(log->runs.size(), 2u);
  EXPECT_EQ(log->runs[0].config, "prop_pair");
  EXPECT_EQ(log->runs[1].config, "second");
  EXPECT_EQ(log->runs[0].series.wrench.size(), ra.series.wrench.size());
  EXPECT_EQ(log->runs[1].series.wrench.size(), rb.series.wrench.size());
  EXPECT_NE(log->runs[0].rig_toml.find("rig_a"), std::string::npos);
  EXPECT_NE(log->runs[1].rig_toml.find("rig_b"), std::string::npos);
  EXPECT_EQ(log->sessions.size(), 2u);
}

// Logs recorded before run_marker_t had kind, session and plan fields.
TEST_F(RecordedRunTest, MarkersOfTheLayoutBeforeKindAndSessionStillDecode) {
  auto made = MakeRun(AllStreams());
  std::vector<testing::Event> events;
  for (const auto& e : EventsOf(made.series)) {
    if (e.channel != channels::kRunMarker) events.push_back(e);
  }
  for (const auto& p : made.series.markers) {
    samara_legacy::run_marker_t m;
    m.utime = p.utime;
    m.receive_utime = p.utime;
    m.step = p.step;
    m.config = p.config;
    m.wing = p.wing;
    m.beta_deg = p.beta_deg;
    m.setpoint_rate_rad_per_s = p.setpoint_rate_rad_per_s;
    m.setpoint_voltage_V = p.setpoint_voltage_V;
    m.phase = static_cast<int8_t>(p.phase);
    events.push_back(testing::Encoded(p.utime, channels::kRunMarker, m));
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const auto& a, const auto& b) { return a.t < b.t; });
  WriteLog(Path("old.lcm"), events);
  auto log = ReadRecordedLog(Path("old.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  const RecordedRun& run = log->runs[0];
  EXPECT_TRUE(run.legacy_markers);
  EXPECT_EQ(run.kind, "");
  ASSERT_EQ(run.series.markers.size(), made.series.markers.size());
  EXPECT_EQ(run.series.markers[4].setpoint_voltage_V, 1.5);
  EXPECT_EQ(run.series.markers[4].phase, reduction::Phase::kMeasure);
  EXPECT_TRUE(std::isnan(run.series.markers[4].planned_duration_s));
  EXPECT_EQ(log->undecodable(), 0u);
}

// Logs recorded with kind, session and plan fields but before the settle
// fields (settled, settle_time_s) of the MEASURE markers.
TEST_F(RecordedRunTest, MarkersOfTheLayoutBeforeTheSettleFieldsStillDecode) {
  auto made = MakeRun(AllStreams());
  std::vector<testing::Event> events;
  for (const auto& e : EventsOf(made.series)) {
    if (e.channel != channels::kRunMarker) events.push_back(e);
  }
  for (const auto& p : made.series.markers) {
    samara_legacy_v2::run_marker_t m;
    m.utime = p.utime;
    m.receive_utime = p.utime;
    m.step = p.step;
    m.kind = "prop";
    m.config = p.config;
    m.wing = p.wing;
    m.beta_deg = p.beta_deg;
    m.setpoint_rate_rad_per_s = p.setpoint_rate_rad_per_s;
    m.setpoint_voltage_V = p.setpoint_voltage_V;
    m.phase = static_cast<int8_t>(p.phase);
    m.session_id = 77;
    m.planned_duration_s = 2.5;
    m.planned_steps = 3;
    events.push_back(testing::Encoded(p.utime, channels::kRunMarker, m));
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const auto& a, const auto& b) { return a.t < b.t; });
  WriteLog(Path("v2.lcm"), events);
  auto log = ReadRecordedLog(Path("v2.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  const RecordedRun& run = log->runs[0];
  EXPECT_FALSE(run.legacy_markers);
  EXPECT_EQ(run.kind, "prop");
  EXPECT_EQ(run.session_id, 77);
  ASSERT_EQ(run.series.markers.size(), made.series.markers.size());
  EXPECT_EQ(run.series.markers[4].setpoint_voltage_V, 1.5);
  EXPECT_EQ(run.series.markers[4].phase, reduction::Phase::kMeasure);
  EXPECT_EQ(run.series.markers[4].planned_duration_s, 2.5);
  EXPECT_EQ(log->undecodable(), 0u);
}

// Issue 6, bad input: foreign channels, a foreign type on a samara channel,
// garbage in the middle, a cut last event.
TEST_F(RecordedRunTest, HostileLogReadsWhatIsThereAndSaysWhatItSkipped) {
  auto made = MakeRun(AllStreams());
  auto events = EventsOf(made.series);
  events.insert(events.begin() + 100,
                testing::Event{events[100].t, "OTHER_LAB_POSE", std::vector<uint8_t>(40, 7)});
  events.insert(events.begin() + 200,
                testing::Event{events[200].t, "OTHER_LAB_POSE", std::vector<uint8_t>(40, 7)});
  events.insert(events.begin() + 300,
                testing::Event{events[300].t, channels::kForceTorque, std::vector<uint8_t>(85, 1)});
  WriteLog(Path("bad.lcm"), events);
  {
    // Garbage bytes between two events, and a cut tail.
    std::string bytes = logio::testing::ReadText(dir_ / "bad.lcm");
    size_t boundary = 0;
    for (size_t i = 0; i < events.size() / 2; ++i) {
      boundary += logio::kEventHeaderBytes + events[i].channel.size() + events[i].data.size();
    }
    bytes.insert(boundary, std::string(37, '\x5a'));
    bytes.resize(bytes.size() - 20);
    std::ofstream(dir_ / "bad.lcm", std::ios::binary) << bytes;
  }
  auto log = ReadRecordedLog(Path("bad.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  EXPECT_TRUE(log->read.truncated_tail);
  EXPECT_GE(log->read.corrupt_events, 1u);
  EXPECT_EQ(log->foreign_events(), 2u);
  EXPECT_EQ(log->undecodable(), 1u);
  std::string notes;
  for (const auto& n : log->notes) notes += n + "\n";
  EXPECT_NE(notes.find("2 events on channel 'OTHER_LAB_POSE': not a samara channel"),
            std::string::npos)
      << notes;
  EXPECT_NE(notes.find("1 of"), std::string::npos) << notes;
  EXPECT_NE(notes.find("samara.force_torque_t"), std::string::npos) << notes;
  EXPECT_NE(notes.find("cut short"), std::string::npos) << notes;
  EXPECT_NE(notes.find("resynchronizing"), std::string::npos) << notes;
  // All but the cut last event are there.
  EXPECT_GE(log->runs[0].series.wrench.size() + 1, made.series.wrench.size());
}

TEST_F(RecordedRunTest, RigFromTheSessionElseFromLogInfo) {
  auto made = MakeRun(AllStreams());
  auto info = testing::LogInfo("logged.toml", testing::SimRig("from_log_info"));
  WriteLog(Path("info.lcm"), EventsOf(made.series), &info);
  auto log = ReadRecordedLog(Path("info.lcm"));
  ASSERT_TRUE(log.ok());
  EXPECT_NE(log->runs[0].rig_toml.find("from_log_info"), std::string::npos);
  EXPECT_NE(log->runs[0].rig_source.find("log_info_t (logged.toml)"), std::string::npos)
      << log->runs[0].rig_source;

  // The session's rig file wins over what the logger was told.
  for (auto& m : made.series.markers) m.session_id = 9;
  auto s = testing::Session(9, "from_session", testing::SimRig("from_session"));
  WriteLog(Path("both.lcm"), EventsOf(made.series, {&s}), &info);
  auto both = ReadRecordedLog(Path("both.lcm"));
  ASSERT_TRUE(both.ok()) << both.status().ToString();
  EXPECT_NE(both->runs[0].rig_toml.find("from_session"), std::string::npos);
}

TEST_F(RecordedRunTest, ImplausiblePlanFieldsAreUnknownNotBillionsOfSteps) {
  auto made = MakeRun(AllStreams());
  made.series.markers[2].planned_steps = 1881416952;
  made.series.markers[3].planned_duration_s = -4e200;
  WriteLog(Path("garbage.lcm"), EventsOf(made.series));
  auto log = ReadRecordedLog(Path("garbage.lcm"));
  ASSERT_TRUE(log.ok());
  EXPECT_EQ(log->runs[0].series.markers[2].planned_steps, 0);
  EXPECT_TRUE(std::isnan(log->runs[0].series.markers[3].planned_duration_s));
  ASSERT_FALSE(log->notes.empty());
  EXPECT_NE(log->notes[0].find("2 run markers"), std::string::npos) << log->notes[0];
}

TEST_F(RecordedRunTest, DuplicatedMarkersAreDropped) {
  auto made = MakeRun(AllStreams());
  auto events = EventsOf(made.series);
  std::vector<testing::Event> doubled;
  for (const auto& e : events) {
    doubled.push_back(e);
    if (e.channel == channels::kRunMarker) doubled.push_back(e);
  }
  WriteLog(Path("dup.lcm"), doubled);
  auto log = ReadRecordedLog(Path("dup.lcm"));
  ASSERT_TRUE(log.ok()) << log.status().ToString();
  EXPECT_EQ(log->duplicate_markers, made.series.markers.size());
  EXPECT_EQ(log->runs[0].series.markers.size(), made.series.markers.size());
}

TEST_F(RecordedRunTest, WhatIsNotALog) {
  EXPECT_EQ(ReadRecordedLog(Path("missing.lcm")).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadRecordedLog(dir_.string()).status().code(), StatusCode::kInvalidArgument);
  std::ofstream(dir_ / "points.csv") << "config,omega\nw1,2\n";
  auto csv = ReadRecordedLog(Path("points.csv"));
  EXPECT_EQ(csv.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(csv.status().message().find("not an LCM event log"), std::string::npos);
  std::ofstream(dir_ / "empty.lcm").close();
  auto empty = ReadRecordedLog(Path("empty.lcm"));
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->read.events, 0u);
  ASSERT_EQ(empty->runs.size(), 1u);
  EXPECT_TRUE(empty->runs[0].series.markers.empty());
}

}  // namespace
}  // namespace samara::replay
