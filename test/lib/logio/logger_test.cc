#include "lib/logio/logger.h"

#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <limits>
#include <random>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <lcm/lcm.h>

#include "lcmtypes/channels.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/logger_status_t.hpp"
#include "samara/run_marker_t.hpp"
#include "samara/turntable_command_t.hpp"
#include "samara/power_t.hpp"
#include "samara/session_info_t.hpp"
#include "samara/tachometer_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/lib/logio/test_util.h"

namespace samara::logio {
namespace {

namespace fs = std::filesystem;

std::string Url(int port) { return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"; }

TEST(SequenceGapTest, CountsLossesAcrossTheWrap) {
  constexpr int32_t kMax = std::numeric_limits<int32_t>::max();
  constexpr int32_t kMin = std::numeric_limits<int32_t>::min();
  EXPECT_EQ(SequenceGap(1, 2), 0u);
  EXPECT_EQ(SequenceGap(1, 5), 3u);
  EXPECT_EQ(SequenceGap(kMax, kMin), 0u);
  EXPECT_EQ(SequenceGap(kMax - 1, kMin + 1), 2u);
  EXPECT_EQ(SequenceGap(-1, 0), 0u);
  EXPECT_EQ(SequenceGap(5, 5), 0u);   // a duplicate
  EXPECT_EQ(SequenceGap(5, 3), 0u);   // a restart or reordering, not a loss
}

TEST(WithReceiveBufferTest, AddsTheOptionOnlyWhereMissing) {
  EXPECT_EQ(WithReceiveBuffer("udpm://239.255.76.67:7667?ttl=0"),
            "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608");
  EXPECT_EQ(WithReceiveBuffer("udpm://239.255.76.67:7667"), "udpm://239.255.76.67:7667?recv_buf_size=8388608");
  EXPECT_EQ(WithReceiveBuffer("udpm://239.255.76.67:7667?recv_buf_size=1000&ttl=1"),
            "udpm://239.255.76.67:7667?recv_buf_size=1000&ttl=1");
  EXPECT_EQ(WithReceiveBuffer("memq://"), "memq://");
}

// 1 kHz on the rig clock: message i at t0 + i ms.
constexpr int64_t kT0 = 1'700'000'000'000'000;

TEST(LoggerSequenceTest, CountsLossesWithinOneStream) {
  SequenceTracker t;
  int32_t seq = std::numeric_limits<int32_t>::max() - 500;  // crosses the wrap
  int64_t utime = kT0;
  for (int i = 0; i < 1000; ++i) {
    const int lost = i == 100 ? 1 : i == 700 ? 25 : 0;  // real losses: time moves on too
    seq = static_cast<int32_t>(static_cast<uint32_t>(seq) + 1 + lost);
    utime += 1000 * (1 + lost);
    t.Add(seq, utime);
  }
  EXPECT_EQ(t.lost(), 26u);
  EXPECT_EQ(t.restarts(), 0u);
  EXPECT_EQ(t.streams(), 1u);
}

TEST(LoggerSequenceTest, TwoInterleavedRigsAreTwoSourcesNotLosses) {
  // Two rigs on one URL: the second started 3 s later, so its counter is
  // 3000 behind and its clock 3 s ahead. Counted the old way (every forward
  // jump a loss) this gave ~3000 "drops" per message.
  SequenceTracker t;
  for (int i = 0; i < 20000; ++i) {
    t.Add(3000 + i, kT0 + 1000 * (3000 + i));
    t.Add(i, kT0 + 3'000'000 + 1000 * (3000 + i));
  }
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.restarts(), 1u);
  EXPECT_EQ(t.streams(), 2u);
}

TEST(LoggerSequenceTest, AJumpTheClockCannotExplainIsARestart) {
  SequenceTracker t;
  for (int i = 0; i < 100; ++i) t.Add(i, kT0 + 1000 * i);
  t.Add(1'000'000, kT0 + 1000 * 100);  // 10^6 messages in 1 ms at 1 kHz: no
  for (int i = 1; i < 100; ++i) t.Add(1'000'000 + i, kT0 + 1000 * (100 + i));
  EXPECT_EQ(t.lost(), 0u);
  EXPECT_EQ(t.restarts(), 1u);
  // A device restarting from 0 is a restart too, not a loss.
  t.Add(0, kT0 + 1000 * 300);
  EXPECT_EQ(t.restarts(), 2u);
  EXPECT_EQ(t.lost(), 0u);
}

TEST(LoggerSequenceTest, ReorderedAndRepeatedMessagesAreNotLosses) {
  SequenceTracker t;
  for (int i : {0, 1, 2, 4, 3, 5, 5, 6}) t.Add(i, kT0 + 1000 * i);
  EXPECT_EQ(t.lost(), 1u);  // 3 was late when 4 came; the gap was believed then
  EXPECT_EQ(t.late(), 2u);
  EXPECT_EQ(t.restarts(), 0u);
}

TEST(LoggerSequenceTest, LossesNeverExceedWhatTheClockAllows) {
  // Garbage sequence numbers at 1 kHz: whatever they claim, the losses stay
  // within 2 x elapsed time x rate + 4 per message.
  SequenceTracker t;
  std::mt19937 rng(11);
  for (int i = 0; i < 10000; ++i) t.Add(static_cast<int32_t>(rng()), kT0 + 1000 * i);
  EXPECT_LE(t.lost(), 6u * 10000u);
  EXPECT_LE(t.streams(), SequenceTracker::kMaxStreams);
}

class LoggerTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("logger"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::vector<LogEvent> ReadLog(const fs::path& p, ReadStats* stats = nullptr) {
  std::vector<LogEvent> out;
  auto r = EventLogReader::Open(p.string());
  EXPECT_TRUE(r.ok());
  if (!r.ok()) return out;
  LogEvent e;
  while (true) {
    auto more = (*r)->Next(&e);
    if (!more.ok() || !*more) break;
    out.push_back(e);
  }
  if (stats != nullptr) *stats = (*r)->stats();
  return out;
}

TEST_F(LoggerTest, RecordsEveryMessageAndCountsSequenceGaps) {
  LoggerOptions o;
  o.out_path = (dir_ / "run.log").string();
  o.url = Url(7693);
  o.flush_ms = 20;
  o.rig_file_name = "rigs/bench.toml";
  o.rig_file_text = "[rig]\nname = \"bench\"\n";
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok()) << logger.status().ToString();
  EXPECT_NE((*logger)->url().find("recv_buf_size="), std::string::npos);

  // Published from another thread, as a driver would: force/torque with
  // gaps (4 lost, 3 of them across the int32 wrap), power without gaps.
  constexpr int kFt = 3000, kPower = 500, kTach = 200;
  std::vector<int32_t> ft_seq;
  int32_t s = std::numeric_limits<int32_t>::max() - 2000;
  for (int i = 0; i < kFt; ++i) {
    if (i == 100) ++s;                 // one lost
    if (i == 2000) s += 3;             // three lost, just before the wrap
    ft_seq.push_back(s);
    s = static_cast<int32_t>(static_cast<uint32_t>(s) + 1);
  }
  std::thread publisher([&] {
    bus::LcmBus bus(Url(7693));
    ASSERT_TRUE(bus.ok());
    for (int i = 0; i < kFt; ++i) {
      samara::force_torque_t ft{};
      ft.utime = i;
      ft.sequence = ft_seq[static_cast<size_t>(i)];
      ft.num_gauges = 6;
      ft.gauge_volts.assign(6, 0.5 * i);
      ASSERT_TRUE(bus.Publish(channels::kForceTorque, ft).ok());
      if (i % 6 == 0) {
        samara::power_t p{i, i, i / 6, 12.0, 1.0};
        ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
      }
      if (i % 15 == 0) {
        samara::tachometer_t t{i, i, 1.0 * i};
        ASSERT_TRUE(bus.Publish(channels::kTachometer, t).ok());
      }
      if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  publisher.join();
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  uint64_t seen = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    seen = 0;
    for (const ChannelStats& c : (*logger)->Snapshot()) seen += c.messages;
    if (seen >= kFt + kPower + kTach) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE((*logger)->Stop().ok());
  std::map<std::string, ChannelStats> stats;
  for (const ChannelStats& c : (*logger)->Snapshot()) stats[c.channel] = c;
  EXPECT_EQ(stats[channels::kForceTorque].messages, static_cast<uint64_t>(kFt));
  EXPECT_EQ(stats[channels::kForceTorque].sequence_gaps, 4u);
  EXPECT_EQ(stats[channels::kPower].messages, static_cast<uint64_t>(kPower));
  EXPECT_EQ(stats[channels::kPower].sequence_gaps, 0u);
  EXPECT_EQ(stats[channels::kTachometer].messages, static_cast<uint64_t>(kTach));
  for (auto& [name, c] : stats) EXPECT_EQ(c.queue_overflows, 0u) << name;
  const std::string table = (*logger)->SummaryTable();
  EXPECT_NE(table.find(channels::kForceTorque), std::string::npos);
  EXPECT_NE(table.find("lost"), std::string::npos);
  EXPECT_NE(table.find("restarts"), std::string::npos);
  EXPECT_EQ(stats[channels::kForceTorque].sequence_restarts, 0u);
  EXPECT_NE((*logger)->StatusLine().find("SAMARA_FT 3000"), std::string::npos);

  ReadStats rs;
  auto events = ReadLog(dir_ / "run.log", &rs);
  EXPECT_EQ(rs.corrupt_events, 0u);
  EXPECT_FALSE(rs.truncated_tail);
  ASSERT_EQ(events.size(), 1u + kFt + kPower + kTach);
  ASSERT_EQ(events[0].channel, channels::kLogInfo);
  samara::log_info_t info;
  ASSERT_GT(info.decode(events[0].data.data(), 0, static_cast<int>(events[0].data.size())), 0);
  EXPECT_EQ(info.rig_file_name, o.rig_file_name);
  EXPECT_EQ(info.rig_file_toml, o.rig_file_text);
  EXPECT_EQ(info.channel_regex, ".*");
  EXPECT_EQ(info.lcm_url, (*logger)->url());
  EXPECT_NE(info.software_version.find("git"), std::string::npos);
  EXPECT_FALSE(info.hostname.empty());
  // In publication order per channel, with the payload intact.
  int next_ft = 0;
  for (const LogEvent& e : events) {
    if (e.channel != channels::kForceTorque) continue;
    samara::force_torque_t ft;
    ASSERT_GT(ft.decode(e.data.data(), 0, static_cast<int>(e.data.size())), 0);
    EXPECT_EQ(ft.utime, next_ft);
    EXPECT_EQ(ft.sequence, ft_seq[static_cast<size_t>(next_ft)]);
    ++next_ft;
  }
  EXPECT_GT(events.back().timestamp_us, events[1].timestamp_us);
}

TEST_F(LoggerTest, ChannelRegexSelectsChannels) {
  LoggerOptions o;
  o.out_path = (dir_ / "sel.log").string();
  o.url = Url(7695);
  o.channel_regex = "SAMARA_T.*";
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  bus::LcmBus bus(Url(7695));
  samara::tachometer_t t{1, 2, 3.0};
  samara::power_t p{1, 2, 3, 4.0, 5.0};
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(bus.Publish(channels::kTachometer, t).ok());
    ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < deadline &&
         ((*logger)->Snapshot().empty() || (*logger)->Snapshot()[0].messages < 10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE((*logger)->Stop().ok());
  auto snap = (*logger)->Snapshot();
  ASSERT_EQ(snap.size(), 1u);
  EXPECT_EQ(snap[0].channel, channels::kTachometer);
  EXPECT_EQ(snap[0].messages, 10u);
}

TEST_F(LoggerTest, RefusesAnExistingFileAndBadOptions) {
  testing::WriteAll(dir_ / "old.log", {1, 2, 3});
  LoggerOptions o;
  o.out_path = (dir_ / "old.log").string();
  o.url = Url(7696);
  auto l = Logger::Start(o);
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(testing::ReadAll(dir_ / "old.log").size(), 3u);
  o.overwrite = true;
  o.flush_ms = 0;
  EXPECT_FALSE(Logger::Start(o).ok());
  o.flush_ms = 100;
  o.out_path = (dir_ / "missing" / "x.log").string();
  EXPECT_EQ(Logger::Start(o).status().code(), StatusCode::kNotFound);
}

// A link planted at the output path is refused, not followed, --force or
// not: the file it points to keeps its bytes.
TEST_F(LoggerTest, ALinkPlantedAtTheOutputIsRefused) {
  testing::WriteAll(dir_ / "precious", {7, 7, 7});
  std::filesystem::create_symlink(dir_ / "precious", dir_ / "linked.log");
  std::filesystem::create_symlink(dir_ / "nowhere", dir_ / "dangling.log");
  for (bool overwrite : {false, true}) {
    for (const char* name : {"linked.log", "dangling.log"}) {
      LoggerOptions o;
      o.out_path = (dir_ / name).string();
      o.url = Url(7863);
      o.overwrite = overwrite;
      auto l = Logger::Start(o);
      ASSERT_FALSE(l.ok()) << name << (overwrite ? " --force" : "");
      EXPECT_EQ(l.status().code(), StatusCode::kInvalidArgument) << l.status().ToString();
      EXPECT_NE(l.status().message().find("is a symbolic link"), std::string::npos)
          << l.status().message();
    }
  }
  EXPECT_EQ(testing::ReadAll(dir_ / "precious"), (std::vector<uint8_t>{7, 7, 7}));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "nowhere"));
}

// Waits until the logger has written `n` messages (or 10 s).
void WaitForMessages(Logger& logger, uint64_t n) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (logger.messages_logged() < n && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST_F(LoggerTest, RatesAreOnTheRigClock) {
  LoggerOptions o;
  o.out_path = (dir_ / "rates.log").string();
  o.url = Url(7700);
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok()) << logger.status().ToString();
  bus::LcmBus bus(Url(7700));
  // 300 samples of a 1 kHz rig clock sent as fast as the host can (a
  // simulated bench at --time-scale 20 or more), and a foreign type.
  for (int i = 0; i < 300; ++i) {
    samara::turntable_state_t ts{kT0 + 1000 * i, 0, 0.0, 1.0, 1.0, 0};
    ASSERT_TRUE(bus.Publish(channels::kTurntableState, ts).ok());
    if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const uint8_t foreign[16] = {0xde, 0xad, 0xbe, 0xef};
  for (int i = 0; i < 3; ++i) {
    lcm_publish(bus.raw().getUnderlyingLCM(), "FOREIGN", foreign, sizeof foreign);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  WaitForMessages(**logger, 303);
  ASSERT_TRUE((*logger)->Stop().ok());
  std::map<std::string, ChannelStats> stats;
  for (const ChannelStats& c : (*logger)->Snapshot()) stats[c.channel] = c;
  ASSERT_EQ(stats[channels::kTurntableState].messages, 300u);
  EXPECT_TRUE(stats[channels::kTurntableState].rig_clock);
  EXPECT_DOUBLE_EQ(stats[channels::kTurntableState].mean_rate_hz(), 1000.0);
  EXPECT_FALSE(stats["FOREIGN"].rig_clock);
  // 3 messages 20 ms apart on the receive clock: about 50 Hz, not 1 kHz.
  EXPECT_GT(stats["FOREIGN"].mean_rate_hz(), 5.0);
  EXPECT_LT(stats["FOREIGN"].mean_rate_hz(), 60.0);
  const std::string table = (*logger)->SummaryTable();
  EXPECT_NE(table.find("rig clock"), std::string::npos) << table;
  EXPECT_NE(table.find("1000.0  rig"), std::string::npos) << table;
  EXPECT_NE(table.find("receive"), std::string::npos) << table;
}

TEST_F(LoggerTest, LcmSelfTestIsNotLogged) {
  LoggerOptions o;
  o.out_path = (dir_ / "self.log").string();
  o.url = Url(7701);
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  bus::LcmBus bus(Url(7701));
  const uint8_t self_test[] = "lcm self test";
  lcm_t* lcm = bus.raw().getUnderlyingLCM();
  for (int i = 0; i < 5; ++i) lcm_publish(lcm, "LCM_SELF_TEST", self_test, sizeof self_test);
  samara::tachometer_t t{1, 2, 3.0};
  ASSERT_TRUE(bus.Publish(channels::kTachometer, t).ok());
  WaitForMessages(**logger, 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE((*logger)->Stop().ok());
  for (const ChannelStats& c : (*logger)->Snapshot()) EXPECT_NE(c.channel, "LCM_SELF_TEST");
  EXPECT_EQ((*logger)->SummaryTable().find("LCM_SELF_TEST"), std::string::npos);
  for (const LogEvent& e : ReadLog(dir_ / "self.log")) EXPECT_NE(e.channel, "LCM_SELF_TEST");
}

TEST_F(LoggerTest, ALogThatReceivedNothingLeavesNoFile) {
  LoggerOptions o;
  o.out_path = (dir_ / "nothing.log").string();
  o.url = Url(7702);
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  EXPECT_TRUE(fs::exists(o.out_path));  // created exclusively at the start
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE((*logger)->Stop().ok());
  EXPECT_EQ((*logger)->messages_logged(), 0u);
  EXPECT_TRUE((*logger)->discarded_empty());
  EXPECT_FALSE(fs::exists(o.out_path));
  // The retry is not blocked.
  EXPECT_TRUE(Logger::Start(o).ok());
}

TEST_F(LoggerTest, AFailedStartLeavesNoFile) {
  LoggerOptions o;
  o.out_path = (dir_ / "stub.log").string();
  o.url = Url(7703);
  o.channel_regex = "[";
  auto bad_regex = Logger::Start(o);
  ASSERT_FALSE(bad_regex.ok());
  EXPECT_EQ(bad_regex.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad_regex.status().message().find("--channel '[' is not a valid regular expression"),
            std::string::npos)
      << bad_regex.status().message();
  EXPECT_FALSE(fs::exists(o.out_path));
  o.channel_regex = ".*";
  o.url = "udpm://999.1.1.1:7667";
  auto bad_url = Logger::Start(o);
  ASSERT_FALSE(bad_url.ok());
  EXPECT_NE(bad_url.status().message().find("999.1.1.1"), std::string::npos);
  EXPECT_FALSE(fs::exists(o.out_path));
  // Unwritable: a file where the directory should be.
  testing::WriteAll(dir_ / "plain", {1});
  o.url = Url(7703);
  o.out_path = (dir_ / "plain" / "x.log").string();
  EXPECT_FALSE(Logger::Start(o).ok());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(LoggerTest, OverwriteKeepsTheOldFileUntilTheNewLogIsWhole) {
  const fs::path path = dir_ / "old.log";
  testing::WriteAll(path, {'o', 'l', 'd'});
  LoggerOptions o;
  o.out_path = path.string();
  o.overwrite = true;
  o.url = Url(7704);
  {
    // Nothing arrives: the old file stays as it was, no temporary is left.
    auto logger = Logger::Start(o);
    ASSERT_TRUE(logger.ok()) << logger.status().ToString();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_EQ(testing::ReadAll(path), (std::vector<uint8_t>{'o', 'l', 'd'}));
    ASSERT_TRUE((*logger)->Stop().ok());
    EXPECT_EQ(testing::ReadAll(path), (std::vector<uint8_t>{'o', 'l', 'd'}));
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
  }
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  bus::LcmBus bus(Url(7704));
  samara::tachometer_t t{1, 2, 3.0};
  ASSERT_TRUE(bus.Publish(channels::kTachometer, t).ok());
  WaitForMessages(**logger, 1);
  ASSERT_TRUE(bus.Publish(channels::kTachometer, t).ok());
  WaitForMessages(**logger, 2);
  // Messages are written, beside the old file: it is replaced only by a
  // whole log, when the recording ends well.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(testing::ReadAll(path), (std::vector<uint8_t>{'o', 'l', 'd'}));
  ASSERT_TRUE((*logger)->Stop().ok());
  const std::vector<LogEvent> events = ReadLog(path);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].channel, channels::kLogInfo);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(LoggerTest, TwoSessionsOnOneUrlAreReported) {
  LoggerOptions o;
  o.out_path = (dir_ / "two.log").string();
  o.url = Url(7705);
  o.channel_regex = "SAMARA_FT";  // sessions are watched whatever is recorded
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  bus::LcmBus bus(Url(7705));
  auto session = [](int64_t id, const char* rig) {
    samara::session_info_t s{};
    s.utime = kT0;
    s.session_id = id;
    s.hostname = "benchhost";
    s.pid = static_cast<int32_t>(id);
    s.command = "drive";
    s.rig_name = rig;
    return s;
  };
  // Two rigs, their load cells interleaved on one channel.
  for (int i = 0; i < 400; ++i) {
    if (i % 100 == 0) {
      ASSERT_TRUE(bus.Publish(channels::kSession, session(0x1111, "sim_wing")).ok());
      ASSERT_TRUE(bus.Publish(channels::kSession, session(0x2222, "sim_prop")).ok());
    }
    samara::force_torque_t a{}, b{};
    a.utime = kT0 + 1000 * (5000 + i);
    a.sequence = 5000 + i;
    b.utime = kT0 + 1000 * i;
    b.sequence = i;
    ASSERT_TRUE(bus.Publish(channels::kForceTorque, a).ok());
    ASSERT_TRUE(bus.Publish(channels::kForceTorque, b).ok());
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  WaitForMessages(**logger, 800);
  ASSERT_TRUE((*logger)->Stop().ok());
  const std::vector<std::string> warnings = (*logger)->TakeWarnings();
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("2 sessions publish on"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("sim_wing"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("sim_prop"), std::string::npos) << warnings[0];
  EXPECT_EQ((*logger)->Sessions().size(), 2u);
  const std::vector<ChannelStats> snap = (*logger)->Snapshot();
  ASSERT_EQ(snap.size(), 1u);  // SAMARA_SESSION watched, not recorded
  EXPECT_EQ(snap[0].messages, 800u);
  EXPECT_EQ(snap[0].sequence_gaps, 0u);
  EXPECT_EQ(snap[0].sequence_restarts, 1u);
  const std::string table = (*logger)->SummaryTable();
  EXPECT_NE(table.find("rig session: session 0000000000001111"), std::string::npos) << table;
  EXPECT_NE(table.find("foreign: 1 other session published"), std::string::npos) << table;
  EXPECT_EQ((*logger)->Foreign().other_sessions, 1u);
  EXPECT_NE(table.find("restarts: 1 sequence jump"), std::string::npos) << table;
}

TEST_F(LoggerTest, WriteFailureIsReportedAndKeepsWhatWasWritten) {
  // A file-size limit makes the disk "fill up" mid-run.
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  LoggerOptions o;
  o.out_path = (dir_ / "full.log").string();
  o.url = Url(7697);
  o.flush_ms = 5;
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  rlimit small = old;
  small.rlim_cur = 200'000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bus::LcmBus bus(Url(7697));
  samara::force_torque_t ft{};
  ft.num_gauges = 6;
  ft.gauge_volts.assign(6, 1.0);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (int i = 0; (*logger)->health().ok() && std::chrono::steady_clock::now() < deadline; ++i) {
    ft.sequence = i;
    ASSERT_TRUE(bus.Publish(channels::kForceTorque, ft).ok());
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  Status s = (*logger)->Stop();
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_NE(s.message().find("write failed"), std::string::npos);
  ReadStats rs;
  auto events = ReadLog(dir_ / "full.log", &rs);
  EXPECT_GT(events.size(), 100u);
  EXPECT_EQ(events[0].channel, channels::kLogInfo);
  EXPECT_EQ(rs.corrupt_events, 0u);
}

// --force over a complete log, and the disk fills mid-recording: the
// complete log stays byte for byte; what the failed recording wrote is kept
// apart, named in the error.
TEST_F(LoggerTest, AFailedRecordingNeverReplacesACompleteLog) {
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  const fs::path path = dir_ / "complete.log";
  const std::vector<uint8_t> complete(1000, 0x42);
  testing::WriteAll(path, complete);
  LoggerOptions o;
  o.out_path = path.string();
  o.overwrite = true;
  o.url = Url(7711);
  o.flush_ms = 5;
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok()) << logger.status().ToString();
  rlimit small = old;
  small.rlim_cur = 100'000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  bus::LcmBus bus(Url(7711));
  samara::force_torque_t ft{};
  ft.num_gauges = 6;
  ft.gauge_volts.assign(6, 1.0);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (int i = 0; (*logger)->health().ok() && std::chrono::steady_clock::now() < deadline; ++i) {
    ft.sequence = i;
    ASSERT_TRUE(bus.Publish(channels::kForceTorque, ft).ok());
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  Status s = (*logger)->Stop();
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("File too large"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(path.string() + " was kept as it was"), std::string::npos)
      << s.message();
  EXPECT_EQ(testing::ReadAll(path), complete);
  // The failed recording, under its temporary name beside it.
  std::vector<fs::path> others;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.path() != path) others.push_back(e.path());
  ASSERT_EQ(others.size(), 1u);
  EXPECT_NE(s.message().find(others[0].string()), std::string::npos) << s.message();
  EXPECT_GT(ReadLog(others[0]).size(), 100u);
}

// A flood of made-up session ids: the list stops at kMaxSessions, the rest
// are counted; the rig's session (the first) stays first.
TEST_F(LoggerTest, TheSessionListIsBounded) {
  LoggerOptions o;
  o.out_path = (dir_ / "flood.log").string();
  o.url = Url(7712);
  o.channel_regex = "SAMARA_TACH";
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  bus::LcmBus bus(Url(7712));
  constexpr int kIds = 2000;
  for (int i = 0; i < kIds; ++i) {
    samara::session_info_t si{};
    si.utime = kT0;
    si.session_id = 0x1000 + i;
    si.hostname = "h";
    si.command = "drive";
    si.rig_name = i == 0 ? "the_rig" : "forged";
    ASSERT_TRUE(bus.Publish(channels::kSession, si).ok());
    if (i == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  samara::tachometer_t t{1, 2, 3.0};
  ASSERT_TRUE(bus.Publish(channels::kTachometer, t).ok());
  WaitForMessages(**logger, 1);
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((*logger)->Foreign().other_sessions < kIds - 1 &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE((*logger)->Stop().ok());
  const std::vector<SessionSeen> sessions = (*logger)->Sessions();
  ASSERT_EQ(sessions.size(), Logger::kMaxSessions);
  EXPECT_EQ(sessions.front().rig_name, "the_rig");
  const ForeignSeen f = (*logger)->Foreign();
  EXPECT_EQ(f.other_sessions, static_cast<uint64_t>(kIds - 1));
  EXPECT_EQ(f.sessions_not_listed, static_cast<uint64_t>(kIds) - Logger::kMaxSessions);
  const std::string table = (*logger)->SummaryTable();
  EXPECT_NE(table.find(fmt::format("and {} more, not listed", kIds - Logger::kMaxSessions)),
            std::string::npos)
      << table.substr(0, 2000);
  EXPECT_LT(table.size(), 20000u);
  // One warning per new session up to the cap, one for the rest.
  EXPECT_LE((*logger)->TakeWarnings().size(), Logger::kMaxSessions);
}

// A foreign publisher beside the rig: run markers of another session and
// command messages are recorded, flagged in the table and counted.
TEST_F(LoggerTest, ForeignMarkersAndCommandsAreFlagged) {
  LoggerOptions o;
  o.out_path = (dir_ / "foreign.log").string();
  o.url = Url(7713);
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  bus::LcmBus bus(Url(7713));
  samara::session_info_t si{};
  si.utime = kT0;
  si.session_id = 0xaaaa;
  si.command = "drive";
  si.rig_name = "sim_wing";
  ASSERT_TRUE(bus.Publish(channels::kSession, si).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto marker = [](int64_t session, int step) {
    samara::run_marker_t m{};
    m.utime = kT0 + step;
    m.step = step;
    m.kind = "wing";
    m.config = "c";
    m.phase = samara::run_marker_t::PHASE_SETTLE;
    m.session_id = session;
    return m;
  };
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(bus.Publish(channels::kRunMarker, marker(0xaaaa, i)).ok());
  for (int i = 0; i < 5; ++i)
    ASSERT_TRUE(bus.Publish(channels::kRunMarker, marker(0xbbbb, i)).ok());
  samara::turntable_command_t cmd{};
  cmd.rate_rad_per_s = -30.0;
  for (int i = 0; i < 7; ++i) ASSERT_TRUE(bus.Publish(channels::kTurntableCommand, cmd).ok());
  WaitForMessages(**logger, 16);
  ASSERT_TRUE((*logger)->Stop().ok());
  const ForeignSeen f = (*logger)->Foreign();
  EXPECT_EQ(f.markers, 5u);
  EXPECT_EQ(f.other_sessions, 0u);
  ASSERT_EQ(f.commands.size(), 1u);
  EXPECT_EQ(f.commands.at(channels::kTurntableCommand), 7u);
  const std::string table = (*logger)->SummaryTable();
  EXPECT_NE(table.find("foreign: 5 run markers of another session"), std::string::npos) << table;
  EXPECT_NE(table.find("commands: 7 on SAMARA_TURNTABLE_CMD"), std::string::npos) << table;
  EXPECT_EQ(ReadLog(dir_ / "foreign.log").size(), 1u + 1u + 8u + 7u);  // recorded, flagged
}

// A recording that failed says so on the bus, naming the file, the error
// and the rig session it recorded.
TEST_F(LoggerTest, AFailedRecordingIsAnnouncedOnTheBus) {
  std::signal(SIGXFSZ, SIG_IGN);
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  LoggerOptions o;
  o.out_path = (dir_ / "announce.log").string();
  o.url = Url(7714);
  o.flush_ms = 5;
  auto logger = Logger::Start(o);
  ASSERT_TRUE(logger.ok());
  EXPECT_TRUE((*logger)->AnnounceFailure().ok());  // healthy: nothing said
  lcm::LCM listener(Url(7714));
  std::vector<samara::logger_status_t> heard;
  struct Sink {
    std::vector<samara::logger_status_t>* out;
    void On(const lcm::ReceiveBuffer*, const std::string&, const samara::logger_status_t* m) {
      out->push_back(*m);
    }
  } sink{&heard};
  listener.subscribe(channels::kLoggerStatus, &Sink::On, &sink);
  bus::LcmBus bus(Url(7714));
  samara::session_info_t si{};
  si.session_id = 0x5151;
  ASSERT_TRUE(bus.Publish(channels::kSession, si).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  rlimit small = old;
  small.rlim_cur = 50'000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  samara::force_torque_t ft{};
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (int i = 0; (*logger)->health().ok() && std::chrono::steady_clock::now() < deadline; ++i) {
    ft.sequence = i;
    ASSERT_TRUE(bus.Publish(channels::kForceTorque, ft).ok());
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
  ASSERT_FALSE((*logger)->health().ok());
  ASSERT_TRUE((*logger)->AnnounceFailure().ok());
  EXPECT_EQ(listener.handleTimeout(2000), 1);
  (void)(*logger)->Stop();
  ASSERT_EQ(heard.size(), 1u);
  EXPECT_EQ(heard[0].session_id, 0x5151);
  EXPECT_EQ(heard[0].file, o.out_path);
  EXPECT_NE(heard[0].error.find("File too large"), std::string::npos) << heard[0].error;
  EXPECT_EQ(heard[0].pid, static_cast<int32_t>(getpid()));
}

}  // namespace
}  // namespace samara::logio
