// Runs the samara binary as a user would: record over host-only multicast,
// stop with SIGINT, export, and the error paths.
#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "apps/samara/exit_codes.h"
#include "lcmtypes/channels.h"
#include "lib/bus/lcm_bus.h"
#include "lib/logio/event_log.h"
#include "samara/log_info_t.hpp"
#include "samara/power_t.hpp"
#include "samara/turntable_state_t.hpp"
#include "test/apps/sysid/cli_runner.h"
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
  EXPECT_NE(table.find("rate [Hz]"), std::string::npos) << table;
  EXPECT_EQ(table.find("LCM_SELF_TEST"), std::string::npos) << table;
  EXPECT_NE(ReadText(dir_ / "log_err.txt").find("samara log:"), std::string::npos);

  logio::ReadStats stats;
  EXPECT_EQ(CountEvents(log, channels::kTurntableState, &stats), 500u);
  EXPECT_EQ(stats.corrupt_events, 0u);
  EXPECT_FALSE(stats.truncated_tail);
  EXPECT_EQ(CountEvents(log, channels::kPower, &stats), 100u);
  EXPECT_EQ(CountEvents(log, channels::kLogInfo, &stats), 1u);

  // Export it: one CSV per channel, log_info carries the rig file.
  ASSERT_EQ(Run({"export", log.string(), "--out", (dir_ / "csv").string()}), 0) << Err();
  EXPECT_NE(Out().find("SAMARA_TURNTABLE_STATE  samara.turntable_state_t   500"), std::string::npos)
      << Out();
  EXPECT_NE(Out().find("3 channels, 601 rows"), std::string::npos) << Out();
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

// Waits until `samara log` says it is recording (its subscription exists).
void WaitForRecording(const fs::path& err) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (ReadText(err).find("recording") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST_F(LogCliTest, SigtermSighupAndSigquitAlsoStopCleanly) {
  const std::string url = "udpm://239.255.76.67:7698?ttl=0";
  for (int sig : {SIGTERM, SIGHUP, SIGQUIT}) {
    SCOPED_TRACE(strsignal(sig));
    const fs::path log = dir_ / ("term" + std::to_string(sig) + ".log");
    Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
                 (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
    WaitForRecording(dir_ / "e.txt");
    bus::LcmBus bus(url);
    samara::power_t p{1, 2, 3, 12.0, 0.5};
    ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    logger.Signal(sig);
    EXPECT_EQ(logger.Wait(), 0) << ReadText(dir_ / "e.txt");
    EXPECT_NE(ReadText(dir_ / "o.txt").find("total"), std::string::npos);
    logio::ReadStats stats;
    EXPECT_EQ(CountEvents(log, channels::kLogInfo, &stats), 1u);
    EXPECT_EQ(CountEvents(log, channels::kPower, &stats), 1u);
  }
}

TEST_F(LogCliTest, NothingArrivedSaysSoAndLeavesNoFile) {
  const std::string url = "udpm://239.255.76.67:7706?ttl=0";
  const fs::path log = dir_ / "quiet.log";
  for (int attempt = 0; attempt < 2; ++attempt) {  // the retry is not blocked
    Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
                 (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
    WaitForRecording(dir_ / "e.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    logger.Signal(SIGINT);
    EXPECT_EQ(logger.Wait(), cli::kExitNoData);
    const std::vector<std::string> lines = testing::Lines(ReadText(dir_ / "e.txt"));
    ASSERT_EQ(lines.size(), 2u) << ReadText(dir_ / "e.txt");  // "recording ..." and the verdict
    EXPECT_EQ(lines[1].rfind("samara: nothing arrived on " + url + " in ", 0), 0u) << lines[1];
    EXPECT_NE(
        lines[1].find(" s (channels '.*'); no log written (" + log.string() + " not created)"),
        std::string::npos)
        << lines[1];
    EXPECT_FALSE(fs::exists(log));
  }
  // With --force over an existing log, the old one stays as it was.
  {
    std::ofstream(log) << "last week's log";
  }
  Child logger(
      {SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0", "--force"},
      (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
  WaitForRecording(dir_ / "e.txt");
  logger.Signal(SIGINT);
  EXPECT_EQ(logger.Wait(), cli::kExitNoData);
  EXPECT_NE(ReadText(dir_ / "e.txt").find(log.string() + " left as it was"), std::string::npos);
  EXPECT_EQ(ReadText(log), "last week's log");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 3);  // + o, e
}

TEST_F(LogCliTest, AFailedStartLeavesNoStub) {
  const fs::path log = dir_ / "retry.log";
  const std::string url = "udpm://239.255.76.67:7707?ttl=0";
  EXPECT_EQ(Run({"log", "--out", log.string(), "--url", url, "--channel", "["}),
            cli::kExitBadInput);
  ASSERT_EQ(testing::Lines(Err()).size(), 1u) << Err();
  EXPECT_EQ(Err().rfind("samara: --channel '[' is not a valid regular expression: ", 0), 0u)
      << Err();
  EXPECT_FALSE(fs::exists(log));
  EXPECT_EQ(Run({"log", "--out", log.string(), "--url", "udpm://999.1.1.1:7667"}),
            cli::kExitBadInput);
  ASSERT_EQ(testing::Lines(Err()).size(), 1u) << Err();
  EXPECT_NE(Err().find("999.1.1.1"), std::string::npos) << Err();
  EXPECT_FALSE(fs::exists(log));
  // The retry with a good URL and regex starts.
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
               (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
  WaitForRecording(dir_ / "e.txt");
  bus::LcmBus bus(url);
  samara::power_t p{1, 2, 3, 12.0, 0.5};
  ASSERT_TRUE(bus.Publish(channels::kPower, p).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  logger.Signal(SIGINT);
  EXPECT_EQ(logger.Wait(), 0) << ReadText(dir_ / "e.txt");
  logio::ReadStats stats;
  EXPECT_EQ(CountEvents(log, channels::kPower, &stats), 1u);
  // The log is never written over its own rig file.
  const fs::path rig = dir_ / "rig.toml";
  {
    std::ofstream(rig) << "[rig]\nname = \"bench\"\n";
  }
  EXPECT_EQ(Run({"log", "--out", rig.string(), "--rig", rig.string(), "--force"}),
            cli::kExitBadInput);
  EXPECT_NE(Err().find("is the same file as the input"), std::string::npos) << Err();
  EXPECT_EQ(ReadText(rig), "[rig]\nname = \"bench\"\n");
}

TEST_F(LogCliTest, RatesAreOnTheRigClockOfASimulatedBench) {
  // sim_wing's load cell samples at 1 kHz of its clock; at --time-scale 20
  // it publishes 20 000 messages per wall second.
  const std::string url = "udpm://239.255.76.67:7708?ttl=0";
  const fs::path log = dir_ / "sim.log";
  Child logger({SAMARA_CLI_PATH, "log", "--out", log.string(), "--url", url, "--status-s", "0"},
               (dir_ / "o.txt").string(), (dir_ / "e.txt").string());
  WaitForRecording(dir_ / "e.txt");
  EXPECT_EQ(Run({"drive", std::string(SAMARA_DATASETS_DIR) + "/rigs/sim_wing.toml", "--url", url,
                 "--time-scale", "20", "--duration", "10", "--quiet"}),
            0)
      << Err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  logger.Signal(SIGINT);
  ASSERT_EQ(logger.Wait(), 0) << ReadText(dir_ / "e.txt");
  const std::string table = ReadText(dir_ / "o.txt");
  std::string ft_line;
  for (const std::string& line : testing::Lines(table)) {
    if (line.rfind(channels::kForceTorque, 0) == 0 &&
        line[std::strlen(channels::kForceTorque)] == ' ') {
      ft_line = line;
    }
  }
  ASSERT_FALSE(ft_line.empty()) << table;
  std::istringstream fields(ft_line);
  std::string channel, clock;
  uint64_t messages = 0;
  double rate = 0;
  fields >> channel >> messages >> rate >> clock;
  EXPECT_NEAR(rate, 1000.0, 5.0) << table;
  EXPECT_EQ(clock, "rig") << table;
  EXPECT_GT(messages, 9000u) << table;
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

  {
    // A full disk: a file-size limit smaller than the log's header, which
    // the child inherits (with SIGXFSZ ignored, a write past it fails). Not
    // /dev/full: a regression would rename a file over the machine's device.
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit old{};
    ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
    rlimit small = old;
    small.rlim_cur = 150;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
    const int rc = Run(
        {"log", "--out", (dir_ / "full.log").string(), "--url", "udpm://239.255.76.67:7699?ttl=0"});
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
    std::signal(SIGXFSZ, SIG_DFL);
    EXPECT_EQ(rc, cli::kExitBadInput);
    EXPECT_NE(Err().find("write failed"), std::string::npos) << Err();
    EXPECT_FALSE(fs::exists(dir_ / "full.log")) << "a failed start leaves no stub";
  }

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
