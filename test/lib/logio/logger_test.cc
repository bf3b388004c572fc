#include "lib/logio/logger.h"

#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <limits>
#include <thread>

#include <gtest/gtest.h>

#include "lcmtypes/channels.h"
#include "samara/force_torque_t.hpp"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/tachometer_t.hpp"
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
  EXPECT_NE(table.find("seq_drops"), std::string::npos);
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

}  // namespace
}  // namespace samara::logio
