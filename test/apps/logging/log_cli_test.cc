// Runs the samara binary as a user would: record over host-only multicast,
// stop with SIGINT, export, and the error paths.
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "lib/logio/event_log.h"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/lib/logio/test_util.h"

namespace samara {
namespace {

namespace fs = std::filesystem;
using logio::testing::Child;
using logio::testing::ReadText;

class LogCliTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = logio::testing::MakeTempDir("logcli"); }
  void TearDown() override { fs::remove_all(dir_); }
  // Runs samara to completion; returns the exit status.
  int Run(const std::vector<std::string>& args) {
    std::vector<std::string> argv = {SAMARA_CLI_PATH};
    argv.insert(argv.end(), args.begin(), args.end());
    Child c(argv, (dir_ / "out.txt").string(), (dir_ / "err.txt").string());
    return c.Wait();
  }
  std::string Out() { return ReadText(dir_ / "out.txt"); }
  std::string Err() { return ReadText(dir_ / "err.txt"); }
  fs::path dir_;
};

size_t CountEvents(const fs::path& p, const std::string& channel, logio::ReadStats* stats) {
  auto r = logio::EventLogReader::Open(p.string());
  if (!r.ok()) return 0;
  logio::LogEvent e;
  size_t n = 0;
  while (true) {
    auto more = (*r)->Next(&e);
    if (!more.ok() || !*more) break;
    n += e.channel == channel;
  }
  *stats = (*r)->stats();
  return n;
}

TEST_F(LogCliTest, SigintLeavesAReadableLogAndPrintsTheTable) {
  const std::string url = "udpm://239.255.76.67:7694?ttl=0";
  const fs::path log = dir_ / "run.log";
  const fs::path rig = dir_ / "rig.toml";
  { std::ofstream(rig) << "[rig]\nname = \"bench\"\n"; }
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--rig", rig.string(),
                "--flush-ms", "20", "--status-s", "0.2"},
               (dir_ / "log_out.txt").string(), (dir_ / "log_err.txt").string());
  ASSERT_TRUE(logger.started());
  // The log_info event is written before the logger subscribes... and the
  // subscription exists before the status line loop starts; wait for both.
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (ReadText(dir_ / "log_err.txt").find("recording") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  bus::LcmBus bus(url);
  ASSERT_TRUE(bus.ok());
  for (int i = 0; i < 500; ++i) {
    samara::turntable_state_t ts{i, i, 0.1 * i, 1.0, 1.0, 0};
    ASSERT_TRUE(bus.Publish(channels::kTurntableState, ts).ok());
    if (i % 5 == 0) {
      samara::power_t p{i, i, i / 5, 12.0, 0.5};
      ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
    }
    if (i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  logger.Signal(SIGINT);
  EXPECT_EQ(logger.Wait(), 0) << ReadText(dir_ / "log_err.txt");
  const std::string table = ReadText(dir_ / "log_out.txt");
  EXPECT_NE(table.find("SAMARA_TURNTABLE_STATE"), std::string::npos) << table;
  EXPECT_NE(table.find("500"), std::string::npos) << table;
  EXPECT_NE(table.find("SAMARA_POWER"), std::string::npos) << table;
  EXPECT_NE(ReadText(dir_ / "log_err.txt").find("samara log:"), std::string::npos);

  logio::ReadStats stats;
  EXPECT_EQ(CountEvents(log, channels::kTurntableState, &stats), 500u);
  EXPECT_EQ(stats.corrupt_events, 0u);
  EXPECT_FALSE(stats.truncated_tail);
  EXPECT_EQ(CountEvents(log, channels::kPower, &stats), 100u);
  EXPECT_EQ(CountEvents(log, channels::kLogInfo, &stats), 1u);

  // Export it: one CSV per channel, log_info carries the rig file.
  ASSERT_EQ(Run({"export", log.string(), "--out", (dir_ / "csv").string()}), 0) << Err();
  EXPECT_NE(Out().find("SAMARA_TURNTABLE_STATE (samara.turntable_state_t): 500 rows"), std::string::npos)
      << Out();
  const std::string csv = ReadText(dir_ / "csv" / "SAMARA_TURNTABLE_STATE.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "utime,receive_utime,angle_rad,rate_rad_per_s,commanded_rate_rad_per_s,fault_flags");
  const std::string info = ReadText(dir_ / "csv" / "SAMARA_LOG_INFO.csv");
  EXPECT_NE(info.find("name = \"\"bench\"\""), std::string::npos) << info;
  EXPECT_NE(info.find(rig.string()), std::string::npos);
  // Again without --force: refused, nothing overwritten.
  EXPECT_NE(Run({"export", log.string(), "--out", (dir_ / "csv").string()}), 0);
  EXPECT_NE(Err().find("--force"), std::string::npos);
  EXPECT_EQ(Run({"export", log.string(), "--out", (dir_ / "csv").string(), "--force"}), 0);
}

TEST_F(LogCliTest, SigtermAlsoStopsCleanly) {
  const fs::path log = dir_ / "term.log";
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url",
                "udpm://239.255.76.67:7698?ttl=0", "--status-s", "0"},
               (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
  auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (ReadText(dir_ / "e.txt").find("recording") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  logger.Signal(SIGTERM);
  EXPECT_EQ(logger.Wait(), 0);
  EXPECT_NE(ReadText(dir_ / "o.txt").find("total"), std::string::npos);
  logio::ReadStats stats;
  EXPECT_EQ(CountEvents(log, channels::kLogInfo, &stats), 1u);
}

TEST_F(LogCliTest, ClearErrors) {
  const fs::path existing = dir_ / "existing.log";
  { std::ofstream(existing) << "keep me"; }
  EXPECT_NE(Run({"log", "--out", existing.string(), "--url", "udpm://239.255.76.67:7699?ttl=0"}), 0);
  EXPECT_NE(Err().find("exists; pass --force"), std::string::npos) << Err();
  EXPECT_EQ(ReadText(existing), "keep me");

  EXPECT_NE(Run({"log", "--out", (dir_ / "no" / "dir.log").string(), "--url",
                 "udpm://239.255.76.67:7699?ttl=0"}), 0);
  EXPECT_NE(Err().find("directory does not exist"), std::string::npos) << Err();

  EXPECT_NE(Run({"log", "--out", "/dev/full", "--force", "--url", "udpm://239.255.76.67:7699?ttl=0"}), 0);
  EXPECT_NE(Err().find("write failed"), std::string::npos) << Err();

  EXPECT_NE(Run({"log", "--out", (dir_ / "x.log").string(), "--rig", (dir_ / "nope.toml").string()}), 0);
  EXPECT_NE(Err().find("cannot read the rig file"), std::string::npos) << Err();

  { std::ofstream(dir_ / "garbage.log") << "this is not a log at all\n"; }
  EXPECT_NE(Run({"export", (dir_ / "garbage.log").string(), "--out", (dir_ / "o").string()}), 0);
  EXPECT_NE(Err().find("garbage.log: not an LCM event log"), std::string::npos) << Err();
  EXPECT_NE(Run({"export", (dir_ / "missing.log").string(), "--out", (dir_ / "o").string()}), 0);
  EXPECT_NE(Err().find("missing.log"), std::string::npos) << Err();
  EXPECT_NE(Run({"export", dir_.string(), "--out", (dir_ / "o").string()}), 0);
  EXPECT_NE(Err().find("is a directory"), std::string::npos) << Err();

  EXPECT_EQ(Run({"log", "--help"}), 0);
  EXPECT_NE(Out().find("--flush-ms"), std::string::npos);
  EXPECT_EQ(Run({"export", "--help"}), 0);
  EXPECT_NE(Out().find("--out"), std::string::npos);
}

}  // namespace
}  // namespace samara
